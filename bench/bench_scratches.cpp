// Scratched materials (seed section 3.2.2): how long a scratch table takes to simulate per
// profile, what a scratched plate costs to render against plain Ward on the same frame, and
// the figures of docs/scratches.md.
//
//   bench_scratches [--quick] [--threads N] [--figures DIR]
//
// Timings are medians of interleaved runs (A B A B ...) in this one process. --figures writes
// the PNG figures (brushed and scratched plates, orientations, V-groove vs rounded, close-up
// vs distant, NDF-only comparison with deep grooves, scratched blobs) into DIR, tone mapped
// with one exposure for all of them, and prints the mean radiance of the NDF-only comparison.
#include "core/color.hpp"
#include "core/png_io.hpp"
#include "materials/hazy_gloss.hpp"
#include "materials/scratch_table_cache.hpp"
#include "materials/scratched.hpp"
#include "renderer/render.hpp"
#include "stimuli/synthesize.hpp"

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
      m::vGrooveProfile(20, 6),
      m::vGrooveProfile(20, m::vGrooveDepthForOpening(20, 90)),
      m::vGrooveProfile(20, m::vGrooveDepthForOpening(20, 60)),
      m::vGrooveProfile(20, 20),
      m::roundedProfile(20, 6),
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

// ---- figures -------------------------------------------------------------------------------
// One view for every plate figure: the plate tipped back by 15 degrees toward a camera 20
// degrees above the horizon, the studio probe turned so that the plate mirrors its softbox in
// its upper right corner and the dark curtains elsewhere, and the spot lamp lies where the
// scratch cones catch it. One exposure for every figure (from the plain plate), so that panels
// compare across figures as well as within them.
constexpr double kFigurePitchDeg = -15;  // negative: the plate's normal turns up
constexpr double kFigureElevationDeg = 20;
constexpr double kFigureProbeDeg = -60;
constexpr double kBackground = 0.5;  // display value around the object: mid grey

Scene figurePlate(std::shared_ptr<const m::Bsdf> material, double framing = 1.15) {
  Scene scene = plate(std::move(material), framing, kFigureElevationDeg);
  scene.pose.pitchDeg = kFigurePitchDeg;
  std::get<EnvironmentMapLight>(scene.lighting).rotationDeg = kFigureProbeDeg;
  return scene;
}

// A blob 10 cm across (cmPerUnit 5) as the scratched-metal protocol would give it, in the same
// light and from the same height as the plates.
Scene figureBlob(std::shared_ptr<const m::Bsdf> material) {
  Scene scene = plate(std::move(material), 1.15, kFigureElevationDeg);
  BlobShape blob;
  blob.seed = 3;
  scene.shape = blob;
  std::get<EnvironmentMapLight>(scene.lighting).rotationDeg = kFigureProbeDeg;
  return scene;
}

struct Panels {
  std::vector<Film> films;
};

// Panels are sampled adaptively toward a noise target in the figure's own display transform
// (2 code values of 255), from 128 up to 1024 samples per pixel: the probe's small lamp seen
// through the narrow scratch cones needs many samples where it shows, few elsewhere, and a
// pixel must start with enough samples that a rare hit of the lamp is not taken for a
// converged black pixel.
Panels renderPanels(const std::string& file, const std::vector<Scene>& scenes, const Options& o,
                    int size, double exposure) {
  Panels out;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    RenderSettings s = fixedSpp(size, 0, o.threads);
    s.display = {exposure, ToneOperator::Filmic, TransferCurve::Srgb};
    s.noiseTarget = 2;
    s.minSpp = o.quick ? 16 : 128;
    s.maxSpp = o.quick ? 128 : 1024;
    const double t0 = now();
    out.films.push_back(Renderer(scenes[i]).renderFrame(0, s));
    fmt::print("   {} panel {}: {:.1f} s, {:.0f} samples per pixel on average\n", file, i + 1,
               now() - t0, out.films.back().stats.sppMean);
  }
  return out;
}

// The exposure that shows the given luminance percentile of `scene` (rendered with 64 samples
// per pixel) at 0.8 of the filmic curve's range, before the sRGB encoding.
double exposureFor(const Scene& scene, const Options& o, int size, double percentile) {
  const core::Image image = Renderer(scene).renderFrame(0, fixedSpp(size, 64, o.threads)).toImage();
  return stimuli::exposureFromPercentile({&image}, percentile, 0.8, ToneOperator::Filmic);
}

// Luminance averaged over the pixels the object covers (radiance / coverage).
double meanRadiance(const Film& film) {
  double sum = 0, cover = 0;
  for (std::size_t p = 0; p < film.alpha.size(); ++p) {
    sum += core::luminance(film.rgb[3 * p], film.rgb[3 * p + 1], film.rgb[3 * p + 2]);
    cover += film.alpha[p];
  }
  return cover > 0 ? sum / cover : 0;
}

// The panels side by side through the filmic display transform, over a mid-grey background.
void writeStrip(const std::string& file, const Panels& panels, const Options& o, double exposure) {
  const DisplayTransform display{exposure, ToneOperator::Filmic, TransferCurve::Srgb};
  const int size = panels.films.front().width;
  core::Image strip(int(panels.films.size()) * size, size, {"R", "G", "B"});
  for (std::size_t i = 0; i < panels.films.size(); ++i) {
    const Film& film = panels.films[i];
    for (int y = 0; y < film.height; ++y)
      for (int x = 0; x < film.width; ++x) {
        const std::size_t p = std::size_t(y) * film.width + x;
        const double a = film.alpha[p];
        for (int c = 0; c < 3; ++c) {
          const double shown = a > 0 ? display.apply(film.rgb[3 * p + c] / a) : 0;
          strip.at(c, int(i) * size + x, y) = float(a * shown + (1 - a) * kBackground);
        }
      }
  }
  core::PngWriteOptions png;
  png.encodeSrgb = false;  // the display transform encoded it already
  png.tagSrgb = true;
  core::writePng(o.figures + "/" + file, strip, png);
}

