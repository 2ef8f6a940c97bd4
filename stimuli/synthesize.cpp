#include "stimuli/synthesize.hpp"

#include "core/color.hpp"
#include "core/error.hpp"
#include "core/image_io.hpp"
#include "core/rng.hpp"
#include "core/sha256.hpp"
#include "renderer/render.hpp"
#include "stimuli/flow_warp.hpp"
#include "stimuli/halo_gain.hpp"
#include "stimuli/scene_mapping.hpp"
#include "stimuli/surface_flow.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

namespace apparatus::stimuli {
namespace p = apparatus::protocols;
using nlohmann::json;

std::string renderKey(const p::StimulusParams& params, const SynthesisSettings& settings) {
  json all = p::toJson(params);
  json key = json::object();
  for (const char* block : {"material", "shape", "lighting", "camera", "animation", "render"})
    if (all.contains(block)) key[block] = all[block];
  key["tonemap_kind"] = p::toString(params.tonemap.kind);
  key["exposure"] = p::normaliseNumber(settings.exposure);
  key["preview"] = settings.preview;
  key["protocol_seed"] = std::to_string(settings.protocolSeed);
  return core::sha256Hex(key.dump());
}

BaseFrames renderBase(const p::StimulusParams& params, const SynthesisSettings& settings) {
  auto start = std::chrono::steady_clock::now();
  renderer::Scene scene = makeScene(params);
  renderer::DisplayTransform display = makeDisplayTransform(params.tonemap, settings.exposure);
  const std::string key = renderKey(params, settings);
  renderer::RenderSettings rs = makeRenderSettings(
      params.render, display, core::deriveSeed(settings.protocolSeed, "render/" + key),
      settings.preview);
  rs.threads = settings.threads;
  renderer::Renderer renderer(scene);

  BaseFrames base;
  base.rendered = true;
  base.frameIndices = framesToRender(params.animation, settings.preview);
  base.fps = params.animation.kind == p::AnimationKind::None ? 0 : params.animation.fps;
  double sppSum = 0;
  // A frame that shows a pose already rendered (a rock passes each pose twice) is that render:
  // the renderer would give the same bytes again (renderer::poseFrame).
  std::map<int, std::size_t> renderedPose;  // pose frame -> index in base.images
  std::vector<double> imageSpp;             // per image, its mean spp
  for (std::size_t i = 0; i < base.frameIndices.size(); ++i) {
    const int pose = renderer::poseFrame(scene.animation, base.frameIndices[i]);
    if (auto it = renderedPose.find(pose); it != renderedPose.end()) {
      base.imageOf.push_back(it->second);
      sppSum += imageSpp[it->second];
      continue;
    }
    if (!settings.progressLabel.empty())
      rs.progressLabel =
          fmt::format("{} frame {}/{}", settings.progressLabel, i + 1, base.frameIndices.size());
    renderer::Film film = renderer.renderFrame(base.frameIndices[i], rs);
    sppSum += film.stats.sppMean;
    imageSpp.push_back(film.stats.sppMean);
    renderedPose[pose] = base.images.size();
    base.stats.maxSpp = std::max(base.stats.maxSpp, double(film.stats.sppMax));
    base.stats.noise = std::max(base.stats.noise, film.stats.noiseMax);
    base.imageOf.push_back(base.images.size());
    base.images.push_back(film.toImage());
  }
  base.stats.meanSpp = base.frameIndices.empty() ? 0 : sppSum / base.frameIndices.size();
  base.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return base;
}

BaseFrames loadSource(const p::SourceSpec& source) {
  BaseFrames base;
  base.frameIndices = {0};
  core::Image image;
  try {
    image = core::readImage(source.image.resolved, /*linearizePng=*/true);
  } catch (const core::Error& e) {
    throw core::Error(e.code(), fmt::format("{}: {}", source.image.written, e.message()),
                      source.image.loc, "check the file named by stimuli.source.image");
  }
  if (!image.hasChannel("R") && image.hasChannel("Y")) {
    auto y = image.channel("Y");
    std::vector<float> copy(y.begin(), y.end());
    for (const char* c : {"R", "G", "B"}) {
      int i = image.addChannel(c);
      std::copy(copy.begin(), copy.end(), image.channel(i).begin());
    }
    image.removeChannel("Y");
  }
  if (!source.mask.empty()) {
    core::Image mask;
    try {
      mask = core::readImage(source.mask.resolved, /*linearizePng=*/false);
    } catch (const core::Error& e) {
      throw core::Error(e.code(), fmt::format("{}: {}", source.mask.written, e.message()),
                        source.mask.loc, "check the file named by stimuli.source.mask");
    }
    if (mask.width() != image.width() || mask.height() != image.height())
      throw core::Error("source.mask-size",
                        fmt::format("mask {} is {} x {} but image {} is {} x {}",
                                    source.mask.written, mask.width(), mask.height(),
                                    source.image.written, image.width(), image.height()),
                        source.mask.loc, "the mask must have the image's size");
    const char* from = mask.hasChannel("Y") ? "Y" : mask.hasChannel("A") ? "A" : "R";
    auto m = mask.channel(from);
    int a = image.addChannel("A");
    auto dst = image.channel(a);
    for (std::size_t i = 0; i < dst.size(); ++i) dst[i] = std::clamp(m[i], 0.0f, 1.0f);
  } else if (!image.hasChannel("A")) {
    image.addChannel("A", 1.0f);
  }
  // External images carry straight alpha; stimuli in memory are premultiplied like renders.
  auto a = image.channel("A");
  for (const char* c : {"R", "G", "B"}) {
    auto v = image.channel(c);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] *= a[i];
  }
  base.imageOf.push_back(0);
  base.images.push_back(std::move(image));
  return base;
}

