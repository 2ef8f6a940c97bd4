#include "experiments/window_presenter.hpp"

#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/paths.hpp"
#include "core/png_io.hpp"
#include "experiments/display_frames.hpp"
#include "experiments/frame_timing.hpp"
#include "experiments/gl_stimulus_pass.hpp"
#include "experiments/screens_escape.hpp"
#include "experiments/screens_layout.hpp"
#include "experiments/screens_rating.hpp"
#include "experiments/screens_text.hpp"
#include "experiments/screens_two_afc.hpp"
#include "experiments/screens_ui.hpp"
#include "experiments/screens_widgets.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>

namespace apparatus::experiments {

namespace {

std::filesystem::path fromEnvironment(const std::filesystem::path& given, const char* variable) {
  if (!given.empty()) return given;
  const char* value = std::getenv(variable);
  return value && *value ? std::filesystem::path(value) : std::filesystem::path();
}

std::int64_t msToNs(double ms) {
  return std::int64_t(std::llround(ms * 1e6));
}

// A stimulus drawn this frame.
struct Slot {
  const GlTexture* texture = nullptr;
  PixelRect rect;
};

// What one frame's builder reports back.
struct FrameBuild {
  std::vector<Slot> slots;
  ScreenLayout layout;
  bool done = false;
};

using BuildFrame =
    std::function<void(const std::vector<InputEvent>& events, bool inputBlocked, FrameBuild& out)>;

struct FrameOutcome {
  std::int64_t flipNs = 0;
  bool aborted = false;
  bool done = false;
};

class WindowPresenter final : public Presenter {
 public:
  explicit WindowPresenter(const WindowPresenterOptions& options) : m_options(options) {
    m_layoutFile = fromEnvironment(options.layoutFile, "APPARATUS_UI_LAYOUT");
    m_screenshotDir = fromEnvironment(options.screenshotDir, "APPARATUS_SCREENSHOT_DIR");
    if (!m_screenshotDir.empty()) core::createDirectories(m_screenshotDir);
    m_display = options.surface == PresenterSurface::Window ? openWindowDisplay(options.window)
                                                            : openHeadlessDisplay(options.headless);
    m_display->beginFrame();
    m_pass = std::make_unique<StimulusPass>(options.profile);
    m_pool = std::make_unique<TexturePool>();
    const std::filesystem::path font =
        options.fontFile.empty() ? core::defaultFontFile() : options.fontFile;
    m_ui = std::make_unique<Ui>(m_display->width(), m_display->height(), font,
                                makePalette(m_pass->backgroundCode()));
    m_lastFlipNs = m_display->nowNs();
  }

  ~WindowPresenter() override {
    // The screens' GL objects go before the context that owns them.
    m_display->beginFrame();
    m_ui.reset();
    m_pass.reset();
    m_pool.reset();
    m_display.reset();
  }

  std::string describe() const override {
    const DisplayInfo& info = m_display->info();
    std::string pacing;
    if (info.kind == "headless")
      pacing = fmt::format("{:.3f} Hz {}; {}", info.refreshHz,
                           info.virtualClock ? "on a virtual clock" : "paced by a timer",
                           info.inputTiming);
    else if (info.hardwareVsync)
      pacing = fmt::format(
          "{:.3f} Hz measured, flips on the vertical blank (nominal {:.3f} Hz); {}; arrival "
          "times are taken at once in the first half of each refresh, within half a refresh "
          "otherwise",
          info.refreshHz, info.nominalRefreshHz, info.inputTiming);
    else
      pacing = fmt::format(
          "{:.3f} Hz, flips paced by a timer (the swaps do not block on a vertical blank); {}",
          info.refreshHz, info.inputTiming);
    return fmt::format("{} {}x{}{}; {}; OpenGL {} on {}", info.kind, info.width, info.height,
                       info.monitor.empty() ? "" : " on " + info.monitor, pacing, info.glVersion,
                       info.glRenderer);
  }

