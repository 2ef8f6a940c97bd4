#include "renderer/distribution.hpp"

#include "core/error.hpp"
#include "renderer/avx2_lanes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace apparatus::renderer {
namespace {
constexpr double kOneMinusEpsilon = 0x1.fffffffffffffp-1;
}  // namespace

CdfScale CdfScale::of(std::size_t n) {
  APPARATUS_CHECK(n > 0 && n < (std::size_t(1) << 31));
  const bool powerOfTwo = (n & (n - 1)) == 0;
  return {double(n), powerOfTwo ? 1.0 / double(n) : 0.0};
}

CdfTable CdfTable::over(const float* cdf, const std::uint32_t* guide, std::size_t n) {
  const CdfScale s = CdfScale::of(n);
  return {cdf, guide, std::uint32_t(n), s.scale, s.invScale};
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
  m_scale = CdfScale::of(m_n);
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
  const auto j =
      std::uint32_t(std::int64_t(std::min(std::max(u * table.scale, 0.0), table.scale - 1)));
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
  s.x = std::min(table.invScale > 0 ? cell * table.invScale : cell / table.scale, kOneMinusEpsilon);
  s.pdf = densityBetween(lowerF, upperF, table.scale);
  return s;
}

double Distribution1D::pdf(double x) const {
  if (m_integral <= 0) return 0;
  auto i = std::size_t(std::clamp(x * double(m_n), 0.0, double(m_n - 1)));
  return cellPdf(i);
}

#if defined(APPARATUS_AVX2_LANES)
namespace {

struct FourCells {
  __m128i index;
  __m256d x, pdf;
};

// Distribution1D::sampleTable for four u at once, operation for operation, so bit for bit. Lane
// k searches the table whose CDF starts at t.cdf + cdfBase[k] and whose guide starts at
// t.guide + guideBase[k] (all of n cells).
APPARATUS_AVX2 FourCells sampleTableFour(const CdfTable& t, __m128i cdfBase, __m128i guideBase,
                                         __m256d u) {
  const __m256d zero = _mm256_setzero_pd(), scale = _mm256_set1_pd(t.scale);
  const __m256d last = _mm256_set1_pd(t.scale - 1);
  const __m256d oneMinusEpsilon = _mm256_set1_pd(kOneMinusEpsilon);
  // j: std::max(u n, 0), then std::min(·, n - 1), each as the std:: function picks.
  __m256d jd = _mm256_mul_pd(u, scale);
  jd = selectLanes(_mm256_cmp_pd(jd, zero, _CMP_LT_OQ), zero, jd);
  jd = selectLanes(_mm256_cmp_pd(last, jd, _CMP_LT_OQ), last, jd);
  const __m128i g = _mm_add_epi32(guideBase, _mm256_cvttpd_epi32(jd));
  const auto* guide = reinterpret_cast<const int*>(t.guide);
  __m128i lo = _mm_i32gather_epi32(guide, g, 4);
  const __m128i hi =
      _mm_min_epu32(_mm_add_epi32(_mm_i32gather_epi32(guide + 1, g, 4), _mm_set1_epi32(1)),
                    _mm_set1_epi32(int(t.n - 1)));
  // The count over four entries from cdf[lo + 1] (in bounds for every lane, as in the scalar
  // code), as 64-bit lanes of -1 per entry at or below u, then narrowed.
  const __m128i first = _mm_add_epi32(_mm_add_epi32(cdfBase, lo), _mm_set1_epi32(1));
  __m256i minusBelow = _mm256_setzero_si256();
  for (int k = 0; k < 4; ++k) {
    const __m256d c =
        _mm256_cvtps_pd(_mm_i32gather_ps(t.cdf, _mm_add_epi32(first, _mm_set1_epi32(k)), 4));
    minusBelow = _mm256_add_epi64(minusBelow, _mm256_castpd_si256(_mm256_cmp_pd(c, u, _CMP_LE_OQ)));
  }
  const __m128i below = _mm256_castsi256_si128(
      _mm256_permutevar8x32_epi32(_mm256_sub_epi64(_mm256_setzero_si256(), minusBelow),
                                  _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7)));
  __m128i i = _mm_min_epu32(_mm_add_epi32(lo, below), hi);
  // Lanes whose stretch is longer than four cells halve it as the scalar code does.
  const __m128i longStretch = _mm_cmpgt_epi32(_mm_sub_epi32(hi, lo), _mm_set1_epi32(4));
  if (const int lanes = _mm_movemask_ps(_mm_castsi128_ps(longStretch))) {
    alignas(16) std::uint32_t iv[4], lov[4], hiv[4], base[4];
    alignas(32) double uv[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(iv), i);
    _mm_store_si128(reinterpret_cast<__m128i*>(lov), lo);
    _mm_store_si128(reinterpret_cast<__m128i*>(hiv), hi);
    _mm_store_si128(reinterpret_cast<__m128i*>(base), cdfBase);
    _mm256_store_pd(uv, u);
    for (int k = 0; k < 4; ++k) {
      if (!(lanes & (1 << k))) continue;
      const float* cdf = t.cdf + base[k];
      std::uint32_t a = lov[k], b = hiv[k];
      while (a < b) {
        const std::uint32_t mid = a + (b - a) / 2;
        if (cdf[mid + 1] <= uv[k])
          a = mid + 1;
        else
          b = mid;
      }
      iv[k] = a;
    }
    i = _mm_load_si128(reinterpret_cast<const __m128i*>(iv));
  }
  const __m128i at = _mm_add_epi32(cdfBase, i);
  const __m256d lower = _mm256_cvtps_pd(_mm_i32gather_ps(t.cdf, at, 4));
  const __m256d upper = _mm256_cvtps_pd(_mm_i32gather_ps(t.cdf + 1, at, 4));
  const __m256d width = _mm256_sub_pd(upper, lower);
  __m256d du = selectLanes(_mm256_cmp_pd(width, zero, _CMP_GT_OQ),
                           _mm256_div_pd(_mm256_sub_pd(u, lower), width), _mm256_set1_pd(0.5));
  // std::clamp(du, 0, 1 - ε): du < 0 ? 0 : (1 - ε < du ? 1 - ε : du).
  du =
      selectLanes(_mm256_cmp_pd(du, zero, _CMP_LT_OQ), zero,
                  selectLanes(_mm256_cmp_pd(oneMinusEpsilon, du, _CMP_LT_OQ), oneMinusEpsilon, du));
  const __m256d cell = _mm256_add_pd(_mm256_cvtepi32_pd(i), du);
  __m256d x =
      t.invScale > 0 ? _mm256_mul_pd(cell, _mm256_set1_pd(t.invScale)) : _mm256_div_pd(cell, scale);
  x = selectLanes(_mm256_cmp_pd(oneMinusEpsilon, x, _CMP_LT_OQ), oneMinusEpsilon, x);
  const __m256d pdf = _mm256_cvtps_pd(_mm256_cvtpd_ps(_mm256_mul_pd(width, scale)));
  return {i, x, pdf};
}

