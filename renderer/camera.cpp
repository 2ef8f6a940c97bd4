#include "renderer/camera.hpp"

#include <algorithm>

#include "core/error.hpp"

#include <cmath>

namespace apparatus::renderer {

CameraModel::CameraModel(const Camera& camera, int width, int height, const Mat3& toFrame)
    : m_projection(camera.projection), m_width(width), m_height(height) {
  if (!(camera.framing > 0))
    core::fail("renderer.bad-setting", "camera framing {} must be > 0", camera.framing);
  double el = degToRad(camera.elevationDeg), az = degToRad(camera.azimuthDeg);
  Vec3 toEye{std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
  Vec3 forward = -toEye;
  Vec3 worldUp{0, 1, 0};
  if (std::abs(dot(forward, worldUp)) > 0.999999) worldUp = {0, 0, -std::copysign(1.0, forward.y)};
  Vec3 right = normalize(cross(forward, worldUp));
  Vec3 up = cross(right, forward);
  double aspect = double(width) / double(height);
  double distance;
  if (m_projection == Projection::Orthographic) {
    m_halfHeight = camera.framing;
    distance = kOrthoDistance;
  } else {
    if (!(camera.fovDeg > 0 && camera.fovDeg < 179))
      core::fail("renderer.bad-setting", "camera fovDeg {} must be in (0, 179)", camera.fovDeg);
    double half = degToRad(camera.fovDeg) / 2;
    m_halfHeight = std::tan(half);
    distance = camera.distance > 0 ? camera.distance : camera.framing / std::sin(half);
  }
  m_halfWidth = m_halfHeight * aspect;
  m_eye = toFrame * (toEye * distance);
  m_forward = toFrame * forward;
  m_right = toFrame * right;
  m_up = toFrame * up;
}

Ray CameraModel::generate(double rasterX, double rasterY) const {
  double sx = (2 * rasterX / m_width - 1) * m_halfWidth;
  double sy = (1 - 2 * rasterY / m_height) * m_halfHeight;
  if (m_projection == Projection::Orthographic)
    return {m_eye + m_right * sx + m_up * sy, m_forward};
  return {m_eye, normalize(m_forward + m_right * sx + m_up * sy)};
}

bool CameraModel::rectangleMissesSphere(double x0, double x1, double y0, double y1,
                                        double radius) const {
  if (m_projection != Projection::Orthographic) return false;
  // The eye looks at the origin: an orthographic ray from screen point (sx, sy) passes the
  // origin at distance √(sx² + sy²). Screen coordinates are affine in raster coordinates.
  auto sxOf = [&](double x) { return (2 * x / m_width - 1) * m_halfWidth; };
  auto syOf = [&](double y) { return (1 - 2 * y / m_height) * m_halfHeight; };
  const double ax = sxOf(x0), bx = sxOf(x1), ay = syOf(y1), by = syOf(y0);
  const double nx = std::clamp(0.0, std::min(ax, bx), std::max(ax, bx));
  const double ny = std::clamp(0.0, std::min(ay, by), std::max(ay, by));
  const double limit = radius * (1 + 1e-6);
  return nx * nx + ny * ny > limit * limit && dot(m_eye, m_eye) > limit * limit;
}

}  // namespace apparatus::renderer
