// How honest the renderer's reported noise is on the study's own frames: each pixel's error
// against a far less noisy reference, in units of the standard error the two renders report.
// Where the reported noise is honest these z values have a root mean square near 1 (below 1
// where it is conservative) and about 0.27 % of them lie beyond 3 and 0.006 % beyond 4.
//
// For a few frames of protocols/hazy-gloss-rating.yaml, rendered as `apparatus generate`
// renders them (camera, the set's exposure, noise target, spp range, all outputs):
//   - reference: noise target 0.1 code values, up to 16384 spp, another seed (independent);
//   - shipped:   the protocol's adaptive settings;
//   - baseline:  a fixed sample count (256 spp, no noise target): the estimate without the
//                adaptive rules' choices, measured in the same run.
// The z values are taken in linear premultiplied RGB, every channel, with the variance
// channels the film reports (Film::variance), split into the object's interior (reference
// alpha 1) and its silhouette (alpha strictly between 0 and 1). Each group also reports its
// mean error relative to the reference's mean value, with that mean's standard error: a
// stopping rule that favours quiet samples shows up there as a bias the fixed count lacks.
// Figures and what they show: docs/renderer.md, "How honest it is on the study's frames".
//
//   build/release/bench/bench_noise [--threads N] [--fixed-spp N] [--reference-noise X]
#include "bench/study_frames.hpp"
#include "core/error.hpp"
#include "protocols/protocol.hpp"
#include "protocols/stimulus_spec.hpp"
#include "renderer/probe_table_cache.hpp"
#include "renderer/render.hpp"
#include "stimuli/generate.hpp"
#include "stimuli/scene_mapping.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace apparatus;
using namespace apparatus::renderer;
using apparatus::bench::cpuNow;

namespace {

struct Options {
  int threads = 2;
  int fixedSpp = 256;
  double referenceNoise = 0.1;
};

struct Tally {
  long values = 0, over3 = 0, over4 = 0;
  double sumZ = 0, sumZ2 = 0, worst = 0;
  // For the relative mean error. A pixel's three channels err together (the same samples), so
  // the standard error of the summed errors adds theirs within a pixel (endPixel) before
  // squaring: an upper bound, exact for channels that err in proportion.
  double sumError = 0, sumVariance = 0, sumReference = 0, pixelSd = 0;
  void add(double z, double error, double variance, double reference) {
    sumError += error;
    pixelSd += std::sqrt(variance);
    sumReference += reference;
    ++values;
    sumZ += z;
    sumZ2 += z * z;
    over3 += std::abs(z) > 3;
    over4 += std::abs(z) > 4;
    worst = std::max(worst, std::abs(z));
  }
  void endPixel() {
    sumVariance += pixelSd * pixelSd;
    pixelSd = 0;
  }
};

void printTally(const char* what, const Tally& t) {
  if (t.values == 0) return;
  fmt::print(
      "      {:10} {:7} values, mean z {:+.2f}, rms z {:.2f}, beyond 3: {:.2f} %,"
      " beyond 4: {:.3f} %, worst {:.1f}; mean error {:+.2f} % +- {:.2f} % of the reference\n",
      what, t.values, t.sumZ / double(t.values), std::sqrt(t.sumZ2 / double(t.values)),
      100.0 * double(t.over3) / double(t.values), 100.0 * double(t.over4) / double(t.values),
      t.worst, 100 * t.sumError / t.sumReference, 100 * std::sqrt(t.sumVariance) / t.sumReference);
}

void compare(const char* name, const Film& film, const Film& reference, double cpu) {
  Tally interior, silhouette;
  for (std::size_t p = 0; p < reference.alpha.size(); ++p) {
    const float a = reference.alpha[p];
    if (!(a > 0)) continue;
    Tally& group = a >= 0.999f ? interior : silhouette;
    for (int c = 0; c < 3; ++c) {
      const std::size_t i = 3 * p + std::size_t(c);
      const double v = double(film.variance[i]) + reference.variance[i];
      if (!(v > 0)) continue;
      const double z = (double(film.rgb[i]) - reference.rgb[i]) / std::sqrt(v);
      group.add(z, double(film.rgb[i]) - reference.rgb[i], v, reference.rgb[i]);
    }
    group.endPixel();
  }
  fmt::print("   {:9} spp mean {:6.1f}, {:6.1f} CPU-s\n", name, film.stats.sppMean, cpu);
  printTally("interior", interior);
  printTally("silhouette", silhouette);
}

}  // namespace

