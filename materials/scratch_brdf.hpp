// The BRDF of one straight scratch, from its simulated table (seed eq. 3.11 and 3.12).
//
// Directions are given in the scratch frame: +x along the scratch (u), +y across it (v), +z the
// surface normal. Kajiya's parametrisation (seed eq. 3.11):
//   theta = asin(w.x)              elevation out of the cross-section plane, [-pi/2, pi/2]
//   phi   = atan2(w.y, w.z)        angle in the cross-section plane, (-pi/2, pi/2)
// A mirror wall keeps w.x of the travel direction, so light from wi leaves on the cone
// theta_o = -theta_i (the seed writes the cone as delta(theta_i - theta_o) with theta_i
// measured along the light's travel direction).
//
// The cone's delta. Under environment lighting a delta would leave light sampling useless
// and give MIS nothing to weigh, so the cone is widened into a narrow tent kernel
//   K(eps) = (w - |eps|) / w²,  eps = theta_i + theta_o,  |eps| < w  (w: cone half-width)
// which stands for the slight waviness of real scratches along their length. With it the BRDF
// is an ordinary function and both strategies (BSDF and probe sampling) see it:
//   f(wo, wi) = K^(theta_o, theta_i) · tau_s(phi_o, phi_i) / (cos_o cos_i)
//   tau_s = lerp(tau_0, tau_m, R_gamma(theta)),  R_gamma = (2 theta / pi)^gamma  (eq. 3.12)
// with cos_o = wo.z, cos_i = wi.z, theta = (|theta_o| + |theta_i|) / 2 (symmetric, so f is
// reciprocal), and tau_m, tau_0, gamma bilinearly interpolated in (phi_o, phi_i) between bin
// centres, tau falling to 0 at phi = ±pi/2. K^ = K / max(c(theta_o), c(theta_i)) where
// c(theta) = ∫ K(theta' + theta) cos theta' dtheta' / cos theta, which makes
// ∫ f cos_i dwi = (∫ K^ cos theta_i dtheta_i / cos theta_o) (∫ tau dphi_i / cos phi_o) <= 1:
// the first factor is at most 1 by construction, the second is the 2D albedo of the table,
// at most 1 because the simulation creates no energy and cos is concave. As w -> 0 the lobe
// tends to the seed's delta(theta_i + theta_o) f2(phi_o, phi_i) / cos² theta.
//
// Sampling: phi_i from the interpolated mirror channel tau_m(phi_o, ·) (a mixture of the two
// neighbouring rows, each piecewise linear), theta_i = -theta_o + eps with eps drawn from K.
// pdf(wi) = K(eps) p(phi_i | phi_o) / cos theta_i (solid angle); it is exact for the mirror
// channel and an upper-bound proposal for the Fresnel-weighted value.
#pragma once

#include "core/vec.hpp"
#include "materials/scratch_simulation.hpp"

#include <optional>
#include <vector>

namespace apparatus::materials {

using core::Vec3;

// The widened cone: tent kernel of half-width w and its normalisation 1 / c(theta).
class ConeKernel {
 public:
  explicit ConeKernel(double halfWidthRad);
  double halfWidth() const { return m_halfWidth; }
  double value(double eps) const {
    double a = std::abs(eps);
    return a < m_halfWidth ? (m_halfWidth - a) / (m_halfWidth * m_halfWidth) : 0.0;
  }
  // 1 / c(theta); c is even in theta, constant (∫ K cos) away from the poles, and 1 / c -> 0 at
  // theta = ±pi/2.
  double inverseNorm(double theta) const;
  // eps from K for a uniform u in [0, 1).
  double sample(double u) const;

 private:
  double m_halfWidth;
  double m_interiorInverse;    // 1 / ∫ K(eps) cos eps
  std::vector<double> m_edge;  // 1 / c on [pi/2 - w, pi/2], uniform steps
};

class ScratchBrdf {
 public:
  // The table must come from simulateScratchTable (any resolution). Each channel is averaged
  // with its transpose (reciprocity; it removes the asymmetry of the table's sampling noise),
  // then balanced symmetrically so that every row again sums to the energy that entered it.
  ScratchBrdf(const ScratchTable& table, double coneHalfWidthRad);

  // f(wo, wi) (1/sr, no cosine), directions in the scratch frame. Zero below the surface.
  double eval(const Vec3& wo, const Vec3& wi) const;
  double pdf(const Vec3& wo, const Vec3& wi) const;
  struct Sample {
    Vec3 wi;
    double value = 0;
    double pdf = 0;
  };
  std::optional<Sample> sample(const Vec3& wo, double u1, double u2) const;

  // 2D albedo of the mirror channel at phi_o: ∫ tau_m(phi_o, phi) dphi / cos phi_o (<= 1).
  double mirrorAlbedo2d(double phiO) const;
  int resolution() const { return m_n; }
  const ConeKernel& cone() const { return m_cone; }

 private:
  struct Nodes {
    int a, b;  // extended node indices, 0..n+1 (0 and n+1 are the ends phi = ±pi/2)
    double wa, wb;
  };
  Nodes nodes(double phi) const;
  double nodePhi(int e) const;
  // Value of a channel at extended nodes (row re, column ce); the ends of tau are 0.
  float tau(const std::vector<float>& ch, int re, int ce) const;
  float gammaAt(int re, int ce) const;
  double interpolate(const std::vector<float>& ch, const Nodes& r, const Nodes& c) const;
  double interpolateGamma(const Nodes& r, const Nodes& c) const;
  // Piecewise-linear row distribution over phi_i for extended row re (1..n).
  double rowIntegral(int re) const { return m_rowIntegral[std::size_t(re)]; }
  double samplePhi(int re, double u) const;
  double evalKajiya(double thetaO, double phiO, double thetaI, double phiI, double cosO,
                    double cosI) const;
  double phiPdf(const Nodes& r, double phiI) const;

  int m_n;
  double m_delta;
  std::vector<float> m_mirror, m_fresnel, m_gamma;
  std::vector<double> m_rowIntegral;  // extended rows 0..n+1 (ends are 0)
  std::vector<double> m_rowCdf;       // per interior row: n + 2 entries (segments 0..n)
  ConeKernel m_cone;
};

// Kajiya coordinates of a unit direction in the scratch frame.
inline double kajiyaTheta(const Vec3& w) {
  return std::asin(std::clamp(w.x, -1.0, 1.0));
}
inline double kajiyaPhi(const Vec3& w) {
  return std::atan2(w.y, w.z);
}
inline Vec3 fromKajiya(double theta, double phi) {
  double c = std::cos(theta);
  return {std::sin(theta), c * std::sin(phi), c * std::cos(phi)};
}

}  // namespace apparatus::materials
