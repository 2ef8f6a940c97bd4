// The whole analysis of one study, from tidy tables to the numbers the report shows.
//
//   exclusions -> per-participant normalisation -> rating cube
//     -> test-retest reliability, inter-participant agreement (ICC)
//     -> mean ratings with bootstrap intervals over participants
//     -> PCA of the stimulus x scale matrix of mean ratings
//     -> material correlates joined with the mean ratings, with their correlations
//   2AFC choices -> percent correct per condition and participant
//     -> psychometric fits (cumulative Gaussian, logistic, Weibull) pooled and per participant
//
// Everything is deterministic given the options' seed. Plain data in, plain data out; the
// report (report.hpp) only formats what this returns.
#pragma once

#include "analysis/correlations.hpp"
#include "analysis/exclusions.hpp"
#include "analysis/mean_ratings.hpp"
#include "analysis/normalize.hpp"
#include "analysis/pca.hpp"
#include "analysis/psychometric.hpp"
#include "analysis/reliability.hpp"
#include "analysis/tidy.hpp"
#include "analysis/two_afc.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace apparatus::analysis {

struct AnalysisOptions {
  Normalization normalization = Normalization::None;
  ExclusionRules exclusions;
  BootstrapOptions bootstrap;          // intervals of mean ratings and correlations
  PcaMatrix pcaMatrix = PcaMatrix::Correlation;
  // Space variables drawn on the maps' x and y axes; empty: the first two numeric variables
  // of the stimulus space with at least two levels.
  std::string xAxis, yAxis;
  // The scale the correlate figure and the headline compare with the correlates; empty: a
  // scale named "hazy" if there is one, else the first scale.
  std::string focusScale;
  // The function drawn and named in the summary (all three are fitted). Unset: the Weibull when
  // every level is above 0 (distances from a reference: chance performance at 0, which only
  // the Weibull has built in), else the cumulative Gaussian.
  std::optional<PsychometricFamily> family;
  PsychometricOptions psychometric;
  bool perParticipantFits = true;
  std::uint64_t seed = 1;              // seeds every bootstrap (overrides the sub-options')
};

struct RatingResults {
  std::vector<std::string> participants;
  TestRetest retest;
  std::vector<ScaleAgreement> agreement;
  MeanRatings means;
  std::optional<Pca> pca;
  std::string pcaProblem;              // why there is no PCA
  CorrelateTable correlates;
  std::vector<Correlation> correlations;
  std::string focusScale;
  std::string xAxis, yAxis;            // empty when the space has no two numeric axes
};

struct PsychometricResult {
  std::string participant;             // or kAllParticipants
  PsychometricFit fit;
};

struct ChoiceResults {
  PsychometricFamily family = PsychometricFamily::CumulativeGaussian;  // the one drawn
  std::vector<std::string> participants;
  std::vector<PercentCorrect> percentCorrect;
  std::vector<PsychometricResult> fits;  // for every family, pooled first
};

struct StudyAnalysis {
  AnalysisOptions options;
  TidyData data;                       // after exclusions, ratings normalised
  ExclusionReport exclusions;
  std::optional<RatingResults> ratings;
  std::optional<ChoiceResults> choices;
  std::vector<std::string> notes;      // what could not be done, and why
};

StudyAnalysis analyzeStudy(const TidyData& data, const AnalysisOptions& options,
                           const CorrelateProvider& correlates = {});

// Convenience lookups for reports and tests.
const Correlation* findCorrelation(const RatingResults& r, const std::string& correlate,
                                   const std::string& scale);
const PsychometricFit* findFit(const ChoiceResults& c, const std::string& participant,
                               PsychometricFamily family);
// The two map axes of a study by the rule in AnalysisOptions; empty strings when it has none.
std::pair<std::string, std::string> mapAxes(const TidyData& data, const std::string& x,
                                            const std::string& y);

}  // namespace apparatus::analysis
