#include "renderer/environment.hpp"

#include "core/color.hpp"
#include "core/error.hpp"
#include "core/image_io.hpp"
#include "core/trig.hpp"

#include <algorithm>
#include <cmath>
#if defined(APPARATUS_AVX2_LANES)
#include <immintrin.h>
#endif

namespace apparatus::renderer {

EnvironmentLight::EnvironmentLight(const core::Image& image, double intensity,
                                   const std::string& source) {
  core::FileLoc loc{source};
  if (image.empty())
    throw core::Error("renderer.environment", "the light probe has no pixels", loc);
  if (!(intensity >= 0) || !std::isfinite(intensity))
    throw core::Error("renderer.environment",
                      fmt::format("light probe intensity {} must be finite and >= 0", intensity),
                      loc);
  bool rgb = image.hasChannel("R") && image.hasChannel("G") && image.hasChannel("B");
  if (!rgb && !image.hasChannel("Y"))
    throw core::Error("renderer.environment", "the light probe has neither R, G, B nor Y channels",
                      loc, "save the probe as an RGB OpenEXR image");
  m_width = image.width();
  m_height = image.height();
  m_rgb.resize(std::size_t(3) * m_width * m_height);
  std::span<const float> ch[3];
  for (int c = 0; c < 3; ++c)
    ch[c] = image.channel(rgb ? std::string(1, "RGB"[c]) : std::string("Y"));
  for (std::size_t i = 0; i < image.pixelCount(); ++i) {
    bool clamped = false;
    for (int c = 0; c < 3; ++c) {
      float v = ch[c][i];
      if (!(v >= 0) || !std::isfinite(v)) {
        v = 0;
        clamped = true;
      }
      m_rgb[3 * i + c] = float(v * intensity);
    }
    m_clampedPixels += clamped;
  }

  {
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&h](const void* data, std::size_t bytes) {
      const auto* p = static_cast<const unsigned char*>(data);
      for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
    };
    mix(&m_width, sizeof m_width);
    mix(&m_height, sizeof m_height);
    mix(m_rgb.data(), m_rgb.size() * sizeof(float));
    m_fingerprint = h;
  }
  std::vector<double> weights(std::size_t(m_width) * m_height);
  std::vector<double> lum(weights.size());
  for (std::size_t i = 0; i < lum.size(); ++i)
    lum[i] = core::luminance(m_rgb[3 * i], m_rgb[3 * i + 1], m_rgb[3 * i + 2]);
  auto lumAt = [&](int x, int y) {
    x = (x % m_width + m_width) % m_width;
    y = std::clamp(y, 0, m_height - 1);
    return lum[std::size_t(y) * m_width + x];
  };
  const double kernel[3] = {1.0 / 8, 6.0 / 8, 1.0 / 8};
  Rgb sum;
  double sumWeight = 0;
  for (int y = 0; y < m_height; ++y) {
    double sinTheta = std::sin(core::kPi * (y + 0.5) / m_height);
    for (int x = 0; x < m_width; ++x) {
      double w = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          w += kernel[dx + 1] * kernel[dy + 1] * lumAt(x + dx, y + dy);
      weights[std::size_t(y) * m_width + x] = w * sinTheta;
      sum += texel(x, y) * sinTheta;
      sumWeight += sinTheta;
    }
  }
  m_mean = sum / sumWeight;
  m_distribution = Distribution2D(weights, std::size_t(m_width), std::size_t(m_height));
}

EnvironmentLight EnvironmentLight::load(const std::filesystem::path& path, double intensity) {
  core::Image image;
  try {
    image = core::readImage(path);
  } catch (const core::Error& e) {
    throw core::Error(
        "renderer.environment", fmt::format("cannot read the light probe: {}", e.message()),
        core::FileLoc{path.string()},
        e.code() == "file.not-found" ? "check the path; shipped probes are in assets/envmaps/"
                                     : "the light probe must be an equirectangular OpenEXR image");
  }
  return EnvironmentLight(image, intensity, path.string());
}

void EnvironmentLight::directionToUv(const Vec3& d, double& u, double& v, double& sinTheta) {
  // φ from x and z, θ from y and the length of (x, z), which is sin θ: atan2 in turns for
  // both (core::turnsOf), without the library's atan2 and acos.
  sinTheta = std::sqrt(d.x * d.x + d.z * d.z);
  u = 0.5 + core::turnsOf(d.x, -d.z);
  v = 2 * core::turnsOf(sinTheta, d.y);
  if (u >= 1) u -= 1;
  if (u < 0) u += 1;
}

void EnvironmentLight::directionToUv(const Vec3& d, double& u, double& v) {
  double sinTheta;
  directionToUv(d, u, v, sinTheta);
}

