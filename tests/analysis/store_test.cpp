// Study databases written through the real planning and store code, answered by a model with
// known structure, then loaded, exported and analysed.
#include "analysis/csv.hpp"
#include "analysis/load.hpp"
#include "analysis/material_correlates.hpp"
#include "analysis/study_analysis.hpp"
#include "analysis/tidy_csv.hpp"
#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/rng.hpp"
#include "experiments/plan.hpp"
#include "experiments/store.hpp"
#include "protocols/protocol.hpp"
#include "protocols/stimulus_spec.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>

using namespace apparatus;
using analysis::TidyData;

namespace {

const char* kRatingProtocol = R"(apparatus: 1
name: analysis-test-rating
seed: 11
stimuli:
  space:
    alpha_w: [0.0833, 0.1125, 0.1417, 0.1708, 0.2]
    ratio_n: [1/6, 2/6, 3/6, 4/6, 5/6]
  define:
    k_total: 0.95
  material:
    model: hazy-gloss
    alpha_n: 0.0396
    alpha_w: alpha_w
    k_n: ratio_n * k_total
    k_w: (1 - ratio_n) * k_total
  shape: {kind: sphere}
  lighting: {kind: procedural, preset: studio}
  animation: {kind: none}
  render: {size: 32, min_spp: 1, max_spp: 4}
experiment:
  task: rating
  scales:
    - {name: blurry, left: sharp, right: blurry}
    - {name: unpolished, left: polished, right: unpolished}
    - {name: hazy, left: not hazy, right: hazy}
    - {name: coated, left: not coated, right: coated}
  repetitions: 2
  order: shuffle
  practice: {trials: 2}
)";

const char* kChoiceProtocol = R"(apparatus: 1
name: analysis-test-2afc
seed: 12
stimuli:
  space:
    object: [1, 2]
    alpha: [0, -0.8, -0.4, -0.2, 0.2, 0.4, 0.8]
  material: {model: hazy-gloss, alpha_n: 0.0396, alpha_w: 0.1125, k_n: 0.6, k_w: 0.35}
  shape: {kind: blob, seed: object}
  lighting: {kind: procedural, preset: studio}
  animation: {kind: none}
  render: {size: 32, min_spp: 1, max_spp: 4}
  manipulations:
    - {kind: flow-warp, alpha: alpha}
experiment:
  task: 2afc
  question: Which looks sharper?
  pairs: {kind: reference, reference: {alpha: 0}}
  correct: {choose: lower, variable: alpha}
  repetitions: 6
)";

protocols::Protocol loadProtocol(const char* text) {
  protocols::LoadOptions lo;
  lo.checkFiles = false;
  return protocols::loadFromString(text, "test.yaml", APPARATUS_SOURCE_DIR, lo);
}

stimuli::Manifest manifestOf(const protocols::Protocol& p) {
  stimuli::Manifest m;
  m.protocolName = p.name;
  m.protocolHash = p.hash;
  m.softwareVersion = "test";
  for (const auto& spec : protocols::expand(p)) {
    stimuli::ManifestStimulus s;
    s.id = spec.id;
    s.seed = spec.seed;
    s.space = spec.space;
    s.params = spec.params;
    m.stimuli.push_back(s);
  }
  return m;
}

// The model of the simulated raters: blurry and unpolished follow the lobe ratio, hazy and
// coated a haze factor large only for a wide, prominent wide lobe.
double truth(const std::string& scale, double alphaW, double ratioN) {
  double u = (alphaW - 0.0833) / (0.2 - 0.0833), v = (ratioN - 1.0 / 6) / (4.0 / 6);
  double blur = 1 - v, haze = u * (1 - v);
  if (scale == "blurry") return 0.15 + 0.7 * blur;
  if (scale == "unpolished") return 0.2 + 0.6 * blur;
  if (scale == "hazy") return 0.1 + 0.8 * haze;
  return 0.15 + 0.7 * haze;
}

struct Study {
  test::TempDir dir{"apparatus-analysis-store"};
  std::string db = dir / "study.sqlite";
  int participants = 4;
};

