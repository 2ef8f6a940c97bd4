// core::sinCos2Pi against the library's sin and cos.
#include "core/trig.hpp"

#include "core/rng.hpp"
#include "core/vec.hpp"

#include <catch2/catch.hpp>

#include <cmath>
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
