// Camera rays from raster positions (orthographic or perspective), in any frame the caller
// chooses (the renderer traces in object space, so it passes the world-to-object rotation).
//
// The camera looks at the origin from direction (cos el sin az, sin el, cos el cos az), with +y
// up. Orthographic: the view is 2 * framing high at every depth, the eye plane at distance
// kOrthoDistance. Perspective: vertical field of view fovDeg; the eye at `distance`, or when 0
// at framing / sin(fov / 2), where a sphere of radius `framing` just fills the view's height.
// Raster positions are in pixels, (0, 0) the top-left corner, y down.
#pragma once

#include "renderer/scene.hpp"
#include "renderer/transform.hpp"

namespace apparatus::renderer {

inline constexpr double kOrthoDistance = 10.0;

struct Ray {
  Vec3 origin;
  Vec3 dir;  // unit
};

class CameraModel {
 public:
  // toFrame rotates world vectors into the frame rays are wanted in.
  CameraModel(const Camera& camera, int width, int height, const Mat3& toFrame = {});

  Ray generate(double rasterX, double rasterY) const;
  // Camera-space coordinates (x right, y up, z toward the viewer) of a frame vector.
  Vec3 toCameraSpace(const Vec3& v) const {
    return {dot(v, m_right), dot(v, m_up), -dot(v, m_forward)};
  }
  // Distance along the view axis from the eye to a point in the frame.
  double viewDepth(const Vec3& p) const { return dot(p - m_eye, m_forward); }
  const Vec3& eye() const { return m_eye; }
  // For an orthographic camera: true when no ray from the raster rectangle [x0, x1] x [y0, y1]
  // comes within `radius` (times 1 + 1e-6) of the origin, the point the camera looks at; a
  // perspective camera always gives false.
  bool rectangleMissesSphere(double x0, double x1, double y0, double y1, double radius) const;
  const Vec3& forward() const { return m_forward; }

 private:
  Projection m_projection;
  int m_width, m_height;
  double m_halfHeight;  // ortho: object units; perspective: tan(fov/2)
  double m_halfWidth;
  Vec3 m_eye, m_forward, m_right, m_up;
};

}  // namespace apparatus::renderer