// `renameIds`: give every stimulus another hash suffix, as an older apparatus that resolved
// the protocol to slightly different parameters would have.
void writeRatingSessions(const std::string& db, int participants, std::uint64_t seed,
                         bool renameIds = false) {
  protocols::Protocol p = loadProtocol(kRatingProtocol);
  stimuli::Manifest m = manifestOf(p);
  if (renameIds)
    for (auto& s : m.stimuli) s.id = s.id.substr(0, s.id.rfind('-')) + "-0ld1d5ee";
  experiments::Store store = experiments::Store::open(db);
  core::Pcg32 rng(seed);
  auto gauss = [&rng] {
    double a = std::max(rng.nextDouble(), 1e-300), b = rng.nextDouble();
    return std::sqrt(-2 * std::log(a)) * std::cos(6.283185307179586 * b);
  };
  for (int i = 0; i < participants; ++i) {
    experiments::PlanInput in;
    in.experiment = &p.experiment;
    in.stimuli = experiments::planStimuli(m);
    in.counterbalance = i;
    in.seed = experiments::sessionSeed(p.seed, fmt::format("P{:02d}", i + 1), 1);
    std::vector<experiments::PlannedTrial> plan = experiments::plan(in);
    experiments::NewSession ns;
    ns.participant = fmt::format("P{:02d}", i + 1);
    ns.protocol = {p.name, p.hash, p.text};
    ns.manifest = &m;
    ns.seed = in.seed;
    ns.counterbalance = i;
    ns.observer = "test-model";
    ns.softwareVersion = "test";
    std::int64_t id = store.createSession(ns, plan);
    for (const auto& t : plan) {
      const stimuli::ManifestStimulus* s = m.find(t.stimulusIds[0]);
      experiments::TrialResult r;
      r.onsetNs = 1000;
      r.responseNs = 2000000000;
      r.rtMs = 1500 + 10 * t.index;
      for (const auto& scale : p.experiment.scales) {
        double v =
            truth(scale.name, s->space.at("alpha_w"), s->space.at("ratio_n")) + 0.05 * gauss();
        r.ratings.push_back({scale.name, std::clamp(v, 0.0, 1.0), 0, 0, 1});
      }
      store.commitTrial(id, t, r);
    }
    store.setStatus(id, experiments::SessionStatus::Completed);
  }
}

void writeChoiceSessions(const std::string& db, int participants, std::uint64_t seed) {
  protocols::Protocol p = loadProtocol(kChoiceProtocol);
  stimuli::Manifest m = manifestOf(p);
  experiments::Store store = experiments::Store::open(db);
  core::Pcg32 rng(seed);
  for (int i = 0; i < participants; ++i) {
    std::string code = fmt::format("W{:02d}", i + 1);
    experiments::PlanInput in;
    in.experiment = &p.experiment;
    in.stimuli = experiments::planStimuli(m);
    in.seed = experiments::sessionSeed(p.seed, code, 1);
    std::vector<experiments::PlannedTrial> plan = experiments::plan(in);
    experiments::NewSession ns;
    ns.participant = code;
    ns.protocol = {p.name, p.hash, p.text};
    ns.manifest = &m;
    ns.seed = in.seed;
    ns.softwareVersion = "test";
    std::int64_t id = store.createSession(ns, plan);
    for (const auto& t : plan) {
      REQUIRE(t.targetPosition >= 0);
      double a0 = m.find(t.stimulusIds[0])->space.at("alpha"),
             a1 = m.find(t.stimulusIds[1])->space.at("alpha");
      double d = std::abs(a0 - a1);
      double pc = analysis::psychometricValue(analysis::PsychometricFamily::CumulativeGaussian, d,
                                              0.3, 0.15, 0.5, 0.02);
      experiments::TrialResult r;
      r.rtMs = 700;
      bool right = rng.nextDouble() < pc;
      r.choice = experiments::Choice{right ? t.targetPosition : 1 - t.targetPosition, "f", 0};
      store.commitTrial(id, t, r);
    }
  }
}

}  // namespace

