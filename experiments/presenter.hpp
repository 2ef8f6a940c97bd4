// Presenter: what the runner loop asks of whatever shows a session to an observer.
//
// The runner (experiments/session) owns the plan, the store and the order of screens; a
// Presenter only shows what it is handed and reports what happened. Two implementations:
//  - the window UI (GLFW window or EGL headless surface with Dear ImGui screens), and
//  - the simulated observer (experiments/observer), which answers from a model file.
// Everything that crosses this interface is plain data, so either side can be tested alone.
//
// Conventions used by every struct below:
//  - Monotonic times are std::chrono::steady_clock nanoseconds (`steadyNowNs()`); they are
//    comparable only within one process run. Wall-clock times are UTC nanoseconds since the
//    Unix epoch (`utcNowNs()`) and serve to place a trial in the calendar, not to time it.
//  - A position is where a stimulus appears: 0 = left (side by side) or first (sequential),
//    1 = right or second. Rating trials have one stimulus at position 0.
//  - A rating value is in [0, 1]: 0 at the scale's left label, 1 at its right label.
//  - Frames hold linear-light RGB(A) in [0, 1] relative to the display's white (PNG frames
//    decoded through the sRGB curve); the display applies its profile (gamma or LUT) on output.
#pragma once

#include "core/image.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace apparatus::experiments {

inline std::int64_t steadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
inline std::int64_t utcNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

enum class TrialKind { Rating, TwoAfc };

// How the two stimuli of a 2AFC trial are shown.
enum class TwoAfcLayout { SideBySide, Sequential };

// One stimulus ready to draw: every frame decoded, in frame order. Shared, because the same
// frames may sit in a preload cache and in the trial being shown.
struct LoadedStimulus {
  std::string id;
  std::vector<core::Image> frames;  // one for a still image
  double fps = 0;                   // animation rate in frames per second; 0 for a still
  bool loop = true;                 // animations loop until the response (or stimulus duration)
};

// One continuous rating scale: a slider between two labels.
struct ScaleView {
  std::string name;      // stable id stored with the response ("glossy")
  std::string left;      // label at value 0 ("matte")
  std::string right;     // label at value 1 ("glossy")
  std::string question;  // optional line above the slider; may be empty
};

// Times of a trial's phases, in milliseconds. 0 means "not used" unless said otherwise.
struct TrialTiming {
  double fixationMs = 0;         // fixation cross before the (first) stimulus
  double stimulusMs = 0;         // how long each stimulus stays up; 0 = until the response
  double isiMs = 0;              // blank between the two stimuli of a sequential 2AFC trial
  double responseTimeoutMs = 0;  // 0 = wait for the response without limit
  double feedbackMs = 0;         // how long feedback stays up when feedback is on
  double itiMs = 0;              // blank after the response, before the next screen
};

// Everything the presenter needs to run one trial.
struct TrialView {
  // Identity and progress.
  int index = 0;          // position in the session's plan, 0-based (practice included)
  int total = 0;          // trials in the plan
  int block = 0;          // block number (0-based); -1 for practice trials
  bool practice = false;  // practice trials are shown like the others but not analysed
  TrialKind kind = TrialKind::Rating;

  // Stimuli in position order (1 for rating, 2 for 2AFC), with their decoded frames.
  std::vector<std::string> stimulusIds;
  std::vector<std::shared_ptr<const LoadedStimulus>> stimuli;

  // Rating: the scales, shown all at once below the stimulus, in this order.
  std::vector<ScaleView> scales;
  std::string instruction;  // optional short line shown with the stimulus

  // 2AFC.
  TwoAfcLayout layout = TwoAfcLayout::SideBySide;
  std::string question;  // "In which image does the shape appear sharper?"
  // Key names choosing position 0 and position 1, lowercase: a letter or digit ("f", "j"),
  // or one of "left", "right", "up", "down", "space", "enter".
  std::vector<std::string> responseKeys = {"left", "right"};
  std::string nextKey = "space";  // confirms the ratings ("Next"), as a key name like the above
  bool feedback = false;          // show correct / wrong after the choice
  int targetPosition = -1;        // position of the stimulus the question asks for; -1 = none

  TrialTiming timing;
  // Size of each stimulus on screen in degrees of visual angle (the display turns it into
  // pixels with its profile); 0 = native pixel size.
  double stimulusDeg = 0;
};