Vec3 EnvironmentLight::uvToDirection(double u, double v, double& sinTheta) {
  // φ = 2π (u - 1/2), θ = π v.
  double sinPhi, cosPhi, cosTheta;
  core::sinCos2Pi(u - 0.5, sinPhi, cosPhi);
  core::sinCos2Pi(0.5 * v, sinTheta, cosTheta);
  return {sinTheta * sinPhi, cosTheta, -sinTheta * cosPhi};
}

Vec3 EnvironmentLight::uvToDirection(double u, double v) {
  double sinTheta;
  return uvToDirection(u, v, sinTheta);
}

Rgb EnvironmentLight::texel(int x, int y) const {
  if (x < 0)
    x += m_width;
  else if (x >= m_width)
    x -= m_width;
  y = std::clamp(y, 0, m_height - 1);
  const float* p = &m_rgb[3 * (std::size_t(y) * m_width + x)];
  return {p[0], p[1], p[2]};
}

Rgb EnvironmentLight::eval(const Vec3& dir) const {
  double u, v;
  directionToUv(dir, u, v);
  return lookup(u, v);
}

Rgb EnvironmentLight::evalWithPdf(const Vec3& dir, double& pdf) const {
  double u, v, sinTheta;
  directionToUv(dir, u, v, sinTheta);
  pdf = densityAt(u, v, sinTheta);
  return lookup(u, v);
}

double EnvironmentLight::densityAt(double u, double v, double sinTheta) const {
  return canSample() && sinTheta > 0 ? solidAngleDensity(m_distribution.pdf(u, v), sinTheta) : 0.0;
}

Rgb EnvironmentLight::lookup(double u, double v) const {
  double x = u * m_width - 0.5, y = v * m_height - 0.5;
  double fx = std::floor(x), fy = std::floor(y);
  double tx = x - fx, ty = y - fy;
  int x0 = int(fx), y0 = int(fy);
  return (texel(x0, y0) * (1 - tx) + texel(x0 + 1, y0) * tx) * (1 - ty) +
         (texel(x0, y0 + 1) * (1 - tx) + texel(x0 + 1, y0 + 1) * tx) * ty;
}

std::optional<EnvironmentLight::DirectionSample> EnvironmentLight::sampleDirection(
    double u1, double u2) const {
  if (!canSample()) return std::nullopt;
  Distribution2D::Sample s = m_distribution.sample(u1, u2);
  double sinTheta;
  Vec3 dir = uvToDirection(s.u, s.v, sinTheta);
  if (s.pdf <= 0 || sinTheta <= 0) return std::nullopt;
  DirectionSample out;
  out.dir = dir;
  out.pdf = solidAngleDensity(s.pdf, sinTheta);
  out.u = s.u;
  out.v = s.v;
  return out;
}

#if defined(APPARATUS_AVX2_LANES)
namespace {

APPARATUS_AVX2 inline __m256d roundToInteger4(__m256d x) {
  const __m256d shift = _mm256_set1_pd(0x1.8p52);
  return _mm256_sub_pd(_mm256_add_pd(x, shift), shift);
}

// p x + c, as a Horner step of the scalar code rounds it (two roundings: there is no FMA here).
APPARATUS_AVX2 inline __m256d step(__m256d p, __m256d x, double c) {
  return _mm256_add_pd(_mm256_mul_pd(p, x), _mm256_set1_pd(c));
}

// core::sinCos2Pi in four lanes: the same operations in the same order, so the same bits.
APPARATUS_AVX2 void sinCos2PiFour(__m256d u, __m256d& sinOut, __m256d& cosOut) {
  const __m256d r = _mm256_sub_pd(u, roundToInteger4(u));
  const __m256d t = _mm256_mul_pd(_mm256_set1_pd(4), r);
  const __m256d q = roundToInteger4(t);
  const __m256d a = _mm256_mul_pd(_mm256_sub_pd(t, q), _mm256_set1_pd(1.57079632679489661923));
  const __m256d a2 = _mm256_mul_pd(a, a);
  __m256d s = _mm256_set1_pd(-1.0 / 1307674368000.0);
  s = step(s, a2, 1.0 / 6227020800.0);
  s = step(s, a2, -1.0 / 39916800.0);
  s = step(s, a2, 1.0 / 362880.0);
  s = step(s, a2, -1.0 / 5040.0);
  s = step(s, a2, 1.0 / 120.0);
  s = step(s, a2, -1.0 / 6.0);
  s = _mm256_add_pd(a, _mm256_mul_pd(_mm256_mul_pd(a, a2), s));
  __m256d c = _mm256_set1_pd(1.0 / 20922789888000.0);
  c = step(c, a2, -1.0 / 87178291200.0);
  c = step(c, a2, 1.0 / 479001600.0);
  c = step(c, a2, -1.0 / 3628800.0);
  c = step(c, a2, 1.0 / 40320.0);
  c = step(c, a2, -1.0 / 720.0);
  c = step(c, a2, 1.0 / 24.0);
  c = step(c, a2, -0.5);
  c = _mm256_add_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(a2, c));
  const __m256i quadrant =
      _mm256_and_si256(_mm256_cvtepi32_epi64(_mm256_cvttpd_epi32(q)), _mm256_set1_epi64x(3));
  const __m256d swap = _mm256_castsi256_pd(
      _mm256_cmpeq_epi64(_mm256_and_si256(quadrant, _mm256_set1_epi64x(1)), _mm256_set1_epi64x(1)));
  const __m256i two = _mm256_set1_epi64x(2);
  const __m256d sinSign =
      _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_and_si256(quadrant, two), 62));
  const __m256d cosSign = _mm256_castsi256_pd(_mm256_slli_epi64(
      _mm256_and_si256(_mm256_add_epi64(quadrant, _mm256_set1_epi64x(1)), two), 62));
  sinOut = _mm256_xor_pd(_mm256_blendv_pd(s, c, swap), sinSign);
  cosOut = _mm256_xor_pd(_mm256_blendv_pd(c, s, swap), cosSign);
}

