// The display side on Mesa's EGL headless surface: the profile applied in the shader, the
// rating screen against a reference image, and whole trials driven by a scripted observer
// through the same presenter code a window runs.
//
// The headless display runs on a virtual clock (one refresh per flip), so every timestamp
// below is exact and the frames rendered are the same on every run.
#include "experiments/display.hpp"
#include "experiments/display_frames.hpp"
#include "experiments/display_profile.hpp"
#include "experiments/frame_timing.hpp"
#include "experiments/gl_stimulus_pass.hpp"
#include "experiments/window_presenter.hpp"

#include "core/color.hpp"
#include "core/image.hpp"
#include "core/png_io.hpp"
#include "experiments/display_robot.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <numbers>

using namespace apparatus;
using namespace apparatus::experiments;

namespace {

const std::string kData = std::string(APPARATUS_TEST_DATA) + "/display/";

// A shaded disc on a dark square whose highlight turns around the centre with the frame
// index: every frame of an animation differs, and still images have structure to compare.
std::shared_ptr<const LoadedStimulus> makeStimulus(const std::string& id, int size, int frames,
                                                   double fps, float tint = 1.0f) {
  auto stimulus = std::make_shared<LoadedStimulus>();
  stimulus->id = id;
  stimulus->fps = fps;
  for (int f = 0; f < frames; ++f) {
    core::Image image(size, size, {"R", "G", "B"});
    const double angle = 2 * std::numbers::pi * f / std::max(frames, 1);
    const double hx = 0.5 + 0.2 * std::cos(angle), hy = 0.5 + 0.2 * std::sin(angle);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const double u = (x + 0.5) / size, v = (y + 0.5) / size;
        const double r = std::hypot(u - 0.5, v - 0.5);
        double value = 0.05;
        if (r < 0.42)
          value = 0.15 + 0.6 * std::exp(-40 * ((u - hx) * (u - hx) + (v - hy) * (v - hy)));
        image.at(0, x, y) = float(value * tint);
        image.at(1, x, y) = float(value);
        image.at(2, x, y) = float(value * (2 - tint));
      }
    stimulus->frames.push_back(std::move(image));
  }
  return stimulus;
}

TrialView ratingTrial(int index, std::shared_ptr<const LoadedStimulus> stimulus) {
  TrialView t;
  t.index = index;
  t.total = 4;
  t.kind = TrialKind::Rating;
  t.stimulusIds = {stimulus->id};
  t.stimuli = {stimulus};
  t.scales = {{"glossy", "matte", "glossy", ""},
              {"hazy", "not hazy", "hazy", ""},
              {"coated", "not coated/varnished", "coated/varnished", ""}};
  return t;
}

TrialView twoAfcTrial(int index, TwoAfcLayout layout) {
  TrialView t;
  t.index = index;
  t.total = 4;
  t.kind = TrialKind::TwoAfc;
  t.layout = layout;
  auto a = makeStimulus("warped", 96, 1, 0, 1.2f), b = makeStimulus("original", 96, 1, 0, 0.8f);
  t.stimulusIds = {a->id, b->id};
  t.stimuli = {a, b};
  t.question = "In which image does the shape appear sharper?";
  t.responseKeys = {"f", "j"};
  return t;
}

WindowPresenterOptions headlessOptions(const test::TempDir& dir, test::DisplayRobot& robot,
                                       int width, int height) {
  WindowPresenterOptions options;
  options.surface = PresenterSurface::Headless;
  options.headless.width = width;
  options.headless.height = height;
  options.headless.refreshHz = 60;
  options.headless.virtualClock = true;
  options.headless.input = robot.source();
  options.layoutFile = dir / "layout.json";
  options.screenshotDir = dir / "shots";
  return options;
}

struct ImageDifference {
  double meanAbs = 0;      // in 8-bit code values
  std::size_t over48 = 0;  // pixel channels differing by more than 48 codes
};

// The stated tolerance of the reference comparison: mean absolute difference below 0.5 code
// values and at most 100 pixel channels (of 2.4 million) more than 48 codes apart. This leaves
// room for small differences in text anti-aliasing between Mesa builds; a slider marker moved
// elsewhere (about 1300 channels far off) or a shifted label is outside it.
bool withinTolerance(const ImageDifference& d) {
  return d.meanAbs < 0.5 && d.over48 <= 100;
}

