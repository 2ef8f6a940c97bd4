#include "stimuli/flow_warp.hpp"

#include "core/color.hpp"
#include "core/error.hpp"
#include "stimuli/flow_smoothing.hpp"
#include "stimuli/mls_gradient.hpp"
#include "stimuli/parallel.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

namespace apparatus::stimuli {

namespace {

// Floor of the local standard deviation of log lambda in local adaptation: log-contrasts much
// below it (flat, noisy regions) are not amplified to full strength.
constexpr double kAdaptationFloor = 0.05;
// lambda is offset by this fraction of its 99th percentile before the logarithm.
constexpr double kLambdaOffset = 1e-3;
// Memory the ladder's tensors may take to be reused between scale selection and step 3.
constexpr double kMaxKeptTensorBytes = 384.0 * 1024 * 1024;

// Accumulates the wall time of consecutive steps under their names.
class Stopwatch {
 public:
  explicit Stopwatch(std::vector<std::pair<std::string, double>>& out)
      : m_out(out), m_last(std::chrono::steady_clock::now()) {}
  void lap(const char* name) {
    auto now = std::chrono::steady_clock::now();
    m_out.emplace_back(name, std::chrono::duration<double>(now - m_last).count());
    m_last = now;
  }

 private:
  std::vector<std::pair<std::string, double>>& m_out;
  std::chrono::steady_clock::time_point m_last;
};

double percentile(const Plane& p, const Plane* mask, double q) {
  std::vector<float> v;
  v.reserve(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!mask || mask->data[i] >= 0.5f) v.push_back(p.data[i]);
  if (v.empty()) return 0.0;
  // NOLINTNEXTLINE(bugprone-incorrect-roundings): q >= 0, so this rounds to nearest.
  std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

void requireRange(double v, double lo, double hi, const char* name) {
  if (!(v >= lo && v <= hi))
    throw core::Error("warp.invalid-parameter",
                      fmt::format("{} = {} is outside [{}, {}]", name, v, lo, hi), {},
                      fmt::format("choose {} between {} and {}", name, lo, hi));
}

}  // namespace

void validate(const FlowWarpParams& p) {
  requireRange(p.alpha, -2.0, 2.0, "alpha");
  requireRange(p.gamma, 0.0, 1.5, "gamma");
  requireRange(p.minScale, 0.25, 256.0, "min scale");
  if (p.maxScale != 0.0) requireRange(p.maxScale, p.minScale, 512.0, "max scale");
  requireRange(p.levelsPerOctave, 1, 8, "levels per octave");
  requireRange(p.scaleSmoothing, 0.0, 8.0, "scale smoothing");
  requireRange(p.derivativeRatio, 0.1, 2.0, "derivative ratio");
  requireRange(p.continuation, 0.0, 8.0, "continuation");
  requireRange(p.adaptation, 0.25, 16.0, "adaptation");
  requireRange(p.flowSmoothing, 0.0, 4.0, "flow smoothing");
  requireRange(p.displacementSmoothing, 0.0, 4.0, "displacement smoothing");
  requireRange(p.stepPixels, 0.05, 2.0, "step");
  requireRange(p.minJacobian, 0.0, 0.9, "min Jacobian");
}

Plane maskWeight(const core::Image& mask, int width, int height) {
  if (mask.width() != width || mask.height() != height)
    throw core::Error("warp.mask-size",
                      fmt::format("the mask is {} x {} pixels but the image is {} x {}",
                                  mask.width(), mask.height(), width, height),
                      {}, "give a mask of the same size as the image");
  if (mask.channelCount() == 0)
    throw core::Error("warp.mask-channels", "the mask has no channel", {},
                      "give a gray-scale mask (channel Y, A or R)");
  int c = -1;
  for (const char* name : {"Y", "A", "R"})
    if (c < 0) c = mask.channelIndex(name);
  if (c < 0) c = 0;
  Plane m(width, height);
  auto src = mask.channel(c);
  for (std::size_t i = 0; i < m.size(); ++i) {
    float v = src[i];
    m.data[i] = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
  }
  return m;
}

Plane luminancePlane(const core::Image& image) {
  Plane y(image.width(), image.height());
  if (image.hasChannel("R") && image.hasChannel("G") && image.hasChannel("B")) {
    auto r = image.channel("R"), g = image.channel("G"), b = image.channel("B");
    for (std::size_t i = 0; i < y.size(); ++i) y.data[i] = float(core::luminance(r[i], g[i], b[i]));
    return y;
  }
  int c = image.channelIndex("Y");
  for (int i = 0; c < 0 && i < image.channelCount(); ++i)
    if (image.channelNames()[i] != "A") c = i;
  if (c < 0)
    throw core::Error("warp.no-colour", "the image has no colour or gray channel to analyse", {},
                      "give an image with R, G, B or Y channels");
  auto src = image.channel(c);
  std::copy(src.begin(), src.end(), y.data.begin());
  return y;
}

Plane analysisChannel(const core::Image& image, const Plane* mask) {
  Plane y = luminancePlane(image);
  for (float& v : y.data) v = std::isfinite(v) ? std::max(v, 0.0f) : 0.0f;
  double ref = percentile(y, mask, 0.99);
  if (!(ref > 0.0)) ref = 1.0;
  for (float& v : y.data) v = float(std::cbrt(v / ref));
  return y;
}

ScaleLadder warpLadder(int width, int height, const FlowWarpParams& p) {
  double maxScale = p.maxScale > 0.0 ? p.maxScale : std::min(32.0, std::min(width, height) / 8.0);
  maxScale = std::max(maxScale, p.minScale);
  return ScaleLadder::spanning(p.minScale, maxScale, p.levelsPerOctave);
}

ScaleSelection selectScale(const Plane& analysis, const ScaleLadder& ladder, double gamma,
                           double smoothingSigma, double derivativeRatio, const Plane* mask,
                           std::vector<TensorField>* levels) {
  if (levels) levels->clear();
  const int w = analysis.width, h = analysis.height;
  Plane best(w, h, -1.0f), bestLevel(w, h, 0.0f), prevAtBest(w, h, -1.0f), nextAtBest(w, h, -1.0f),
      prev(w, h, -1.0f);
  forEachTensorLevel(
      analysis, ladder, 0, ladder.levels - 1, derivativeRatio, mask,
      [&](int k, const TensorField& t) {
        // Scale-normalised response (Lindeberg's gamma-normalised derivatives).
        const float norm = float(std::pow(derivativeRatio * ladder.sigma(k), 2.0 * gamma));
        for (std::size_t i = 0; i < best.size(); ++i) {
          const float r = norm * maxEigenvalue2(t.xx.data[i], t.xy.data[i], t.yy.data[i]);
          if (r > best.data[i]) {
            prevAtBest.data[i] = k > 0 ? prev.data[i] : -1.0f;
            best.data[i] = r;
            bestLevel.data[i] = float(k);
            nextAtBest.data[i] = -1.0f;
          } else if (bestLevel.data[i] == float(k - 1)) {
            nextAtBest.data[i] = r;
          }
          prev.data[i] = r;
        }
        if (levels) levels->push_back(t);
      });
  ScaleSelection sel{Plane(w, h), Plane(w, h), Plane(w, h)};
  Plane logScale(w, h);
  const double log2Min = std::log2(ladder.minSigma);
  double sumC = 0.0, sumCL = 0.0;
  for (std::size_t i = 0; i < best.size(); ++i) {
    double t = bestLevel.data[i];
    const double p = prevAtBest.data[i], b = best.data[i], n = nextAtBest.data[i];
    if (p >= 0.0 && n >= 0.0) {
      const double den = p - 2.0 * b + n;
      if (den < 0.0) t += std::clamp(0.5 * (p - n) / den, -0.5, 0.5);
    }
    const double l2 = log2Min + t / ladder.levelsPerOctave;
    logScale.data[i] = float(l2);
    sel.rawScale.data[i] = float(std::exp2(l2));
    double c = std::sqrt(std::max(0.0, b));
    if (mask) c *= mask->data[i];
    sel.confidence.data[i] = float(c);
    sumC += c;
    sumCL += c * l2;
  }
  const double fallback =
      sumC > 0.0 ? sumCL / sumC : log2Min + 0.5 * (ladder.levels - 1) / ladder.levelsPerOctave;
  Plane num(w, h);
  for (std::size_t i = 0; i < num.size(); ++i)
    num.data[i] = sel.confidence.data[i] * logScale.data[i];
  num = gaussianBlurPyramid(num, smoothingSigma);
  Plane den = gaussianBlurPyramid(sel.confidence, smoothingSigma);
  // A tiny share of the global mean keeps regions without any structure well defined.
  const double prior = 1e-4 * (sumC / std::max<std::size_t>(1, best.size()));
  const double lo = ladder.minSigma, hi = ladder.sigma(ladder.levels - 1);
  for (std::size_t i = 0; i < num.size(); ++i) {
    const double l2 = (num.data[i] + prior * fallback) / (den.data[i] + prior);
    const double v = std::isfinite(l2) ? std::exp2(l2) : std::exp2(fallback);
    sel.scale.data[i] = float(std::clamp(v, lo, hi));
  }
  return sel;
}

Plane localAdaptation(const Plane& lambda, const Plane& scale, const ScaleLadder& ladder,
                      double factor, const Plane* mask) {
  const int w = lambda.width, h = lambda.height;
  const double offset = kLambdaOffset * std::max(0.0, percentile(lambda, mask, 0.99)) + 1e-30;
  Plane l(w, h);
  double sum = 0.0, count = 0.0;
  for (std::size_t i = 0; i < l.size(); ++i) {
    l.data[i] = float(std::log(std::max(0.0f, lambda.data[i]) + offset));
    const double m = mask ? mask->data[i] : 1.0;
    sum += m * l.data[i];
    count += m;
  }
  // Centring on the global mean first keeps the local statistics below well conditioned.
  const float globalMean = float(count > 0.0 ? sum / count : 0.0);
  for (float& v : l.data) v -= globalMean;
  Plane ones;
  if (!mask) ones = Plane(w, h, 1.0f);
  const Plane& weight = mask ? *mask : ones;
  Plane mean = std::move(weightedBlurAtScale({&l}, weight, scale, ladder, factor)[0]);
  Plane sq(w, h);
  for (std::size_t i = 0; i < sq.size(); ++i) {
    const float d = l.data[i] - mean.data[i];
    sq.data[i] = d * d;
  }
  Plane var = std::move(weightedBlurAtScale({&sq}, weight, scale, ladder, factor)[0]);
  Plane out(w, h);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (mask && mask->data[i] <= 0.0f) continue;
    out.data[i] = float((l.data[i] - mean.data[i]) /
                        (std::sqrt(std::max(0.0f, var.data[i])) + kAdaptationFloor));
  }
  return out;
}

Gradient guidingFlow(const Plane& adapted, const Plane& scale, const ScaleLadder& ladder,
                     double factor) {
  if (factor <= 0.0) return centralGradient(adapted);
  return centralGradient(blurAtScale(adapted, scale, ladder, factor));
}

Gradient displaceAlongFlow(const Gradient& flow, const Plane& scale, const Plane& speed,
                           double alpha, double stepPixels) {
  const int w = scale.width, h = scale.height;
  Plane ux(w, h), uy(w, h);
  for (std::size_t i = 0; i < ux.size(); ++i) {
    const double s = scale.data[i];
    const double gx = s * flow.gx.data[i], gy = s * flow.gy.data[i];
    const double k = s * speed.data[i] / std::sqrt(1.0 + gx * gx + gy * gy);
    ux.data[i] = float(k * gx);
    uy.data[i] = float(k * gy);
  }
  Gradient d{Plane(w, h), Plane(w, h)};
  if (alpha == 0.0) return d;
  parallelRows(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < w; ++x) {
        // The velocity varies over s pixels: steps of s / 8 (at least stepPixels) resolve it.
        const double stepLength = std::max(stepPixels, scale(x, y) / 8.0);
        const int steps = std::max(1, int(std::ceil(std::abs(alpha) * scale(x, y) / stepLength)));
        const double dt = alpha / steps;
        double px = x, py = y;
        for (int i = 0; i < steps; ++i) {
          const double mx = px + 0.5 * dt * sampleBilinear(ux, px, py);
          const double my = py + 0.5 * dt * sampleBilinear(uy, px, py);
          px += dt * sampleBilinear(ux, mx, my);
          py += dt * sampleBilinear(uy, mx, my);
        }
        d.gx(x, y) = float(px - x);
        d.gy(x, y) = float(py - y);
      }
  });
  return d;
}

