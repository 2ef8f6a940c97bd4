#include "stimuli/filters.hpp"

#include "core/error.hpp"
#include "stimuli/parallel.hpp"

#include <algorithm>
#include <cmath>

namespace apparatus::stimuli {

namespace {

// The inner loops of the separable blur, compiled for AVX2 as well as the baseline and chosen at
// load time. Each output element goes through the same operations in the same order in both
// versions (no fused multiply-add), so the results are identical bit for bit. Not under
// ThreadSanitizer: it instruments the load-time resolver, which then runs before its runtime is
// up and crashes the program before main.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
#define APPARATUS_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define APPARATUS_SIMD_CLONES
#endif

APPARATUS_SIMD_CLONES
void scaleRow(float* __restrict acc, const float* __restrict c, float k, int n) {
  for (int x = 0; x < n; ++x) acc[x] = k * c[x];
}

APPARATUS_SIMD_CLONES
void addSymmetricTaps(float* __restrict acc, const float* __restrict a, const float* __restrict b,
                      float k, int n) {
  for (int x = 0; x < n; ++x) acc[x] += k * (a[x] + b[x]);
}

}  // namespace

std::vector<float> gaussianHalfKernel(double sigma) {
  if (!(sigma > 0.0)) return {1.0f};
  const int radius = std::max(1, int(std::ceil(3.0 * sigma)));
  std::vector<double> w(radius + 1);
  double sum = 0.0;
  for (int k = 0; k <= radius; ++k) {
    w[k] = std::exp(-0.5 * double(k) * k / (sigma * sigma));
    sum += k == 0 ? w[k] : 2.0 * w[k];
  }
  std::vector<float> out(radius + 1);
  for (int k = 0; k <= radius; ++k) out[k] = float(w[k] / sum);
  return out;
}

Plane gaussianBlurX(const Plane& in, double sigma) {
  const std::vector<float> kernel = gaussianHalfKernel(sigma);
  const int r = int(kernel.size()) - 1;
  if (r == 0) return in;
  Plane out(in.width, in.height);
  const int w = in.width;
  parallelRows(in.height, [&](int y0, int y1) {
    std::vector<float> pad(std::size_t(w) + 2 * r);
    for (int y = y0; y < y1; ++y) {
      const float* src = in.row(y);
      std::copy(src, src + w, pad.data() + r);
      for (int i = 0; i < r; ++i) {
        pad[i] = src[reflectIndex(i - r, w)];
        pad[r + w + i] = src[reflectIndex(w + i, w)];
      }
      float* acc = out.row(y);
      const float* centre = pad.data() + r;
      scaleRow(acc, centre, kernel[0], w);
      for (int j = 1; j <= r; ++j) addSymmetricTaps(acc, centre - j, centre + j, kernel[j], w);
    }
  });
  return out;
}

Plane gaussianBlurY(const Plane& in, double sigma) {
  const std::vector<float> kernel = gaussianHalfKernel(sigma);
  const int r = int(kernel.size()) - 1;
  if (r == 0) return in;
  Plane out(in.width, in.height);
  const int w = in.width, h = in.height;
  parallelRows(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      float* acc = out.row(y);
      scaleRow(acc, in.row(y), kernel[0], w);
      for (int j = 1; j <= r; ++j)
        addSymmetricTaps(acc, in.row(reflectIndex(y - j, h)), in.row(reflectIndex(y + j, h)),
                         kernel[j], w);
    }
  });
  return out;
}

Plane gaussianBlur(const Plane& in, double sigma) {
  if (!(sigma > 0.0)) return in;
  return gaussianBlurY(gaussianBlurX(in, sigma), sigma);
}

int pyramidFactor(double sigma) {
  int f = 1;
  while (sigma / (2 * f) >= kPyramidSigma) f *= 2;
  return f;
}

Plane downsampleBox(const Plane& in, int f) {
  if (f <= 1) return in;
  const int w = (in.width + f - 1) / f, h = (in.height + f - 1) / f;
  Plane out(w, h);
  parallelRows(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < w; ++x) {
        double sum = 0.0;
        int n = 0;
        for (int j = y * f; j < std::min(in.height, (y + 1) * f); ++j)
          for (int i = x * f; i < std::min(in.width, (x + 1) * f); ++i) {
            sum += in(i, j);
            ++n;
          }
        out(x, y) = float(sum / n);
      }
  });
  return out;
}

Plane upsampleBilinear(const Plane& coarse, int f, int width, int height) {
  if (f <= 1 && coarse.width == width && coarse.height == height) return coarse;
  Plane out(width, height);
  const double offset = 0.5 * (f - 1);
  parallelRows(height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const double cy = std::clamp((y - offset) / f, 0.0, double(coarse.height - 1));
      const int j0 = std::min(int(cy), coarse.height - 1), j1 = std::min(j0 + 1, coarse.height - 1);
      const float v = float(cy - j0);
      const float* r0 = coarse.row(j0);
      const float* r1 = coarse.row(j1);
      float* o = out.row(y);
      for (int x = 0; x < width; ++x) {
        const double cx = std::clamp((x - offset) / f, 0.0, double(coarse.width - 1));
        const int i0 = std::min(int(cx), coarse.width - 1), i1 = std::min(i0 + 1, coarse.width - 1);
        const float u = float(cx - i0);
        const float a = r0[i0] + u * (r0[i1] - r0[i0]);
        const float b = r1[i0] + u * (r1[i1] - r1[i0]);
        o[x] = a + v * (b - a);
      }
    }
  });
  return out;
}

