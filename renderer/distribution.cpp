#include "renderer/distribution.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace apparatus::renderer {
namespace {
constexpr double kOneMinusEpsilon = 0x1.fffffffffffffp-1;
}  // namespace

Distribution1D::Distribution1D(std::span<const double> values) {
  APPARATUS_CHECK(!values.empty());
  std::size_t n = values.size();
  std::vector<double> cdf(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    APPARATUS_CHECK(values[i] >= 0 && std::isfinite(values[i]));
    cdf[i + 1] = cdf[i] + values[i] / double(n);
  }
  m_integral = cdf[n];
  m_cdf.resize(n + 1);
  for (std::size_t i = 0; i < n; ++i) m_cdf[i] = m_integral > 0 ? float(cdf[i] / m_integral) : 0.0f;
  m_cdf[n] = 1.0f;
  m_guide.resize(n);
  std::size_t i = 0;
  for (std::size_t j = 0; j < n; ++j) {
    double u = double(j) / double(n);
    while (i + 1 < n && m_cdf[i + 1] <= u) ++i;
    m_guide[j] = std::uint32_t(i);
  }
}

Distribution1D::Sample Distribution1D::sample(double u) const {
  APPARATUS_CHECK(m_integral > 0);
  // The cell i with cdf[i] <= u < cdf[i + 1]; empty cells (repeated cdf entries) are skipped.
  std::size_t n = m_guide.size();
  auto j = std::size_t(std::clamp(u * double(n), 0.0, double(n - 1)));
  // The cell lies between the guide entries of j and j + 1 (the first cell past u); a binary
  // search there finds what a scan from m_guide[j] finds, without walking the many cells of
  // a dim stretch of the probe one by one.
  std::size_t lo = m_guide[j], hi = j + 1 < n ? std::size_t(m_guide[j + 1]) + 1 : n - 1;
  hi = std::min(hi, n - 1);
  // Invariant: the answer i (the first with i + 1 == n or cdf[i + 1] > u) lies in [lo, hi].
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (m_cdf[mid + 1] <= u)
      lo = mid + 1;
    else
      hi = mid;
  }
  std::size_t i = lo;
  const float lowerF = m_cdf[i], upperF = m_cdf[i + 1];
  double lower = lowerF, width = double(upperF) - lower;
  double du = width > 0 ? (u - lower) / width : 0.5;
  du = std::clamp(du, 0.0, kOneMinusEpsilon);
  Sample s;
  s.index = i;
  s.x = std::min((double(i) + du) / double(n), kOneMinusEpsilon);
  s.pdf = densityBetween(lowerF, upperF);
  return s;
}

double Distribution1D::pdf(double x) const {
  if (m_integral <= 0) return 0;
  std::size_t n = m_guide.size();
  auto i = std::size_t(std::clamp(x * double(n), 0.0, double(n - 1)));
  return cellPdf(i);
}

Distribution2D::Distribution2D(std::span<const double> values, std::size_t width,
                               std::size_t height) {
  APPARATUS_CHECK_EQ(values.size(), width * height);
  std::vector<double> rowIntegrals(height);
  m_conditional.reserve(height);
  for (std::size_t v = 0; v < height; ++v) {
    m_conditional.emplace_back(values.subspan(v * width, width));
    rowIntegrals[v] = m_conditional.back().integral();
  }
  m_marginal = Distribution1D(rowIntegrals);
}

Distribution2D::Sample Distribution2D::sample(double u1, double u2) const {
  Distribution1D::Sample row = m_marginal.sample(u2);
  Distribution1D::Sample col = m_conditional[row.index].sample(u1);
  return {col.x, row.x, row.pdf * col.pdf};
}

double Distribution2D::pdf(double u, double v) const {
  if (integral() <= 0) return 0;
  auto row = std::size_t(
      std::clamp(v * double(m_conditional.size()), 0.0, double(m_conditional.size() - 1)));
  const Distribution1D& cond = m_conditional[row];
  auto col = std::size_t(std::clamp(u * double(cond.size()), 0.0, double(cond.size() - 1)));
  // The same product, in the same order, as sample() reports.
  return m_marginal.cellPdf(row) * cond.cellPdf(col);
}

}  // namespace apparatus::renderer
