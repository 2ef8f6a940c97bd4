#include "analysis/report.hpp"

#include "analysis/binomial.hpp"
#include "analysis/csv.hpp"
#include "analysis/report_document.hpp"
#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/version.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace apparatus::analysis {

namespace fs = std::filesystem;

namespace {

std::string num(double v, int digits = 3) {
  if (!std::isfinite(v)) return std::isnan(v) ? "n/a" : (v > 0 ? "inf" : "-inf");
  return fmt::format("{:.{}f}", v, digits);
}

std::string interval(const Interval& ci, int digits = 2) {
  if (!std::isfinite(ci.low) || !std::isfinite(ci.high)) return "";
  return fmt::format("[{}, {}]", num(ci.low, digits), num(ci.high, digits));
}

std::string percent(double v) {
  return std::isfinite(v) ? fmt::format("{:.1f} %", 100 * v) : "n/a";
}
std::string rtText(double ms) { return std::isfinite(ms) ? fmt::format("{:.0f} ms", ms) : "n/a"; }

// How a correlate is named in tables (plain) and in figures (PLplot text escapes).
struct CorrelateName {
  const char* plain;
  const char* figure;
};

CorrelateName correlateName(const std::string& name) {
  static const std::map<std::string, CorrelateName> kNames{
      {"halo_energy", {"halo energy k_h", "halo energy k#dh#u"}},
      {"alpha_c", {"central sharpness alpha_c", "central sharpness #ga#dc#u"}},
      {"k_c", {"central reflectance k_c", "central reflectance k#dc#u"}},
      {"excess_kurtosis", {"excess kurtosis", "excess kurtosis"}},
      {"hunter_2", {"Hunter haze H/S at 2 deg", "Hunter haze H/S, 2°"}},
      {"hunter_5", {"Hunter haze H/S at 5 deg", "Hunter haze H/S, 5°"}},
      {"hunter_20", {"Hunter haze H/S at 20 deg", "Hunter haze H/S, 20°"}},
      {"slice_kurtosis_0",
       {"slice excess kurtosis at normal view", "slice kurtosis, #gh#do#u = 0"}},
      {"slice_sd_0",
       {"slice spread sqrt(Sigma_20) at normal view (deg)", "slice #gs#d#gh#u (°), #gh#do#u = 0"}},
  };
  auto it = kNames.find(name);
  if (it != kNames.end()) return it->second;
  return {nullptr, nullptr};
}

std::string plainCorrelate(const std::string& name) {
  auto n = correlateName(name);
  return n.plain ? n.plain : name;
}

std::string figureCorrelate(const std::string& name) {
  auto n = correlateName(name);
  return n.figure ? n.figure : name;
}

// A scale as the direction of its high ratings: its right pole when it has one.
std::string scaleLabel(const TidyData& data, const std::string& scale) {
  const ScaleInfo* s = data.findScale(scale);
  return s && !s->right.empty() ? s->right : scale;
}

std::string ratingUnit(Normalization n) {
  switch (n) {
    case Normalization::ZScore: return "mean rating (z-scored per participant)";
    case Normalization::MinMax: return "mean rating (min-max per participant)";
    default: return "mean rating (0 = left label, 1 = right label)";
  }
}

class TableWriter {
 public:
  TableWriter(const fs::path& folder, ReportFiles& files) : m_folder(folder), m_files(files) {}
  void write(const std::string& name, const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows) {
    std::string text = csvRow(header);
    for (const auto& r : rows) text += csvRow(r);
    fs::path file = m_folder / name;
    core::writeFileAtomic(file, text);
    m_files.tables.push_back(file);
  }

