// core::sinCos2Pi and core::turnsOf against the library's sin, cos and atan2.
#include "core/trig.hpp"

#include "core/rng.hpp"
#include "core/vec.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

using namespace apparatus;

TEST_CASE("sinCos2Pi agrees with std::sin and std::cos to a few ulps", "[core][trig]") {
  std::vector<double> us = {0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0, -0.25, -0.5,
                            1e-300, 0x1p-60, 0.5 - 0x1p-53, 1 - 0x1p-53, 12.3, -7.77, 0x1p40 + 0.1};
  core::Pcg32 rng(3);
  for (int i = 0; i < 1000000; ++i) us.push_back(rng.nextDouble());
  for (int i = 0; i < 1000; ++i) us.push_back(2000 * rng.nextDouble() - 1000);
  double worst = 0;
  for (double u : us) {
    double s, c;
    core::sinCos2Pi(u, s, c);
    // The reference: reduce exactly first, so that 2π·u's own rounding does not count.
    double r = u - std::nearbyint(u);
    double angle = 2 * core::kPi * r;
    double es = std::abs(s - std::sin(angle)), ec = std::abs(c - std::cos(angle));
    worst = std::max({worst, es, ec});
    REQUIRE(es < 4e-16);
    REQUIRE(ec < 4e-16);
    REQUIRE(std::abs(s * s + c * c - 1) < 1e-15);
  }
  INFO("worst absolute error " << worst);
  CHECK(worst > 0);  // the comparison did look at rounding-level differences

  // Exact values where they are representable.
  double s, c;
  core::sinCos2Pi(0.25, s, c);
  CHECK(s == 1.0);
  CHECK(std::abs(c) < 1e-16);
  core::sinCos2Pi(0.5, s, c);
  CHECK(c == -1.0);
  core::sinCos2Pi(0.0, s, c);
  CHECK(s == 0.0);
  CHECK(c == 1.0);
  CHECK(core::roundToInteger(2.5) == 2.0);
  CHECK(core::roundToInteger(-1.5) == -2.0);
  CHECK(core::roundToInteger(0.49999999999999994) == 0.0);
}

TEST_CASE("turnsOf agrees with std::atan2 in turns to a few ulps", "[core][trig]") {
  core::Pcg32 rng(11);
  double worst = 0;
  auto check = [&](double y, double x) {
    const double a = core::turnsOf(y, x), b = std::atan2(y, x) / (2 * core::kPi);
    const double e = std::abs(a - b);
    worst = std::max(worst, e);
    // atan2/(2π) itself is rounded twice, so the two may differ by a few units in the last
    // place of the result.
    REQUIRE(e <= 4 * std::numeric_limits<double>::epsilon() * std::max(std::abs(b), 0x1p-60));
  };
  for (int i = 0; i < 1000000; ++i) {
    // Every octant, ratios near 0, near tan(π/8) (where the series switches) and near 1.
    const double x = 2 * rng.nextDouble() - 1, y = 2 * rng.nextDouble() - 1;
    check(y, x);
    check(y * 1e-9, x);
    check(y, x * 1e-12);
    const double t = 0.41421356237309503 * (1 + 1e-6 * (rng.nextDouble() - 0.5));
    check(std::copysign(t, y), std::copysign(1.0, x));
    check(std::copysign(1.0, y), std::copysign(t, x));
  }
  INFO("worst absolute error " << worst);
  CHECK(worst > 0);
  // The axes and the diagonals exactly, and the signs of zero as atan2 gives them.
  CHECK(core::turnsOf(0.0, 1.0) == 0.0);
  CHECK(core::turnsOf(1.0, 0.0) == 0.25);
  CHECK(core::turnsOf(0.0, -1.0) == 0.5);
  CHECK(core::turnsOf(-1.0, 0.0) == -0.25);
  CHECK(core::turnsOf(1.0, 1.0) == 0.125);
  CHECK(core::turnsOf(-1.0, -1.0) == -0.375);
  for (double y : {0.0, -0.0})
    for (double x : {0.0, -0.0, 2.0, -2.0}) {
      const double a = core::turnsOf(y, x), b = std::atan2(y, x) / (2 * core::kPi);
      CHECK(a == b);
      CHECK(std::signbit(a) == std::signbit(b));
    }
}
