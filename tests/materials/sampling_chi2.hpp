// Chi-square test of a Bsdf's sampler against its pdf (the Mitsuba way): draw many wi for one
// wo, histogram them over a grid of directions around the mirror direction, integrate pdf()
// over every cell for the expected counts, pool cells with few expected samples and compare.
// Directions outside the grid and draws that returned no sample share one extra cell whose
// expectation is what the grid does not account for, so a pdf that is too large or too small
// overall is caught too.
#pragma once

#include "core/rng.hpp"
#include "materials/bsdf.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace apparatus::test {

// Regularised upper incomplete gamma function Q(a, x) (series below a + 1, Lentz's continued
// fraction above), enough for chi-square p-values.
inline double upperIncompleteGammaQ(double a, double x) {
  if (x <= 0) return 1;
  const double lnPrefix = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1) {
    double term = 1 / a, sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-15) break;
    }
    return 1 - sum * std::exp(lnPrefix);
  }
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-15) break;
  }
  return std::exp(lnPrefix) * h;
}

struct Chi2Result {
  double statistic = 0;
  int degreesOfFreedom = 0;
  double pValue = 0;
  double expectedTotal = 0;  // N times the pdf integrated over the grid
  int observedInGrid = 0;
  std::string describe() const {
    return "chi2 = " + std::to_string(statistic) + ", dof = " + std::to_string(degreesOfFreedom) +
           ", p = " + std::to_string(pValue) +
           ", expected in grid = " + std::to_string(expectedTotal) +
           ", observed in grid = " + std::to_string(observedInGrid);
  }
};

struct Chi2Settings {
  double maxAngle = core::kPi;  // grid radius around the mirror direction, radians
  int thetaBins = 24;           // rings, spaced quadratically (finer near the mirror direction)
  int phiBins = 24;
  int samples = 400000;
  std::uint64_t seed = 1;
  // Test Bsdf::drawnDirection against Bsdf::drawnPdf over the whole sphere (the draws sample()
  // discards below the surface included) instead of sample() against pdf().
  bool drawn = false;
  // The grid's centre, default the mirror direction. The drawn density of a grazing view has
  // an integrable 1/(h·wo) peak at -wo (half vectors nearly perpendicular to wo), which the
  // cell quadrature resolves only at the grid's centre, where the rings are finest.
  std::optional<core::Vec3> centre;
};

