// apparatus analyze DB -o DIR: the figures, tables and report of a study (analysis/).
#include "analysis/load.hpp"
#include "analysis/material_correlates.hpp"
#include "analysis/report.hpp"
#include "analysis/study_analysis.hpp"
#include "analysis/tidy_csv.hpp"
#include "apps/commands.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"

#include <fmt/format.h>

#include <cmath>
#include <memory>

namespace apparatus::apps {

namespace {

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (char c : text + ",") {
    if (c == ',') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else if (c != ' ') {
      item += c;
    }
  }
  return out;
}

}  // namespace

void addAnalyzeCommand(CLI::App& app) {
  struct Options {
    std::string input;
    std::string output;
    std::string protocol;
    std::string manifest;
    std::string normalize = "none";
    std::string pca = "correlation";
    std::string exclude;
    double minRt = 0, maxRt = 0, minCompletion = 0, minRetest = std::nan("");
    int maxDroppedFrames = -1;
    bool keepPractice = false;
    int bootstrap = 2000, psychometricBootstrap = 1000;
    std::uint64_t seed = 1;
    std::string xAxis, yAxis, focus;
    std::string family = "auto";
    double lapseMax = 0.06;
    bool fixedLapse = false;
    bool noFigures = false, noSvg = false, noCorrelates = false;
    double figureScale = 1.0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("analyze",
                                     "Analyse a study: mean ratings, reliability, PCA, correlates, "
                                     "2AFC psychometric fits; figures, CSV tables and a report");
  cmd->add_option("INPUT", o->input,
                  "Study database (apparatus run), or a CSV written by `apparatus export`")
      ->required();
  cmd->add_option("-o,--output", o->output,
                  "Folder for report.html, report.md, the CSV tables and figures/")
      ->required();
  cmd->add_option("--protocol", o->protocol, "Only the sessions of this protocol (default: all)");
  cmd->add_option(
      "--manifest", o->manifest,
      "Stimulus parameters from this manifest.json instead of expanding the stored protocol");
  cmd->add_option("--normalize", o->normalize,
                  "Per-participant normalisation of each scale: none, zscore, minmax")
      ->capture_default_str();
  cmd->add_option("--exclude", o->exclude, "Participants to leave out, comma-separated (P03,P11)");
  cmd->add_option("--min-rt", o->minRt, "Drop responses faster than this (ms; 0: off)");
  cmd->add_option("--max-rt", o->maxRt, "Drop responses slower than this (ms; 0: off)");
  cmd->add_option(
         "--max-dropped-frames", o->maxDroppedFrames,
         "Drop the responses of trials whose stimulus dropped more frames than this (-1: off)")
      ->check(CLI::Range(-1, 1 << 30));
  cmd->add_option("--min-completion", o->minCompletion,
                  "Leave out participants with fewer responses than this fraction of the most "
                  "complete one (0-1)");
  cmd->add_option("--min-retest", o->minRetest,
                  "Leave out participants whose test-retest correlation is below this (-1 to 1)");
  cmd->add_flag("--keep-practice", o->keepPractice, "Analyse practice trials too");
  cmd->add_option("--pca", o->pca, "PCA of the correlation or covariance matrix of mean ratings")
      ->capture_default_str();
  cmd->add_option("--bootstrap", o->bootstrap,
                  "Bootstrap replicates for rating and correlation intervals")
      ->capture_default_str();
  cmd->add_option("--psychometric-bootstrap", o->psychometricBootstrap,
                  "Parametric-bootstrap replicates per psychometric fit")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of every bootstrap")->capture_default_str();
  cmd->add_option("--x", o->xAxis, "Space variable on the maps' x axis (default: the first)");
  cmd->add_option("--y", o->yAxis, "Space variable on the maps' y axis (default: the second)");
  cmd->add_option("--focus-scale", o->focus,
                  "Scale compared with the correlates (default: hazy, else the first)");
  cmd->add_option(
         "--psychometric", o->family,
         "Function drawn: auto, gaussian, logistic or weibull (all are fitted; auto: weibull when "
         "every level is above 0, else gaussian)")
      ->capture_default_str();
  cmd->add_option("--lapse-max", o->lapseMax, "Upper bound of the free lapse rate")
      ->capture_default_str();
  cmd->add_flag("--fixed-lapse", o->fixedLapse, "Fix the lapse rate at 0 instead of fitting it");
  cmd->add_flag("--no-correlates", o->noCorrelates, "Do not compute material correlates");
  cmd->add_flag("--no-figures", o->noFigures, "Tables and report only");
  cmd->add_flag("--no-svg", o->noSvg, "PNG figures only");
  cmd->add_option("--figure-scale", o->figureScale, "Scale of the figures (2 for print resolution)")
      ->capture_default_str();
  cmd->footer(
      "Examples:\n"
      "  apparatus analyze out/demo/study.sqlite -o out/demo/report\n"
      "  apparatus analyze study.sqlite -o report --normalize zscore --exclude P03 --min-retest "
      "0.3\n"
      "  apparatus analyze study.csv -o report      (a table written by `apparatus export`)");
  cmd->callback([o] {
    analysis::AnalysisOptions options;
    options.normalization = analysis::parseNormalization(o->normalize);
    if (o->pca == "correlation") options.pcaMatrix = analysis::PcaMatrix::Correlation;
    else if (o->pca == "covariance") options.pcaMatrix = analysis::PcaMatrix::Covariance;
    else
      throw core::Error("analysis.bad-option", "unknown --pca '" + o->pca + "'", {},
                        "use correlation or covariance");
    options.exclusions.participants = splitList(o->exclude);
    options.exclusions.keepPractice = o->keepPractice;
    options.exclusions.minRtMs = o->minRt;
    options.exclusions.maxRtMs = o->maxRt;
    options.exclusions.maxDroppedFrames = o->maxDroppedFrames;
    options.exclusions.minCompletion = o->minCompletion;
    options.exclusions.minRetest = o->minRetest;
    if (o->bootstrap < 0 || o->psychometricBootstrap < 0)
      throw core::Error("analysis.bad-option", "bootstrap replicates cannot be negative", {},
                        "use 0 for no intervals");
    options.bootstrap.replicates = o->bootstrap;
    options.psychometric.bootstrap = o->psychometricBootstrap;
    options.seed = o->seed;
    options.xAxis = o->xAxis;
    options.yAxis = o->yAxis;
    options.focusScale = o->focus;
    if (o->family != "auto") options.family = analysis::parsePsychometricFamily(o->family);
    if (!(o->lapseMax >= 0 && o->lapseMax < 0.5))
      throw core::Error("analysis.bad-option",
                        fmt::format("--lapse-max {} is out of range", o->lapseMax), {},
                        "use a value in [0, 0.5), typically 0.06");
    options.psychometric.lapseMax = o->lapseMax;
    options.psychometric.fitLapse = !o->fixedLapse && o->lapseMax > 0;

    core::Progress progress("analyze", 3, "stages");
    std::filesystem::path input = o->input;
    analysis::TidyData data;
    if (input.extension() == ".csv") {
      data = analysis::readTidyCsv(input);
    } else {
      analysis::StoreLoadOptions lo;
      lo.protocol = o->protocol;
      lo.manifest = o->manifest;
      data = analysis::loadStore(input, lo);
    }
    progress.advance();
    analysis::CorrelateProvider correlates;
    if (!o->noCorrelates) correlates = analysis::materialCorrelateProvider();
    analysis::StudyAnalysis result = analysis::analyzeStudy(data, options, correlates);
    progress.advance();
    analysis::ReportOptions ro;
    ro.figures = !o->noFigures;
    ro.formats.svg = !o->noSvg;
    ro.formats.scale = o->figureScale;
    analysis::ReportFiles files = analysis::writeReport(result, o->output, ro);
    progress.advance();
    progress.finish();
    fmt::print("{}", analysis::headline(result));
    fmt::print("report: {}\n", files.html.string());
  });
}

}  // namespace apparatus::apps
