#include "renderer/environment.hpp"

#include "core/color.hpp"
#include "core/error.hpp"
#include "core/image_io.hpp"
#include "core/trig.hpp"

#include <cmath>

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

void EnvironmentLight::directionToUv(const Vec3& d, double& u, double& v) {
  u = 0.5 + std::atan2(d.x, -d.z) * (0.5 * core::kInvPi);
  v = std::acos(std::clamp(d.y, -1.0, 1.0)) * core::kInvPi;
  if (u >= 1) u -= 1;
  if (u < 0) u += 1;
}

namespace {

// sin θ with θ = π v, v in [0, 1].
double sinThetaOf(double v) {
  double s, c;
  core::sinCos2Pi(0.5 * v, s, c);
  return s;
}

}  // namespace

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
  double u, v;
  directionToUv(dir, u, v);
  double sinTheta = sinThetaOf(v);
  pdf = canSample() && sinTheta > 0
            ? m_distribution.pdf(u, v) / (2 * core::kPi * core::kPi * sinTheta)
            : 0.0;
  return lookup(u, v);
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
  out.pdf = s.pdf / (2 * core::kPi * core::kPi * sinTheta);
  out.u = s.u;
  out.v = s.v;
  return out;
}

std::optional<EnvironmentLight::Sample> EnvironmentLight::sample(double u1, double u2) const {
  auto d = sampleDirection(u1, u2);
  if (!d) return std::nullopt;
  return Sample{d->dir, radiance(*d), d->pdf};
}

double EnvironmentLight::pdf(const Vec3& dir) const {
  if (!canSample()) return 0;
  double u, v;
  directionToUv(dir, u, v);
  double sinTheta = sinThetaOf(v);
  if (sinTheta <= 0) return 0;
  return m_distribution.pdf(u, v) / (2 * core::kPi * core::kPi * sinTheta);
}

}  // namespace apparatus::renderer
