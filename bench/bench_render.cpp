// The renderer's speed, in one run:
//  1. Embree's raw closest-hit rate on the benchmark blob (81,920 triangles): coherent primary
//     rays (an orthographic camera's rays in scanline order) and incoherent rays (from points
//     on the blob in cosine-distributed directions, like a path tracer's bounces; and random
//     chords through the bounding sphere). No shading, no sampling: the ceiling.
//  2. The integrator's samples/s on a hazy-gloss frame at a fixed sample count, its rays per
//     sample, and its rates divided by the raw ceiling.
//  3. Equal-noise comparison with Blender Cycles (skipped when `blender` is not installed):
//     the same mesh exported as OBJ, the same probe and camera, Cycles' closest material (two
//     Beckmann glossy lobes); for each renderer the time at which the RMSE against its own
//     converged reference reaches 1 % of the mean object radiance. apparatus renders every
//     count with the probe table, built beforehand; the table's first build is timed apart and
//     the ratio given with it counted in too.
//  4. The whole hazy-gloss study set as shipped (protocols/hazy-gloss-rating.yaml: 25 stimuli x
//     48 frames at 512^2, its camera, exposure and noise target): the set-up of every stimulus,
//     and one frame of each stimulus (--study-frames N: of N spread over the set), extrapolated
//     to the set (1200 frames, 625 distinct poses rendered); and those frames' drawn samples per
//     CPU-second against part 1's raw rate, part 2's ratio on the study's own work.
// Timings on a shared virtual machine vary by up to 2x between identical runs; each rate is a
// median over repetitions, and both renderers run in this one process's lifetime.
//
//   build/release/bench/bench_render [--quick] [--no-cycles] [--no-study] [--threads N]
//                                    [--compare-size N] [--reference-spp N] [--study-frames N]
#include "bench/study_frames.hpp"
#include "core/exr_io.hpp"
#include "core/file_io.hpp"
#include "core/rng.hpp"
#include "materials/hazy_gloss.hpp"
#include "materials/lambertian.hpp"
#include "renderer/mesh_io.hpp"
#include "protocols/protocol.hpp"
#include "protocols/stimulus_spec.hpp"
#include "renderer/probe_table_cache.hpp"
#include "renderer/render.hpp"
#include "stimuli/generate.hpp"
#include "stimuli/scene_mapping.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

using namespace apparatus;
using namespace apparatus::renderer;
using apparatus::bench::cpuNow;
namespace fs = std::filesystem;

namespace {

struct Options {
  bool quick = false;
  bool cycles = true;
  bool study = true;
  int threads = 2;
  int compareSize = 256;
  int referenceSpp = 2048;
  int studyFrames = 25;  // stimuli of the set, one frame each
};

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

const char* kProbe = APPARATUS_SOURCE_DIR "/assets/envmaps/venice.exr";
const BlobShape kBlob{3, 0.25, 3, 6};

std::shared_ptr<const materials::Bsdf> hazyGloss(double alphaW, double ratioN) {
  materials::HazyGlossParams p;
  p.alphaN = 0.0396;
  p.alphaW = alphaW;
  p.kN = 0.95 * ratioN;
  p.kW = 0.95 * (1 - ratioN);
  return std::make_shared<materials::HazyGloss>(p);
}

Scene benchScene(double alphaW = 0.1417, double ratioN = 0.5) {
  Scene scene;
  scene.shape = kBlob;
  scene.material = hazyGloss(alphaW, ratioN);
  scene.lighting = EnvironmentMapLight{kProbe, nullptr, 0, 1};
  scene.animation = RockAnimation{20, 48};
  return scene;
}

// Rays per second over `rays`, traced by `threads` workers in chunks.
struct Rate {
  double wall = 0, cpu = 0;  // per wall second, per CPU second
};

Rate traceRate(const Geometry& geometry, const std::vector<Ray>& rays, int threads, int repeats,
               std::uint64_t& hits) {
  tbb::task_arena arena(threads);
  std::vector<double> rates, cpuRates;
  for (int r = 0; r < repeats; ++r) {
    std::atomic<std::uint64_t> count{0};
    double t0 = now(), c0 = cpuNow();
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 4096),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          std::uint64_t local = 0;
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                            float t;
                            local += geometry.intersectRaw(rays[i], t);
                          }
                          count += local;
                        });
    });
    rates.push_back(double(rays.size()) / (now() - t0));
    cpuRates.push_back(double(rays.size()) / std::max(1e-9, cpuNow() - c0));
    hits = count;
  }
  return {median(rates), median(cpuRates)};
}