// sampleDirection's steps after the 2D sample, for four of them.
APPARATUS_AVX2 void directionsFour(const Distribution2D::Sample* s,
                                   EnvironmentLight::DirectionSample* out, bool* ok) {
  const __m256d u = _mm256_setr_pd(s[0].u, s[1].u, s[2].u, s[3].u);
  const __m256d v = _mm256_setr_pd(s[0].v, s[1].v, s[2].v, s[3].v);
  const __m256d pdf = _mm256_setr_pd(s[0].pdf, s[1].pdf, s[2].pdf, s[3].pdf);
  __m256d sinPhi, cosPhi, sinTheta, cosTheta;
  sinCos2PiFour(_mm256_sub_pd(u, _mm256_set1_pd(0.5)), sinPhi, cosPhi);
  sinCos2PiFour(_mm256_mul_pd(_mm256_set1_pd(0.5), v), sinTheta, cosTheta);
  const __m256d zero = _mm256_setzero_pd();
  alignas(32) double x[4], z[4], y[4], solidPdf[4], none[4];
  _mm256_store_pd(x, _mm256_mul_pd(sinTheta, sinPhi));
  _mm256_store_pd(y, cosTheta);
  _mm256_store_pd(z, _mm256_mul_pd(_mm256_xor_pd(sinTheta, _mm256_set1_pd(-0.0)), cosPhi));
  _mm256_store_pd(
      solidPdf,
      _mm256_div_pd(pdf, _mm256_mul_pd(_mm256_set1_pd(2 * core::kPi * core::kPi), sinTheta)));
  _mm256_store_pd(none, _mm256_or_pd(_mm256_cmp_pd(pdf, zero, _CMP_LE_OQ),
                                     _mm256_cmp_pd(sinTheta, zero, _CMP_LE_OQ)));
  for (int k = 0; k < 4; ++k) {
    ok[k] = none[k] == 0;
    out[k].dir = {x[k], y[k], z[k]};
    out[k].pdf = solidPdf[k];
    out[k].u = s[k].u;
    out[k].v = s[k].v;
  }
}

}  // namespace
#endif

void EnvironmentLight::sampleDirections(const double* u1, const double* u2, std::size_t count,
                                        DirectionSample* out, bool* ok,
                                        [[maybe_unused]] SimdLanes lanes) const {
#if defined(APPARATUS_AVX2_LANES)
  if (lanes == SimdLanes::Auto && cpuHasAvx2() && canSample()) {
    for (std::size_t k = 0; k < count; k += 4) {
      // A short last group repeats its first pair in the lanes it does not fill.
      const std::size_t n = std::min<std::size_t>(4, count - k);
      double a[4], b[4];
      for (std::size_t l = 0; l < 4; ++l) {
        a[l] = u1[k + (l < n ? l : 0)];
        b[l] = u2[k + (l < n ? l : 0)];
      }
      Distribution2D::Sample s[4];
      m_distribution.sampleFour(a, b, s);
      DirectionSample d[4];
      bool has[4];
      directionsFour(s, d, has);
      std::copy_n(d, n, out + k);
      std::copy_n(has, n, ok + k);
    }
    return;
  }
#endif
  for (std::size_t k = 0; k < count; ++k) {
    const auto s = sampleDirection(u1[k], u2[k]);
    ok[k] = s.has_value();
    if (s) out[k] = *s;
  }
}

std::optional<EnvironmentLight::Sample> EnvironmentLight::sample(double u1, double u2) const {
  auto d = sampleDirection(u1, u2);
  if (!d) return std::nullopt;
  return Sample{d->dir, radiance(*d), d->pdf};
}

double EnvironmentLight::pdf(const Vec3& dir) const {
  if (!canSample()) return 0;
  double u, v, sinTheta;
  directionToUv(dir, u, v, sinTheta);
  return densityAt(u, v, sinTheta);
}

}  // namespace apparatus::renderer
