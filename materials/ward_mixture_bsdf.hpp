// The Bsdf plumbing shared by models whose value is a function of the Ward geometry of
// (wo, wi) and which are sampled by a WardMixtureSampler (hazy gloss, the haze edit): eval, pdf,
// evalWithPdf and sample, computing the geometry once per call. The model (Derived) provides
// `Rgb evalWith(const WardGeometry&) const` and fills `m_sampler` in its constructor.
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
    auto g = wardGeometry(wo, wi, m_variant);
    if (!g) {
      pdfOut = 0;
      return {};
    }
    pdfOut = m_sampler.pdf(*g, wi);
    return self().evalWith(*g);
  }

  std::optional<BsdfSample> sample(const Vec3& wo, double u1, double u2,
                                   double uLobe) const override {
    if (wo.z <= 0) return std::nullopt;
    auto wi = m_sampler.sampleDirection(wo, u1, u2, uLobe);
    if (!wi) return std::nullopt;
    auto g = wardGeometry(wo, *wi, m_variant);
    if (!g) return std::nullopt;
    const double p = m_sampler.pdf(*g, *wi);
    if (!(p > 0)) return std::nullopt;
    return BsdfSample{*wi, self().evalWith(*g), p};
  }

 protected:
  explicit WardMixtureBsdf(WardVariant variant) : m_variant(variant) {}

  WardMixtureSampler m_sampler;

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }

  WardVariant m_variant;
};

}  // namespace apparatus::materials
