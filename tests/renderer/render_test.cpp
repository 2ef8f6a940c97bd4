// The integrator and film against analytic cases: white furnace, a near-mirror Ward sphere
// that must reproduce the environment lookup, lobe layers that sum to the beauty image,
// thread-count independence, cameras, animation and the adaptive noise target.
#include "renderer/render.hpp"
#include "renderer/shared_scene.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "materials/haze_edit.hpp"
#include "materials/hazy_gloss.hpp"
#include "materials/lambertian.hpp"
#include "materials/ward.hpp"
#include "renderer/embree.hpp"
#include "support/render_fixtures.hpp"
#include "support/run_command.hpp"
#include "support/small_probe.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

using namespace apparatus;
using namespace apparatus::renderer;
using core::Rgb;
using core::Vec3;

namespace {

using test::checkSameImages;
using test::fixedSppSettings;
using test::hazyGloss;
using test::sameBytes;
using test::venicePath;

// A smooth analytic probe, so that pixel footprints and a sharp lobe barely blur it.
Rgb smoothProbe(const Vec3& d) {
  return {1 + 0.5 * d.x + 0.3 * d.y, 1 + 0.3 * d.z, 1 - 0.4 * d.y};
}

std::shared_ptr<const core::Image> smoothProbeImage() {
  auto image = std::make_shared<core::Image>(256, 128, std::vector<std::string>{"R", "G", "B"});
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 256; ++x) {
      Rgb c = smoothProbe(EnvironmentLight::uvToDirection((x + 0.5) / 256, (y + 0.5) / 128));
      for (int k = 0; k < 3; ++k) image->at(k, x, y) = float(c[k]);
    }
  return image;
}

// A small bumpy blob of hazy gloss under Venice, for the adaptive-sampling tests.
Scene glossyBlob() {
  Scene scene;
  scene.shape = BlobShape{1, 0.3, 3, 5};
  scene.material = hazyGloss(0.2, 0.5);
  scene.lighting = EnvironmentMapLight{venicePath(), nullptr, 0, 1};
  return scene;
}

// An albedo-1 Lambertian sphere under a uniform probe: every pixel it covers renders to 1.
Scene whiteFurnaceSphere() {
  Scene scene;
  scene.shape = SphereShape{};
  scene.material = std::make_shared<materials::Lambertian>(Rgb{1, 1, 1});
  scene.lighting = ProceduralLight{EnvironmentPreset::Uniform, 0, 1};
  return scene;
}

}  // namespace

TEST_CASE("white furnace: an albedo-1 Lambertian sphere under uniform light renders to 1",
          "[renderer][render]") {
  const Scene scene = whiteFurnaceSphere();
  RenderSettings s = fixedSppSettings(32, 32);
  Film film = render(scene, s);
  int covered = 0;
  double sum = 0;
  for (std::size_t p = 0; p < film.alpha.size(); ++p) {
    if (film.alpha[p] < 1) continue;
    ++covered;
    for (int c = 0; c < 3; ++c) {
      double v = film.rgb[3 * p + c], sd = std::sqrt(film.variance[3 * p + c]);
      CHECK(std::abs(v - 1) <= 5 * sd + 1e-4);
      sum += v;
    }
  }
  CHECK(covered > 400);
  CHECK(sum / (3 * covered) == Approx(1.0).margin(2e-3));
}

TEST_CASE("white furnace on the blob: concavities and shading normals lose little energy",
          "[renderer][render]") {
  Scene scene;
  scene.shape = BlobShape{3, kMaxBumpiness, 3, 5};
  scene.material = std::make_shared<materials::Lambertian>(Rgb{1, 1, 1});
  scene.lighting = ProceduralLight{EnvironmentPreset::Uniform, 0, 1};
  RenderSettings s = fixedSppSettings(32, 32);
  s.maxDepth = 32;
  Film film = render(scene, s);
  double sum = 0, lowest = 1e9;
  int covered = 0;
  for (std::size_t p = 0; p < film.alpha.size(); ++p) {
    if (film.alpha[p] < 1) continue;
    ++covered;
    sum += film.rgb[3 * p];
    lowest = std::min(lowest, double(film.rgb[3 * p]));
  }
  REQUIRE(covered > 200);
  CHECK(sum / covered == Approx(1.0).margin(0.01));
  CHECK(lowest > 0.9);
}

