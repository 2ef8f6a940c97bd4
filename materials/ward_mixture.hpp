// A sampling mixture of isotropic Ward lobes plus an optional cosine-weighted diffuse part.
//
// Models built from several Ward lobes (hazy gloss, the haze edit) sample wi by picking one
// component with probability equal to its weight and drawing from it; the pdf of the mixture
// is the matching weighted sum of the component pdfs, so `pdf` and `draw` agree (the renderer's
// multiple importance sampling relies on it). No allocation.
#pragma once

#include "core/error.hpp"
#include "materials/lambertian.hpp"
#include "materials/ward.hpp"

#include <array>

namespace apparatus::materials {

class WardMixtureSampler {
 public:
  static constexpr int kMaxLobes = 3;

  // weights >= 0; components of weight zero are skipped. Call normalize() once after adding.
  void addLobe(double alpha, double weight) {
    if (!(weight > 0)) return;
    APPARATUS_CHECK_LT(m_count, kMaxLobes);
    m_alpha[m_count] = alpha;
    m_weight[m_count] = weight;
    ++m_count;
  }
  void setDiffuseWeight(double weight) { m_diffuse = weight > 0 ? weight : 0; }
  void normalize() {
    double total = m_diffuse;
    for (int i = 0; i < m_count; ++i) total += m_weight[i];
    APPARATUS_CHECK_GT(total, 0.0);
    for (int i = 0; i < m_count; ++i) m_weight[i] /= total;
    m_diffuse /= total;
  }

  // Solid-angle pdf of wi; g is the Ward geometry of (wo, wi) (both above the surface).
  double pdf(const WardGeometry& g, const Vec3& wi) const {
    double p = m_diffuse * wi.z * core::kInvPi;
    for (int i = 0; i < m_count; ++i) p += m_weight[i] * wardIsotropicPdf(g, m_alpha[i]);
    return p;
  }

  // Draws wi: uLobe picks the component, (u1, u2) the direction, which may lie below the
  // surface (nothing when the half vector faces away from wo); a sample discards those. The
  // density of such draws over the whole sphere is pdf(g, wi) above the surface and
  // drawnPdfBelow below it.
  std::optional<Vec3> drawnDirection(const Vec3& wo, double u1, double u2, double uLobe) const {
    auto d = draw(wo, u1, u2, uLobe);
    if (!d) return std::nullopt;
    return d->wi;
  }

  // What drawnDirection draws, with what the draw knows: the lobe it drew from (−1 for the
  // diffuse part), and for a lobe the half vector and d = ĥ·wo.
  struct Draw {
    Vec3 wi;
    int lobe = -1;
    WardHalfVectorDraw half;
    double d = 0;
  };
  std::optional<Draw> draw(const Vec3& wo, double u1, double u2, double uLobe) const {
    double cdf = 0;
    for (int i = 0; i < m_count; ++i) {
      cdf += m_weight[i];
      if (uLobe < cdf || (i == m_count - 1 && m_diffuse == 0)) {
        Draw out;
        out.half = drawIsotropicHalfVector(u1, u2, m_alpha[i]);
        out.d = core::dot(wo, out.half.h);
        if (out.d <= 0) return std::nullopt;
        out.wi = out.half.h * (2 * out.d) - wo;
        out.lobe = i;
        return out;
      }
    }
    Draw out;
    out.wi = sampleCosineHemisphere(u1, u2);
    if (out.wi.z <= 0) return std::nullopt;
    return out;
  }
  double drawnPdfBelow(const Vec3& wo, const Vec3& wi) const {
    const Vec3 sum = wo + wi;
    const double len2 = core::dot(sum, sum);
    if (!(len2 > 0)) return 0;
    const Vec3 h = sum / std::sqrt(len2);
    const double cz = h.z, d = core::dot(h, wo);
    if (!(cz > 0 && d > 0)) return 0;
    const double tan2 = (h.x * h.x + h.y * h.y) / (cz * cz);
    const double factor = 1.0 / (4 * core::kPi * cz * cz * cz * d);
    double p = 0;
    for (int i = 0; i < m_count; ++i) {
      const double inv2 = 1.0 / (m_alpha[i] * m_alpha[i]);
      p += m_weight[i] * inv2 * expNegative(tan2 * inv2) * factor;
    }
    return p;
  }

  int lobeCount() const { return m_count; }
  double lobeAlpha(int i) const { return m_alpha[i]; }
  double lobeWeight(int i) const { return m_weight[i]; }
  double diffuseWeight() const { return m_diffuse; }

 private:
  std::array<double, kMaxLobes> m_alpha{};
  std::array<double, kMaxLobes> m_weight{};
  int m_count = 0;
  double m_diffuse = 0;
};

}  // namespace apparatus::materials