void rawRays(const Renderer& renderer, const Options& o, Rate& incoherentRate) {
  const Geometry& geometry = renderer.geometry();
  int size = 512;
  CameraModel camera(renderer.scene().camera, size, size);
  std::vector<Ray> primary;
  primary.reserve(std::size_t(size) * size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) primary.push_back(camera.generate(x + 0.5, y + 0.5));
  for (int k = 0; k < 2; ++k)
    primary.insert(primary.end(), primary.begin(), primary.begin() + size * size);

  // Surface points from random chords, then cosine-distributed bounce directions.
  core::Pcg32 rng(7);
  auto randomDirection = [&] {
    double z = 2 * rng.nextDouble() - 1, phi = 2 * core::kPi * rng.nextDouble();
    double s = std::sqrt(1 - z * z);
    return Vec3{s * std::cos(phi), s * std::sin(phi), z};
  };
  std::size_t count = o.quick ? 300000 : 1000000;
  std::vector<Ray> chords, bounces;
  chords.reserve(count);
  bounces.reserve(count);
  while (bounces.size() < count) {
    Vec3 origin = randomDirection() * 1.5;
    Vec3 target = randomDirection() * (0.8 * std::cbrt(rng.nextDouble()));
    Ray ray{origin, normalize(target - origin)};
    chords.push_back(ray);
    SurfaceHit hit;
    if (!geometry.intersect(ray, hit)) continue;
    Vec3 n = hit.geometricNormal;
    if (dot(n, ray.dir) > 0) n = -n;
    Vec3 s, t;
    core::orthonormalBasis(n, s, t);
    double u1 = rng.nextDouble(), u2 = rng.nextDouble();
    double r = std::sqrt(u1), phi = 2 * core::kPi * u2;
    Vec3 d =
        s * (r * std::cos(phi)) + t * (r * std::sin(phi)) + n * std::sqrt(std::max(0.0, 1 - u1));
    bounces.push_back({hit.position + n * geometry.rayEpsilon(), d});
  }
  chords.resize(count);
  int repeats = o.quick ? 3 : 5;
  std::uint64_t hits = 0;
  fmt::print(
      "1. Embree raw closest-hit rays, {} threads (median of {}); per wall second and per"
      " CPU second:\n",
      o.threads, repeats);
  auto line = [](const char* what, Rate r, double hitFraction) {
    fmt::print("   {:<58} {:7.2f} Mrays/s  {:7.2f} Mrays/CPU-s  ({:.0f} % hit)\n", what,
               r.wall / 1e6, r.cpu / 1e6, 100 * hitFraction);
  };
  Rate coherent = traceRate(geometry, primary, o.threads, repeats, hits);
  line("coherent primary rays (512x512 orthographic, scanline)", coherent,
       double(hits) / primary.size());
  Rate chord = traceRate(geometry, chords, o.threads, repeats, hits);
  line("incoherent chords through the bounding sphere", chord, double(hits) / chords.size());
  Rate bounce = traceRate(geometry, bounces, o.threads, repeats, hits);
  line("incoherent bounces (surface points, cosine directions)", bounce,
       double(hits) / bounces.size());
  Rate single = traceRate(geometry, bounces, 1, repeats, hits);
  line("the same bounces on 1 thread", single, double(hits) / bounces.size());
  incoherentRate = bounce;
}