 private:
  fs::path m_folder;
  ReportFiles& m_files;
};

struct StimulusXY {
  std::vector<double> x, y;
};

StimulusXY coordinates(const TidyData& data, const std::vector<std::string>& stimuli,
                       const std::string& xa, const std::string& ya) {
  StimulusXY out;
  for (const auto& id : stimuli) {
    const StimulusInfo* s = data.findStimulus(id);
    auto x = s ? s->value(xa) : std::nullopt, y = s ? s->value(ya) : std::nullopt;
    out.x.push_back(x ? *x : kNaN);
    out.y.push_back(y ? *y : kNaN);
  }
  return out;
}

void ratingTables(const StudyAnalysis& a, const RatingResults& r, TableWriter& tables) {
  const auto& m = r.means;
  std::vector<std::string> space = a.data.spaceNames();
  std::vector<std::string> header{"stimulus_id", "scale", "mean", "ci_low", "ci_high", "n"};
  header.insert(header.end(), space.begin(), space.end());
  std::vector<std::vector<std::string>> rows;
  for (std::size_t s = 0; s < m.stimuli.size(); ++s) {
    const StimulusInfo* info = a.data.findStimulus(m.stimuli[s]);
    for (std::size_t k = 0; k < m.scales.size(); ++k) {
      auto S = Eigen::Index(s), K = Eigen::Index(k);
      std::vector<std::string> row{m.stimuli[s],
                                   m.scales[k],
                                   csvNumber(m.mean(S, K)),
                                   csvNumber(m.ciLow(S, K)),
                                   csvNumber(m.ciHigh(S, K)),
                                   fmt::format("{}", m.n(S, K))};
      for (const auto& name : space) {
        auto v = info ? info->value(name) : std::nullopt;
        row.push_back(v ? csvNumber(*v) : kMissing);
      }
      rows.push_back(std::move(row));
    }
  }
  tables.write("mean_ratings.csv", header, rows);

  if (r.pca) {
    const Pca& p = *r.pca;
    rows.clear();
    for (Eigen::Index c = 0; c < p.eigenvalues.size(); ++c)
      rows.push_back({fmt::format("{}", c + 1), csvNumber(p.explainedVarianceRatio(c)),
                      csvNumber(p.eigenvalues(c))});
    tables.write("pca.csv", {"component", "explained_variance_ratio", "eigenvalue"}, rows);
    std::vector<std::string> pcs;
    for (Eigen::Index c = 0; c < p.loadings.cols(); ++c) pcs.push_back(fmt::format("pc{}", c + 1));
    rows.clear();
    for (std::size_t j = 0; j < p.variables.size(); ++j) {
      std::vector<std::string> row{p.variables[j]};
      for (Eigen::Index c = 0; c < p.loadings.cols(); ++c)
        row.push_back(csvNumber(p.loadings(Eigen::Index(j), c)));
      rows.push_back(std::move(row));
    }
    std::vector<std::string> h{"scale"};
    h.insert(h.end(), pcs.begin(), pcs.end());
    tables.write("loadings.csv", h, rows);
    rows.clear();
    for (std::size_t i = 0; i < p.observations.size(); ++i) {
      std::vector<std::string> row{p.observations[i]};
      for (Eigen::Index c = 0; c < p.scores.cols(); ++c)
        row.push_back(csvNumber(p.scores(Eigen::Index(i), c)));
      rows.push_back(std::move(row));
    }
    h[0] = "stimulus_id";
    tables.write("scores.csv", h, rows);
  }
  if (!r.correlations.empty()) {
    rows.clear();
    for (const auto& c : r.correlations)
      rows.push_back({c.correlate, c.scale, csvNumber(c.pearson), csvNumber(c.spearman),
                      csvNumber(c.pearsonCi.low), csvNumber(c.pearsonCi.high),
                      csvNumber(c.spearmanCi.low), csvNumber(c.spearmanCi.high),
                      fmt::format("{}", c.n)});
    tables.write("correlations.csv",
                 {"correlate", "scale", "pearson", "spearman", "ci_low", "ci_high",
                  "spearman_ci_low", "spearman_ci_high", "n"},
                 rows);
  }
  rows.clear();
  for (const auto& t : r.retest.perScale)
    rows.push_back({t.participant, t.scale, csvNumber(t.r), fmt::format("{}", t.stimuli)});
  for (const auto& t : r.retest.perParticipant)
    rows.push_back({t.participant, "", csvNumber(t.r), fmt::format("{}", t.stimuli)});
  tables.write("reliability.csv", {"participant", "scale", "test_retest_r", "stimuli"}, rows);
  rows.clear();
  for (const auto& g : r.agreement)
    rows.push_back({g.scale, csvNumber(g.icc.icc21), csvNumber(g.icc.icc2k), csvNumber(g.icc.icc31),
                    csvNumber(g.icc.icc3k), fmt::format("{}", g.icc.targets),
                    fmt::format("{}", g.icc.raters)});
  tables.write("agreement.csv",
               {"scale", "icc_2_1", "icc_2_k", "icc_3_1", "icc_3_k", "stimuli", "participants"},
               rows);
}

void choiceTables(const ChoiceResults& c, TableWriter& tables) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : c.percentCorrect)
    rows.push_back({p.participant, p.condition, csvNumber(p.level), fmt::format("{}", p.trials),
                    fmt::format("{}", p.correct), csvNumber(p.proportion), csvNumber(p.ci.low),
                    csvNumber(p.ci.high), csvNumber(p.medianRtMs)});
  tables.write("percent_correct.csv",
               {"participant", "condition", "level", "trials", "correct", "proportion", "ci_low",
                "ci_high", "median_rt_ms"},
               rows);
  rows.clear();
  for (const auto& r : c.fits) {
    const auto& f = r.fit;
    rows.push_back({r.participant,
                    toString(f.family),
                    csvNumber(f.threshold),
                    csvNumber(f.thresholdCi.low),
                    csvNumber(f.thresholdCi.high),
                    csvNumber(f.slope),
                    csvNumber(f.slopeCi.low),
                    csvNumber(f.slopeCi.high),
                    csvNumber(f.lapse),
                    csvNumber(f.guess),
                    csvNumber(f.a),
                    csvNumber(f.b),
                    csvNumber(f.deviance),
                    fmt::format("{}", f.devianceDof),
                    csvNumber(f.devianceP),
                    csvNumber(f.logLikelihood),
                    fmt::format("{}", f.trials),
                    fmt::format("{}", f.bootstrapOk),
                    f.ok ? "1" : "0",
                    f.problem,
                    f.note});
  }
  tables.write("psychometric.csv",
               {"participant",
                "family",
                "threshold",
                "threshold_ci_low",
                "threshold_ci_high",
                "slope",
                "slope_ci_low",
                "slope_ci_high",
                "lapse",
                "guess",
                "a",
                "b",
                "deviance",
                "deviance_df",
                "deviance_p",
                "log_likelihood",
                "trials",
                "bootstrap_ok",
                "ok",
                "problem",
                "note"},
               rows);
}

