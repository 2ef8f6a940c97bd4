#include "materials/hazy_gloss.hpp"

#include "core/color.hpp"
#include "core/error.hpp"

#include <cmath>

namespace apparatus::materials {

namespace {

void requireRange(const char* name, double value, bool ok, const char* range) {
  if (ok && std::isfinite(value)) return;
  throw core::Error("material.bad-parameter",
                    fmt::format("hazy-gloss parameter {} = {} is out of range", name, value), {},
                    fmt::format("{} must be {}", name, range));
}

}  // namespace

void validateHazyGloss(const HazyGlossParams& p) {
  requireRange("alpha_n", p.alphaN, p.alphaN > 0, "a positive RMS slope (the seed uses 0.0396)");
  requireRange("alpha_w", p.alphaW, p.alphaW > 0,
               "a positive RMS slope (the seed uses 0.0833 to 0.2)");
  requireRange("k_n", p.kN, p.kN >= 0, "a reflectance >= 0");
  requireRange("k_w", p.kW, p.kW >= 0, "a reflectance >= 0");
  requireRange("k_n + k_w", p.kN + p.kW, p.kN + p.kW > 0,
               "positive: at least one lobe must reflect (the seed uses 0.95)");
  for (int c = 0; c < 3; ++c) {
    requireRange("eta", p.ior.eta[c], p.ior.eta[c] > 0, "positive (silver: 0.145)");
    requireRange("k", p.ior.k[c], p.ior.k[c] >= 0, ">= 0 (silver: 3.19; a dielectric has 0)");
    requireRange("diffuse", p.diffuse[c], p.diffuse[c] >= 0 && p.diffuse[c] <= 1,
                 "an albedo in [0, 1]");
  }
}

HazyGloss::HazyGloss(const HazyGlossParams& params)
    : WardMixtureBsdf(params.variant),
      m_params(params),
      m_halo(haloDecomposition(params.alphaN, params.alphaW, params.kN, params.kW)) {
  APPARATUS_CHECK_GT(params.alphaN, 0.0);
  APPARATUS_CHECK_GT(params.alphaW, 0.0);
  m_hasDiffuse = maxComponent(params.diffuse) > 0;
  m_greyIor = params.ior.isGrey();
  m_sampler.addLobe(params.alphaN, params.kN);
  m_sampler.addLobe(params.alphaW, params.kW);
  m_sampler.setDiffuseWeight(
      m_hasDiffuse
          ? std::max(1e-3, core::luminance(params.diffuse.x, params.diffuse.y, params.diffuse.z))
          : 0.0);
  m_sampler.normalize();
  m_lobes.variant = params.variant;
  m_lobes.ior = params.ior;
  m_lobes.alpha = {params.alphaN, params.alphaW, m_halo.alphaC};
  m_lobes.k = {params.kN, params.kW, m_halo.kC};
  m_lobes.beauty = {1, 1, 0};
  // layerSets(): narrow, wide; central, halo (halo = narrow + wide - central).
  m_lobes.layers = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, -1}};
}

Rgb HazyGloss::fresnel(double cosThetaD) const {
  if (m_greyIor) {
    const double f = fresnelConductor(cosThetaD, m_params.ior.eta.x, m_params.ior.k.x);
    return {f, f, f};
  }
  return fresnelConductor(cosThetaD, m_params.ior);
}

Rgb HazyGloss::valueFrom(const Rgb& fr, double narrow, double wide) const {
  Rgb f = fr * (narrow + wide);
  if (m_hasDiffuse) f += m_params.diffuse * core::kInvPi;
  return f;
}

Rgb HazyGloss::evalWith(const WardGeometry& g) const {
  const double narrow = wardIsotropicValue(g, m_params.kN, m_params.alphaN);
  const double wide = wardIsotropicValue(g, m_params.kW, m_params.alphaW);
  return valueFrom(g.fresnel([this](double c) { return fresnel(c); }), narrow, wide);
}

double HazyGloss::specular(const Vec3& wo, const Vec3& wi) const {
  auto g = wardGeometry(wo, wi, m_params.variant);
  if (!g) return 0;
  return wardIsotropicValue(*g, m_params.kN, m_params.alphaN) +
         wardIsotropicValue(*g, m_params.kW, m_params.alphaW);
}

std::vector<std::vector<std::string>> HazyGloss::layerSets() const {
  if (m_hasDiffuse) return {{"narrow", "wide", "diffuse"}, {"central", "halo", "diffuse"}};
  return {{"narrow", "wide"}, {"central", "halo"}};
}

void HazyGloss::layerSetFrom(int set, const WardGeometry& g, const Rgb& fr, double narrow,
                             double wide, std::span<Rgb> out) const {
  APPARATUS_CHECK(set == kLobeLayers || set == kCentralHaloLayers);
  APPARATUS_CHECK_EQ(out.size(), std::size_t(m_hasDiffuse ? 3 : 2));
  if (set == kLobeLayers) {
    out[0] = fr * narrow;
    out[1] = fr * wide;
  } else {
    const double central = wardIsotropicValue(g, m_halo.kC, m_halo.alphaC);
    // Non-negative by construction (halo.hpp); the clamp only removes rounding.
    out[0] = fr * central;
    out[1] = fr * std::max(0.0, narrow + wide - central);
  }
  if (m_hasDiffuse) out[2] = m_params.diffuse * core::kInvPi;
}

void HazyGloss::evalLayerSet(int set, const Vec3& wo, const Vec3& wi, std::span<Rgb> out) const {
  APPARATUS_CHECK(set == kLobeLayers || set == kCentralHaloLayers);
  auto g = wardGeometry(wo, wi, m_params.variant);
  if (!g) {
    for (Rgb& o : out) o = {};
    return;
  }
  const double narrow = wardIsotropicValue(*g, m_params.kN, m_params.alphaN);
  const double wide = wardIsotropicValue(*g, m_params.kW, m_params.alphaW);
  layerSetFrom(set, *g, fresnel(g->cosThetaD), narrow, wide, out);
}

void HazyGloss::layerSetsWith(const WardGeometry& g, std::span<const int> setSizes,
                              std::span<Rgb> out) const {
  evalWithLayers(g, setSizes, out);
}

Rgb HazyGloss::evalWithLayers(const WardGeometry& g, std::span<const int> setSizes,
                              std::span<Rgb> out) const {
  const Rgb fr = g.fresnel([this](double c) { return fresnel(c); });
  const double narrow = wardIsotropicValue(g, m_params.kN, m_params.alphaN);
  const double wide = wardIsotropicValue(g, m_params.kW, m_params.alphaW);
  std::size_t offset = 0;
  for (std::size_t set = 0; set < setSizes.size(); ++set) {
    auto n = std::size_t(setSizes[set]);
    layerSetFrom(int(set), g, fr, narrow, wide, out.subspan(offset, n));
    offset += n;
  }
  return valueFrom(fr, narrow, wide);  // evalWith's value, from the same lobes
}

}  // namespace apparatus::materials
