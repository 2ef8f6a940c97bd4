#include "analysis/binomial.hpp"
#include "analysis/icc.hpp"
#include "analysis/stats.hpp"
#include "analysis/surface_fit.hpp"
#include "core/error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace apparatus::analysis;

TEST_CASE("correlations, ranks and quantiles match reference values", "[analysis][stats]") {
  std::vector<double> a{1, 2, 3, 4}, b{1, 3, 2, 4};
  CHECK(pearson(a, b) == Approx(0.8).epsilon(1e-14));
  // scipy.stats.spearmanr([1,2,3,4,5], [5,6,7,8,7]): ties get average ranks.
  std::vector<double> x{1, 2, 3, 4, 5}, y{5, 6, 7, 8, 7};
  CHECK(spearman(x, y) == Approx(0.8207826816681233).epsilon(1e-12));
  CHECK(ranks(y) == std::vector<double>{1, 2, 3.5, 5, 3.5});
  std::vector<double> sorted{1, 2, 3, 4, 10};
  CHECK(quantileSorted(sorted, 0.3) == Approx(2.2));  // R: quantile(c(1,2,3,4,10), 0.3)
  CHECK(quantileSorted(sorted, 1.0) == 10);
  CHECK(std::isnan(pearson(std::vector<double>{1, 1, 1}, std::vector<double>{1, 2, 3})));
  CHECK(variance(a) == Approx(5.0 / 3.0));
}

TEST_CASE("the normal quantile inverts the normal CDF", "[analysis][stats]") {
  CHECK(normalQuantile(0.975) == Approx(1.959963984540054).epsilon(1e-14));
  CHECK(normalQuantile(0.5) == 0.0);
  for (double p : {1e-10, 1e-4, 0.02, 0.3, 0.7, 0.98, 1 - 1e-9})
    CHECK(normalCdf(normalQuantile(p)) == Approx(p).epsilon(1e-9));
}

TEST_CASE("Wilson intervals match published values", "[analysis][stats]") {
  // Newcombe (1998), Table I: 0/10 -> 0 to 0.2775; 5/10 -> 0.2366 to 0.7634;
  // 81/263 -> 0.2553 to 0.3662.
  Interval a = wilsonInterval(0, 10), b = wilsonInterval(5, 10), c = wilsonInterval(81, 263);
  CHECK(a.low == Approx(0.0).margin(1e-12));
  CHECK(a.high == Approx(0.2775).margin(5e-5));
  CHECK(b.low == Approx(0.2366).margin(5e-5));
  CHECK(b.high == Approx(0.7634).margin(5e-5));
  CHECK(c.low == Approx(0.2553).margin(5e-5));
  CHECK(c.high == Approx(0.3662).margin(5e-5));
}

TEST_CASE("ICC forms reproduce Shrout and Fleiss's worked example", "[analysis][icc]") {
  // Shrout & Fleiss (1979), Table 2: 6 targets rated by 4 judges.
  Eigen::MatrixXd x(6, 4);
  x << 9, 2, 5, 8,  //
      6, 1, 3, 2,   //
      8, 4, 6, 8,   //
      7, 1, 2, 6,   //
      10, 5, 6, 9,  //
      6, 2, 4, 7;
  Icc icc = intraclassCorrelation(x);
  CHECK(icc.msr == Approx(11.24).margin(0.005));
  CHECK(icc.msw == Approx(6.26).margin(0.005));
  CHECK(icc.msc == Approx(32.49).margin(0.005));
  CHECK(icc.mse == Approx(1.02).margin(0.005));
  // Table 4.
  CHECK(icc.icc11 == Approx(0.17).margin(0.005));
  CHECK(icc.icc21 == Approx(0.29).margin(0.005));
  CHECK(icc.icc31 == Approx(0.71).margin(0.005));
  CHECK(icc.icc1k == Approx(0.44).margin(0.005));
  CHECK(icc.icc2k == Approx(0.62).margin(0.005));
  CHECK(icc.icc3k == Approx(0.91).margin(0.005));
}

TEST_CASE("a cubic surface reproduces a cubic exactly and reports its fit", "[analysis][surface]") {
  std::vector<double> x, y, z;
  auto f = [](double a, double b) {
    return 1 + 2 * a - b + 0.5 * a * a * b - 3 * b * b * b + a * b;
  };
  for (double a : {0.1, 0.2, 0.3, 0.4, 0.5})
    for (double b : {1.0, 2.0, 3.0, 4.0, 5.0}) {
      x.push_back(a);
      y.push_back(b);
      z.push_back(f(a, b));
    }
  PolynomialSurface s(x, y, z, 3);
  CHECK(s.rSquared() == Approx(1.0).epsilon(1e-12));
  CHECK(s(0.25, 2.5) == Approx(f(0.25, 2.5)).epsilon(1e-9));
  CHECK(s(0.45, 4.2) == Approx(f(0.45, 4.2)).epsilon(1e-9));
  // Three levels on an axis cannot determine a cubic in that axis.
  std::vector<double> x3{0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2},
      y3{0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3};
  std::vector<double> z3(12, 1.0);
  CHECK_THROWS_AS(PolynomialSurface(x3, y3, z3, 3), apparatus::core::Error);
}

TEST_CASE("bias-corrected intervals follow a shifted bootstrap distribution", "[analysis][stats]") {
  std::vector<double> samples;
  for (int i = 0; i < 1000; ++i) samples.push_back(i / 1000.0);
  // Estimate at the median: no correction, the plain percentile interval.
  Interval plain = percentileInterval(samples), centred = biasCorrectedInterval(samples, 0.4995);
  CHECK(centred.low == Approx(plain.low).margin(1e-3));
  CHECK(centred.high == Approx(plain.high).margin(1e-3));
  // Estimate above most replicates (a correlation near 1): the interval moves up and holds it.
  Interval shifted = biasCorrectedInterval(samples, 0.9);
  CHECK(shifted.low > plain.low + 0.2);
  CHECK(shifted.high >= 0.9);
  CHECK(shifted.high <= 0.999);
}

#include "analysis/figures.hpp"

TEST_CASE("tick positions are round numbers inside the range", "[analysis][figures]") {
  std::vector<double> a = niceTicks(0.04, 0.055, 4);
  REQUIRE(a.size() == 4);
  for (int i = 0; i < 4; ++i) CHECK(a[std::size_t(i)] == Approx(0.04 + 0.005 * i).epsilon(1e-12));
  std::vector<double> t = niceTicks(0.05, 0.92, 4);
  REQUIRE(t.size() == 4);
  CHECK(t[0] == Approx(0.2));
  CHECK(t[3] == Approx(0.8));
  CHECK(niceTicks(-1, 1, 4) == std::vector<double>{-1, -0.5, 0, 0.5, 1});
  CHECK(niceTicks(1, 1, 4).empty());
}