void integrator(const Renderer& renderer, const Options& o, Rate incoherentRate) {
  RenderSettings s;
  s.width = s.height = 512;
  s.noiseTarget = 0;
  s.minSpp = s.maxSpp = o.quick ? 4 : 16;
  s.threads = o.threads;
  std::vector<double> seconds, cpuSeconds;
  Film film;
  for (int r = 0; r < 3; ++r) {
    double c0 = cpuNow();
    film = renderer.renderFrame(0, s);
    seconds.push_back(film.stats.seconds);
    cpuSeconds.push_back(cpuNow() - c0);
  }
  double t = median(seconds), tc = median(cpuSeconds);
  double coverage = 0;
  for (float a : film.alpha) coverage += a;
  coverage /= double(film.alpha.size());
  // Samples drawn: pixels whose whole footprint misses the object's bounding sphere are written
  // without drawing theirs, and do not count.
  double samples = double(film.stats.samples - film.stats.samplesSkipped),
         rays = double(film.stats.rays);
  fmt::print(
      "\n2. Integrator, hazy-gloss blob (alpha_w 0.1417, k_n/k 0.5) under venice.exr, 512x512,"
      " {} spp, layers and AOVs on, {} threads (median of 3):\n",
      s.maxSpp, o.threads);
  fmt::print(
      "   {:.2f} s per frame ({:.2f} CPU-s); {:.2f} rays per sample; object covers {:.0f} % of"
      " pixels; {:.1f} M samples drawn ({:.1f} M of pixels that cannot see the object not"
      " drawn)\n",
      t, tc, rays / samples, 100 * coverage, samples / 1e6,
      double(film.stats.samplesSkipped) / 1e6);
  fmt::print("   {:.3f} Msamples/s, {:.3f} Msamples/CPU-s; {:.3f} Mrays/s, {:.3f} Mrays/CPU-s\n",
             samples / t / 1e6, samples / tc / 1e6, rays / t / 1e6, rays / tc / 1e6);
  fmt::print(
      "   samples/s / raw incoherent rays/s: {:.3f} per wall second, {:.3f} per CPU second"
      "   (goal >= 0.5)\n",
      samples / t / incoherentRate.wall, samples / tc / incoherentRate.cpu);
  const double all = double(film.stats.samples);
  fmt::print(
      "   the same counting every pixel's samples, drawn or not (as runs before the skip did):"
      " {:.3f} per wall second, {:.3f} per CPU second\n",
      all / t / incoherentRate.wall, all / tc / incoherentRate.cpu);
  fmt::print(
      "   integrator rays/s / raw incoherent rays/s: {:.3f} per wall second, {:.3f} per CPU"
      " second\n",
      rays / t / incoherentRate.wall, rays / tc / incoherentRate.cpu);

  // What the parts a study frame pays for cost a drawn sample: the same frame without the
  // probe table's control variate (the first bounce's integrand at four nodes, for the light
  // and the BSDF sample), and without the lobe layers and AOVs. Without the table the frame
  // needs several times the samples for the same noise (docs/renderer.md); these rates are per
  // sample, not per unit of noise.
  fmt::print("   the same frame without parts of the work, per drawn sample (median of 3):\n");
  auto variant = [&](const char* what, RenderSettings v) {
    std::vector<double> cpu;
    Film f;
    for (int r = 0; r < 3; ++r) {
      double c0 = cpuNow();
      f = renderer.renderFrame(0, v);
      cpu.push_back(cpuNow() - c0);
    }
    const double drawn = double(f.stats.samples - f.stats.samplesSkipped), c = median(cpu);
    fmt::print("     {:<44} {:6.1f} ns/CPU  {:.3f} Msamples/CPU-s  ratio {:.3f}\n", what,
               1e9 * c / drawn, drawn / c / 1e6, drawn / c / incoherentRate.cpu);
  };
  fmt::print("     {:<44} {:6.1f} ns/CPU  {:.3f} Msamples/CPU-s  ratio {:.3f}\n", "as above",
             1e9 * tc / samples, samples / tc / 1e6, samples / tc / incoherentRate.cpu);
  RenderSettings noTable = s;
  noTable.probeTable = ProbeTable::Off;
  variant("without the probe table", noTable);
  RenderSettings noLayers = s;
  noLayers.outputs = {false, false, false, false};
  variant("without layers and AOVs", noLayers);
  RenderSettings neither = noLayers;
  neither.probeTable = ProbeTable::Off;
  variant("without either", neither);

  // What the table buys: the frame rendered to the default noise target (0.5 code values,
  // 16..1024 spp, the default display transform) with it and without it. Without it the frame
  // takes most of a minute of CPU time: --quick renders it at 256² instead.
  RenderSettings adaptive;
  adaptive.width = adaptive.height = o.quick ? 256 : 512;
  // At 256² the table is not worth its set-up by the renderer's own rule; it is asked for.
  adaptive.threads = o.threads;
  fmt::print(
      "   {}x{} to the default noise target ({} code values, {}..{} spp), with and without the"
      " probe table (its set-up not counted):\n",
      adaptive.width, adaptive.height, adaptive.noiseTarget, adaptive.minSpp, adaptive.maxSpp);
  double withCpu = 0;
  for (ProbeTable table : {ProbeTable::On, ProbeTable::Off}) {
    adaptive.probeTable = table;
    renderer.prepareFor(adaptive);  // the table and the clear sides, outside the timing
    const double c0 = cpuNow();
    const Film f = renderer.renderFrame(0, adaptive);
    const double c = cpuNow() - c0;
    if (table == ProbeTable::On) withCpu = c;
    fmt::print(
        "     {:<44} {:6.2f} CPU-s  spp mean {:6.1f} max {}  {:.1f} % of pixels converged"
        "{}\n",
        table == ProbeTable::On ? "with the table" : "without it", c, f.stats.sppMean,
        f.stats.sppMax, 100 * f.stats.convergedFraction,
        table == ProbeTable::Off ? fmt::format("  ({:.1f}x the time)", c / withCpu) : "");
  }
}

