// The 2D scratch simulation: analytic paths, the flat profile as a mirror, energy, reciprocity,
// the anti-diagonal symmetry of symmetric profiles, and the Fresnel exponent fit of eq. 3.12.
#include "materials/scratch_simulation.hpp"

#include "core/error.hpp"
#include "core/vec.hpp"
#include "materials/fresnel.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus;
using namespace apparatus::materials;
using core::kPi;

namespace {

ScratchSimulationSettings smallSettings(int n = 32, int rays = 512) {
  ScratchSimulationSettings s;
  s.resolution = n;
  s.raysPerBin = rays;
  return s;
}

// A lopsided groove: steep left wall, gentle right wall, a kink.
ScratchProfile asymmetricProfile() {
  return profileFromPolyline({0, 3, 8, 20}, {0, -6, -4, 0}, "asymmetric");
}

// Entry bin j receives ∫_bin cos = sin(hi) - sin(lo); in density units (/Δ²) that is Δ times
// the mean of cos over the bin.
double binFlux(const ScratchTable& t, int j) {
  const double d = t.binWidth(), lo = -kPi / 2 + j * d;
  return (std::sin(lo + d) - std::sin(lo)) / (d * d);
}

double rowSum(const ScratchTable& t, const std::vector<float>& ch, int j) {
  double s = 0;
  for (int k = 0; k < t.resolution; ++k) s += t.at(ch, j, k);
  return s;
}

// Relative L1 distance between the table and its image under a map of (j, k).
template <typename Map>
double relativeAsymmetry(const ScratchTable& t, const std::vector<float>& ch, Map map) {
  double diff = 0, total = 0;
  for (int j = 0; j < t.resolution; ++j)
    for (int k = 0; k < t.resolution; ++k) {
      auto [j2, k2] = map(j, k);
      diff += std::abs(double(t.at(ch, j, k)) - t.at(ch, j2, k2));
      total += t.at(ch, j, k);
    }
  return diff / total;
}

}  // namespace

TEST_CASE("2D paths in a right-angled V-groove come back the way they came", "[scratch]") {
  // A 90-degree groove (depth = width / 2) is a corner reflector in 2D: a ray that meets both
  // walls leaves antiparallel, its two incidence angles adding up to 90 degrees; a ray that
  // meets one wall only is mirrored about that wall's normal (tilted by ±45 degrees).
  const ScratchProfile corner = vGrooveProfile(20, 10);
  int twice = 0, once = 0;
  for (double x : {-0.45, -0.3, -0.1, 0.05, 0.2, 0.4})
    for (double phiDeg : {0.0, 10.0, -25.0, 40.0}) {
      const double phi = phiDeg * kPi / 180;
      ScratchPath path;
      REQUIRE(traceScratchPath(corner, x, phi, 10, path));
      REQUIRE(path.bounceCosines.size() >= 1);
      REQUIRE(path.bounceCosines.size() <= 2);
      if (path.bounceCosines.size() == 2) {
        ++twice;
        CHECK(path.exitPhi == Approx(phi).margin(1e-9));
        CHECK(std::acos(path.bounceCosines[0]) + std::acos(path.bounceCosines[1]) ==
              Approx(kPi / 2).margin(1e-9));
      } else {
        ++once;
        const double a = -kPi / 2 - phi, b = kPi / 2 - phi;  // 2 (±45°) - phi
        CHECK((std::abs(path.exitPhi - a) < 1e-9 || std::abs(path.exitPhi - b) < 1e-9));
      }
    }
  CHECK(twice > 0);
  CHECK(once > 0);
  // A ray entering straight down on a flat bottom goes straight up after one bounce.
  ScratchPath flat;
  REQUIRE(traceScratchPath(flatProfile(20), 0.1, 0.3, 10, flat));
  CHECK(flat.bounceCosines.size() == 1);
  CHECK(flat.exitPhi == Approx(-0.3).margin(1e-12));
}

