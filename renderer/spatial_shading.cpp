#include "renderer/spatial_shading.hpp"

#include <cmath>

namespace apparatus::renderer {
namespace {

// Offset from `p` to where `ray` meets the plane through p with normal n; false when the ray
// runs (nearly) parallel to the plane.
bool planeOffset(const Ray& ray, const Vec3& p, const Vec3& n, Vec3& offset) {
  const double denom = dot(n, ray.dir);
  if (std::abs(denom) < 1e-8) return false;
  const double t = dot(n, p - ray.origin) / denom;
  if (!std::isfinite(t)) return false;
  offset = ray.origin + ray.dir * t - p;
  return true;
}

}  // namespace

SpatialShading shadeSpatial(const materials::SpatialBsdf& material,
                            const SurfaceParametrization& surface, const Vec3& position,
                            const Vec3& ng, const Vec3& ns, const Ray* rayDx, const Ray* rayDy,
                            materials::BsdfSlot& slot) {
  SpatialShading out;
  const SurfaceCoords sc = surface.at(position, ns);
  materials::SurfacePoint& pt = out.point;
  pt.u = sc.u;
  pt.v = sc.v;

  Vec3 s = sc.dpdu - ns * dot(ns, sc.dpdu);
  double len = length(s);
  if (len > 1e-12) {
    out.s = s / len;
    out.t = cross(ns, out.s);
  } else {
    core::orthonormalBasis(ns, out.s, out.t);
  }
  pt.j00 = dot(sc.dpdu, out.s);
  pt.j01 = dot(sc.dpdv, out.s);
  pt.j10 = dot(sc.dpdu, out.t);
  pt.j11 = dot(sc.dpdv, out.t);

  pt.farField = true;
  Vec3 dpdx, dpdy;
  if (rayDx && rayDy && planeOffset(*rayDx, position, ng, dpdx) &&
      planeOffset(*rayDy, position, ng, dpdy)) {
    // Least squares for dp = dpdu du + dpdv dv.
    const double a = dot(sc.dpdu, sc.dpdu), b = dot(sc.dpdu, sc.dpdv), c = dot(sc.dpdv, sc.dpdv);
    const double det = a * c - b * b;
    if (std::abs(det) > 1e-20) {
      auto solve = [&](const Vec3& dp, double& du, double& dv) {
        const double ru = dot(sc.dpdu, dp), rv = dot(sc.dpdv, dp);
        du = (c * ru - b * rv) / det;
        dv = (a * rv - b * ru) / det;
      };
      solve(dpdx, pt.dudx, pt.dvdx);
      solve(dpdy, pt.dudy, pt.dvdy);
      pt.farField = !(std::isfinite(pt.dudx) && std::isfinite(pt.dvdx) && std::isfinite(pt.dudy) &&
                      std::isfinite(pt.dvdy));
    }
  }
  out.bsdf = &material.at(pt, slot);
  return out;
}

}  // namespace apparatus::renderer