Plane gaussianBlurPyramid(const Plane& in, double sigma) {
  const int f = pyramidFactor(sigma);
  if (f == 1) return gaussianBlur(in, sigma);
  const double coarse = std::sqrt(std::max(0.0, sigma * sigma - (double(f) * f - 1.0) / 12.0)) / f;
  return upsampleBilinear(gaussianBlur(downsampleBox(in, f), coarse), f, in.width, in.height);
}

Gradient centralGradient(const Plane& in) {
  const int w = in.width, h = in.height;
  Gradient g{Plane(w, h), Plane(w, h)};
  parallelRows(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const float* c = in.row(y);
      const float* up = in.row(reflectIndex(y - 1, h));
      const float* down = in.row(reflectIndex(y + 1, h));
      float* gx = g.gx.row(y);
      float* gy = g.gy.row(y);
      // Mirrored borders make the difference across the first and last column zero.
      gx[0] = 0.0f;
      for (int x = 1; x < w - 1; ++x) gx[x] = 0.5f * (c[x + 1] - c[x - 1]);
      gx[w - 1] = 0.0f;
      for (int x = 0; x < w; ++x) gy[x] = 0.5f * (down[x] - up[x]);
    }
  });
  return g;
}

Gradient gaussianGradient(const Plane& in, double sigma) {
  return centralGradient(gaussianBlur(in, sigma));
}

double ScaleLadder::sigma(int level) const {
  return minSigma * std::exp2(double(level) / levelsPerOctave);
}

double ScaleLadder::level(double s) const {
  if (!(s > minSigma)) return 0.0;
  double t = levelsPerOctave * std::log2(s / minSigma);
  return std::min(t, double(levels - 1));
}

ScaleLadder ScaleLadder::spanning(double minSigma, double maxSigma, int levelsPerOctave) {
  APPARATUS_CHECK(minSigma > 0.0);
  APPARATUS_CHECK_GE(levelsPerOctave, 1);
  ScaleLadder ladder{minSigma, levelsPerOctave, 1};
  if (maxSigma > minSigma)
    ladder.levels = 1 + int(std::ceil(levelsPerOctave * std::log2(maxSigma / minSigma) - 1e-9));
  return ladder;
}

LevelMap levelMap(const Plane& scale, const ScaleLadder& ladder) {
  LevelMap map{Plane(scale.width, scale.height), 0, 0};
  double lo = ladder.levels, hi = 0.0;
  for (std::size_t i = 0; i < scale.size(); ++i) {
    double t = ladder.level(scale.data[i]);
    map.t.data[i] = float(t);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  if (scale.empty()) return map;
  map.first = int(std::floor(lo));
  map.last = std::min(ladder.levels - 1, int(std::ceil(hi)));
  return map;
}

void accumulateLevel(Plane& out, const Plane& in, const LevelMap& map, int level) {
  const Plane& t = map.t;
  parallelRows(out.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      float* o = out.row(y);
      const float* b = in.row(y);
      const float* tt = t.row(y);
      for (int x = 0; x < out.width; ++x) {
        float h = 1.0f - std::abs(tt[x] - float(level));
        if (h > 0.0f) o[x] += h * b[x];
      }
    }
  });
}

std::vector<Plane> blurAtScale(const std::vector<const Plane*>& inputs, const Plane& scale,
                               const ScaleLadder& ladder, double factor) {
  std::vector<Plane> out;
  for (const Plane* p : inputs) {
    APPARATUS_CHECK(p->sameSize(scale));
    out.emplace_back(p->width, p->height);
  }
  LevelMap map = levelMap(scale, ladder);
  for (int k = map.first; k <= map.last && !scale.empty(); ++k)
    for (std::size_t i = 0; i < inputs.size(); ++i)
      accumulateLevel(out[i], gaussianBlurPyramid(*inputs[i], factor * ladder.sigma(k)), map, k);
  return out;
}

Plane blurAtScale(const Plane& input, const Plane& scale, const ScaleLadder& ladder,
                  double factor) {
  return std::move(blurAtScale(std::vector<const Plane*>{&input}, scale, ladder, factor)[0]);
}

std::vector<Plane> weightedBlurAtScale(const std::vector<const Plane*>& inputs, const Plane& weight,
                                       const Plane& scale, const ScaleLadder& ladder, double factor,
                                       float minWeight, float fallback) {
  APPARATUS_CHECK(weight.sameSize(scale));
  std::vector<Plane> weighted;
  for (const Plane* p : inputs) {
    APPARATUS_CHECK(p->sameSize(scale));
    Plane q(p->width, p->height);
    for (std::size_t i = 0; i < q.size(); ++i) q.data[i] = weight.data[i] * p->data[i];
    weighted.push_back(std::move(q));
  }
  std::vector<const Plane*> all;
  for (const Plane& q : weighted) all.push_back(&q);
  all.push_back(&weight);
  std::vector<Plane> blurred = blurAtScale(all, scale, ladder, factor);
  const Plane& den = blurred.back();
  std::vector<Plane> out;
  for (std::size_t c = 0; c + 1 < blurred.size(); ++c) {
    Plane o(scale.width, scale.height);
    for (std::size_t i = 0; i < o.size(); ++i)
      o.data[i] = den.data[i] > minWeight ? blurred[c].data[i] / den.data[i] : fallback;
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace apparatus::stimuli