ImageDifference compareImages(const core::Image& a, const core::Image& b) {
  REQUIRE(a.width() == b.width());
  REQUIRE(a.height() == b.height());
  double sum = 0;
  std::size_t over = 0, n = 0;
  for (const char* c : {"R", "G", "B"}) {
    auto pa = a.channel(c), pb = b.channel(c);
    for (std::size_t i = 0; i < pa.size(); ++i) {
      const double d = std::abs(double(pa[i]) - double(pb[i])) * 255.0;
      sum += d;
      over += d > 48 ? 1 : 0;
      ++n;
    }
  }
  return {sum / double(n), over};
}

}  // namespace

TEST_CASE("the fragment shader shows linear values through the profile's inverse response",
          "[display][headless]") {
  auto display = openHeadlessDisplay({256, 32, 60, true, {}});
  CHECK(display->info().kind == "headless");
  INFO("OpenGL " << display->info().glVersion << " / " << display->info().glRenderer);
  const double values[8] = {0.0, 0.01, 0.05, 0.18, 0.25, 0.5, 0.8, 1.0};
  for (const std::string file : {"gamma-profile.yaml", "lut-profile.yaml"}) {
    DisplayProfile profile = loadDisplayProfile(kData + file);
    display->beginFrame();
    StimulusPass pass(profile);
    pass.clear();
    for (int i = 0; i < 8; ++i) pass.fill(values[i], {float(32 * i), 0, 32, 32}, 256, 32);
    std::vector<std::uint8_t> pixels = display->readPixels();
    display->present(display->nowNs());
    for (int i = 0; i < 8; ++i)
      for (int c = 0; c < 3; ++c) {
        const int shown = pixels[(16 * 256 + 32 * i + 16) * 4 + std::size_t(c)];
        const double expected = profile.encode(c, values[i]) * 255;
        INFO(file << ": v = " << values[i] << ", channel " << c);
        CHECK(std::abs(shown - expected) <= 1.0);
      }
    // A gamma 2.2 red channel shows 18 % grey at code 117.5 rather than 46 (linear) or 255 * 0.18.
    if (file == "gamma-profile.yaml")
      CHECK(std::abs(int(pixels[(16 * 256 + 32 * 3 + 16) * 4]) - 117) <= 1);
  }
}

TEST_CASE("frames with alpha are composited over the background in linear light",
          "[display][headless]") {
  auto display = openHeadlessDisplay({64, 64, 60, true, {}});
  DisplayProfile profile = loadDisplayProfile(kData + "gamma-profile.yaml");
  display->beginFrame();
  StimulusPass pass(profile);
  std::vector<std::uint16_t> half(4 * 4 * 4);
  // White at alpha 0.5 (half bits: 1.0 = 0x3C00, 0.5 = 0x3800).
  for (std::size_t i = 0; i < half.size(); i += 4)
    half[i] = half[i + 1] = half[i + 2] = 0x3C00, half[i + 3] = 0x3800;
  GlTexture texture = GlTexture::rgbaHalf(4, 4, half);
  pass.clear();
  pass.draw(texture, {16, 16, 32, 32}, 64, 64);
  std::vector<std::uint8_t> pixels = display->readPixels();
  // Background 0.5 and white mix to 0.75 in linear light.
  CHECK(std::abs(pixels[(32 * 64 + 32) * 4] - profile.encode(0, 0.75) * 255) <= 1.0);
  CHECK(std::abs(pixels[(2 * 64 + 2) * 4] - profile.encode(0, 0.5) * 255) <= 1.0);
}

TEST_CASE("frames from 8-bit sRGB files reach the screen code for code", "[display][headless]") {
  // Every decoded 8-bit code is encoded back to itself for upload...
  for (int c = 0; c < 256; ++c) CHECK(int(encodeSrgb8(float(core::srgbToLinear(c / 255.0)))) == c);
  CHECK(encodeSrgb8(-0.5f) == 0);
  CHECK(encodeSrgb8(7.0f) == 255);
  // ...and, through an sRGB display profile, a gray ramp shows exactly the file's codes.
  auto display = openHeadlessDisplay({256, 4, 60, true, {}});
  display->beginFrame();
  StimulusPass pass(defaultDisplayProfile());
  core::Image ramp(256, 1, {"Y"});
  for (int x = 0; x < 256; ++x) ramp.at(0, x, 0) = float(core::srgbToLinear(x / 255.0));
  PreparedFrame frame = prepareFrame(ramp, "ramp");
  GlTexture texture = GlTexture::srgba8(256, 1, frame.rgba);
  pass.clear();
  pass.draw(texture, {0, 0, 256, 4}, 256, 4);
  std::vector<std::uint8_t> pixels = display->readPixels();
  int worst = 0;
  for (int x = 0; x < 256; ++x)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(int(pixels[std::size_t(4 * (256 + x) + c)]) - x));
  CHECK(worst == 0);
}

