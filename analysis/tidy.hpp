// Tidy tables: the plain form every analysis in this module reads.
//
// A study database becomes three tables (analysis/load.hpp builds them from a Store; tests build
// them directly from a simulated observer with a known structure):
//  - `stimuli`: one row per stimulus with its coordinates in the protocol's stimulus space (in
//    protocol order) and every resolved parameter, flattened to dotted names ("material.k_n");
//  - `ratings`: one row per response on one rating scale (long format);
//  - `choices`: one row per two-alternative forced-choice response.
// Rows refer to stimuli by id. Nothing here knows about SQLite or files.
#pragma once

#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace apparatus::analysis {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct StimulusInfo {
  std::string id;
  // Coordinates in the protocol's stimulus space, in the order the protocol lists its factors.
  std::vector<std::pair<std::string, double>> space;
  // Every numeric resolved parameter (flattened JSON paths, "material.alpha_w").
  std::map<std::string, double> numeric;
  // Every text parameter ("material.model" = "hazy-gloss").
  std::map<std::string, std::string> text;

  // Value of a space coordinate or numeric parameter; nullopt when the stimulus has neither.
  std::optional<double> value(const std::string& name) const;
};

// A rating scale as the participant saw it: a slider from the left pole to the right pole.
// Ratings grow towards the right pole.
struct ScaleInfo {
  std::string name;
  std::string left;
  std::string right;
};

struct RatingRow {
  std::string participant;   // pseudonymous id
  std::string session;
  int trial = 0;             // index of the trial in the session's plan (0-based)
  int block = 0;
  int repetition = 0;        // 1-based repetition of this stimulus within the session
  std::string stimulusId;
  std::string scale;
  double rating = kNaN;      // as logged (the slider position, 0 = left pole, 1 = right pole)
  double rtMs = kNaN;        // from stimulus onset to the confirmation of this scale
  bool practice = false;
  int droppedFrames = -1;    // refreshes the trial's stimulus missed on screen; -1: not recorded
};

struct ChoiceRow {
  std::string participant;
  std::string session;
  int trial = 0;
  int block = 0;
  int repetition = 0;
  std::string stimulusFirst;   // left (or first interval)
  std::string stimulusSecond;  // right (or second interval)
  int chosen = 0;              // 0: first/left, 1: second/right
  int correct = -1;            // 1 correct, 0 wrong, -1 when the trial has no correct answer
  std::string condition;       // label of the condition the trial belongs to
  double level = kNaN;         // value of the condition variable (abscissa of a psychometric fit)
  double rtMs = kNaN;
  bool practice = false;
  int droppedFrames = -1;      // as RatingRow

  const std::string& chosenStimulus() const { return chosen == 0 ? stimulusFirst : stimulusSecond; }
};

// How one session ran, from the store's trials and events: what a reader checks before
// trusting its response times (docs/analysis.md, "Sessions and timing"). Counts cover the
// answered trials, practice included.
struct SessionQuality {
  std::string participant;
  int sessionNumber = 1;
  std::string status;       // "running", "aborted", "completed"
  std::string observer;     // the simulated observer's model; empty for a person
  std::string displayName;  // the display profile's name
  std::string display;      // the last `display` event: the screen and how it was timed
  int trialsDone = 0;
  int trialsTotal = 0;
  int runs = 0;  // the start and every resume
  int timedOut = 0;
  int flips = 0;            // stimulus frames shown
  int droppedFrames = 0;
  int trialsWithDrops = 0;
  double maxLateMs = 0;     // the worst flip, measured minus intended
  double refreshHz = 0;     // the median measured refresh over the trials (0: not measured)
  int focusLosses = 0;
  int escapes = 0;          // the Escape dialog opened (cancelled or confirmed)
  int earlyInputs = 0;      // presses made before their screen accepted input
  int lateOnsets = 0;       // onsets that waited for the frames to be converted
};

struct TidyData {
  std::string protocolName;
  std::string protocolHash;
  std::string source;                 // where the data came from (database path)
  int sessions = 0;                   // sessions read (0 when unknown, e.g. from a CSV)
  int simulatedSessions = 0;          // of which answered by a simulated observer
  std::vector<std::string> observerModels;  // names of those observer models
  std::vector<std::string> notes;     // caveats found while loading, shown in the report
  std::vector<ScaleInfo> scales;      // in protocol order
  std::string levelName;              // name of the 2AFC condition variable ("warp.alpha")
  std::string question;               // the 2AFC question as shown
  std::vector<StimulusInfo> stimuli;  // in protocol expansion order
  std::vector<RatingRow> ratings;
  std::vector<ChoiceRow> choices;
  std::vector<SessionQuality> sessionQuality;  // every session read, in store order

  const StimulusInfo* findStimulus(const std::string& id) const;
  const ScaleInfo* findScale(const std::string& name) const;
  // Participant ids in order of first appearance (ratings, then choices).
  std::vector<std::string> participants() const;
  // Scale names in protocol order, then any scale that only appears in the rows.
  std::vector<std::string> scaleNames() const;
  // Names of the space coordinates (protocol order, from the first stimulus that has them).
  std::vector<std::string> spaceNames() const;
};

}  // namespace apparatus::analysis
