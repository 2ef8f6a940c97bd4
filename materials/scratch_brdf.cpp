#include "materials/scratch_brdf.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace apparatus::materials {
namespace {

using core::kPi;
constexpr int kEdgeSteps = 256;

}  // namespace

// ---- cone kernel ---------------------------------------------------------------------------

ConeKernel::ConeKernel(double halfWidthRad) : m_halfWidth(halfWidthRad) {
  APPARATUS_CHECK(halfWidthRad > 0 && halfWidthRad <= 0.5);
  const double w = halfWidthRad;
  m_interiorInverse = w * w / (2 * (1 - std::cos(w)));
  m_edge.resize(kEdgeSteps + 1);
  for (int s = 0; s <= kEdgeSteps; ++s) {
    const double theta = kPi / 2 - w + w * double(s) / kEdgeSteps;
    const double cosT = std::cos(theta);
    if (s == kEdgeSteps || cosT <= 0) {
      m_edge[std::size_t(s)] = 0;
      continue;
    }
    // ∫ K(eps) cos(eps - theta) over eps in [max(-w, theta - pi/2), w], Simpson's rule.
    const double lo = std::max(-w, theta - kPi / 2), hi = w;
    constexpr int kIntervals = 128;
    const double h = (hi - lo) / kIntervals;
    double sum = 0;
    for (int i = 0; i <= kIntervals; ++i) {
      double eps = lo + i * h;
      double f = value(eps) * std::cos(eps - theta);
      sum += f * (i == 0 || i == kIntervals ? 1 : (i % 2 ? 4 : 2));
    }
    const double c = sum * h / 3 / cosT;
    m_edge[std::size_t(s)] = c > 0 ? std::min(m_interiorInverse, 1.0 / c) : 0.0;
  }
}

double ConeKernel::inverseNorm(double theta) const {
  const double a = std::abs(theta), start = kPi / 2 - m_halfWidth;
  if (a <= start) return m_interiorInverse;
  const double x = std::min(1.0, (a - start) / m_halfWidth) * kEdgeSteps;
  const int i = std::min(kEdgeSteps - 1, int(x));
  const double t = x - i;
  return m_edge[std::size_t(i)] * (1 - t) + m_edge[std::size_t(i) + 1] * t;
}

double ConeKernel::sample(double u) const {
  return u < 0.5 ? m_halfWidth * (std::sqrt(2 * u) - 1) : m_halfWidth * (1 - std::sqrt(2 - 2 * u));
}

// ---- scratch BRDF --------------------------------------------------------------------------

ScratchBrdf::ScratchBrdf(const ScratchTable& table, double coneHalfWidthRad)
    : m_n(table.resolution),
      m_delta(kPi / table.resolution),
      m_mirror(table.mirror),
      m_fresnel(table.fresnel),
      m_gamma(table.gamma),
      m_cone(coneHalfWidthRad) {
  const std::size_t cells = std::size_t(m_n) * std::size_t(m_n);
  APPARATUS_CHECK(m_n >= 2);
  APPARATUS_CHECK_EQ(m_mirror.size(), cells);
  APPARATUS_CHECK_EQ(m_fresnel.size(), cells);
  APPARATUS_CHECK_EQ(m_gamma.size(), cells);
  // Reciprocity holds for the exact transfer (E_jk = E_kj) and for the table up to its sampling
  // noise; averaging each channel with its transpose removes that noise's asymmetry, so f is
  // reciprocal to rounding. The Fresnel channel never exceeds the mirror one (each bounce
  // weighs at most 1); float rounding aside, keep it so.
  const std::size_t n = std::size_t(m_n);
  std::vector<double> rowTarget(n, 0.0);  // energy leaving each entry bin (exact in the simulation)
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t k = 0; k < n; ++k) rowTarget[j] += m_mirror[j * n + k];
  for (auto* ch : {&m_mirror, &m_fresnel, &m_gamma})
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) {
        float& a = (*ch)[j * n + k];
        float& b = (*ch)[k * n + j];
        a = b = 0.5f * (a + b);
      }
  // The average moves each row's sum toward its column's, which carries the noise of the exit
  // bins (a few percent at 1024 rays per bin) and could let a row reflect more than entered.
  // Symmetric balancing (T_jk <- T_jk s_j s_k, s_j = sqrt(target_j / row_j), repeated) keeps the
  // table symmetric and brings every row back to the energy that entered it; the Fresnel channel
  // is scaled alike.
  for (int iteration = 0; iteration < 64; ++iteration) {
    std::vector<double> scale(n, 1.0);
    double worst = 0;
    for (std::size_t j = 0; j < n; ++j) {
      double row = 0;
      for (std::size_t k = 0; k < n; ++k) row += m_mirror[j * n + k];
      if (row > 0 && rowTarget[j] > 0) {
        scale[j] = std::sqrt(rowTarget[j] / row);
        worst = std::max(worst, std::abs(row / rowTarget[j] - 1));
      }
    }
    if (worst < 1e-6) break;
    for (auto* ch : {&m_mirror, &m_fresnel})
      for (std::size_t j = 0; j < n; ++j)
        for (std::size_t k = 0; k < n; ++k)
          (*ch)[j * n + k] = float((*ch)[j * n + k] * scale[j] * scale[k]);
  }
  for (std::size_t c = 0; c < cells; ++c) m_fresnel[c] = std::min(m_fresnel[c], m_mirror[c]);
  m_rowIntegral.assign(std::size_t(m_n) + 2, 0.0);
  m_rowCdf.assign(std::size_t(m_n) * std::size_t(m_n + 2), 0.0);
  for (int re = 1; re <= m_n; ++re) {
    double* cdf = &m_rowCdf[std::size_t(re - 1) * std::size_t(m_n + 2)];
    cdf[0] = 0;
    for (int s = 0; s <= m_n; ++s) {
      double width = nodePhi(s + 1) - nodePhi(s);
      double area = width * 0.5 * (double(tau(m_mirror, re, s)) + double(tau(m_mirror, re, s + 1)));
      cdf[s + 1] = cdf[s] + area;
    }
    m_rowIntegral[std::size_t(re)] = cdf[m_n + 1];
  }
}