// Linear RGB planes of an EXR (or a film) and the reference's object mask.
struct Planes {
  int width = 0, height = 0;
  std::vector<float> rgb, alpha;
};

Planes fromImage(const core::Image& image) {
  Planes p;
  p.width = image.width();
  p.height = image.height();
  for (std::size_t i = 0; i < image.pixelCount(); ++i) {
    for (const char* c : {"R", "G", "B"}) p.rgb.push_back(image.channel(c)[i]);
    p.alpha.push_back(image.hasChannel("A") ? image.channel("A")[i] : 1.0f);
  }
  return p;
}

Planes fromFilm(const Film& f) {
  return {f.width, f.height, f.rgb, f.alpha};
}

// RMSE over the reference's fully covered pixels, relative to their mean radiance.
double relativeRmse(const Planes& image, const Planes& reference) {
  double se = 0, sum = 0;
  std::size_t n = 0;
  for (std::size_t p = 0; p < reference.alpha.size(); ++p) {
    if (reference.alpha[p] < 0.999) continue;
    for (int c = 0; c < 3; ++c) {
      double d = image.rgb[3 * p + c] - reference.rgb[3 * p + c];
      se += d * d;
      sum += reference.rgb[3 * p + c];
      ++n;
    }
  }
  return std::sqrt(se / n) / (sum / n);
}

struct Series {
  std::vector<int> spp;
  std::vector<double> seconds;     // wall
  std::vector<double> cpuSeconds;  // CPU, all threads
  std::vector<double> rmse;
};