BaseFrames makeBase(const p::StimulusParams& params, const SynthesisSettings& settings) {
  if (params.source) return loadSource(*params.source);
  return renderBase(params, settings);
}

// Catmull-Rom weights for a sample at fraction t between p1 and p2.
static void catmullRom(double t, double w[4]) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
}

core::Image surfaceFlowNoise(int width, int height, double featureFraction, std::uint64_t seed) {
  APPARATUS_CHECK(width > 0 && height > 0 && featureFraction > 0);
  // One lattice value per feature; whole periods in both directions so the pattern tiles
  // (surface flows look it up with wrapping borders).
  const int nx = std::max(2, int(std::lround(1.0 / featureFraction)));
  const int ny = std::max(2, int(std::lround(double(nx) * height / width)));
  core::Pcg32 rng(seed, 7);
  std::vector<double> lattice(std::size_t(nx) * ny);
  for (double& v : lattice) v = rng.nextDouble();
  auto at = [&](int i, int j) {
    i = ((i % nx) + nx) % nx;
    j = ((j % ny) + ny) % ny;
    return lattice[std::size_t(j) * nx + i];
  };
  core::Image out(width, height, {"R", "G", "B"});
  auto r = out.channel("R");
  std::vector<double> values(r.size());
  double lo = 1e300, hi = -1e300;
  for (int y = 0; y < height; ++y) {
    const double v = (y + 0.5) / height * ny;
    const int j = int(std::floor(v));
    double wy[4];
    catmullRom(v - j, wy);
    for (int x = 0; x < width; ++x) {
      const double u = (x + 0.5) / width * nx;
      const int i = int(std::floor(u));
      double wx[4];
      catmullRom(u - i, wx);
      double sum = 0;
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a) sum += wx[a] * wy[b] * at(i + a - 1, j + b - 1);
      values[std::size_t(y) * width + x] = sum;
      lo = std::min(lo, sum);
      hi = std::max(hi, sum);
    }
  }
  const double span = hi > lo ? hi - lo : 1.0;
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = float((values[i] - lo) / span);
  std::copy(r.begin(), r.end(), out.channel("G").begin());
  std::copy(r.begin(), r.end(), out.channel("B").begin());
  return out;
}

static FlowWarpParams flowWarpParams(const p::FlowWarpSpec& spec) {
  FlowWarpParams params;
  params.alpha = spec.alpha;
  params.gamma = spec.gamma;
  params.estimator = spec.estimator == p::WarpEstimator::Mls ? FlowEstimator::Mls
                                                              : FlowEstimator::StructureTensor;
  return params;
}

