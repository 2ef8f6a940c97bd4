// Rendering a scratched plate (seed section 3.2.2, Fig. 3.25c): the pixel footprint reaches the
// material, so a close-up's average over a region matches a distant view of that region.
#include "materials/lambertian.hpp"
#include "materials/scratch_table_cache.hpp"
#include "materials/scratched.hpp"
#include "renderer/render.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace apparatus;
using namespace apparatus::renderer;

namespace {

std::shared_ptr<const materials::ScratchedMaterial> scratchedPlateMaterial() {
  materials::ScratchSimulationSettings sim;
  sim.resolution = 32;
  sim.raysPerBin = 512;
  auto table =
      materials::loadOrSimulateScratchTable(materials::vGrooveProfile(40, 12), sim, {}, true).table;
  auto brdf = std::make_shared<materials::ScratchBrdf>(*table, 0.03);
  materials::ScratchedParams params;
  params.base = std::make_shared<materials::Lambertian>(core::Rgb{0.1, 0.1, 0.1});
  params.cmPerUnit = 5;  // the plate is 10 cm wide
  // Layers along u and v: pixel footprints of a camera turned about x are boxes in both
  // layer frames, so a footprint's alpha_s is exact.
  for (auto [deg, seed] : {std::pair{0.0, 1}, {90.0, 2}}) {
    materials::ScratchedLayer l;
    l.geometry.orientationRad = deg * core::kPi / 180;
    l.geometry.densityPerCm = 12;
    l.geometry.lengthCm = 0.6;
    l.geometry.widthCm = 40e-4;
    l.geometry.seed = std::uint64_t(seed);
    l.brdf = brdf;
    params.layers.push_back(l);
  }
  return std::make_shared<materials::ScratchedMaterial>(params);
}

Scene plateScene(double framing) {
  Scene scene;
  PlateShape plate;
  plate.curvature = 0;  // flat: one view direction and one lighting for every point
  plate.resolution = 4;
  scene.shape = plate;
  scene.material = scratchedPlateMaterial();
  scene.lighting = ProceduralLight{EnvironmentPreset::Studio, 20, 1};
  scene.camera.projection = Projection::Orthographic;
  scene.camera.framing = framing;
  scene.camera.elevationDeg = 35;
  return scene;
}

RenderSettings settings(int size, int spp) {
  RenderSettings s;
  s.width = s.height = size;
  s.noiseTarget = 0;
  s.minSpp = s.maxSpp = spp;
  s.filter = PixelFilter::Box;
  s.threads = 2;
  s.maxDepth = 2;
  s.outputs.layers = false;
  s.outputs.normal = false;
  s.outputs.depth = false;
  return s;
}

}  // namespace

TEST_CASE("a close-up of a scratched plate averages to the distant view", "[scratch][renderer]") {
  // Distant: 16 x 16 pixels of 1/16 unit. The block of distant pixels [6, 10)^2 (0.25 units,
  // 1.25 cm of plate, about 15 scratches of each layer) is compared with a close-up 16 times
  // larger covering distant pixels [5, 11)^2. A combination that is not linear in alpha_s
  // would weigh the scratches differently at the two scales.
  //
  // With the box filter each sample lies in its pixel and the material integrates over one
  // pixel around it, so a distant pixel weighs the plate with a tent of one pixel half-width,
  // and the block with a kernel that is 1 inside [6.5, 9.5] and ramps to 0 at 5.5 and 10.5.
  // The close-up pixels, 16 times smaller, are averaged with that kernel.
  const Film distant = Renderer(plateScene(0.5)).renderFrame(0, settings(16, 256));
  const Film close = Renderer(plateScene(0.5 * 6 / 16)).renderFrame(0, settings(96, 12));
  auto kernel = [](double x) { return std::clamp(std::min(x - 5.5, 10.5 - x), 0.0, 1.0); };

  double want = 0, wantVariance = 0;
  for (int y = 6; y < 10; ++y)
    for (int x = 6; x < 10; ++x) {
      const std::size_t p = std::size_t(y) * 16 + std::size_t(x);
      REQUIRE(distant.alpha[p] == 1);
      want += distant.rgb[3 * p] / 16;
      wantVariance += distant.variance[3 * p] / 256;
    }
  double sum = 0, weights = 0, sumVariance = 0, lo = 1e30, hi = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) {
      const std::size_t p = std::size_t(y) * 96 + std::size_t(x);
      REQUIRE(close.alpha[p] == 1);
      const double w = kernel(5 + (x + 0.5) / 16) * kernel(5 + (y + 0.5) / 16);
      sum += w * close.rgb[3 * p];
      sumVariance += w * w * close.variance[3 * p];
      weights += w;
      lo = std::min(lo, double(close.rgb[3 * p]));
      hi = std::max(hi, double(close.rgb[3 * p]));
    }
  const double got = sum / weights;
  const double sigma = std::sqrt(wantVariance + sumVariance / (weights * weights));
  INFO("distant block " << want << ", close-up average " << got << ", sigma " << sigma
                        << ", close-up range [" << lo << ", " << hi << "]");
  // Tolerance: 4 standard errors of the two renders' noise, plus 1 % for the close-up's own
  // footprint (a sixteenth of a distant pixel) at the kernel's ramps.
  CHECK(std::abs(got - want) <= 4 * sigma + 0.01 * want);
  // The close-up resolves scratches: bright lines over the dark base.
  CHECK(hi > 3 * lo);
}