TEST_CASE("a near-mirror Ward sphere reproduces the environment lookup", "[renderer][render]") {
  for (double rotation : {0.0, 90.0}) {
    Scene scene;
    scene.shape = SphereShape{};
    materials::WardParams ward;
    ward.alphaU = ward.alphaV = 0.01;
    ward.k = 1;
    // The balanced normalisation keeps a sharp lobe's albedo at k for every view (the original
    // one falls off as cos theta_o), so the expected value is the plain lookup.
    ward.variant = materials::WardVariant::Balanced;
    scene.material = std::make_shared<materials::WardLobe>(ward);
    scene.lighting = EnvironmentMapLight{"smooth probe", smoothProbeImage(), rotation, 1};
    scene.camera.framing = 1.0;
    RenderSettings s = fixedSppSettings(48, 16);
    s.filter = PixelFilter::Box;
    Film film = render(scene, s);
    Mat3 worldToMap = rotationY(rotation).transposed();
    int checked = 0, outside = 0;
    double meanError = 0;
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        // Orthographic view from +z: the pixel centre sees the sphere point n.
        double sx = (2 * (x + 0.5) / s.width - 1), sy = (1 - 2 * (y + 0.5) / s.height);
        double r2 = sx * sx + sy * sy;
        if (r2 > 0.75) continue;  // keep views within 60 degrees of the normal
        Vec3 n{sx, sy, std::sqrt(1 - r2)}, d{0, 0, -1};
        Vec3 reflected = d - n * (2 * dot(d, n));
        Rgb expected = smoothProbe(worldToMap * reflected);
        std::size_t p = std::size_t(y) * s.width + x;
        for (int c = 0; c < 3; ++c) {
          double error = film.rgb[3 * p + c] - expected[c];
          meanError += error / expected[c] / 3;
          // Within 1 % plus four standard errors (a sample far in the lobe's tail has a small
          // MIS weight; the light sample that makes up for it is rare, so pixels are noisy).
          outside += std::abs(error) > 0.01 * expected[c] + 4 * std::sqrt(film.variance[3 * p + c]);
        }
        ++checked;
      }
    CAPTURE(rotation);
    CHECK(checked > 1000);
    CHECK(outside == 0);
    CHECK(std::abs(meanError / checked) < 2e-3);
  }
}

TEST_CASE("lobe layers sum to the beauty image", "[renderer][render][layers]") {
  Scene scene;
  scene.shape = BlobShape{2, 0.3, 3, 5};
  scene.material = hazyGloss(0.2, 0.5);
  scene.lighting = EnvironmentMapLight{venicePath(), nullptr, 30, 1};
  RenderSettings s = fixedSppSettings(32, 8);
  s.background = Background::Environment;
  Film film = render(scene, s);
  REQUIRE(film.layerSets.size() == 2);
  REQUIRE(film.layerSets[0] == std::vector<std::string>{"narrow", "wide"});
  REQUIRE(film.layerSets[1] == std::vector<std::string>{"central", "halo"});
  const FilmLayer* background = film.layer("background");
  REQUIRE(background);
  double lobeEnergy[4] = {0, 0, 0, 0};
  for (const auto& set : film.layerSets) {
    std::vector<const FilmLayer*> layers;
    for (const auto& name : set) layers.push_back(film.layer(name));
    for (std::size_t i = 0; i < film.rgb.size(); ++i) {
      double sum = background->rgb[i];
      for (const FilmLayer* l : layers) sum += l->rgb[i];
      REQUIRE(sum == Approx(film.rgb[i]).epsilon(1e-5).margin(1e-6));
    }
  }
  for (std::size_t i = 0; i < film.rgb.size(); ++i)
    for (int k = 0; k < 4; ++k)
      lobeEnergy[k] +=
          film.layer(std::vector<std::string>{"narrow", "wide", "central", "halo"}[k])->rgb[i];
  for (double e : lobeEnergy) CHECK(e > 0);  // every layer carries light

  // The haze edit's single set {central, halo} sums to its own beauty image too.
  materials::HazyGlossParams edited;
  edited.alphaW = 0.2;
  edited.kN = 0.95 / 6;
  edited.kW = 0.95 * 5 / 6;
  Scene editScene = scene;
  editScene.material = std::make_shared<materials::HazeEdit>(edited, 2.0);
  Film edit = render(editScene, s);
  REQUIRE(edit.layerSets.size() == 1);
  for (std::size_t i = 0; i < edit.rgb.size(); ++i)
    REQUIRE(edit.layer("central")->rgb[i] + edit.layer("halo")->rgb[i] +
                edit.layer("background")->rgb[i] ==
            Approx(edit.rgb[i]).epsilon(1e-5).margin(1e-6));

  // Transparent background: the object's layers alone sum to the beauty image.
  s.background = Background::Transparent;
  Film bare = render(scene, s);
  CHECK(bare.layer("background") == nullptr);
  for (std::size_t i = 0; i < bare.rgb.size(); ++i)
    REQUIRE(bare.layer("central")->rgb[i] + bare.layer("halo")->rgb[i] ==
            Approx(bare.rgb[i]).epsilon(1e-5).margin(1e-6));
}

TEST_CASE("renders are byte-identical with 1 and 2 threads", "[renderer][render][determinism]") {
  Scene scene;
  scene.shape = BlobShape{4, 0.35, 3, 5};
  scene.material = hazyGloss(0.1417, 0.5);
  scene.lighting = EnvironmentMapLight{venicePath(), nullptr, 0, 1};
  scene.animation = RockAnimation{20, 48};
  scene.frame = 7;
  RenderSettings s;
  s.width = s.height = 40;
  s.minSpp = 8;
  s.maxSpp = 64;
  s.noiseTarget = 1.0;
  s.tileSize = 8;
  s.threads = 1;
  Film one = render(scene, s);
  s.threads = 2;
  Film two = render(scene, s);
  checkSameImages(one, two);
  CHECK(one.stats.rays == two.stats.rays);
  CHECK(one.stats.sppMax > one.stats.sppMin);  // the adaptive path was exercised
  // A different seed gives different noise.
  s.seed = 2;
  Film other = render(scene, s);
  CHECK_FALSE(sameBytes(one.rgb, other.rgb));
}