inline Chi2Result chi2TestSampling(const materials::Bsdf& bsdf, const core::Vec3& wo,
                                   const Chi2Settings& s = {}) {
  using core::Vec3;
  const Vec3 mirror = s.centre ? *s.centre : Vec3{-wo.x, -wo.y, wo.z};
  Vec3 axisS, axisT;
  core::orthonormalBasis(mirror, axisS, axisT);
  auto direction = [&](double theta, double phi) {
    const double st = std::sin(theta);
    return axisS * (st * std::cos(phi)) + axisT * (st * std::sin(phi)) + mirror * std::cos(theta);
  };
  std::vector<double> thetaEdges(s.thetaBins + 1);
  for (int i = 0; i <= s.thetaBins; ++i) {
    const double u = double(i) / s.thetaBins;
    thetaEdges[i] = s.maxAngle * u * u;
  }
  const double dPhi = 2 * core::kPi / s.phiBins;
  const int cells = s.thetaBins * s.phiBins;

  // Observed counts.
  std::vector<double> observed(cells + 1, 0.0);
  core::Pcg32 rng(s.seed, 7);
  for (int n = 0; n < s.samples; ++n) {
    const double u1 = rng.nextDouble(), u2 = rng.nextDouble(), u3 = rng.nextDouble();
    std::optional<Vec3> sample;
    if (s.drawn) {
      sample = bsdf.drawnDirection(wo, u1, u2, u3);
    } else if (auto b = bsdf.sample(wo, u1, u2, u3)) {
      sample = b->wi;
    }
    if (!sample) {
      observed[cells] += 1;
      continue;
    }
    const Vec3& w = *sample;
    const double theta = std::acos(std::clamp(core::dot(w, mirror), -1.0, 1.0));
    if (theta >= s.maxAngle) {
      observed[cells] += 1;
      continue;
    }
    double phi = std::atan2(core::dot(w, axisT), core::dot(w, axisS));
    if (phi < 0) phi += 2 * core::kPi;
    const int ti =
        int(std::upper_bound(thetaEdges.begin(), thetaEdges.end(), theta) - thetaEdges.begin()) - 1;
    const int pi = std::min(s.phiBins - 1, int(phi / dPhi));
    observed[std::clamp(ti, 0, s.thetaBins - 1) * s.phiBins + pi] += 1;
  }

  // Expected counts: pdf integrated over each cell (4-point Gauss–Legendre per axis, cells that
  // straddle the horizon split recursively so the pdf's step there is resolved).
  const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                        0.8611363115940526};
  const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                        0.3478548451374538};
  auto integrate = [&](auto&& self, double t0, double t1, double p0, double p1,
                       int depth) -> double {
    if (depth < 7) {
      double zmin = 1e9, zmax = -1e9;
      for (int a = 0; a <= 2; ++a)
        for (int b = 0; b <= 2; ++b) {
          const double z = direction(t0 + (t1 - t0) * a / 2, p0 + (p1 - p0) * b / 2).z;
          zmin = std::min(zmin, z);
          zmax = std::max(zmax, z);
        }
      if (zmin < 0 && zmax > 0) {
        const double tm = 0.5 * (t0 + t1), pm = 0.5 * (p0 + p1);
        return self(self, t0, tm, p0, pm, depth + 1) + self(self, tm, t1, p0, pm, depth + 1) +
               self(self, t0, tm, pm, p1, depth + 1) + self(self, tm, t1, pm, p1, depth + 1);
      }
    }
    double sum = 0;
    const double ht = 0.5 * (t1 - t0), hp = 0.5 * (p1 - p0);
    for (int a = 0; a < 4; ++a) {
      const double theta = t0 + ht * (gx[a] + 1);
      for (int b = 0; b < 4; ++b) {
        const double phi = p0 + hp * (gx[b] + 1);
        const Vec3 w = direction(theta, phi);
        if (s.drawn) {
          sum += gw[a] * gw[b] * bsdf.drawnPdf(wo, w) * std::sin(theta);
          continue;
        }
        if (w.z <= 0) continue;
        sum += gw[a] * gw[b] * bsdf.pdf(wo, w) * std::sin(theta);
      }
    }
    return sum * ht * hp;
  };
  std::vector<double> expected(cells + 1, 0.0);
  double inGrid = 0;
  for (int ti = 0; ti < s.thetaBins; ++ti) {
    for (int pi = 0; pi < s.phiBins; ++pi) {
      double e = 0;
      // Three sub-cells per axis: the lobes change quickly across the inner rings.
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double t0 = thetaEdges[ti] + (thetaEdges[ti + 1] - thetaEdges[ti]) * a / 3;
          const double t1 = thetaEdges[ti] + (thetaEdges[ti + 1] - thetaEdges[ti]) * (a + 1) / 3;
          const double p0 = pi * dPhi + dPhi * b / 3, p1 = pi * dPhi + dPhi * (b + 1) / 3;
          e += integrate(integrate, t0, t1, p0, p1, 0);
        }
      expected[ti * s.phiBins + pi] = e * s.samples;
      inGrid += e * s.samples;
    }
  }
  expected[cells] = std::max(0.0, s.samples - inGrid);

  Chi2Result result;
  result.expectedTotal = inGrid;
  for (int i = 0; i < cells; ++i) result.observedInGrid += int(observed[i]);

  // Pool cells with fewer than 5 expected samples into one (Mitsuba's rule).
  std::vector<int> order(cells + 1);
  for (int i = 0; i <= cells; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return expected[a] < expected[b]; });
  double pooledE = 0, pooledO = 0, chi2 = 0;
  std::vector<std::pair<double, double>> kept;  // (expected, observed), ascending expected
  for (int i : order) {
    if (expected[i] == 0) {
      // A sample where the pdf integrates to zero is a failure by itself.
      if (observed[i] > 0) chi2 += 1e30;
      continue;
    }
    if (expected[i] < 5) {
      pooledE += expected[i];
      pooledO += observed[i];
    } else {
      kept.push_back({expected[i], observed[i]});
    }
  }
  if (pooledE > 0) {
    // A pool still below 5 joins the smallest cell that stands alone.
    if (pooledE < 5 && !kept.empty()) {
      kept.front().first += pooledE;
      kept.front().second += pooledO;
    } else {
      kept.push_back({pooledE, pooledO});
    }
  }
  for (const auto& [e, o] : kept) chi2 += (o - e) * (o - e) / e;
  const int used = int(kept.size());
  result.statistic = chi2;
  result.degreesOfFreedom = std::max(1, used - 1);
  result.pValue = upperIncompleteGammaQ(0.5 * result.degreesOfFreedom, 0.5 * chi2);
  return result;
}

// Collects the p-values of one test case so the log shows how far from the threshold they are.
inline std::vector<double>& chi2Log() {
  static std::vector<double> values;
  return values;
}
inline void logChi2(const Chi2Result& r) {
  chi2Log().push_back(r.pValue);
}
inline std::string chi2Summary() {
  auto& v = chi2Log();
  std::string out = std::to_string(v.size()) + " chi-square tests, p-values:";
  for (double p : v) out += " " + std::to_string(p).substr(0, 6);
  v.clear();
  return out;
}

}  // namespace apparatus::test
