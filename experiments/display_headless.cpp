// The EGL headless display: Mesa's surfaceless platform, an OpenGL 3.3 core context, and a
// framebuffer object as the screen.
#include "experiments/display.hpp"

#include "core/error.hpp"
#include "experiments/display_clock.hpp"
#include "experiments/gl_framebuffer.hpp"
#include "experiments/presenter.hpp"

#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <fmt/format.h>

#include <algorithm>
#include <optional>

namespace apparatus::experiments {

namespace {

// Owns the EGL context. The EGLDisplay itself is left initialised: Mesa hands the same
// surfaceless display to every caller in the process (the renderer's contexts included), and
// terminating it would pull it from under them.
class EglContext {
 public:
  EglContext() {
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless"))
      throw core::Error("display.no-egl",
                        "EGL has no surfaceless platform (EGL_MESA_platform_surfaceless)", {},
                        "install Mesa's EGL: apt-get install libegl-mesa0 libgl1-mesa-dri");
    m_display =
        eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (m_display == EGL_NO_DISPLAY || !eglInitialize(m_display, &major, &minor))
      throw core::Error("display.no-egl",
                        fmt::format("cannot initialise the surfaceless EGL display (0x{:x})",
                                    unsigned(eglGetError())),
                        {}, "install Mesa's EGL: apt-get install libegl-mesa0 libgl1-mesa-dri");
    if (!eglBindAPI(EGL_OPENGL_API))
      throw core::Error("display.no-egl", "EGL cannot bind the desktop OpenGL API");
    const EGLint configAttributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                       EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    eglChooseConfig(m_display, configAttributes, &config, 1, &count);
    const EGLint contextAttributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                        3,
                                        EGL_CONTEXT_MINOR_VERSION,
                                        3,
                                        EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                        EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                        EGL_NONE};
    m_context = eglCreateContext(m_display, count > 0 ? config : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT,
                                 contextAttributes);
    if (m_context == EGL_NO_CONTEXT)
      throw core::Error("display.no-egl",
                        fmt::format("cannot create an OpenGL 3.3 core context (0x{:x})",
                                    unsigned(eglGetError())));
    makeCurrent();
  }
  ~EglContext() {
    eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(m_display, m_context);
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void makeCurrent() const {
    if (eglGetCurrentContext() == m_context) return;
    if (!eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, m_context))
      throw core::InternalError(
          fmt::format("eglMakeCurrent failed (0x{:x})", unsigned(eglGetError())));
  }

 private:
  EGLDisplay m_display = EGL_NO_DISPLAY;
  EGLContext m_context = EGL_NO_CONTEXT;
};

class HeadlessDisplay final : public Display {
 public:
  explicit HeadlessDisplay(const HeadlessDisplayOptions& options) : m_input(options.input) {
    if (options.width < 1 || options.height < 1 || options.width > 16384 || options.height > 16384)
      throw core::Error("display.size",
                        fmt::format("a headless display of {}x{} pixels is out of range",
                                    options.width, options.height));
    m_framebuffer.emplace(options.width, options.height);
    m_info.kind = "headless";
    m_info.width = options.width;
    m_info.height = options.height;
    m_info.nominalRefreshHz = options.refreshHz > 0 ? options.refreshHz : 60;
    m_info.refreshHz = m_info.nominalRefreshHz;
    m_info.hardwareVsync = false;
    m_info.virtualClock = options.virtualClock;
    m_info.inputTiming = "input from a script, stamped when read";
    m_info.glVersion = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    m_info.glRenderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    m_virtualNow = steadyNowNs();
    m_lastFlip = m_virtualNow;
  }

  ~HeadlessDisplay() override {
    m_context.makeCurrent();
    m_framebuffer.reset();
  }

  std::int64_t nowNs() const override { return m_info.virtualClock ? m_virtualNow : steadyNowNs(); }

  void beginFrame() override {
    m_context.makeCurrent();
    m_framebuffer->bind();
  }

  std::int64_t present(std::int64_t intendedNs) override {
    glFinish();
    ++m_frames;
    if (m_info.virtualClock) {
      // The flip lands on the first refresh boundary at or after the intended time.
      const std::int64_t period = periodNs();
      std::int64_t refreshes =
          std::max<std::int64_t>(1, (intendedNs - m_lastFlip + period - 1) / period);
      m_lastFlip += refreshes * period;
      m_virtualNow = m_lastFlip;
      return m_lastFlip;
    }
    waitUntilNs(intendedNs);
    m_lastFlip = steadyNowNs();
    return m_lastFlip;
  }

  std::vector<InputEvent> pollEvents() override {
    if (!m_input) return {};
    std::vector<InputEvent> events = m_input(nowNs(), m_frames);
    for (auto& e : events)
      if (e.timeNs == 0) e.timeNs = nowNs();
    return events;
  }

  std::vector<std::uint8_t> readPixels() override {
    m_context.makeCurrent();
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m_framebuffer->id());
    return readPixelsRgba8(m_info.width, m_info.height);
  }

 private:
  EglContext m_context;
  std::optional<GlFramebuffer> m_framebuffer;
  InputSource m_input;
  std::int64_t m_virtualNow = 0;
  std::int64_t m_lastFlip = 0;
  std::int64_t m_frames = 0;
};

}  // namespace

std::unique_ptr<Display> openHeadlessDisplay(const HeadlessDisplayOptions& options) {
  return std::make_unique<HeadlessDisplay>(options);
}

}  // namespace apparatus::experiments
