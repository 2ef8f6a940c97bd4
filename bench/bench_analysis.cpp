// The whole analysis of a rating study the size of the seed's (14 participants x 50 trials x
// 6 scales, the shipped hazy-gloss protocol), from the database to the report.
//
// The database is written once through the real planning and store code, answered by a model
// with two latent factors. Then each stage runs several times, interleaved, and the medians are
// printed next to the time to load the database (the baseline every analysis pays) and to a
// naive bootstrap of the mean ratings that redraws participants separately for every cell
// (what the shared-draw bootstrap of analysis/mean_ratings.hpp replaces).
//
// A 2AFC study on the shipped warp protocol is timed as well (psychometric fits with bootstrap).
//
//   bench_analysis [REPORT_DIR]   also keeps both databases and their reports in
//                                 REPORT_DIR/rating and REPORT_DIR/2afc (the figures of
//                                 docs/analysis.md come from there)
#include "analysis/load.hpp"
#include "analysis/material_correlates.hpp"
#include "analysis/rating_cube.hpp"
#include "analysis/report.hpp"
#include "analysis/study_analysis.hpp"
#include "core/rng.hpp"
#include "experiments/plan.hpp"
#include "experiments/store.hpp"
#include "protocols/protocol.hpp"
#include "protocols/stimulus_spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <unistd.h>

using namespace apparatus;
namespace fs = std::filesystem;