void ratingFigures(const StudyAnalysis& a, const RatingResults& r, const fs::path& folder,
                   const ReportOptions& o, ReportFiles& files,
                   std::map<std::string, fs::path>& png) {
  auto add = [&](const std::string& name, const std::vector<fs::path>& written) {
    for (const auto& f : written) {
      files.figures.push_back(f);
      if (f.extension() == ".png") png[name] = fs::relative(f, folder);
    }
  };
  const auto& m = r.means;
  if (!r.xAxis.empty()) {
    StimulusXY xy = coordinates(a.data, m.stimuli, r.xAxis, r.yAxis);
    MapFigure fig;
    fig.title = "Mean ratings over the stimulus space";
    fig.xLabel = r.xAxis;
    fig.yLabel = r.yAxis;
    fig.valueLabel = ratingUnit(a.options.normalization);
    fig.surfaceRow = true;
    for (std::size_t k = 0; k < m.scales.size(); ++k) {
      MapPanel p;
      p.title = scaleLabel(a.data, m.scales[k]);
      p.x = xy.x;
      p.y = xy.y;
      for (Eigen::Index s = 0; s < m.mean.rows(); ++s)
        p.value.push_back(m.mean(s, Eigen::Index(k)));
      fig.panels.push_back(std::move(p));
    }
    fig.columns = int(std::min<std::size_t>(fig.panels.size(), 6));
    add("rating_maps", drawMapFigure(fig, folder / "figures" / "rating_maps", o.formats));

    if (!r.correlates.names.empty()) {
      MapFigure cf;
      cf.title =
          fmt::format("Candidate correlates of the '{}' ratings", scaleLabel(a.data, r.focusScale));
      cf.xLabel = r.xAxis;
      cf.yLabel = r.yAxis;
      cf.sharedRange = false;
      int focus = -1;
      for (std::size_t k = 0; k < m.scales.size(); ++k)
        if (m.scales[k] == r.focusScale) focus = int(k);
      if (focus >= 0) {
        MapPanel p;
        p.title = fmt::format("mean '{}' rating", scaleLabel(a.data, r.focusScale));
        p.subtitle = " ";
        p.x = xy.x;
        p.y = xy.y;
        for (Eigen::Index s = 0; s < m.mean.rows(); ++s) p.value.push_back(m.mean(s, focus));
        cf.panels.push_back(std::move(p));
      }
      for (std::size_t j = 0; j < r.correlates.names.size(); ++j) {
        MapPanel p;
        p.title = figureCorrelate(r.correlates.names[j]);
        if (const Correlation* c = findCorrelation(r, r.correlates.names[j], r.focusScale))
          p.subtitle = fmt::format("r = {:.2f}, #gr = {:.2f}", c->pearson, c->spearman);
        p.x = xy.x;
        p.y = xy.y;
        for (Eigen::Index s = 0; s < r.correlates.values.rows(); ++s)
          p.value.push_back(r.correlates.values(s, Eigen::Index(j)));
        cf.panels.push_back(std::move(p));
      }
      cf.columns = cf.panels.size() <= 6 ? 3 : int((cf.panels.size() + 1) / 2);
      add("correlate_maps", drawMapFigure(cf, folder / "figures" / "correlate_maps", o.formats));
    }
  }
  if (r.pca && r.pca->eigenvalues.size() >= 2) {
    DirectionFigure d;
    d.title = "Rating scales in the plane of the first two principal components";
    for (std::size_t j = 0; j < r.pca->variables.size(); ++j) {
      d.labels.push_back(scaleLabel(a.data, r.pca->variables[j]));
      d.pc1.push_back(r.pca->loadings(Eigen::Index(j), 0));
      d.pc2.push_back(r.pca->loadings(Eigen::Index(j), 1));
    }
    d.explained1 = r.pca->explainedVarianceRatio(0);
    d.explained2 = r.pca->explainedVarianceRatio(1);
    add("scale_directions",
        drawDirectionFigure(d, folder / "figures" / "scale_directions", o.formats));
  }
}