TEST_CASE("a rating database loads into tidy tables with the protocol's scales and stimuli",
          "[analysis][store]") {
  Study study;
  writeRatingSessions(study.db, study.participants, 3);
  TidyData data = analysis::loadStore(study.db);
  CHECK(data.protocolName == "analysis-test-rating");
  REQUIRE(data.scales.size() == 4);
  CHECK(data.scales[0].name == "blurry");
  CHECK(data.scales[0].left == "sharp");
  REQUIRE(data.stimuli.size() == 25);
  CHECK(data.spaceNames() == std::vector<std::string>{"alpha_w", "ratio_n"});
  CHECK(data.stimuli[0].text.at("material.model") == "hazy-gloss");
  CHECK(data.stimuli[0].numeric.at("material.k_n") == Approx(0.95 / 6).epsilon(1e-12));
  CHECK(data.sessions == 4);
  CHECK(data.simulatedSessions == 4);
  // 4 participants x (2 practice + 50) trials x 4 scales.
  CHECK(data.ratings.size() == 4 * 52 * 4);
  int practice = 0;
  for (const auto& r : data.ratings) {
    practice += r.practice;
    CHECK((r.repetition == 1 || r.repetition == 2 || r.practice));
  }
  CHECK(practice == 4 * 2 * 4);
  CHECK_THROWS_AS(analysis::loadStore(study.db, {"no-such-protocol", {}}), core::Error);
}

TEST_CASE(
    "stimulus parameters come from the stored stimulus set, not from re-expanding the protocol",
    "[analysis][store]") {
  // The sessions ran with a stimulus set whose ids this version's expansion of the protocol
  // does not give (as after a change of defaults): the stored set still names them all.
  Study study;
  writeRatingSessions(study.db, 1, 8, true);
  TidyData data = analysis::loadStore(study.db);
  REQUIRE(data.stimuli.size() == 25);
  for (const auto& r : data.ratings) {
    const analysis::StimulusInfo* s = data.findStimulus(r.stimulusId);
    REQUIRE(s);
    CHECK(s->id.substr(s->id.size() - 8) == "0ld1d5ee");
    CHECK(s->numeric.count("material.k_n") == 1);
  }
  CHECK(data.notes.empty());
}

TEST_CASE("the analysis of a stored two-factor study finds the two factors and the halo correlate",
          "[analysis][store]") {
  Study study;
  writeRatingSessions(study.db, 6, 4);
  TidyData data = analysis::loadStore(study.db);
  analysis::AnalysisOptions options;
  options.bootstrap.replicates = 200;
  analysis::MaterialCorrelateOptions mco;
  mco.sliceMoments = false;  // the quadrature is covered by the materials tests
  analysis::StudyAnalysis a =
      analysis::analyzeStudy(data, options, analysis::materialCorrelateProvider(mco));
  REQUIRE(a.ratings);
  REQUIRE(a.ratings->pca);
  const analysis::Pca& pca = *a.ratings->pca;
  CHECK(pca.explainedVarianceRatio(0) + pca.explainedVarianceRatio(1) > 0.9);
  // Grouped as the model says: blurry with unpolished, hazy with coated.
  auto angle = [&](const std::string& a, const std::string& b) {
    Eigen::Index i = -1, j = -1;
    for (std::size_t k = 0; k < pca.variables.size(); ++k) {
      if (pca.variables[k] == a) i = Eigen::Index(k);
      if (pca.variables[k] == b) j = Eigen::Index(k);
    }
    REQUIRE(i >= 0);
    REQUIRE(j >= 0);
    double x = pca.loadings(i, 0) * pca.loadings(j, 0) + pca.loadings(i, 1) * pca.loadings(j, 1);
    double n = std::hypot(pca.loadings(i, 0), pca.loadings(i, 1)) *
               std::hypot(pca.loadings(j, 0), pca.loadings(j, 1));
    return std::acos(std::clamp(x / n, -1.0, 1.0)) * 180 / M_PI;
  };
  CHECK(angle("blurry", "unpolished") < 10);
  CHECK(angle("hazy", "coated") < 10);
  CHECK(angle("blurry", "hazy") > 30);
  CHECK(a.exclusions.practiceDropped == 6 * 2 * 4);
  // The model's haze factor u (1 - v) rises with alpha_w and the wide lobe's share, as the
  // halo energy does: the hazy ratings correlate with it more than with the kurtosis.
  const analysis::Correlation* halo = analysis::findCorrelation(*a.ratings, "halo_energy", "hazy");
  const analysis::Correlation* hunter5 = analysis::findCorrelation(*a.ratings, "hunter_5", "hazy");
  REQUIRE(halo);
  REQUIRE(hunter5);
  CHECK(halo->n == 25);
  CHECK(halo->pearson > 0.7);
  CHECK(std::isfinite(hunter5->pearson));
}

