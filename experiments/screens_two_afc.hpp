// The two-alternative forced-choice screen.
//
// Side by side: the question above, the two stimuli next to each other (a gap of a quarter of
// the stimulus width, at least one body-font em), and under each the key that chooses it.
// Sequential: one stimulus at a time in the centre, then the question with the two keys
// ("first" / "second"). The timing of the phases is the presenter's; this screen draws the
// phase it is told and turns the protocol's response keys into a chosen position.
// Feedback, when the protocol asks for it, is a word in the centre: "Correct" or "Wrong".
// Practice trials say so in a corner.
#pragma once

#include "experiments/display_input.hpp"
#include "experiments/gl_stimulus_pass.hpp"
#include "experiments/presenter.hpp"
#include "experiments/screens_layout.hpp"
#include "experiments/screens_ui.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace apparatus::experiments {

enum class TwoAfcPhase { Blank, Fixation, Stimulus, Isi, Response, Feedback };

const char* phaseName(TwoAfcPhase phase);

class TwoAfcScreen {
 public:
  // Throws core::Error("display.response-key") when a response key name is unknown or the
  // trial does not give exactly two distinct keys.
  TwoAfcScreen(const Ui& ui, const TrialView& trial, ImVec2 stimulusSize);

  // Where stimulus `position` is drawn (sequential: both in the centre).
  PixelRect stimulusRect(int position) const { return m_rects[std::size_t(position)]; }
  float stimulusScale() const { return m_stimulusScale; }

  struct Choice {
    int position = -1;
    int key = 0;
    std::int64_t timeNs = 0;
  };
  // Draws `phase`; when `acceptResponse`, the first response key in `events` is the choice.
  // `visiblePosition` is the stimulus on screen in a sequential Stimulus phase.
  Choice frame(const Ui& ui, const std::vector<InputEvent>& events, TwoAfcPhase phase,
               int visiblePosition, bool acceptResponse, bool inputBlocked);
  void setFeedback(bool correct) { m_correct = correct; }
  const ScreenLayout& layout() const { return m_layout; }

 private:
  TrialView m_trial;
  std::array<int, 2> m_keys{};
  std::array<PixelRect, 2> m_rects{};
  float m_stimulusScale = 1;
  float m_questionTop = 0;
  float m_keysTop = 0;
  bool m_correct = false;
  ScreenLayout m_layout;
};

}  // namespace apparatus::experiments