void figures(const Options& o) {
  fmt::print("3. Figures into {}:\n", o.figures);
  const int size = o.quick ? 160 : 240, wide = o.quick ? 128 : 200;
  auto vgroove = scratchBrdf(m::vGrooveProfile(20, 6));
  auto rounded = scratchBrdf(m::roundedProfile(20, 6));
  const std::vector<LayerSpec> brushed = {{30, 3, 150, 3}};
  const std::vector<LayerSpec> scratches = {{20, 60, 12, 1.5}};

  // One exposure for the plates, from the plain plate's 97th percentile; the blobs, which
  // mirror the whole probe and its lamp, get theirs from the plain blob's 85th percentile.
  const double exposure = exposureFor(figurePlate(wardBase()), o, size, 97);
  const double blobExposure = exposureFor(figureBlob(wardBase()), o, size, 85);
  fmt::print(
      "   exposure {:.3f} for the plates (the plain plate's 97th luminance percentile at 0.8 "
      "through the filmic curve), {:.3f} for the blobs (the plain blob's 85th)\n",
      exposure, blobExposure);

  // Brushed (dense, one direction) and scratched (sparse, many directions), plain for reference.
  writeStrip("scratches_brushed_scratched.png",
             renderPanels("scratches_brushed_scratched.png",
                          {figurePlate(wardBase()), figurePlate(scratched(vgroove, brushed, 20)),
                           figurePlate(scratched(vgroove, scratches, 20))},
                          o, size, exposure),
             o, exposure);
  // One layer turned to 0, 45 and 90 degrees.
  writeStrip("scratches_orientations.png",
             renderPanels("scratches_orientations.png",
                          {figurePlate(scratched(vgroove, {{0, 0, 30, 2}}, 20)),
                           figurePlate(scratched(vgroove, {{45, 0, 30, 2}}, 20)),
                           figurePlate(scratched(vgroove, {{90, 0, 30, 2}}, 20))},
                          o, size, exposure),
             o, exposure);
  // V-groove vs rounded profile, same layers.
  writeStrip("scratches_profiles.png",
             renderPanels("scratches_profiles.png",
                          {figurePlate(scratched(vgroove, {{20, 45, 25, 1.5}}, 20)),
                           figurePlate(scratched(rounded, {{20, 45, 25, 1.5}}, 20))},
                          o, size, exposure),
             o, exposure);
  // Distant and close-up views of the same plate: the camera 3 and 8 times closer.
  writeStrip("scratches_distance.png",
             renderPanels("scratches_distance.png",
                          {figurePlate(scratched(vgroove, {{20, 45, 25, 1.5}}, 20), 1.15),
                           figurePlate(scratched(vgroove, {{20, 45, 25, 1.5}}, 20), 0.4),
                           figurePlate(scratched(vgroove, {{20, 45, 25, 1.5}}, 20), 0.14)},
                          o, size, exposure),
             o, exposure);

  // Full simulation vs the NDF-only variant (single scattering, no inter-reflections), on deep
  // grooves where most light bounces more than once: V-grooves opening at 90 and 60 degrees,
  // brushed densely (80 % of the surface). The shallow 20 x 6 um groove of the other figures is
  // measured too, without a figure.
  const std::vector<LayerSpec> denseBrushed = {{30, 3, 400, 3}};
  struct Pair {
    std::string name;
    m::ScratchProfile profile;
  };
  const std::vector<Pair> pairs = {
      {"V-groove opening 90 deg (20 x 10 um)",
       m::vGrooveProfile(20, m::vGrooveDepthForOpening(20, 90))},
      {"V-groove opening 60 deg (20 x 17.3 um)",
       m::vGrooveProfile(20, m::vGrooveDepthForOpening(20, 60))},
      {"V-groove 20 x 6 um (opening 118 deg)", m::vGrooveProfile(20, 6)}};
  std::vector<Scene> ndfScenes;
  for (const Pair& p : pairs) {
    ndfScenes.push_back(figurePlate(scratched(scratchBrdf(p.profile), denseBrushed, 20)));
    ndfScenes.push_back(figurePlate(scratched(scratchBrdf(p.profile, false), denseBrushed, 20)));
  }
  Panels ndf = renderPanels("scratches_ndf_comparison.png", ndfScenes, o, wide, exposure);
  fmt::print("   mean radiance over the plate, full simulation / NDF-only (80 % scratched):\n");
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const double full = meanRadiance(ndf.films[2 * i]), single = meanRadiance(ndf.films[2 * i + 1]);
    fmt::print("   {:<40} full {:.4f}  NDF-only {:.4f}  ratio {:.2f}\n", pairs[i].name, full,
               single, full / single);
  }
  ndf.films.resize(4);  // the figure shows the two deep grooves
  writeStrip("scratches_ndf_comparison.png", ndf, o, exposure);

  // Scratched blobs, with the scratched-metal protocol's material (aluminium, mirror-like Ward
  // base, 20 x 6 um V-grooves at 30 degrees, 15 mm long): plain, brushed at the protocol's
  // highest density (80 per cm, no spread) and worn (20 per cm over +-45 degrees).
  writeStrip(
      "scratches_blob.png",
      renderPanels("scratches_blob.png",
                   {figureBlob(wardBase()), figureBlob(scratched(vgroove, {{30, 0, 80, 1.5}}, 20)),
                    figureBlob(scratched(vgroove, {{30, 45, 20, 1.5}}, 20))},
                   o, size, blobExposure),
      o, blobExposure);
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