TEST_CASE("the rating screen matches its reference image", "[display][headless]") {
  // Reference: tests/data/display/rating-screen.png, made by this test with
  // APPARATUS_UPDATE_REFERENCES=1; tolerance: withinTolerance above.
  test::TempDir dir("display-reference");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("rating", 0)
      .click("scale:glossy", 0.25)
      .click("scale:hazy", 0.75)
      .key(key::kTab)
      .key(key::kRight, 0, 5)
      .key(key::kEnter);
  WindowPresenterOptions options = headlessOptions(dir, robot, 1024, 768);
  options.profile = loadDisplayProfile(kData + "gamma-profile.yaml");
  auto presenter = makeWindowPresenter(options);
  TrialResult result = presenter->present(ratingTrial(0, makeStimulus("blob-a", 256, 1, 0)));
  REQUIRE_FALSE(result.aborted);
  REQUIRE(result.ratings.size() == 3);
  CHECK(robot.finished());

  const std::string shot = dir / "shots/000-rating.png";
  const std::string reference = kData + "rating-screen.png";
  if (const char* update = std::getenv("APPARATUS_UPDATE_REFERENCES");
      update && std::string(update) == "1") {
    std::filesystem::copy_file(shot, reference, std::filesystem::copy_options::overwrite_existing);
    WARN("reference image rewritten: " << reference);
  }
  core::Image rendered = core::readPng(shot);
  core::Image expected = core::readPng(reference);
  ImageDifference d = compareImages(rendered, expected);
  INFO("mean |difference| = " << d.meanAbs << " codes, " << d.over48 << " channels over 48 codes");
  CHECK(withinTolerance(d));

  // The comparison notices a wrong screen: the same screen with another answer differs.
  test::TempDir other("display-reference-other");
  test::DisplayRobot robot2(other / "layout.json");
  robot2.waitFor("rating", 0)
      .click("scale:glossy", 0.75)
      .click("scale:hazy", 0.75)
      .key(key::kTab)
      .key(key::kRight, 0, 5)
      .key(key::kEnter);
  WindowPresenterOptions options2 = headlessOptions(other, robot2, 1024, 768);
  options2.profile = options.profile;
  makeWindowPresenter(options2)->present(ratingTrial(0, makeStimulus("blob-a", 256, 1, 0)));
  ImageDifference wrong = compareImages(core::readPng(other / "shots/000-rating.png"), expected);
  INFO("other answer: mean |difference| = " << wrong.meanAbs << " codes, " << wrong.over48
                                            << " channels over 48");
  CHECK_FALSE(withinTolerance(wrong));
}

TEST_CASE("a rating trial records what the observer did, when, and every flip",
          "[display][headless]") {
  test::TempDir dir("display-rating");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("rating", 2)
      .idle(10)
      .click("next")                      // disabled: nothing is touched yet
      .drag("scale:glossy", 0.1, 0.3)     // a drag ends where the pointer was released
      .key(key::kEnter)                   // not all touched: the focus goes to "hazy"
      .key(key::kLeft, modifier::kShift)  // hazy: 0.5 - 0.1
      .key(key::kTab)
      .click("scale:coated", 0.8)
      .idle(3)
      .click("next");
  WindowPresenterOptions options = headlessOptions(dir, robot, 800, 600);
  auto presenter = makeWindowPresenter(options);
  // 48 frames at 24 fps: the animation must run at 24 fps on the 60 Hz display.
  TrialView trial = ratingTrial(2, makeStimulus("blob-b", 128, 48, 24));
  trial.timing.fixationMs = 250;
  TrialResult result = presenter->present(trial);
  REQUIRE_FALSE(result.aborted);
  CHECK_FALSE(result.timedOut);
  CHECK(robot.finished());
  REQUIRE(result.ratings.size() == 3);
  CHECK(result.ratings[0].scale == "glossy");
  CHECK(result.ratings[0].value == Approx(0.3).margin(0.01));
  CHECK(result.ratings[0].changes == 1);
  CHECK(result.ratings[1].value == Approx(0.4).margin(1e-9));
  CHECK(result.ratings[2].value == Approx(0.8).margin(0.01));
  for (const auto& r : result.ratings) {
    CHECK(r.firstTouchNs > result.onsetNs);
    CHECK(r.lastChangeNs >= r.firstTouchNs);
    CHECK(r.lastChangeNs <= result.responseNs);
  }
  CHECK(result.rtMs == Approx((result.responseNs - result.onsetNs) / 1e6));
  CHECK(result.rtMs > 10 * 1000.0 / 60);

  // Every refresh from onset to the response showed the stimulus; nothing dropped. The
  // virtual clock's refresh period is 1e9 / 60 ns rounded to whole nanoseconds.
  const std::int64_t T = std::llround(1e9 / 60);
  REQUIRE(result.flips.size() >= 20);
  CHECK(result.flipSummary.flips == int(result.flips.size()));
  CHECK(result.flipSummary.droppedFrames == 0);
  CHECK(result.flipSummary.meanIntervalMs == Approx(double(T) / 1e6).epsilon(1e-9));
  CHECK(result.flips.front().measuredNs == result.onsetNs);
  for (std::size_t k = 0; k < result.flips.size(); ++k) {
    CHECK(result.flips[k].measuredNs - result.onsetNs == std::int64_t(k) * T);
    CHECK(result.flips[k].frame == animationFrame(std::int64_t(k), 24, 60, 48, true));
  }
}

