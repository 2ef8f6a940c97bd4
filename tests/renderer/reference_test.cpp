// Renders compared with committed references in tests/data/renderer/:
//  - hazy_blob_48.exr: our own converged render (8192 samples per pixel) of a hazy-gloss blob,
//    a regression reference: any change to the integrator, sampler, probe mapping or material
//    that shifts the image beyond noise fails here;
//  - cycles_lambert_blob_64.exr: the same blob, Lambertian, rendered by Blender Cycles
//    (4096 samples per pixel, bench/render/cycles_compare.py --material diffuse), an
//    independent check of units, probe orientation, camera and shading.
// The hidden test case "[.renderer-references]" regenerates our reference and the OBJ that
// bench/render/make_test_references.sh hands to Blender.
#include "core/exr_io.hpp"
#include "materials/hazy_gloss.hpp"
#include "materials/lambertian.hpp"
#include "renderer/mesh_io.hpp"
#include "renderer/render.hpp"

#include "support/render_fixtures.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>

using namespace apparatus;
using namespace apparatus::renderer;

namespace {

std::string dataPath(const std::string& name) {
  return std::string(APPARATUS_TEST_DATA) + "/renderer/" + name;
}

const BlobShape kBlob{3, 0.25, 3, 5};

Scene hazyScene() {
  Scene scene;
  scene.shape = kBlob;
  materials::HazyGlossParams p;
  p.alphaN = 0.0396;
  p.alphaW = 0.2;
  p.kN = 0.95 / 6;
  p.kW = 0.95 * 5 / 6;
  scene.material = std::make_shared<materials::HazyGloss>(p);
  scene.lighting = EnvironmentMapLight{
      std::string(APPARATUS_SOURCE_DIR) + "/assets/envmaps/venice.exr", nullptr, 0, 1};
  return scene;
}

Scene lambertScene() {
  Scene scene = hazyScene();
  scene.material = std::make_shared<materials::Lambertian>(core::Rgb{0.8, 0.8, 0.8});
  return scene;
}

}  // namespace

TEST_CASE("regenerate renderer references", "[.renderer-references]") {
  const char* out = std::getenv("APPARATUS_REFERENCE_OUT");
  std::string dir = out ? out : std::string(APPARATUS_TEST_DATA) + "/renderer";
  Film film = render(hazyScene(), test::fixedSppSettings(48, 8192));
  core::Image image =
      film.toImage().selectChannels({"R", "G", "B", "A", "var.R", "var.G", "var.B"});
  image.attributes()["comment"] = "apparatus hazy-gloss blob reference, 8192 spp";
  core::writeExr(dir + "/hazy_blob_48.exr", image);
  writeObj(dir + "/blob_reference.obj", buildShapeMesh(kBlob, {}));
}

TEST_CASE("a hazy-gloss blob matches its committed reference within noise",
          "[renderer][reference]") {
  core::Image ref = core::readExr(dataPath("hazy_blob_48.exr"));
  REQUIRE(ref.width() == 48);
  Film film = render(hazyScene(), test::fixedSppSettings(48, 128));
  const char* names[3] = {"R", "G", "B"};
  double z2 = 0, sumOurs = 0, sumRef = 0, varSum = 0;
  int n = 0;
  for (int c = 0; c < 3; ++c) {
    auto r = ref.channel(names[c]);
    auto rv = ref.channel(std::string("var.") + names[c]);
    for (std::size_t p = 0; p < r.size(); ++p) {
      if (ref.channel("A")[p] <= 0) continue;
      double d = film.rgb[3 * p + c] - r[p];
      double var = film.variance[3 * p + c] + rv[p];
      z2 += d * d / std::max(var, 1e-12);
      sumOurs += film.rgb[3 * p + c];
      sumRef += r[p];
      varSum += var;
      ++n;
    }
  }
  REQUIRE(n > 3000);
  CAPTURE(z2 / n, sumOurs / n, sumRef / n);
  // Per pixel: differences are no larger than the two renders' noise (the i.i.d. variance
  // over-estimates the error of stratified samples, so the mean z^2 is usually below 1).
  CHECK(z2 / n < 1.5);
  // Over the object: the means agree within 4 standard errors plus 0.2 %.
  CHECK(std::abs(sumOurs - sumRef) < 4 * std::sqrt(varSum) + 0.002 * sumRef);
  // Alpha (coverage) matches pixel by pixel.
  for (std::size_t p = 0; p < film.alpha.size(); ++p)
    CHECK(film.alpha[p] == Approx(ref.channel("A")[p]).margin(0.1));
}

TEST_CASE("a Lambertian blob matches Blender Cycles' render of the same scene",
          "[renderer][reference]") {
  core::Image ref = core::readExr(dataPath("cycles_lambert_blob_64.exr"));
  REQUIRE(ref.width() == 64);
  Film film = render(lambertScene(), test::fixedSppSettings(64, 64));
  auto alpha = ref.channel("A");
  auto inside = [&](int x, int y) {
    // Fully covered in both renders, with its neighbours (the pixel filters differ).
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        std::size_t q = std::size_t(y + dy) * 64 + (x + dx);
        if (alpha[q] < 0.999 || film.alpha[q] < 0.999) return false;
      }
    return true;
  };
  const char* names[3] = {"R", "G", "B"};
  double sumOurs = 0, sumRef = 0;
  int n = 0, far = 0;
  for (int y = 1; y < 63; ++y)
    for (int x = 1; x < 63; ++x) {
      if (!inside(x, y)) continue;
      std::size_t p = std::size_t(y) * 64 + x;
      for (int c = 0; c < 3; ++c) {
        double ours = film.rgb[3 * p + c], theirs = ref.channel(names[c])[p];
        sumOurs += ours;
        sumRef += theirs;
        far += std::abs(ours - theirs) > 0.03 * theirs + 4 * std::sqrt(film.variance[3 * p + c]);
        ++n;
      }
    }
  REQUIRE(n > 3 * 1200);
  CAPTURE(sumOurs / n, sumRef / n, far);
  CHECK(sumOurs / sumRef == Approx(1.0).margin(0.01));  // the same brightness within 1 %
  CHECK(far < n / 100);                                 // and the same image
}