  void begin(const SessionView& session) override {
    m_continueKey = key::kSpace;
    if (!session.nextKey.empty()) {
      auto code = keyFromName(session.nextKey);
      if (!code || *code == key::kEscape)
        throw core::Error("display.next-key",
                          fmt::format("'{}' cannot be the key that leaves instructions and breaks",
                                      session.nextKey),
                          {}, "use space, enter, a letter or a digit");
      m_continueKey = *code;
    }
    blankFrames(1);
  }

  ScreenResult showInstructions(const TextView& text) override {
    return runTextScreen(text, "instructions", "instructions");
  }

  ScreenResult showBreak(const BreakView& view) override {
    ScreenResult result;
    BreakScreen screen(view, m_display->nowNs(), m_continueKey);
    const std::string capture = fmt::format("break-{:03d}", view.done);
    while (true) {
      FrameOutcome outcome = frame(
          [&](const std::vector<InputEvent>& events, bool blocked, FrameBuild& out) {
            out.done = screen.frame(*m_ui, events, m_display->nowNs(), blocked);
            out.layout = screen.layout();
          },
          result.events, nextIntended(), capture);
      if (outcome.aborted) {
        result.aborted = true;
        break;
      }
      if (outcome.done) break;
    }
    blankFrames(1);
    return result;
  }

  void showEnd(const TextView& text) override { runTextScreen(text, "end", "end"); }

  void end() override { blankFrames(1); }

  TrialResult present(const TrialView& trial) override {
    TrialResult result;
    std::vector<std::future<PreparedStimulus>> pending = startPreparation(trial);
    std::vector<StimulusTextures> textures;
    try {
      if (trial.kind == TrialKind::Rating)
        presentRating(trial, pending, textures, result);
      else
        presentTwoAfc(trial, pending, textures, result);
    } catch (...) {
      for (auto& f : pending)
        if (f.valid()) f.wait();
      throw;
    }
    for (auto& f : pending)
      if (f.valid()) f.wait();
    if (!result.aborted) blankFor(trial.timing.itiMs, result.events);
    for (StimulusTextures& t : textures) m_pool->recycle(std::move(t));
    return result;
  }

 private:
  std::int64_t nextIntended() const { return m_lastFlipNs + m_display->periodNs(); }

  // One refresh: input, screen, Escape dialog, stimuli, ImGui, flip.
  FrameOutcome frame(const BuildFrame& build, std::vector<PresenterEvent>& log,
                     std::int64_t intendedNs, const std::string& captureName) {
    std::vector<InputEvent> events = m_display->pollEvents();
    // Escape opens the dialog at any moment; once it is open, an Escape stamped before the
    // dialog's first flip was made before the observer saw it, and does not close it.
    m_ui->beginFrame(events, m_display->nowNs(), m_acceptFromNs, !m_escape.isOpen());
    const std::vector<InputEvent>& applied = m_ui->frameEvents();
    for (const InputEvent& e : applied) {
      if (e.type == InputType::FocusLost) log.push_back(event("focus-lost", e.timeNs));
      if (e.type == InputType::FocusGained) log.push_back(event("focus-gained", e.timeNs));
    }
    FrameBuild out;
    const bool blocked = m_escape.isOpen();
    build(m_escape.passThrough(applied), blocked, out);
    const std::string screenName = out.layout.screen;
    FrameOutcome outcome;
    switch (m_escape.frame(*m_ui, applied)) {
      case EscapeDialog::Result::Cancelled:
        log.push_back(event("escape-cancelled", m_display->nowNs(), screenName));
        break;
      case EscapeDialog::Result::Confirmed:
        log.push_back(event("escape-confirmed", m_display->nowNs(), screenName));
        outcome.aborted = true;
        break;
      default:
        break;
    }
    outcome.done = out.done && !outcome.aborted;
    m_escape.addToLayout(out.layout);
    for (const InputEvent& e : m_ui->refusedEvents())
      log.push_back(event(
          "early-input", e.timeNs,
          fmt::format("{} before the {} screen accepted input", pressName(e), out.layout.screen)));
    // Input counts from the first flip of a screen that accepts it (or accepts it again after a
    // stretch that did not, as after a fixation, a 2AFC's first interval, a break's wait or the
    // Escape dialog): a press stamped before that flip came before the observer saw what it
    // acts on. This frame, drawn before its flip, takes none; nor does its layout say it
    // accepts input, so scripted observers wait for the flip (docs/display.md).
    const bool accepting = out.layout.acceptsInput;
    const bool opens =
        accepting && (m_acceptFromNs == Ui::kAcceptNone || out.layout.screen != m_acceptingScreen ||
                      out.layout.trial != m_acceptingTrial);
    if (opens) out.layout.acceptsInput = false;
    writeLayout(out.layout);

    m_display->beginFrame();
    m_pass->clear();
    for (const Slot& slot : out.slots)
      if (slot.texture)
        m_pass->draw(*slot.texture, slot.rect, m_display->width(), m_display->height());
    m_ui->render();
    if (!m_screenshotDir.empty() && !captureName.empty() && (outcome.done || outcome.aborted))
      saveScreenshot(captureName);
    outcome.flipNs = m_display->present(intendedNs);
    m_lastFlipNs = outcome.flipNs;
    if (!accepting) {
      refuseInput();
    } else if (opens) {
      m_acceptFromNs = outcome.flipNs;
      m_acceptingScreen = out.layout.screen;
      m_acceptingTrial = out.layout.trial;
    }
    return outcome;
  }

