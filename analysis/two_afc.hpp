// Two-alternative forced choice: percent correct per condition and participant with Wilson
// intervals (binomial.hpp), and the points a psychometric fit reads (psychometric.hpp).
//
// Only choices with a defined correct answer (ChoiceRow::correct >= 0) count. Response times
// are summarised by their median, which a few slow answers (a participant looking away) do
// not move far. Rows are grouped
// by participant and condition; the participant "all" pools everyone. A condition's level is
// the mean of its rows' levels (they are equal when the condition is one level of the
// condition variable).
#pragma once

#include "analysis/psychometric.hpp"
#include "analysis/tidy.hpp"

#include <string>
#include <vector>

namespace apparatus::analysis {

inline constexpr const char* kAllParticipants = "all";

struct PercentCorrect {
  std::string participant;  // or kAllParticipants
  std::string condition;    // "" pools every condition of the participant
  double level = kNaN;
  int trials = 0;
  int correct = 0;
  double proportion = kNaN;
  Interval ci{kNaN, kNaN};
  double medianRtMs = kNaN;  // the median response time of these choices (those with one)
};

// Per participant and condition, per participant over all conditions, and the same pooled
// over participants; in order of first appearance.
std::vector<PercentCorrect> percentCorrect(const std::vector<ChoiceRow>& choices,
                                           double level = 0.95);

// Points (level, trials, correct) of one participant (or kAllParticipants) for a fit; rows
// without a finite level are left out.
std::vector<PsychometricPoint> psychometricPoints(const std::vector<ChoiceRow>& choices,
                                                  const std::string& participant);

}  // namespace apparatus::analysis