Plane jacobianDeterminant(const Plane& dispX, const Plane& dispY) {
  Gradient gx = centralGradient(dispX), gy = centralGradient(dispY);
  Plane det(dispX.width, dispX.height);
  for (std::size_t i = 0; i < det.size(); ++i)
    det.data[i] = (1.0f + gx.gx.data[i]) * (1.0f + gy.gy.data[i]) - gx.gy.data[i] * gy.gx.data[i];
  return det;
}

double foldFreeFactor(const Plane& dispX, const Plane& dispY, double minDet) {
  Gradient gx = centralGradient(dispX), gy = centralGradient(dispY);
  const double c = 1.0 - minDet;
  double factor = 1.0;
  for (std::size_t i = 0; i < dispX.size(); ++i) {
    // det(I + f A) = 1 + f tr A + f^2 det A; find where it first reaches minDet for f in (0, 1].
    const double a11 = gx.gx.data[i], a12 = gx.gy.data[i], a21 = gy.gx.data[i], a22 = gy.gy.data[i];
    const double tr = a11 + a22, dt = a11 * a22 - a12 * a21;
    double root = std::numeric_limits<double>::infinity();
    if (std::abs(dt) < 1e-12) {
      if (tr < 0.0) root = -c / tr;
    } else {
      const double disc = tr * tr - 4.0 * dt * c;
      if (disc >= 0.0) {
        const double sq = std::sqrt(disc);
        for (double r : {(-tr - sq) / (2.0 * dt), (-tr + sq) / (2.0 * dt)})
          if (r > 0.0) root = std::min(root, r);
      }
    }
    if (root < factor) factor = root;
  }
  return factor >= 1.0 ? 1.0 : std::max(0.0, 0.999 * factor);
}

