// Scratched materials (seed section 3.2.2): how long a scratch table takes to simulate per
// profile, what a scratched plate costs to render against plain Ward on the same frame, and
// the figures of docs/scratches.md.
//
//   bench_scratches [--quick] [--threads N] [--figures DIR]
//
// Timings are medians of interleaved runs (A B A B ...) in this one process. --figures writes
// the PNG figures (brushed and scratched plates, orientations, V-groove vs rounded, close-up
// vs distant, NDF-only comparison) into DIR.
#include "core/png_io.hpp"
#include "materials/hazy_gloss.hpp"
#include "materials/scratch_table_cache.hpp"
#include "materials/scratched.hpp"
#include "renderer/render.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

using namespace apparatus;
using namespace apparatus::renderer;
namespace m = apparatus::materials;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct Options {
  bool quick = false;
  int threads = 0;
  std::string figures;
};

m::ConductorIor aluminium() {
  return m::ConductorIor::grey(0.958, 6.69);
}

std::shared_ptr<const m::Bsdf> wardBase(double alpha = 0.02) {
  m::HazyGlossParams p;
  p.alphaN = p.alphaW = alpha;
  p.kN = 0.95;
  p.kW = 0;
  p.ior = aluminium();
  return std::make_shared<m::HazyGloss>(p);
}

std::shared_ptr<const m::ScratchBrdf> scratchBrdf(const m::ScratchProfile& profile,
                                                  bool interreflections = true) {
  m::ScratchSimulationSettings s;
  s.resolution = 128;
  s.raysPerBin = 4096;
  s.eta = 0.958;
  s.k = 6.69;
  s.interreflections = interreflections;
  return std::make_shared<m::ScratchBrdf>(
      *m::loadOrSimulateScratchTable(profile, s, {}, true).table, core::kPi / 180);
}

struct LayerSpec {
  double orientationDeg, spreadDeg, density, lengthCm;
};

std::shared_ptr<const m::ScratchedMaterial> scratched(std::shared_ptr<const m::ScratchBrdf> brdf,
                                                      const std::vector<LayerSpec>& layers,
                                                      double widthUm, double cmPerUnit = 5) {
  m::ScratchedParams p;
  p.base = wardBase();
  p.cmPerUnit = cmPerUnit;
  std::uint64_t seed = 1;
  for (const LayerSpec& l : layers) {
    m::ScratchedLayer s;
    s.geometry.orientationRad = l.orientationDeg * core::kPi / 180;
    s.geometry.densityPerCm = l.density;
    s.geometry.lengthCm = l.lengthCm;
    s.geometry.widthCm = widthUm * 1e-4;
    s.geometry.seed = seed++;
    s.spreadRad = l.spreadDeg * core::kPi / 180;
    s.brdf = brdf;
    p.layers.push_back(s);
  }
  return std::make_shared<m::ScratchedMaterial>(p);
}

Scene plate(std::shared_ptr<const m::Bsdf> material, double framing = 1.15, double elevation = 40) {
  Scene scene;
  PlateShape shape;
  shape.curvature = 0.3 / 2;  // the protocol's default bend (0.3 plate sizes)
  scene.shape = shape;
  scene.material = std::move(material);
  scene.lighting = EnvironmentMapLight{
      std::string(APPARATUS_SOURCE_DIR) + "/assets/envmaps/studio.exr", nullptr, 0, 1};
  scene.camera.projection = Projection::Perspective;
  scene.camera.fovDeg = 30;
  scene.camera.framing = framing;
  scene.camera.elevationDeg = elevation;
  return scene;
}

RenderSettings fixedSpp(int size, int spp, int threads) {
  RenderSettings s;
  s.width = s.height = size;
  s.noiseTarget = 0;
  s.minSpp = s.maxSpp = spp;
  s.threads = threads;
  s.outputs.layers = false;
  return s;
}

void tableTimes(const Options& o) {
  fmt::print(
      "1. Scratch table simulation, 128 x 128 bins, 4096 rays per bin (the protocol default),\n"
      "   single thread, median of {}:\n",
      o.quick ? 1 : 3);
  const std::vector<m::ScratchProfile> profiles = {
      m::vGrooveProfile(20, 6), m::vGrooveProfile(20, 20), m::roundedProfile(20, 6),
      m::gaussianProfile(20, 8),
      m::profileFromPolyline({0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20},
                             {0, -1.5, -3.5, -5, -5.6, -5.8, -5.2, -4.4, -2.8, -1.2, 0},
                             "measured-like 11 points")};
  m::ScratchSimulationSettings s;
  s.eta = 0.958;
  s.k = 6.69;
  for (const auto& p : profiles) {
    std::vector<double> t;
    m::ScratchTable table;
    for (int r = 0; r < (o.quick ? 1 : 3); ++r) {
      const double t0 = now();
      table = m::simulateScratchTable(p, s);
      t.push_back(now() - t0);
    }
    double bounces = 0, total = 0;
    for (std::size_t c = 0; c < table.mirror.size(); ++c) {
      total += table.mirror[c];
      bounces += table.mirrorByOrder[1][c] + table.mirrorByOrder[2][c];
    }
    fmt::print(
        "   {:<28} {:7.3f} s   ({:.0f} k rays/s; {:.1f} % of the energy bounces more than once)\n",
        p.name, median(t), 128.0 * 4096 / median(t) / 1000, 100 * bounces / total);
  }
  fmt::print("\n");
}