  // Until a screen that accepts input is shown, nothing acts (see frame).
  void refuseInput() {
    m_acceptFromNs = Ui::kAcceptNone;
    m_acceptingScreen.clear();
    m_acceptingTrial = -1;
  }

  static std::string pressName(const InputEvent& e) {
    if (e.type == InputType::MouseDown)
      return e.button == 0 ? "mouse click" : fmt::format("mouse button {}", e.button + 1);
    return keyName(e.key);
  }

  PresenterEvent event(const std::string& kind, std::int64_t steadyNs,
                       const std::string& detail = {}) const {
    // The wall clock at the moment of the event, from the steady offset to now.
    const std::int64_t utc = utcNowNs() - (m_display->nowNs() - steadyNs);
    return {kind, steadyNs, utc, detail};
  }

  // Background only, no screen; input is kept for the next screen's frames.
  void blankFrames(int count) {
    refuseInput();
    for (int i = 0; i < count; ++i) {
      m_ui->queue(m_display->pollEvents());
      m_display->beginFrame();
      m_pass->clear();
      m_lastFlipNs = m_display->present(nextIntended());
    }
  }

  // Shows the background for `ms` (at least one frame), Escape dialog included.
  bool blankFor(double ms, std::vector<PresenterEvent>& log) {
    const std::int64_t until = m_lastFlipNs + msToNs(ms);
    do {
      FrameOutcome outcome = frame(
          [](const std::vector<InputEvent>&, bool, FrameBuild& out) {
            out.layout.screen = "blank";
            out.layout.acceptsInput = false;
          },
          log, nextIntended(), "");
      if (outcome.aborted) return false;
    } while (m_lastFlipNs + m_display->periodNs() / 2 < until);
    return true;
  }

  ScreenResult runTextScreen(const TextView& text, const std::string& name,
                             const std::string& capture) {
    ScreenResult result;
    TextScreen screen(text, name, m_continueKey);
    while (true) {
      FrameOutcome outcome = frame(
          [&](const std::vector<InputEvent>& events, bool blocked, FrameBuild& out) {
            out.done = screen.frame(*m_ui, events, blocked);
            out.layout = screen.layout();
          },
          result.events, nextIntended(), capture);
      if (outcome.aborted) {
        result.aborted = true;
        break;
      }
      if (outcome.done) break;
    }
    blankFrames(1);
    return result;
  }

