// The X server's times of key and button events (x11_input_times.hpp).
#include "experiments/x11_input_times.hpp"

#include "experiments/presenter.hpp"

#include <dlfcn.h>
#include <fmt/format.h>
#include <poll.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <deque>
#include <map>
#include <mutex>
#include <vector>

// Xlibint.h declares XESetWireToEvent, and defines min and max as macros.
#include <X11/Xatom.h>
#include <X11/Xlibint.h>
#undef min
#undef max

struct GLFWwindow;

namespace apparatus::experiments {

namespace {

using WireProc = Bool (*)(::Display*, XEvent*, xEvent*);

constexpr int kHookedTypes[] = {KeyPress, KeyRelease, ButtonPress, ButtonRelease};
// Events read and not handed over are kept up to this many (the oldest dropped first).
constexpr std::size_t kMaxRecords = 512;

struct Record {
  std::uint64_t seq;
  unsigned long window;
  int type;
  unsigned detail;
  std::uint32_t timeMs;
};

// The hook on one Display's conversion of key and button events: Xlib calls it for every such
// event it reads from the connection, with the display locked, before GLFW sees the event.
// Lock order: Xlib's display lock, then the mutex (recordEvent); Xlib is never called with
// the mutex held.
struct Hook {
  std::mutex mutex;
  ::Display* display = nullptr;
  std::atomic<WireProc> previous[LASTEvent] = {};
  int users = 0;
  std::uint64_t next = 0;
  std::deque<Record> records;
};

Hook& hook() {
  static Hook h;
  return h;
}

Bool recordEvent(::Display* display, XEvent* out, xEvent* wire) {
  Hook& h = hook();
  const int type = wire->u.u.type & 0x7f;
  WireProc previous = type < LASTEvent ? h.previous[type].load() : nullptr;
  // Xlib's own conversion, for an event read while the hook was being installed.
  if (!previous) previous = _XWireToEvent;
  const Bool converted = previous(display, out, wire);
  if (!converted) return converted;
  std::lock_guard lock(h.mutex);
  if (display != h.display) return converted;
  Record r{h.next++, 0, out->type, 0, 0};
  if (out->type == KeyPress || out->type == KeyRelease) {
    r.window = out->xkey.window;
    r.detail = out->xkey.keycode;
    r.timeMs = std::uint32_t(out->xkey.time);
  } else if (out->type == ButtonPress || out->type == ButtonRelease) {
    r.window = out->xbutton.window;
    r.detail = out->xbutton.button;
    r.timeMs = std::uint32_t(out->xbutton.time);
  } else {
    return converted;
  }
  h.records.push_back(r);
  if (h.records.size() > kMaxRecords) h.records.pop_front();
  return converted;
}

void installHook(::Display* display) {
  Hook& h = hook();
  {
    std::lock_guard lock(h.mutex);
    if (h.display != display) {
      // A display GLFW opened again (the previous one closed with its hooks).
      h.display = display;
      h.users = 0;
      h.records.clear();
    }
    if (h.users++ > 0) return;
  }
  for (int type : kHookedTypes) h.previous[type] = XESetWireToEvent(display, type, recordEvent);
}

void removeHook(::Display* display) {
  Hook& h = hook();
  {
    std::lock_guard lock(h.mutex);
    if (h.display != display || --h.users > 0) return;
    h.display = nullptr;
    h.records.clear();
  }
  for (int type : kHookedTypes) XESetWireToEvent(display, type, h.previous[type].load());
}

int xType(X11InputTimes::Kind kind) {
  switch (kind) {
    case X11InputTimes::Kind::KeyDown: return KeyPress;
    case X11InputTimes::Kind::KeyUp: return KeyRelease;
    case X11InputTimes::Kind::ButtonDown: return ButtonPress;
    case X11InputTimes::Kind::ButtonUp: return ButtonRelease;
  }
  return 0;
}

// The round trips that check the server's clock, and how many of them must agree.
constexpr int kRoundTrips = 16;
constexpr int kAgreeing = 12;
constexpr std::int64_t kMsNs = 1'000'000;

}  // namespace

struct X11InputTimes::Connection {
  ::Display* display = nullptr;
  Window window = 0;
  Atom atom = 0;
  ~Connection() {
    if (!display) return;
    if (window) XDestroyWindow(display, window);
    XCloseDisplay(display);
  }
  // One property change and the server's time of it; false if no reply came within a second.
  bool roundTrip(std::int64_t& sentNs, std::int64_t& receivedNs, std::uint32_t& serverMs) {
    sentNs = steadyNowNs();
    XChangeProperty(display, window, atom, XA_INTEGER, 32, PropModeAppend, nullptr, 0);
    XFlush(display);
    const std::int64_t deadline = sentNs + 1000 * kMsNs;
    XEvent event;
    for (;;) {
      if (XCheckTypedWindowEvent(display, window, PropertyNotify, &event)) break;
      const std::int64_t left = deadline - steadyNowNs();
      if (left <= 0) return false;
      pollfd fd{ConnectionNumber(display), POLLIN, 0};
      poll(&fd, 1, int(std::max<std::int64_t>(1, left / kMsNs)));
    }
    receivedNs = steadyNowNs();
    serverMs = std::uint32_t(event.xproperty.time);
    return true;
  }
};

X11InputTimes::X11InputTimes(GLFWwindow* window) {
  // GLFW's X11 display and window (glfw3native.h's functions), looked up in the GLFW the
  // process loaded: a GLFW built for Wayland alone has none, and its events have no X times.
  // typedef, not using: cppcheck 2.10 cannot parse the alias of a function pointer type.
  typedef ::Display* (*GetDisplay)();
  typedef Window (*GetWindow)(GLFWwindow*);
  const auto getDisplay = reinterpret_cast<GetDisplay>(dlsym(RTLD_DEFAULT, "glfwGetX11Display"));
  const auto getWindow = reinterpret_cast<GetWindow>(dlsym(RTLD_DEFAULT, "glfwGetX11Window"));
  if (!getDisplay || !getWindow || !window) {
    m_why = "GLFW does not run on X11";
    return;
  }
  ::Display* d = getDisplay();
  if (!d) {
    m_why = "GLFW does not run on X11";
    return;
  }
  m_display = d;
  m_window = getWindow(window);
  installHook(d);
  auto c = std::make_unique<Connection>();
  c->display = XOpenDisplay(DisplayString(d));
  if (!c->display) {
    m_why = "no second connection to the X server";
    return;
  }
  XSetWindowAttributes attributes{};
  attributes.event_mask = PropertyChangeMask;
  c->window = XCreateWindow(c->display, DefaultRootWindow(c->display), 0, 0, 1, 1, 0, 0,
                            InputOnly, CopyFromParent, CWEventMask, &attributes);
  c->atom = XInternAtom(c->display, "_APPARATUS_SERVER_TIME", False);
  m_connection = std::move(c);
  // Xorg reads the coarse monotonic clock where it ticks at least every millisecond
  // (GetTimeInMillis): its times then lag by up to a tick.
  timespec coarse{};
  if (clock_getres(CLOCK_MONOTONIC_COARSE, &coarse) == 0 && coarse.tv_sec == 0 &&
      coarse.tv_nsec <= kMsNs)
    m_lagNs = coarse.tv_nsec;
  m_precisionNs = kMsNs / 2 + m_lagNs;
  m_inUse = checkClock();
}

X11InputTimes::~X11InputTimes() {
  if (m_display) removeHook(static_cast<::Display*>(m_display));
}

unsigned X11InputTimes::xButton(int glfwButton) {
  // X numbers the left, middle and right buttons 1, 2, 3 and the wheel 4 to 7; GLFW's
  // buttons from 3 on are X's from 8 on.
  if (glfwButton == 0) return 1;
  if (glfwButton == 1) return 3;
  if (glfwButton == 2) return 2;
  return unsigned(glfwButton + 5);
}

namespace {
// The whole milliseconds of a steady time, and those of an X time nearest them.
std::int64_t floorMs(std::int64_t ns) {
  return ns >= 0 ? ns / kMsNs : -((-ns + kMsNs - 1) / kMsNs);
}
std::int64_t nearestMs(std::uint32_t serverMs, std::int64_t nearNs) {
  const std::int64_t near = floorMs(nearNs);
  return near - std::int64_t(std::int32_t(std::uint32_t(near) - serverMs));
}
}  // namespace

std::int64_t X11InputTimes::steadyOf(std::uint32_t serverMs, std::int64_t arrivedNs) {
  return nearestMs(serverMs, arrivedNs) * kMsNs + kMsNs / 2;
}

bool X11InputTimes::readBetween(std::uint32_t serverMs, std::int64_t fromNs, std::int64_t toNs,
                                std::int64_t lagNs) {
  const std::int64_t ms = nearestMs(serverMs, toNs);
  return floorMs(fromNs - lagNs) <= ms && ms <= floorMs(toNs);
}

bool X11InputTimes::checkClock() {
  if (!m_connection) return false;
  int agreeing = 0;
  for (int i = 0; i < kRoundTrips; ++i) {
    std::int64_t sent = 0, received = 0;
    std::uint32_t serverMs = 0;
    if (!m_connection->roundTrip(sent, received, serverMs)) {
      m_why = "the X server did not answer within a second";
      return false;
    }
    // A server busy with input may stamp a request with the time it last read, which is
    // earlier: most round trips, not all, must agree.
    agreeing += readBetween(serverMs, sent, received, m_lagNs);
  }
  if (agreeing < kAgreeing) {
    m_why = fmt::format(
        "the X server's clock is not this machine's monotonic clock: {} of {} round trips "
        "agreed",
        agreeing, kRoundTrips);
    return false;
  }
  return true;
}

std::optional<std::int64_t> X11InputTimes::time(Kind kind, unsigned detail,
                                                std::int64_t arrivedNs) {
  if (!m_display) return std::nullopt;
  std::uint32_t serverMs = 0;
  {
    Hook& h = hook();
    std::lock_guard lock(h.mutex);
    if (h.display != m_display) return std::nullopt;
    const int type = xType(kind);
    const std::uint32_t key = std::uint32_t(type) << 24 | (detail & 0xffffff);
    const auto last = m_lastHandedOver.find(key);
    auto found = std::find_if(h.records.begin(), h.records.end(), [&](const Record& r) {
      // An input method (ibus) sends a key press again with the original's time, and GLFW
      // hands over only the first: a copy of what was handed over is not this event.
      return r.window == m_window && r.type == type && r.detail == detail &&
             !(last != m_lastHandedOver.end() && r.timeMs == last->second);
    });
    if (found == h.records.end()) return std::nullopt;
    serverMs = found->timeMs;
    m_lastHandedOver[key] = found->timeMs;
    // GLFW hands events over in the order they were read: this window's events read before
    // this one and still here were kept by an input method and will not come.
    const std::uint64_t seq = found->seq;
    h.records.erase(std::remove_if(h.records.begin(), h.records.end(),
                                   [&](const Record& r) {
                                     return r.window == m_window && r.seq <= seq;
                                   }),
                    h.records.end());
  }
  if (!m_inUse) return std::nullopt;
  const std::int64_t mapped = steadyOf(serverMs, arrivedNs);
  if (mapped > arrivedNs + m_precisionNs) {
    // Later than it arrived: the server's clock is not what it was. Check it once more, and
    // keep the arrival time for this event.
    if (!m_checkedAgain) {
      m_checkedAgain = true;
      m_inUse = checkClock();
    }
    return std::nullopt;
  }
  return std::min(mapped, arrivedNs);
}

std::string X11InputTimes::describe() const {
  if (!m_inUse) return "input stamped as it arrives (" + m_why + ")";
  return fmt::format(
      "keys and buttons stamped with the X server's times of them (within {:.1f} ms); other "
      "input stamped as it arrives",
      double(m_precisionNs) / 1e6);
}

}  // namespace apparatus::experiments