namespace {

// Process CPU time (all threads) of the last timed call: on a shared machine wall time also
// counts other people's work, CPU time does not.
double gLastCpu = 0;

double seconds(const std::function<void()>& f) {
  std::clock_t c0 = std::clock();
  auto t0 = std::chrono::steady_clock::now();
  f();
  gLastCpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

stimuli::Manifest manifestOf(const protocols::Protocol& p) {
  stimuli::Manifest m;
  m.protocolName = p.name;
  m.protocolHash = p.hash;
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

// The shipped warp 2AFC protocol answered like protocols/observers/warp-observer.yaml: the
// lower-alpha member is chosen with probability lapse/2 + (1 - lapse) Phi(|d alpha| / sigma),
// sigma ~ N(0.4, 0.08) per participant, lapse 0.04.
void writeChoiceStudy(const fs::path& db, int participants) {
  protocols::Protocol p =
      protocols::load(fs::path(APPARATUS_SOURCE_DIR) / "protocols/warp-sharpness-2afc.yaml");
  stimuli::Manifest m = manifestOf(p);
  experiments::Store store = experiments::Store::open(db);
  core::Pcg32 rng(7);
  for (int i = 0; i < participants; ++i) {
    std::string code = fmt::format("W{:02d}", i + 1);
    experiments::PlanInput in;
    in.experiment = &p.experiment;
    in.stimuli = experiments::planStimuli(m);
    in.counterbalance = i;
    in.seed = experiments::sessionSeed(p.seed, code, 1);
    auto plan = experiments::plan(in);
    experiments::NewSession ns;
    ns.participant = code;
    ns.protocol = {p.name, p.hash, p.text};
    ns.manifest = &m;
    ns.seed = in.seed;
    ns.observer = "bench-warp-model";
    std::int64_t id = store.createSession(ns, plan);
    double u1 = std::max(rng.nextDouble(), 1e-300), u2 = rng.nextDouble();
    double sigma = std::max(
        0.05, 0.4 + 0.08 * std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2));
    for (const auto& t : plan) {
      double d = std::abs(m.find(t.stimulusIds[0])->space.at("alpha") -
                          m.find(t.stimulusIds[1])->space.at("alpha"));
      double pLower = 0.02 + 0.96 * 0.5 * std::erfc(-d / sigma / std::sqrt(2.0));
      experiments::TrialResult r;
      r.rtMs = 900 + 400 * rng.nextDouble();
      bool expected = rng.nextDouble() < pLower;
      int target = t.targetPosition >= 0 ? t.targetPosition : 0;
      r.choice = experiments::Choice{expected ? target : 1 - target, "f", 0};
      store.commitTrial(id, t, r);
    }
  }
}

void writeStudy(const fs::path& db, int participants) {
  protocols::Protocol p =
      protocols::load(fs::path(APPARATUS_SOURCE_DIR) / "protocols/hazy-gloss-rating.yaml");
  stimuli::Manifest m = manifestOf(p);
  experiments::Store store = experiments::Store::open(db);
  core::Pcg32 rng(42);
  auto gauss = [&rng] {
    double a = std::max(rng.nextDouble(), 1e-300), b = rng.nextDouble();
    return std::sqrt(-2 * std::log(a)) * std::cos(6.283185307179586 * b);
  };
  for (int i = 0; i < participants; ++i) {
    std::string code = fmt::format("P{:02d}", i + 1);
    experiments::PlanInput in;
    in.experiment = &p.experiment;
    in.stimuli = experiments::planStimuli(m);
    in.counterbalance = i;
    in.seed = experiments::sessionSeed(p.seed, code, 1);
    auto plan = experiments::plan(in);
    experiments::NewSession ns;
    ns.participant = code;
    ns.protocol = {p.name, p.hash, p.text};
    ns.manifest = &m;
    ns.seed = in.seed;
    ns.observer = "bench-two-factor-model";
    std::int64_t id = store.createSession(ns, plan);
    for (const auto& t : plan) {
      const auto& space = m.find(t.stimulusIds[0])->space;
      double u = (space.at("alpha_w") - 0.0833) / (0.2 - 0.0833),
             v = (space.at("ratio_n") - 1.0 / 6) / (4.0 / 6);
      experiments::TrialResult r;
      r.rtMs = 4000 + 1000 * rng.nextDouble();
      for (const auto& scale : p.experiment.scales) {
        double blur = 1 - v, haze = u * (1 - v);
        double mean = scale.name == "hazy" || scale.name == "coated" ? 0.1 + 0.8 * haze
                      : scale.name == "friction"                     ? 0.2 + 0.1 * blur
                                                                      : 0.15 + 0.7 * blur;
        r.ratings.push_back({scale.name, std::clamp(mean + 0.08 * gauss(), 0.0, 1.0), 0, 0, 1});
      }
      store.commitTrial(id, t, r);
    }
  }
}

// Naive baseline: every (stimulus, scale) cell draws its own participant resamples.
double naiveBootstrap(const analysis::RatingCube& cube, int replicates, std::uint64_t seed) {
  core::Pcg32 rng(seed);
  double checksum = 0;
  std::size_t P = cube.participants.size();
  for (std::size_t s = 0; s < cube.stimuli.size(); ++s)
    for (std::size_t k = 0; k < cube.scales.size(); ++k) {
      std::vector<double> means;
      for (int b = 0; b < replicates; ++b) {
        double sum = 0;
        int n = 0;
        for (std::size_t i = 0; i < P; ++i) {
          double v = cube.at(rng.nextBounded(std::uint32_t(P)), s, k);
          if (!std::isnan(v)) sum += v, ++n;
        }
        means.push_back(n ? sum / n : 0);
      }
      std::sort(means.begin(), means.end());
      checksum += means[means.size() / 40] + means[means.size() - 1 - means.size() / 40];
    }
  return checksum;
}

}  // namespace

int main(int argc, char** argv) {
  char pattern[] = "/tmp/apparatus-bench-analysis-XXXXXX";
  if (!mkdtemp(pattern)) return 1;
  fs::path dir = pattern;
  fs::path db = dir / "study.sqlite";
  const int participants = 14;
  double setup = seconds([&] { writeStudy(db, participants); });

  analysis::TidyData data = analysis::loadStore(db);
  analysis::AnalysisOptions options;  // 2000 bootstrap replicates, as `apparatus analyze`
  analysis::CorrelateProvider correlates = analysis::materialCorrelateProvider();
  std::vector<std::string> stimuli;
  for (const auto& s : data.stimuli) stimuli.push_back(s.id);
  analysis::TidyData kept = analysis::applyExclusions(data, options.exclusions, nullptr);
  analysis::RatingCube cube = analysis::buildRatingCube(kept.ratings, stimuli, kept.scaleNames());

  const int runs = 5;
  std::map<std::string, std::vector<double>> t, cpu;
  double sink = 0;
  analysis::StudyAnalysis last;
  auto time = [&](const std::string& name, const std::function<void()>& f) {
    t[name].push_back(seconds(f));
    cpu[name].push_back(gLastCpu);
  };
  for (int r = 0; r < runs; ++r) {
    time("load", [&] { data = analysis::loadStore(db); });
    time("analyse (no correlates)", [&] { last = analysis::analyzeStudy(data, options); });
    time("analyse (with correlates)",
         [&] { last = analysis::analyzeStudy(data, options, correlates); });
    time("shared-draw bootstrap",
         [&] { sink += analysis::meanRatings(cube, analysis::BootstrapOptions{}).ciLow(0, 0); });
    time("naive per-cell bootstrap", [&] { sink += naiveBootstrap(cube, 2000, 9); });
    analysis::ReportOptions tables;
    tables.figures = false;
    time("report: tables, md, html", [&] { analysis::writeReport(last, dir / "tables", tables); });
    analysis::ReportOptions png;
    png.formats.svg = false;
    time("report with PNG figures", [&] { analysis::writeReport(last, dir / "png", png); });
    time("report with PNG + SVG", [&] { analysis::writeReport(last, dir / "svg", {}); });
  }

  std::size_t practice = 0;
  for (const auto& r : data.ratings) practice += r.practice;
  std::size_t perTrial = data.scales.size() * std::size_t(participants);
  fmt::print(
      "analysis of {} participants x {} trials (+{} practice) x {} scales ({} ratings, {} "
      "stimuli); database written in {:.2f} s\n",
      participants, (data.ratings.size() - practice) / perTrial, practice / perTrial,
      data.scales.size(), data.ratings.size(), stimuli.size(), setup);
  fmt::print("median of {} interleaved runs; ratios against loading the database\n\n", runs);
  fmt::print("  {:<30} {:>9}      {:>6}      {:>9}\n", "stage", "wall", "ratio", "CPU");
  double load = median(t["load"]);
  auto row = [&](const std::string& name) {
    double m = median(t[name]);
    fmt::print("  {:<30} {:9.1f} ms   {:6.2f} x   {:9.1f} ms\n", name, 1e3 * m, m / load,
               1e3 * median(cpu[name]));
  };
  for (const char* name :
       {"load", "analyse (no correlates)", "analyse (with correlates)", "shared-draw bootstrap",
        "naive per-cell bootstrap", "report: tables, md, html", "report with PNG figures",
        "report with PNG + SVG"})
    row(name);
  auto sum = [&](std::map<std::string, std::vector<double>>& m, const char* last) {
    return median(m["load"]) + median(m["analyse (with correlates)"]) + median(m[last]);
  };
  fmt::print(
      "\n  whole analysis, tables only (load + analyse + tables):  wall {:6.1f} ms, CPU {:6.1f} "
      "ms\n",
      1e3 * sum(t, "report: tables, md, html"), 1e3 * sum(cpu, "report: tables, md, html"));
  fmt::print(
      "  whole analysis with PNG figures (analyze --no-svg):    wall {:6.1f} ms, CPU {:6.1f} ms\n",
      1e3 * sum(t, "report with PNG figures"), 1e3 * sum(cpu, "report with PNG figures"));
  fmt::print("  naive / shared-draw bootstrap: {:.1f} x\n",
             median(t["naive per-cell bootstrap"]) / median(t["shared-draw bootstrap"]));
  if (last.ratings && last.ratings->pca)
    fmt::print("  (PC1 + PC2: {:.1f} %, checksum {:.4g})\n",
               100 * (last.ratings->pca->explainedVarianceRatio(0) +
                      last.ratings->pca->explainedVarianceRatio(1)),
               sink);
  // A 2AFC study the size of the seed's warp validation (12 participants, 64 trials each):
  // three psychometric functions fitted pooled and per participant, 1000 bootstrap replicates each.
  fs::path choiceDb = dir / "warp.sqlite";
  writeChoiceStudy(choiceDb, 12);
  analysis::TidyData choices;
  analysis::StudyAnalysis choiceAnalysis;
  std::vector<double> loadChoices, fitChoices, cpuFit;
  for (int r = 0; r < 3; ++r) {
    loadChoices.push_back(seconds([&] { choices = analysis::loadStore(choiceDb); }));
    fitChoices.push_back(
        seconds([&] { choiceAnalysis = analysis::analyzeStudy(choices, options); }));
    cpuFit.push_back(gLastCpu);
  }
  fmt::print(
      "\n2AFC: {} participants, {} choices; 3 functions x {} fits x {} bootstrap replicates\n",
      choiceAnalysis.choices ? choiceAnalysis.choices->participants.size() : 0,
      choices.choices.size(), choiceAnalysis.choices ? choiceAnalysis.choices->fits.size() / 3 : 0,
      options.psychometric.bootstrap);
  fmt::print("  load {:.1f} ms, analyse {:.1f} ms wall ({:.1f} ms CPU), median of 3\n",
             1e3 * median(loadChoices), 1e3 * median(fitChoices), 1e3 * median(cpuFit));

  if (argc > 1) {
    fs::path keep = argv[1];
    fs::create_directories(keep / "rating");
    fs::create_directories(keep / "2afc");
    fs::copy_file(db, keep / "rating" / "study.sqlite", fs::copy_options::overwrite_existing);
    fs::copy_file(choiceDb, keep / "2afc" / "study.sqlite", fs::copy_options::overwrite_existing);
    analysis::writeReport(last, keep / "rating", {});
    analysis::writeReport(choiceAnalysis, keep / "2afc", {});
    fmt::print("  reports of the simulated studies: {}, {}\n",
               (keep / "rating" / "report.html").string(),
               (keep / "2afc" / "report.html").string());
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return 0;
}