static void run(const Options& o);

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  probe_table_cache::setDirectory(std::nullopt);  // every table built here, none kept
  Options o;
  for (int i = 1; i < argc; ++i) {
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--threads"))
      o.threads = std::atoi(value());
    else if (!std::strcmp(argv[i], "--fixed-spp"))
      o.fixedSpp = std::atoi(value());
    else if (!std::strcmp(argv[i], "--reference-noise"))
      o.referenceNoise = std::atof(value());
    else {
      std::fprintf(stderr,
                   "usage: bench_noise [--threads N] [--fixed-spp N] [--reference-noise X]\n");
      return 2;
    }
  }
  if (o.threads < 1 || o.fixedSpp < 1 || !(o.referenceNoise > 0)) {
    std::fprintf(
        stderr,
        "bench_noise: --threads and --fixed-spp must be at least 1, --reference-noise above 0\n");
    return 2;
  }
  try {
    run(o);
  } catch (const core::Error& e) {
    std::fprintf(stderr, "bench_noise: %s\n", e.what());
    return 1;
  }
}

static void run(const Options& o) {
  protocols::Protocol protocol =
      protocols::load(APPARATUS_SOURCE_DIR "/protocols/hazy-gloss-rating.yaml");
  std::vector<protocols::StimulusSpec> specs = protocols::expand(protocol);
  const stimuli::SetExposure exposure = stimuli::computeSetExposure(protocol, false);
  fmt::print("Reported noise against a reference (noise {} code values, up to 16384 spp, another"
             " seed), hazy-gloss study frames, exposure {:.4f}, {} threads\n",
             o.referenceNoise, exposure.exposure, o.threads);
  struct Frame {
    double alphaW, ratioN;
    int frame;
    const char* label;
  };
  const Frame frames[] = {{0.0833, 5.0 / 6, 0, "sharp corner"}, {0.2, 1.0 / 6, 17, "hazy corner"}};
  for (const Frame& f : frames) {
    const protocols::StimulusSpec* spec = bench::studyStimulus(specs, f.alphaW, f.ratioN);
    if (!spec) {
      fmt::print("no stimulus alpha_w {} ratio_n {} in the protocol\n", f.alphaW, f.ratioN);
      continue;
    }
    const renderer::Scene scene = stimuli::makeScene(spec->stimulus);
    renderer::RenderSettings shipped = stimuli::makeRenderSettings(
        spec->stimulus.render,
        stimuli::makeDisplayTransform(spec->stimulus.tonemap, exposure.exposure), spec->seed,
        false);
    shipped.threads = o.threads;
    Renderer r(scene);
    r.prepareFor(shipped);
    fmt::print("\n{} (alpha_w {}, k_n/k {:.3f}), frame {}:\n", f.label, f.alphaW, f.ratioN,
               f.frame);
    RenderSettings ref = shipped;
    ref.noiseTarget = o.referenceNoise;
    ref.maxSpp = 16384;
    ref.seed = shipped.seed ^ 0x9e3779b97f4a7c15ull;
    double c0 = cpuNow();
    const Film reference = r.renderFrame(f.frame, ref);
    fmt::print("   reference spp mean {:6.1f}, {:6.1f} CPU-s\n", reference.stats.sppMean,
               cpuNow() - c0);
    c0 = cpuNow();
    const Film adaptive = r.renderFrame(f.frame, shipped);
    compare("shipped", adaptive, reference, cpuNow() - c0);
    RenderSettings fixed = shipped;
    fixed.noiseTarget = 0;
    fixed.minSpp = fixed.maxSpp = o.fixedSpp;
    c0 = cpuNow();
    const Film baseline = r.renderFrame(f.frame, fixed);
    compare(fmt::format("{} spp", o.fixedSpp).c_str(), baseline, reference, cpuNow() - c0);
  }
}
