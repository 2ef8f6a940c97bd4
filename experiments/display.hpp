// Display: where a session is drawn. One drawing API over two kinds of surface:
//  - a GLFW window, full screen on a chosen monitor or windowed, without decorations;
//  - an EGL headless surface (Mesa, no X server) rendering into a framebuffer object, for
//    tests, screenshots and benchmarks.
// Both give an OpenGL 3.3 core context (through libepoxy) that is current on the thread that
// opened the display; every call below must come from that thread.
//
// Presentation is locked to the refresh (experiments/frame_timing.hpp). When buffer swaps
// block on the vertical blank (a real monitor with vsync), the refresh rate is measured at
// start-up and `present` returns after the flip. When they do not (Xvfb, llvmpipe without a
// vblank, the headless surface), flips are paced by the clock at the nominal refresh rate:
// `present` waits until the intended time, then swaps. A headless display may run on a
// virtual clock that advances by exactly one refresh per flip: the same session then renders
// the same frames at the same timestamps every time, without sleeping.
#pragma once

#include "experiments/display_input.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace apparatus::experiments {

struct DisplayInfo {
  std::string kind;  // "window" or "headless"
  int width = 0;     // framebuffer size in pixels
  int height = 0;
  double nominalRefreshHz = 0;  // what the system (or the profile) says
  double refreshHz = 0;         // what flips are scheduled with: measured under hardware vsync
  bool hardwareVsync = false;   // swaps block on the vertical blank
  bool virtualClock = false;    // headless only: time advances one refresh per flip
  std::string glVersion;
  std::string glRenderer;
  std::string monitor;  // monitor name (full screen) or "" (windowed, headless)
  // How input events are stamped, in words (the window: X server times or arrival), and how
  // closely a key or button event's stamp follows the server's time of it (0: stamped as it
  // arrives).
  std::string inputTiming;
  std::int64_t inputPrecisionNs = 0;
};

class Display {
 public:
  virtual ~Display() = default;

  const DisplayInfo& info() const { return m_info; }
  int width() const { return m_info.width; }
  int height() const { return m_info.height; }
  std::int64_t periodNs() const;

  // This display's clock: steady_clock nanoseconds, or the virtual clock.
  virtual std::int64_t nowNs() const = 0;
  // Makes the context current and binds the frame's render target with a full viewport.
  virtual void beginFrame() = 0;
  // Shows the frame drawn since beginFrame, not before `intendedNs`; returns the measured
  // time of the flip (after the swap completed).
  virtual std::int64_t present(std::int64_t intendedNs) = 0;
  // Input received since the last call, oldest first, each event stamped when it arrived (the
  // window reads input while it waits to flip), or a window's key and button events with the X
  // server's times of them (docs/display.md, "Timing"; DisplayInfo::inputTiming says which).
  virtual std::vector<InputEvent> pollEvents() = 0;
  // RGBA8 pixels of the frame drawn since beginFrame (call before present), top row first.
  virtual std::vector<std::uint8_t> readPixels() = 0;

 protected:
  DisplayInfo m_info;
};

struct WindowDisplayOptions {
  bool fullscreen = true;
  int monitor = 0;   // index into the connected monitors (full screen)
  int width = 1280;  // windowed size in screen coordinates
  int height = 1024;
  int x = 0;  // windowed position
  int y = 0;
  double refreshHz = 0;  // nominal refresh; 0 = the monitor's video mode (or 60)
  std::string title = "apparatus";
};

// Throws core::Error("display.no-window") when no window can be opened (no X display, no
// OpenGL 3.3), ("display.monitor") for a monitor index that is not connected.
std::unique_ptr<Display> openWindowDisplay(const WindowDisplayOptions& options);

// Input a headless display delivers: called once per frame with the display's clock and the
// number of frames presented so far; returns the events to deliver now, stamped with the
// display's clock as they are read, except those the source stamped itself (timeNs not 0):
// a window stamps a press when it arrives, while the display waits to flip, and a test stamps
// one so to stand for a press made before a flip but read in the frame after it.
using InputSource = std::function<std::vector<InputEvent>(std::int64_t nowNs, std::int64_t frame)>;

struct HeadlessDisplayOptions {
  int width = 1280;
  int height = 1024;
  double refreshHz = 60;
  bool virtualClock = true;
  InputSource input;  // may be empty: no input at all
};

// Throws core::Error("display.no-egl") when Mesa's surfaceless EGL platform is unavailable.
std::unique_ptr<Display> openHeadlessDisplay(const HeadlessDisplayOptions& options);

}  // namespace apparatus::experiments