// The reference is itself noisy: measured MSE = true MSE + the reference's MSE. Fit
// MSE = A n^-b to the counts of at most 1/16 of the reference's (where its share is small),
// take A N^-b as the reference's MSE at its N samples, and subtract it from every point.
double correctForReferenceNoise(Series& s, int referenceSpp) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < s.spp.size(); ++i) {
    if (s.spp[i] * 16 > referenceSpp || !(s.rmse[i] > 0)) continue;
    double x = std::log(double(s.spp[i])), y = std::log(s.rmse[i] * s.rmse[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++n;
  }
  if (n < 2) return 0;
  double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  double intercept = (sy - slope * sx) / n;
  double referenceMse = std::exp(intercept + slope * std::log(double(referenceSpp)));
  for (double& r : s.rmse) r = std::sqrt(std::max(0.0, r * r - referenceMse));
  return std::sqrt(referenceMse);
}

// Seconds at which the RMSE reaches `target`: log-log interpolation of RMSE in spp between the
// bracketing counts, and the time there from the straight line through the two timings.
double timeToRmse(const Series& s, const std::vector<double>& seconds, double target,
                  double& sppAt) {
  for (std::size_t i = 1; i < s.spp.size(); ++i) {
    if (s.rmse[i] > target) continue;
    if (s.rmse[i - 1] <= target) {
      sppAt = s.spp[i - 1];
      return seconds[i - 1];
    }
    double f = std::log(s.rmse[i - 1] / target) / std::log(s.rmse[i - 1] / s.rmse[i]);
    sppAt = std::exp(std::log(s.spp[i - 1]) + f * (std::log(s.spp[i]) - std::log(s.spp[i - 1])));
    double w = (sppAt - s.spp[i - 1]) / (s.spp[i] - s.spp[i - 1]);
    return seconds[i - 1] + w * (seconds[i] - seconds[i - 1]);
  }
  sppAt = NAN;
  return NAN;
}

void printSeries(const char* name, const Series& s) {
  fmt::print("   {}: spp, wall s, CPU s, RMSE\n", name);
  for (std::size_t i = 0; i < s.spp.size(); ++i)
    fmt::print("     {:>5} {:8.2f} {:8.2f} {:7.3f} %\n", s.spp[i], s.seconds[i], s.cpuSeconds[i],
               100 * s.rmse[i]);
}

void cyclesComparison(const Renderer& renderer, const Options& o) {
  fmt::print(
      "\n3. Equal noise against Blender Cycles, {}x{}, {} threads, 1-pixel box filter in both,"
      " RMSE over the object against each renderer's own {} spp reference:\n",
      o.compareSize, o.compareSize, o.threads, o.referenceSpp);
  if (std::system("blender --version > /dev/null 2>&1") != 0) {
    fmt::print("   skipped: `blender` is not installed (scripts/install-deps --bench)\n");
    return;
  }
  fs::path work = fs::temp_directory_path() / fmt::format("apparatus-bench-render-{}", ::getpid());
  core::createDirectories(work);
  const TriangleMesh* mesh = renderer.geometry().mesh();
  writeObj(work / "blob.obj", *mesh);

  std::vector<int> spps = o.quick ? std::vector<int>{2, 4, 8, 16, 32}
                                  : std::vector<int>{4, 8, 16, 32, 64, 128, 256, 512};
  RenderSettings s;
  s.width = s.height = o.compareSize;
  s.noiseTarget = 0;
  s.threads = o.threads;
  s.filter = PixelFilter::Box;  // as the Cycles script sets
  s.outputs = {false, false, false, false};
  // Every count with the probe table, as its reference: Auto would leave it out below 2^20
  // first-pass samples (16 spp at 256^2), and the curve would then join two estimators, with a
  // step between them that the 1 % crossing is interpolated across.
  s.probeTable = ProbeTable::On;
  auto ourSeries = [&](Series& series, const Planes* reference) {
    for (int spp : spps) {
      s.minSpp = s.maxSpp = spp;
      s.seed = 1000 + spp;
      double c0 = cpuNow();
      Film f = renderer.renderFrame(0, s);
      series.cpuSeconds.push_back(cpuNow() - c0);
      series.spp.push_back(spp);
      series.seconds.push_back(f.stats.seconds);
      series.rmse.push_back(reference ? relativeRmse(fromFilm(f), *reference) : 0);
    }
  };

  s.minSpp = s.maxSpp = o.referenceSpp;
  Film ourReferenceFilm = renderer.renderFrame(0, s);
  Planes ourReference = fromFilm(ourReferenceFilm);
  fmt::print("   apparatus reference: {:.1f} s\n", ourReferenceFilm.stats.seconds);
  Series ours;
  ourSeries(ours, &ourReference);

  std::string list;
  for (int spp : spps) list += (list.empty() ? "" : ",") + std::to_string(spp);
  std::string command = fmt::format(
      "blender -b --factory-startup -noaudio -P '{}/bench/render/cycles_compare.py' -- --obj '{}' "
      "--probe '{}' --out '{}' --size {} --spp {} --reference-spp {} --threads {} --framing {} "
      "--alpha-n 0.0396 --alpha-w 0.1417 --k-n 0.475 --k-w 0.475 --f0 0.9495 2>&1",
      APPARATUS_SOURCE_DIR, (work / "blob.obj").string(), kProbe, work.string(), o.compareSize,
      list, o.referenceSpp, o.threads, renderer.scene().camera.framing);
  std::string output;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[4096];
    while (fgets(buffer, sizeof buffer, pipe)) output += buffer;
    pclose(pipe);
  }
  auto at = output.rfind("CYCLES_RESULT ");
  if (at == std::string::npos) {
    fmt::print("   Cycles failed; its output ends with:\n{}\n",
               output.substr(output.size() > 2000 ? output.size() - 2000 : 0));
    fs::remove_all(work);
    return;
  }
  auto result = nlohmann::json::parse(output.substr(at + 14, output.find('\n', at) - at - 14));
  Planes cyclesReference = fromImage(core::readExr(result["reference"]["file"].get<std::string>()));
  Series cycles;
  for (const auto& run : result["runs"]) {
    cycles.spp.push_back(run["spp"].get<int>());
    cycles.seconds.push_back(run["seconds"].get<double>());
    cycles.cpuSeconds.push_back(run["cpu_seconds"].get<double>());
    cycles.rmse.push_back(
        relativeRmse(fromImage(core::readExr(run["file"].get<std::string>())), cyclesReference));
  }
  fmt::print("   Cycles reference: {:.1f} s\n", result["reference"]["seconds"].get<double>());

  // Our series once more after Cycles, for the median of the two timings (A B A).
  Series again;
  ourSeries(again, nullptr);
  for (std::size_t i = 0; i < ours.seconds.size(); ++i) {
    ours.seconds[i] = 0.5 * (ours.seconds[i] + again.seconds[i]);
    ours.cpuSeconds[i] = 0.5 * (ours.cpuSeconds[i] + again.cpuSeconds[i]);
  }

  double refOurs = correctForReferenceNoise(ours, o.referenceSpp);
  double refCycles = correctForReferenceNoise(cycles, o.referenceSpp);
  fmt::print(
      "   estimated RMSE of the references themselves (power-law fit to the counts up to 1/16"
      " of theirs): apparatus {:.3f} %, Cycles {:.3f} %; subtracted in quadrature below\n",
      100 * refOurs, 100 * refCycles);
  printSeries("apparatus", ours);
  printSeries("Cycles", cycles);
  double sppOurs = 0, sppCycles = 0;
  double tOurs = timeToRmse(ours, ours.seconds, 0.01, sppOurs);
  double tCycles = timeToRmse(cycles, cycles.seconds, 0.01, sppCycles);
  double cOurs = timeToRmse(ours, ours.cpuSeconds, 0.01, sppOurs);
  double cCycles = timeToRmse(cycles, cycles.cpuSeconds, 0.01, sppCycles);
  fmt::print(
      "   time to 1 % RMSE: apparatus {:.2f} s ({:.2f} CPU-s) at {:.0f} spp; Cycles {:.2f} s"
      " ({:.2f} CPU-s) at {:.0f} spp\n",
      tOurs, cOurs, sppOurs, tCycles, cCycles, sppCycles);
  fmt::print("   Cycles / apparatus: {:.2f} in wall time, {:.2f} in CPU time   (goal >= 3)\n",
             tCycles / tOurs, cCycles / cOurs);
  {
    // The renders above reuse the probe table built for section 2. One image from scratch also
    // pays its first build (shared by every later frame and stimulus, and kept on disk).
    ProbeReflection::clearCache();
    const probe_table_cache::LoadsSuspended build;
    Renderer fresh(renderer.scene());
    const double t0 = now(), c0 = cpuNow();
    fresh.prepareFor(s);
    const double t = now() - t0, c = cpuNow() - c0;
    fmt::print(
        "   the probe table's first build for this material and view: {:.2f} s ({:.2f} CPU-s);"
        " counted in, Cycles / apparatus is {:.2f} in wall time, {:.2f} in CPU time\n",
        t, c, tCycles / (tOurs + t), cCycles / (cOurs + c));
  }
  double meanOurs = 0, meanCycles = 0;
  int n = 0;
  for (std::size_t p = 0; p < ourReference.alpha.size(); ++p)
    if (ourReference.alpha[p] >= 0.999 && cyclesReference.alpha[p] >= 0.999) {
      meanOurs += ourReference.rgb[3 * p + 1];
      meanCycles += cyclesReference.rgb[3 * p + 1];
      ++n;
    }
  fmt::print(
      "   (mean object radiance, G: apparatus {:.3f}, Cycles {:.3f}: the materials are close,"
      " not equal)\n",
      meanOurs / n, meanCycles / n);
  fs::remove_all(work);
}