void choiceFigures(const StudyAnalysis& a, const ChoiceResults& c, const fs::path& folder,
                   const ReportOptions& o, ReportFiles& files,
                   std::map<std::string, fs::path>& png) {
  auto add = [&](const std::string& name, const std::vector<fs::path>& written) {
    for (const auto& f : written) {
      files.figures.push_back(f);
      if (f.extension() == ".png") png[name] = fs::relative(f, folder);
    }
  };
  std::string xLabel = a.data.levelName.empty() ? "level" : a.data.levelName;
  const PsychometricFit* pooled = findFit(c, kAllParticipants, c.family);
  std::vector<PsychometricPoint> points = psychometricPoints(a.data.choices, kAllParticipants);
  if (points.empty()) return;
  int total = 0;
  for (const auto& p : points) total += p.trials;
  PsychometricFigure fig;
  fig.xLabel = xLabel;
  fig.panels.push_back({fmt::format("all {} participants, {} choices", c.participants.size(), total),
                        points, pooled ? *pooled : PsychometricFit{},
                        a.options.psychometric.level});
  add("psychometric", drawPsychometricFigure(fig, folder / "figures" / "psychometric", o.formats));
  if (a.options.perParticipantFits && c.participants.size() > 1) {
    PsychometricFigure each;
    each.xLabel = xLabel;
    for (const auto& p : c.participants) {
      const PsychometricFit* f = findFit(c, p, c.family);
      each.panels.push_back({p, psychometricPoints(a.data.choices, p), f ? *f : PsychometricFit{},
                             a.options.psychometric.level});
    }
    each.columns = 4;
    add("psychometric_participants",
        drawPsychometricFigure(each, folder / "figures" / "psychometric_participants", o.formats));
  }
}

