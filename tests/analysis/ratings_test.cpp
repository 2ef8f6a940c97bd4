#include "analysis/exclusions.hpp"
#include "analysis/mean_ratings.hpp"
#include "analysis/normalize.hpp"
#include "analysis/rating_cube.hpp"
#include "analysis/reliability.hpp"
#include "analysis/stats.hpp"
#include "core/error.hpp"
#include "simulated_study.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>

using namespace apparatus::analysis;

namespace {

std::vector<std::string> stimulusIds(const TidyData& data) {
  std::vector<std::string> out;
  for (const auto& s : data.stimuli) out.push_back(s.id);
  return out;
}

}  // namespace

TEST_CASE("normalisation is per participant and scale", "[analysis][ratings]") {
  std::vector<RatingRow> rows;
  auto add = [&](std::string p, std::string scale, double r) {
    RatingRow row;
    row.participant = std::move(p);
    row.scale = std::move(scale);
    row.rating = r;
    rows.push_back(row);
  };
  add("A", "x", 0.2);
  add("A", "x", 0.4);
  add("A", "x", 0.6);
  add("A", "y", 0.9);
  add("B", "x", 0.0);
  add("B", "x", 1.0);
  auto z = normalizeRatings(rows, Normalization::ZScore);
  CHECK(z[0].rating == Approx(-1.0));
  CHECK(z[1].rating == Approx(0.0).margin(1e-12));
  CHECK(z[2].rating == Approx(1.0));
  CHECK(z[3].rating == 0.0);  // a single rating has no spread
  CHECK(z[4].rating == Approx(-std::sqrt(0.5)));
  auto m = normalizeRatings(rows, Normalization::MinMax);
  CHECK(m[0].rating == 0.0);
  CHECK(m[1].rating == Approx(0.5));
  CHECK(m[2].rating == 1.0);
  CHECK(m[3].rating == 0.5);
  CHECK(normalizeRatings(rows, Normalization::None)[0].rating == 0.2);
  CHECK_THROWS_AS(parseNormalization("rank"), apparatus::core::Error);
}

TEST_CASE("mean ratings and their bootstrap intervals cover the population value",
          "[analysis][ratings]") {
  apparatus::test::SimulatedStudy study;
  study.clamp = false;
  TidyData data = study.generate();
  RatingCube cube = buildRatingCube(data.ratings, stimulusIds(data), data.scaleNames());
  REQUIRE(cube.participants.size() == 14);
  REQUIRE(cube.stimuli.size() == 25);
  MeanRatings means = meanRatings(cube, {1000, 0.95, 3});
  CHECK(means.n.minCoeff() == 14);
  CHECK(means.n.maxCoeff() == 14);
  // The cell mean is the mean of participants' means over repetitions.
  double sum = 0;
  for (std::size_t p = 0; p < cube.participants.size(); ++p) sum += cube.at(p, 3, 2);
  CHECK(means.mean(3, 2) == Approx(sum / 14));
  int covered = 0, cells = 0;
  for (std::size_t k = 0; k < study.scales.size(); ++k)
    for (std::size_t i = 0; i < 5; ++i)
      for (std::size_t j = 0; j < 5; ++j) {
        Eigen::Index s = Eigen::Index(i * 5 + j);
        double t = study.truth(k, i, j);
        CHECK(means.ciLow(s, Eigen::Index(k)) <= means.mean(s, Eigen::Index(k)));
        CHECK(means.ciHigh(s, Eigen::Index(k)) >= means.mean(s, Eigen::Index(k)));
        covered += means.ciLow(s, Eigen::Index(k)) <= t && t <= means.ciHigh(s, Eigen::Index(k));
        ++cells;
      }
  // Percentile intervals with 14 participants run a little narrow; the cells also share
  // participants, so the count moves together. A broken bootstrap lands far outside.
  INFO("covered " << covered << " of " << cells);
  CHECK(covered >= 0.80 * cells);
  CHECK(covered <= cells);
  // Same seed, same intervals; another seed, other intervals.
  MeanRatings again = meanRatings(cube, {1000, 0.95, 3});
  CHECK(again.ciLow == means.ciLow);
  MeanRatings other = meanRatings(cube, {1000, 0.95, 4});
  CHECK(other.ciLow != means.ciLow);
}

TEST_CASE("test-retest reliability follows the signal-to-noise ratio", "[analysis][reliability]") {
  apparatus::test::SimulatedStudy study;
  study.clamp = false;
  study.participants = 30;
  study.gainSd = 0;
  study.noise = 0.15;
  TidyData data = study.generate();
  TestRetest retest = testRetest(data.ratings, data.scaleNames());
  REQUIRE(retest.perScale.size() == 30 * 6);
  // Expected r = var(signal) / (var(signal) + noise^2), signal variance over the 25 stimuli.
  for (std::size_t k = 0; k < study.scales.size(); ++k) {
    std::vector<double> t;
    for (std::size_t i = 0; i < 5; ++i)
      for (std::size_t j = 0; j < 5; ++j) t.push_back(study.truth(k, i, j));
    double vs = variance(t) * 24.0 / 25.0;
    double expected = vs / (vs + study.noise * study.noise);
    INFO(study.scales[k].name);
    CHECK(retest.medianPerScale[k].second == Approx(expected).margin(0.08));
  }
}