TEST_CASE("skipping the rays that leave through clear sides changes no pixel",
          "[renderer][render][determinism]") {
  // The integrator leaves untraced the shadow and continuation rays that leave a triangle of
  // the object's convex hull (they would miss); a render with them traced is the same to the
  // byte, with fewer rays counted. Small frames do not prepare the clear sides on their own.
  Scene scene;
  scene.shape = BlobShape{5, 0.25, 3, 5};
  scene.material = hazyGloss(0.12, 0.5);
  scene.lighting = EnvironmentMapLight{venicePath(), nullptr, 30, 1};
  RenderSettings s = fixedSppSettings(48, 8);
  Renderer traced(scene);
  clearSharedScenes();  // the second renderer builds a geometry of its own
  Renderer skipped(scene);
  REQUIRE(&traced.geometry() != &skipped.geometry());
  skipped.geometry().prepareClearSides();
  Film a = traced.renderFrame(0, s), b = skipped.renderFrame(0, s);
  checkSameImages(a, b);
  CHECK(b.stats.rays < a.stats.rays * 0.8);
  CHECK(b.stats.samples == a.stats.samples);
}

TEST_CASE("cameras frame the unit sphere and write normals and depth",
          "[renderer][render][camera]") {
  Scene scene;
  scene.shape = SphereShape{};
  scene.material = std::make_shared<materials::Lambertian>(Rgb{0.5, 0.5, 0.5});
  scene.lighting = ProceduralLight{EnvironmentPreset::Uniform, 0, 1};
  for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
    scene.camera.projection = projection;
    scene.camera.framing = 1.0;
    scene.camera.fovDeg = 40;
    RenderSettings s = fixedSppSettings(64, 4);
    Film film = render(scene, s);
    double coverage = 0;
    for (float a : film.alpha) coverage += a;
    CAPTURE(int(projection));
    // A sphere of radius `framing` just fills the view's height: pi/4 of a square image.
    CHECK(coverage / film.alpha.size() == Approx(core::kPi / 4).epsilon(0.01));
    // The centre pixel faces the camera.
    std::size_t centre = std::size_t(32) * 64 + 32;
    CHECK(film.normal[3 * centre + 2] > 0.99);
    if (projection == Projection::Orthographic)
      CHECK(film.depth[centre] == Approx(kOrthoDistance - 1).epsilon(1e-3));
    else
      CHECK(film.depth[centre] == Approx(1 / std::sin(20 * core::kPi / 180) - 1).epsilon(1e-3));
  }
  // Orthographic normals at a pixel right of centre point right (camera-space +x).
  scene.camera.projection = Projection::Orthographic;
  Film film = render(scene, fixedSppSettings(64, 4));
  std::size_t right = std::size_t(32) * 64 + 56;
  CHECK(film.normal[3 * right] > 0.6);
  CHECK(std::abs(film.normal[3 * right + 1]) < 0.1);
}

TEST_CASE("animation: a turntable frame equals the same yaw as a static pose",
          "[renderer][render]") {
  CHECK(animationAngleDeg(RockAnimation{20, 48}, 12) == Approx(20));
  CHECK(animationAngleDeg(RockAnimation{20, 48}, 36) == Approx(-20));
  CHECK(animationAngleDeg(TurntableAnimation{8}, 2) == Approx(90));
  CHECK(animationFrameCount(StillAnimation{}) == 1);

  Scene turning;
  turning.shape = BlobShape{6, 0.4, 2, 4};
  turning.material = std::make_shared<materials::Lambertian>(Rgb{0.7, 0.7, 0.7});
  turning.lighting = ProceduralLight{EnvironmentPreset::Studio, 0, 1};
  turning.animation = TurntableAnimation{4};
  turning.frame = 1;
  Scene posed = turning;
  posed.animation = StillAnimation{};
  posed.frame = 0;
  posed.pose.yawDeg = 90;
  RenderSettings s = fixedSppSettings(32, 32);
  Film a = render(turning, s), b = render(posed, s);
  double diff = 0, var = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    double d = a.rgb[i] - b.rgb[i];
    diff += d * d;
    var += a.variance[i] + b.variance[i];
  }
  CHECK(diff / var < 2.0);  // the same image up to noise
  // The silhouettes match, and differ from the unturned object's.
  Scene still = posed;
  still.pose.yawDeg = 0;
  Film c = render(still, s);
  double alphaTurned = 0, alphaStill = 0;
  for (std::size_t i = 0; i < a.alpha.size(); ++i) {
    alphaTurned += std::abs(a.alpha[i] - b.alpha[i]);
    alphaStill += std::abs(a.alpha[i] - c.alpha[i]);
  }
  CAPTURE(alphaTurned, alphaStill);
  CHECK(alphaStill > 10);
  CHECK(alphaTurned < 0.2 * alphaStill);
}

