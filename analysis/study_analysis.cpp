#include "analysis/study_analysis.hpp"

#include "analysis/rating_cube.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <set>

namespace apparatus::analysis {

std::pair<std::string, std::string> mapAxes(const TidyData& data, const std::string& x,
                                            const std::string& y) {
  std::vector<std::string> candidates;
  for (const auto& name : data.spaceNames()) {
    std::set<double> levels;
    for (const auto& s : data.stimuli)
      if (auto v = s.value(name)) levels.insert(*v);
    if (levels.size() >= 2) candidates.push_back(name);
  }
  auto known = [&](const std::string& name) {
    for (const auto& s : data.stimuli)
      if (s.value(name)) return true;
    return false;
  };
  for (const auto& name : {x, y})
    if (!name.empty() && !known(name))
      throw core::Error("analysis.bad-option",
                        fmt::format("no stimulus has a parameter '{}'", name), {},
                        candidates.empty()
                            ? std::string("the stimulus space has no numeric variables")
                            : "space variables: " + fmt::format("{}", fmt::join(candidates, ", ")));
  std::string ax = x, ay = y;
  for (const auto& c : candidates) {
    if (ax.empty() && c != ay) ax = c;
    else if (ay.empty() && c != ax) ay = c;
  }
  if (ax.empty() || ay.empty()) return {"", ""};
  return {ax, ay};
}

const Correlation* findCorrelation(const RatingResults& r, const std::string& correlate,
                                   const std::string& scale) {
  for (const auto& c : r.correlations)
    if (c.correlate == correlate && c.scale == scale) return &c;
  return nullptr;
}

const PsychometricFit* findFit(const ChoiceResults& c, const std::string& participant,
                               PsychometricFamily family) {
  for (const auto& f : c.fits)
    if (f.participant == participant && f.fit.family == family) return &f.fit;
  return nullptr;
}

namespace {

RatingResults analyzeRatings(const TidyData& data, const AnalysisOptions& options,
                             const CorrelateProvider& provider, std::vector<std::string>& notes) {
  RatingResults r;
  // The rated stimuli, in the stimulus table's order (a database may hold other sets too).
  std::set<std::string> rated;
  for (const auto& row : data.ratings) rated.insert(row.stimulusId);
  std::vector<std::string> stimuli;
  for (const auto& s : data.stimuli)
    if (rated.count(s.id)) stimuli.push_back(s.id);
  std::vector<std::string> scales = data.scaleNames();
  RatingCube cube = buildRatingCube(data.ratings, stimuli, scales);
  r.participants = cube.participants;
  r.retest = testRetest(data.ratings, cube.scales);
  r.agreement = interParticipantAgreement(cube);
  BootstrapOptions bootstrap = options.bootstrap;
  bootstrap.seed = core::deriveSeed(options.seed, "analysis/ratings");
  r.means = meanRatings(cube, bootstrap);
  try {
    r.pca = principalComponents(r.means.mean, r.means.scales, r.means.stimuli, options.pcaMatrix);
    for (const auto& v : r.pca->droppedVariables)
      notes.push_back(fmt::format(
          "scale '{}' has the same mean rating for every stimulus and is left out of the PCA", v));
  } catch (const core::Error& e) {
    r.pcaProblem = e.message();
    notes.push_back("no PCA: " + e.message());
  }
  r.focusScale = options.focusScale;
  if (r.focusScale.empty()) {
    for (const auto& s : cube.scales)
      if (s == "hazy") r.focusScale = s;
    if (r.focusScale.empty() && !cube.scales.empty()) r.focusScale = cube.scales.front();
  } else if (cube.scaleIndex(r.focusScale) < 0) {
    throw core::Error("analysis.bad-option",
                      fmt::format("the study has no scale '{}'", r.focusScale), {},
                      fmt::format("scales: {}", fmt::join(cube.scales, ", ")));
  }
  r.correlates = correlateTable(data, r.means.stimuli, provider);
  if (!r.correlates.names.empty())
    r.correlations = correlateWithRatings(r.correlates, r.means, bootstrap.level);
  else if (provider) notes.push_back("the stimuli's materials have no physical correlates");
  auto [x, y] = mapAxes(data, options.xAxis, options.yAxis);
  r.xAxis = x;
  r.yAxis = y;
  if (x.empty())
    notes.push_back("the stimulus space has fewer than two numeric variables: no maps");
  return r;
}

ChoiceResults analyzeChoices(const TidyData& data, const AnalysisOptions& options,
                             std::vector<std::string>& notes) {
  ChoiceResults c;
  std::set<std::string> seen;
  for (const auto& row : data.choices)
    if (seen.insert(row.participant).second) c.participants.push_back(row.participant);
  c.percentCorrect = percentCorrect(data.choices, options.psychometric.level);
  std::vector<std::string> who{kAllParticipants};
  if (options.perParticipantFits)
    who.insert(who.end(), c.participants.begin(), c.participants.end());
  bool anyLevels = false, allPositive = true;
  for (const auto& row : data.choices)
    if (row.correct >= 0 && std::isfinite(row.level)) allPositive = allPositive && row.level > 0;
  c.family = options.family ? *options.family
             : allPositive  ? PsychometricFamily::Weibull
                            : PsychometricFamily::CumulativeGaussian;
  for (const auto& p : who) {
    std::vector<PsychometricPoint> points = psychometricPoints(data.choices, p);
    anyLevels = anyLevels || points.size() >= 2;
    for (PsychometricFamily family : {PsychometricFamily::CumulativeGaussian,
                                      PsychometricFamily::Logistic, PsychometricFamily::Weibull}) {
      PsychometricOptions po = options.psychometric;
      po.seed = core::deriveSeed(options.seed, "analysis/psychometric/" + p);
      c.fits.push_back({p, fitPsychometric(points, family, po)});
    }
  }
  if (!anyLevels)
    notes.push_back("the 2AFC conditions have fewer than 2 levels of a numeric condition variable: "
                    "percent correct only, no psychometric fit");
  return c;
}

}  // namespace

StudyAnalysis analyzeStudy(const TidyData& input, const AnalysisOptions& options,
                           const CorrelateProvider& provider) {
  StudyAnalysis out;
  out.options = options;
  out.notes = input.notes;
  out.data = applyExclusions(input, options.exclusions, &out.exclusions);
  out.data.ratings = normalizeRatings(std::move(out.data.ratings), options.normalization);
  if (!out.data.ratings.empty())
    out.ratings = analyzeRatings(out.data, options, provider, out.notes);
  if (!out.data.choices.empty()) out.choices = analyzeChoices(out.data, options, out.notes);
  if (!out.ratings && !out.choices) out.notes.push_back("no responses left to analyse");
  return out;
}

}  // namespace apparatus::analysis
