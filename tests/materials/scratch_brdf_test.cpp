// The 3D scratch BRDF of seed eq. 3.11-3.12 built from a simulated table: the flat profile as a
// mirror, the widened cone's normalisation, directional albedo <= 1, reciprocity, the V-groove's
// analytic directions, and a chi-square test of its sampler in Kajiya's coordinates.
#include "materials/scratch_brdf.hpp"

#include "core/rng.hpp"
#include "materials/fresnel.hpp"
#include "sampling_chi2.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus;
using namespace apparatus::materials;
using core::kPi;

namespace {

ScratchTable table(const ScratchProfile& p, double eta = 0.145, double k = 3.19, int n = 48,
                   int rays = 1024) {
  ScratchSimulationSettings s;
  s.resolution = n;
  s.raysPerBin = rays;
  s.eta = eta;
  s.k = k;
  return simulateScratchTable(p, s);
}

// Directional albedo ∫ f cos(theta_i) dw_i by quadrature in Kajiya's coordinates
// (dw = cos(theta) dtheta dphi), resolving the cone finely around theta_i = -theta_o.
double albedoQuadrature(const ScratchBrdf& brdf, const Vec3& wo, int phiSteps = 1000,
                        int thetaSteps = 60) {
  const double thetaO = kajiyaTheta(wo), w = brdf.cone().halfWidth();
  const double lo = std::max(-kPi / 2, -thetaO - w), hi = std::min(kPi / 2, -thetaO + w);
  double sum = 0;
  for (int a = 0; a < thetaSteps; ++a) {
    const double theta = lo + (a + 0.5) * (hi - lo) / thetaSteps;
    for (int b = 0; b < phiSteps; ++b) {
      const double phi = -kPi / 2 + (b + 0.5) * kPi / phiSteps;
      const Vec3 wi = fromKajiya(theta, phi);
      sum += brdf.eval(wo, wi) * wi.z * std::cos(theta);
    }
  }
  return sum * (hi - lo) / thetaSteps * kPi / phiSteps;
}

double albedoSampled(const ScratchBrdf& brdf, const Vec3& wo, int n = 200) {
  core::Pcg32 rng(5, 9);
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      auto s = brdf.sample(wo, (i + rng.nextDouble()) / n, (j + rng.nextDouble()) / n);
      if (s) sum += s->value * s->wi.z / s->pdf;
    }
  return sum / (double(n) * n);
}

}  // namespace

TEST_CASE("the cone kernel's normalisation keeps the elevation factor at or below one",
          "[scratch]") {
  for (double w : {0.01, 0.05, 0.2}) {
    const ConeKernel cone(w);
    // ∫ K(theta_i + theta_o) / c(theta_o) cos(theta_i) dtheta_i / cos(theta_o): 1 away from the
    // poles, at most 1 near them (the cone is cut at theta = ±pi/2).
    for (double thetaO :
         {0.0, 0.3, -0.9, 1.2, kPi / 2 - w, kPi / 2 - 0.5 * w, kPi / 2 - 0.05 * w}) {
      double sum = 0;
      const int steps = 20000;
      for (int i = 0; i < steps; ++i) {
        const double eps = -w + (i + 0.5) * 2 * w / steps;
        const double thetaI = eps - thetaO;
        if (std::abs(thetaI) >= kPi / 2) continue;
        sum += cone.value(eps) * std::cos(thetaI);
      }
      sum *= 2 * w / steps * cone.inverseNorm(thetaO) / std::cos(thetaO);
      INFO("w " << w << ", theta_o " << thetaO);
      CHECK(sum <= 1 + 2e-3);
      if (std::abs(thetaO) <= kPi / 2 - w) CHECK(sum == Approx(1).epsilon(1e-4));
    }
    // Sampling eps follows K.
    core::Pcg32 rng(3, 1);
    double mean = 0, meanAbs = 0;
    for (int i = 0; i < 100000; ++i) {
      const double e = cone.sample(rng.nextDouble());
      REQUIRE(std::abs(e) <= w);
      mean += e;
      meanAbs += std::abs(e);
    }
    CHECK(mean / 100000 == Approx(0).margin(0.01 * w));
    CHECK(meanAbs / 100000 == Approx(w / 3).epsilon(0.01));  // E|eps| of a tent is w / 3
  }
}