  // Starts converting the trial's frames on worker threads; the fixation (or the background)
  // stays up meanwhile.
  std::vector<std::future<PreparedStimulus>> startPreparation(const TrialView& trial) {
    const std::size_t expected = trial.kind == TrialKind::Rating ? 1 : 2;
    if (trial.stimuli.size() != expected)
      throw core::InternalError(fmt::format(
          "trial {} has {} stimuli, the {} screen shows {}", trial.index, trial.stimuli.size(),
          trial.kind == TrialKind::Rating ? "rating" : "2AFC", expected));
    for (const auto& stimulus : trial.stimuli)
      if (!stimulus || stimulus->frames.empty())
        throw core::InternalError(
            fmt::format("trial {} has a stimulus without frames", trial.index));
    std::vector<std::future<PreparedStimulus>> pending;
    for (const auto& stimulus : trial.stimuli) pending.push_back(prepareStimulusAsync(stimulus));
    return pending;
  }

  // Waits for the conversions, drawing `waiting` every refresh, then uploads the textures here,
  // on the GL thread. A wait that outlasts the fixation delays the onset and is logged
  // (`afterFixation`); without a fixation the onset simply comes when the frames are ready.
  // Returns false when Escape was confirmed meanwhile.
  bool awaitTextures(std::vector<std::future<PreparedStimulus>>& pending, const BuildFrame& waiting,
                     bool afterFixation, std::vector<StimulusTextures>& textures,
                     TrialResult& result) {
    const std::int64_t start = m_lastFlipNs;
    int frames = 0;
    for (auto& future : pending) {
      while (future.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
        FrameOutcome outcome = frame(waiting, result.events, nextIntended(), "");
        ++frames;
        if (outcome.aborted) {
          result.aborted = true;
          return false;
        }
      }
    }
    for (auto& future : pending) textures.push_back(m_pool->upload(future.get()));
    if (frames > 0 && afterFixation)
      result.events.push_back(
          event("preload-late", m_display->nowNs(),
                fmt::format("the onset waited {:.0f} ms for the frames to be converted",
                            double(m_lastFlipNs - start) / 1e6)));
    return true;
  }

  // The wanted size on screen of a stimulus of `width` x `height` pixels.
  ImVec2 stimulusSize(int width, int height, double degrees) const {
    const float w = float(width), h = float(height);
    if (degrees <= 0 || w <= 0 || h <= 0) return ImVec2(w, h);
    const double longSide = m_options.profile.degreesToPixels(degrees, m_options.viewingDistanceCm);
    const float scale = float(longSide / std::max(w, h));
    return ImVec2(std::round(w * scale), std::round(h * scale));
  }
  ImVec2 stimulusSize(const LoadedStimulus& s, double degrees) const {
    return stimulusSize(s.frames.front().width(), s.frames.front().height(), degrees);
  }

  void noteScaled(float scale, const TrialView& trial, TrialResult& result) {
    if (scale >= 0.999f) return;
    result.events.push_back(event(
        "stimulus-scaled", m_display->nowNs(),
        fmt::format("the screen is too small for {} deg: stimulus shown at {:.0f} % of its size",
                    trial.stimulusDeg, 100.0 * scale)));
  }

  const GlTexture* frameTexture(const StimulusTextures& t, std::int64_t refresh) const {
    if (t.frames.empty()) return nullptr;
    const int index =
        animationFrame(refresh, t.fps, m_display->info().refreshHz, t.frameCount(), t.loop);
    return &t.frames[std::size_t(index)];
  }

  int frameIndex(const StimulusTextures& t, std::int64_t refresh) const {
    return animationFrame(refresh, t.fps, m_display->info().refreshHz, t.frameCount(), t.loop);
  }

  std::string captureName(const TrialView& trial, const char* kind) const {
    return fmt::format("{:03d}-{}", trial.index, kind);
  }

  void setOnset(TrialResult& result, std::int64_t flipNs) {
    result.onsetNs = flipNs;
    result.onsetUtcNs = utcNowNs() - (m_display->nowNs() - flipNs);
  }

