// The object to trace: a shape turned into Embree geometry, with the surface queries the
// integrator needs (closest hit with position and normals, occlusion).
#pragma once

#include "renderer/camera.hpp"
#include "renderer/embree.hpp"
#include "renderer/mesh.hpp"
#include "renderer/scene.hpp"

#include <memory>
#include <optional>
#include <span>

namespace apparatus::renderer {

struct SurfaceHit {
  double t = 0;
  Vec3 position;
  Vec3 geometricNormal;  // unit, outward for closed meshes (mesh winding), any side for open ones
  Vec3 shadingNormal;    // unit, interpolated (or exact for the sphere and the blob)
};

class Geometry {
 public:
  // Builds the mesh (or the exact sphere) with the static pose applied, and its BVH.
  Geometry(const Shape& shape, const ObjectPose& pose);

  bool intersect(const Ray& ray, SurfaceHit& hit) const;
  // The closest hits of up to kPacketRays rays at once: found[i] and hits[i] are what
  // intersect(rays[i], ...) gives, to the bit; rays with active[i] false are skipped (found
  // false). A camera's rays through one pixel share nearly all of their traversal, and Embree's
  // packet kernels trace them several times faster than one at a time.
  static constexpr int kPacketRays = 16;
  void intersectPacket(std::span<const Ray> rays, const bool* active, SurfaceHit* hits,
                       bool* found) const;
  // Closest-hit query only (no surface reconstruction): what raw ray benchmarks time.
  bool intersectRaw(const Ray& ray, float& t) const;
  bool occluded(const Ray& ray) const;
  // True when the ray certainly hits nothing: it starts outside a sphere about the origin that
  // holds the whole object (a little enlarged) and does not enter it. Costs a few
  // multiplications; most camera rays of a stimulus frame pass beside the object.
  bool cannotHit(const Ray& ray) const;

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
  bool m_sphere = false;
  double m_epsilon = 1e-4;
  double m_boundRadius2 = 0;  // squared radius of the sphere cannotHit tests against
};

// Builds the triangle mesh a shape describes (pose applied); the exact sphere gives a level-6
// icosphere so it can be exported. Errors name the shape's file when there is one.
TriangleMesh buildShapeMesh(const Shape& shape, const ObjectPose& pose);

}  // namespace apparatus::renderer
