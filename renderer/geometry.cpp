#include "renderer/geometry.hpp"

#include "core/error.hpp"
#include "renderer/mesh_io.hpp"
#include "renderer/primitives.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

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

std::vector<std::uint8_t> clearSidesOf(const TriangleMesh& mesh, double tolerance) {
  const std::size_t nv = mesh.positions.size();
  std::vector<Vec3> v(nv);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < nv; ++i) {
    v[i] = Vec3(mesh.positions[i]);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], v[i][a]);
      hi[a] = std::max(hi[a], v[i][a]);
    }
  }
  std::vector<std::uint8_t> clear(mesh.triangles.size(), 0);
  if (nv == 0) return clear;
  // Morton order on a 1024^3 grid over the bounding box.
  auto spread = [](std::uint64_t x) {
    x &= 0x3ff;
    x = (x | (x << 16)) & 0x30000ff;
    x = (x | (x << 8)) & 0x300f00f;
    x = (x | (x << 4)) & 0x30c30c3;
    x = (x | (x << 2)) & 0x9249249;
    return x;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    std::uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const double extent = hi[a] - lo[a];
      const auto cell = std::uint64_t(
          extent > 0 ? std::clamp((v[i][a] - lo[a]) / extent * 1024.0, 0.0, 1023.0) : 0.0);
      code |= spread(cell) << a;
    }
    keyed[i] = {code, std::uint32_t(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  // Implicit tree: node 1 is the root, node k has children 2k and 2k + 1, leaves are nodes
  // [leaves, 2 leaves), leaf j holding sorted vertices [kLeaf j, kLeaf (j + 1)). Boxes as centre
  // and half extent; an empty leaf has a negative half extent. Vertices in float, as Embree
  // holds them, one array per axis.
  constexpr std::size_t kLeaf = 32;
  std::size_t leaves = 1;
  while (leaves * kLeaf < nv) leaves *= 2;
  std::vector<float> sx(leaves * kLeaf), sy(leaves * kLeaf), sz(leaves * kLeaf);
  for (std::size_t i = 0; i < leaves * kLeaf; ++i) {
    const core::Vec3f& p = mesh.positions[keyed[std::min(i, nv - 1)].second];  // pad: repeat
    sx[i] = p.x;
    sy[i] = p.y;
    sz[i] = p.z;
  }
  struct Box {
    Vec3 centre, half{-1, -1, -1};
  };
  std::vector<Box> box(2 * leaves);
  std::vector<Vec3> boxLo(2 * leaves, Vec3{1e300, 1e300, 1e300}),
      boxHi(2 * leaves, Vec3{-1e300, -1e300, -1e300});
  for (std::size_t i = 0; i < nv; ++i) {
    const std::size_t node = leaves + i / kLeaf;
    const Vec3 p{sx[i], sy[i], sz[i]};
    for (int a = 0; a < 3; ++a) {
      boxLo[node][a] = std::min(boxLo[node][a], p[a]);
      boxHi[node][a] = std::max(boxHi[node][a], p[a]);
    }
  }
  for (std::size_t node = leaves - 1; node >= 1; --node)
    for (int a = 0; a < 3; ++a) {
      boxLo[node][a] = std::min(boxLo[2 * node][a], boxLo[2 * node + 1][a]);
      boxHi[node][a] = std::max(boxHi[2 * node][a], boxHi[2 * node + 1][a]);
    }
  for (std::size_t node = 1; node < 2 * leaves; ++node)
    if (boxLo[node].x <= boxHi[node].x)
      box[node] = {(boxLo[node] + boxHi[node]) * 0.5, (boxHi[node] - boxLo[node]) * 0.5};
  // The leaves' distances are computed in float, relative to the triangle's first corner: off
  // by at most about 1.5e-6 of the object's size, so a vertex judged on or behind the plane is
  // at most about 2.5e-6 in front of it, far inside the offset rays start at (2e-5).
  const auto ftol = float(tolerance);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.triangles.size(), 1024),
                    [&](const tbb::blocked_range<std::size_t>& range) {
    std::size_t stack[64];
    for (std::size_t t = range.begin(); t != range.end(); ++t) {
      const Triangle& tri = mesh.triangles[t];
      const Vec3 p0 = v[tri[0]];
      Vec3 n = cross(v[tri[1]] - p0, v[tri[2]] - p0);
      const double len = length(n);
      if (!(len > 0)) continue;
      n = n / len;
      const Vec3 absN{std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)};
      const double d = dot(n, p0);
      const float nx = float(n.x), ny = float(n.y), nz = float(n.z);
      const float ox = mesh.positions[tri[0]].x, oy = mesh.positions[tri[0]].y,
                  oz = mesh.positions[tri[0]].z;
      bool front = true, back = true;  // no vertex found beyond the plane on that side yet
      int top = 0;
      stack[top++] = 1;
      while (top > 0 && (front || back)) {
        const std::size_t node = stack[--top];
        const Box& b = box[node];
        if (b.half.x < 0) continue;
        const double h = dot(n, b.centre) - d, r = dot(absN, b.half);
        if (!(front && h + r > tolerance) && !(back && h - r < -tolerance)) continue;
        if (node < leaves) {
          stack[top++] = 2 * node + 1;
          stack[top++] = 2 * node;
          continue;
        }
        const std::size_t first = (node - leaves) * kLeaf;
        float highest = -1e30f, lowest = 1e30f;
        for (std::size_t k = first; k < first + kLeaf; ++k) {
          const float e = nx * (sx[k] - ox) + ny * (sy[k] - oy) + nz * (sz[k] - oz);
          highest = std::max(highest, e);
          lowest = std::min(lowest, e);
        }
        front = front && highest <= ftol;
        back = back && lowest >= -ftol;
      }
      clear[t] = std::uint8_t((front ? 1 : 0) | (back ? 2 : 0));
    }
  });
  return clear;
}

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

void Geometry::prepareClearSides() const {
  if (!m_mesh) return;
  std::call_once(m_clearOnce, [&] {
    // Rays leave m_epsilon (2e-5 of the extent) above the surface; a tolerance 20 times
    // smaller covers the float rounding of vertices that should be coplanar and keeps a wide
    // margin to the ray.
    m_clearSides = clearSidesOf(*m_mesh, m_epsilon / 20);
    m_clear.store(m_clearSides.data(), std::memory_order_release);
  });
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
    hit.clearSides = 1;  // the sphere is convex: a ray leaving it outward never returns
    return;
  }
  const std::uint8_t* clear = m_clear.load(std::memory_order_acquire);
  hit.clearSides = clear ? clear[primID] : 0;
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
