#include "renderer/surface_coords.hpp"

#include <cmath>

namespace apparatus::renderer {

SurfaceParametrization::SurfaceParametrization(const Shape& shape, const ObjectPose& pose)
    : m_planar(std::holds_alternative<PlateShape>(shape)),
      // Same order as Geometry applies the pose: R = Ry(yaw) Rx(pitch) Rz(roll).
      m_pose(rotationY(pose.yawDeg) * rotationX(pose.pitchDeg) * rotationZ(pose.rollDeg)),
      m_inverse(m_pose.transposed()) {}

SurfaceCoords SurfaceParametrization::at(const Vec3& position, const Vec3& normal) const {
  const Vec3 p = m_inverse * position, n = m_inverse * normal;
  // Projection axes in the own frame.
  Vec3 a{1, 0, 0}, b{0, 1, 0}, c{0, 0, 1};
  if (!m_planar) {
    const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
    if (ax >= ay && ax >= az) {
      double s = n.x >= 0 ? 1 : -1;
      a = {0, 0, -s};
      b = {0, 1, 0};
      c = {s, 0, 0};
    } else if (ay >= az) {
      double s = n.y >= 0 ? 1 : -1;
      a = {1, 0, 0};
      b = {0, 0, -s};
      c = {0, s, 0};
    } else if (n.z < 0) {
      a = {-1, 0, 0};
      c = {0, 0, -1};
    }
  }
  SurfaceCoords out;
  out.u = dot(p, a);
  out.v = dot(p, b);
  double nc = dot(n, c);
  if (std::abs(nc) < 1e-6) nc = std::copysign(1e-6, nc == 0 ? 1.0 : nc);
  const Vec3 tu = a - c * (dot(n, a) / nc), tv = b - c * (dot(n, b) / nc);
  out.dpdu = m_pose * tu;
  out.dpdv = m_pose * tv;
  return out;
}

}  // namespace apparatus::renderer