void ratingSections(const StudyAnalysis& a, const RatingResults& r, ReportDocument& doc,
                    const std::map<std::string, fs::path>& png) {
  auto figure = [&](const std::string& name, const std::string& caption) {
    if (auto it = png.find(name); it != png.end()) doc.figure(it->second, caption);
  };
  doc.heading("Reliability");
  doc.paragraph(
      "Test-retest: the Pearson correlation, across stimuli, between a participant's ratings in "
      "two repetitions (with more repetitions, every pair, averaged through Fisher's z). Agreement "
      "between participants: intraclass correlations on the stimulus x participant matrix of each "
      "participant's mean over repetitions. ICC(2,k) (two-way random effects, absolute agreement, "
      "mean of k participants) is the reliability of the mean ratings analysed below; ICC(2,1) "
      "that of a single participant; ICC(3,1) ignores differences in overall level between "
      "participants.");
  std::vector<std::vector<std::string>> rows;
  for (std::size_t k = 0; k < r.agreement.size(); ++k) {
    const auto& g = r.agreement[k];
    double median = kNaN;
    for (const auto& [scale, m] : r.retest.medianPerScale)
      if (scale == g.scale) median = m;
    rows.push_back({g.scale, num(median, 2), num(g.icc.icc21, 2), num(g.icc.icc2k, 2),
                    num(g.icc.icc31, 2), fmt::format("{} x {}", g.icc.targets, g.icc.raters)});
  }
  doc.table({"scale", "test-retest r (median)", "ICC(2,1)", "ICC(2,k)", "ICC(3,1)",
             "stimuli x participants"},
            rows);
  rows.clear();
  for (const auto& t : r.retest.perParticipant)
    rows.push_back({t.participant, num(t.r, 2), fmt::format("{}", t.stimuli)});
  doc.paragraph("Test-retest correlation of each participant, averaged over scales:");
  doc.table({"participant", "test-retest r", "stimuli repeated"}, rows);

  doc.heading("Mean ratings");
  doc.paragraph(fmt::format(
      "Mean over participants of each participant's mean over repetitions, with {} % "
      "percentile-bootstrap intervals over participants ({} replicates). Every value is in "
      "mean_ratings.csv.",
      int(std::lround(100 * a.options.bootstrap.level)), a.options.bootstrap.replicates));
  figure(
      "rating_maps",
      fmt::format(
          "Mean ratings over the stimulus space ({} x {}). (a) Each cell is one stimulus; one "
          "colour scale for all panels. (b) A third-order polynomial surface fitted to each panel, "
          "with contours. Panels are named by the label at the high end of their scale.",
          r.xAxis, r.yAxis));

  doc.heading("Principal components");
  if (r.pca) {
    const Pca& p = *r.pca;
    doc.paragraph(
        fmt::format("{} PCA of the {} stimuli x {} scales matrix of mean ratings. The loadings are "
                    "the correlations of each scale with each component; each scale's row of "
                    "loadings is a unit vector in component space, drawn projected onto the "
                    "PC1-PC2 plane. Sign convention: in every component the largest-magnitude "
                    "eigenvector entry is positive.",
                    p.matrix == PcaMatrix::Correlation ? "Correlation" : "Covariance",
                    p.observations.size(), p.variables.size()));
    rows.clear();
    double cumulative = 0;
    for (Eigen::Index c = 0; c < p.eigenvalues.size(); ++c) {
      cumulative += p.explainedVarianceRatio(c);
      rows.push_back({fmt::format("PC{}", c + 1), num(p.eigenvalues(c)),
                      percent(p.explainedVarianceRatio(c)), percent(cumulative)});
    }
    doc.table({"component", "eigenvalue", "variance explained", "cumulative"}, rows);
    rows.clear();
    int shown = int(std::min<Eigen::Index>(p.loadings.cols(), 3));
    std::vector<std::string> header{"scale"};
    for (int c = 0; c < shown; ++c) header.push_back(fmt::format("PC{}", c + 1));
    for (std::size_t j = 0; j < p.variables.size(); ++j) {
      std::string label = scaleLabel(a.data, p.variables[j]);
      std::vector<std::string> row{
          label == p.variables[j] ? label : fmt::format("{} ({})", p.variables[j], label)};
      for (int c = 0; c < shown; ++c) row.push_back(num(p.loadings(Eigen::Index(j), c), 2));
      rows.push_back(std::move(row));
    }
    doc.table(header, rows);
    figure(
        "scale_directions",
        fmt::format(
            "Each rating scale as a vector in the plane of the first two principal components, "
            "which together account for {} of the variance. Arrows point to the high end of each "
            "scale; scales close together are rated alike, orthogonal ones independently.",
            percent(p.explainedVarianceRatio(0) +
                    (p.eigenvalues.size() > 1 ? p.explainedVarianceRatio(1) : 0))));
  } else {
    doc.paragraph("No PCA: " + r.pcaProblem);
  }

  if (!r.correlations.empty()) {
    doc.heading("Physical correlates");
    doc.paragraph(
        fmt::format("Correlation across stimuli between each material correlate and the mean '{}' "
                    "ratings (Pearson r and Spearman rho), with {} % bias-corrected bootstrap "
                    "intervals from the same participant resamples as the mean ratings. All scales "
                    "are in correlations.csv.",
                    r.focusScale, int(std::lround(100 * a.options.bootstrap.level))));
    rows.clear();
    for (const auto& c : r.correlations)
      if (c.scale == r.focusScale)
        rows.push_back({plainCorrelate(c.correlate), num(c.pearson, 2), interval(c.pearsonCi),
                        num(c.spearman, 2), interval(c.spearmanCi), fmt::format("{}", c.n)});
    doc.table({"correlate", "r", "r interval", "rho", "rho interval", "stimuli"}, rows);
    figure("correlate_maps",
           fmt::format("The mean '{}' ratings and each candidate correlate over the stimulus "
                       "space, each panel with its own colour scale; r and rho: correlation with "
                       "the ratings.",
                       scaleLabel(a.data, r.focusScale)));
  }
}

