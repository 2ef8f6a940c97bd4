// How precisely the real window stamps input: a GLFW window on the test's Xvfb server, whose
// flips are paced by the timer (Xvfb has no vertical blank) at 5 Hz. In each round a thread
// sends a key with xdotool while the display waits to flip; the key's stamp must lie between
// the moment the send began and shortly after xdotool returned (the X server had the event by
// then), and so before the flip. A display that stamped input only when it next polled (after
// the flip, up to a refresh later) fails.
//
// Then, in as many rounds again, the key is sent while the window reads nothing for
// kStallNs, as a swap that blocks on a vertical blank would hold it: its stamp must still lie
// within a few milliseconds of the send, which only the X server's time of the event can give
// (experiments/x11_input_times.hpp). A display that stamped the key when it read it fails. The
// last of these rounds runs in a second window, opened once the first has closed.
//
//   display_input_timing [ROUNDS]
// Prints each round's figures; exits 1 on a failed check, 2 when the window cannot open.
#include "core/error.hpp"
#include "experiments/display.hpp"
#include "experiments/presenter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

using namespace apparatus;
using namespace apparatus::experiments;

namespace {

constexpr double kRefreshHz = 5;
// The key is sent this long after the wait before the flip began.
constexpr std::int64_t kSendAfterNs = 30'000'000;
// How long after xdotool returned the key may be stamped: the event loop wakes within well
// under a millisecond on an idle machine; this leaves room for a busy one.
constexpr std::int64_t kSlackNs = 40'000'000;
// The late-read rounds: how long the window reads nothing after the key was sent, and how
// long after xdotool returned its stamp may lie (the server had the event before xdotool
// exited; the stamp maps its time within the display's inputPrecisionNs).
constexpr std::int64_t kStallNs = 120'000'000;
constexpr std::int64_t kLateSlackNs = 3'000'000;

// Runs xdotool with `args`; true when it exited with 0.
bool xdotool(std::vector<std::string> args) {
  args.insert(args.begin(), "xdotool");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, "xdotool", nullptr, nullptr, argv.data(), environ) != 0) return false;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

