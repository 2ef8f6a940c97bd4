// The window display: GLFW, OpenGL 3.3 core, no decorations, vsync on.
#include "experiments/display.hpp"

#include "core/error.hpp"
#include "experiments/gl_framebuffer.hpp"
#include "experiments/presenter.hpp"
#include "experiments/x11_input_times.hpp"

#include <epoxy/gl.h>
// After epoxy: GLFW must not pull in a system GL header of its own.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace apparatus::experiments {

namespace {

std::string& lastGlfwError() {
  static std::string error;
  return error;
}

void onGlfwError(int code, const char* description) {
  lastGlfwError() =
      fmt::format("{} (GLFW error 0x{:x})", description ? description : "unknown", code);
}

// glfwInit once per process, glfwTerminate when the last window closes.
class GlfwLibrary {
 public:
  GlfwLibrary() {
    std::lock_guard lock(mutex());
    if (users()++ > 0) return;
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) {
      --users();
      throw core::Error("display.no-window", "cannot open a window: " + lastGlfwError(), {},
                        "run it inside an X session (DISPLAY must be set), or use the headless "
                        "display or a simulated observer");
    }
  }
  ~GlfwLibrary() {
    std::lock_guard lock(mutex());
    if (--users() == 0) glfwTerminate();
  }
  GlfwLibrary(const GlfwLibrary&) = delete;
  GlfwLibrary& operator=(const GlfwLibrary&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& users() {
    static int n = 0;
    return n;
  }
};

class WindowDisplay final : public Display {
 public:
  explicit WindowDisplay(const WindowDisplayOptions& options) {
    GLFWmonitor* monitor = nullptr;
    const GLFWvidmode* mode = nullptr;
    if (options.fullscreen) {
      int count = 0;
      GLFWmonitor** monitors = glfwGetMonitors(&count);
      if (options.monitor < 0 || options.monitor >= count)
        throw core::Error("display.monitor",
                          fmt::format("monitor {} is not connected ({} monitor{} found)",
                                      options.monitor, count, count == 1 ? "" : "s"),
                          {},
                          count > 0 ? fmt::format("use a monitor index from 0 to {}", count - 1)
                                    : std::string("connect a monitor or run windowed"));
      monitor = monitors[options.monitor];
      mode = glfwGetVideoMode(monitor);
      m_info.monitor = glfwGetMonitorName(monitor) ? glfwGetMonitorName(monitor) : "";
    } else if (GLFWmonitor* primary = glfwGetPrimaryMonitor()) {
      mode = glfwGetVideoMode(primary);
    }

    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_DECORATED, GLFW_FALSE);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    glfwWindowHint(GLFW_FOCUSED, GLFW_TRUE);
    // A full-screen window that loses focus must stay up: the observer may click back.
    glfwWindowHint(GLFW_AUTO_ICONIFY, GLFW_FALSE);
    glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
    glfwWindowHint(GLFW_DEPTH_BITS, 0);
    glfwWindowHint(GLFW_STENCIL_BITS, 0);
    int width = options.width, height = options.height;
    if (monitor && mode) {
      glfwWindowHint(GLFW_RED_BITS, mode->redBits);
      glfwWindowHint(GLFW_GREEN_BITS, mode->greenBits);
      glfwWindowHint(GLFW_BLUE_BITS, mode->blueBits);
      glfwWindowHint(GLFW_REFRESH_RATE, mode->refreshRate);
      width = mode->width;
      height = mode->height;
    }
    if (width < 1 || height < 1)
      throw core::Error("display.size",
                        fmt::format("a window of {}x{} is out of range", width, height));
    m_window = glfwCreateWindow(width, height, options.title.c_str(), monitor, nullptr);
    if (!m_window)
      throw core::Error("display.no-window",
                        "cannot create an OpenGL 3.3 core window: " + lastGlfwError(), {},
                        "the X server needs OpenGL 3.3 (Mesa's llvmpipe provides it)");
    if (!monitor) glfwSetWindowPos(m_window, options.x, options.y);
    glfwSetWindowUserPointer(m_window, this);
    // Before the window shows: its first events' X times are read with them.
    m_inputTimes = std::make_unique<X11InputTimes>(m_window);
    glfwSetKeyCallback(m_window, onKey);
    glfwSetMouseButtonCallback(m_window, onMouseButton);
    glfwSetCursorPosCallback(m_window, onCursor);
    glfwSetScrollCallback(m_window, onScroll);
    glfwSetWindowFocusCallback(m_window, onFocus);
    glfwSetWindowCloseCallback(m_window, onClose);
    glfwShowWindow(m_window);
    glfwFocusWindow(m_window);
    glfwMakeContextCurrent(m_window);
    glfwSwapInterval(1);