APPARATUS_AVX2 void sampleFourAvx2(const CdfTable& marginal, const CdfTable& rows,
                                   std::uint32_t cdfStride, std::uint32_t guideStride,
                                   const double* rowIntegral, const double* u1, const double* u2,
                                   Distribution2D::Sample* out) {
  const __m128i zero = _mm_setzero_si128();
  const FourCells r = sampleTableFour(marginal, zero, zero, _mm256_loadu_pd(u2));
  alignas(16) std::uint32_t row[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(row), r.index);
  for (std::uint32_t v : row) APPARATUS_CHECK(rowIntegral[v] > 0);
  const FourCells c = sampleTableFour(
      rows, _mm_mullo_epi32(r.index, _mm_set1_epi32(int(cdfStride))),
      _mm_mullo_epi32(r.index, _mm_set1_epi32(int(guideStride))), _mm256_loadu_pd(u1));
  alignas(32) double u[4], v[4], pdf[4];
  _mm256_store_pd(u, c.x);
  _mm256_store_pd(v, r.x);
  _mm256_store_pd(pdf, _mm256_mul_pd(r.pdf, c.pdf));
  for (int k = 0; k < 4; ++k) out[k] = {u[k], v[k], pdf[k]};
}

}  // namespace
#endif

void Distribution2D::sampleFour(const double* u1, const double* u2, Sample* out,
                                [[maybe_unused]] SimdLanes lanes) const {
#if defined(APPARATUS_AVX2_LANES)
  if (lanes == SimdLanes::Auto && cpuHasAvx2()) {
    APPARATUS_CHECK(m_marginal.integral() > 0);
    sampleFourAvx2(m_marginal.table(), row(0), std::uint32_t(Distribution1D::cdfEntries(m_width)),
                   std::uint32_t(Distribution1D::guideEntries(m_width)), m_rowIntegral.data(), u1,
                   u2, out);
    return;
  }
#endif
  for (int k = 0; k < 4; ++k) out[k] = sample(u1[k], u2[k]);
}

Distribution2D::Distribution2D(std::span<const double> values, std::size_t width,
                               std::size_t height)
    : m_width(width), m_height(height) {
  APPARATUS_CHECK_EQ(values.size(), width * height);
  APPARATUS_CHECK(width > 0 && height > 0);
  m_rowScale = CdfScale::of(width);
  m_cdf.resize(height * Distribution1D::cdfEntries(width));
  m_guide.resize(height * Distribution1D::guideEntries(width));
  m_rowIntegral.resize(height);
  for (std::size_t v = 0; v < height; ++v) {
    const CdfTable t = row(v);
    m_rowIntegral[v] =
        Distribution1D::buildTable(values.subspan(v * width, width), const_cast<float*>(t.cdf),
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
  return m_marginal.cellPdf(r) *
         Distribution1D::densityBetween(t.cdf[col], t.cdf[col + 1], t.scale);
}

}  // namespace apparatus::renderer