TEST_CASE("2AFC side by side: the protocol's keys choose, feedback follows",
          "[display][headless]") {
  test::TempDir dir("display-2afc");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("2afc", 1).idle(5).key(key::kLeft).key('J');
  auto presenter = makeWindowPresenter(headlessOptions(dir, robot, 800, 600));
  TrialView trial = twoAfcTrial(1, TwoAfcLayout::SideBySide);
  trial.feedback = true;
  trial.targetPosition = 1;
  trial.timing.feedbackMs = 100;
  TrialResult result = presenter->present(trial);
  REQUIRE_FALSE(result.aborted);
  REQUIRE(result.choice.has_value());
  // "left" is not one of this trial's keys; "j" chooses position 1.
  CHECK(result.choice->position == 1);
  CHECK(result.choice->key == "j");
  CHECK(result.responseNs == result.choice->responseNs);
  CHECK(result.rtMs > 5 * 1000.0 / 60);
  CHECK(result.flipSummary.droppedFrames == 0);
  CHECK(robot.finished());
  // The feedback screen was shown after the choice.
  nlohmann::json layout = nlohmann::json::parse(core::readFile(dir / "layout.json"));
  CHECK(layout["screen"] == "blank");
}

TEST_CASE("2AFC: a key pressed before the stimuli are shown is logged, not taken",
          "[display][headless]") {
  test::TempDir dir("display-2afc-early");
  test::DisplayRobot robot(dir / "layout.json");
  WindowPresenterOptions options = headlessOptions(dir, robot, 800, 600);
  // "f" held from the start: it is read in every frame, stamped at the frame's poll, which in
  // the first frame of the stimuli comes before the flip that shows them.
  options.headless.input = [](std::int64_t, std::int64_t) {
    InputEvent e;
    e.type = InputType::KeyDown;
    e.key = 'F';
    return std::vector<InputEvent>{e};
  };
  auto presenter = makeWindowPresenter(options);
  TrialView trial = twoAfcTrial(2, TwoAfcLayout::SideBySide);
  trial.timing.fixationMs = 100;
  TrialResult result = presenter->present(trial);
  REQUIRE_FALSE(result.aborted);
  REQUIRE(result.choice.has_value());
  CHECK(result.choice->position == 0);
  // Taken at the first read after the onset flip, never before it.
  CHECK(result.responseNs >= result.onsetNs);
  CHECK(result.rtMs >= 0);
  CHECK(result.rtMs < 2 * 1000.0 / 60);
  int early = 0;
  for (const PresenterEvent& e : result.events)
    if (e.kind == "early-input") {
      ++early;
      CHECK(e.steadyNs < result.onsetNs);
      CHECK(e.detail == "f before the 2afc screen accepted input");
    }
  // One per frame of the fixation (100 ms: 6 frames) and the first frame of the stimuli.
  CHECK(early >= 7);
}

// The layout a presenter last wrote, or null before the first.
nlohmann::json readLayout(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return nullptr;
  return nlohmann::json::parse(core::readFile(file));
}

// Whether the presenter's last layout is a rating screen that accepts input.
bool ratingAcceptsInput(const std::filesystem::path& layout) {
  const nlohmann::json l = readLayout(layout);
  return !l.is_null() && l["screen"] == "rating" && l["accepts_input"] == true;
}

// Sets every scale of the hazy-gloss rating trial and goes on.
void rateAll(test::DisplayRobot& robot) {
  robot.waitFor("rating", 0)
      .click("scale:glossy", 0.5)
      .click("scale:hazy", 0.5)
      .click("scale:coated", 0.5)
      .click("next");
}

