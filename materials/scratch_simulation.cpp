#include "materials/scratch_simulation.hpp"

#include "core/error.hpp"
#include "core/vec.hpp"
#include "materials/fresnel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace apparatus::materials {
namespace {

using core::kPi;

struct V2 {
  double x = 0, z = 0;
};
V2 operator+(V2 a, V2 b) {
  return {a.x + b.x, a.z + b.z};
}
V2 operator-(V2 a, V2 b) {
  return {a.x - b.x, a.z - b.z};
}
V2 operator*(V2 a, double s) {
  return {a.x * s, a.z * s};
}
double dot(V2 a, V2 b) {
  return a.x * b.x + a.z * b.z;
}
double cross(V2 a, V2 b) {
  return a.x * b.z - a.z * b.x;
}

// The profile as segments with outward (upward) unit normals.
class Polyline {
 public:
  explicit Polyline(const ScratchProfile& profile) {
    APPARATUS_CHECK(profile.x.size() >= 2 && profile.x.size() == profile.z.size());
    for (std::size_t i = 0; i < profile.x.size(); ++i)
      m_points.push_back({profile.x[i], profile.z[i]});
    for (std::size_t i = 0; i + 1 < m_points.size(); ++i) {
      V2 e = m_points[i + 1] - m_points[i];
      APPARATUS_CHECK(e.x > 0);
      double len = std::sqrt(dot(e, e));
      m_normals.push_back({-e.z / len, e.x / len});
    }
  }
  int segments() const { return int(m_normals.size()); }

  int segmentAt(double x) const {
    auto it = std::upper_bound(m_points.begin(), m_points.end(), x,
                               [](double v, const V2& p) { return v < p.x; });
    int i = int(it - m_points.begin()) - 1;
    return std::clamp(i, 0, segments() - 1);
  }

  // Nearest hit of p + t d (t > 0) before the ray rises through the opening (z = 0), skipping
  // segment `skip`. Visiting segments in the ray's x order finds the nearest hit first, since
  // each segment covers its own interval of x (the profile is a height field). The entry ray
  // (skip < 0) starts on the opening and may meet the profile at t = 0 where it lies on the
  // surface (the flat profile, the groove's edges).
  bool nearestHit(V2 p, V2 d, int skip, double& tHit, int& segHit) const {
    const double tMin = skip < 0 ? -1e-15 : 1e-12;
    const double tExit =
        d.z > 0 ? std::max(0.0, -p.z / d.z) : std::numeric_limits<double>::infinity();
    const double xExit = p.x + d.x * tExit;
    int i = skip >= 0 ? skip : segmentAt(p.x);
    for (;;) {
      if (i != skip) {
        V2 a = m_points[std::size_t(i)], e = m_points[std::size_t(i) + 1] - a;
        double denom = cross(d, e);
        if (std::abs(denom) > 1e-300) {
          V2 ap = a - p;
          double t = cross(ap, e) / denom;
          double s = cross(ap, d) / denom;
          if (t > tMin && t < tExit && s >= -1e-12 && s <= 1 + 1e-12) {
            tHit = t;
            segHit = i;
            return true;
          }
        }
      }
      if (d.x > 0) {
        if (i + 1 >= segments() || m_points[std::size_t(i) + 1].x > xExit) return false;
        ++i;
      } else if (d.x < 0) {
        if (i <= 0 || m_points[std::size_t(i)].x < xExit) return false;
        --i;
      } else {
        return false;
      }
    }
  }

  V2 normal(int i) const { return m_normals[std::size_t(i)]; }

