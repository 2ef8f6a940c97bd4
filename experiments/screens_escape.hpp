// The Escape dialog: Escape (or the window manager's close) never ends a session at once. It
// dims the screen and asks "End the session now?"; Y or the "End session" button confirms,
// N, Escape or "Continue" goes back to the screen as it was. Committed responses are kept
// either way; the runner marks a confirmed session as aborted.
#pragma once

#include "experiments/display_input.hpp"
#include "experiments/screens_layout.hpp"
#include "experiments/screens_ui.hpp"

#include <vector>

namespace apparatus::experiments {

class EscapeDialog {
 public:
  enum class Result { None, Opened, Cancelled, Confirmed };

  bool isOpen() const { return m_open; }

  // Looks at this frame's events: opens on Escape / CloseRequested (what follows it in the
  // same frame came before the dialog was shown and answers nothing); while open, handles its
  // keys and buttons and draws itself over everything (call after the screen is drawn, inside
  // the screen window). Returns what happened this frame.
  Result frame(const Ui& ui, const std::vector<InputEvent>& events);
  // The events the screen under the dialog may see this frame: none while it is open, and
  // nothing from an Escape on. Call before the screen draws, then `frame` after it.
  std::vector<InputEvent> passThrough(const std::vector<InputEvent>& events) const;

  void addToLayout(ScreenLayout& layout) const;

 private:
  bool m_open = false;
  LayoutBox m_continue;
  LayoutBox m_end;
};

}  // namespace apparatus::experiments
