// The X server's own times of a window's key and button events, on the steady clock.
//
// A window reads its input with GLFW's event loop while it waits to flip, and stamps each event
// as it arrives. Under hardware vsync the swap blocks until the vertical blank, and what
// arrives meanwhile is read, and so stamped, after the swap: up to half a refresh late
// (docs/display.md, "Timing"). Every X input event carries the time the server gave it, in
// milliseconds, whenever it is read. This class takes those times as Xlib reads the events
// from the connection (a hook on Xlib's conversion of key and button events, which runs before
// GLFW hands an event to its callbacks) and puts them on the steady clock.
//
// A local X server on Linux (Xorg, Xvfb, Xwayland) takes its times from the monotonic clock
// that steady_clock reads, in whole milliseconds modulo 2^32: an X time is then the steady
// time floor(t / 1 ms) of the moment t the server had the event, and maps to the middle of
// that millisecond, within ± 0.5 ms (Xorg reads the coarse monotonic clock where that ticks
// at least every millisecond, which lags by up to a tick more). Whether the server's clock is
// that one is checked, not assumed: round trips on a second connection of our own change a
// property of its window and read the PropertyNotify event the server stamps, whose time must
// lie between the request and the reply. Where most of them do not (a remote server, or one on
// the calendar clock, which can be set and could jump within a session), or the server cannot
// be reached a second time, X times are not used, and the window keeps the arrival times; so
// too for an event whose X time maps later than its arrival by more than the precision.
// Not thread-safe: the window's thread only.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

struct GLFWwindow;

namespace apparatus::experiments {

class X11InputTimes {
 public:
  // Stamps the events of GLFW's window `window` where GLFW runs on X11 (Debian's libglfw3
  // does). Checks the server's clock; never throws (where it fails, time() gives nothing).
  explicit X11InputTimes(GLFWwindow* window);
  ~X11InputTimes();
  X11InputTimes(const X11InputTimes&) = delete;
  X11InputTimes& operator=(const X11InputTimes&) = delete;

  enum class Kind { KeyDown, KeyUp, ButtonDown, ButtonUp };
  // The steady-clock time (ns) of the event GLFW is handing over now: the oldest event of this
  // kind and detail (X keycode, which is GLFW's scancode; or X button number) read from the
  // connection and not yet handed over, other than a copy of the last one handed over (an
  // input method's, with the same X time, which GLFW does not hand over). arrivedNs is when
  // the callback runs. Events read before it and never handed over (an input method kept
  // them) are dropped. Nothing where the event is not among those read, or its X time maps
  // later than arrivedNs by more than precisionNs(); otherwise at most arrivedNs.
  std::optional<std::int64_t> time(Kind kind, unsigned detail, std::int64_t arrivedNs);

  // Whether X times are in use, and how precisely they map (± ns), for the display's report.
  bool inUse() const { return m_inUse; }
  std::int64_t precisionNs() const { return m_precisionNs; }
  std::string describe() const;

  // The X button number of a GLFW mouse button (0 left, 1 right, 2 middle, 3.. the others).
  static unsigned xButton(int glfwButton);

  // The steady time (ns) that an X time of this machine's monotonic clock stands for: the
  // middle of its millisecond, the one nearest arrivedNs's that has those low 32 bits.
  static std::int64_t steadyOf(std::uint32_t serverMs, std::int64_t arrivedNs);
  // Whether an X time of that clock was read between fromNs and toNs, for a clock read
  // lagNs late at most.
  static bool readBetween(std::uint32_t serverMs, std::int64_t fromNs, std::int64_t toNs,
                          std::int64_t lagNs = 0);

 private:
  bool checkClock();

  struct Connection;
  std::unique_ptr<Connection> m_connection;  // the second connection and its window
  void* m_display = nullptr;
  unsigned long m_window = 0;
  bool m_inUse = false;
  bool m_checkedAgain = false;
  std::int64_t m_lagNs = 0;  // how late the server may read its clock (a coarse clock's tick)
  std::int64_t m_precisionNs = 0;
  std::string m_why = "no X display";  // why X times are not used
  // The X time of the last event handed over, by event type and detail.
  std::map<std::uint32_t, std::uint32_t> m_lastHandedOver;
};

}  // namespace apparatus::experiments