// The kinds of a trial's events, in order.
std::vector<std::string> eventKinds(const TrialResult& result) {
  std::vector<std::string> kinds;
  for (const auto& e : result.events) kinds.push_back(e.kind);
  return kinds;
}

TEST_CASE("a rating screen takes no press made before its scales were shown",
          "[display][headless]") {
  test::TempDir dir("display-rating-early");
  // Where the screen puts the "hazy" track, from a first run of the same trial.
  nlohmann::json hazy;
  {
    test::DisplayRobot robot(dir / "layout.json");
    robot.waitFor("rating", 1).key(key::kEscape).key('Y');
    WindowPresenterOptions options = headlessOptions(dir, robot, 800, 600);
    options.headless.input = [&, robotSource = robot.source()](std::int64_t now,
                                                               std::int64_t frames) {
      const nlohmann::json l = readLayout(dir / "layout.json");
      if (!l.is_null() && l["screen"] == "rating")
        for (const auto& b : l["boxes"])
          if (b["name"] == "scale:hazy") hazy = b;
      return robotSource(now, frames);
    };
    makeWindowPresenter(options)->present(ratingTrial(1, makeStimulus("blob", 64, 1, 0)));
    REQUIRE(hazy.is_object());
  }
  std::filesystem::remove(dir / "layout.json");
  const double hx = double(hazy["x"]) + 0.9 * double(hazy["w"]);
  const double hy = double(hazy["y"]) + 0.5 * double(hazy["h"]);

  // During the fixation the observer presses Right and holds it, released six frames after
  // the scales appear, and clicks where the "hazy" track will be at every read, the last of
  // them in the read of the frame that first draws the scales, before its flip. Then the robot
  // answers.
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("rating", 1)
      .click("scale:glossy", 0.3)
      .click("scale:hazy", 0.2)
      .click("scale:coated", 0.6)
      .click("next");
  int phase = 0, shown = 0;
  WindowPresenterOptions options = headlessOptions(dir, robot, 800, 600);
  options.headless.input = [&, robotSource = robot.source()](std::int64_t now,
                                                             std::int64_t frames) {
    const nlohmann::json l = readLayout(dir / "layout.json");
    const bool fixation = !l.is_null() && l["phase"] == "fixation";
    std::vector<InputEvent> out;
    if (phase == 0 && fixation) {
      out = {InputEvent::keyDown(key::kRight)};
      phase = 1;
    } else if (phase == 1) {
      InputEvent repeat = InputEvent::keyDown(key::kRight);
      repeat.type = InputType::KeyRepeat;
      out = {repeat};
      if (!l.is_null() && l["phase"] == "response" && ++shown == 6) {
        out.push_back(InputEvent::keyUp(key::kRight));
        phase = 2;
      }
    } else if (phase == 2) {
      return robotSource(now, frames);
    }
    if (fixation)
      for (const InputEvent& e : {InputEvent::mouseMove(hx, hy), InputEvent::mouseDown(hx, hy),
                                  InputEvent::mouseUp(hx, hy)})
        out.push_back(e);
    return out;
  };
  auto presenter = makeWindowPresenter(options);
  TrialView trial = ratingTrial(1, makeStimulus("blob", 64, 1, 0));
  trial.timing.fixationMs = 100;
  TrialResult result = presenter->present(trial);
  REQUIRE_FALSE(result.aborted);
  CHECK(robot.finished());
  REQUIRE(result.ratings.size() == 3);
  // Only the robot's clicks moved the sliders: the held key's repeats after the onset did not
  // step "glossy", and the clicks before the onset did not set "hazy".
  CHECK(result.ratings[0].value == Approx(0.3).margin(0.01));
  CHECK(result.ratings[0].changes == 1);
  CHECK(result.ratings[1].value == Approx(0.2).margin(0.01));
  CHECK(result.ratings[1].changes == 1);
  for (const auto& r : result.ratings) CHECK(r.firstTouchNs > result.onsetNs);
  std::vector<std::string> early;
  for (const PresenterEvent& e : result.events)
    if (e.kind == "early-input") {
      early.push_back(e.detail);
      CHECK(e.steadyNs < result.onsetNs);
    }
  // Right once (its repeats are not listed), and a click at each read from the second frame of
  // the fixation (100 ms: six frames; the first read finds no layout yet) to the first frame
  // of the scales.
  REQUIRE(early.size() == 7);
  CHECK(early[0] == "right before the rating screen accepted input");
  for (std::size_t k = 1; k < early.size(); ++k)
    CHECK(early[k] == "mouse click before the rating screen accepted input");
}

