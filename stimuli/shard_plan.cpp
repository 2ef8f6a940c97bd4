#include "stimuli/shard_plan.hpp"

#include "core/error.hpp"
#include "core/image_io.hpp"
#include "protocols/stimulus_spec.hpp"
#include "renderer/probe_table_cache.hpp"
#include "renderer/render.hpp"
#include "stimuli/generate.hpp"
#include "stimuli/scene_mapping.hpp"
#include "stimuli/synthesize.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include <time.h>

namespace apparatus::stimuli {
namespace p = apparatus::protocols;

namespace {

// The widest probe render: a shipped study frame (512 x 512) is probed whole, in about 3
// core-seconds. A frame of many samples is probed narrower, down to kNarrowestProbe: an adaptive
// one beyond kAdaptiveProbeBudget samples at most (what a frame that never converged would take,
// about 6 core-minutes), one of a fixed count (whose spp fraction is 1, so only the rate is
// measured; min_spp = max_spp) beyond kFixedProbeSamples.
constexpr int kProbeWidth = 512;
constexpr int kNarrowestProbe = 48;
constexpr double kAdaptiveProbeBudget = double(1 << 29);
constexpr double kFixedProbeSamples = double(1 << 22);
constexpr int kProbes = 3;
constexpr int kExposureProbeSize = 64;  // computeSetExposure's renders
constexpr int kExposureProbeSpp = 16;
constexpr std::uint64_t kFixedGeometryBytes = 16ull << 20;

struct RenderCost {
  int frames = 1;
  int poses = 1;              // frames rendered (frames of one pose share a render)
  std::uint64_t pixels = 0;   // per frame
  std::uint64_t samples = 0;  // per frame, at most
  std::uint64_t channels = 13;
  std::uint64_t geometryBytes = kFixedGeometryBytes;
  std::uint64_t probeTexels = 0;  // light probe
  bool probeTable = false;        // the renderer builds a probe reflection table for it
  bool rendered = true;
};

std::uint64_t fileBytes(const std::filesystem::path& path) {
  std::error_code ec;
  auto size = std::filesystem::file_size(path, ec);
  return ec ? 0 : std::uint64_t(size);
}

RenderCost costOf(const p::StimulusParams& params, bool preview) {
  RenderCost c;
  if (params.source) {
    const core::ImageInfo info = core::probeImage(params.source->image.resolved);
    c.rendered = false;
    c.pixels = std::uint64_t(info.width) * std::uint64_t(info.height);
    c.channels = 4;
    c.geometryBytes = 0;
    return c;
  }
  const renderer::RenderSettings rs =
      makeRenderSettings(params.render, makeDisplayTransform(params.tonemap, 1.0), 1, preview);
  c.frames = int(framesToRender(params.animation, preview).size());
  c.poses = posesToRender(params.animation, preview);
  c.pixels = std::uint64_t(rs.width) * std::uint64_t(rs.height);
  c.samples = c.pixels * std::uint64_t(std::max(1, rs.maxSpp));
  // Film channels: R G B A, var.R/G/B, spp, noise, N.x/y/z, Z; three per layer, plus a
  // background layer's three as a margin.
  std::size_t layers = 1;
  const auto material = makeMaterial(params.material);
  for (const auto& set : material->layerSets()) layers += set.size();
  c.probeTable = params.camera.kind == p::CameraKind::Orthographic && material->wardLobes() &&
                 renderer::Renderer::settingsCallForProbeTable(rs);
  c.channels = 13 + 3 * layers;
  if (params.shape.kind == p::ShapeKind::Mesh)
    c.geometryBytes = 12 * fileBytes(params.shape.file.resolved);
  if (params.lighting.kind == p::LightingKind::Envmap && !params.lighting.envmap.empty()) {
    const core::ImageInfo info = core::probeImage(params.lighting.envmap.resolved);
    c.probeTexels = std::uint64_t(info.width) * std::uint64_t(info.height);
  }
  return c;
}

struct Probe {
  double samplesPerCoreSecond = 0;
  double sceneSeconds = 0;  // core-seconds: geometry and light probe (Renderer's construction)
  double setupSeconds = 0;  // core-seconds: a full-size frame's set-up (probe tables, clear sides)
  double sppFraction = 1;   // mean spp reached / max spp
  int width = 0;            // of the probe frame
  bool table = false;       // its frames use the probe reflection table
};

// CPU seconds of the whole process (every thread): the probes are timed in core-seconds, as the
// rate is, whatever else this machine is doing.
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Builds one stimulus's scene and does the set-up its full-size frames need, then renders its
// frame 0 with the sampling settings of the real run (noise target, min and max spp, preview
// caps) on one core, at its own size up to kProbeWidth wide and the sample budgets above (a
// frame scaled down only gains silhouette: the estimate errs long). Times the three in core-seconds
// and notes how much of the spp budget adaptive sampling used. The probe tables are built, never
// read from this machine's disk cache, since the cluster's may be cold (they are still stored).
Probe probeRender(const p::StimulusParams& params, std::uint64_t seed, bool preview,
                  double exposure) {
  const double c0 = processCpuSeconds();
  renderer::Scene scene = makeScene(params);
  renderer::Renderer renderer(scene);
  const double c1 = processCpuSeconds();
  renderer::RenderSettings rs = makeRenderSettings(
      params.render, makeDisplayTransform(params.tonemap, exposure), seed, preview);
  {
    const renderer::probe_table_cache::LoadsSuspended built;
    renderer.prepareFor(rs);
  }
  // The probe frame must trace the way full-size frames do, whatever its size.
  rs.probeTable =
      renderer.usesProbeTable(rs) ? renderer::ProbeTable::On : renderer::ProbeTable::Off;
  const double c2 = processCpuSeconds();
  const double aspect = double(rs.height) / double(rs.width);
  const bool fixedCount = rs.noiseTarget <= 0 || rs.minSpp >= rs.maxSpp;
  const double budget = fixedCount ? kFixedProbeSamples : kAdaptiveProbeBudget;
  const int affordable = int(std::sqrt(budget / (double(std::max(1, rs.maxSpp)) * aspect)));
  const int width =
      std::min(rs.width, std::max(kNarrowestProbe, std::min(kProbeWidth, affordable)));
  if (width < rs.width) {
    rs.height = std::max(8, int(std::lround(double(width) * aspect)));
    rs.width = width;
  }
  rs.threads = 1;
  renderer::Film film = renderer.renderFrame(0, rs);
  const double c3 = processCpuSeconds();
  Probe probe;
  probe.sceneSeconds = c1 - c0;
  probe.setupSeconds = c2 - c1;
  probe.width = rs.width;
  probe.table = rs.probeTable == renderer::ProbeTable::On;
  const double samples = film.stats.samples > 0 ? double(film.stats.samples)
                                                : double(rs.width) * rs.height * film.stats.sppMean;
  probe.samplesPerCoreSecond = samples / std::max(c3 - c2, 1e-6);
  probe.sppFraction = std::clamp(film.stats.sppMean / std::max(1, rs.maxSpp), 0.0, 1.0);
  return probe;
}

std::uint64_t roundUp(std::uint64_t value, std::uint64_t step) {
  return (value + step - 1) / step * step;
}

}  // namespace

ShardPlan planShards(const p::Protocol& protocol, const ShardPlanOptions& options) {
  if (options.shards < 1 || options.jobs < 1 || options.cores < 1)
    throw core::Error("plan.bad-option",
                      fmt::format("shards ({}), jobs ({}) and cores ({}) must each be at least 1",
                                  options.shards, options.jobs, options.cores));
  const std::vector<p::StimulusSpec> specs = p::expand(protocol);
  APPARATUS_CHECK(!specs.empty());

  ShardPlan plan;
  SynthesisSettings synthesis;
  synthesis.preview = options.preview;
  synthesis.protocolSeed = protocol.seed;

  // Each distinct render once: its cost and the shards that make it.
  struct Render {
    RenderCost cost;
    std::set<int> shards;
  };
  std::map<std::string, Render> renders;
  std::vector<ShardEstimate> shards(std::size_t(options.shards));
  for (int i = 0; i < options.shards; ++i) shards[std::size_t(i)].index = i + 1;
  std::map<std::string, std::vector<std::pair<int, std::string>>> membersOf;  // key -> (shard, id)
  std::uint64_t largestProbe = 0;
  const std::vector<int> shardOf = assignShards(specs, options.shards, options.preview);
  for (std::size_t n = 0; n < specs.size(); ++n) {
    const p::StimulusSpec& spec = specs[n];
    const int shard = shardOf[n];
    const std::string key =
        spec.stimulus.source ? "source/" + spec.id : renderKey(spec.stimulus, synthesis);
    auto [it, fresh] = renders.try_emplace(key);
    if (fresh) {
      it->second.cost = costOf(spec.stimulus, options.preview);
      largestProbe = std::max(largestProbe, it->second.cost.probeTexels);
    }
    it->second.shards.insert(shard);
    ShardEstimate& e = shards[std::size_t(shard - 1)];
    e.stimuli++;
    e.frames += it->second.cost.frames;
  }

  // The set exposure: every shard renders frame 0 of every distinct render at 64 px.
  const bool percentile =
      specs.front().stimulus.tonemap.exposureMode == p::ExposureMode::SetPercentile;
  int renderedCount = 0;
  for (const auto& [key, r] : renders) renderedCount += r.cost.rendered ? 1 : 0;
  const std::uint64_t exposureSamples = percentile
                                            ? std::uint64_t(renderedCount) * kExposureProbeSize *
                                                  kExposureProbeSize * kExposureProbeSpp
                                            : 0;
  const std::uint64_t exposureBytes =
      percentile ? std::uint64_t(renders.size()) * kExposureProbeSize * kExposureProbeSize * 16 : 0;

  // Rate: given, or measured on this machine.
  if (options.samplesPerCoreSecond > 0) {
    plan.samplesPerCoreSecond = options.samplesPerCoreSecond;
    plan.rateSource =
        fmt::format("given ({:.3g} samples per core-second)", options.samplesPerCoreSecond);
  }
  if (options.probe) {
    // Up to kProbes distinct renders spread over the expansion: the first, the last, the middle.
    std::vector<const p::StimulusSpec*> renderable;
    std::set<std::string> keys;
    for (const auto& spec : specs)
      if (!spec.stimulus.source && keys.insert(renderKey(spec.stimulus, synthesis)).second)
        renderable.push_back(&spec);
    std::vector<const p::StimulusSpec*> probes;
    if (!renderable.empty()) {
      for (std::size_t i : {std::size_t(0), renderable.size() - 1, renderable.size() / 2})
        if (std::find(probes.begin(), probes.end(), renderable[i]) == probes.end() &&
            int(probes.size()) < kProbes)
          probes.push_back(renderable[i]);
    }
    const p::ToneMapSpec& tone = specs.front().stimulus.tonemap;
    const double exposure = tone.exposureMode == p::ExposureMode::Fixed ? tone.exposure : 1.0;
    double rates = 0, scenes = 0, setups = 0, fraction = 0;
    int narrowest = kProbeWidth, widest = 0;
    bool tables = false;
    for (const auto* spec : probes) {
      Probe probe = probeRender(spec->stimulus, protocol.seed, options.preview, exposure);
      rates += probe.samplesPerCoreSecond;
      scenes += probe.sceneSeconds;
      setups += probe.setupSeconds;
      fraction = std::max(fraction, probe.sppFraction);
      narrowest = std::min(narrowest, probe.width);
      widest = std::max(widest, probe.width);
      tables = tables || probe.table;
    }
    if (!probes.empty()) {
      plan.sppFraction = fraction;
      plan.sceneSeconds = scenes / double(probes.size());
      plan.setupSeconds = setups / double(probes.size());
      if (plan.samplesPerCoreSecond <= 0) {
        plan.samplesPerCoreSecond = rates / double(probes.size());
        plan.rateSource = fmt::format("measured here on one core: {:.3g} samples per second",
                                      plan.samplesPerCoreSecond);
      }
      plan.rateSource += fmt::format(
          "; {} probe render{} {} px wide reached {:.0f} % of the spp budget; per render,"
          " scene {:.2f} and frame set-up {:.2f} core-seconds{}",
          probes.size(), probes.size() == 1 ? "" : "s",
          narrowest == widest ? fmt::format("{}", widest)
                              : fmt::format("{} to {}", narrowest, widest),
          100 * fraction, plan.sceneSeconds, plan.setupSeconds,
          tables ? " (probe tables built, not read from the disk cache)" : "");
    }
  }
  if (plan.rateSource.empty()) plan.rateSource = "no rate: times not estimated";

  auto finish = [&](ShardEstimate& e, const std::vector<const RenderCost*>& costs) {
    std::uint64_t largestRender = 0;
    for (const RenderCost* c : costs) {
      e.renders += c->rendered ? 1 : 0;
      e.pixels += c->pixels * std::uint64_t(c->poses);
      e.sampleBudget += c->samples * std::uint64_t(c->poses);
      const std::uint64_t perPixel = c->channels * 4;
      // The probe reflection table's build (renderer/probe_reflection.hpp) is counted as if it
      // overlapped the frames: generous, since it ends before the first frame.
      // A procedural probe is counted at the size of the shipped ones, 512 x 256.
      const std::uint64_t table =
          c->probeTable ? renderer::ProbeReflection::buildBytes(
                              c->probeTexels > 0 ? c->probeTexels : 512 * 256, 1)
                        : 0;
      // First-pass sums the renderer keeps for the second pass, at most kKeptSumsBytes.
      const std::uint64_t kept =
          std::min(renderer::Renderer::kKeptSumsBytes,
                   c->pixels * renderer::Renderer::kKeptSumsBytesPerPixel);
      const std::uint64_t held = std::uint64_t(c->poses) * c->pixels * perPixel +
                                 c->pixels * perPixel * 3 + c->geometryBytes + table + kept;
      largestRender = std::max(largestRender, held);
    }
    const int concurrent = std::min<int>(options.jobs, std::max<int>(1, int(costs.size())));
    // The process keeps the probe reflection tables it built, up to the cache's bound.
    bool anyTable = false;
    for (const RenderCost* c : costs) anyTable = anyTable || c->probeTable;
    const std::uint64_t tables = anyTable ? renderer::ProbeReflection::kCacheBytes : 0;
    e.memoryBytes = costs.empty() ? kProcessBytes
                                  : kProcessBytes + largestProbe * 32 + exposureBytes + tables +
                                        std::uint64_t(concurrent) * largestRender;
    for (const RenderCost* c : costs)
      e.expectedSamples +=
          std::uint64_t(double(c->samples) * plan.sppFraction) * std::uint64_t(c->poses);
    if (plan.samplesPerCoreSecond > 0 && !costs.empty()) {
      const double rate = plan.samplesPerCoreSecond * options.cores;
      // Core-seconds spread over the task's cores, as the table build and the samples are.
      // Every render of the set is built once more for the exposure pass, without tables.
      const double fixed = (double(e.renders) * (plan.sceneSeconds + plan.setupSeconds) +
                            double(renderedCount) * plan.sceneSeconds) /
                               double(options.cores) +
                           double(exposureSamples) / rate;
      e.seconds = fixed + double(e.expectedSamples) / rate;
      e.maxSeconds = fixed + double(e.sampleBudget) / rate;
    }
  };
  std::vector<std::vector<const RenderCost*>> perShard(shards.size());
  std::vector<const RenderCost*> all;
  for (const auto& [key, r] : renders) {
    all.push_back(&r.cost);
    for (int s : r.shards) perShard[std::size_t(s - 1)].push_back(&r.cost);
  }
  for (std::size_t i = 0; i < shards.size(); ++i) finish(shards[i], perShard[i]);
  plan.total.stimuli = int(specs.size());
  for (const auto& s : shards) plan.total.frames += s.frames;
  finish(plan.total, all);

  // The request: the largest shard, with margins.
  std::uint64_t memory = 0;
  double seconds = 0, maxSeconds = 0;
  const ShardEstimate* largest = &shards.front();
  for (const auto& s : shards) {
    if (std::tie(s.sampleBudget, s.frames, s.stimuli) >
        std::tie(largest->sampleBudget, largest->frames, largest->stimuli))
      largest = &s;
    memory = std::max(memory, s.memoryBytes);
    seconds = std::max(seconds, s.seconds);
    maxSeconds = std::max(maxSeconds, s.maxSeconds);
  }
  plan.largestShard = largest->index;
  plan.requestMemoryBytes = roundUp(memory + memory / 4, 64ull << 20);
  // Adaptive sampling cannot take more than the budget: the margin stops there (plus a quarter).
  const double asked = std::min(seconds * options.timeMargin, maxSeconds * 1.25);
  plan.requestMinutes = std::max(options.minMinutes, int(std::ceil(asked / 60.0)));
  plan.shards = std::move(shards);
  return plan;
}

}  // namespace apparatus::stimuli
