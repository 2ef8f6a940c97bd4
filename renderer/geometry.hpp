// The object to trace: a shape turned into Embree geometry, with the surface queries the
// integrator needs (closest hit with position and normals, occlusion).
#pragma once

#include <cmath>

#include "renderer/camera.hpp"
#include "renderer/embree.hpp"
#include "renderer/mesh.hpp"
#include "renderer/scene.hpp"

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

namespace apparatus::renderer {

struct SurfaceHit {
  double t = 0;
  Vec3 position;
  Vec3 geometricNormal;  // unit, outward for closed meshes (mesh winding), any side for open ones
  Vec3 shadingNormal;    // unit, interpolated (or exact for the sphere and the blob)
  // Bit 0: no part of the object lies beyond the plane of the hit's triangle on the side its
  // geometricNormal points to, so a ray leaving that side misses the object (the triangle is
  // on the object's convex hull). Bit 1: the same for the other side. See Geometry.
  std::uint8_t clearSides = 0;
};

class Geometry {
 public:
  // Builds the mesh (or the exact sphere) with the static pose applied, and its BVH.
  Geometry(const Shape& shape, const ObjectPose& pose);

  bool intersect(const Ray& ray, SurfaceHit& hit) const;
  // The closest hits of up to kPacketRays rays at once: found[i] and hits[i] are what
  // intersect(rays[i], ...) gives, except that Embree's packet kernel may round the hit's
  // coordinates of a rare ray differently in the last bit; rays with active[i] false are
  // skipped (found false). A camera's rays through one pixel share nearly all of their
  // traversal, and Embree's packet kernel traces them several times faster than one at a time.
  // The result for a ray depends only on the ray, so a render stays independent of threads.
  static constexpr int kPacketRays = 16;
  void intersectPacket(std::span<const Ray> rays, const bool* active, SurfaceHit* hits,
                       bool* found) const;
  // Closest-hit query only (no surface reconstruction): what raw ray benchmarks time.
  bool intersectRaw(const Ray& ray, float& t) const;
  bool occluded(const Ray& ray) const;
  // Works out, once, which sides of which triangles are clear (SurfaceHit::clearSides); until
  // then hits report no clear side and every ray is traced. Thread-safe. It costs about 2-3 us
  // of CPU per triangle (0.2 s for the 81,920 of a study blob), so the renderer asks for it
  // only when a frame has many samples per triangle; images are the same either way.
  void prepareClearSides() const;
  std::size_t triangleCount() const { return m_mesh ? m_mesh->triangles.size() : 0; }
  // True when a ray that starts at the hit (offset by rayEpsilon along the geometric normal,
  // turned to the side `front` says) and leaves into that side's open half-space misses the
  // object for certain: the side is clear (SurfaceHit::clearSides). On a blob most of the
  // surface is on its convex hull, and the integrator skips the shadow and continuation rays
  // that leave such points, which would all have missed.
  static bool leavesObject(const SurfaceHit& hit, bool front) {
    return (hit.clearSides & (front ? 1 : 2)) != 0;
  }
  // True when the ray certainly hits nothing: it starts outside a sphere about the origin that
  // holds the whole object (a little enlarged) and does not enter it. Costs a few
  // multiplications; most camera rays of a stimulus frame pass beside the object.
  bool cannotHit(const Ray& ray) const;
  // The radius of the sphere about the origin that cannotHit tests against.
  double boundRadius() const { return std::sqrt(m_boundRadius2); }

  // The triangle mesh, or nullptr for the exact sphere.
  const TriangleMesh* mesh() const { return m_mesh ? &*m_mesh : nullptr; }
  // Offset used to start secondary rays off the surface, object units.
  double rayEpsilon() const { return m_epsilon; }

 private:
  // The surface at parameter t of a ray that Embree found to hit triangle primID at (u, v).
  void surfaceAt(const Ray& ray, float t, unsigned primID, float u, float v,
                 SurfaceHit& hit) const;

  std::shared_ptr<EmbreeDevice> m_device;
  std::unique_ptr<EmbreeScene> m_scene;
  std::optional<TriangleMesh> m_mesh;
  // Per triangle, SurfaceHit::clearSides: filled once by prepareClearSides, which then
  // publishes it through m_clear (null before).
  mutable std::once_flag m_clearOnce;
  mutable std::vector<std::uint8_t> m_clearSides;
  mutable std::atomic<const std::uint8_t*> m_clear{nullptr};
  bool m_sphere = false;
  double m_epsilon = 1e-4;
  double m_boundRadius2 = 0;  // squared radius of the sphere cannotHit tests against
};

// SurfaceHit::clearSides of every triangle of `mesh`: bit 0 when every vertex lies on or behind
// the triangle's plane (at most `tolerance` in front of it) seen from the side of its winding
// normal, bit 1 the same seen from the other side. The vertices, in Morton order, sit in the
// leaves (32 each) of an implicit binary tree of boxes, so whole boxes on or behind the plane
// are passed over: a triangle looks only at the boxes its plane cuts.
std::vector<std::uint8_t> clearSidesOf(const TriangleMesh& mesh, double tolerance);

// Builds the triangle mesh a shape describes (pose applied); the exact sphere gives a level-6
// icosphere so it can be exported. Errors name the shape's file when there is one.
TriangleMesh buildShapeMesh(const Shape& shape, const ObjectPose& pose);

}  // namespace apparatus::renderer
