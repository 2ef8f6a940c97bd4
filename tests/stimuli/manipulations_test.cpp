// The protocol's manipulations as synthesis applies them: halo gain and surface flows on
// render-shaped images, and both through a real (tiny) generated set.
#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/image_io.hpp"
#include "core/rng.hpp"
#include "protocols/protocol.hpp"
#include "stimuli/generate.hpp"
#include "stimuli/manifest.hpp"
#include "stimuli/synthesize.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus;
namespace p = apparatus::protocols;

namespace {

// A render-shaped image of a sphere of radius 0.4 w: radiance, coverage, depth, camera-space
// normals, and central/halo layers (halo a quarter of the beauty).
core::Image sphereRender(int size) {
  core::Image image(size, size, {"R", "G", "B", "A", "N.x", "N.y", "N.z", "Z", "central.R",
                                 "central.G", "central.B", "halo.R", "halo.G", "halo.B"});
  const double c = 0.5 * (size - 1), radius = 0.4 * size;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = (x - c) / radius, v = (c - y) / radius, r2 = u * u + v * v;
      if (r2 >= 1) continue;
      const double nz = std::sqrt(1 - r2);
      const float radiance = float(0.2 + 0.6 * nz);
      for (const char* ch : {"R", "G", "B"}) image.at(image.channelIndex(ch), x, y) = radiance;
      for (const char* ch : {"central.R", "central.G", "central.B"})
        image.at(image.channelIndex(ch), x, y) = 0.75f * radiance;
      for (const char* ch : {"halo.R", "halo.G", "halo.B"})
        image.at(image.channelIndex(ch), x, y) = 0.25f * radiance;
      image.at(image.channelIndex("A"), x, y) = 1;
      image.at(image.channelIndex("N.x"), x, y) = float(u);
      image.at(image.channelIndex("N.y"), x, y) = float(v);
      image.at(image.channelIndex("N.z"), x, y) = float(nz);
      image.at(image.channelIndex("Z"), x, y) = float(5 - nz);
    }
  return image;
}

p::ManipulationSpec haloGain(double gain) {
  p::ManipulationSpec m;
  m.kind = p::ManipulationKind::HaloGain;
  m.haloGain.gain = gain;
  return m;
}

p::ManipulationSpec surfaceFlow(p::SurfaceFlowOperator op, double magnitude) {
  p::ManipulationSpec m;
  m.kind = p::ManipulationKind::SurfaceFlow;
  m.surfaceFlow.op = op;
  m.surfaceFlow.gamma = magnitude;
  m.surfaceFlow.alpha = magnitude;
  m.surfaceFlow.patternScale = 0.25;
  return m;
}

std::string errorCode(const core::Image& image, const p::ManipulationSpec& m) {
  try {
    stimuli::applyManipulations(image, {m});
  } catch (const core::Error& e) {
    return e.code();
  }
  return "";
}

}  // namespace

TEST_CASE("halo gain recombines the central and halo layers", "[stimuli][manipulations]") {
  core::Image image = sphereRender(32);
  for (double gain : {0.0, 1.0, 3.0}) {
    core::Image out = stimuli::applyManipulations(image, {haloGain(gain)});
    INFO("gain " << gain);
    for (std::size_t i = 0; i < image.pixelCount(); ++i) {
      const float central = image.channel("central.R")[i], halo = image.channel("halo.R")[i];
      REQUIRE(out.channel("R")[i] == Approx(central + gain * halo).margin(1e-6));
    }
  }
  core::Image plain = image.selectChannels({"R", "G", "B", "A"});
  CHECK(errorCode(plain, haloGain(2)) == "halo-gain.missing-layers");
}

TEST_CASE("the surface-flow noise pattern is seeded, spans [0, 1] and tiles",
          "[stimuli][manipulations]") {
  core::Image a = stimuli::surfaceFlowNoise(64, 48, 0.125, 11);
  core::Image b = stimuli::surfaceFlowNoise(64, 48, 0.125, 11);
  core::Image c = stimuli::surfaceFlowNoise(64, 48, 0.125, 12);
  auto ra = a.channel("R");
  CHECK(std::equal(ra.begin(), ra.end(), b.channel("R").begin()));
  CHECK_FALSE(std::equal(ra.begin(), ra.end(), c.channel("R").begin()));
  CHECK(*std::min_element(ra.begin(), ra.end()) == 0.0f);
  CHECK(*std::max_element(ra.begin(), ra.end()) == 1.0f);
  // Across the wrap seam the pattern changes no more than between neighbouring columns inside.
  double seam = 0, inside = 0;
  for (int y = 0; y < 48; ++y) {
    seam += std::abs(a.at(0, 0, y) - a.at(0, 63, y));
    inside += std::abs(a.at(0, 32, y) - a.at(0, 31, y));
  }
  CHECK(seam < 3 * inside + 1e-3);
  CHECK(seam < 0.1 * 48);
}