  void presentRating(const TrialView& trial, std::vector<std::future<PreparedStimulus>>& pending,
                     std::vector<StimulusTextures>& textures, TrialResult& result) {
    RatingScreen screen(*m_ui, trial, stimulusSize(*trial.stimuli[0], trial.stimulusDeg));
    noteScaled(screen.stimulusScale(), trial, result);
    const bool fixation = trial.timing.fixationMs > 0;
    const BuildFrame before = [&](const std::vector<InputEvent>& events, bool blocked,
                                  FrameBuild& out) {
      std::int64_t ignored = 0;
      screen.frame(*m_ui, events, m_display->nowNs(), false, blocked, ignored);
      if (fixation) {
        const PixelRect r = screen.stimulusRect();
        beginScreenWindow("##fixation");
        drawFixationCross(ImVec2(r.x + r.width / 2, r.y + r.height / 2),
                          std::round(1.2f * m_ui->bodyPx()), m_ui->palette().text);
        ImGui::End();
      }
      out.layout = screen.layout();
    };

    // Fixation, while the frames are converted.
    if (fixation) {
      const std::int64_t until = m_lastFlipNs + msToNs(trial.timing.fixationMs);
      while (m_lastFlipNs + m_display->periodNs() / 2 < until) {
        if (frame(before, result.events, nextIntended(), "").aborted) {
          result.aborted = true;
          return;
        }
      }
    }
    if (!awaitTextures(pending, before, fixation, textures, result)) return;
    const StimulusTextures& stimulus = textures.at(0);

    FlipLog log(m_display->info().refreshHz);
    const std::int64_t stimulusNs = msToNs(trial.timing.stimulusMs);
    const std::int64_t timeoutNs = msToNs(trial.timing.responseTimeoutMs);
    while (true) {
      const std::int64_t intended = log.nextIntendedNs(nextIntended());
      const bool visible = log.empty() || stimulusNs <= 0 || intended - log.onsetNs() < stimulusNs;
      const std::int64_t refresh = log.nextRefresh();
      std::int64_t responseNs = 0;
      FrameOutcome outcome = frame(
          [&](const std::vector<InputEvent>& events, bool blocked, FrameBuild& out) {
            out.done = screen.frame(*m_ui, events, m_display->nowNs(), true, blocked, responseNs);
            out.layout = screen.layout();
            if (visible)
              out.slots.push_back({frameTexture(stimulus, refresh), screen.stimulusRect()});
          },
          result.events, intended, captureName(trial, "rating"));
      if (visible) log.record(intended, outcome.flipNs, frameIndex(stimulus, refresh), 0);
      if (result.onsetNs == 0) setOnset(result, outcome.flipNs);
      if (outcome.aborted) {
        result.aborted = true;
        break;
      }
      if (outcome.done) {
        result.responseNs = responseNs;
        result.rtMs = double(responseNs - result.onsetNs) / 1e6;
        result.ratings = screen.scales().ratings();
        break;
      }
      if (timeoutNs > 0 && outcome.flipNs - result.onsetNs >= timeoutNs) {
        result.timedOut = true;
        result.events.push_back(event("timeout", outcome.flipNs));
        break;
      }
    }
    result.flipSummary = log.summary();
    result.flips = log.records();
  }