TEST_CASE("a flat profile gives a mirror table", "[scratch]") {
  ScratchSimulationSettings s = smallSettings();
  s.eta = 0.958;  // aluminium
  s.k = 6.69;
  const ScratchTable t = simulateScratchTable(flatProfile(20), s);
  const int n = t.resolution;
  CHECK(t.lostFraction == 0);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < n; ++k) {
      if (k == n - 1 - j) continue;
      REQUIRE(t.at(t.mirror, j, k) == 0);
      REQUIRE(t.at(t.fresnel, j, k) == 0);
    }
  for (int j = 0; j < n; ++j) {
    const int k = n - 1 - j;
    // All the energy entering bin j leaves in the mirrored bin, once reflected.
    CHECK(t.at(t.mirror, j, k) == Approx(binFlux(t, j)).epsilon(1e-5));
    CHECK(t.at(t.mirrorByOrder[0], j, k) == Approx(t.at(t.mirror, j, k)));
    // Fresnel at theta = 0 is the metal's reflectance at the 2D angle of incidence, averaged
    // over the bin with the weight cos(phi) of the entering flux (midpoint rule).
    const double lo = -kPi / 2 + j * t.binWidth();
    double fSum = 0, wSum = 0;
    for (int m = 0; m < 1000; ++m) {
      const double phi = lo + (m + 0.5) * t.binWidth() / 1000;
      fSum += fresnelConductor(std::cos(phi), s.eta, s.k) * std::cos(phi);
      wSum += std::cos(phi);
    }
    CHECK(t.at(t.fresnel, j, k) / t.at(t.mirror, j, k) == Approx(fSum / wSum).epsilon(1e-3));
  }
}

TEST_CASE("scratch tables conserve energy", "[scratch]") {
  for (const ScratchProfile& p :
       {vGrooveProfile(20, 6), vGrooveProfile(20, 30), roundedProfile(20, 8),
        gaussianProfile(20, 12), asymmetricProfile()}) {
    INFO(p.name);
    const ScratchTable t = simulateScratchTable(p, smallSettings());
    CHECK(t.lostFraction < 1e-3);
    for (int j = 0; j < t.resolution; ++j) {
      const double flux = binFlux(t, j);
      // Mirror walls lose nothing: what enters bin j leaves somewhere.
      CHECK(rowSum(t, t.mirror, j) <= flux * (1 + 1e-5));
      CHECK(rowSum(t, t.mirror, j) >= flux * (1 - 1e-3) - 1e-9);
      // Fresnel absorbs a part at each bounce; the three bounce orders add up.
      CHECK(rowSum(t, t.fresnel, j) < rowSum(t, t.mirror, j));
      CHECK(rowSum(t, t.mirrorByOrder[0], j) + rowSum(t, t.mirrorByOrder[1], j) +
                rowSum(t, t.mirrorByOrder[2], j) ==
            Approx(rowSum(t, t.mirror, j)).epsilon(1e-5));
    }
  }
}

TEST_CASE("scratch tables obey reciprocity", "[scratch]") {
  auto transpose = [](int j, int k) { return std::pair{k, j}; };
  for (const ScratchProfile& p : {vGrooveProfile(20, 6), roundedProfile(20, 8),
                                  gaussianProfile(20, 12), asymmetricProfile()}) {
    INFO(p.name);
    const ScratchTable t = simulateScratchTable(p, smallSettings(32, 8192));
    CHECK(relativeAsymmetry(t, t.mirror, transpose) < 0.03);
    CHECK(relativeAsymmetry(t, t.fresnel, transpose) < 0.03);
  }
}

TEST_CASE("a symmetric profile gives a table symmetric about the anti-diagonal", "[scratch]") {
  auto antiTranspose = [](int n) {
    return [n](int j, int k) { return std::pair{n - 1 - k, n - 1 - j}; };
  };
  for (const ScratchProfile& p :
       {vGrooveProfile(20, 6), roundedProfile(20, 8), gaussianProfile(20, 12)}) {
    INFO(p.name);
    const ScratchTable t = simulateScratchTable(p, smallSettings(32, 8192));
    CHECK(relativeAsymmetry(t, t.mirror, antiTranspose(t.resolution)) < 0.03);
    CHECK(relativeAsymmetry(t, t.fresnel, antiTranspose(t.resolution)) < 0.03);
  }
  // The lopsided profile is not, so the measure can tell.
  const ScratchTable t = simulateScratchTable(asymmetricProfile(), smallSettings(32, 2048));
  CHECK(relativeAsymmetry(t, t.mirror, antiTranspose(t.resolution)) > 0.2);
}