 private:
  std::vector<V2> m_points;
  std::vector<V2> m_normals;
};

// Traces one path; fills `cosines` (2D cosine of each bounce). Returns the bounce count, or
// -1 when the path is cut at maxBounces or leaks through the polyline (numerically), or -2
// when single scattering is asked for and the first reflection hits the profile again.
int tracePath(const Polyline& poly, double x, double phi, int maxBounces, bool interreflections,
              double* cosines, double& exitPhi) {
  V2 p{x, 0.0};
  V2 d{-std::sin(phi), -std::cos(phi)};
  int skip = -1, bounces = 0;
  for (;;) {
    double t;
    int seg;
    if (!poly.nearestHit(p, d, skip, t, seg)) {
      if (d.z <= 0) return -1;
      exitPhi = std::atan2(d.x, d.z);
      return bounces;
    }
    if (bounces > 0 && !interreflections) return -2;
    if (bounces >= maxBounces) return -1;
    V2 n = poly.normal(seg);
    double c = -dot(d, n);
    if (c <= 0) return -1;  // reached the back of a wall: a numerical leak
    cosines[bounces++] = c;
    p = p + d * t;
    d = d + n * (2 * c);
    skip = seg;
  }
}

double radicalInverse2(std::uint32_t i) {
  i = (i << 16) | (i >> 16);
  i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
  i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
  i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
  i = ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
  return double(i) * 0x1p-32;
}

constexpr std::array<double, 7> kThetaDeg = {0, 15, 30, 45, 60, 75, 85};
constexpr double kGammaMin = 0.05, kGammaMax = 50;

// gamma minimising sum_m ((t0 + R_gamma(theta_m) (tm - t0) - t_m) / t_m)^2 over the fit
// elevations (relative errors, so dim dielectric cells count as much as bright metal ones),
// searched in log gamma (a coarse scan, then golden-section refinement around its best step).
// A least-squares fit on the values rather than a line through log r: metals reflect a little
// less at middle incidences than at normal incidence, so r can be negative; the value fit then
// keeps R_gamma near 0 where the model cannot follow, instead of being skewed by the logs.
// Cells where tm and t0 agree (no bounce, or F = 1) get gamma = 1.
template <typename Channels>
double fitGamma(double tm, double t0, const Channels& fresnel, std::size_t cell) {
  const double span = tm - t0;
  if (!(tm > 0) || !(span > 1e-7 * tm)) return 1;
  constexpr int kFit = int(kThetaDeg.size()) - 1;
  std::array<double, kFit> logX{}, r{}, weight{};
  for (int m = 0; m < kFit; ++m) {
    const double truth = fresnel[std::size_t(m) + 1][cell];
    logX[std::size_t(m)] = std::log(2 * kThetaDeg[std::size_t(m) + 1] / 180.0);
    r[std::size_t(m)] = (truth - t0) / span;
    // Relative residuals: (model - truth) / truth, in units of the span.
    weight[std::size_t(m)] = truth > 0 ? span / truth : 0;
  }
  auto cost = [&](double logGamma) {
    const double g = std::exp(logGamma);
    double e = 0;
    for (int m = 0; m < kFit; ++m) {
      const double d =
          (std::exp(g * logX[std::size_t(m)]) - r[std::size_t(m)]) * weight[std::size_t(m)];
      e += d * d;
    }
    return e;
  };
  const double lo = std::log(kGammaMin), hi = std::log(kGammaMax);
  constexpr int kScan = 32;
  const double step = (hi - lo) / kScan;
  int best = 0;
  double bestCost = cost(lo);
  for (int i = 1; i <= kScan; ++i)
    if (double e = cost(lo + i * step); e < bestCost) {
      bestCost = e;
      best = i;
    }
  double a = std::max(lo, lo + (best - 1) * step), b = std::min(hi, lo + (best + 1) * step);
  constexpr double kGolden = 0.6180339887498949;
  double x1 = b - kGolden * (b - a), x2 = a + kGolden * (b - a);
  double f1 = cost(x1), f2 = cost(x2);
  for (int it = 0; it < 24; ++it) {
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - kGolden * (b - a);
      f1 = cost(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + kGolden * (b - a);
      f2 = cost(x2);
    }
  }
  return std::clamp(std::exp(0.5 * (a + b)), kGammaMin, kGammaMax);
}

}  // namespace

double ScratchTable::binWidth() const {
  return kPi / resolution;
}
double ScratchTable::binCentre(int j) const {
  return -kPi / 2 + (j + 0.5) * binWidth();
}

bool traceScratchPath(const ScratchProfile& profile, double x, double phi, int maxBounces,
                      ScratchPath& out) {
  Polyline poly(profile);
  std::vector<double> cosines(std::size_t(std::max(1, maxBounces)) + 1);
  int n = tracePath(poly, x, phi, maxBounces, true, cosines.data(), out.exitPhi);
  if (n < 0) return false;
  out.bounceCosines.assign(cosines.begin(), cosines.begin() + n);
  return true;
}