TEST_CASE("animation: a rock's frames of one pose are one render, to the byte",
          "[renderer][render]") {
  // amplitude sin(2 pi f / N) is the same for f and N/2 - f (mod N).
  const RockAnimation rock{20, 48};
  auto distinctPoseCount = [](const Animation& a) {
    int count = 0;
    for (int f = 0; f < animationFrameCount(a); ++f) count += poseFrame(a, f) == f;
    return count;
  };
  CHECK(poseFrame(rock, 1) == 1);
  CHECK(poseFrame(rock, 23) == 1);
  CHECK(poseFrame(rock, 24) == 0);
  CHECK(poseFrame(rock, 12) == 12);
  CHECK(poseFrame(rock, 47) == 25);
  CHECK(poseFrame(rock, 36) == 36);
  CHECK(distinctPoseCount(rock) == 25);
  for (int f = 0; f < 48; ++f) {
    INFO("frame " << f);
    const int p = poseFrame(rock, f);
    CHECK(p <= f);
    CHECK(poseFrame(rock, p) == p);
    CHECK(animationAngleDeg(rock, f) == animationAngleDeg(rock, p));
    // Frames of different poses turn the object differently.
    for (int g = 0; g < f; ++g)
      if (poseFrame(rock, g) != p) CHECK(animationAngleDeg(rock, g) != animationAngleDeg(rock, f));
  }
  CHECK(distinctPoseCount(RockAnimation{20, 7}) == 7);  // odd: no frame repeats another
  CHECK(poseFrame(RockAnimation{20, 7}, 3) == 3);
  CHECK(distinctPoseCount(TurntableAnimation{48}) == 48);
  CHECK(poseFrame(rock, 60) == 60);  // outside the cycle: left alone

  Scene scene;
  scene.shape = BlobShape{6, 0.4, 2, 4};
  scene.material = std::make_shared<materials::Lambertian>(Rgb{0.7, 0.7, 0.7});
  scene.lighting = ProceduralLight{EnvironmentPreset::Studio, 0, 1};
  scene.animation = RockAnimation{30, 8};
  Renderer renderer(scene);
  RenderSettings s = fixedSppSettings(24, 8);
  Film f1 = renderer.renderFrame(1, s), f3 = renderer.renderFrame(3, s),
       f2 = renderer.renderFrame(2, s);
  CHECK(f1.rgb == f3.rgb);
  CHECK(f1.alpha == f3.alpha);
  CHECK(f1.rgb != f2.rgb);
}

TEST_CASE("adaptive sampling reaches the noise target and its noise estimate is honest",
          "[renderer][render][adaptive]") {
  const Scene scene = glossyBlob();
  RenderSettings s;
  s.width = s.height = 16;
  s.noiseTarget = 2.0;
  s.minSpp = 16;
  s.maxSpp = 4096;
  s.threads = 2;
  Film film = render(scene, s);

  // Every pixel reached the target or its maximum sample count.
  for (std::size_t p = 0; p < film.noise.size(); ++p)
    CHECK((film.noise[p] <= 2.0 || film.spp[p] == 4096u));
  CHECK(film.stats.convergedFraction > 0.8);
  CHECK(film.stats.sppMax > 16);

  // Pixels that only their noise holds back go from 16b samples towards 32b in steps of 4b and
  // stop at the first that meets the target; pixels whose coverage varies keep doubling.
  int stepped = 0;
  for (std::size_t p = 0; p < film.spp.size(); ++p) {
    std::uint32_t n = film.spp[p], b = 1;
    while (n % (2 * b) == 0 && n / (2 * b) >= 16) b *= 2;
    const std::uint32_t k = n / b;
    CAPTURE(p, n, film.alpha[p]);
    CHECK((k == 16 || k == 20 || k == 24 || k == 28));
    if (k != 16) {
      ++stepped;
      CHECK(film.noise[p] <= 2.0);
      CHECK(film.alpha[p] == 1.0f);
    }
  }
  CHECK(stepped > 10);

  // The spread of the display values over independent renders vs the reported noise: the
  // estimate is honest for independent samples (i.i.d. variance) and for scrambled Sobol
  // points (spread of block means; the i.i.d. variance would over-estimate it about 2x).
  auto spreadOverReported = [&](SamplerKind kind) {
    s.sampler = kind;
    const int runs = 5;
    std::vector<std::vector<double>> code(runs);
    double reported = 0;
    for (int r = 0; r < runs; ++r) {
      s.seed = 100 + r;
      Film f = render(scene, s);
      for (std::size_t i = 0; i < f.rgb.size(); ++i) {
        code[r].push_back(255 * s.display.apply(f.rgb[i]));
        reported += double(f.noise[i / 3]) * f.noise[i / 3] / runs;
      }
    }
    double spread = 0;
    for (std::size_t i = 0; i < code[0].size(); ++i) {
      double mean = 0, sq = 0;
      for (int r = 0; r < runs; ++r) mean += code[r][i] / runs;
      for (int r = 0; r < runs; ++r) sq += (code[r][i] - mean) * (code[r][i] - mean);
      spread += sq / (runs - 1);
    }
    return std::sqrt(spread / reported);
  };
  double independent = spreadOverReported(SamplerKind::Independent);
  double sobol = spreadOverReported(SamplerKind::Sobol);
  CAPTURE(independent, sobol);
  CHECK(independent > 0.6);
  CHECK(independent < 1.5);
  CHECK(sobol > 0.5);
  CHECK(sobol < 1.3);
}