void choiceSections(const StudyAnalysis& a, const ChoiceResults& c, ReportDocument& doc,
                    const std::map<std::string, fs::path>& png) {
  doc.heading("Two-alternative forced choice");
  if (!a.data.question.empty()) doc.paragraph("Question: " + a.data.question);
  doc.paragraph(fmt::format(
      "Percent correct with {} % Wilson score intervals. Psychometric functions "
      "psi(x) = {:.2f} + (1 - {:.2f} - lambda) F(x) with a free lapse rate lambda in [0, {:.2f}] "
      "fitted by maximum likelihood; threshold: x where F = 0.5; slope: dF/dx there; "
      "intervals from {} parametric-bootstrap replicates.",
      int(std::lround(100 * a.options.psychometric.level)), a.options.psychometric.guess,
      a.options.psychometric.guess, a.options.psychometric.lapseMax,
      a.options.psychometric.bootstrap));
  // Per level of the condition variable (pooled over conditions and participants), then per
  // condition, in order of level.
  std::vector<std::vector<std::string>> rows;
  std::string levelName = a.data.levelName.empty() ? std::string("level") : a.data.levelName;
  for (const auto& pt : psychometricPoints(a.data.choices, kAllParticipants)) {
    Interval ci = wilsonInterval(pt.correct, pt.trials, a.options.psychometric.level);
    rows.push_back({csvNumber(pt.level), fmt::format("{}", pt.trials),
                    percent(double(pt.correct) / pt.trials),
                    fmt::format("[{}, {}]", percent(ci.low), percent(ci.high))});
  }
  for (const auto& p : c.percentCorrect)
    if (p.participant == kAllParticipants && p.condition.empty())
      rows.push_back({"all", fmt::format("{}", p.trials), percent(p.proportion),
                      fmt::format("[{}, {}]", percent(p.ci.low), percent(p.ci.high))});
  doc.table({levelName, "choices", "correct", "interval"}, rows);
  std::vector<const PercentCorrect*> conditions;
  for (const auto& p : c.percentCorrect)
    if (p.participant == kAllParticipants && !p.condition.empty()) conditions.push_back(&p);
  std::stable_sort(conditions.begin(), conditions.end(),
                   [](const PercentCorrect* x, const PercentCorrect* y) {
                     if (x->level != y->level) return x->level < y->level;
                     return x->condition < y->condition;
                   });
  rows.clear();
  for (const auto* p : conditions)
    rows.push_back(
        {p->condition, num(p->level, 3), fmt::format("{}", p->trials), percent(p->proportion),
         fmt::format("[{}, {}]", percent(p->ci.low), percent(p->ci.high)), rtText(p->medianRtMs)});
  if (!rows.empty()) {
    doc.paragraph("Per condition (all participants):");
    doc.table({"condition", levelName, "choices", "correct", "interval", "median RT"}, rows);
  }
  doc.paragraph("Per participant (all conditions):");
  rows.clear();
  for (const auto& p : c.percentCorrect)
    if (p.participant != kAllParticipants && p.condition.empty())
      rows.push_back({p.participant, fmt::format("{}", p.trials), percent(p.proportion),
                      fmt::format("[{}, {}]", percent(p.ci.low), percent(p.ci.high)),
                      rtText(p.medianRtMs)});
  doc.table({"participant", "choices", "correct", "interval", "median RT"}, rows);
  rows.clear();
  for (const auto& r : c.fits) {
    if (r.participant != kAllParticipants) continue;
    const auto& f = r.fit;
    if (!f.ok) {
      rows.push_back({toString(f.family), "no fit: " + f.problem, "", "", "", "", ""});
      continue;
    }
    std::string deviance = std::isfinite(f.devianceP)
                               ? fmt::format("{} ({} df, p = {})", num(f.deviance, 1),
                                             f.devianceDof, num(f.devianceP, 2))
                               : fmt::format("{} ({} df)", num(f.deviance, 1), f.devianceDof);
    rows.push_back({toString(f.family), num(f.threshold), interval(f.thresholdCi, 3),
                    num(f.slope, 2), interval(f.slopeCi, 2), num(f.lapse), deviance});
  }
  doc.paragraph("Fits to the pooled choices (per participant: psychometric.csv):");
  doc.table({"function", "threshold", "interval", "slope", "interval", "lapse", "deviance"}, rows);
  for (const auto& r : c.fits)
    if (r.participant == kAllParticipants && r.fit.ok && !r.fit.note.empty()) {
      doc.paragraph("Note: " + r.fit.note + ".");
      break;
    }
  if (auto it = png.find("psychometric"); it != png.end())
    doc.figure(it->second,
               fmt::format("Proportion correct per level with Wilson intervals, the fitted {} "
                           "function, and the threshold with its bootstrap interval.",
                           toString(c.family)));
  if (auto it = png.find("psychometric_participants"); it != png.end())
    doc.figure(it->second, "The same for each participant.");
}

// What the sessions add up to, for the section below and the headline.
struct SessionTotals {
  int trials = 0;           // answered
  int measured = 0;         // sessions shown on a display (flips measured)
  int measuredTrials = 0;   // their trials
  int trialsWithDrops = 0;
  int droppedFrames = 0;
  int earlyInputs = 0;
};

SessionTotals sessionTotals(const std::vector<SessionQuality>& sessions) {
  SessionTotals t;
  for (const SessionQuality& q : sessions) {
    t.trials += q.trialsDone;
    t.trialsWithDrops += q.trialsWithDrops;
    t.droppedFrames += q.droppedFrames;
    t.earlyInputs += q.earlyInputs;
    if (q.refreshHz > 0) {
      ++t.measured;
      t.measuredTrials += q.trialsDone;
    }
  }
  return t;
}

