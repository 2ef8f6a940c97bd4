#include "analysis/csv.hpp"
#include "analysis/report.hpp"
#include "analysis/study_analysis.hpp"
#include "core/file_io.hpp"
#include "simulated_study.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus::analysis;

namespace {

// Correlates known in closed form for the simulated study: one is the haze factor itself, one
// is the blur factor, one is unrelated to any rating.
CorrelateProvider simulatedCorrelates(const apparatus::test::SimulatedStudy& study) {
  return [study](const StimulusInfo& s) -> std::vector<CorrelateValue> {
    auto x = s.value("alpha_w"), y = s.value("ratio_n");
    if (!x || !y) return {};
    double u = study.u(*x), v = study.v(*y);
    return {{"halo_energy", study.f2(u, v)}, {"alpha_c", study.f1(u, v)},
            {"unrelated", std::sin(37.0 * u + 11.0 * v)}};
  };
}

}  // namespace

TEST_CASE("the study analysis joins ratings, correlates and choices", "[analysis][report]") {
  apparatus::test::SimulatedStudy study;
  TidyData data = study.generate();
  apparatus::test::SimulatedTwoAfc twoAfc;
  twoAfc.addTo(data);
  AnalysisOptions options;
  options.bootstrap.replicates = 300;
  options.psychometric.bootstrap = 100;
  StudyAnalysis a = analyzeStudy(data, options, simulatedCorrelates(study));
  REQUIRE(a.ratings);
  REQUIRE(a.choices);
  const RatingResults& r = *a.ratings;
  CHECK(r.focusScale == "hazy");
  CHECK(r.xAxis == "alpha_w");
  CHECK(r.yAxis == "ratio_n");
  // The warp stimuli were never rated: they have no mean and stay out of the PCA.
  REQUIRE(r.pca);
  CHECK(r.pca->observations.size() == 25);
  const Correlation* halo = findCorrelation(r, "halo_energy", "hazy");
  REQUIRE(halo);
  CHECK(halo->n == 25);
  CHECK(halo->pearson > 0.95);
  // The interval is tight around an estimate this close to 1.
  CHECK(halo->pearsonCi.low <= halo->pearsonCi.high);
  CHECK(std::abs(halo->pearsonCi.low - halo->pearson) < 0.01);
  CHECK(std::abs(halo->pearsonCi.high - halo->pearson) < 0.01);
  // A weak correlation has a wider interval that holds its estimate.
  const Correlation* weak = findCorrelation(r, "unrelated", "hazy");
  REQUIRE(weak);
  CHECK(weak->pearsonCi.low < weak->pearson);
  CHECK(weak->pearsonCi.high > weak->pearson);
  CHECK(weak->pearsonCi.high - weak->pearsonCi.low > 0.02);
  const Correlation* unrelated = findCorrelation(r, "unrelated", "hazy");
  REQUIRE(unrelated);
  CHECK(std::abs(unrelated->pearson) < 0.5);
  const Correlation* blur = findCorrelation(r, "alpha_c", "sharp");
  REQUIRE(blur);
  CHECK(blur->pearson < -0.95);  // "sharp" runs from sharp (0) to blurry (1); f1 is its opposite
  // 2AFC: pooled and per participant, every family.
  const PsychometricFit* pooled =
      findFit(*a.choices, kAllParticipants, PsychometricFamily::CumulativeGaussian);
  REQUIRE(pooled);
  REQUIRE(pooled->ok);
  CHECK(pooled->threshold == Approx(twoAfc.threshold).margin(0.03));
  CHECK(a.choices->fits.size() == 3 * (1 + 6));
  int pooledTrials = 0;
  for (const auto& p : a.choices->percentCorrect)
    if (p.participant == kAllParticipants && p.condition.empty()) pooledTrials = p.trials;
  CHECK(pooledTrials == 6 * 20 * 6);
  std::string h = headline(a);
  CHECK(h.find("PC1 + PC2 explain") != std::string::npos);
  CHECK(h.find("hazy vs halo_energy") != std::string::npos);
  CHECK(h.find("2AFC:") != std::string::npos);
}

TEST_CASE("the report folder holds the tables, figures and a self-contained HTML",
          "[analysis][report]") {
  apparatus::test::SimulatedStudy study;
  study.participants = 5;
  TidyData data = study.generate();
  apparatus::test::SimulatedTwoAfc twoAfc;
  twoAfc.participants = 2;
  twoAfc.addTo(data);
  AnalysisOptions options;
  options.bootstrap.replicates = 100;
  options.psychometric.bootstrap = 50;
  StudyAnalysis a = analyzeStudy(data, options, simulatedCorrelates(study));
  apparatus::test::TempDir dir;
  ReportOptions ro;
  ro.formats.svg = false;  // the PNGs are what the HTML embeds; SVG is the same drawing
  ReportFiles files = writeReport(a, dir.path(), ro);
  for (const char* name :
       {"report.html", "report.md", "mean_ratings.csv", "pca.csv", "loadings.csv", "scores.csv",
        "correlations.csv", "reliability.csv", "agreement.csv", "percent_correct.csv",
        "psychometric.csv", "figures/rating_maps.png", "figures/scale_directions.png",
        "figures/correlate_maps.png", "figures/psychometric.png",
        "figures/psychometric_participants.png"}) {
    INFO(name);
    CHECK(std::filesystem::exists(dir / name));
  }
  CsvTable means =
      parseCsv(apparatus::core::readFile(dir / "mean_ratings.csv"), "mean_ratings.csv");
  CHECK(std::vector<std::string>(means.header.begin(), means.header.begin() + 6) ==
        std::vector<std::string>{"stimulus_id", "scale", "mean", "ci_low", "ci_high", "n"});
  CHECK(means.rows.size() == 25 * 6);  // the 7 warp stimuli of the 2AFC part were never rated
  CsvTable pca = parseCsv(apparatus::core::readFile(dir / "pca.csv"), "pca.csv");
  REQUIRE(pca.rows.size() == 6);
  double sum = 0;
  for (const auto& row : pca.rows) sum += std::stod(row[1]);
  CHECK(sum == Approx(1.0));
  CsvTable loadings = parseCsv(apparatus::core::readFile(dir / "loadings.csv"), "loadings.csv");
  CHECK(loadings.header[0] == "scale");
  CHECK(loadings.header[1] == "pc1");
  CsvTable corr = parseCsv(apparatus::core::readFile(dir / "correlations.csv"), "correlations.csv");
  CHECK(std::vector<std::string>(corr.header.begin(), corr.header.begin() + 6) ==
        std::vector<std::string>{"correlate", "scale", "pearson", "spearman", "ci_low", "ci_high"});
  CHECK(corr.rows.size() == 3 * 6);
  std::string html = apparatus::core::readFile(dir / "report.html");
  CHECK(html.find("data:image/png;base64,iVBORw0KGgo") != std::string::npos);  // an embedded PNG
  CHECK(html.find("<img src=\"figures/") == std::string::npos);  // nothing outside the file
  std::string md = apparatus::core::readFile(dir / "report.md");
  CHECK(md.find("![") != std::string::npos);
  CHECK(md.find("ICC(2,k)") != std::string::npos);
}
