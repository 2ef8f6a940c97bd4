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

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace apparatus::renderer {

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
  double pdf(double x) const;
  double integral() const { return m_integral; }
  std::size_t size() const { return m_guide.size(); }
  // Density of cell i on [0, 1) (the value sample() reports for it).
  double cellPdf(std::size_t i) const {
    return m_integral > 0 ? densityBetween(m_cdf[i], m_cdf[i + 1]) : 0.0;
  }

 private:
  double densityBetween(float lower, float upper) const {
    return float((double(upper) - double(lower)) * double(m_guide.size()));
  }

  std::vector<float> m_cdf;            // size n + 1: the CDF at each cell's lower edge, then 1
  std::vector<std::uint32_t> m_guide;  // m_guide[j]: the cell holding u = j / n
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
  double pdf(double u, double v) const;
  double integral() const { return m_marginal.integral(); }

 private:
  std::vector<Distribution1D> m_conditional;
  Distribution1D m_marginal;
};

}  // namespace apparatus::renderer