    int fbWidth = 0, fbHeight = 0, winWidth = 0, winHeight = 0;
    glfwGetFramebufferSize(m_window, &fbWidth, &fbHeight);
    glfwGetWindowSize(m_window, &winWidth, &winHeight);
    m_scaleX = winWidth > 0 ? double(fbWidth) / winWidth : 1.0;
    m_scaleY = winHeight > 0 ? double(fbHeight) / winHeight : 1.0;

    m_info.kind = "window";
    m_info.width = fbWidth;
    m_info.height = fbHeight;
    m_info.glVersion = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    m_info.glRenderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    double nominal = options.refreshHz;
    if (nominal <= 0 && mode && mode->refreshRate > 0 && mode->refreshRate < 1000)
      nominal = mode->refreshRate;
    if (nominal <= 0) nominal = 60;
    m_info.nominalRefreshHz = nominal;
    m_info.refreshHz = nominal;
    measureRefresh();
    describeInputTiming();
    m_events.clear();
  }

  ~WindowDisplay() override {
    if (m_window) glfwDestroyWindow(m_window);
  }

  std::int64_t nowNs() const override { return steadyNowNs(); }

  void beginFrame() override {
    if (glfwGetCurrentContext() != m_window) glfwMakeContextCurrent(m_window);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, m_info.width, m_info.height);
  }

  std::int64_t present(std::int64_t intendedNs) override {
    // The frame goes to the GPU now, while this thread waits for input below.
    glFlush();
    // Under hardware vsync the swap blocks until the next vertical blank, about a refresh
    // after the last flip. Input is awaited for the first half of that refresh only, and the
    // swap issued then: it lands on the blank it would have landed on without the wait, even
    // when the last flip was measured late by up to half a refresh (a busy machine), and
    // whatever the caller's intended time (a stimulus's times run on a grid from its onset at
    // the nominal rate, which may drift from the monitor's by a few milliseconds a trial). What
    // arrives in the second half waits for the next poll: responses are resolved to half a
    // refresh there, and to the moment they arrive where a timer paces the flips.
    awaitInputUntil(m_info.hardwareVsync ? m_lastFlipNs + periodNs() / 2 : intendedNs);
    glfwSwapBuffers(m_window);
    // The swap may only queue the flip; finishing makes the time below the flip's.
    glFinish();
    m_lastFlipNs = steadyNowNs();
    return m_lastFlipNs;
  }

  std::vector<InputEvent> pollEvents() override {
    glfwPollEvents();
    std::vector<InputEvent> events;
    events.swap(m_events);
    return events;
  }

  std::vector<std::uint8_t> readPixels() override {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    return readPixelsRgba8(m_info.width, m_info.height);
  }

 private:
  // Swaps a few blank frames: if they take about a refresh each, the swap blocks on the
  // vertical blank and their median interval is the refresh period; otherwise a timer paces.
  void measureRefresh() {
    constexpr int kSwaps = 12;
    std::vector<std::int64_t> times;
    for (int i = 0; i < kSwaps; ++i) {
      glClearColor(0.5f, 0.5f, 0.5f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      glfwSwapBuffers(m_window);
      glFinish();
      times.push_back(steadyNowNs());
      glfwPollEvents();
    }
    m_lastFlipNs = times.back();
    std::vector<double> intervals;
    for (std::size_t i = 3; i < times.size(); ++i)
      intervals.push_back(double(times[i] - times[i - 1]));
    std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
    const double median = intervals[intervals.size() / 2];
    const double nominalPeriod = 1e9 / m_info.nominalRefreshHz;
    if (median > 0.6 * nominalPeriod && median < 2.5 * nominalPeriod) {
      m_info.hardwareVsync = true;
      m_info.refreshHz = 1e9 / median;
      // A median near the nominal period is the nominal rate measured with jitter.
      if (std::abs(m_info.refreshHz - m_info.nominalRefreshHz) < 0.02 * m_info.nominalRefreshHz)
        m_info.refreshHz = m_info.nominalRefreshHz;
    }
  }

  // Waits until `untilNs` with GLFW's event loop, not asleep: each key, click or motion that
  // arrives meanwhile runs its callback (push) at once and is stamped then, instead of at the
  // next frame's pollEvents, up to a refresh later. The last moments are a spin that still
  // reads the queue, as waitUntilNs spins to be on time.
  void awaitInputUntil(std::int64_t untilNs) {
    constexpr std::int64_t kSpinNs = 1'000'000;
    for (std::int64_t left = untilNs - steadyNowNs(); left > kSpinNs;
         left = untilNs - steadyNowNs())
      glfwWaitEventsTimeout(double(left - kSpinNs) * 1e-9);
    while (steadyNowNs() < untilNs) {
      glfwPollEvents();
      std::this_thread::yield();
    }
  }

  // Stamps an event as it arrives, or a key or button event with the X server's time of it
  // where that is known (x11_input_times.hpp): the same moment to within a millisecond where
  // the event was read at once, earlier where it waited in the connection (a swap blocking
  // on the vertical blank).
  void push(InputEvent event, std::optional<X11InputTimes::Kind> kind = std::nullopt,
            unsigned detail = 0) {
    event.timeNs = steadyNowNs();
    if (kind) {
      if (auto t = m_inputTimes->time(*kind, detail, event.timeNs)) event.timeNs = *t;
      // A check of the server's clock that failed mid-session turns the X times off: the
      // next start or resume's display event says so.
      if (m_inputTimes->inUse() != (m_info.inputPrecisionNs > 0)) describeInputTiming();
    }
    m_events.push_back(event);
  }

  void describeInputTiming() {
    m_info.inputTiming = m_inputTimes->describe();
    m_info.inputPrecisionNs = m_inputTimes->inUse() ? m_inputTimes->precisionNs() : 0;
  }

  static WindowDisplay& self(GLFWwindow* window) {
    return *static_cast<WindowDisplay*>(glfwGetWindowUserPointer(window));
  }
  static void onKey(GLFWwindow* window, int key, int scancode, int action, int mods) {
    InputEvent e;
    e.type = action == GLFW_PRESS    ? InputType::KeyDown
             : action == GLFW_REPEAT ? InputType::KeyRepeat
                                     : InputType::KeyUp;
    e.key = key;
    e.mods = mods;
    // On X11 GLFW's scancode is the X keycode.
    self(window).push(e,
                      action == GLFW_RELEASE ? X11InputTimes::Kind::KeyUp
                                             : X11InputTimes::Kind::KeyDown,
                      unsigned(scancode));
  }
  static void onMouseButton(GLFWwindow* window, int button, int action, int mods) {
    WindowDisplay& d = self(window);
    // The press or release happened where the last motion event left the pointer. Asking GLFW
    // (XQueryPointer on X11) gives where the pointer is now, which is elsewhere when the events
    // are read late (a slow frame): a drag would end where the hand went next.
    if (!d.m_cursorKnown) {
      glfwGetCursorPos(window, &d.m_cursorX, &d.m_cursorY);
      d.m_cursorKnown = true;
    }
    const double x = d.m_cursorX, y = d.m_cursorY;
    InputEvent e;
    e.type = action == GLFW_PRESS ? InputType::MouseDown : InputType::MouseUp;
    e.button = button;
    e.mods = mods;
    e.x = x * d.m_scaleX;
    e.y = y * d.m_scaleY;
    d.push(e,
           action == GLFW_PRESS ? X11InputTimes::Kind::ButtonDown
                                : X11InputTimes::Kind::ButtonUp,
           X11InputTimes::xButton(button));
  }
  static void onCursor(GLFWwindow* window, double x, double y) {
    WindowDisplay& d = self(window);
    d.m_cursorX = x;
    d.m_cursorY = y;
    d.m_cursorKnown = true;
    d.push(InputEvent::mouseMove(x * d.m_scaleX, y * d.m_scaleY));
  }
  static void onScroll(GLFWwindow* window, double dx, double dy) {
    InputEvent e;
    e.type = InputType::Scroll;
    e.x = dx;
    e.y = dy;
    self(window).push(e);
  }
  static void onFocus(GLFWwindow* window, int focused) {
    InputEvent e;
    e.type = focused ? InputType::FocusGained : InputType::FocusLost;
    self(window).push(e);
  }
  static void onClose(GLFWwindow* window) {
    // Closing goes through the same confirmation as Escape; the window stays until then.
    glfwSetWindowShouldClose(window, GLFW_FALSE);
    InputEvent e;
    e.type = InputType::CloseRequested;
    self(window).push(e);
  }

  GlfwLibrary m_library;
  GLFWwindow* m_window = nullptr;
  double m_scaleX = 1;
  double m_scaleY = 1;
  // The pointer as the motion events so far place it, in window coordinates.
  double m_cursorX = 0;
  double m_cursorY = 0;
  bool m_cursorKnown = false;
  std::vector<InputEvent> m_events;
  std::int64_t m_lastFlipNs = 0;  // when the last swap completed
  std::unique_ptr<X11InputTimes> m_inputTimes;
};

}  // namespace

std::unique_ptr<Display> openWindowDisplay(const WindowDisplayOptions& options) {
  return std::make_unique<WindowDisplay>(options);
}

}  // namespace apparatus::experiments