void renderCost(const Options& o) {
  const int size = o.quick ? 128 : 256, spp = o.quick ? 16 : 64, reps = o.quick ? 1 : 3;
  auto groove = scratchBrdf(m::vGrooveProfile(20, 6));
  auto single = scratchBrdf(m::vGrooveProfile(20, 6), false);
  struct Case {
    std::string name;
    std::shared_ptr<const m::Bsdf> material;
  };
  std::vector<Case> cases = {
      {"plain Ward (baseline)", wardBase()},
      {"scratched, 1 layer", scratched(groove, {{30, 0, 20, 1.5}}, 20)},
      {"scratched, 1 layer, spread 15 deg (6 sub-layers)",
       scratched(groove, {{30, 15, 20, 1.5}}, 20)},
      {"scratched, 4 layers",
       scratched(groove, {{0, 0, 20, 1.5}, {45, 0, 20, 1.5}, {90, 0, 20, 1.5}, {135, 0, 20, 1.5}},
                 20)},
      {"NDF-only, 1 layer", scratched(single, {{30, 0, 20, 1.5}}, 20)},
  };
  std::vector<std::vector<double>> seconds(cases.size());
  std::vector<Renderer> renderers;
  for (const Case& c : cases) renderers.emplace_back(plate(c.material));
  for (int r = 0; r < reps; ++r)
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const double t0 = now();
      renderers[i].renderFrame(0, fixedSpp(size, spp, o.threads));
      seconds[i].push_back(now() - t0);
    }
  fmt::print(
      "2. Render cost on the same frame: curved plate under studio.exr, {}x{} px, {} spp,\n"
      "   {} threads, interleaved, median of {}:\n",
      size, size, spp, o.threads, reps);
  const double base = median(seconds[0]);
  for (std::size_t i = 0; i < cases.size(); ++i)
    fmt::print("   {:<50} {:7.3f} s   x{:.2f}\n", cases[i].name, median(seconds[i]),
               median(seconds[i]) / base);
  fmt::print("\n");
}

constexpr double kBackground = 0.2140;  // linear value that sRGB-encodes to mid grey

void paste(core::Image& strip, int x0, int y0, const Film& film, double exposure) {
  for (int y = 0; y < film.height; ++y)
    for (int x = 0; x < film.width; ++x) {
      const std::size_t p = std::size_t(y) * film.width + x;
      for (int c = 0; c < 3; ++c)
        strip.at(c, x0 + x, y0 + y) = std::clamp(
            float(exposure * film.rgb[3 * p + c] + (1 - film.alpha[p]) * kBackground), 0.0f, 1.0f);
    }
}

void figureRow(const std::string& file, const std::vector<Scene>& scenes, const Options& o,
               int size, double exposure = 1.0) {
  core::Image strip(int(scenes.size()) * size, size, {"R", "G", "B"});
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    RenderSettings s = fixedSpp(size, o.quick ? 32 : 96, o.threads);
    const double t0 = now();
    Film film = Renderer(scenes[i]).renderFrame(0, s);
    paste(strip, int(i) * size, 0, film, exposure);
    fmt::print("   {} panel {}: {:.1f} s\n", file, i + 1, now() - t0);
  }
  core::writePng(o.figures + "/" + file, strip);
}

void figures(const Options& o) {
  fmt::print("3. Figures into {}:\n", o.figures);
  const int size = o.quick ? 160 : 240;
  auto vgroove = scratchBrdf(m::vGrooveProfile(20, 6));
  auto rounded = scratchBrdf(m::roundedProfile(20, 6));
  auto vgrooveSingle = scratchBrdf(m::vGrooveProfile(20, 6), false);
  const std::vector<LayerSpec> brushed = {{30, 3, 150, 3}};
  const std::vector<LayerSpec> scratches = {{20, 60, 12, 1.5}};
  // Brushed (dense, one direction) and scratched (sparse, many directions), plain for reference.
  figureRow("scratches_brushed_scratched.png",
            {plate(wardBase()), plate(scratched(vgroove, brushed, 20)),
             plate(scratched(vgroove, scratches, 20))},
            o, size);
  // One layer turned to 0, 45 and 90 degrees.
  figureRow("scratches_orientations.png",
            {plate(scratched(vgroove, {{0, 0, 30, 2}}, 20)),
             plate(scratched(vgroove, {{45, 0, 30, 2}}, 20)),
             plate(scratched(vgroove, {{90, 0, 30, 2}}, 20))},
            o, size);
  // V-groove vs rounded profile, same layers.
  figureRow("scratches_profiles.png",
            {plate(scratched(vgroove, {{20, 45, 25, 1.5}}, 20)),
             plate(scratched(rounded, {{20, 45, 25, 1.5}}, 20))},
            o, size);
  // Distant and close-up views of the same plate: the camera 8 times closer.
  figureRow("scratches_distance.png",
            {plate(scratched(vgroove, {{20, 45, 25, 1.5}}, 20), 1.15),
             plate(scratched(vgroove, {{20, 45, 25, 1.5}}, 20), 0.4),
             plate(scratched(vgroove, {{20, 45, 25, 1.5}}, 20), 0.14)},
            o, size);
  // Full simulation vs the NDF-only variant (single scattering, no inter-reflections).
  figureRow("scratches_ndf_comparison.png",
            {plate(scratched(vgroove, brushed, 20)), plate(scratched(vgrooveSingle, brushed, 20))},
            o, size);
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  Options o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      o.quick = true;
    } else if (a == "--threads" && i + 1 < argc) {
      o.threads = std::atoi(argv[++i]);
    } else if (a == "--figures" && i + 1 < argc) {
      o.figures = argv[++i];
    } else {
      fmt::print(stderr, "usage: bench_scratches [--quick] [--threads N] [--figures DIR]\n");
      return 1;
    }
  }
  fmt::print("bench_scratches: {} hardware threads, using {}\n\n",
             std::thread::hardware_concurrency(), o.threads);
  tableTimes(o);
  renderCost(o);
  if (!o.figures.empty()) figures(o);
  return 0;
}