TEST_CASE("noise is measured on the pixel as shown over the background",
          "[renderer][render][adaptive]") {
  // A black object: every sample is 0, hit or miss. Over black nothing varies; over grey the
  // misses show the grey and the hits black, so only pixels the object covers in part vary.
  Scene black;
  black.shape = SphereShape{};
  black.material = std::make_shared<materials::Lambertian>(Rgb{0, 0, 0});
  RenderSettings s = fixedSppSettings(24, 64);
  s.shownOver = 0;
  Film overBlack = render(black, s);
  for (float n : overBlack.noise) CHECK(n == 0);
  s.shownOver = 0.5;
  Film overGrey = render(black, s);
  int partial = 0;
  for (std::size_t p = 0; p < overGrey.noise.size(); ++p) {
    const float a = overGrey.alpha[p];
    if (a > 0 && a < 1) {
      ++partial;
      CHECK(overGrey.noise[p] > 0);
    } else {
      CHECK(overGrey.noise[p] == 0);
    }
  }
  CHECK(partial > 20);
  CHECK(sameBytes(overBlack.rgb, overGrey.rgb));  // what is measured changes, not the image

  // A glossy blob under the probe, adaptively sampled over black and over grey: a pixel whose
  // every sample hit the object is the same either way (its samples, count and noise); the
  // object's edge takes fewer samples over grey, where coverage shows less.
  const Scene blob = glossyBlob();
  RenderSettings a;
  a.width = a.height = 24;
  a.noiseTarget = 1.0;
  a.minSpp = 16;
  a.maxSpp = 1024;
  a.threads = 2;
  a.shownOver = 0;
  Film darkFilm = render(blob, a);
  a.shownOver = 0.5;
  Film greyFilm = render(blob, a);
  double edgeSamplesDark = 0, edgeSamplesGrey = 0;
  int full = 0;
  for (std::size_t p = 0; p < darkFilm.alpha.size(); ++p) {
    if (darkFilm.alpha[p] == 1 && greyFilm.alpha[p] == 1) {
      ++full;
      CHECK(darkFilm.spp[p] == greyFilm.spp[p]);
      CHECK(darkFilm.noise[p] == greyFilm.noise[p]);
      for (int c = 0; c < 3; ++c) CHECK(darkFilm.rgb[3 * p + c] == greyFilm.rgb[3 * p + c]);
    } else if (darkFilm.alpha[p] > 0 || greyFilm.alpha[p] > 0) {
      edgeSamplesDark += darkFilm.spp[p];
      edgeSamplesGrey += greyFilm.spp[p];
    }
  }
  CAPTURE(full, edgeSamplesDark, edgeSamplesGrey);
  CHECK(full > 100);
  CHECK(edgeSamplesGrey < edgeSamplesDark);

  // The estimate is honest where coverage varies: the spread of the shown display values over
  // independent renders against the reported noise, at the object's edge.
  RenderSettings f = fixedSppSettings(24, 256);
  f.shownOver = 0.5;
  const double under = f.display.inverse(f.shownOver);
  const int runs = 6;
  std::vector<std::vector<double>> code(runs);
  std::vector<std::size_t> edge;
  double reported = 0;
  for (int r = 0; r < runs; ++r) {
    f.seed = 200 + r;
    Film film = render(blob, f);
    if (r == 0)
      for (std::size_t p = 0; p < film.alpha.size(); ++p)
        if (film.alpha[p] > 0.05 && film.alpha[p] < 0.95) edge.push_back(p);
    for (std::size_t p : edge) {
      for (int c = 0; c < 3; ++c)
        code[r].push_back(255 * f.display.apply(film.rgb[3 * p + c] + (1 - film.alpha[p]) * under));
      reported += double(film.noise[p]) * film.noise[p] / runs;
    }
  }
  REQUIRE(edge.size() > 20);
  double spread = 0;
  for (std::size_t i = 0; i < code[0].size(); ++i) {
    double mean = 0, sq = 0;
    for (int r = 0; r < runs; ++r) mean += code[r][i] / runs;
    for (int r = 0; r < runs; ++r) sq += (code[r][i] - mean) * (code[r][i] - mean);
    spread += sq / (runs - 1);
  }
  // reported is the worst channel's, summed over pixels; spread sums all three channels.
  const double ratio = std::sqrt(spread / 3 / reported);
  CAPTURE(edge.size(), ratio);
  CHECK(ratio > 0.4);
  CHECK(ratio < 1.3);
}

