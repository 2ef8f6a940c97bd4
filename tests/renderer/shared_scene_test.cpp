// Geometry and probes shared by the renderers of a process (renderer/shared_scene.hpp): what is
// shared and what is not, how many unheld entries stay, and that sharing changes no render.
#include "renderer/shared_scene.hpp"

#include "core/error.hpp"
#include "core/exr_io.hpp"
#include "core/image_io.hpp"
#include "renderer/render.hpp"
#include "support/render_fixtures.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <cstring>
#include <filesystem>

using namespace apparatus;
using namespace apparatus::renderer;
namespace fs = std::filesystem;

namespace {

using test::checkSameImages;
using test::fixedSppSettings;
using test::hazyGloss;
using test::venicePath;

Scene blobScene(double alphaW, std::uint64_t seed = 4, int subdivisions = 4) {
  Scene scene;
  scene.shape = BlobShape{seed, 0.25, 3, subdivisions};
  scene.material = hazyGloss(alphaW, 0.5);
  scene.lighting = EnvironmentMapLight{venicePath(), nullptr, 0, 1};
  return scene;
}

}  // namespace

TEST_CASE("renderers of one shape and probe share them; other shapes, poses and probes do not",
          "[renderer][shared-scene]") {
  clearSharedScenes();
  const auto before = sharedSceneCounts();
  Renderer a(blobScene(0.1)), b(blobScene(0.2));
  CHECK(&a.geometry() == &b.geometry());
  CHECK(&a.environment() == &b.environment());
  CHECK(sharedSceneCounts().geometriesBuilt - before.geometriesBuilt == 1);
  CHECK(sharedSceneCounts().environmentsBuilt - before.environmentsBuilt == 1);

  Scene turned = blobScene(0.1);
  turned.pose.yawDeg = 1e-9;
  Scene otherSeed = blobScene(0.1, 5);
  Scene brighter = blobScene(0.1);
  std::get<EnvironmentMapLight>(brighter.lighting).intensity = 2;
  Scene rotatedProbe = blobScene(0.1);
  std::get<EnvironmentMapLight>(rotatedProbe.lighting).rotationDeg = 90;
  Renderer c(turned), d(otherSeed), e(brighter), f(rotatedProbe);
  CHECK(&c.geometry() != &a.geometry());
  CHECK(&d.geometry() != &a.geometry());
  CHECK(&e.environment() != &a.environment());
  CHECK(e.environment().meanRadiance().x == Approx(2 * a.environment().meanRadiance().x));
  // The probe's rotation belongs to the renderer, not to the probe: one probe serves both.
  CHECK(&f.environment() == &a.environment());

  // Procedural probes are shared by preset and intensity.
  Scene studio = blobScene(0.1), studio2 = blobScene(0.2), uniform = blobScene(0.1);
  studio.lighting = studio2.lighting = ProceduralLight{EnvironmentPreset::Studio, 0, 1};
  uniform.lighting = ProceduralLight{EnvironmentPreset::Uniform, 0, 1};
  Renderer g(studio), h(studio2), i(uniform);
  CHECK(&g.environment() == &h.environment());
  CHECK(&g.environment() != &i.environment());
}

TEST_CASE("shapes no renderer holds are kept only a few at a time", "[renderer][shared-scene]") {
  clearSharedScenes();
  for (std::uint64_t seed = 1; seed <= kKeepSharedScenes + 3; ++seed)
    Renderer r(blobScene(0.1, seed, 3));
  CHECK(sharedSceneCounts().geometries == kKeepSharedScenes);
  // Held ones stay whatever their number.
  std::vector<std::unique_ptr<Renderer>> held;
  for (std::uint64_t seed = 11; seed <= 11 + kKeepSharedScenes + 2; ++seed)
    held.push_back(std::make_unique<Renderer>(blobScene(0.1, seed, 3)));
  CHECK(sharedSceneCounts().geometries >= held.size());
  // The most recently used unheld shape is still there.
  const auto built = sharedSceneCounts().geometriesBuilt;
  Renderer again(blobScene(0.1, kKeepSharedScenes + 3, 3));
  CHECK(sharedSceneCounts().geometriesBuilt == built);
}

TEST_CASE("a renderer sharing another's geometry renders the same bytes as one with its own",
          "[renderer][shared-scene][determinism]") {
  // The first renderer prepares the clear sides of the shared geometry with a large frame
  // (at least 32 camera samples per triangle); the second renders a small frame, which would
  // not prepare them, on that geometry. It must match a renderer that built everything itself.
  clearSharedScenes();
  Renderer big(blobScene(0.1, 4, 3));
  big.renderFrame(0, fixedSppSettings(64, 16));
  Renderer small(blobScene(0.2, 4, 3));
  REQUIRE(&small.geometry() == &big.geometry());
  const Film shared = small.renderFrame(2, fixedSppSettings(24, 8));
  clearSharedScenes();
  Renderer own(blobScene(0.2, 4, 3));
  REQUIRE(&own.geometry() != &big.geometry());
  const Film alone = own.renderFrame(2, fixedSppSettings(24, 8));
  checkSameImages(shared, alone);
}

TEST_CASE("a probe file that changes is read again, and a missing one is an error each time",
          "[renderer][shared-scene]") {
  clearSharedScenes();
  test::TempDir dir;
  const fs::path probe = fs::path(dir.path()) / "probe.exr";
  auto write = [&](float value) {
    core::Image image(16, 8, {"R", "G", "B"});
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x) image.at(c, x, y) = value;
    core::writeExr(probe, image);
  };
  write(1);
  Scene scene = blobScene(0.1, 4, 3);
  scene.lighting = EnvironmentMapLight{probe, nullptr, 0, 1};
  Renderer first(scene);
  CHECK(first.environment().meanRadiance().x == Approx(1));
  write(3);
  // A rewrite within the file system's timestamp granularity would look unchanged: say so.
  fs::last_write_time(probe, fs::last_write_time(probe) + std::chrono::seconds(2));
  Renderer second(scene);
  CHECK(&second.environment() != &first.environment());
  CHECK(second.environment().meanRadiance().x == Approx(3));

  fs::remove(probe);
  CHECK_THROWS_AS(Renderer(scene), core::Error);
  CHECK_THROWS_AS(Renderer(scene), core::Error);
}