namespace {

struct LerpErrors {
  double model = 0, zero = 0, mirror = 0;  // relative L1 errors of eq. 3.12, rho_0, rho_m
};

// Ground truth at elevation theta: the same paths weighted with Fresnel at the 3D incidence
// cos(theta) * (2D cosine), traced anew with other directions (a golden-ratio sequence), so a
// part of each error is sampling noise.
LerpErrors lerpErrors(const ScratchProfile& p, const ScratchSimulationSettings& s,
                      const ScratchTable& t, double theta) {
  const int n = t.resolution;
  const double delta = t.binWidth();
  double model = 0, zero = 0, mirror = 0, total = 0;
  for (int j = 0; j < n; ++j) {
    std::vector<double> truth(std::size_t(n), 0.0);
    const double lo = -kPi / 2 + j * delta, hi = lo + delta;
    for (int r = 0; r < s.raysPerBin; ++r) {
      const double x = (r + 0.5) / s.raysPerBin - 0.5;
      const double u = std::fmod((r * 0.6180339887498949) + 0.25, 1.0);
      const double phi = std::asin(std::sin(lo) + (std::sin(hi) - std::sin(lo)) * u);
      ScratchPath path;
      if (!traceScratchPath(p, x, phi, s.maxBounces, path)) continue;
      double w = (std::sin(hi) - std::sin(lo)) / s.raysPerBin / (delta * delta);
      for (double c : path.bounceCosines) w *= fresnelConductor(std::cos(theta) * c, s.eta, s.k);
      int k = std::clamp(int(std::floor((path.exitPhi + kPi / 2) / delta)), 0, n - 1);
      truth[std::size_t(k)] += w;
    }
    for (int k = 0; k < n; ++k) {
      const double tm = t.at(t.mirror, j, k), t0 = t.at(t.fresnel, j, k);
      const double blend = std::pow(2 * theta / kPi, t.at(t.gamma, j, k));
      const double want = truth[std::size_t(k)];
      model += std::abs(t0 + blend * (tm - t0) - want);
      zero += std::abs(t0 - want);
      mirror += std::abs(tm - want);
      total += want;
    }
  }
  return {model / total, zero / total, mirror / total};
}

}  // namespace

TEST_CASE("the Fresnel exponent interpolates the simulation at other elevations", "[scratch]") {
  // Elevations outside the fit set (15, 30, ..., 85 degrees).
  const ScratchProfile p = vGrooveProfile(20, 12);
  SECTION("a dielectric, whose reflectance rises monotonically toward grazing") {
    ScratchSimulationSettings s = smallSettings(24, 1024);
    s.eta = 1.5;
    s.k = 0;
    const ScratchTable t = simulateScratchTable(p, s);
    for (double thetaDeg : {52.5, 67.5, 80.0}) {
      const LerpErrors e = lerpErrors(p, s, t, thetaDeg * kPi / 180);
      INFO("theta " << thetaDeg << ": eq. 3.12 " << e.model << ", rho_0 alone " << e.zero
                    << ", rho_m alone " << e.mirror);
      // The power law R_gamma is an approximation (measured: 17 %, 7 % and 18 % at these
      // elevations), still several times closer than either channel alone.
      CHECK(e.model < 0.25);
      CHECK(e.model < 0.4 * std::min(e.zero, e.mirror));
    }
  }
  SECTION("a metal, whose reflectance dips below its normal value before grazing") {
    // Aluminium: F falls from 0.921 at normal incidence to about 0.87 near 80 degrees before
    // rising to 1. eq. 3.12 moves only from rho_0 toward rho_m, so where the truth lies below
    // rho_0 the best fit stays at rho_0: the model error is that dip (docs/scratches.md).
    ScratchSimulationSettings s = smallSettings(24, 1024);
    s.eta = 0.958;
    s.k = 6.69;
    const ScratchTable t = simulateScratchTable(p, s);
    for (double thetaDeg : {52.5, 67.5, 80.0}) {
      const LerpErrors e = lerpErrors(p, s, t, thetaDeg * kPi / 180);
      INFO("theta " << thetaDeg << ": eq. 3.12 " << e.model << ", rho_0 alone " << e.zero
                    << ", rho_m alone " << e.mirror);
      CHECK(e.model < 0.1);
      CHECK(e.model <= e.zero * (1 + 1e-3));
      CHECK(e.model < 0.5 * e.mirror);
    }
    for (float g : t.gamma) {
      REQUIRE(g >= 0.05f);
      REQUIRE(g <= 50.0f);
    }
  }
}

TEST_CASE("single scattering loses the light of inter-reflections", "[scratch]") {
  ScratchSimulationSettings s = smallSettings();
  const ScratchProfile p = vGrooveProfile(20, 12);
  const ScratchTable all = simulateScratchTable(p, s);
  s.interreflections = false;
  const ScratchTable single = simulateScratchTable(p, s);
  double sumAll = 0, sumSingle = 0;
  for (std::size_t c = 0; c < all.mirror.size(); ++c) {
    sumAll += all.mirror[c];
    sumSingle += single.mirror[c];
    // Single scattering is the first-order part of the full simulation.
    REQUIRE(single.mirror[c] == Approx(all.mirrorByOrder[0][c]).margin(1e-6));
  }
  CHECK(sumSingle < 0.8 * sumAll);
  CHECK_THROWS_AS(simulateScratchTable(p, smallSettings(4)), core::Error);
}