TEST_CASE("a flat profile's scratch BRDF is a mirror", "[scratch]") {
  const ScratchTable t = table(flatProfile(20), 0.958, 6.69, 48, 256);
  const ScratchBrdf brdf(t, 0.02);
  const double delta = kPi / t.resolution;
  for (auto [thetaO, phiO] : {std::pair{0.0, 0.2}, {0.4, -0.5}, {-0.7, 0.9}, {0.2, 0.0}}) {
    const Vec3 wo = fromKajiya(thetaO, phiO);
    // Every sampled direction is the mirror direction (theta_i = -theta_o, phi_i = -phi_o) up
    // to the cone's half-width and the table's interpolation across one bin.
    core::Pcg32 rng(7, 2);
    for (int i = 0; i < 2000; ++i) {
      auto s = brdf.sample(wo, rng.nextDouble(), rng.nextDouble());
      REQUIRE(s);
      CHECK(std::abs(kajiyaTheta(s->wi) + thetaO) < 0.02);
      // Bilinear interpolation blends the two table rows around phi_o, each spread over one
      // bin either side of its node: the mirror is blurred by up to two bins.
      CHECK(std::abs(kajiyaPhi(s->wi) + phiO) < 2 * delta);
    }
    // Its albedo is the metal's Fresnel reflectance at the angle of incidence: eq. 3.12 moves
    // from rho_0 (F at the 2D angle) toward the mirror as |theta| grows, and with one bounce the
    // 3D incidence is cos(theta) cos(phi) = wo.z.
    INFO("theta_o " << thetaO << ", phi_o " << phiO);
    const double albedo = albedoQuadrature(brdf, wo);
    CHECK(albedo == Approx(fresnelConductor(wo.z, 0.958, 6.69)).epsilon(0.02));
    CHECK(albedoSampled(brdf, wo) == Approx(albedo).epsilon(0.01));
  }
}

TEST_CASE("scratch BRDFs reflect at most what they receive", "[scratch]") {
  for (const ScratchProfile& p : {vGrooveProfile(20, 5), vGrooveProfile(20, 20),
                                  roundedProfile(20, 8), gaussianProfile(20, 12)}) {
    // A perfect mirror metal (k large: F = 1 at every bounce) keeps all the energy that enters
    // the groove; silver loses some at each bounce.
    const ScratchBrdf mirror(table(p, 1, 1e4), 0.03);
    const ScratchBrdf silver(table(p), 0.03);
    for (auto [thetaO, phiO] :
         {std::pair{0.0, 0.0}, {0.5, 0.3}, {-1.0, -0.8}, {1.3, 1.2}, {0.1, -1.4}}) {
      const Vec3 wo = fromKajiya(thetaO, phiO);
      INFO(p.name << ", theta_o " << thetaO << ", phi_o " << phiO);
      const double am = albedoQuadrature(mirror, wo), as = albedoQuadrature(silver, wo);
      CHECK(am <= 1.0 + 1e-3);
      CHECK(as <= am + 1e-6);
      CHECK(as >= 0.7 * am);  // silver reflects more than 94 % at every bounce
      // Away from the grazing bins, mirror walls lose almost nothing.
      if (std::abs(phiO) < 1.2) CHECK(am >= 0.97);
      CHECK(albedoSampled(silver, wo) == Approx(as).epsilon(0.01));
    }
  }
}

TEST_CASE("scratch BRDFs are reciprocal", "[scratch]") {
  const ScratchBrdf brdf(table(profileFromPolyline({0, 3, 8, 20}, {0, -6, -4, 0}, "lopsided")),
                         0.05);
  core::Pcg32 rng(11, 4);
  int nonZero = 0;
  for (int i = 0; i < 20000; ++i) {
    const double thetaO = (rng.nextDouble() - 0.5) * 3, phiO = (rng.nextDouble() - 0.5) * 3;
    // Pairs on or near the cone, where f is not zero.
    const double thetaI = -thetaO + (rng.nextDouble() - 0.5) * 0.1,
                 phiI = (rng.nextDouble() - 0.5) * 3;
    const Vec3 a = fromKajiya(thetaO, phiO), b = fromKajiya(thetaI, phiI);
    const double fab = brdf.eval(a, b), fba = brdf.eval(b, a);
    if (fab > 0) ++nonZero;
    REQUIRE(fab == Approx(fba).epsilon(1e-9).margin(1e-300));
  }
  CHECK(nonZero > 2000);
}

TEST_CASE("a shallow V-groove reflects normal incidence at twice its wall slope", "[scratch]") {
  // Walls at beta = atan(2 d / w) = 26.57 degrees. A ray straight down meets one wall and leaves
  // at ±2 beta (53.13 degrees), steeper than the other wall, so it escapes after one bounce.
  // Odd resolution: bin 16 of 33 is centred on phi = 0.
  const ScratchTable t = table(vGrooveProfile(20, 5), 0.145, 3.19, 33, 4096);
  const int n = t.resolution, j = n / 2;
  const double beta = std::atan(0.5), delta = t.binWidth();
  double total = 0, plus = 0, minus = 0;
  for (int k = 0; k < n; ++k) {
    const double v = t.at(t.mirror, j, k);
    total += v;
    const double lo = -kPi / 2 + k * delta, hi = lo + delta;
    // Entering in [-Δ/2, Δ/2] leaves in [±2 beta - Δ/2, ±2 beta + Δ/2].
    if (hi > 2 * beta - delta / 2 && lo < 2 * beta + delta / 2) plus += v;
    if (hi > -2 * beta - delta / 2 && lo < -2 * beta + delta / 2) minus += v;
    CHECK(t.at(t.mirrorByOrder[1], j, k) == 0);
    CHECK(t.at(t.mirrorByOrder[2], j, k) == 0);
  }
  CHECK((plus + minus) / total == Approx(1).epsilon(1e-6));
  CHECK(plus / minus == Approx(1).epsilon(0.01));

  // A right-angled V-groove is a 2D corner reflector: at normal incidence every ray meets both
  // walls and returns the way it came, so in 3D the light comes from the view's own cone
  // direction phi_i = phi_o.
  const ScratchBrdf corner(table(vGrooveProfile(20, 10), 0.145, 3.19, 33, 2048), 0.02);
  // Rays that meet a wall close to its top edge leave almost horizontally over the other one
  // (about 1 % of them here): they come back at grazing phi.
  const Vec3 wo = fromKajiya(0.6, 0.0);
  core::Pcg32 rng(2, 8);
  int back = 0;
  const int count = 4000;
  for (int i = 0; i < count; ++i) {
    auto s = corner.sample(wo, rng.nextDouble(), rng.nextDouble());
    REQUIRE(s);
    CHECK(std::abs(kajiyaTheta(s->wi) + 0.6) < 0.02);
    const double phi = std::abs(kajiyaPhi(s->wi));
    if (phi < 2 * delta)
      ++back;
    else
      CHECK(phi > kPi / 2 - 2 * delta);
  }
  CHECK(double(back) / count > 0.97);
}

