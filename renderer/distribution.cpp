#include "renderer/distribution.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace apparatus::renderer {
namespace {
constexpr double kOneMinusEpsilon = 0x1.fffffffffffffp-1;
}  // namespace

double Distribution1D::buildTable(std::span<const double> values, float* cdfOut,
                                  std::uint32_t* guide) {
  APPARATUS_CHECK(!values.empty());
  std::size_t n = values.size();
  std::vector<double> cdf(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    APPARATUS_CHECK(values[i] >= 0 && std::isfinite(values[i]));
    cdf[i + 1] = cdf[i] + values[i] / double(n);
  }
  const double integral = cdf[n];
  for (std::size_t i = 0; i < n; ++i) cdfOut[i] = integral > 0 ? float(cdf[i] / integral) : 0.0f;
  cdfOut[n] = 1.0f;
  std::size_t i = 0;
  for (std::size_t j = 0; j < n; ++j) {
    double u = double(j) / double(n);
    while (i + 1 < n && cdfOut[i + 1] <= u) ++i;
    guide[j] = std::uint32_t(i);
  }
  return integral;
}

Distribution1D::Distribution1D(std::span<const double> values) {
  APPARATUS_CHECK(!values.empty());
  m_cdf.resize(values.size() + 1);
  m_guide.resize(values.size());
  m_integral = buildTable(values, m_cdf.data(), m_guide.data());
}

Distribution1D::Sample Distribution1D::sample(double u) const {
  APPARATUS_CHECK(m_integral > 0);
  return sampleTable({m_cdf.data(), m_guide.data(), m_guide.size()}, u);
}

Distribution1D::Sample Distribution1D::sampleTable(const CdfTable& table, double u) {
  // The cell i with cdf[i] <= u < cdf[i + 1]; empty cells (repeated cdf entries) are skipped.
  const std::size_t n = table.n;
  const float* cdf = table.cdf;
  auto j = std::size_t(std::clamp(u * double(n), 0.0, double(n - 1)));
  // The cell lies between the guide entries of j and j + 1 (the first cell past u); a binary
  // search there finds what a scan from guide[j] finds, without walking the many cells of
  // a dim stretch of the probe one by one.
  std::size_t lo = table.guide[j], hi = j + 1 < n ? std::size_t(table.guide[j + 1]) + 1 : n - 1;
  hi = std::min(hi, n - 1);
  // Invariant: the answer i (the first with i + 1 == n or cdf[i + 1] > u) lies in [lo, hi].
  // Most searches span a few cells (1.6 to 1.8 halvings on the shipped probes), where a
  // branch per halving is a coin toss for the branch predictor: there the answer is counted
  // instead, lo plus the cells in [lo, hi) that end at or below u (the CDF does not decrease,
  // so they are the first ones), the same cell the halving finds. Each read is capped at
  // cdf[hi + 1], and hi <= n - 1, so none goes past cdf[n], the table's last entry.
  if (hi - lo <= 4) {
    const float* c = cdf + lo + 1;
    const std::size_t span = hi - lo;
    std::size_t below = 0;
    for (std::size_t k = 0; k < 4; ++k)
      below += std::size_t((k < span) & (c[std::min(k, span)] <= u));
    lo += below;
    hi = lo;
  }
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (cdf[mid + 1] <= u)
      lo = mid + 1;
    else
      hi = mid;
  }
  std::size_t i = lo;
  const float lowerF = cdf[i], upperF = cdf[i + 1];
  double lower = lowerF, width = double(upperF) - lower;
  double du = width > 0 ? (u - lower) / width : 0.5;
  du = std::clamp(du, 0.0, kOneMinusEpsilon);
  Sample s;
  s.index = i;
  s.x = std::min((double(i) + du) / double(n), kOneMinusEpsilon);
  s.pdf = densityBetween(lowerF, upperF, n);
  return s;
}

double Distribution1D::pdf(double x) const {
  if (m_integral <= 0) return 0;
  std::size_t n = m_guide.size();
  auto i = std::size_t(std::clamp(x * double(n), 0.0, double(n - 1)));
  return cellPdf(i);
}

Distribution2D::Distribution2D(std::span<const double> values, std::size_t width,
                               std::size_t height)
    : m_width(width), m_height(height) {
  APPARATUS_CHECK_EQ(values.size(), width * height);
  APPARATUS_CHECK(width > 0 && height > 0);
  m_cdf.resize(height * (width + 1));
  m_guide.resize(height * width);
  m_rowIntegral.resize(height);
  for (std::size_t v = 0; v < height; ++v)
    m_rowIntegral[v] = Distribution1D::buildTable(values.subspan(v * width, width),
                                                  m_cdf.data() + v * (width + 1),
                                                  m_guide.data() + v * width);
  m_marginal = Distribution1D(m_rowIntegral);
}

Distribution2D::Sample Distribution2D::sample(double u1, double u2) const {
  Distribution1D::Sample r = m_marginal.sample(u2);
  APPARATUS_CHECK(m_rowIntegral[r.index] > 0);
  Distribution1D::Sample col = Distribution1D::sampleTable(row(r.index), u1);
  return {col.x, r.x, r.pdf * col.pdf};
}

double Distribution2D::pdf(double u, double v) const {
  if (integral() <= 0) return 0;
  auto r = std::size_t(std::clamp(v * double(m_height), 0.0, double(m_height - 1)));
  if (!(m_rowIntegral[r] > 0)) return 0;
  auto col = std::size_t(std::clamp(u * double(m_width), 0.0, double(m_width - 1)));
  const CdfTable t = row(r);
  // The same product, in the same order, as sample() reports.
  return m_marginal.cellPdf(r) *
         Distribution1D::densityBetween(t.cdf[col], t.cdf[col + 1], m_width);
}

}  // namespace apparatus::renderer
