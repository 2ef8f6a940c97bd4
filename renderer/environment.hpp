// Distant lighting from an equirectangular (latitude-longitude) radiance map, importance
// sampled with a piecewise-constant 2D distribution.
//
// Map frame: +y is up. A unit direction d maps to
//   u = 0.5 + atan2(d.x, -d.z) / (2 pi),   v = acos(d.y) / pi,
// so the centre of the image (u = 0.5, v = 0.5) is the horizon in direction -z (what a camera
// on +z looking toward -z sees behind the object), the top row is the zenith, and u grows to
// the viewer's right. Radiance is bilinearly interpolated between pixel centres, wrapping in u.
//
// Units: the map holds linear scene-referred radiance (relative units; a uniform map of 1 lights
// an albedo-1 Lambertian surface to radiance 1). Negative and non-finite pixels (DWAB
// compression leaves a few slightly negative values in real probes) are clamped to 0 on load;
// clampedPixels() counts them.
//
// Sampling: the distribution's weight for pixel (i, j) is the luminance of the pixel's mean
// bilinear radiance ([1 6 1]/8 in each direction) times sin(theta) at the row's centre, so it
// is positive wherever the interpolated radiance is; the solid-angle pdf of direction d is
// p(u, v) / (2 pi^2 sin theta).
#pragma once

#include "core/image.hpp"
#include "core/vec.hpp"
#include "renderer/distribution.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

namespace apparatus::renderer {

using core::Rgb;
using core::Vec3;

class EnvironmentLight {
 public:
  // image: R, G, B (or Y) channels of linear radiance, scaled by `intensity` (>= 0).
  EnvironmentLight(const core::Image& image, double intensity, const std::string& source = {});

  // Reads an EXR light probe. A missing or unreadable file is Error("renderer.environment")
  // naming the file.
  static EnvironmentLight load(const std::filesystem::path& path, double intensity);

  // All directions in the map frame, unit length.
  Rgb eval(const Vec3& dir) const;
  struct Sample {
    Vec3 dir;
    Rgb radiance;
    double pdf = 0;  // solid angle
  };
  std::optional<Sample> sample(double u1, double u2) const;
  // The same sample in two steps: the direction and its pdf first, the radiance only when the
  // caller still needs it (a light sample below the surface or outside the BSDF's support
  // does not). sampleDirection(u1, u2) then radiance() gives exactly what sample(u1, u2) gives.
  struct DirectionSample {
    Vec3 dir;
    double pdf = 0;    // solid angle
    double u = 0, v = 0;  // map coordinates
  };
  std::optional<DirectionSample> sampleDirection(double u1, double u2) const;
  // sampleDirection(u1[k], u2[k]) for k < count: ok[k] says whether there is a sample, out[k]
  // holds it, bit for bit. With AVX2, four samples at a time run side by side in vector
  // registers; a light sample alone waits most of its time on its own chain of dependent
  // loads, divisions and polynomial steps.
  void sampleDirections(const double* u1, const double* u2, std::size_t count, DirectionSample* out,
                        bool* ok, SimdLanes lanes = SimdLanes::Auto) const;
  Rgb radiance(const DirectionSample& s) const { return lookup(s.u, s.v); }
  // The interpolated radiance at map coordinates (u, v).
  Rgb radianceAt(double u, double v) const { return lookup(u, v); }
  double pdf(const Vec3& dir) const;
  // eval and pdf together (one direction-to-texture conversion).
  Rgb evalWithPdf(const Vec3& dir, double& pdf) const;
  bool canSample() const { return m_distribution.integral() > 0; }

  int width() const { return m_width; }
  int height() const { return m_height; }
  int clampedPixels() const { return m_clampedPixels; }
  // A 64-bit FNV-1a hash of the (clamped, scaled) radiance: equal for equal probes.
  std::uint64_t fingerprint() const { return m_fingerprint; }
  // Mean radiance over the sphere (solid-angle weighted).
  Rgb meanRadiance() const { return m_mean; }

  // The map coordinates of unit direction dir; the second form also gives sin θ (θ = π v).
  static void directionToUv(const Vec3& dir, double& u, double& v);
  static void directionToUv(const Vec3& dir, double& u, double& v, double& sinTheta);
  static Vec3 uvToDirection(double u, double v);
  // The same, also giving sin θ (θ = π v).
  static Vec3 uvToDirection(double u, double v, double& sinTheta);

 private:
  Rgb texel(int x, int y) const;
  Rgb lookup(double u, double v) const;
  // The solid-angle density of the direction at map coordinates (u, v) with sin θ = sinTheta:
  // pdf() and evalWithPdf() share it, and sampleDirection() reports the same expression.
  double densityAt(double u, double v, double sinTheta) const;
  static double solidAngleDensity(double uvDensity, double sinTheta) {
    return uvDensity / (2 * core::kPi * core::kPi * sinTheta);
  }

  int m_width = 0, m_height = 0;
  std::vector<float> m_rgb;  // interleaved
  Distribution2D m_distribution;
  int m_clampedPixels = 0;
  std::uint64_t m_fingerprint = 0;
  Rgb m_mean;
};

}  // namespace apparatus::renderer
