#include "analysis/binomial.hpp"
#include "analysis/psychometric.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace apparatus::analysis;

namespace {

struct Truth {
  PsychometricFamily family;
  double a, b, lapse;
};

std::vector<PsychometricPoint> simulate(const Truth& t, const std::vector<double>& levels,
                                        int trials, apparatus::core::Pcg32& rng) {
  std::vector<PsychometricPoint> points;
  for (double x : levels) {
    double p = psychometricValue(t.family, x, t.a, t.b, 0.5, t.lapse);
    int k = 0;
    for (int i = 0; i < trials; ++i) k += rng.nextDouble() < p;
    points.push_back({x, trials, k});
  }
  return points;
}

}  // namespace

TEST_CASE("threshold and slope have their closed forms", "[analysis][psychometric]") {
  using F = PsychometricFamily;
  for (F f : {F::CumulativeGaussian, F::Logistic, F::Weibull}) {
    double a = 0.8, b = f == F::Weibull ? 3.0 : 0.2;
    double t = psychometricThreshold(f, a, b);
    CHECK(psychometricCore(f, t, a, b) == Approx(0.5).epsilon(1e-12));
    double h = 1e-6;
    double numeric =
        (psychometricCore(f, t + h, a, b) - psychometricCore(f, t - h, a, b)) / (2 * h);
    CHECK(psychometricSlope(f, a, b) == Approx(numeric).epsilon(1e-6));
  }
  // With guess 0.5 and no lapse, the threshold is the 75 %-correct point.
  CHECK(psychometricValue(F::Logistic, 0.3, 0.3, 0.1, 0.5, 0.0) == Approx(0.75));
}

TEST_CASE("deviance is zero for a perfect fit and matches the formula otherwise",
          "[analysis][psychometric]") {
  std::vector<PsychometricPoint> pts{{1, 10, 5}, {2, 10, 8}, {3, 20, 20}};
  CHECK(binomialDeviance(pts, {0.5, 0.8, 1.0}) == Approx(0.0).margin(1e-9));
  double expected = 2 * (5 * std::log(5 / 6.0) + 5 * std::log(5 / 4.0));
  CHECK(binomialDeviance({{1, 10, 5}}, {0.6}) == Approx(expected));
}

TEST_CASE("maximum-likelihood fits recover the simulated parameters of every family",
          "[analysis][psychometric]") {
  using F = PsychometricFamily;
  apparatus::core::Pcg32 rng(2024, 5);
  std::vector<double> levels{0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.7};
  for (Truth t : {Truth{F::CumulativeGaussian, 0.2, 0.06, 0.02},
                  Truth{F::Logistic, 0.22, 0.04, 0.03}, Truth{F::Weibull, 0.25, 3.0, 0.01}}) {
    auto points = simulate(t, levels, 2000, rng);
    PsychometricOptions options;
    options.bootstrap = 0;
    PsychometricFit fit = fitPsychometric(points, t.family, options);
    INFO(toString(t.family));
    REQUIRE(fit.ok);
    CHECK(fit.threshold == Approx(psychometricThreshold(t.family, t.a, t.b)).epsilon(0.03));
    CHECK(fit.slope == Approx(psychometricSlope(t.family, t.a, t.b)).epsilon(0.08));
    CHECK(fit.lapse == Approx(t.lapse).margin(0.015));
    CHECK(fit.devianceDof == 7);
    // With the true model the deviance is chi-square with about 7 degrees of freedom.
    CHECK(fit.deviance < 24.3);  // 0.1 % upper critical value of chi-square(7)
    // Another family describes the same data less well or equally, never better by much.
    PsychometricFit other =
        fitPsychometric(points, t.family == F::Weibull ? F::Logistic : F::Weibull, options);
    CHECK(other.deviance > fit.deviance - 5.0);
  }
}