// Mean luminance of the covered pixels (radiance, un-premultiplied); 0 when nothing is covered.
static double meanObjectLuminance(const core::Image& image) {
  auto r = image.channel("R"), g = image.channel("G"), b = image.channel("B");
  std::span<const float> a = image.hasChannel("A") ? image.channel("A") : std::span<const float>();
  double sum = 0, weight = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double c = a.empty() ? 1.0 : a[i];
    if (c <= 0) continue;
    sum += core::luminance(r[i], g[i], b[i]);  // premultiplied: c * radiance
    weight += c;
  }
  return weight > 0 ? sum / weight : 0.0;
}

// The `surface-flow` manipulation: the pattern deformed by the render's depth or normals,
// scaled to the object's mean luminance, blended over the object by `mix` times its coverage.
static core::Image applySurfaceFlow(const core::Image& current, const p::SurfaceFlowSpec& spec,
                                    std::uint64_t protocolSeed) {
  const int w = current.width(), h = current.height();
  const bool depth = spec.op == p::SurfaceFlowOperator::FirstOrder;
  for (const char* c : depth ? std::vector<const char*>{"Z", "A"}
                             : std::vector<const char*>{"N.x", "N.y", "N.z", "A"})
    if (!current.hasChannel(c))
      throw core::Error(
          "surface-flow.missing-buffer",
          fmt::format("surface-flow ({}) needs the render's '{}' channel, which this image lacks",
                      p::toString(spec.op), c),
          {}, "surface flows apply to renders, not to external source images");
  core::Image pattern;
  if (spec.pattern == p::SurfaceFlowPattern::File) {
    try {
      pattern = core::readImage(spec.patternFile.resolved, /*linearizePng=*/true);
    } catch (const core::Error& e) {
      throw core::Error(e.code(), fmt::format("{}: {}", spec.patternFile.written, e.message()),
                        spec.patternFile.loc, "check the file named by surface-flow pattern_file");
    }
    if (!pattern.hasChannel("R") && pattern.hasChannel("Y")) {
      for (const char* c : {"R", "G", "B"}) {
        int i = pattern.addChannel(c);
        std::copy(pattern.channel("Y").begin(), pattern.channel("Y").end(),
                  pattern.channel(i).begin());
      }
    }
    if (!pattern.hasChannel("R") || !pattern.hasChannel("G") || !pattern.hasChannel("B"))
      throw core::Error(
          "surface-flow.pattern-channels",
          fmt::format("{} has neither R, G, B nor Y channels", spec.patternFile.written),
          spec.patternFile.loc, "use an RGB or grey-scale PNG or EXR");
    pattern = pattern.selectChannels({"R", "G", "B"});
  } else {
    pattern = surfaceFlowNoise(w, h, spec.patternScale,
                               core::deriveSeed(protocolSeed, "surface-flow/pattern"));
  }
  // The pattern's mean is brought to the object's mean luminance, so it sits in the render's
  // radiance range whatever the exposure.
  double patternMean = 0;
  {
    auto r = pattern.channel("R"), g = pattern.channel("G"), b = pattern.channel("B");
    for (std::size_t i = 0; i < r.size(); ++i) patternMean += core::luminance(r[i], g[i], b[i]);
    patternMean /= double(r.size());
  }
  const double objectMean = meanObjectLuminance(current);
  const double scale = patternMean > 0 ? objectMean / patternMean : 0.0;

  SurfaceFlowParams params;
  params.order = depth ? 1 : 2;
  std::vector<SurfaceAnchor> anchors;
  for (const auto& a : spec.anchors) anchors.push_back({a[0] * (w - 1), a[1] * (h - 1)});
  params.depth.anchors = anchors;
  params.depth.gamma = spec.gamma;
  params.normal.anchors = anchors;
  params.normal.alpha = spec.alpha;
  params.normal.beta = spec.beta;
  core::Image deformed = surfaceFlow(pattern, current, params);

  core::Image out = current;
  auto cover = deformed.channel("A");
  for (const char* c : {"R", "G", "B"}) {
    auto src = deformed.channel(c);
    auto dst = out.channel(c);
    for (std::size_t i = 0; i < dst.size(); ++i) {
      // deformed = coverage * pattern (0 off the surface); dst is premultiplied by coverage.
      const float m = float(spec.mix) * cover[i];
      dst[i] = dst[i] * (1.0f - m) + float(spec.mix) * float(scale) * src[i];
    }
  }
  out.attributes()["apparatus.surface_flow"] =
      fmt::format("{} gamma={} alpha={} beta={} mix={}", p::toString(spec.op), spec.gamma,
                  spec.alpha, spec.beta, spec.mix);
  return out;
}