TEST_CASE("a 2AFC database gives levels as distances from the reference and recovers the threshold",
          "[analysis][store]") {
  Study study;
  writeChoiceSessions(study.db, 5, 9);
  TidyData data = analysis::loadStore(study.db);
  CHECK(data.levelName == "|alpha|");
  CHECK(data.question == "Which looks sharper?");
  // 2 objects x 6 warped versions x 6 repetitions per participant.
  REQUIRE(data.choices.size() == 5 * 2 * 6 * 6);
  for (const auto& c : data.choices) {
    REQUIRE(c.correct >= 0);
    CHECK((c.level == Approx(0.2) || c.level == Approx(0.4) || c.level == Approx(0.8)));
    CHECK(c.condition.find("alpha=") != std::string::npos);
  }
  analysis::AnalysisOptions options;
  options.psychometric.bootstrap = 100;
  analysis::StudyAnalysis a = analysis::analyzeStudy(data, options);
  REQUIRE(a.choices);
  const analysis::PsychometricFit* fit = analysis::findFit(
      *a.choices, analysis::kAllParticipants, analysis::PsychometricFamily::CumulativeGaussian);
  REQUIRE(fit);
  REQUIRE(fit->ok);
  CHECK(fit->threshold == Approx(0.3).margin(0.08));
}

TEST_CASE("apparatus export writes a CSV that reads back to the database's tables",
          "[analysis][store][cli]") {
  Study study;
  writeRatingSessions(study.db, 2, 5);
  writeChoiceSessions(study.db, 2, 6);
  std::string csv = study.dir / "study.csv";
  auto r = test::runApparatus({"export", study.db, "--format", "csv", "-o", csv});
  INFO(r.out << r.err);
  REQUIRE(r.exitCode == 0);
  TidyData direct = analysis::loadStore(study.db);
  TidyData back = analysis::readTidyCsv(csv);
  CHECK(back.protocolName == direct.protocolName);
  REQUIRE(back.ratings.size() == direct.ratings.size());
  REQUIRE(back.choices.size() == direct.choices.size());
  for (std::size_t i = 0; i < back.ratings.size(); ++i) {
    CHECK(back.ratings[i].rating == direct.ratings[i].rating);
    CHECK(back.ratings[i].stimulusId == direct.ratings[i].stimulusId);
  }
  for (std::size_t i = 0; i < back.choices.size(); ++i) {
    CHECK(back.choices[i].chosen == direct.choices[i].chosen);
    CHECK(back.choices[i].level == direct.choices[i].level);
  }
  // The rated stimuli come back with their parameters.
  REQUIRE(back.findStimulus(direct.ratings[0].stimulusId));
  CHECK(back.findStimulus(direct.ratings[0].stimulusId)->numeric ==
        direct.findStimulus(direct.ratings[0].stimulusId)->numeric);
  auto bad = test::runApparatus({"export", study.db, "--format", "xlsx", "-o", csv});
  CHECK(bad.exitCode == 1);
  CHECK(bad.err.find("csv") != std::string::npos);
}

TEST_CASE("apparatus analyze writes the report of a database and prints the headline",
          "[analysis][store][cli]") {
  Study study;
  writeRatingSessions(study.db, 3, 7);
  std::string out = study.dir / "report";
  auto r = test::runApparatus({"analyze", study.db, "-o", out, "--bootstrap", "100", "--no-svg"});
  INFO(r.out << r.err);
  REQUIRE(r.exitCode == 0);
  CHECK(r.out.find("PC1 + PC2 explain") != std::string::npos);
  CHECK(r.out.find("hazy vs halo_energy") != std::string::npos);
  CHECK(r.out.find("simulated") != std::string::npos);
  CHECK(r.out.find("report.html") != std::string::npos);
  for (const char* f : {"report.html", "report.md", "mean_ratings.csv", "pca.csv", "loadings.csv",
                        "correlations.csv", "figures/rating_maps.png",
                        "figures/scale_directions.png", "figures/correlate_maps.png"}) {
    INFO(f);
    CHECK(std::filesystem::exists(std::filesystem::path(out) / f));
  }
  auto missing = test::runApparatus({"analyze", study.dir / "nothing.sqlite", "-o", out});
  CHECK(missing.exitCode == 1);
  auto badOption = test::runApparatus({"analyze", study.db, "-o", out, "--normalize", "rank"});
  CHECK(badOption.exitCode == 1);
  CHECK(badOption.err.find("zscore") != std::string::npos);
}