TEST_CASE("a key held from one trial into the next does not step the next trial's slider",
          "[display][headless]") {
  test::TempDir dir("display-rating-held");
  test::DisplayRobot first(dir / "layout.json"), second(dir / "layout.json");
  first.waitFor("rating", 0)
      .click("scale:glossy", 0.5)
      .click("scale:hazy", 0.5)
      .click("scale:coated", 0.5);
  second.waitFor("rating", 1)
      .idle(3)
      .click("scale:glossy", 0.3)
      .click("scale:hazy", 0.3)
      .click("scale:coated", 0.3)
      .click("next");
  // Trial 0: the robot moves every slider, then Right goes down (and steps a slider, as it
  // should) and stays down while Enter ends the trial. Right then repeats at every read, into
  // trial 1, and is released three reads after trial 1 accepts input.
  int phase = 0, accepted = 0;
  WindowPresenterOptions options = headlessOptions(dir, first, 800, 600);
  options.headless.input = [&, firstSource = first.source(), secondSource = second.source()](
                               std::int64_t now, std::int64_t frames) mutable {
    InputEvent repeat = InputEvent::keyDown(key::kRight);
    repeat.type = InputType::KeyRepeat;
    switch (phase) {
      case 0:
        if (!first.finished()) return firstSource(now, frames);
        phase = 1;
        return std::vector<InputEvent>{InputEvent::keyDown(key::kRight)};
      case 1:
        phase = 2;
        return std::vector<InputEvent>{repeat, InputEvent::keyDown(key::kEnter),
                                       InputEvent::keyUp(key::kEnter)};
      case 2: {
        const nlohmann::json l = readLayout(dir / "layout.json");
        if (!l.is_null() && l["trial"] == 1 && l["accepts_input"] == true && ++accepted == 3) {
          phase = 3;
          return std::vector<InputEvent>{repeat, InputEvent::keyUp(key::kRight)};
        }
        return std::vector<InputEvent>{repeat};
      }
      default:
        return secondSource(now, frames);
    }
  };
  auto presenter = makeWindowPresenter(options);
  TrialResult a = presenter->present(ratingTrial(0, makeStimulus("blob-a", 64, 1, 0)));
  REQUIRE(a.ratings.size() == 3);
  // The click, then Right and its first repeat on the focused "coated": a repeat of a press
  // made on the screen it acts on.
  CHECK(a.ratings[2].changes == 3);
  TrialResult b = presenter->present(ratingTrial(1, makeStimulus("blob-b", 64, 1, 0)));
  REQUIRE_FALSE(b.aborted);
  CHECK(second.finished());
  REQUIRE(b.ratings.size() == 3);
  for (const auto& r : b.ratings) {
    CHECK(r.value == Approx(0.3).margin(0.01));
    CHECK(r.changes == 1);  // the robot's click only: no repeat of the held Right
  }
}

TEST_CASE("a key pressed before a text screen is shown does not dismiss it",
          "[display][headless]") {
  test::TempDir dir("display-text-early");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("instructions").key(key::kSpace);
  WindowPresenterOptions options = headlessOptions(dir, robot, 640, 480);
  // Space comes in the first read of the screen, before the flip that shows it: a press
  // meant for the screen before, say.
  bool first = true;
  options.headless.input = [&, robotSource = robot.source()](std::int64_t now,
                                                             std::int64_t frames) {
    if (!first) return robotSource(now, frames);
    first = false;
    return std::vector<InputEvent>{InputEvent::keyDown(key::kSpace),
                                   InputEvent::keyUp(key::kSpace)};
  };
  auto presenter = makeWindowPresenter(options);
  ScreenResult screen = presenter->showInstructions({"Instructions", "Rate each object.", "Start"});
  CHECK_FALSE(screen.aborted);
  CHECK(robot.finished());  // the screen waited for the robot's Space
  REQUIRE(screen.events.size() == 1);
  CHECK(screen.events[0].kind == "early-input");
  CHECK(screen.events[0].detail == "space before the instructions screen accepted input");
}