// The study exactly as shipped: protocols/hazy-gloss-rating.yaml expanded, each stimulus mapped
// to a scene and render settings by the stimuli module (camera fill, the set's exposure, noise
// target, spp range, filter, all outputs), as `apparatus generate` renders it.
void studySet(const Options& o, Rate incoherentRate) {
  const fs::path path = APPARATUS_SOURCE_DIR "/protocols/hazy-gloss-rating.yaml";
  protocols::Protocol protocol = protocols::load(path);
  std::vector<protocols::StimulusSpec> specs = protocols::expand(protocol);
  double c0 = cpuNow(), t0 = now();
  stimuli::SetExposure exposure = stimuli::computeSetExposure(protocol, false);
  double exposureSeconds = now() - t0, exposureCpu = cpuNow() - c0;
  const protocols::StimulusParams& first = specs.front().stimulus;
  int frameCount =
      first.animation.kind == protocols::AnimationKind::None ? 1 : first.animation.frames;
  fmt::print(
      "\n4. The hazy-gloss study set as shipped ({}): {} stimuli x {} frames at {}x{}, noise {}"
      " code values, {}..{} spp, exposure {:.4f} ({}; {:.1f} s, {:.1f} CPU-s), {} threads:\n",
      path.filename().string(), specs.size(), frameCount, first.render.width, first.render.height,
      first.render.noise, first.render.minSpp, first.render.maxSpp, exposure.exposure, exposure.how,
      exposureSeconds, exposureCpu, o.threads);
  // The set-up of every stimulus, as a generation run does it once per stimulus: the scene
  // (mesh, BVH, probe), the clear sides and the probe reflection tables, which stimuli with the
  // same lobes share (renderer/probe_reflection.hpp); from an empty table cache and an empty
  // disk cache (renderer/probe_table_cache.hpp) in a folder of its own, then again with the
  // tables on disk, as a second run (or another shard on a shared folder) finds them.
  const fs::path diskCache = fs::temp_directory_path() / fmt::format("bench_render-{}", ::getpid());
  fs::remove_all(diskCache);
  probe_table_cache::setDirectory(diskCache);
  auto setUpAll = [&](double& wall, double& cpu) {
    ProbeReflection::clearCache();
    double c0 = cpuNow(), t0 = now();
    for (const auto& spec : specs) {
      renderer::Scene scene = stimuli::makeScene(spec.stimulus);
      renderer::RenderSettings s = stimuli::makeRenderSettings(
          spec.stimulus.render,
          stimuli::makeDisplayTransform(spec.stimulus.tonemap, exposure.exposure), spec.seed,
          false);
      s.threads = o.threads;
      Renderer r(scene);
      r.prepareFor(s);
    }
    cpu = cpuNow() - c0;
    wall = now() - t0;
  };
  double setupCpu = 0, setupWall = 0, warmCpu = 0, warmWall = 0;
  setUpAll(setupWall, setupCpu);
  const std::size_t tables = ProbeReflection::cachedTables();
  const probe_table_cache::Stats before = probe_table_cache::stats();
  setUpAll(warmWall, warmCpu);
  const probe_table_cache::Stats after = probe_table_cache::stats();
  probe_table_cache::setDirectory(std::nullopt);
  fs::remove_all(diskCache);
  fmt::print(
      "   set-up of all {} stimuli (scene, BVH, clear sides, probe tables; {} distinct tables):"
      " {:.1f} s ({:.1f} CPU-s)\n",
      specs.size(), tables, setupWall, setupCpu);
  fmt::print(
      "   the same with the tables in the disk cache ({} loaded and checked, {} rejected):"
      " {:.1f} s ({:.1f} CPU-s)\n",
      after.loaded - before.loaded, after.rejected - before.rejected, warmWall, warmCpu);
  // One frame of each of --study-frames stimuli spread evenly over the set (all 25 by
  // default), each at its own phase of the animation: a frame's cost grows with the narrow
  // lobe's weight and differs by a factor of 1.5 across the set, so a few frames of a few
  // stimuli misjudge the set (three of them once put it at 16 minutes when it took 21).
  const int count = std::clamp(o.studyFrames, 1, int(specs.size()));
  double total = 0, totalCpu = 0, drawnSamples = 0, tracedRays = 0;
  std::vector<double> frameCpu;
  for (int k = 0; k < count; ++k) {
    const protocols::StimulusSpec& spec = specs[std::size_t(k) * specs.size() / std::size_t(count)];
    const int frame = (19 * k) % frameCount;
    renderer::Scene scene = stimuli::makeScene(spec.stimulus);
    renderer::RenderSettings s = stimuli::makeRenderSettings(
        spec.stimulus.render,
        stimuli::makeDisplayTransform(spec.stimulus.tonemap, exposure.exposure), spec.seed, false);
    s.threads = o.threads;
    Renderer r(scene);
    r.prepareFor(s);  // the set-up, timed above for every stimulus
    double c1 = cpuNow();
    Film film = r.renderFrame(frame, s);
    double cpu = cpuNow() - c1;
    total += film.stats.seconds;
    totalCpu += cpu;
    frameCpu.push_back(cpu);
    drawnSamples += double(film.stats.samples - film.stats.samplesSkipped);
    tracedRays += double(film.stats.rays);
    double object = 0;
    for (float a : film.alpha) object += a > 0;
    fmt::print(
        "   alpha_w {:.4f} k_n/k {:.3f} frame {:2}: {:5.1f} s ({:5.1f} CPU-s), spp mean {:5.1f}"
        " max {:4}, {:.0f} % of pixels converged, noise mean {:.2f} max {:.2f}, object on {:.0f} %"
        " of pixels\n",
        spec.space.at("alpha_w"), spec.space.at("ratio_n"), frame, film.stats.seconds, cpu,
        film.stats.sppMean, film.stats.sppMax, 100 * film.stats.convergedFraction,
        film.stats.noiseMean, film.stats.noiseMax, 100 * object / double(film.alpha.size()));
  }
  std::sort(frameCpu.begin(), frameCpu.end());
  fmt::print("   CPU-s per frame over these {} frames: min {:.2f}, median {:.2f}, max {:.2f}\n",
             count, frameCpu.front(), frameCpu[frameCpu.size() / 2], frameCpu.back());
  // Part 2's ratio on the study's own frames: noise target, light-sample share in the first
  // pass, the camera rays traced alone for coverage and all the bookkeeping of adaptive sampling
  // counted in, per drawn sample (rays counts those camera rays too).
  fmt::print(
      "   these frames' drawn samples: {:.3f} M per CPU-s ({:.1f} ns each, {:.2f} rays each);"
      " / raw incoherent rays per CPU-s: {:.3f}\n",
      drawnSamples / totalCpu / 1e6, 1e9 * totalCpu / drawnSamples, tracedRays / drawnSamples,
      drawnSamples / totalCpu / incoherentRate.cpu);
  // Frames of one pose share a render (renderer::poseFrame): a rock of 48 frames renders 25.
  const int poses = stimuli::posesToRender(first.animation, false);
  double n = double(count), all = double(specs.size()) * poses;
  double perFrame = total / n, perFrameCpu = totalCpu / n;
  double set = perFrame * all + setupWall;
  double setIdle = (perFrameCpu * all + setupCpu) / o.threads;
  fmt::print(
      "   extrapolated from these {} frames: {:.1f} s per frame, plus the set-up -> {:.2f} h for"
      " {:.0f} renders ({} stimuli x {} distinct poses of {} frames; {:.2f}x the 20-minute"
      " goal)\n",
      count, perFrame, set / 3600, all, specs.size(), poses, frameCount, set / 1200);
  fmt::print(
      "   from CPU time, on {} otherwise idle cores: {:.1f} s per frame, plus the set-up ->"
      " {:.2f} h ({:.1f} min, {:.2f}x the goal)\n",
      o.threads, perFrameCpu / o.threads, setIdle / 3600, setIdle / 60, setIdle / 1200);
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // figures appear as they are measured
  // Every table is built here: the user's disk cache is neither read nor filled (the study
  // section measures it in a folder of its own).
  probe_table_cache::setDirectory(std::nullopt);
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&] {
      if (i + 1 >= argc) {
        fmt::print(stderr, "bench_render: {} needs a value\n", a);
        std::exit(1);
      }
      return std::atoi(argv[++i]);
    };
    if (a == "--quick")
      o.quick = true;
    else if (a == "--no-cycles")
      o.cycles = false;
    else if (a == "--no-study")
      o.study = false;
    else if (a == "--threads")
      o.threads = value();
    else if (a == "--compare-size")
      o.compareSize = value();
    else if (a == "--reference-spp")
      o.referenceSpp = value();
    else if (a == "--study-frames")
      o.studyFrames = value();
    else {
      fmt::print(stderr,
                 "usage: bench_render [--quick] [--no-cycles] [--no-study] [--threads N]"
                 " [--compare-size N] [--reference-spp N] [--study-frames N]\n");
      return 1;
    }
  }
  if (o.quick) {
    o.compareSize = std::min(o.compareSize, 128);
    o.referenceSpp = std::min(o.referenceSpp, 512);
    o.studyFrames = std::min(o.studyFrames, 1);
  }
  fmt::print("bench_render: {} hardware threads, using {}\n", std::thread::hardware_concurrency(),
             o.threads);
  Renderer renderer(benchScene());
  fmt::print(
      "scene: blob seed {} bumpiness {} detail {} subdivisions {} ({} triangles), venice.exr"
      " ({} negative pixels clamped)\n\n",
      kBlob.seed, kBlob.bumpiness, kBlob.detail, kBlob.subdivisions,
      renderer.geometry().mesh()->triangles.size(), renderer.environment().clampedPixels());
  Rate incoherent;
  rawRays(renderer, o, incoherent);
  integrator(renderer, o, incoherent);
  if (o.cycles) cyclesComparison(renderer, o);
  if (o.study) studySet(o, incoherent);
  return 0;
}
