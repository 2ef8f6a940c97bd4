// The 2D light-transport simulation of one scratch (seed section 3.2.2, Fig. 3.25a, eq. 3.12).
//
// A straight scratch is its profile extruded along the scratch direction u. A mirror reflection
// off any wall keeps the direction's component along u, so a path inside the scratch projects
// onto the cross-section plane (across v, normal n) as a 2D path, and its outgoing directions
// lie on Kajiya's cone around u. The simulation traces that 2D path: rays enter the groove's
// opening (the segment z = 0, |x| <= 1/2 in widths), bounce off the profile polyline with all
// inter-reflections (or only the first bounce, see `interreflections`) and leave through the
// opening again.
//
// 2D angles: a direction is phi = atan2(w.v, w.n) in (-pi/2, pi/2), the angle from the normal
// in the cross-section plane (seed eq. 3.11). The table has `resolution` equal bins over that
// range. With the ray entering in direction bin j (the renderer's view direction phi_o) and
// leaving in bin k (the light direction phi_i), the simulation estimates the energy exchange
//   E_jk = ∫_{bin j} ∫_{bin k} cos(phi_o) P(phi_i | phi_o) dphi_i dphi_o
// for rays entering uniformly over the opening, P being the fraction of the energy that
// leaves toward phi_i. Each channel is stored as the transfer density tau_jk = E_jk / Δ²
// (Δ the bin width); by reciprocity E_jk = E_kj, and since no energy is created
// Σ_k tau_jk Δ <= mean of cos(phi) over bin j. tau relates to the 2D BRDF f2 of the seed by
// tau = f2 cos(phi_o) cos(phi_i).
//
// Channels (seed Fig. 3.25b):
//   mirror   rho_m: every bounce a perfect mirror.
//   fresnel  rho_0: every bounce weighted by the metal's Fresnel reflectance at the 3D incidence
//            of a direction perpendicular to the scratch (theta = 0), i.e. at the 2D angle.
//   gamma    the exponent of R_gamma(theta) = (2|theta|/pi)^gamma in eq. 3.12, fitted per cell:
//            the same paths are also weighted with Fresnel at theta = 15, 30, 45, 60, 75 and
//            85 degrees (cos of the 3D incidence = cos(theta) * cos of the 2D incidence), and
//            gamma in [0.05, 50] minimises sum (tau_0 + R_gamma(theta) (tau_m - tau_0) -
//            tau_theta)^2 over them. (Metals reflect slightly less at middle incidences than at
//            normal incidence, so tau_theta can fall below tau_0 where no R_gamma >= 0 follows
//            it; the fit then keeps R_gamma small there.) Cells where tau_m and tau_0 agree (no
//            bounce, or Fresnel = 1) get gamma = 1.
//
// Sampling: in each entry bin, `raysPerBin` rays from a Hammersley set over (position on the
// opening, direction within the bin with density ∝ cos phi, shifted by half a step so that no
// ray runs along a bin edge): deterministic, so a table is
// the same on every machine. Paths longer than `maxBounces` are dropped and counted.
#pragma once

#include "materials/scratch_profile.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace apparatus::materials {

struct ScratchSimulationSettings {
  int resolution = 128;   // bins per angle, [8, 1024]
  int raysPerBin = 4096;  // rays entering each bin, [16, 1 << 20]
  double eta = 0.145;     // complex index of refraction of the metal (Fresnel, see fresnel.hpp)
  double k = 3.19;
  bool interreflections = true;  // false: single scattering only (the NDF-only comparison)
  int maxBounces = 100;
};

struct ScratchTable {
  int resolution = 0;
  // Row-major [j * resolution + k]: j the entry (view) bin, k the exit (light) bin.
  std::vector<float> mirror;   // tau with mirror bounces (rho_m)
  std::vector<float> fresnel;  // tau with Fresnel at theta = 0 (rho_0)
  std::vector<float> gamma;    // exponent of R_gamma
  // Diagnostics, not cached: the mirror channel split by the number of bounces (1, 2, >= 3),
  // as coloured in the seed's Fig. 3.26; and the fraction of the entering energy lost to
  // paths cut at maxBounces.
  std::array<std::vector<float>, 3> mirrorByOrder;
  double lostFraction = 0;

  double binWidth() const;        // Δ = pi / resolution
  double binCentre(int j) const;  // phi of the centre of bin j
  float at(const std::vector<float>& channel, int j, int k) const {
    return channel[std::size_t(j) * std::size_t(resolution) + std::size_t(k)];
  }
};

// Throws core::Error("material.bad-parameter") for settings out of range.
ScratchTable simulateScratchTable(const ScratchProfile& profile,
                                  const ScratchSimulationSettings& settings);

// One 2D ray through the profile, for tests and figures: enters the opening at x (widths, in
// [-1/2, 1/2]) from direction phi (radians); returns the exit angle and the 2D cosines of the
// bounces, or nothing if the path was cut at maxBounces.
struct ScratchPath {
  double exitPhi = 0;
  std::vector<double> bounceCosines;
};
bool traceScratchPath(const ScratchProfile& profile, double x, double phi, int maxBounces,
                      ScratchPath& out);

}  // namespace apparatus::materials
