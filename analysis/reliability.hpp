// Reliability of the ratings.
//
// Test-retest, per participant and scale: the Pearson correlation across stimuli between the
// ratings of repetition a and repetition b; with more than two repetitions, every pair (a, b)
// is correlated and the correlations are averaged through Fisher's z (tanh of the mean atanh).
// A participant's summary averages their scales the same way.
//
// Agreement between participants, per scale: ICC(2,1) and ICC(2,k) (two-way random effects,
// absolute agreement; Shrout & Fleiss 1979) on the stimulus x participant matrix of each
// participant's mean over repetitions. Two-way random because the participants are a sample
// of the population the study speaks about and every participant rated every stimulus;
// absolute agreement because the report interprets the mean rating itself, not only its
// ordering. ICC(2,k) is the reliability of the mean ratings that the PCA and the correlations
// use; ICC(2,1) that of a single participant. Only stimuli rated by every retained participant
// enter (participants missing any stimulus are left out of that scale's ICC).
#pragma once

#include "analysis/icc.hpp"
#include "analysis/rating_cube.hpp"
#include "analysis/tidy.hpp"

#include <string>
#include <vector>

namespace apparatus::analysis {

struct RetestCorrelation {
  std::string participant;
  std::string scale;      // "" for the participant's summary over scales
  double r = kNaN;
  int stimuli = 0;        // stimuli rated in at least two repetitions
};

struct TestRetest {
  std::vector<RetestCorrelation> perScale;      // participant x scale
  std::vector<RetestCorrelation> perParticipant;  // Fisher-averaged over scales
  // Median over participants of each scale's correlation, in scale order.
  std::vector<std::pair<std::string, double>> medianPerScale;
};

TestRetest testRetest(const std::vector<RatingRow>& rows,
                      const std::vector<std::string>& scaleOrder);

struct ScaleAgreement {
  std::string scale;
  Icc icc;
};

std::vector<ScaleAgreement> interParticipantAgreement(const RatingCube& cube);

// tanh(mean(atanh(r))) over the finite values, each clamped to |r| <= 0.999999.
double fisherAverage(const std::vector<double>& correlations);

}  // namespace apparatus::analysis