// The sessions and how they ran: trials answered, the measured refresh, dropped frames, the
// worst late flip, time-outs, focus losses, Escapes and early presses, in a table (and
// sessions.csv), then each display as the session recorded it.
void sessionSection(const TidyData& data, ReportDocument& doc, TableWriter& tables) {
  if (data.sessionQuality.empty()) return;
  std::vector<std::vector<std::string>> csv, rows;
  for (const SessionQuality& q : data.sessionQuality) {
    csv.push_back({q.participant, fmt::format("{}", q.sessionNumber), q.status, q.observer,
                   q.displayName, fmt::format("{}", q.trialsDone), fmt::format("{}", q.trialsTotal),
                   fmt::format("{}", q.runs), q.refreshHz > 0 ? csvNumber(q.refreshHz) : kMissing,
                   fmt::format("{}", q.flips), fmt::format("{}", q.droppedFrames),
                   fmt::format("{}", q.trialsWithDrops),
                   q.refreshHz > 0 ? csvNumber(q.maxLateMs) : kMissing,
                   fmt::format("{}", q.timedOut), fmt::format("{}", q.focusLosses),
                   fmt::format("{}", q.escapes), fmt::format("{}", q.earlyInputs),
                   fmt::format("{}", q.lateOnsets), q.display});
    rows.push_back(
        {q.participant + (q.observer.empty() ? "" : " (simulated)"),
         fmt::format("{}", q.sessionNumber), q.status,
         fmt::format("{} / {}", q.trialsDone, q.trialsTotal), fmt::format("{}", q.runs),
         q.refreshHz > 0 ? num(q.refreshHz, 2) + " Hz" : "-",
         q.refreshHz > 0 ? fmt::format("{} in {} trials", q.droppedFrames, q.trialsWithDrops) : "-",
         q.refreshHz > 0 ? num(q.maxLateMs, 1) + " ms" : "-", fmt::format("{}", q.timedOut),
         fmt::format("{}", q.focusLosses), fmt::format("{}", q.escapes),
         fmt::format("{}", q.earlyInputs)});
  }
  tables.write("sessions.csv",
               {"participant", "session", "status", "observer", "display_profile", "trials_done",
                "trials_total", "runs", "refresh_hz", "flips", "dropped_frames",
                "trials_with_dropped_frames", "max_late_ms", "timed_out", "focus_lost", "escapes",
                "early_inputs", "late_onsets", "display"},
               csv);
  doc.heading("Sessions and timing");
  const SessionTotals t = sessionTotals(data.sessionQuality);
  std::string summary =
      fmt::format("{} sessions, {} trials answered.", data.sessionQuality.size(), t.trials);
  if (t.measured > 0)
    summary += fmt::format(
        " Frames were dropped in {} of the {} trials shown on a display ({} frames in all).",
        t.trialsWithDrops, t.measuredTrials, t.droppedFrames);
  if (t.measured < int(data.sessionQuality.size()))
    summary +=
        fmt::format(" {} sessions have no measured flips (simulated observers show nothing).",
                    int(data.sessionQuality.size()) - t.measured);
  doc.paragraph(
      summary +
      " Runs: the start and each resume. Late: the worst flip, measured minus intended. Early "
      "input: "
      "presses made before their screen accepted input, which did not act (docs/display.md).");
  doc.table({"participant", "session", "status", "trials", "runs", "refresh", "dropped frames",
             "late", "time-outs", "focus lost", "Escape", "early input"},
            rows);
  std::vector<std::string> displays;
  for (const SessionQuality& q : data.sessionQuality)
    if (!q.display.empty())
      displays.push_back(
          fmt::format("{} session {}: {}", q.participant, q.sessionNumber, q.display));
  if (!displays.empty()) {
    doc.paragraph("Each session's display, as it recorded it at its last start or resume:");
    doc.list(displays);
  }
}

}  // namespace