double compressionIndex(const core::Image& image, const Plane* mask, double sigma) {
  Plane lambda = maxEigenvalue(structureTensor(analysisChannel(image, mask), 0.5 * sigma, sigma));
  double sumSquared = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < lambda.size(); ++i) {
    if (mask && mask->data[i] < 0.5f) continue;
    sumSquared += double(lambda.data[i]) * lambda.data[i];
    sum += lambda.data[i];
  }
  return sum > 0.0 ? sumSquared / sum : 0.0;
}

FlowWarpResult flowWarpDetailed(const core::Image& image, const FlowWarpParams& params,
                                const core::Image* maskImage) {
  validate(params);
  const int w = image.width(), h = image.height();
  FlowWarpResult result;
  FlowWarpFields& f = result.fields;
  Plane maskStorage;
  const Plane* mask = nullptr;
  if (maskImage) {
    maskStorage = maskWeight(*maskImage, w, h);
    mask = &maskStorage;
  }
  f.mask = mask ? *mask : Plane(w, h, 1.0f);
  if (params.alpha == 0.0 || image.empty()) {
    result.image = image;
    f.dispX = Plane(w, h);
    f.dispY = Plane(w, h);
    return result;
  }

  const ScaleLadder ladder = warpLadder(w, h, params);
  Stopwatch clock(result.stepSeconds);
  f.analysis = analysisChannel(image, mask);
  // The tensors of the ladder are kept for step 3 unless they would take too much memory.
  std::vector<TensorField> levels;
  const bool keep = double(w) * h * ladder.levels * 3 * sizeof(float) <= kMaxKeptTensorBytes;
  ScaleSelection sel = selectScale(f.analysis, ladder, params.gamma,
                                   params.scaleSmoothing * ladder.sigma(ladder.levels - 1),
                                   params.derivativeRatio, mask, keep ? &levels : nullptr);
  f.scale = std::move(sel.scale);
  clock.lap("scale selection");
  if (params.estimator == FlowEstimator::Mls) {
    levels.clear();
    Plane support = f.scale;
    for (float& v : support.data) v = float(std::min(2.0 * v, kMaxMlsSupport));
    MlsGradientParams mls;
    mls.basis = MlsBasis::IsotropicLinear;
    mls.derivativeSigma = std::max(0.7, params.derivativeRatio * percentile(f.scale, mask, 0.5));
    MlsGradientField field = mlsGradientField(f.analysis, mls, &support);
    f.lambdaRaw = Plane(w, h);
    for (std::size_t i = 0; i < f.lambdaRaw.size(); ++i) {
      const double r = std::max(1.0, double(support.data[i]));
      f.lambdaRaw.data[i] = float(field.alignment.data[i] / (std::numbers::pi * r * r / 3.0));
    }
    f.lambda = f.lambdaRaw;
    clock.lap("MLS gradient field");
  } else {
    TensorField tensor;
    if (keep) {
      LevelMap map = levelMap(f.scale, ladder);
      tensor = TensorField(w, h);
      for (int k = map.first; k <= map.last; ++k) {
        accumulateLevel(tensor.xx, levels[k].xx, map, k);
        accumulateLevel(tensor.xy, levels[k].xy, map, k);
        accumulateLevel(tensor.yy, levels[k].yy, map, k);
      }
      levels.clear();
    } else {
      tensor = tensorAtScale(f.analysis, f.scale, ladder, params.derivativeRatio, mask);
    }
    f.lambdaRaw = maxEigenvalue(tensor);
    clock.lap("structure tensor");
    if (params.continuation > 0.0) {
      Plane sigma = f.scale;
      for (float& v : sigma.data) v *= float(params.continuation);
      tensor = flowGuidedSmoothing(tensor, sigma, mask);
    }
    f.lambda = params.continuation > 0.0 ? maxEigenvalue(tensor) : f.lambdaRaw;
    clock.lap("continuation");
  }
  f.lambdaAdapted = localAdaptation(f.lambda, f.scale, ladder, params.adaptation, mask);
  clock.lap("local adaptation");
  Gradient flow = guidingFlow(f.lambdaAdapted, f.scale, ladder, params.flowSmoothing);
  clock.lap("guiding flow");

  // Speed falls to zero at the image frame (over s pixels) and where the mask, blurred at s / 2,
  // crosses one half: trajectories then never leave the image or the object.
  Plane speed(w, h, 1.0f);
  if (mask) {
    speed = blurAtScale(*mask, f.scale, ladder, 0.5);
    for (float& v : speed.data) v = std::clamp(2.0f * v - 1.0f, 0.0f, 1.0f);
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double border = std::min(std::min(x, w - 1 - x), std::min(y, h - 1 - y));
      const double t = std::clamp(border / std::max(1.0, double(f.scale(x, y))), 0.0, 1.0);
      speed(x, y) *= float(t * t * (3.0 - 2.0 * t));
    }
  Gradient d = displaceAlongFlow(flow, f.scale, speed, params.alpha, params.stepPixels);
  clock.lap("displacement");
  if (params.displacementSmoothing > 0.0) {
    std::vector<Plane> s = blurAtScale(std::vector<const Plane*>{&d.gx, &d.gy}, f.scale, ladder,
                                       params.displacementSmoothing);
    d.gx = std::move(s[0]);
    d.gy = std::move(s[1]);
  }
  // Smoothing spreads displacement from the interior across the frame and the mask border;
  // the same fall-off brings it back to zero there, so no lookup leaves the image or the object.
  for (std::size_t i = 0; i < d.gx.size(); ++i) {
    d.gx.data[i] *= speed.data[i];
    d.gy.data[i] *= speed.data[i];
  }
  clock.lap("displacement smoothing");
  result.shrink = foldFreeFactor(d.gx, d.gy, params.minJacobian);
  if (result.shrink < 1.0)
    for (std::size_t i = 0; i < d.gx.size(); ++i) {
      d.gx.data[i] *= float(result.shrink);
      d.gy.data[i] *= float(result.shrink);
    }
  Plane det = jacobianDeterminant(d.gx, d.gy);
  result.minJacobian = *std::min_element(det.data.begin(), det.data.end());
  f.flowX = std::move(flow.gx);
  f.flowY = std::move(flow.gy);

  Plane mapX(w, h), mapY(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      mapX(x, y) = float(x) + d.gx(x, y);
      mapY(x, y) = float(y) + d.gy(x, y);
    }
  clock.lap("fold-over guard");
  RemapOptions options{params.interpolation, Border::Clamp, params.clampToNeighbours};
  core::Image warped = remap(image, mapX, mapY, options);
  if (mask) {
    for (int c = 0; c < image.channelCount(); ++c) {
      auto src = image.channel(c);
      auto dst = warped.channel(c);
      for (std::size_t i = 0; i < dst.size(); ++i) {
        const float m = mask->data[i];
        if (m <= 0.0f)
          dst[i] = src[i];
        else if (m < 1.0f)
          dst[i] = src[i] + m * (dst[i] - src[i]);
      }
    }
  }
  clock.lap("resampling");
  f.dispX = std::move(d.gx);
  f.dispY = std::move(d.gy);
  result.image = std::move(warped);
  return result;
}

core::Image flowWarp(const core::Image& image, const FlowWarpParams& params,
                     const core::Image* mask) {
  return std::move(flowWarpDetailed(image, params, mask).image);
}

}  // namespace apparatus::stimuli
