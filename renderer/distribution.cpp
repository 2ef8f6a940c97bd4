#include "renderer/distribution.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace apparatus::renderer {
namespace {
constexpr double kOneMinusEpsilon = 0x1.fffffffffffffp-1;
}  // namespace

CdfTable CdfTable::over(const float* cdf, const std::uint32_t* guide, std::size_t n) {
  APPARATUS_CHECK(n > 0 && n < (std::size_t(1) << 31));
  const bool powerOfTwo = (n & (n - 1)) == 0;
  return {cdf, guide, std::uint32_t(n), double(n), powerOfTwo ? 1.0 / double(n) : 0.0};
}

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
  for (std::size_t k = 1; k <= kCdfPadding; ++k)
    cdfOut[n + k] = std::numeric_limits<float>::infinity();
  std::size_t i = 0;
  for (std::size_t j = 0; j < n; ++j) {
    double u = double(j) / double(n);
    while (i + 1 < n && cdfOut[i + 1] <= u) ++i;
    guide[j] = std::uint32_t(i);
  }
  guide[n] = std::uint32_t(n - 1);
  return integral;
}

Distribution1D::Distribution1D(std::span<const double> values) {
  APPARATUS_CHECK(!values.empty());
  m_n = values.size();
  m_cdf.resize(cdfEntries(m_n));
  m_guide.resize(guideEntries(m_n));
  m_integral = buildTable(values, m_cdf.data(), m_guide.data());
}

Distribution1D::Sample Distribution1D::sample(double u) const {
  APPARATUS_CHECK(m_integral > 0);
  return sampleTable(table(), u);
}

Distribution1D::Sample Distribution1D::sampleTable(const CdfTable& table, double u) {
  // The cell i with cdf[i] <= u < cdf[i + 1]; empty cells (repeated cdf entries) are skipped.
  // Its guide entry j, as std::clamp(u n, 0, n - 1) truncated gives it, in two branch-free
  // steps (max, then min).
  const std::uint32_t n = table.n;
  const float* cdf = table.cdf;
  const auto j = std::uint32_t(std::int64_t(std::min(std::max(u * table.scale, 0.0),
                                                      table.scale - 1)));
  // The cell lies between the guide entries of j and j + 1 (the first cell past u); a binary
  // search there finds what a scan from guide[j] finds, without walking the many cells of
  // a dim stretch of the probe one by one. guide[n] is n - 1, so the last entry needs no test.
  std::uint32_t lo = table.guide[j];
  std::uint32_t hi = std::min(table.guide[j + 1] + 1, n - 1);
  // Invariant: the answer i (the first with i + 1 == n or cdf[i + 1] > u) lies in [lo, hi].
  // Most searches span a few cells (1.6 to 1.8 halvings on the shipped probes), where a
  // branch per halving is a coin toss for the branch predictor: there the answer is counted
  // instead, lo plus the cells from lo on that end at or below u. The CDF does not decrease,
  // so past the answer no entry is at or below u (nor is the padding, for any finite u), and
  // the four reads from cdf[lo + 1] stay within cdf[n + 3]; the min keeps a u of 1 or more
  // at hi, where counting only the stretch's own cells left it.
  if (hi - lo <= 4) {
    const float* c = cdf + lo + 1;
    const std::uint32_t below = std::uint32_t(c[0] <= u) + std::uint32_t(c[1] <= u) +
                                std::uint32_t(c[2] <= u) + std::uint32_t(c[3] <= u);
    lo = std::min(lo + below, hi);
    hi = lo;
  }
  while (lo < hi) {
    const std::uint32_t mid = lo + (hi - lo) / 2;
    if (cdf[mid + 1] <= u)
      lo = mid + 1;
    else
      hi = mid;
  }
  const std::uint32_t i = lo;
  const float lowerF = cdf[i], upperF = cdf[i + 1];
  double lower = lowerF, width = double(upperF) - lower;
  double du = width > 0 ? (u - lower) / width : 0.5;
  du = std::clamp(du, 0.0, kOneMinusEpsilon);
  // Scaling by a power of two is exact, so the product is the quotient, bit for bit.
  const double cell = double(i) + du;
  Sample s;
  s.index = i;
  s.x = std::min(table.invScale > 0 ? cell * table.invScale : cell / table.scale,
                 kOneMinusEpsilon);
  s.pdf = densityBetween(lowerF, upperF, table.scale);
  return s;
}

double Distribution1D::pdf(double x) const {
  if (m_integral <= 0) return 0;
  auto i = std::size_t(std::clamp(x * double(m_n), 0.0, double(m_n - 1)));
  return cellPdf(i);
}

Distribution2D::Distribution2D(std::span<const double> values, std::size_t width,
                               std::size_t height)
    : m_width(width), m_height(height) {
  APPARATUS_CHECK_EQ(values.size(), width * height);
  APPARATUS_CHECK(width > 0 && height > 0);
  m_rowTable = CdfTable::over(nullptr, nullptr, width);
  m_cdf.resize(height * Distribution1D::cdfEntries(width));
  m_guide.resize(height * Distribution1D::guideEntries(width));
  m_rowIntegral.resize(height);
  for (std::size_t v = 0; v < height; ++v) {
    const CdfTable t = row(v);
    m_rowIntegral[v] = Distribution1D::buildTable(values.subspan(v * width, width),
                                                  const_cast<float*>(t.cdf),
                                                  const_cast<std::uint32_t*>(t.guide));
  }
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
  return m_marginal.cellPdf(r) * Distribution1D::densityBetween(t.cdf[col], t.cdf[col + 1], t.scale);
}

}  // namespace apparatus::renderer
