// The Bsdf plumbing shared by models whose value is a function of the Ward geometry of
// (wo, wi) and which are sampled by a WardMixtureSampler (hazy gloss, the haze edit): eval, pdf,
// evalWithPdf, sample, the layer parts and their combinations, computing the geometry once per
// call. The model (Derived) provides `Rgb evalWith(const WardGeometry&) const`,
// `void layerSetsWith(const WardGeometry&, std::span<const int> setSizes, std::span<Rgb>) const`
// (every layer set's parts, as Bsdf::evalLayerSets) and
// `Rgb evalWithLayers(const WardGeometry&, std::span<const int>, std::span<Rgb>) const` (both
// at once, the lobes computed once: the same bits as the two), and fills `m_sampler` in its
// constructor.
#pragma once

#include "materials/bsdf.hpp"
#include "materials/ward.hpp"
#include "materials/ward_mixture.hpp"

#include <optional>

namespace apparatus::materials {

template <class Derived>
class WardMixtureBsdf : public Bsdf {
 public:
  Rgb eval(const Vec3& wo, const Vec3& wi) const override {
    auto g = wardGeometry(wo, wi, m_variant);
    if (!g) return {};
    return self().evalWith(*g);
  }

  double pdf(const Vec3& wo, const Vec3& wi) const override {
    auto g = wardGeometry(wo, wi, m_variant);
    if (!g) return 0;
    return m_sampler.pdf(*g, wi);
  }

  Rgb evalWithPdf(const Vec3& wo, const Vec3& wi, double& pdfOut) const override {
    return evalWithPdfAndLayers(wo, wi, pdfOut, {}, {});
  }

  std::optional<BsdfSample> sample(const Vec3& wo, double u1, double u2,
                                   double uLobe) const override {
    return sampleWithLayers(wo, u1, u2, uLobe, {}, {});
  }

  std::optional<Vec3> drawnDirection(const Vec3& wo, double u1, double u2,
                                     double uLobe) const override {
    if (wo.z <= 0) return std::nullopt;
    return m_sampler.drawnDirection(wo, u1, u2, uLobe);
  }

  double drawnPdf(const Vec3& wo, const Vec3& wi) const override {
    if (wo.z <= 0) return 0;
    return wi.z > 0 ? pdf(wo, wi) : m_sampler.drawnPdfBelow(wo, wi);
  }

  void evalLayerSets(const Vec3& wo, const Vec3& wi, std::span<const int> setSizes,
                     std::span<Rgb> out) const override {
    auto g = wardGeometry(wo, wi, m_variant);
    if (!g) {
      for (Rgb& o : out) o = {};
      return;
    }
    self().layerSetsWith(*g, setSizes, out);
  }

  // One geometry for the value, the pdf and the layer parts (their lobes share exponentials).
  Rgb evalWithPdfAndLayers(const Vec3& wo, const Vec3& wi, double& pdfOut,
                           std::span<const int> setSizes, std::span<Rgb> layers) const override {
    auto g = wardGeometry(wo, wi, m_variant);
    if (!g) {
      pdfOut = 0;
      for (Rgb& o : layers) o = {};
      return {};
    }
    pdfOut = m_sampler.pdf(*g, wi);
    return layers.empty() ? self().evalWith(*g) : self().evalWithLayers(*g, setSizes, layers);
  }

  std::optional<BsdfSample> sampleWithLayers(const Vec3& wo, double u1, double u2, double uLobe,
                                             std::span<const int> setSizes,
                                             std::span<Rgb> layers) const override {
    if (wo.z <= 0) return std::nullopt;
    auto draw = m_sampler.draw(wo, u1, u2, uLobe);
    if (!draw || draw->wi.z <= 0) return std::nullopt;
    const Vec3& wi = draw->wi;
    // A lobe's draw knows its half vector and that lobe's exponential.
    auto g = draw->lobe < 0 ? wardGeometry(wo, wi, m_variant)
                            : wardGeometryOfDraw(wo, wi, draw->half, draw->d, m_variant);
    if (!g) return std::nullopt;
    if (draw->lobe >= 0) g->rememberExp(m_sampler.lobeAlpha(draw->lobe), draw->half.shape);
    const double p = m_sampler.pdf(*g, wi);
    if (!(p > 0)) return std::nullopt;
    return BsdfSample{
        wi, layers.empty() ? self().evalWith(*g) : self().evalWithLayers(*g, setSizes, layers), p};
  }

 protected:
  explicit WardMixtureBsdf(WardVariant variant) : m_variant(variant) {}

  WardMixtureSampler m_sampler;

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }

  WardVariant m_variant;
};

}  // namespace apparatus::materials