ScratchTable simulateScratchTable(const ScratchProfile& profile,
                                  const ScratchSimulationSettings& settings) {
  auto bad = [](const std::string& what) {
    throw core::Error("material.bad-parameter", "scratch simulation: " + what);
  };
  if (settings.resolution < 8 || settings.resolution > 1024)
    bad(fmt::format("table resolution {} is outside [8, 1024]", settings.resolution));
  if (settings.raysPerBin < 16 || settings.raysPerBin > (1 << 20))
    bad(fmt::format("{} rays per bin is outside [16, 1048576]", settings.raysPerBin));
  if (!(settings.eta > 0) || !(settings.k >= 0) || !std::isfinite(settings.eta) ||
      !std::isfinite(settings.k))
    bad("the Fresnel index needs eta > 0 and k >= 0");
  if (settings.maxBounces < 1 || settings.maxBounces > 10000)
    bad(fmt::format("maxBounces {} is outside [1, 10000]", settings.maxBounces));

  const Polyline poly(profile);
  const int n = settings.resolution;
  const std::size_t cells = std::size_t(n) * std::size_t(n);
  const double delta = kPi / n;
  constexpr int kThetas = int(kThetaDeg.size());
  std::array<double, kThetas> cosTheta{};
  for (int m = 0; m < kThetas; ++m)
    cosTheta[std::size_t(m)] = std::cos(kThetaDeg[std::size_t(m)] * kPi / 180);

  std::vector<double> mirror(cells, 0.0);
  std::array<std::vector<double>, kThetas> fresnel;
  for (auto& f : fresnel) f.assign(cells, 0.0);
  std::array<std::vector<double>, 3> byOrder;
  for (auto& o : byOrder) o.assign(cells, 0.0);

  std::vector<double> cosines(std::size_t(settings.maxBounces) + 1);
  double entering = 0, lost = 0;
  const int rays = settings.raysPerBin;
  for (int j = 0; j < n; ++j) {
    const double lo = -kPi / 2 + j * delta, hi = lo + delta;
    const double sinLo = std::sin(lo), sinHi = std::sin(hi);
    const double weight = (sinHi - sinLo) / rays;  // ∫_bin cos(phi) dphi per ray, unit opening
    for (int r = 0; r < rays; ++r) {
      const double x = (r + 0.5) / rays - 0.5;
      // The Hammersley point shifted by half a step, so no ray runs exactly along a bin edge
      // (or along the surface, at phi = ±pi/2).
      double u = radicalInverse2(std::uint32_t(r)) + 0.5 / rays;
      if (u >= 1) u -= 1;
      const double phi = std::asin(std::clamp(sinLo + (sinHi - sinLo) * u, -1.0, 1.0));
      entering += weight;
      double exitPhi = 0;
      int bounces = tracePath(poly, x, phi, settings.maxBounces, settings.interreflections,
                              cosines.data(), exitPhi);
      if (bounces < 0) {
        if (bounces == -1) lost += weight;
        continue;
      }
      int k = std::clamp(int(std::floor((exitPhi + kPi / 2) / delta)), 0, n - 1);
      std::size_t cell = std::size_t(j) * std::size_t(n) + std::size_t(k);
      mirror[cell] += weight;
      byOrder[std::size_t(std::clamp(bounces, 1, 3) - 1)][cell] += weight;
      for (int m = 0; m < kThetas; ++m) {
        double w = weight;
        for (int b = 0; b < bounces; ++b)
          w *= fresnelConductor(cosTheta[std::size_t(m)] * cosines[std::size_t(b)], settings.eta,
                                settings.k);
        fresnel[std::size_t(m)][cell] += w;
      }
    }
  }

  ScratchTable table;
  table.resolution = n;
  table.mirror.resize(cells);
  table.fresnel.resize(cells);
  table.gamma.resize(cells);
  for (auto& o : table.mirrorByOrder) o.resize(cells);
  const double toDensity = 1.0 / (delta * delta);
  for (std::size_t c = 0; c < cells; ++c) {
    const double tm = mirror[c], t0 = fresnel[0][c];
    table.mirror[c] = float(tm * toDensity);
    table.fresnel[c] = float(t0 * toDensity);
    for (int o = 0; o < 3; ++o)
      table.mirrorByOrder[std::size_t(o)][c] = float(byOrder[std::size_t(o)][c] * toDensity);
    table.gamma[c] = float(fitGamma(tm, t0, fresnel, c));
  }
  table.lostFraction = entering > 0 ? lost / entering : 0;
  return table;
}

}  // namespace apparatus::materials