TEST_CASE("a silhouette pixel's coverage from camera rays alone is unbiased and its noise honest",
          "[renderer][render][adaptive]") {
  // A black sphere over grey: a pixel's only noise is its coverage's. With at most 256 samples
  // a pixel by the silhouette misses a target of 0.4 code values on its samples alone; the
  // camera rays it then traces alone must bring it there, unbiased and with honest noise.
  Scene black;
  black.shape = SphereShape{};
  black.material = std::make_shared<materials::Lambertian>(Rgb{0, 0, 0});
  const int size = 32;
  RenderSettings f = fixedSppSettings(size, 4096);
  f.shownOver = 0.5;
  const Film reference = render(black, f);
  RenderSettings plain = fixedSppSettings(size, 256);
  plain.shownOver = 0.5;
  const Film samplesAlone = render(black, plain);
  const double under = f.display.inverse(f.shownOver);
  auto shown = [&](const Film& film, std::size_t p) {
    return 255 * f.display.apply(film.rgb[3 * p] + (1 - film.alpha[p]) * under);
  };
  std::vector<std::size_t> edge;
  int missedAlone = 0;
  for (std::size_t p = 0; p < reference.alpha.size(); ++p)
    if (reference.alpha[p] > 0.05 && reference.alpha[p] < 0.95) {
      edge.push_back(p);
      missedAlone += samplesAlone.noise[p] > 0.4;
    }
  REQUIRE(edge.size() > 40);
  CHECK(missedAlone > int(edge.size()) / 4);

  RenderSettings a;
  a.width = a.height = size;
  a.noiseTarget = 0.4;
  a.minSpp = 16;
  a.maxSpp = 1024;  // so up to 16,384 camera rays; the samples stop at the edge's 256
  a.threads = 2;
  a.shownOver = 0.5;
  const int runs = 8;
  std::vector<double> mean(edge.size(), 0.0), meanSq(edge.size(), 0.0);
  double reported = 0;
  int unconverged = 0;
  for (int r = 0; r < runs; ++r) {
    a.seed = 300 + r;
    Film film = render(black, a);
    for (std::size_t i = 0; i < edge.size(); ++i) {
      const std::size_t p = edge[i];
      const double v = shown(film, p);
      mean[i] += v / runs;
      meanSq[i] += v * v / runs;
      reported += double(film.noise[p]) * film.noise[p];
      unconverged += film.noise[p] > a.noiseTarget;
      CHECK(film.spp[p] <= 256);
      CHECK(film.rgb[3 * p] == 0);  // premultiplied black stays black
    }
  }
  double spread = 0;
  int far = 0;
  for (std::size_t i = 0; i < edge.size(); ++i) {
    const double var = (meanSq[i] - mean[i] * mean[i]) * runs / (runs - 1);
    spread += var;
    const double sd = std::sqrt(std::max(var, 1e-6) / runs +
                                double(reference.noise[edge[i]]) * reference.noise[edge[i]]);
    far += std::abs(mean[i] - shown(reference, edge[i])) > 4 * sd;
  }
  const double ratio = std::sqrt(spread / (reported / runs));
  CAPTURE(edge.size(), missedAlone, unconverged, ratio, far);
  CHECK(unconverged == 0);
  CHECK(ratio > 0.5);
  CHECK(ratio < 1.5);
  CHECK(far <= int(edge.size()) / 50);
}

TEST_CASE("display transform inverse finds the radiance of a display value", "[renderer][render]") {
  for (ToneOperator tone : {ToneOperator::Clip, ToneOperator::Reinhard, ToneOperator::Filmic})
    for (TransferCurve curve : {TransferCurve::Linear, TransferCurve::Srgb}) {
      DisplayTransform t{0.93, tone, curve};
      CHECK(t.inverse(0) == 0);
      for (double v : {0.01, 0.2, 0.5, 0.9})
        CHECK(t.apply(t.inverse(v)) == Approx(v).margin(1e-9));
    }
  DisplayTransform srgb{2.0, ToneOperator::Clip, TransferCurve::Srgb};
  CHECK(srgb.inverse(0.5) == Approx(0.21404 / 2).epsilon(1e-4));
}

TEST_CASE("display transform slopes match finite differences", "[renderer][render]") {
  for (ToneOperator tone : {ToneOperator::Clip, ToneOperator::Reinhard, ToneOperator::Filmic})
    for (TransferCurve curve : {TransferCurve::Linear, TransferCurve::Srgb}) {
      DisplayTransform t{1.7, tone, curve};
      for (double x : {0.0005, 0.01, 0.1, 0.3, 0.55}) {
        double h = 1e-7;
        CHECK(t.slope(x) == Approx((t.apply(x + h) - t.apply(x - h)) / (2 * h)).epsilon(1e-4));
      }
      CHECK(t.apply(1e6) == Approx(1.0).margin(1e-2));
    }
  DisplayTransform clip{1, ToneOperator::Clip, TransferCurve::Linear};
  CHECK(clip.slope(2.0) == 0);
}

TEST_CASE("bad scenes and settings are errors", "[renderer][render]") {
  Scene scene;
  scene.shape = SphereShape{};
  CHECK_THROWS_AS(Renderer(scene), core::Error);  // no material
  scene.material = std::make_shared<materials::Lambertian>(Rgb{0.5, 0.5, 0.5});
  scene.lighting = EnvironmentMapLight{"/nonexistent/probe.exr", nullptr, 0, 1};
  try {
    Renderer r(scene);
    FAIL("no error");
  } catch (const core::Error& e) {
    CHECK(e.code() == "renderer.environment");
    CHECK(e.location().file == "/nonexistent/probe.exr");
  }
  scene.lighting = ProceduralLight{};
  scene.shape = MeshShape{"/nonexistent/mesh.obj", true};
  CHECK_THROWS_AS(Renderer(scene), core::Error);
  scene.shape = SphereShape{};
  Renderer r(scene);
  RenderSettings s;
  s.width = 0;
  CHECK_THROWS_AS(r.renderFrame(0, s), core::Error);
  s.width = 8;
  s.maxSpp = 0;
  CHECK_THROWS_AS(r.renderFrame(0, s), core::Error);
}

