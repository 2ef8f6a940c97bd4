// How precisely the real window stamps input: a GLFW window on the test's Xvfb server, whose
// flips are paced by the timer (Xvfb has no vertical blank) at 5 Hz. In each round a thread
// sends a key with xdotool while the display waits to flip; the key's stamp must lie between
// the moment the send began and shortly after xdotool returned (the X server had the event by
// then), and so before the flip. A display that stamped input only when it next polled (after
// the flip, up to a refresh later) fails.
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
  std::unique_ptr<Display> display;
  try {
    WindowDisplayOptions options;
    options.fullscreen = false;
    options.width = 320;
    options.height = 240;
    options.refreshHz = kRefreshHz;
    options.title = "apparatus input timing";
    display = openWindowDisplay(options);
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
  return failures == 0 ? 0 : 1;
}
