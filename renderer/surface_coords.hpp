// Surface coordinates (u, v) for spatially varying materials (materials/spatial_bsdf.hpp).
//
// Coordinates are in object units, measured in the object's own frame before its static pose
// (so a pattern turns with the object and with its animation):
//  - plate: (u, v) = (x, y) of the plate's own frame, the projection along its axis; on the
//    gently curved plate this is within a few percent of arc length.
//  - blob, sphere, mesh: triplanar projection. The axis along which the shading normal has its
//    largest component picks the plane: facing ±z gives (±x, y), facing ±x gives (∓z, y),
//    facing ±y gives (x, ∓z), each seen from outside so that (u, v) turn counter-clockwise.
//    Patterns are continuous inside each of the six regions and jump at their borders.
//
// With the projection axes A, B and C = A × B, ∂p/∂u and ∂p/∂v are the tangent vectors that
// move u (or v) by one unit and keep the other fixed: T_u = A − (n·A / n·C) C, T_v = B − (n·B /
// n·C) C.
#pragma once

#include "renderer/scene.hpp"
#include "renderer/transform.hpp"

namespace apparatus::renderer {

struct SurfaceCoords {
  double u = 0, v = 0;
  Vec3 dpdu, dpdv;  // object frame (after the pose), tangent to the surface
};

class SurfaceParametrization {
 public:
  SurfaceParametrization(const Shape& shape, const ObjectPose& pose);

  // position and normal in the object frame (after the pose, as Geometry reports them).
  SurfaceCoords at(const Vec3& position, const Vec3& normal) const;

 private:
  bool m_planar = false;  // the plate: always the z projection
  Mat3 m_pose;            // own frame -> object frame
  Mat3 m_inverse;
};

}  // namespace apparatus::renderer
