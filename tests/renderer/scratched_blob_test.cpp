// Scratched blobs under light probes (seed section 3.2.2): the scratched material on a curved
// object whose surface coordinates come from the triplanar projection
// (renderer/surface_coords.hpp), with the pixel footprint at every first hit.
#include "materials/lambertian.hpp"
#include "materials/scratch_table_cache.hpp"
#include "materials/scratched.hpp"
#include "materials/ward.hpp"
#include "renderer/render.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace apparatus;
using namespace apparatus::renderer;

namespace {

std::shared_ptr<const materials::ScratchBrdf> groove() {
  materials::ScratchSimulationSettings sim;
  sim.resolution = 32;
  sim.raysPerBin = 512;
  sim.eta = 0.958;
  sim.k = 6.69;
  auto table =
      materials::loadOrSimulateScratchTable(materials::vGrooveProfile(20, 6), sim, {}, true).table;
  return std::make_shared<materials::ScratchBrdf>(*table, 0.03);
}

std::shared_ptr<const materials::Bsdf> scratchedOn(std::shared_ptr<const materials::Bsdf> base,
                                                   double densityPerCm, double lengthCm,
                                                   double spreadDeg = 15, double widthCm = 20e-4) {
  materials::ScratchedParams params;
  params.base = std::move(base);
  params.cmPerUnit = 5;  // a blob 10 cm across, as in the scratched-metal protocol
  materials::ScratchedLayer layer;
  layer.geometry.orientationRad = 30 * core::kPi / 180;
  layer.geometry.densityPerCm = densityPerCm;
  layer.geometry.lengthCm = lengthCm;
  layer.geometry.widthCm = widthCm;
  layer.geometry.seed = 7;
  layer.spreadRad = spreadDeg * core::kPi / 180;
  layer.brdf = groove();
  params.layers.push_back(layer);
  return std::make_shared<materials::ScratchedMaterial>(params);
}

Scene blobScene(std::shared_ptr<const materials::Bsdf> material, Lighting lighting) {
  Scene scene;
  BlobShape blob;
  blob.seed = 3;
  blob.subdivisions = 4;
  scene.shape = blob;
  scene.material = std::move(material);
  scene.lighting = std::move(lighting);
  scene.camera.projection = Projection::Orthographic;
  scene.camera.elevationDeg = 20;
  return scene;
}

RenderSettings small(int maxDepth) {
  RenderSettings s;
  s.width = s.height = 32;
  s.noiseTarget = 0;
  s.minSpp = s.maxSpp = 16;
  s.filter = PixelFilter::Box;
  s.threads = 2;
  s.maxDepth = maxDepth;
  s.outputs.layers = false;
  s.outputs.normal = false;
  s.outputs.depth = false;
  return s;
}

// Mean red radiance over 4 x 4 blocks of covered pixels (the blocks' noise is
// a quarter of a pixel's).
std::vector<double> blockMeans(const Film& film) {
  std::vector<double> out;
  for (int by = 0; by < film.height; by += 4)
    for (int bx = 0; bx < film.width; bx += 4) {
      double sum = 0;
      bool covered = true;
      for (int y = by; y < by + 4; ++y)
        for (int x = bx; x < bx + 4; ++x) {
          const std::size_t p = std::size_t(y) * film.width + x;
          covered = covered && film.alpha[p] == 1;
          sum += film.rgb[3 * p];
        }
      if (covered) out.push_back(sum / 16);
    }
  return out;
}

double meanAbsDifference(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += std::abs(a[i] - b[i]);
  return sum / double(a.size());
}

}  // namespace