TEST_CASE("2AFC in sequence: each interval and the ISI last what the protocol says",
          "[display][headless]") {
  test::TempDir dir("display-2afc-seq");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitPhase("2afc", "response").key('F');
  auto presenter = makeWindowPresenter(headlessOptions(dir, robot, 640, 480));
  TrialView trial = twoAfcTrial(0, TwoAfcLayout::Sequential);
  trial.timing.stimulusMs = 200;  // 12 refreshes at 60 Hz
  trial.timing.isiMs = 100;       // 6 refreshes
  trial.timing.fixationMs = 50;   // 3 refreshes
  TrialResult result = presenter->present(trial);
  REQUIRE(result.choice.has_value());
  CHECK(result.choice->position == 0);
  CHECK(result.choice->key == "f");
  REQUIRE(result.flips.size() == 24);
  CHECK(result.flipSummary.flips == 24);
  const std::int64_t T = std::llround(1e9 / 60);
  for (int k = 0; k < 12; ++k) {
    CHECK(result.flips[std::size_t(k)].position == 0);
    CHECK(result.flips[std::size_t(12 + k)].position == 1);
  }
  // The second interval starts 200 ms + 100 ms after the first.
  CHECK(result.flips[12].measuredNs - result.flips[0].measuredNs == 18 * T);
  CHECK(result.flips[0].measuredNs == result.onsetNs);
  // The response came after both intervals.
  CHECK(result.responseNs >= result.flips[23].measuredNs);
}

// Presents the rating trial of an 800 x 600 headless window whose input comes from `first`
// while it returns events, and from the robot once it returns nothing (std::nullopt). A
// frame limit turns a robot left waiting for a screen that never comes into a failure.
using InputPrelude = std::function<std::optional<std::vector<InputEvent>>(std::int64_t nowNs)>;
TrialResult presentRating(const test::TempDir& dir, test::DisplayRobot& robot,
                          InputPrelude first) {
  WindowPresenterOptions options = headlessOptions(dir, robot, 800, 600);
  bool robotsTurn = false;
  options.headless.input = [&, robotSource = robot.source()](std::int64_t now,
                                                             std::int64_t frames) {
    if (frames > 1200)
      throw std::runtime_error("the robot is stuck with " + std::to_string(robot.remaining()) +
                               " steps left");
    if (!robotsTurn) {
      if (auto events = first(now)) return *events;
      robotsTurn = true;
    }
    return robotSource(now, frames);
  };
  return makeWindowPresenter(options)->present(ratingTrial(0, makeStimulus("blob", 64, 1, 0)));
}

TEST_CASE("a Y typed with the Escape, before the dialog is shown, does not end the session",
          "[display][headless]") {
  test::TempDir dir("display-escape-early");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("confirm-escape").click("confirm-continue");
  rateAll(robot);
  // Once the scales accept input, Escape and Y come in one read.
  bool sent = false;
  const TrialResult result =
      presentRating(dir, robot, [&](std::int64_t) -> std::optional<std::vector<InputEvent>> {
        if (sent) return std::nullopt;
        if (!ratingAcceptsInput(dir / "layout.json")) return std::vector<InputEvent>{};
        sent = true;
        return std::vector<InputEvent>{InputEvent::keyDown(key::kEscape),
                                       InputEvent::keyUp(key::kEscape), InputEvent::keyDown('Y'),
                                       InputEvent::keyUp('Y')};
      });
  CHECK_FALSE(result.aborted);
  CHECK(robot.finished());
  CHECK(result.ratings.size() == 3);
  CHECK(eventKinds(result) == std::vector<std::string>{"escape-cancelled"});
}

TEST_CASE("a second Escape made before the dialog is shown does not close it",
          "[display][headless]") {
  // A double tap: the first Escape opens the dialog; the second is made before the flip that
  // shows it but read in the frame after, as a window reads a press it stamped while waiting
  // to flip. It is logged as early input, and the dialog stays until it is answered (without
  // the rule the second Escape closes it, and the robot waits for it in vain).
  test::TempDir dir("display-escape-twice");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("confirm-escape").key('N');
  rateAll(robot);
  int stage = 0;
  const TrialResult result =
      presentRating(dir, robot, [&](std::int64_t now) -> std::optional<std::vector<InputEvent>> {
        if (stage == 0) {
          if (!ratingAcceptsInput(dir / "layout.json")) return std::vector<InputEvent>{};
          stage = 1;
          return std::vector<InputEvent>{InputEvent::keyDown(key::kEscape),
                                         InputEvent::keyUp(key::kEscape)};
        }
        if (stage == 1) {
          // The frame after the one that opened the dialog: `now` is the flip that showed it.
          stage = 2;
          std::vector<InputEvent> early{InputEvent::keyDown(key::kEscape),
                                        InputEvent::keyUp(key::kEscape)};
          for (InputEvent& e : early) e.timeNs = now - 1'000'000;
          return early;
        }
        return std::nullopt;
      });
  CHECK_FALSE(result.aborted);
  CHECK(robot.finished());
  CHECK(result.ratings.size() == 3);
  CHECK(eventKinds(result) == std::vector<std::string>{"early-input", "escape-cancelled"});
  REQUIRE(!result.events.empty());
  CHECK(result.events[0].detail == "escape before the confirm-escape screen accepted input");
}