  void presentTwoAfc(const TrialView& trial, std::vector<std::future<PreparedStimulus>>& pending,
                     std::vector<StimulusTextures>& textures, TrialResult& result) {
    ImVec2 size = stimulusSize(*trial.stimuli[0], trial.stimulusDeg);
    const ImVec2 size1 = stimulusSize(*trial.stimuli[1], trial.stimulusDeg);
    size = ImVec2(std::max(size.x, size1.x), std::max(size.y, size1.y));
    TwoAfcScreen screen(*m_ui, trial, size);
    noteScaled(screen.stimulusScale(), trial, result);
    const bool sideBySide = trial.layout == TwoAfcLayout::SideBySide;

    TwoAfcScreen::Choice choice;
    std::int64_t acceptStartNs = 0;
    const std::int64_t timeoutNs = msToNs(trial.timing.responseTimeoutMs);
    // Shows one phase; returns false when the trial ends in it (abort, choice or timeout).
    // A phase with a duration lasts from its first flip until the flip that would come at or
    // after first flip + duration, which is the next phase's first flip.
    auto runPhase = [&](TwoAfcPhase phase, int position, bool accept, std::int64_t durationNs,
                        FlipLog* log) -> bool {
      std::int64_t phaseOnset = -1;
      while (true) {
        const std::int64_t intended = log ? log->nextIntendedNs(nextIntended()) : nextIntended();
        if (durationNs > 0 && phaseOnset >= 0 && intended - phaseOnset >= durationNs) return true;
        const std::int64_t refresh = log ? log->nextRefresh() : 0;
        FrameOutcome outcome = frame(
            [&](const std::vector<InputEvent>& events, bool blocked, FrameBuild& out) {
              // A response counts from the first flip of the phases that accept one (frame():
              // a key stamped before it is logged as early input and not taken).
              const TwoAfcScreen::Choice c =
                  screen.frame(*m_ui, events, phase, position, accept, blocked);
              if (c.position >= 0) {
                choice = c;
                out.done = true;
              }
              out.layout = screen.layout();
              if (phase == TwoAfcPhase::Stimulus) {
                for (int i = 0; i < 2; ++i)
                  if (sideBySide || i == position)
                    out.slots.push_back(
                        {frameTexture(textures[std::size_t(i)], refresh), screen.stimulusRect(i)});
              }
            },
            result.events, intended, captureName(trial, "2afc"));
        if (phaseOnset < 0) phaseOnset = outcome.flipNs;
        if (log)
          log->record(intended, outcome.flipNs,
                      frameIndex(textures[std::size_t(position)], refresh), position);
        if (phase == TwoAfcPhase::Stimulus && result.onsetNs == 0) setOnset(result, outcome.flipNs);
        if (accept && acceptStartNs == 0) acceptStartNs = outcome.flipNs;
        if (outcome.aborted) {
          result.aborted = true;
          return false;
        }
        if (outcome.done) return false;
        if (accept && timeoutNs > 0 && outcome.flipNs - acceptStartNs >= timeoutNs) {
          result.timedOut = true;
          result.events.push_back(event("timeout", outcome.flipNs));
          return false;
        }
        if (durationNs <= 0 && !accept) return true;
      }
    };

    bool going = true;
    // Fixation, while the frames are converted; the fixation stays up if they are late.
    const TwoAfcPhase before =
        trial.timing.fixationMs > 0 ? TwoAfcPhase::Fixation : TwoAfcPhase::Blank;
    if (trial.timing.fixationMs > 0)
      going = runPhase(TwoAfcPhase::Fixation, -1, false, msToNs(trial.timing.fixationMs), nullptr);
    if (going)
      going = awaitTextures(
          pending,
          [&](const std::vector<InputEvent>& events, bool blocked, FrameBuild& out) {
            screen.frame(*m_ui, events, before, -1, false, blocked);
            out.layout = screen.layout();
          },
          trial.timing.fixationMs > 0, textures, result);
    if (going && sideBySide) {
      FlipLog log(m_display->info().refreshHz);
      going = runPhase(TwoAfcPhase::Stimulus, 0, true, msToNs(trial.timing.stimulusMs), &log);
      accumulate(result.flipSummary, log.summary());
      result.flips.insert(result.flips.end(), log.records().begin(), log.records().end());
      if (going) going = runPhase(TwoAfcPhase::Response, -1, true, 0, nullptr);
    } else if (going) {
      const double shownMs = trial.timing.stimulusMs > 0 ? trial.timing.stimulusMs
                                                         : m_options.defaultSequentialStimulusMs;
      for (int position = 0; position < 2 && going; ++position) {
        if (position == 1 && trial.timing.isiMs > 0)
          going = runPhase(TwoAfcPhase::Isi, -1, false, msToNs(trial.timing.isiMs), nullptr);
        if (!going) break;
        FlipLog log(m_display->info().refreshHz);
        going = runPhase(TwoAfcPhase::Stimulus, position, position == 1, msToNs(shownMs), &log);
        accumulate(result.flipSummary, log.summary());
        result.flips.insert(result.flips.end(), log.records().begin(), log.records().end());
      }
      if (going) going = runPhase(TwoAfcPhase::Response, -1, true, 0, nullptr);
    }
    if (result.aborted || result.timedOut) return;
    if (choice.position < 0) return;
    result.choice =
        Choice{choice.position, trial.responseKeys[std::size_t(choice.position)], choice.timeNs};
    result.responseNs = choice.timeNs;
    result.rtMs = double(choice.timeNs - result.onsetNs) / 1e6;
    if (trial.feedback && trial.targetPosition >= 0) {
      screen.setFeedback(choice.position == trial.targetPosition);
      const double ms =
          trial.timing.feedbackMs > 0 ? trial.timing.feedbackMs : m_options.defaultFeedbackMs;
      if (!runPhase(TwoAfcPhase::Feedback, -1, false, msToNs(ms), nullptr) && result.aborted)
        return;
    }
  }