core::Image applyManipulations(const core::Image& frame,
                               const std::vector<p::ManipulationSpec>& manipulations,
                               std::uint64_t protocolSeed) {
  core::Image current = frame;
  for (const auto& m : manipulations) {
    try {
      switch (m.kind) {
        case p::ManipulationKind::FlowWarp: {
          FlowWarpParams params = flowWarpParams(m.flowWarp);
          validate(params);
          core::Image maskImage;
          const core::Image* mask = nullptr;
          if (m.flowWarp.mask == p::WarpMask::Alpha && current.hasChannel("A")) {
            maskImage = current.selectChannels({"A"});
            mask = &maskImage;
          } else if (m.flowWarp.mask == p::WarpMask::File) {
            maskImage = core::readImage(m.flowWarp.maskFile.resolved, false);
            mask = &maskImage;
          }
          current = flowWarp(current, params, mask);
          break;
        }
        case p::ManipulationKind::HaloGain:
          current = haloGain(current, HaloGainParams{m.haloGain.gain});
          break;
        case p::ManipulationKind::SurfaceFlow:
          current = applySurfaceFlow(current, m.surfaceFlow, protocolSeed);
          break;
      }
    } catch (const core::Error& e) {
      if (!e.location().file.empty() || m.loc.file.empty()) throw;
      throw core::Error(e.code(), e.message(), m.loc, e.hint());
    }
  }
  return current;
}

core::Image toneMap(const core::Image& linear, const renderer::DisplayTransform& display) {
  core::Image out(linear.width(), linear.height(), {"R", "G", "B", "A"});
  out.attributes() = linear.attributes();
  const bool hasAlpha = linear.hasChannel("A");
  std::span<const float> alpha = hasAlpha ? linear.channel("A") : std::span<const float>();
  for (const char* c : {"R", "G", "B"}) {
    auto src = linear.channel(c);
    auto dst = out.channel(c);
    for (std::size_t i = 0; i < src.size(); ++i) {
      float a = hasAlpha ? alpha[i] : 1.0f;
      dst[i] = a > 0 ? float(display.apply(src[i] / a)) : 0.0f;
    }
  }
  auto dstA = out.channel("A");
  for (std::size_t i = 0; i < dstA.size(); ++i)
    dstA[i] = hasAlpha ? std::clamp(alpha[i], 0.0f, 1.0f) : 1.0f;
  return out;
}

double exposureFromPercentile(const std::vector<const core::Image*>& frames, double percentile,
                              double to, renderer::ToneOperator tone) {
  std::vector<float> values;
  for (const core::Image* f : frames) {
    auto r = f->channel("R"), g = f->channel("G"), b = f->channel("B");
    std::span<const float> a = f->hasChannel("A") ? f->channel("A") : std::span<const float>();
    for (std::size_t i = 0; i < r.size(); ++i) {
      float cover = a.empty() ? 1.0f : a[i];
      if (cover < 0.5f) continue;
      values.push_back(float(core::luminance(r[i], g[i], b[i]) / cover));
    }
  }
  if (values.empty()) return 1.0;
  std::size_t k = std::min(values.size() - 1,
                           std::size_t(std::floor(percentile / 100.0 * (values.size() - 1))));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  double level = values[k];
  if (!(level > 0)) return 1.0;
  // Invert the tone operator: which input x gives display value `to` before the transfer curve.
  double x = to;
  if (tone == renderer::ToneOperator::Reinhard) x = to / (1 - std::min(to, 0.999));
  else if (tone == renderer::ToneOperator::Filmic) {
    renderer::DisplayTransform t{1.0, renderer::ToneOperator::Filmic,
                                 renderer::TransferCurve::Linear};
    double lo = 0, hi = 64;
    for (int i = 0; i < 100; ++i) {
      double mid = 0.5 * (lo + hi);
      (t.apply(mid) < to ? lo : hi) = mid;
    }
    x = 0.5 * (lo + hi);
  }
  return x / level;
}

}  // namespace apparatus::stimuli