ReportFiles writeReport(const StudyAnalysis& a, const fs::path& folder,
                        const ReportOptions& options) {
  ReportFiles files;
  core::createDirectories(folder);
  if (options.figures) core::createDirectories(folder / "figures");
  TableWriter tables(folder, files);
  std::map<std::string, fs::path> png;
  if (a.ratings) {
    ratingTables(a, *a.ratings, tables);
    if (options.figures) ratingFigures(a, *a.ratings, folder, options, files, png);
  }
  if (a.choices) {
    choiceTables(*a.choices, tables);
    if (options.figures) choiceFigures(a, *a.choices, folder, options, files, png);
  }

  ReportDocument doc;
  doc.title = options.title.empty()
                  ? "Analysis of " +
                        (a.data.protocolName.empty() ? std::string("a study") : a.data.protocolName)
                  : options.title;
  doc.heading("Data");
  std::vector<std::string> facts;
  if (!a.data.source.empty()) facts.push_back("source: " + a.data.source);
  if (!a.data.protocolHash.empty()) facts.push_back("protocol hash: " + a.data.protocolHash);
  facts.push_back(fmt::format("participants analysed: {}", a.data.participants().size()));
  if (a.data.simulatedSessions > 0)
    facts.push_back(fmt::format(
        "SIMULATED DATA: {} of {} sessions were answered by simulated observers ({}), not "
        "by people; the numbers check the pipeline, they say nothing about perception",
        a.data.simulatedSessions, a.data.sessions, fmt::join(a.data.observerModels, ", ")));
  if (a.ratings)
    facts.push_back(fmt::format("ratings: {} on {} scales ({}) for {} stimuli",
                                a.data.ratings.size(), a.ratings->means.scales.size(),
                                fmt::join(a.ratings->means.scales, ", "),
                                a.ratings->means.stimuli.size()));
  if (a.choices) facts.push_back(fmt::format("2AFC choices: {}", a.data.choices.size()));
  facts.push_back(std::string("normalisation per participant and scale: ") +
                  toString(a.options.normalization));
  facts.push_back(fmt::format("seed of every bootstrap: {}", a.options.seed));
  facts.push_back("software: apparatus " + std::string(core::softwareVersion()));
  doc.list(facts);
  doc.heading("Exclusions", 3);
  doc.list(a.exclusions.describe(a.options.exclusions));
  if (a.ratings) ratingSections(a, *a.ratings, doc, png);
  if (a.choices) choiceSections(a, *a.choices, doc, png);
  sessionSection(a.data, doc, tables);
  if (!a.notes.empty()) {
    doc.heading("Notes");
    doc.list(a.notes);
  }
  std::vector<std::string> tableNames;
  for (const auto& t : files.tables) tableNames.push_back(t.filename().string());
  doc.heading("Files");
  doc.paragraph(
      fmt::format("Tables beside this report: {}. Figures are in figures/ as PNG and SVG.",
                  fmt::join(tableNames, ", ")));

  files.markdown = folder / "report.md";
  core::writeFileAtomic(files.markdown, renderMarkdown(doc));
  files.html = folder / "report.html";
  core::writeFileAtomic(files.html, renderHtml(doc, folder));
  return files;
}

std::string headline(const StudyAnalysis& a) {
  std::string out;
  const auto participants = a.data.participants();
  out += fmt::format("{}: {} participants analysed ({} excluded)\n",
                     a.data.protocolName.empty() ? std::string("study") : a.data.protocolName,
                     participants.size(), a.exclusions.participants.size());
  if (a.data.simulatedSessions > 0)
    out += fmt::format(
        "  simulated participants: {} of {} sessions were answered by simulated observers ({})\n",
        a.data.simulatedSessions, a.data.sessions, fmt::join(a.data.observerModels, ", "));
  if (a.ratings) {
    const auto& r = *a.ratings;
    out += fmt::format("  ratings: {} on {} scales, {} stimuli\n", a.data.ratings.size(),
                       r.means.scales.size(), r.means.stimuli.size());
    if (r.pca && r.pca->eigenvalues.size() >= 2)
      out += fmt::format(
          "  PC1 + PC2 explain {} of the variance of the mean ratings (PC1 {}, PC2 {})\n",
          percent(r.pca->explainedVarianceRatio(0) + r.pca->explainedVarianceRatio(1)),
          percent(r.pca->explainedVarianceRatio(0)), percent(r.pca->explainedVarianceRatio(1)));
    std::vector<std::string> order{"halo_energy", "excess_kurtosis", "hunter_2", "hunter_5",
                                   "hunter_20"};
    for (const auto& name : r.correlates.names)
      if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
    std::size_t width = 0;
    for (const auto& name : order) width = std::max(width, name.size());
    for (const auto& name : order) {
      const Correlation* c = findCorrelation(r, name, r.focusScale);
      if (!c) continue;
      out += fmt::format("  {} vs {:<{}}  r = {:>5}  {}  rho = {:>5}\n", r.focusScale, name, width,
                         num(c->pearson, 2), interval(c->pearsonCi), num(c->spearman, 2));
    }
  }
  if (a.choices) {
    const auto& c = *a.choices;
    for (const auto& p : c.percentCorrect)
      if (p.participant == kAllParticipants && p.condition.empty())
        out += fmt::format("  2AFC: {} correct [{}, {}] over {} choices\n", percent(p.proportion),
                           percent(p.ci.low), percent(p.ci.high), p.trials);
    if (const PsychometricFit* f = findFit(c, kAllParticipants, c.family); f && f->ok)
      out += fmt::format("  psychometric ({}): threshold {} {}, slope {} {}, lapse {}\n",
                         toString(f->family), num(f->threshold), interval(f->thresholdCi, 3),
                         num(f->slope, 2), interval(f->slopeCi, 2), num(f->lapse));
  }
  if (!a.data.sessionQuality.empty()) {
    const SessionTotals t = sessionTotals(a.data.sessionQuality);
    out +=
        fmt::format("  sessions: {}, {} trials answered", a.data.sessionQuality.size(), t.trials);
    if (t.measured > 0)
      out += fmt::format("; trials with dropped frames: {}; early presses: {}", t.trialsWithDrops,
                         t.earlyInputs);
    out += "\n";
  }
  for (const auto& n : a.notes) out += "  note: " + n + "\n";
  return out;
}

}  // namespace apparatus::analysis