TEST_CASE("parametric-bootstrap intervals cover the true threshold about 95 % of the time",
          "[analysis][psychometric]") {
  // 200 simulated experiments, 7 levels x 40 trials each, 150 bootstrap replicates per fit.
  Truth t{PsychometricFamily::CumulativeGaussian, 0.2, 0.08, 0.02};
  std::vector<double> levels{0.02, 0.08, 0.14, 0.2, 0.26, 0.32, 0.4};
  apparatus::core::Pcg32 rng(77, 1);
  const int experiments = 200;
  int thresholdCovered = 0, slopeCovered = 0, ok = 0;
  double trueThreshold = psychometricThreshold(t.family, t.a, t.b);
  double trueSlope = psychometricSlope(t.family, t.a, t.b);
  for (int e = 0; e < experiments; ++e) {
    auto points = simulate(t, levels, 40, rng);
    PsychometricOptions options;
    options.bootstrap = 150;
    options.seed = std::uint64_t(e) + 1;
    PsychometricFit fit = fitPsychometric(points, t.family, options);
    if (!fit.ok || fit.bootstrapOk < 140) continue;
    ++ok;
    thresholdCovered +=
        fit.thresholdCi.low <= trueThreshold && trueThreshold <= fit.thresholdCi.high;
    slopeCovered += fit.slopeCi.low <= trueSlope && trueSlope <= fit.slopeCi.high;
  }
  double thresholdRate = double(thresholdCovered) / ok, slopeRate = double(slopeCovered) / ok;
  INFO("threshold coverage " << thresholdRate << ", slope coverage " << slopeRate << " over "
                             << ok);
  CHECK(ok == experiments);
  // Binomial sd of a 95 % rate over 200 experiments is 1.5 %; the band allows for the known
  // slight under-coverage of percentile intervals with few trials.
  CHECK(thresholdRate >= 0.88);
  CHECK(thresholdRate <= 0.99);
  CHECK(slopeRate >= 0.85);
  CHECK(slopeRate <= 0.995);
}

TEST_CASE("fits refuse data they cannot determine", "[analysis][psychometric]") {
  PsychometricOptions options;
  options.bootstrap = 0;
  auto one = fitPsychometric({{0.1, 10, 6}, {0.1, 5, 4}}, PsychometricFamily::Logistic, options);
  CHECK_FALSE(one.ok);
  // Two levels determine location and scale exactly once the lapse is fixed at 0.
  auto two = fitPsychometric({{0.1, 10, 6}, {0.2, 10, 9}}, PsychometricFamily::Logistic, options);
  REQUIRE(two.ok);
  CHECK_FALSE(two.note.empty());
  CHECK(two.lapse == 0.0);
  CHECK(two.devianceDof == 0);
  CHECK(two.deviance == Approx(0.0).margin(1e-6));
  CHECK(two(0.1) == Approx(0.6).margin(1e-4));
  CHECK(two(0.2) == Approx(0.9).margin(1e-4));
  auto weibull = fitPsychometric({{0.0, 10, 5}, {0.1, 10, 7}, {0.2, 10, 9}},
                                 PsychometricFamily::Weibull, options);
  CHECK_FALSE(weibull.ok);
  CHECK(weibull.problem.find("above 0") != std::string::npos);
  CHECK_THROWS_AS(parsePsychometricFamily("probit2"), apparatus::core::Error);
}

#include "analysis/two_afc.hpp"

TEST_CASE("percent correct counts each choice once per group, with Wilson intervals",
          "[analysis][psychometric]") {
  std::vector<ChoiceRow> rows;
  for (int i = 0; i < 20; ++i) {
    ChoiceRow c;
    c.participant = i < 10 ? "A" : "B";
    c.condition = i % 2 ? "hard" : "";  // half without a condition label
    c.level = i % 2 ? 0.1 : 0.5;
    c.correct = i % 4 == 3 ? 0 : 1;
    c.rtMs = i == 0 ? kNaN : 400 + 10 * i;  // the first choice has no response time
    rows.push_back(c);
  }
  ChoiceRow noAnswer;
  noAnswer.participant = "A";
  noAnswer.correct = -1;  // no expected member: not counted
  rows.push_back(noAnswer);
  auto pc = percentCorrect(rows);
  auto find = [&](const std::string& p, const std::string& c) -> const PercentCorrect* {
    for (const auto& x : pc)
      if (x.participant == p && x.condition == c) return &x;
    return nullptr;
  };
  const PercentCorrect* all = find(kAllParticipants, "");
  REQUIRE(all);
  CHECK(all->trials == 20);
  CHECK(all->correct == 15);
  CHECK(all->ci.low == Approx(wilsonInterval(15, 20).low));
  const PercentCorrect* hard = find(kAllParticipants, "hard");
  REQUIRE(hard);
  CHECK(hard->trials == 10);
  CHECK(hard->correct == 5);
  CHECK(hard->level == Approx(0.1));
  // Medians over the choices with a response time: "hard" holds i = 1, 3, ..., 19 (410 to 590
  // ms, median 500), A holds i = 1..9 (410 to 490, median 450), everyone i = 1..19 (500).
  CHECK(hard->medianRtMs == Approx(500));
  CHECK(all->medianRtMs == Approx(500));
  REQUIRE(find("A", ""));
  CHECK(find("A", "")->trials == 10);
  CHECK(find("A", "")->medianRtMs == Approx(450));
  CHECK(find("B", "")->medianRtMs == Approx(545));  // i = 10..19: (540 + 550) / 2
  auto points = psychometricPoints(rows, kAllParticipants);
  REQUIRE(points.size() == 2);
  CHECK(points[0].level == Approx(0.1));
  CHECK(points[0].trials == 10);
}