TEST_CASE("a scratched blob renders, and its scratches change it where they are dense",
          "[scratch][renderer]") {
  // A polished metal blob (mirror-like Ward) under the studio probe, plain and with scratches
  // covering 0.1 % (0.5 per cm) and 80 % (400 per cm) of its surface. The sparse layer must
  // leave the render as it was (up to noise), the dense one must change it well beyond that.
  materials::WardParams ward;
  ward.alphaU = ward.alphaV = 0.05;
  ward.k = 0.9;
  auto base = std::make_shared<materials::WardLobe>(ward);
  const Lighting studio = ProceduralLight{EnvironmentPreset::Studio, 30, 1};
  const Film plain = Renderer(blobScene(base, studio)).renderFrame(0, small(2));
  const Film sparse =
      Renderer(blobScene(scratchedOn(base, 0.5, 1), studio)).renderFrame(0, small(2));
  const Film dense =
      Renderer(blobScene(scratchedOn(base, 400, 1), studio)).renderFrame(0, small(2));

  double covered = 0, sum = 0;
  for (std::size_t p = 0; p < dense.alpha.size(); ++p) {
    for (int c = 0; c < 3; ++c) REQUIRE(std::isfinite(dense.rgb[3 * p + c]));
    for (int c = 0; c < 3; ++c) REQUIRE(std::isfinite(sparse.rgb[3 * p + c]));
    if (dense.alpha[p] < 1) continue;
    covered += 1;
    sum += dense.rgb[3 * p];
  }
  REQUIRE(covered > 200);  // the blob fills a good part of the view
  const double plainMean = [&] {
    double s = 0;
    for (std::size_t p = 0; p < plain.alpha.size(); ++p)
      if (plain.alpha[p] == 1) s += plain.rgb[3 * p];
    return s / covered;
  }();
  INFO("mean radiance: plain " << plainMean << ", dense scratches " << sum / covered);
  CHECK(sum / covered > 0.2 * plainMean);  // not black

  const auto blocksPlain = blockMeans(plain), blocksSparse = blockMeans(sparse),
             blocksDense = blockMeans(dense);
  const double dSparse = meanAbsDifference(blocksSparse, blocksPlain);
  const double dDense = meanAbsDifference(blocksDense, blocksPlain);
  INFO("mean |difference| from the plain blob over 4x4 blocks: sparse " << dSparse << ", dense "
                                                                        << dDense);
  CHECK(dDense > 5 * dSparse);
  CHECK(dDense > 0.05 * plainMean);
}

TEST_CASE("single scratches are resolved on a blob", "[scratch][renderer]") {
  // A close-up of a blob (a view 0.6 units, 3 cm, high: pixels of about 1 mm) with sparse
  // parallel gouges (1 per cm, 5 mm long, 1 mm wide: rows 5 mm apart, 10 % of the surface) over
  // a black base, lit by a uniform probe with direct light only. A pixel is lit only where a
  // gouge lies under its samples' footprints, so about half of the blob stays exactly black and
  // the rest shows short segments. Without per-pixel footprints every point would carry each
  // gouge at its mean coverage, and the sampler, which picks the scratch lobe with that
  // probability, would leave only 0.9^32 = 3 % of the pixels black.
  auto black = std::make_shared<materials::Lambertian>(core::Rgb{0, 0, 0});
  const Lighting uniform = ProceduralLight{EnvironmentPreset::Uniform, 0, 1};
  Scene scene = blobScene(scratchedOn(black, 1, 0.5, 0, 0.1), uniform);
  scene.camera.framing = 0.3;
  RenderSettings settings = small(1);
  settings.minSpp = settings.maxSpp = 32;
  const Film film = Renderer(scene).renderFrame(0, settings);
  int covered = 0, dark = 0;
  double brightest = 0;
  for (std::size_t p = 0; p < film.alpha.size(); ++p) {
    REQUIRE(std::isfinite(film.rgb[3 * p]));
    if (film.alpha[p] < 1) continue;
    ++covered;
    if (film.rgb[3 * p] == 0) ++dark;
    brightest = std::max(brightest, double(film.rgb[3 * p]));
  }
  INFO(dark << " of " << covered << " covered pixels black, brightest " << brightest);
  REQUIRE(covered > 900);
  CHECK(dark > covered * 3 / 10);
  CHECK(dark < covered * 9 / 10);
  // A lit pixel holds scratch light: at most the lobe's albedo (<= 1) under a unit probe.
  CHECK(brightest > 0.05);
  CHECK(brightest <= 1.0);
}