TEST_CASE("surface flows deform a pattern over the object and leave the rest alone",
          "[stimuli][manipulations]") {
  core::Image image = sphereRender(48);
  for (auto op : {p::SurfaceFlowOperator::FirstOrder, p::SurfaceFlowOperator::SecondOrder}) {
    INFO(p::toString(op));
    core::Image identity = stimuli::applyManipulations(image, {surfaceFlow(op, 0.0)}, 5);
    core::Image deformed = stimuli::applyManipulations(image, {surfaceFlow(op, 4.0)}, 5);
    core::Image pattern =
        stimuli::surfaceFlowNoise(48, 48, 0.25, core::deriveSeed(5, "surface-flow/pattern"));
    // Magnitude 0: the pattern itself, scaled to the object's mean luminance, on the object.
    double objectMean = 0, patternMean = 0, n = 0;
    for (std::size_t i = 0; i < image.pixelCount(); ++i) {
      patternMean += pattern.channel("R")[i];
      if (image.channel("A")[i] > 0) {
        objectMean += image.channel("R")[i];
        n += 1;
      }
    }
    const double scale = (objectMean / n) / (patternMean / double(image.pixelCount()));
    int changed = 0;
    for (std::size_t i = 0; i < image.pixelCount(); ++i) {
      if (image.channel("A")[i] == 0) {
        REQUIRE(identity.channel("R")[i] == image.channel("R")[i]);
        REQUIRE(deformed.channel("R")[i] == image.channel("R")[i]);
      } else {
        REQUIRE(identity.channel("R")[i] ==
                Approx(scale * pattern.channel("R")[i]).epsilon(1e-3).margin(1e-4));
        if (std::abs(deformed.channel("R")[i] - identity.channel("R")[i]) > 1e-3) ++changed;
      }
    }
    CHECK(changed > int(0.3 * n));
  }
  // External images have no buffers.
  core::Image plain = image.selectChannels({"R", "G", "B", "A"});
  CHECK(errorCode(plain, surfaceFlow(p::SurfaceFlowOperator::FirstOrder, 5)) ==
        "surface-flow.missing-buffer");
  CHECK(errorCode(plain, surfaceFlow(p::SurfaceFlowOperator::SecondOrder, 1)) ==
        "surface-flow.missing-buffer");
}

TEST_CASE("a generated set applies halo gain and surface flows to its renders",
          "[stimuli][manipulations]") {
  test::TempDir dir;
  core::writeFileAtomic(dir / "edits.yaml", R"(apparatus: 1
name: tiny-edits
stimuli:
  space:
    gain: [0, 1, 4]
  material: {model: hazy-gloss, alpha_n: 0.0396, alpha_w: 0.2, k_n: 0.475, k_w: 0.475}
  shape: {kind: sphere}
  lighting: {kind: envmap, envmap: assets/envmaps/studio.exr}
  render: {size: [24, 24], min_spp: 4, max_spp: 4}
  tonemap: {exposure: 1}
  manipulations:
    - {kind: halo-gain, gain: gain}
    - {kind: surface-flow, operator: second-order, alpha: 1, mix: 0.5}
experiment:
  task: rating
  scales:
    - {name: hazy, left: clear, right: hazy}
)");
  auto protocol = protocols::load(dir / "edits.yaml");
  stimuli::GenerateOptions options;
  options.outDir = dir / "set";
  auto report = stimuli::generateSet(protocol, options);
  REQUIRE(report.made == 3);
  stimuli::Manifest manifest = stimuli::readManifest(options.outDir / "manifest.json");
  std::vector<double> halo;
  for (const auto& s : manifest.stimuli) {
    core::Image exr = core::readImage(options.outDir / s.files.at(0).path, false);
    auto h = exr.channel("halo.R");
    double sum = 0;
    for (float v : h) sum += v;
    halo.push_back(sum);
    CHECK(exr.attributes().count("apparatus.surface_flow") == 1);
  }
  // Stimuli are in expansion order: gain 0, 1, 4; they share one render, so the halo scales.
  REQUIRE(halo.size() == 3);
  CHECK(halo[0] == 0.0);
  CHECK(halo[2] == Approx(4 * halo[1]).epsilon(1e-2));
}