double ScratchBrdf::nodePhi(int e) const {
  if (e <= 0) return -kPi / 2;
  if (e >= m_n + 1) return kPi / 2;
  return -kPi / 2 + (e - 0.5) * m_delta;
}

ScratchBrdf::Nodes ScratchBrdf::nodes(double phi) const {
  const double x = std::clamp((phi + kPi / 2) / m_delta, 0.0, double(m_n));
  Nodes r;
  double t;
  if (x <= 0.5) {
    r.a = 0;
    r.b = 1;
    t = x / 0.5;
  } else if (x >= m_n - 0.5) {
    r.a = m_n;
    r.b = m_n + 1;
    t = (x - (m_n - 0.5)) / 0.5;
  } else {
    int k = std::min(m_n - 2, int(std::floor(x - 0.5)));
    r.a = k + 1;
    r.b = k + 2;
    t = x - 0.5 - k;
  }
  t = std::clamp(t, 0.0, 1.0);
  r.wa = 1 - t;
  r.wb = t;
  return r;
}

float ScratchBrdf::tau(const std::vector<float>& ch, int re, int ce) const {
  if (re <= 0 || re > m_n || ce <= 0 || ce > m_n) return 0.0f;
  return ch[std::size_t(re - 1) * std::size_t(m_n) + std::size_t(ce - 1)];
}

float ScratchBrdf::gammaAt(int re, int ce) const {
  re = std::clamp(re, 1, m_n);
  ce = std::clamp(ce, 1, m_n);
  return m_gamma[std::size_t(re - 1) * std::size_t(m_n) + std::size_t(ce - 1)];
}

double ScratchBrdf::interpolate(const std::vector<float>& ch, const Nodes& r,
                                const Nodes& c) const {
  return r.wa * (c.wa * tau(ch, r.a, c.a) + c.wb * tau(ch, r.a, c.b)) +
         r.wb * (c.wa * tau(ch, r.b, c.a) + c.wb * tau(ch, r.b, c.b));
}

double ScratchBrdf::interpolateGamma(const Nodes& r, const Nodes& c) const {
  return r.wa * (c.wa * gammaAt(r.a, c.a) + c.wb * gammaAt(r.a, c.b)) +
         r.wb * (c.wa * gammaAt(r.b, c.a) + c.wb * gammaAt(r.b, c.b));
}

double ScratchBrdf::evalKajiya(double thetaO, double phiO, double thetaI, double phiI, double cosO,
                               double cosI) const {
  const double k = m_cone.value(thetaO + thetaI);
  if (k == 0) return 0;
  const Nodes r = nodes(phiO), c = nodes(phiI);
  const double tm = interpolate(m_mirror, r, c);
  if (tm <= 0) return 0;
  const double t0 = interpolate(m_fresnel, r, c);
  const double theta = 0.5 * (std::abs(thetaO) + std::abs(thetaI));
  const double x = std::min(1.0, 2 * theta / kPi);
  const double blend = x > 0 ? std::pow(x, interpolateGamma(r, c)) : 0.0;
  const double ts = t0 + blend * (tm - t0);
  const double norm = std::min(m_cone.inverseNorm(thetaO), m_cone.inverseNorm(thetaI));
  return k * norm * ts / (cosO * cosI);
}

