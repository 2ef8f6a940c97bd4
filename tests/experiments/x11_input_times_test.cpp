// X times on the steady clock (experiments/x11_input_times.hpp): the millisecond an X time of
// this machine's monotonic clock stands for, across the 32-bit wrap, and the check that a
// server's replies were stamped with that clock. The window's use of them runs on Xvfb
// (tests/ui/display_input_timing.cpp).
#include "experiments/x11_input_times.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <random>

using namespace apparatus::experiments;

namespace {
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kWrapMs = std::int64_t(1) << 32;
// What a server on the monotonic clock stamps at steady time t.
std::uint32_t serverTime(std::int64_t t) { return std::uint32_t(t / kMs); }
}  // namespace

TEST_CASE("an X time stands for the middle of its millisecond on the steady clock",
          "[display][timing]") {
  std::mt19937_64 rng(7);
  // Steady times from a minute after boot to past the first and second wraps (49.7 days).
  std::uniform_int_distribution<std::int64_t> when(60'000 * kMs, 3 * kWrapMs * kMs);
  std::uniform_int_distribution<std::int64_t> wait(0, 2'000 * kMs);  // read up to 2 s later
  for (int i = 0; i < 100000; ++i) {
    const std::int64_t t = when(rng), arrived = t + wait(rng);
    const std::int64_t mapped = X11InputTimes::steadyOf(serverTime(t), arrived);
    CHECK(std::abs(mapped - t) <= kMs / 2);
  }
  // Around a wrap: the server's time restarts at 0, the steady clock does not.
  const std::int64_t wrap = kWrapMs * kMs;
  CHECK(X11InputTimes::steadyOf(serverTime(wrap - 3 * kMs), wrap + 5 * kMs) ==
        wrap - 3 * kMs + kMs / 2);
  CHECK(X11InputTimes::steadyOf(serverTime(wrap + 2 * kMs), wrap + 5 * kMs) ==
        wrap + 2 * kMs + kMs / 2);
  // A time later than the arrival maps later (the window then refuses it), not 49 days back.
  CHECK(X11InputTimes::steadyOf(serverTime(wrap + 9 * kMs), wrap + 5 * kMs) ==
        wrap + 9 * kMs + kMs / 2);
}

TEST_CASE("a reply stamped between the request and the reply is on this clock",
          "[display][timing]") {
  const std::int64_t sent = 123'456'789'000, received = sent + 80'000;  // 80 µs round trip
  CHECK(X11InputTimes::readBetween(serverTime(sent + 40'000), sent, received));
  CHECK(X11InputTimes::readBetween(serverTime(sent), sent, received));
  CHECK(X11InputTimes::readBetween(serverTime(received), sent, received));
  // A millisecond before the request or after the reply is another clock.
  CHECK_FALSE(X11InputTimes::readBetween(serverTime(sent - kMs), sent, received));
  CHECK_FALSE(X11InputTimes::readBetween(serverTime(received + kMs), sent, received));
  // A coarse clock may lag by a tick.
  CHECK(X11InputTimes::readBetween(serverTime(sent - kMs), sent, received, kMs));
  CHECK_FALSE(X11InputTimes::readBetween(serverTime(sent - 3 * kMs), sent, received, kMs));
  // The calendar clock (seconds since 1970, in milliseconds, modulo 2^32) is not this one.
  const std::int64_t calendarMs = 1'797'000'000'000;
  CHECK_FALSE(X11InputTimes::readBetween(std::uint32_t(calendarMs), sent, received));
  // Across the wrap.
  const std::int64_t w = kWrapMs * kMs - 30'000;
  CHECK(X11InputTimes::readBetween(serverTime(w + 50'000), w, w + 80'000));
}

TEST_CASE("GLFW's mouse buttons are X's buttons", "[display]") {
  CHECK(X11InputTimes::xButton(0) == 1);  // left
  CHECK(X11InputTimes::xButton(1) == 3);  // right
  CHECK(X11InputTimes::xButton(2) == 2);  // middle
  CHECK(X11InputTimes::xButton(3) == 8);  // past the wheel's 4 to 7
  CHECK(X11InputTimes::xButton(7) == 12);
}