TEST_CASE("Embree errors become core::Error with Embree's message", "[renderer][embree]") {
  auto device = std::make_shared<EmbreeDevice>("tri_accel=nonsense");
  EmbreeScene scene(device);
  core::Vec3f p[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  Triangle t{0, 1, 2};
  scene.addTriangles({p, 3}, {&t, 1});
  try {
    scene.commit();
    FAIL("no error");
  } catch (const core::Error& e) {
    CHECK(e.code() == "renderer.embree");
    CHECK(e.message().find("acceleration structure") != std::string::npos);
  }
  CHECK_THROWS_AS(EmbreeDevice("threads=abc"), core::Error);
}

namespace {

// Two renders of one frame over the pixels both cover fully, per channel: the sum of the
// squared differences in units of their added variances, how many lie beyond 5 of them, and
// each render's summed radiance and variance.
struct ObjectComparison {
  int object = 0, far = 0;
  double zSq = 0, sumA = 0, sumB = 0, varA = 0, varB = 0;
};

ObjectComparison compareObjects(const Film& a, const Film& b) {
  ObjectComparison out;
  for (std::size_t p = 0; p < a.alpha.size(); ++p) {
    if (a.alpha[p] < 1 || b.alpha[p] < 1) continue;
    ++out.object;
    for (int c = 0; c < 3; ++c) {
      const std::size_t i = 3 * p + std::size_t(c);
      const double d = double(a.rgb[i]) - b.rgb[i];
      const double v = double(a.variance[i]) + b.variance[i];
      out.zSq += v > 0 ? d * d / v : 0;
      out.far += v > 0 && d * d > 25 * v;
      out.sumA += a.rgb[i];
      out.sumB += b.rgb[i];
      out.varA += a.variance[i];
      out.varB += b.variance[i];
    }
  }
  return out;
}

// A render with the probe table against one without: per object pixel and channel within the
// two noise estimates, the same summed radiance, and far less noise with the table.
void checkSameMeanLessNoise(const Film& plain, const Film& table, int minObject) {
  const ObjectComparison c = compareObjects(plain, table);
  REQUIRE(c.object > minObject);
  const double meanZSq = c.zSq / (3.0 * c.object);
  INFO("object pixels " << c.object << ", mean z^2 " << meanZSq << ", |z| > 5 in " << c.far
                        << ", radiance " << c.sumA << " vs " << c.sumB << ", variance " << c.varA
                        << " vs " << c.varB);
  CHECK(meanZSq > 0.25);  // the block estimate is honest to about a factor of 2
  CHECK(meanZSq < 2.0);
  CHECK(c.far < 3 * c.object / 1000 + 2);
  CHECK(c.sumB == Approx(c.sumA).epsilon(3e-3));
  CHECK(c.varB < 0.2 * c.varA);
}

}  // namespace

TEST_CASE("the probe reflection table changes the noise of a render, not its mean",
          "[renderer][render][probe-table]") {
  // The same orthographic hazy-gloss blob, with and without the first bounce's control
  // variate, at a fixed sample count: per pixel the two agree within their estimated noise,
  // and the one with the table is far less noisy where the object is.
  Scene scene;
  scene.shape = BlobShape{3, 0.25, 3, 5};
  scene.material = hazyGloss(0.2, 1.0 / 6);
  // Venice at an eighth of its size: the table's set-up scales with the probe's texels.
  scene.lighting = EnvironmentMapLight{"venice / 8", testing::smallProbe("venice", 8), 0, 1};
  scene.camera.framing = 1.2;
  RenderSettings s = fixedSppSettings(40, 256);
  s.probeTable = ProbeTable::Off;
  Renderer renderer(scene);
  REQUIRE_FALSE(renderer.usesProbeTable(s));
  Film plain = renderer.renderFrame(0, s);
  s.probeTable = ProbeTable::On;
  REQUIRE(renderer.usesProbeTable(s));
  Film table = renderer.renderFrame(0, s);
  s.probeTable = ProbeTable::Auto;
  CHECK_FALSE(renderer.usesProbeTable(s));  // 40 x 40 x 256 samples: too few for the set-up
  // Auto's bar is a first pass of 2^20 camera samples (256^2 at 16 spp), whatever the noise
  // target makes of the rest.
  RenderSettings look = fixedSppSettings(256, 16);
  CHECK(renderer.usesProbeTable(look));
  look.height = 255;
  CHECK_FALSE(renderer.usesProbeTable(look));
  look.height = 256;
  look.noiseTarget = 0.5;
  look.minSpp = 8;  // a first pass of 16 samples: kBlocks
  look.maxSpp = 1024;
  CHECK(renderer.usesProbeTable(look));

  checkSameMeanLessNoise(plain, table, 500);
}

TEST_CASE(
    "with the probe table, a first pass on clear sides shares its light samples and the mean is "
    "unchanged",
    "[renderer][render][probe-table]") {
  // At 64^2 and 256 spp the first pass traces enough camera samples per triangle for the
  // clear sides, and with the table and a noise target a first vertex on a clear side draws a
  // light sample in a quarter of its first pass's samples (here all 256 are the first pass:
  // minSpp = maxSpp), weighted by that share. Against the full estimator without the table:
  // per pixel within the two noise estimates, the same summed radiance, far less noise.
  Scene scene;
  scene.shape = BlobShape{3, 0.25, 3, 5};
  scene.material = hazyGloss(0.0833, 5.0 / 6);  // the study's sharpest corner
  scene.lighting = EnvironmentMapLight{"venice / 8", testing::smallProbe("venice", 8), 0, 1};
  scene.camera.framing = 1.2;
  RenderSettings s = fixedSppSettings(64, 256);
  Renderer renderer(scene);
  REQUIRE(double(s.width) * s.height * s.minSpp >= 32.0 * renderer.geometry().triangleCount());
  s.probeTable = ProbeTable::Off;
  Film plain = renderer.renderFrame(0, s);
  s.probeTable = ProbeTable::On;
  s.noiseTarget = 0.5;  // adaptive, but minSpp = maxSpp: one pass of 256
  Film table = renderer.renderFrame(0, s);
  for (std::uint32_t n : table.spp) REQUIRE(n == 256u);
  // Without a noise target the same frame takes every light sample: other bytes, and an
  // object total within 4 standard errors of the shared one's (the two use the same BSDF
  // samples, so their difference varies less than the two errors added; measured: 0.01 apart
  // in 1905, with a standard error of 0.07).
  s.noiseTarget = 0;
  Film full = renderer.renderFrame(0, s);
  CHECK_FALSE(full.rgb == table.rgb);
  {
    const ObjectComparison every = compareObjects(full, table);
    const double error = std::sqrt(every.varA + every.varB);
    INFO("object total with every light sample " << every.sumA << ", with the share "
                                                 << every.sumB << ", standard error " << error);
    CHECK(std::abs(every.sumA - every.sumB) < 4 * error);
  }

  checkSameMeanLessNoise(plain, table, 1000);

  // The rule decides, not what an earlier frame prepared: a frame too small for the clear
  // sides renders the same bytes after this one as in a renderer of its own.
  RenderSettings small = fixedSppSettings(24, 16);
  small.probeTable = ProbeTable::On;
  small.noiseTarget = 0.5;
  REQUIRE(double(small.width) * small.height * small.minSpp <
          32.0 * renderer.geometry().triangleCount());
  checkSameImages(renderer.renderFrame(0, small), Renderer(scene).renderFrame(0, small));
}

TEST_CASE("with the probe table, layers still sum to the beauty image and threads do not matter",
          "[renderer][render][probe-table][layers][determinism]") {
  Scene scene;
  scene.shape = BlobShape{2, 0.3, 3, 5};
  scene.material = hazyGloss(0.1417, 0.5);
  scene.lighting = EnvironmentMapLight{"venice / 8", testing::smallProbe("venice", 8), 30, 1};
  scene.animation = RockAnimation{20, 48};
  RenderSettings s = fixedSppSettings(32, 16);
  s.probeTable = ProbeTable::On;
  s.background = Background::Environment;
  s.threads = 1;
  Renderer renderer(scene);
  Film one = renderer.renderFrame(5, s);
  s.threads = 2;
  Film two = renderer.renderFrame(5, s);
  checkSameImages(one, two);
  const FilmLayer* background = one.layer("background");
  REQUIRE(background);
  REQUIRE(one.layerSets.size() == 2);
  for (const auto& set : one.layerSets)
    for (std::size_t i = 0; i < one.rgb.size(); ++i) {
      double sum = background->rgb[i];
      for (const auto& name : set) sum += one.layer(name)->rgb[i];
      REQUIRE(sum == Approx(one.rgb[i]).epsilon(1e-5).margin(1e-6));
    }
  // A table built for another frame of the same view serves this one: the camera and the
  // probe stay while the object turns.
  Film again = Renderer(scene).renderFrame(5, s);
  checkSameImages(one, again);
}

TEST_CASE("pixels next to the silhouette go on when their first samples all hit",
          "[renderer][render][adaptive]") {
  // A white-furnace sphere over black: its shading barely varies, so a pixel whose first 16
  // samples all hit the sphere meets the target at once, though the sphere may not cover all
  // of its footprint. Next to a pixel whose coverage varies it must go on and find the misses:
  // the pixels by the silhouette of the adaptive render then agree with a fixed 1024-sample
  // render within their reported noise.
  const Scene scene = whiteFurnaceSphere();
  Renderer renderer(scene);
  RenderSettings a;
  a.width = a.height = 64;
  a.noiseTarget = 1.0;
  a.minSpp = 16;
  a.maxSpp = 1024;
  a.threads = 2;
  a.seed = 31;
  Film adaptive = renderer.renderFrame(0, a);
  RenderSettings f = fixedSppSettings(64, 1024);
  f.seed = 32;
  Film fixed = renderer.renderFrame(0, f);

  auto partial = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= 64 || y >= 64) return false;
    const float v = fixed.alpha[std::size_t(y) * 64 + std::size_t(x)];
    return v > 0 && v < 1;
  };
  int pixels = 0, far = 0, stoppedFirst = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      bool byEdge = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) byEdge = byEdge || partial(x + dx, y + dy);
      if (!byEdge) continue;
      const std::size_t p = std::size_t(y) * 64 + std::size_t(x);
      ++pixels;
      stoppedFirst += adaptive.spp[p] == 16;
      const double sd =
          std::max(0.05, std::hypot(double(adaptive.noise[p]), double(fixed.noise[p])));
      for (int c = 0; c < 3; ++c) {
        const double d = 255 * (a.display.apply(adaptive.rgb[3 * p + std::size_t(c)]) -
                                a.display.apply(fixed.rgb[3 * p + std::size_t(c)]));
        far += std::abs(d) > 5 * sd;
      }
    }
  CAPTURE(pixels, far, stoppedFirst);
  REQUIRE(pixels > 300);
  CHECK(far < pixels / 100);
}
