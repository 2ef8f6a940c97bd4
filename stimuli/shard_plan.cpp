#include "stimuli/shard_plan.hpp"

#include "core/error.hpp"
#include "core/image_io.hpp"
#include "protocols/stimulus_spec.hpp"
#include "renderer/render.hpp"
#include "stimuli/generate.hpp"
#include "stimuli/scene_mapping.hpp"
#include "stimuli/synthesize.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace apparatus::stimuli {
namespace p = apparatus::protocols;

namespace {

constexpr int kProbeSize = 48;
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
  double sceneSeconds = 0;
  double sppFraction = 1;  // mean spp reached / max spp
};

// Renders one stimulus small (kProbeSize px wide) with the sampling settings of the real run
// (noise target, min and max spp, preview caps), on one core; times the scene build and the
// samples, and notes how much of the spp budget adaptive sampling used.
Probe probeRender(const p::StimulusParams& params, std::uint64_t seed, bool preview,
                  double exposure) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  renderer::Scene scene = makeScene(params);
  renderer::Renderer renderer(scene);
  renderer::RenderSettings rs = makeRenderSettings(
      params.render, makeDisplayTransform(params.tonemap, exposure), seed, preview);
  // The set-up a full-size frame does belongs to the scene's time, and the small probe frame
  // must then trace the way full-size frames do.
  renderer.prepareFor(rs);
  rs.probeTable = renderer.usesProbeTable(rs) ? renderer::ProbeTable::On : renderer::ProbeTable::Off;
  const auto t1 = clock::now();
  rs.height = std::max(8, kProbeSize * rs.height / std::max(1, rs.width));
  rs.width = kProbeSize;
  rs.threads = 1;
  renderer::Film film = renderer.renderFrame(0, rs);
  const auto t2 = clock::now();
  Probe probe;
  probe.sceneSeconds = std::chrono::duration<double>(t1 - t0).count();
  const double seconds = std::chrono::duration<double>(t2 - t1).count();
  const double samples = film.stats.samples > 0 ? double(film.stats.samples)
                                                : double(rs.width) * rs.height * film.stats.sppMean;
  probe.samplesPerCoreSecond = samples / std::max(seconds, 1e-6);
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
    double rates = 0, scenes = 0, fraction = 0;
    for (const auto* spec : probes) {
      Probe probe = probeRender(spec->stimulus, protocol.seed, options.preview, exposure);
      rates += probe.samplesPerCoreSecond;
      scenes += probe.sceneSeconds;
      fraction = std::max(fraction, probe.sppFraction);
    }
    if (!probes.empty()) {
      plan.sppFraction = fraction;
      plan.sceneSeconds = scenes / double(probes.size());
      if (plan.samplesPerCoreSecond <= 0) {
        plan.samplesPerCoreSecond = rates / double(probes.size());
        plan.rateSource = fmt::format("measured here on one core: {:.3g} samples per second",
                                      plan.samplesPerCoreSecond);
      }
      plan.rateSource += fmt::format(
          "; {} probe render{} at {} px reached {:.0f} % of the spp budget, "
          "scene built in {:.2f} s",
          probes.size(), probes.size() == 1 ? "" : "s", kProbeSize, 100 * fraction,
          plan.sceneSeconds);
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
      const double fixed = double(e.renders) * plan.sceneSeconds +
                           double(renderedCount) * plan.sceneSeconds +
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