  void writeLayout(const ScreenLayout& layout) {
    if (m_layoutFile.empty()) return;
    std::string text = toJson(layout).dump();
    if (text == m_lastLayout) return;
    // Replaced by a rename so a reader never sees half a file; no fsync: this is a test hook
    // and must not stall the frame.
    const std::filesystem::path temp = m_layoutFile.string() + ".tmp";
    {
      std::ofstream out(temp, std::ios::binary | std::ios::trunc);
      out << text << '\n';
      if (!out) core::failWrite(temp, errno);
    }
    std::filesystem::rename(temp, m_layoutFile);
    m_lastLayout = std::move(text);
  }

  void saveScreenshot(const std::string& name) {
    const std::vector<std::uint8_t> pixels = m_display->readPixels();
    const int w = m_display->width(), h = m_display->height();
    core::Image image(w, h, {"R", "G", "B"});
    for (int c = 0; c < 3; ++c) {
      auto plane = image.channel(c);
      for (std::size_t i = 0; i < plane.size(); ++i)
        plane[i] = float(pixels[4 * i + std::size_t(c)]) / 255.0f;
    }
    core::PngWriteOptions options;
    options.encodeSrgb = false;  // the pixels are display code values already
    options.includeAlpha = false;
    core::writePng(m_screenshotDir / (name + ".png"), image, options);
  }

  WindowPresenterOptions m_options;
  std::filesystem::path m_layoutFile;
  std::filesystem::path m_screenshotDir;
  std::unique_ptr<Display> m_display;
  std::unique_ptr<StimulusPass> m_pass;
  std::unique_ptr<TexturePool> m_pool;
  std::unique_ptr<Ui> m_ui;
  EscapeDialog m_escape;
  int m_continueKey = key::kSpace;
  std::int64_t m_lastFlipNs = 0;
  std::string m_lastLayout;
  // The first flip of the screen accepting input now, and which screen that is (frame()).
  std::int64_t m_acceptFromNs = Ui::kAcceptNone;
  std::string m_acceptingScreen;
  int m_acceptingTrial = -1;
};

}  // namespace

std::unique_ptr<Presenter> makeWindowPresenter(const WindowPresenterOptions& options) {
  return std::make_unique<WindowPresenter>(options);
}

std::unique_ptr<Presenter> makeWindowPresenter(const DisplayProfile& profile, bool windowed,
                                               int monitor, double viewingDistanceCm,
                                               int windowWidth, int windowHeight) {
  WindowPresenterOptions options;
  options.profile = profile;
  options.viewingDistanceCm = viewingDistanceCm;
  options.surface = PresenterSurface::Window;
  options.window.fullscreen = !windowed;
  options.window.monitor = monitor;
  if (windowWidth > 0) options.window.width = windowWidth;
  if (windowHeight > 0) options.window.height = windowHeight;
  options.window.refreshHz = profile.refreshHz;
  return makeWindowPresenter(options);
}

}  // namespace apparatus::experiments