TEST_CASE("Escape asks first; No continues the trial, Yes aborts it", "[display][headless]") {
  test::TempDir dir("display-escape");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("rating", 0)
      .click("scale:glossy", 0.5)
      .key(key::kEscape)
      .waitFor("confirm-escape")
      .key('N')
      .waitFor("rating", 0)
      .click("scale:hazy", 0.5)
      .key(key::kEscape)
      .waitFor("confirm-escape")
      .click("confirm-end");
  auto presenter = makeWindowPresenter(headlessOptions(dir, robot, 800, 600));
  TrialResult result = presenter->present(ratingTrial(0, makeStimulus("blob", 64, 1, 0)));
  CHECK(result.aborted);
  CHECK(result.ratings.empty());
  CHECK(robot.finished());
  std::vector<std::string> kinds;
  for (const auto& e : result.events) kinds.push_back(e.kind);
  CHECK(kinds == std::vector<std::string>{"escape-cancelled", "escape-confirmed"});
  CHECK(result.events[0].detail == "rating");

  // On a text screen, Y confirms from the keyboard.
  test::DisplayRobot robot2(dir / "layout2.json");
  robot2.waitFor("instructions").key(key::kEscape).waitFor("confirm-escape").key('Y');
  WindowPresenterOptions options = headlessOptions(dir, robot2, 640, 480);
  options.layoutFile = dir / "layout2.json";
  ScreenResult screen = makeWindowPresenter(options)->showInstructions(
      {"Instructions", "Rate each object.", "Start"});
  CHECK(screen.aborted);
}

TEST_CASE("text screens continue on their button or Enter; a break waits its minimum",
          "[display][headless]") {
  test::TempDir dir("display-text");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("instructions")
      .click("continue")
      .waitFor("break")
      .key(key::kSpace)
      .waitFor("end")
      .key('X');
  auto presenter = makeWindowPresenter(headlessOptions(dir, robot, 640, 480));
  presenter->begin({});
  CHECK_FALSE(
      presenter->showInstructions({"Welcome", "First paragraph.\n\nSecond paragraph.", "Start"})
          .aborted);
  BreakView pause{10, 40, 0.5, "Rest your eyes."};
  // The robot presses Space as soon as the break accepts input: not before 0.5 s.
  CHECK_FALSE(presenter->showBreak(pause).aborted);
  presenter->showEnd({"Thank you", "The session is complete.", ""});
  presenter->end();
  CHECK(robot.finished());
  REQUIRE(robot.actionTimes().size() == 3);
  CHECK(robot.actionTimes()[1] - robot.actionTimes()[0] >= 500'000'000);
}

TEST_CASE("a rating trial answers on the protocol's next key; a slider key cannot be it",
          "[display][headless]") {
  test::TempDir dir("display-next-key");
  test::DisplayRobot robot(dir / "layout.json");
  robot.waitFor("rating", 0)
      .click("scale:glossy", 0.1)
      .click("scale:hazy", 0.2)
      .click("scale:coated", 0.3)
      .key('X');
  auto presenter = makeWindowPresenter(headlessOptions(dir, robot, 640, 480));
  TrialView trial = ratingTrial(0, makeStimulus("blob", 64, 1, 0));
  trial.nextKey = "x";
  TrialResult result = presenter->present(trial);
  REQUIRE(result.ratings.size() == 3);
  CHECK(result.ratings[2].value == Approx(0.3).margin(0.01));
  CHECK(robot.finished());
  trial.nextKey = "right";
  CHECK_THROWS_WITH(presenter->present(trial), Catch::Contains("moves the sliders"));
}

TEST_CASE("an unknown response key is refused with the reason", "[display][headless]") {
  test::TempDir dir("display-keys");
  test::DisplayRobot robot(dir / "layout.json");
  auto presenter = makeWindowPresenter(headlessOptions(dir, robot, 320, 240));
  TrialView trial = twoAfcTrial(0, TwoAfcLayout::SideBySide);
  trial.responseKeys = {"f", "ctrl"};
  try {
    presenter->present(trial);
    FAIL("accepted an unknown key");
  } catch (const core::Error& e) {
    CHECK(e.code() == "display.response-key");
    CHECK_THAT(e.message(), Catch::Contains("'ctrl'"));
  }
}