TEST_CASE("agreement between participants is high for a shared signal and zero for noise",
          "[analysis][reliability]") {
  apparatus::test::SimulatedStudy study;
  study.clamp = false;
  study.scales.push_back({"random", "a", "b", 0.5, 0.0, 0.0});
  TidyData data = study.generate();
  RatingCube cube = buildRatingCube(data.ratings, stimulusIds(data), data.scaleNames());
  auto agreement = interParticipantAgreement(cube);
  REQUIRE(agreement.size() == 7);
  CHECK(agreement[0].icc.icc2k > 0.9);
  CHECK(agreement[0].icc.raters == 14);
  CHECK(agreement[0].icc.targets == 25);
  CHECK(std::abs(agreement[6].icc.icc21) < 0.1);
  CHECK(agreement[6].icc.icc2k < 0.5);
}

TEST_CASE("a limit on dropped frames leaves out those trials' responses, and keeps unrecorded ones",
          "[analysis][exclusions]") {
  apparatus::test::SimulatedStudy study;
  study.participants = 2;
  TidyData data = study.generate();
  REQUIRE(data.ratings.size() > 10);
  for (auto& row : data.ratings) row.droppedFrames = 0;
  data.ratings[0].droppedFrames = 3;
  data.ratings[1].droppedFrames = 1;
  data.ratings[2].droppedFrames = -1;  // not recorded (an old export)
  for (const auto& [limit, dropped] : {std::pair{-1, 0}, std::pair{2, 1}, std::pair{0, 2}}) {
    ExclusionRules rules;
    rules.maxDroppedFrames = limit;
    ExclusionReport report;
    TidyData kept = applyExclusions(data, rules, &report);
    INFO("limit " << limit);
    CHECK(report.droppedFramesDropped == dropped);
    CHECK(kept.ratings.size() == data.ratings.size() - std::size_t(dropped));
    const auto lines = report.describe(rules);
    CHECK((std::find_if(lines.begin(), lines.end(), [](const std::string& l) {
             return l.find("dropped more than") != std::string::npos;
           }) != lines.end()) == (limit >= 0));
  }
}

TEST_CASE("exclusions remove practice, slow responses and unreliable participants",
          "[analysis][exclusions]") {
  apparatus::test::SimulatedStudy study;
  study.participants = 6;
  TidyData data = study.generate();
  // P07 answers at random; P01's first trial is practice; one response was very slow.
  apparatus::core::Pcg32 rng(99);
  for (auto row : std::vector<RatingRow>(data.ratings.begin(), data.ratings.begin() + 300)) {
    row.participant = "P07";
    row.session = "P07-1";
    row.rating = rng.nextDouble();
    data.ratings.push_back(row);
  }
  for (auto& row : data.ratings)
    if (row.participant == "P01" && row.trial == 0) row.practice = true;
  data.ratings[100].rtMs = 120000;
  ExclusionRules rules;
  rules.maxRtMs = 60000;
  rules.minRetest = 0.5;
  rules.participants = {"P03", "P99"};
  ExclusionReport report;
  TidyData kept = applyExclusions(data, rules, &report);
  CHECK(report.practiceDropped == 6);
  CHECK(report.tooSlowDropped == 1);
  REQUIRE(report.participants.size() == 2);
  CHECK(report.participants[0].participant == "P03");
  CHECK(report.participants[1].participant == "P07");
  CHECK(report.participants[1].reason.find("test-retest") != std::string::npos);
  auto participants = kept.participants();
  CHECK(participants.size() == 5);
  CHECK(std::find(participants.begin(), participants.end(), "P07") == participants.end());
  CHECK(report.ratingsKept == int(kept.ratings.size()));
  CHECK(int(kept.ratings.size()) == 6 * 300 - 6 - 1 - 300);
  // Completion: keep 120 of P07's 300 responses.
  TidyData partial = data;
  int seen = 0;
  std::erase_if(partial.ratings,
                [&](const RatingRow& r) { return r.participant == "P07" && ++seen > 120; });
  ExclusionRules completion;
  completion.minCompletion = 0.9;
  ExclusionReport report2;
  applyExclusions(partial, completion, &report2);
  REQUIRE(report2.participants.size() == 1);
  CHECK(report2.participants[0].participant == "P07");
  CHECK_FALSE(report.describe(rules).empty());
}
