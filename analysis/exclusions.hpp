// Configurable exclusions, applied before any statistic, and the record of what they removed.
//
// In order:
//  1. practice trials are dropped (unless `keepPractice`);
//  2. single responses with a response time outside [minRtMs, maxRtMs] are dropped (a bound of
//     0 is off): too fast to have looked, or the participant was away; and, when
//     maxDroppedFrames >= 0, the responses of trials whose stimulus dropped more frames than
//     that (a trial without a record of its frames is kept);
//  3. participants named in `participants` are removed;
//  4. participants with fewer responses than `minCompletion` times those of the most complete
//     participant are removed (0: off), e.g. 1.0 keeps complete sessions only;
//  5. participants whose test-retest correlation (Fisher average over scales, reliability.hpp)
//     is below `minRetest` are removed (NaN: off). Computed on the data left by steps 1-4.
#pragma once

#include "analysis/tidy.hpp"

#include <string>
#include <vector>

namespace apparatus::analysis {

struct ExclusionRules {
  std::vector<std::string> participants;
  bool keepPractice = false;
  double minRtMs = 0;
  double maxRtMs = 0;
  int maxDroppedFrames = -1;  // -1: off
  double minCompletion = 0;
  double minRetest = kNaN;
};

struct ExcludedParticipant {
  std::string participant;
  std::string reason;
};

struct ExclusionReport {
  std::vector<ExcludedParticipant> participants;
  int practiceDropped = 0;
  int tooFastDropped = 0;
  int tooSlowDropped = 0;
  int droppedFramesDropped = 0;  // responses of trials that dropped too many frames
  int participantRowsDropped = 0;  // responses of excluded participants
  int ratingsKept = 0;
  int choicesKept = 0;
  // One line per rule that is on, for the report ("responses faster than 150 ms: 3 dropped").
  std::vector<std::string> describe(const ExclusionRules& rules) const;
};

TidyData applyExclusions(const TidyData& data, const ExclusionRules& rules,
                         ExclusionReport* report);

}  // namespace apparatus::analysis