double ms(std::int64_t ns) { return double(ns) / 1e6; }

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 6;
  auto openWindow = [] {
    WindowDisplayOptions options;
    options.fullscreen = false;
    options.width = 320;
    options.height = 240;
    options.refreshHz = kRefreshHz;
    options.title = "apparatus input timing";
    return openWindowDisplay(options);
  };
  std::unique_ptr<Display> display;
  try {
    display = openWindow();
  } catch (const core::Error& e) {
    fmt::print(stderr, "display_input_timing: {}\n", e.what());
    return 2;
  }
  if (display->info().hardwareVsync) {
    fmt::print(stderr,
               "display_input_timing: this X server's swaps block on a vertical blank; the test "
               "needs timer-paced flips (Xvfb)\n");
    return 1;
  }
  // The pointer into the window, so that the keys reach it whatever the X focus policy.
  if (!xdotool({"mousemove", "160", "120"})) {
    fmt::print(stderr, "display_input_timing: xdotool mousemove failed\n");
    return 1;
  }
  const std::int64_t period = display->periodNs();
  std::int64_t lastFlip = display->present(display->nowNs());
  display->pollEvents();
  int failures = 0;
  std::vector<double> lateMs;
  for (int round = 0; round < rounds; ++round) {
    display->beginFrame();
    const std::int64_t intended = lastFlip + period;
    std::atomic<std::int64_t> sent{0}, returned{0};
    std::atomic<bool> ok{false};
    const std::int64_t waitStart = steadyNowNs();
    std::thread sender([&] {
      std::this_thread::sleep_for(std::chrono::nanoseconds(kSendAfterNs));
      sent = steadyNowNs();
      ok = xdotool({"key", "x"});
      returned = steadyNowNs();
    });
    lastFlip = display->present(intended);
    sender.join();
    // Whatever the flip left in the queue (the key's release, or the key itself if late).
    std::vector<InputEvent> events = display->pollEvents();
    const InputEvent* key = nullptr;
    for (const InputEvent& e : events)
      if (e.type == InputType::KeyDown && e.key == 'X') {
        key = &e;
        break;
      }
    auto check = [&](bool condition, const std::string& what) {
      if (condition) return;
      fmt::print("round {}: FAIL: {}\n", round, what);
      ++failures;
    };
    check(ok, "xdotool key failed");
    check(key != nullptr, "the key never arrived");
    if (!key) continue;
    fmt::print(
        "round {}: wait began {:.2f} ms before the send; xdotool took {:.2f} ms; the key stamped "
        "{:.2f} ms after the send began, {:.2f} ms after xdotool returned; the flip {:.2f} ms "
        "after the stamp\n",
        round, ms(sent - waitStart), ms(returned - sent), ms(key->timeNs - sent),
        ms(key->timeNs - returned), ms(lastFlip - key->timeNs));
    check(key->timeNs >= sent, "the key is stamped before it was sent");
    check(key->timeNs <= returned + kSlackNs,
          fmt::format("the key is stamped {:.1f} ms after xdotool returned (at most {:.0f})",
                      ms(key->timeNs - returned), ms(kSlackNs)));
    // Sent well inside the wait: then it must be stamped before the flip it preceded.
    if (returned + kSlackNs < lastFlip)
      check(key->timeNs < lastFlip, "the key is stamped after the flip it preceded");
    lateMs.push_back(ms(key->timeNs - returned));
  }
  if (!lateMs.empty()) {
    std::sort(lateMs.begin(), lateMs.end());
    fmt::print(
        "{} rounds at {:.0f} Hz: stamped {:.2f} ms (median) and at most {:.2f} ms after xdotool "
        "returned; a stamp at the next poll would be up to {:.0f} ms late\n",
        lateMs.size(), kRefreshHz, lateMs[lateMs.size() / 2], lateMs.back(), ms(period));
  }

  // Keys read late: the X server's times. The last round runs in a second window, opened after
  // the first closed (GLFW's connection to the server then is a new one).
  std::vector<double> afterSend, beforeRead;
  auto lateRound = [&](Display& d, const std::string& name) {
    auto check = [&](bool condition, const std::string& what) {
      if (condition) return;
      fmt::print("{}: FAIL: {}\n", name, what);
      ++failures;
    };
    const std::int64_t precision = d.info().inputPrecisionNs;
    check(precision > 0, "the window does not stamp keys with the X server's times (" +
                             d.info().inputTiming + ")");
    const std::int64_t sent = steadyNowNs();
    const bool ok = xdotool({"key", "y"});
    const std::int64_t returned = steadyNowNs();
    std::this_thread::sleep_for(std::chrono::nanoseconds(kStallNs));
    const std::int64_t read = steadyNowNs();
    std::vector<InputEvent> events = d.pollEvents();
    const InputEvent* key = nullptr;
    for (const InputEvent& e : events)
      if (e.type == InputType::KeyDown && e.key == 'Y') {
        key = &e;
        break;
      }
    check(ok, "xdotool key failed");
    check(key != nullptr, "the key never arrived");
    if (!key) return;
    fmt::print(
        "{}: xdotool took {:.2f} ms; read {:.2f} ms after it returned; the key stamped {:.2f} "
        "ms after the send began, {:.2f} ms after xdotool returned\n",
        name, ms(returned - sent), ms(read - returned), ms(key->timeNs - sent),
        ms(key->timeNs - returned));
    check(key->timeNs >= sent - precision, "the key is stamped before it was sent");
    check(key->timeNs <= returned + kLateSlackNs,
          fmt::format("the key is stamped {:.1f} ms after xdotool returned (at most {:.0f}): "
                      "when it was read, not when the server had it",
                      ms(key->timeNs - returned), ms(kLateSlackNs)));
    afterSend.push_back(ms(key->timeNs - sent));
    beforeRead.push_back(ms(read - key->timeNs));
  };
  fmt::print("input timing: {}\n", display->info().inputTiming);
  for (int round = 0; round + 1 < rounds; ++round)
    lateRound(*display, fmt::format("late round {}", round));
  display.reset();
  try {
    display = openWindow();
  } catch (const core::Error& e) {
    fmt::print("FAIL: the second window did not open: {}\n", e.what());
    return 1;
  }
  if (!xdotool({"mousemove", "160", "120"})) {
    fmt::print(stderr, "display_input_timing: xdotool mousemove failed\n");
    return 1;
  }
  display->pollEvents();
  lateRound(*display, "late round in a second window");
  if (!afterSend.empty()) {
    std::sort(afterSend.begin(), afterSend.end());
    std::sort(beforeRead.begin(), beforeRead.end());
    fmt::print(
        "{} late rounds: stamped {:.2f} ms (median) after the send began and {:.2f} ms (median) "
        "before the window read it\n",
        afterSend.size(), afterSend[afterSend.size() / 2], beforeRead[beforeRead.size() / 2]);
  }
  return failures == 0 ? 0 : 1;
}