// Whether the rows' practice trials are the plan's first (trials 0 and 1 here).
static bool practiceComesFirst(const TidyData& data) {
  for (const auto& r : data.ratings)
    if (r.practice != (r.trial < 2)) return false;
  return !data.ratings.empty();
}

TEST_CASE(
    "the report says how each session ran: refresh, dropped frames, resumes and early presses",
    "[analysis][store]") {
  Study study;
  protocols::Protocol p = loadProtocol(kRatingProtocol);
  stimuli::Manifest m = manifestOf(p);
  {
    experiments::Store store = experiments::Store::open(study.db);
    experiments::PlanInput in;
    in.experiment = &p.experiment;
    in.stimuli = experiments::planStimuli(m);
    in.seed = 5;
    std::vector<experiments::PlannedTrial> plan = experiments::plan(in);
    REQUIRE(plan.size() >= 10);
    experiments::NewSession ns;
    ns.participant = "P07";
    ns.protocol = {p.name, p.hash, p.text};
    ns.manifest = &m;
    ns.seed = in.seed;
    ns.displayName = "lab-a";
    ns.softwareVersion = "test";
    const std::int64_t id = store.createSession(ns, plan);
    store.addEvent(id, std::nullopt, {"start", 1, 0, ""});
    store.addEvent(id, std::nullopt, {"display", 2, 0, "window 1920x1080; 59.951 Hz measured"});
    // Ten trials answered over two runs: 60 flips each at 59.95 Hz (60.02 Hz in the last
    // two), frames dropped in trials 3 (2 frames) and 7 (1), the worst flip 21.5 ms late,
    // one time-out, one focus loss, one Escape cancelled and three early presses.
    for (int k = 0; k < 10; ++k) {
      if (k == 6) {
        store.addEvent(id, k, {"resume", 3, 0, "at trial 6"});
        store.addEvent(id, std::nullopt, {"display", 4, 0, "window 1920x1080; 60.020 Hz measured"});
      }
      const experiments::PlannedTrial& t = plan[std::size_t(k)];
      experiments::TrialResult r;
      r.onsetNs = 1000;
      r.responseNs = 2'000'000'000;
      r.rtMs = 1999.999;
      r.flipSummary = {60, k == 3 ? 2 : k == 7 ? 1 : 0, k >= 8 ? 60.02 : 59.95, 16.68,
                       k == 3 ? 21.5 : 0.4};
      if (k == 5) {
        r.timedOut = true;
      } else {
        for (const auto& scale : p.experiment.scales)
          r.ratings.push_back({scale.name, 0.5, 0, 0, 1});
      }
      if (k == 2)
        r.events = {{"early-input", 5, 0, "right before the rating screen accepted input"},
                    {"early-input", 6, 0, "mouse click before the rating screen accepted input"}};
      if (k == 4) r.events = {{"focus-lost", 7, 0, ""}, {"escape-cancelled", 8, 0, "rating"}};
      if (k == 9)
        r.events = {{"early-input", 9, 0, "right before the rating screen accepted input"}};
      store.commitTrial(id, t, r);
    }
  }

  TidyData data = analysis::loadStore(study.db);
  REQUIRE(data.sessionQuality.size() == 1);
  const analysis::SessionQuality& q = data.sessionQuality[0];
  CHECK(q.participant == "P07");
  CHECK(q.status == "running");
  CHECK(q.displayName == "lab-a");
  CHECK(q.display == "window 1920x1080; 60.020 Hz measured");  // the last run's
  CHECK(q.trialsDone == 10);
  CHECK(q.runs == 2);
  CHECK(q.flips == 600);
  CHECK(q.droppedFrames == 3);
  CHECK(q.trialsWithDrops == 2);
  CHECK(q.maxLateMs == Approx(21.5));
  CHECK(q.refreshHz == Approx(59.95));  // the median of eight 59.95 and two 60.02
  CHECK(q.timedOut == 1);
  CHECK(q.focusLosses == 1);
  CHECK(q.escapes == 1);
  CHECK(q.earlyInputs == 3);

  // `apparatus sessions` counts the same while a study runs.
  auto listed = test::runApparatus({"sessions", study.db, "--json"});
  REQUIRE(listed.exitCode == 0);
  const nlohmann::json timing = nlohmann::json::parse(listed.out)["sessions"][0]["timing"];
  CHECK(timing["runs"] == 2);
  CHECK(timing["dropped_frames"] == 3);
  CHECK(timing["trials_with_dropped_frames"] == 2);
  CHECK(timing["refresh_hz"].get<double>() == Approx(59.95));
  CHECK(timing["early_inputs"] == 3);
  CHECK(timing["escapes"] == 1);
  CHECK(timing["display"] == "window 1920x1080; 60.020 Hz measured");
  auto listedTable = test::runApparatus({"sessions", study.db});
  CHECK(listedTable.out.find("3 in 2 trials") != std::string::npos);

  const std::string out = study.dir / "report";
  auto r =
      test::runApparatus({"analyze", study.db, "-o", out, "--bootstrap", "20", "--no-figures"});
  INFO(r.out << r.err);
  REQUIRE(r.exitCode == 0);
  CHECK(r.out.find(
            "sessions: 1, 10 trials answered; trials with dropped frames: 2; early presses: 3") !=
        std::string::npos);
  const std::string md = core::readFile(std::filesystem::path(out) / "report.md");
  CHECK(md.find("## Sessions and timing") != std::string::npos);
  CHECK(
      md.find("Frames were dropped in 2 of the 10 trials shown on a display (3 frames in all).") !=
      std::string::npos);
  CHECK(md.find("| P07 | 1 | running | 10 / ") != std::string::npos);
  CHECK(md.find("P07 session 1: window 1920x1080; 60.020 Hz measured") != std::string::npos);
  const std::filesystem::path csvFile = std::filesystem::path(out) / "sessions.csv";
  const analysis::CsvTable csv = analysis::parseCsv(core::readFile(csvFile), csvFile.string());
  REQUIRE(csv.rows.size() == 1);
  auto field = [&](const char* name) {
    const int c = csv.column(name);
    REQUIRE(c >= 0);
    return csv.rows[0][std::size_t(c)];
  };
  CHECK(field("dropped_frames") == "3");
  CHECK(field("trials_with_dropped_frames") == "2");
  CHECK(field("refresh_hz") == "59.95");
  CHECK(field("max_late_ms") == "21.5");
  CHECK(field("timed_out") == "1");
  CHECK(field("early_inputs") == "3");
  CHECK(field("runs") == "2");
  CHECK(field("display") == "window 1920x1080; 60.020 Hz measured");

  // --max-dropped-frames leaves out the responses of trials that dropped more frames than it
  // allows (four scales a trial; trial 3 dropped 2 frames, trial 7 one), from the database and
  // from its export alike.
  REQUIRE(practiceComesFirst(data));
  const std::string exported = study.dir / "study.csv";
  REQUIRE(test::runApparatus({"export", study.db, "--format", "csv", "-o", exported}).exitCode ==
          0);
  for (const std::string& input : {std::string(study.db), exported})
    for (const auto& [limit, dropped] : {std::pair{"1", 4}, std::pair{"0", 8}}) {
      const std::string folder = study.dir / fmt::format("report-{}", limit);
      auto run = test::runApparatus({"analyze", input, "-o", folder, "--bootstrap", "20",
                                     "--no-figures", "--max-dropped-frames", limit});
      INFO(input << " " << limit << ": " << run.out << run.err);
      REQUIRE(run.exitCode == 0);
      const std::string report = core::readFile(std::filesystem::path(folder) / "report.md");
      CHECK(report.find(fmt::format(
                "responses of trials that dropped more than {} frame{} dropped: {}", limit,
                std::string(limit) == "1" ? "" : "s", dropped)) != std::string::npos);
    }
  const std::string exportedText = core::readFile(exported);
  CHECK(exportedText.find(",dropped_frames,") != std::string::npos);
  const analysis::CsvTable table = analysis::parseCsv(exportedText, exported);
  const int cTrial = table.column("trial"), cDropped = table.column("dropped_frames");
  REQUIRE((cTrial >= 0 && cDropped >= 0));
  for (const auto& row : table.rows) {
    const std::string& t = row[std::size_t(cTrial)];
    CHECK(row[std::size_t(cDropped)] == (t == "3" ? "2" : t == "7" ? "1" : "0"));
  }
}