TEST_CASE("scratch BRDF sampling matches its pdf (chi-square)", "[scratch]") {
  // Histogram of sampled (theta_i, phi_i) over a grid in Kajiya's coordinates, fine across the
  // cone, against the pdf integrated over each cell (solid angle: dw = cos(theta) dtheta dphi).
  for (const ScratchProfile& p : {vGrooveProfile(20, 12), roundedProfile(20, 6),
                                  profileFromPolyline({0, 3, 8, 20}, {0, -6, -4, 0}, "lopsided")}) {
    const ScratchBrdf brdf(table(p, 0.145, 3.19, 32, 512), 0.05);
    for (auto [thetaO, phiO] : {std::pair{0.3, 0.1}, {-1.1, 0.9}, {0.0, -1.3}}) {
      INFO(p.name << ", theta_o " << thetaO << ", phi_o " << phiO);
      const Vec3 wo = fromKajiya(thetaO, phiO);
      const double w = brdf.cone().halfWidth();
      const int thetaBins = 10, phiBins = 40, samples = 200000;
      const double t0 = -thetaO - w, t1 = -thetaO + w;
      std::vector<double> observed(std::size_t(thetaBins * phiBins) + 1, 0.0);
      core::Pcg32 rng(13, 6);
      for (int i = 0; i < samples; ++i) {
        auto s = brdf.sample(wo, rng.nextDouble(), rng.nextDouble());
        if (!s) {
          observed.back() += 1;
          continue;
        }
        const double th = kajiyaTheta(s->wi), ph = kajiyaPhi(s->wi);
        const int a = std::clamp(int((th - t0) / (t1 - t0) * thetaBins), 0, thetaBins - 1);
        const int b = std::clamp(int((ph + kPi / 2) / kPi * phiBins), 0, phiBins - 1);
        if (th < t0 || th > t1) {
          observed.back() += 1;
          continue;
        }
        observed[std::size_t(a * phiBins + b)] += 1;
      }
      std::vector<double> expected(observed.size(), 0.0);
      double inGrid = 0;
      const int sub = 12;
      for (int a = 0; a < thetaBins; ++a)
        for (int b = 0; b < phiBins; ++b) {
          double e = 0;
          for (int x = 0; x < sub; ++x)
            for (int y = 0; y < sub; ++y) {
              const double th = t0 + (a + (x + 0.5) / sub) * (t1 - t0) / thetaBins;
              const double ph = -kPi / 2 + (b + (y + 0.5) / sub) * kPi / phiBins;
              if (std::abs(th) >= kPi / 2) continue;
              e += brdf.pdf(wo, fromKajiya(th, ph)) * std::cos(th);
            }
          e *= (t1 - t0) / thetaBins / sub * kPi / phiBins / sub * samples;
          expected[std::size_t(a * phiBins + b)] = e;
          inGrid += e;
        }
      expected.back() = std::max(0.0, samples - inGrid);
      double chi2 = 0, pooledE = 0, pooledO = 0;
      int cells = 0;
      for (std::size_t c = 0; c < expected.size(); ++c) {
        if (expected[c] < 5) {
          pooledE += expected[c];
          pooledO += observed[c];
          continue;
        }
        chi2 += (observed[c] - expected[c]) * (observed[c] - expected[c]) / expected[c];
        ++cells;
      }
      if (pooledE >= 5) {
        chi2 += (pooledO - pooledE) * (pooledO - pooledE) / pooledE;
        ++cells;
      } else {
        CHECK(pooledO < 20);
      }
      const double pValue = test::upperIncompleteGammaQ(0.5 * (cells - 1), 0.5 * chi2);
      INFO("chi2 " << chi2 << ", cells " << cells << ", p " << pValue);
      CHECK(cells > 50);
      CHECK(pValue > 1e-4);
    }
  }
}
