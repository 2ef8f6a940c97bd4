// The Dear ImGui layer of the experiment screens, shared by the window and headless displays.
//
// ImGui's input is fed from our own InputEvents (experiments/display_input.hpp) rather than by
// its GLFW backend, so a window and a headless surface run exactly the same screen code; only
// the OpenGL 3 renderer backend is used. Mouse presses and releases are applied one per frame:
// a click that arrives within one frame (as xdotool or a fast hand produces) is still seen as
// a press on one frame and a release on the next. Keys are not given to ImGui: the screens
// read them from `frameEvents()` (ImGui's keyboard navigation is off).
//
// Fonts: DejaVu Sans (core::defaultFontFile) at sizes scaled to the display height, so text
// stays readable from the viewing distance: body = clamp(height / 34, 18, 44) px.
// Needs the display's OpenGL context current; one Ui at a time per thread.
#pragma once

#include "experiments/display_input.hpp"

#include <imgui.h>

#include <array>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <limits>
#include <map>
#include <vector>

namespace apparatus::experiments {

// Colours of the screens, as code values, derived from the background.
struct UiPalette {
  ImU32 background = 0;
  ImU32 text = 0;       // high contrast against the background
  ImU32 textMuted = 0;  // hints, progress
  ImU32 track = 0;      // slider tracks, outlines
  ImU32 marker = 0;     // slider markers
  ImU32 focus = 0;      // keyboard focus outline
  ImU32 button = 0;
  ImU32 buttonHover = 0;
  ImU32 buttonText = 0;
  ImU32 buttonDisabled = 0;
  ImU32 buttonTextDisabled = 0;
  ImU32 overlay = 0;  // dims the screen behind the Escape dialog
  ImU32 panel = 0;    // the dialog itself
};

UiPalette makePalette(const std::array<float, 3>& backgroundCode);

class Ui {
 public:
  Ui(int width, int height, const std::filesystem::path& fontFile, const UiPalette& palette);
  ~Ui();
  Ui(const Ui&) = delete;
  Ui& operator=(const Ui&) = delete;

  // Queues `events` for the next frame (frames drawn without ImGui call this, so that no
  // press or release is lost).
  void queue(const std::vector<InputEvent>& events) {
    m_pending.insert(m_pending.end(), events.begin(), events.end());
  }
  // Queues `events`, applies those this frame may take, and starts an ImGui frame.
  //
  // Presses stamped before acceptFromNs do not act: a key press or repeat and a mouse press
  // are refused (kept in refusedEvents(), not applied), and so are the repeats and the
  // release of a key or button whose press was refused, until it is released, and the repeats
  // of a key pressed before acceptFromNs and still held. The window's close request always
  // acts, and so does Escape while escapeOpens (the Escape dialog can open at any moment);
  // once the dialog is open Escape answers it, and is refused like any key when stamped
  // before acceptFromNs. Releases, motion, scrolling and focus changes are applied as always.
  // The presenter passes the first flip of the screen now accepting input (docs/display.md,
  // "Input before a screen is shown").
  static constexpr std::int64_t kAcceptAll = std::numeric_limits<std::int64_t>::min();
  static constexpr std::int64_t kAcceptNone = std::numeric_limits<std::int64_t>::max();
  void beginFrame(const std::vector<InputEvent>& events, std::int64_t nowNs,
                  std::int64_t acceptFromNs = kAcceptAll, bool escapeOpens = true);
  // Events applied this frame, in order (keys, mouse, focus, close).
  const std::vector<InputEvent>& frameEvents() const { return m_frameEvents; }
  // Presses refused this frame (see beginFrame), in order; their repeats and releases are not
  // listed.
  const std::vector<InputEvent>& refusedEvents() const { return m_refusedEvents; }
  // Time of the latest mouse release applied this frame (0 if none): a button's click time.
  std::int64_t lastReleaseNs() const { return m_lastReleaseNs; }
  // Time of the latest mouse press applied this frame (0 if none).
  std::int64_t lastPressNs() const { return m_lastPressNs; }
  // Ends the ImGui frame and draws it into the bound framebuffer.
  void render();

  int width() const { return m_width; }
  int height() const { return m_height; }
  ImFont* body() const { return m_body; }
  ImFont* title() const { return m_title; }
  ImFont* small() const { return m_small; }
  float bodyPx() const { return m_bodyPx; }
  const UiPalette& palette() const { return m_palette; }

 private:
  bool refuse(const InputEvent& e, std::int64_t acceptFromNs);
  bool m_escapeOpens = true;  // this frame's beginFrame argument

  int m_width;
  int m_height;
  UiPalette m_palette;
  ImGuiContext* m_context = nullptr;
  ImFont* m_body = nullptr;
  ImFont* m_title = nullptr;
  ImFont* m_small = nullptr;
  float m_bodyPx = 0;
  std::deque<InputEvent> m_pending;
  std::vector<InputEvent> m_frameEvents;
  std::vector<InputEvent> m_refusedEvents;
  std::map<int, std::int64_t>
      m_keyPressNs;               // held keys: their press's time, kAcceptNone if refused
  unsigned m_refusedButtons = 0;  // mouse buttons likewise, one bit each
  std::int64_t m_lastReleaseNs = 0;
  std::int64_t m_lastPressNs = 0;
  std::int64_t m_lastFrameNs = 0;
  bool m_inFrame = false;
};

}  // namespace apparatus::experiments