double ScratchBrdf::eval(const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const double thetaO = kajiyaTheta(wo), thetaI = kajiyaTheta(wi);
  if (std::abs(thetaO + thetaI) >= m_cone.halfWidth()) return 0;
  return evalKajiya(thetaO, kajiyaPhi(wo), thetaI, kajiyaPhi(wi), wo.z, wi.z);
}

double ScratchBrdf::phiPdf(const Nodes& r, double phiI) const {
  const double norm = r.wa * rowIntegral(r.a) + r.wb * rowIntegral(r.b);
  if (!(norm > 0)) return 0;
  return interpolate(m_mirror, r, nodes(phiI)) / norm;
}

double ScratchBrdf::pdf(const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const double thetaO = kajiyaTheta(wo), thetaI = kajiyaTheta(wi);
  const double k = m_cone.value(thetaO + thetaI);
  if (k == 0) return 0;
  const double cosThetaI = std::cos(thetaI);
  if (!(cosThetaI > 0)) return 0;
  return k * phiPdf(nodes(kajiyaPhi(wo)), kajiyaPhi(wi)) / cosThetaI;
}

double ScratchBrdf::samplePhi(int re, double u) const {
  const double* cdf = &m_rowCdf[std::size_t(re - 1) * std::size_t(m_n + 2)];
  const double target = u * cdf[m_n + 1];
  int s = int(std::upper_bound(cdf, cdf + m_n + 2, target) - cdf) - 1;
  s = std::clamp(s, 0, m_n);
  // Skip empty segments that upper_bound can land on at the boundary of the CDF.
  while (s < m_n && cdf[s + 1] - cdf[s] <= 0) ++s;
  const double area = cdf[s + 1] - cdf[s];
  const double a = nodePhi(s), b = nodePhi(s + 1);
  if (!(area > 0)) return 0.5 * (a + b);
  const double y0 = tau(m_mirror, re, s), y1 = tau(m_mirror, re, s + 1);
  const double v = std::clamp((target - cdf[s]) / area, 0.0, 1.0);
  // Solve y0 f + (y1 - y0) f² / 2 = v (y0 + y1) / 2 for f in [0, 1], written without the
  // cancellation of the textbook root.
  const double rhs = v * (y0 + y1);
  const double disc = std::max(0.0, y0 * y0 + (y1 - y0) * rhs);
  const double denom = y0 + std::sqrt(disc);
  const double f = denom > 0 ? std::clamp(rhs / denom, 0.0, 1.0) : v;
  return a + f * (b - a);
}

std::optional<ScratchBrdf::Sample> ScratchBrdf::sample(const Vec3& wo, double u1, double u2) const {
  if (wo.z <= 0) return std::nullopt;
  const double thetaO = kajiyaTheta(wo), phiO = kajiyaPhi(wo);
  const Nodes r = nodes(phiO);
  const double ia = r.wa * rowIntegral(r.a), ib = r.wb * rowIntegral(r.b);
  if (!(ia + ib > 0)) return std::nullopt;
  const double pa = ia / (ia + ib);
  int row;
  if (u1 < pa) {
    row = r.a;
    u1 = u1 / pa;
  } else {
    row = r.b;
    u1 = (u1 - pa) / (1 - pa);
  }
  u1 = std::min(u1, 1 - 1e-12);
  if (row < 1 || row > m_n) return std::nullopt;
  const double phiI = samplePhi(row, u1);
  const double eps = m_cone.sample(u2);
  const double thetaI = eps - thetaO;
  if (std::abs(thetaI) >= kPi / 2) return std::nullopt;
  const Vec3 wi = fromKajiya(thetaI, phiI);
  if (wi.z <= 0) return std::nullopt;
  Sample s;
  s.wi = wi;
  s.pdf = m_cone.value(eps) * phiPdf(r, phiI) / std::cos(thetaI);
  if (!(s.pdf > 0)) return std::nullopt;
  s.value = evalKajiya(thetaO, phiO, thetaI, phiI, wo.z, wi.z);
  return s;
}

double ScratchBrdf::mirrorAlbedo2d(double phiO) const {
  const Nodes r = nodes(phiO);
  const double c = std::cos(phiO);
  if (!(c > 0)) return 0;
  return (r.wa * rowIntegral(r.a) + r.wb * rowIntegral(r.b)) / c;
}

}  // namespace apparatus::materials
