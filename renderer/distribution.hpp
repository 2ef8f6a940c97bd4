// Piecewise-constant distributions for importance sampling (pbrt-v3 sec. 13.3 and 14.2).
// Sampling inverts the CDF (so stratified input stays stratified), starting from a guide
// table (Chen and Asau 1974) that makes the search O(1) on average.
//
// Distribution1D: n non-negative values on [0, 1), each owning a cell of width 1/n; the pdf is
// f(x) / integral. Distribution2D: a marginal over rows and one conditional per row; the pdf
// on [0,1)^2 is f(u, v) / integral. A distribution whose values are all zero cannot be sampled
// (integral() == 0); callers check.
//
// Storage is single precision and compact (the CDF alone, 4 bytes a cell), since a light
// probe's tables are sampled at random and cache misses dominate the cost. The density a cell
// reports is derived from the stored CDF, float((cdf[i+1] - cdf[i]) n), from the two entries the
// search reads anyway, so sample() and pdf() describe exactly the distribution that is sampled;
// a cell whose mass is below the CDF's float resolution has density 0 and is never drawn (with
// multiple importance sampling the other strategy then covers it with weight 1).
#pragma once

#include "renderer/cpu_features.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace apparatus::renderer {

// A table's double(n), and 1/n where n is a power of two (x·invScale is then exactly x/n),
// else 0; kept with a distribution, so a sample does not compute them again.
struct CdfScale {
  double scale = 0, invScale = 0;
  static CdfScale of(std::size_t n);
};

// A CDF over n cells and its guide table, as both distributions store them: cdf[0..n] (the
// last entry 1) followed by kCdfPadding entries of +infinity, and guide[0..n] (the last entry
// n - 1). The padding lets the search read four entries past any cell without a bound check;
// no u below infinity counts them.
struct CdfTable {
  const float* cdf;
  const std::uint32_t* guide;
  std::uint32_t n;
  double scale;     // double(n)
  double invScale;  // 1/n where n is a power of two (x·invScale is then exactly x/n), else 0

  static CdfTable over(const float* cdf, const std::uint32_t* guide, std::size_t n);
};

class Distribution1D {
 public:
  Distribution1D() = default;
  explicit Distribution1D(std::span<const double> values);

  struct Sample {
    double x = 0;    // in [0, 1)
    double pdf = 0;  // density on [0, 1)
    std::size_t index = 0;
  };
  Sample sample(double u) const;
  // What sample() does, on any table with a positive integral.
  static Sample sampleTable(const CdfTable& table, double u);
  // The entries buildTable writes for n values.
  static constexpr std::size_t kCdfPadding = 3;
  static std::size_t cdfEntries(std::size_t n) { return n + 1 + kCdfPadding; }
  static std::size_t guideEntries(std::size_t n) { return n + 1; }
  // Fills cdf (cdfEntries(n)) and guide (guideEntries(n)) for values; returns their integral.
  static double buildTable(std::span<const double> values, float* cdf, std::uint32_t* guide);
  double pdf(double x) const;
  double integral() const { return m_integral; }
  std::size_t size() const { return m_n; }
  CdfTable table() const {
    return {m_cdf.data(), m_guide.data(), std::uint32_t(m_n), m_scale.scale, m_scale.invScale};
  }
  // Density of cell i on [0, 1) (the value sample() reports for it).
  double cellPdf(std::size_t i) const {
    return m_integral > 0 ? densityBetween(m_cdf[i], m_cdf[i + 1], double(m_n)) : 0.0;
  }

  // The density a cell of a table of n cells (scale = double(n)) reports, from its two CDF
  // entries.
  static double densityBetween(float lower, float upper, double scale) {
    return float((double(upper) - double(lower)) * scale);
  }

 private:
  std::size_t m_n = 0;
  CdfScale m_scale;
  std::vector<float> m_cdf;            // the CDF at each cell's lower edge, then 1 (and padding)
  std::vector<std::uint32_t> m_guide;  // m_guide[j]: the cell holding u = j / n (and n - 1)
  double m_integral = 0;
};

class Distribution2D {
 public:
  Distribution2D() = default;
  // values: row-major, height rows of width entries; row v covers [v/height, (v+1)/height).
  Distribution2D(std::span<const double> values, std::size_t width, std::size_t height);

  struct Sample {
    double u = 0, v = 0;
    double pdf = 0;  // density on [0,1)^2
  };
  Sample sample(double u1, double u2) const;
  // sample(u1[k], u2[k]) for k = 0..3, bit for bit. With AVX2 the four searches run side by
  // side in vector registers, so that each one's chain of dependent loads and divisions
  // overlaps the others' (a sample alone is bound by that chain's latency).
  void sampleFour(const double* u1, const double* u2, Sample* out,
                  SimdLanes lanes = SimdLanes::Auto) const;
  double pdf(double u, double v) const;
  double integral() const { return m_marginal.integral(); }

 private:
  // The conditionals, row after row in two flat arrays (one row's CDF and guide are found by
  // arithmetic rather than through a row object: a sample's chain of dependent loads is the
  // cost of drawing from a probe's tables).
  CdfTable row(std::size_t v) const {
    return {m_cdf.data() + v * Distribution1D::cdfEntries(m_width),
            m_guide.data() + v * Distribution1D::guideEntries(m_width), std::uint32_t(m_width),
            m_rowScale.scale, m_rowScale.invScale};
  }
  std::size_t m_width = 0, m_height = 0;
  CdfScale m_rowScale;                 // every row's
  std::vector<float> m_cdf;            // height rows of cdfEntries(width)
  std::vector<std::uint32_t> m_guide;  // height rows of guideEntries(width)
  std::vector<double> m_rowIntegral;
  Distribution1D m_marginal;
};

}  // namespace apparatus::renderer
