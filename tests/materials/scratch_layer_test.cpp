// Scratch layers: the indicator 1_s, the relative area alpha_s under a footprint (exact box
// integrals, bounds, the mean), and the layer's density and orientation.
#include "materials/scratch_layer.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "core/vec.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus;
using namespace apparatus::materials;

namespace {

ScratchLayerGeometry geometry(double orientationDeg, double density, double lengthCm,
                              double widthUm, std::uint64_t seed = 3) {
  ScratchLayerGeometry g;
  g.orientationRad = orientationDeg * core::kPi / 180;
  g.densityPerCm = density;
  g.lengthCm = lengthCm;
  g.widthCm = widthUm * 1e-4;
  g.seed = seed;
  return g;
}

// An axis-aligned square footprint (in the layer's frame when the layer is not rotated).
Footprint square(double u, double v, double side) {
  return {u, v, side, 0, 0, side};
}

}  // namespace

TEST_CASE("alpha_s is the fraction of the footprint that the indicator covers", "[scratch]") {
  for (const auto& g :
       {geometry(0, 50, 0.5, 40), geometry(0, 400, 0.2, 20), geometry(0, 10, 2, 100)}) {
    const ScratchLayer layer(g);
    core::Pcg32 rng(21, 2);
    for (int i = 0; i < 40; ++i) {
      const double u = rng.nextDouble() * 3 - 1.5, v = rng.nextDouble() * 3 - 1.5;
      const double side = 0.002 + rng.nextDouble() * 0.05;
      const double alpha = layer.coverage(square(u, v, side));
      // The indicator averaged over a fine grid of the same square.
      const int steps = 200;
      double inside = 0;
      for (int a = 0; a < steps; ++a)
        for (int b = 0; b < steps; ++b)
          inside += layer.indicator(u + side * ((a + 0.5) / steps - 0.5),
                                    v + side * ((b + 0.5) / steps - 0.5));
      INFO("density " << g.densityPerCm << ", at (" << u << ", " << v << "), side " << side);
      CHECK(alpha == Approx(inside / (steps * steps)).margin(2.0 / steps));
    }
  }
}

TEST_CASE("alpha_s stays in [0, 1] and averages to the layer's scratched fraction", "[scratch]") {
  for (const auto& g : {geometry(30, 20, 1, 20), geometry(-70, 300, 0.3, 20),
                        geometry(10, 5, 5, 200), geometry(45, 1000, 0.1, 15)}) {
    const ScratchLayer layer(g);
    INFO("density " << g.densityPerCm << ", width " << g.widthCm);
    CHECK(layer.meanCoverage() == Approx(std::min(1.0, g.densityPerCm * g.widthCm)));
    core::Pcg32 rng(4, 4);
    double sum = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      // Parallelogram footprints of every shape and size, from far below a scratch width to
      // many scratches wide.
      const double scale = std::pow(10.0, -4 + 3.5 * rng.nextDouble());
      Footprint f{rng.nextDouble() * 4 - 2,         rng.nextDouble() * 4 - 2,
                  scale * (rng.nextDouble() - 0.5), scale * (rng.nextDouble() - 0.5),
                  scale * (rng.nextDouble() - 0.5), scale * (rng.nextDouble() - 0.5)};
      const double a = layer.coverage(f);
      REQUIRE(a >= 0);
      REQUIRE(a <= 1);
      // Random placements over a window of many cells (a few hundred scratches).
      const double window = 60 * std::max(layer.cellLength(), layer.rowHeight() * 10);
      sum += layer.coverage(
          square(window * (rng.nextDouble() - 0.5), window * (rng.nextDouble() - 0.5), 0.05));
    }
    // Random placements of a footprint cover the scratched fraction on average.
    CHECK(sum / n == Approx(layer.meanCoverage()).epsilon(0.05));
    // A footprint much larger than the cells sees the mean.
    CHECK(layer.coverage(square(0.3, 0.1, 50)) == layer.meanCoverage());
  }
  // n w >= 1: the surface is scratched all over.
  const ScratchLayer full(geometry(0, 600, 1, 20));
  CHECK(full.coverage(square(0.1, 0.2, 1e-5)) == 1);
  CHECK(full.indicator(0.37, -0.2));
}

TEST_CASE("a layer has the density and orientation it was given", "[scratch]") {
  // Count the scratches that a line across the layer meets, and check that they run along the
  // layer's direction.
  for (double orientationDeg : {0.0, 35.0, 90.0, -120.0}) {
    const auto g = geometry(orientationDeg, 40, 0.8, 30);
    const ScratchLayer layer(g);
    const double c = std::cos(g.orientationRad), s = std::sin(g.orientationRad);
    int crossings = 0, along = 0, alongInside = 0;
    const double lengthCm = 20, step = 2e-4;
    bool inside = false;
    for (double t = 0; t < lengthCm; t += step) {
      // Across the layer: direction (-s, c), from a point off the origin.
      const double u = 0.37 - s * t, v = 0.11 + c * t;
      const bool now = layer.indicator(u, v);
      if (now && !inside) ++crossings;
      inside = now;
      if (now) {
        ++along;
        // One tenth of a mean length further along the scratch is usually still inside it.
        alongInside += layer.indicator(u + c * 0.02, v + s * 0.02);
      }
    }
    INFO("orientation " << orientationDeg);
    CHECK(crossings / lengthCm == Approx(40).epsilon(0.15));
    CHECK(double(alongInside) / along > 0.8);
  }
  CHECK_THROWS_AS(ScratchLayer(geometry(0, 0, 1, 20)), core::Error);
  CHECK_THROWS_AS(ScratchLayer(geometry(0, 10, -1, 20)), core::Error);
  CHECK_THROWS_AS(ScratchLayer(geometry(0, 10, 1, 0)), core::Error);
}