// The response on one rating scale.
struct ScaleRating {
  std::string scale;              // ScaleView::name
  double value = 0;               // in [0, 1]
  std::int64_t firstTouchNs = 0;  // steady clock: first time the slider was touched
  std::int64_t lastChangeNs = 0;  // steady clock: last change of the value
  int changes = 0;                // how many times the value was changed (drags, key steps)
};

// The response of a 2AFC trial.
struct Choice {
  int position = -1;            // 0 or 1
  std::string key;              // the key that chose it, as in TrialView::responseKeys
  std::int64_t responseNs = 0;  // steady clock
};

// One presented frame: when it was meant to flip and when it did.
struct FlipRecord {
  std::int64_t intendedNs = 0;  // steady clock
  std::int64_t measuredNs = 0;  // steady clock, after the swap returned (or by timer query)
  int frame = 0;                // stimulus frame index shown
  int position = 0;             // which stimulus (position) the flip belongs to
};

// Timing quality of the trial's presentation.
struct FlipSummary {
  int flips = 0;              // buffer swaps while a stimulus was on screen
  int droppedFrames = 0;      // refreshes on which the intended frame was not shown
  double refreshHz = 0;       // measured refresh rate (0 = unknown, e.g. simulated)
  double meanIntervalMs = 0;  // mean time between flips
  double maxLateMs = 0;       // worst measured-minus-intended delay
};

// Something that happened during a screen, logged in the store's `events` table.
struct PresenterEvent {
  std::string kind;  // "focus-lost", "focus-gained", "pause", "resume",
                     // "escape-cancelled", "escape-confirmed", "timeout",
                     // "early-input" (a press before its screen accepted input), ...
  std::int64_t steadyNs = 0;
  std::int64_t utcNs = 0;
  std::string detail;  // free text for a human reader; may be empty
};

struct TrialResult {
  // Set when the observer confirmed Escape: the session is marked aborted and the committed
  // trials stay. A trial aborted before its answer stores no response; a 2AFC choice already
  // made (Escape during feedback) is stored with it.
  bool aborted = false;
  // Set when responseTimeoutMs passed without a response (ratings/choice left empty).
  bool timedOut = false;

  std::int64_t onsetNs = 0;     // steady clock: first flip of the (first) stimulus
  std::int64_t onsetUtcNs = 0;  // wall clock at the same moment
  std::int64_t responseNs = 0;  // steady clock: "Next" pressed or choice key down
  double rtMs = 0;              // (responseNs - onsetNs) / 1e6

  std::vector<ScaleRating> ratings;  // rating trials: one per scale, in TrialView order
  std::optional<Choice> choice;      // 2AFC trials

  FlipSummary flipSummary;
  std::vector<FlipRecord> flips;  // may be empty when the presenter does not log flips
  std::vector<PresenterEvent> events;
};

// A screen of text (instructions, practice done, end).
struct TextView {
  std::string title;
  std::string body;                        // paragraphs separated by blank lines
  std::string continueLabel = "Continue";  // empty: no button (the end screen)
};

struct BreakView {
  int done = 0;  // trials completed so far
  int total = 0;
  double minimumSeconds = 0;  // the continue button appears after this long
  std::string text;           // the protocol's break text
};

// How a text or break screen ended.
struct ScreenResult {
  bool aborted = false;  // Escape confirmed
  std::vector<PresenterEvent> events;
};

// Context of the whole session, handed once before the first screen.
struct SessionView {
  std::string protocolName;
  std::string participant;  // pseudonymous code
  int sessionNumber = 1;
  bool resumed = false;  // continuing an earlier, interrupted session
  int firstTrial = 0;    // index of the first trial still to run
  int total = 0;
  std::string nextKey = "space";  // leaves instructions and breaks (Escape is reserved)
};

class Presenter {
 public:
  virtual ~Presenter() = default;

  // Called once before any screen.
  virtual void begin(const SessionView& session) {}
  virtual ScreenResult showInstructions(const TextView& text) = 0;
  // Shows the trial and returns when it is answered, timed out or aborted.
  virtual TrialResult present(const TrialView& trial) = 0;
  virtual ScreenResult showBreak(const BreakView& view) = 0;
  // The last screen; returns when the observer dismissed it (or at once when simulated).
  virtual void showEnd(const TextView& text) = 0;
  // Called once after the last screen, also after an abort.
  virtual void end() {}
  // The screen and its timing as measured, for the session's record (a `display` event at
  // every start and resume, since a resumed session may run on another machine); empty when
  // there is nothing to say (a simulated observer: the session records its model).
  virtual std::string describe() const { return {}; }
};

}  // namespace apparatus::experiments
