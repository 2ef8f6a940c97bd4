#include "renderer/geometry.hpp"

#include "core/error.hpp"
#include "renderer/mesh_io.hpp"
#include "renderer/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace apparatus::renderer {
namespace {

Mat3 poseMatrix(const ObjectPose& pose) {
  return rotationY(pose.yawDeg) * rotationX(pose.pitchDeg) * rotationZ(pose.rollDeg);
}

void applyPose(TriangleMesh& mesh, const ObjectPose& pose) {
  if (pose.yawDeg == 0 && pose.pitchDeg == 0 && pose.rollDeg == 0) return;
  Mat3 r = poseMatrix(pose);
  for (auto& p : mesh.positions) p = core::Vec3f(r * Vec3(p));
  for (auto& n : mesh.normals) n = core::Vec3f(r * Vec3(n));
}

void setRay(RTCRay& r, const Ray& ray, float tnear) {
  r.org_x = float(ray.origin.x);
  r.org_y = float(ray.origin.y);
  r.org_z = float(ray.origin.z);
  r.dir_x = float(ray.dir.x);
  r.dir_y = float(ray.dir.y);
  r.dir_z = float(ray.dir.z);
  r.tnear = tnear;
  r.tfar = std::numeric_limits<float>::infinity();
  r.time = 0;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
}

}  // namespace

TriangleMesh buildShapeMesh(const Shape& shape, const ObjectPose& pose) {
  TriangleMesh mesh = std::visit(
      [](const auto& s) -> TriangleMesh {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, BlobShape>) {
          return makeBlob(s);
        } else if constexpr (std::is_same_v<T, SphereShape>) {
          return makeIcosphere(6);
        } else if constexpr (std::is_same_v<T, PlateShape>) {
          if (!(s.size > 0) || s.resolution < 1 || s.resolution > 4096 ||
              !std::isfinite(s.curvature))
            core::fail("shape.bad-parameter",
                       "plate needs size > 0, resolution in [1, 4096] and a finite curvature");
          return makePlate(s.size, s.curvature, s.resolution);
        } else {
          TriangleMesh m = loadMesh(s.path);
          if (s.normalize) normalizeToUnitSphere(m);
          return m;
        }
      },
      shape);
  applyPose(mesh, pose);
  return mesh;
}

Geometry::Geometry(const Shape& shape, const ObjectPose& pose)
    : m_device(std::make_shared<EmbreeDevice>()) {
  m_scene = std::make_unique<EmbreeScene>(m_device);
  double extent = 1;
  if (std::holds_alternative<SphereShape>(shape)) {
    m_sphere = true;
    core::Vec3f centre(0, 0, 0);
    float radius = 1;
    m_scene->addSpheres({&centre, 1}, {&radius, 1});
  } else {
    m_mesh = buildShapeMesh(shape, pose);
    m_scene->addTriangles(m_mesh->positions, m_mesh->triangles);
    extent = std::max(1.0, boundingRadius(*m_mesh));
  }
  m_scene->commit();
  m_epsilon = 2e-5 * extent;
  // The margin is far above the float rounding of vertices and rays that Embree works with.
  const double bound = (m_mesh ? boundingRadius(*m_mesh) : 1.0) * (1 + 1e-3) + 10 * m_epsilon;
  m_boundRadius2 = bound * bound;
}

bool Geometry::cannotHit(const Ray& ray) const {
  // |o + t d|^2 = R^2: the ray starts outside (c > 0) and either points away from the centre
  // (b >= 0, so the distance only grows) or passes it at more than R (negative discriminant).
  const double c = dot(ray.origin, ray.origin) - m_boundRadius2;
  if (c <= 0) return false;
  const double b = dot(ray.origin, ray.dir);
  return b >= 0 || b * b < dot(ray.dir, ray.dir) * c;
}

bool Geometry::intersectRaw(const Ray& ray, float& t) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  setRay(rh.ray, ray, float(m_epsilon));
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m_scene->handle(), &context, &rh);
  t = rh.ray.tfar;
  return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
}

bool Geometry::intersect(const Ray& ray, SurfaceHit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  setRay(rh.ray, ray, float(m_epsilon));
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m_scene->handle(), &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  surfaceAt(ray, rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v, hit);
  return true;
}

void Geometry::intersectPacket(std::span<const Ray> rays, const bool* active, SurfaceHit* hits,
                               bool* found) const {
  const int count = int(std::min<std::size_t>(rays.size(), kPacketRays));
  alignas(64) int valid[kPacketRays] = {};
  bool any = false;
  for (int i = 0; i < count; ++i) {
    valid[i] = active[i] ? -1 : 0;
    any |= active[i];
    found[i] = false;
  }
  if (!any) return;
  alignas(64) RTCRayHit16 rh;
  const float tnear = float(m_epsilon);
  for (int i = 0; i < kPacketRays; ++i) {
    // Unused lanes get a valid ray all the same: Embree reads every lane's data.
    const Ray& ray = rays[std::size_t(std::min(i, count - 1))];
    rh.ray.org_x[i] = float(ray.origin.x);
    rh.ray.org_y[i] = float(ray.origin.y);
    rh.ray.org_z[i] = float(ray.origin.z);
    rh.ray.dir_x[i] = float(ray.dir.x);
    rh.ray.dir_y[i] = float(ray.dir.y);
    rh.ray.dir_z[i] = float(ray.dir.z);
    rh.ray.tnear[i] = tnear;
    rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    rh.ray.time[i] = 0;
    rh.ray.mask[i] = 0xffffffffu;
    rh.ray.id[i] = unsigned(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, m_scene->handle(), &context, &rh);
  for (int i = 0; i < count; ++i) {
    if (!active[i] || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
    found[i] = true;
    surfaceAt(rays[std::size_t(i)], rh.ray.tfar[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
              hits[i]);
  }
}

void Geometry::surfaceAt(const Ray& ray, float t, unsigned primID, float u, float v,
                         SurfaceHit& hit) const {
  hit.t = t;
  if (m_sphere) {
    Vec3 p = ray.origin + ray.dir * hit.t;
    Vec3 n = normalize(p);
    hit.position = n;  // back onto the unit sphere
    hit.geometricNormal = n;
    hit.shadingNormal = n;
    return;
  }
  const Triangle& tri = m_mesh->triangles[primID];
  Vec3 p0(m_mesh->positions[tri[0]]), p1(m_mesh->positions[tri[1]]), p2(m_mesh->positions[tri[2]]);
  double du = u, dv = v, w = 1 - du - dv;
  hit.position = p0 * w + p1 * du + p2 * dv;
  Vec3 ng = cross(p1 - p0, p2 - p0);
  double len = length(ng);
  hit.geometricNormal = len > 0 ? ng / len : Vec3{0, 0, 1};
  Vec3 ns = Vec3(m_mesh->normals[tri[0]]) * w + Vec3(m_mesh->normals[tri[1]]) * du +
            Vec3(m_mesh->normals[tri[2]]) * dv;
  double lenS = length(ns);
  hit.shadingNormal = lenS > 0 ? ns / lenS : hit.geometricNormal;
}

bool Geometry::occluded(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r;
  setRay(r, ray, float(m_epsilon));
  rtcOccluded1(m_scene->handle(), &context, &r);
  return r.tfar < 0;  // Embree sets tfar to -inf on a hit
}

}  // namespace apparatus::renderer
