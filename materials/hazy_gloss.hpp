// Hazy gloss: two isotropic Ward lobes times a conductor Fresnel term (seed eq. 3.8), with an
// optional Lambertian base.
//
//   f(wo, wi) = F(ĥ·wi) · (ρ_narrow + ρ_wide) + diffuse/π,
//   ρ_narrow|wide = k_n|w / (4π α_n|w² √(cosθi cosθo)) · exp(−tan²θh / α_n|w²)
//
// (or the balanced Ward normalisation, see ward.hpp). Parameters and ranges:
//   alpha_n, alpha_w  RMS slopes of the narrow and wide lobes, > 0 (seed: 0.0396 and
//                     0.0833–0.2). Nothing requires alpha_n <= alpha_w; the names follow the seed.
//   k_n, k_w          lobe reflectances, >= 0, k_n + k_w > 0 (seed: k_n + k_w = 0.95).
//   eta, k            complex index of refraction of the metal per RGB channel (seed: silver,
//                     0.145 + 3.19i); see fresnel.hpp.
//   diffuse           Lambertian albedo per channel in [0, 1], default 0 (the seed has none).
// Energy: with the balanced lobes the specular albedo stays below k_n + k_w for every view;
// keep k_n + k_w + diffuse <= 1 for a material that conserves energy.
//
// Layer sets (seed Fig. 3.20): 0 = {narrow, wide}: F·ρ_narrow and F·ρ_wide; 1 = {central,
// halo}: F·ρ_central and F·(ρ_narrow + ρ_wide − ρ_central) from halo.hpp. With a diffuse base
// both sets gain a third layer "diffuse", so each set sums to eval().
//
// Sampling: a mixture of the narrow lobe, the wide lobe and the diffuse base with weights
// k_n : k_w : luminance(diffuse); pdf is the same mixture of the component pdfs.
#pragma once

#include "materials/bsdf.hpp"
#include "materials/fresnel.hpp"
#include "materials/halo.hpp"
#include "materials/ward.hpp"
#include "materials/ward_mixture.hpp"
#include "materials/ward_lobes.hpp"
#include "materials/ward_mixture_bsdf.hpp"

namespace apparatus::materials {

struct HazyGlossParams {
  double alphaN = 0.0396;
  double alphaW = 0.2;
  double kN = 0.475;
  double kW = 0.475;
  ConductorIor ior = ConductorIor::silver();
  Rgb diffuse{0, 0, 0};
  WardVariant variant = WardVariant::Original;
};

// Throws core::Error "material.bad-parameter" naming the first parameter out of range.
void validateHazyGloss(const HazyGlossParams& params);

class HazyGloss final : public WardMixtureBsdf<HazyGloss> {
 public:
  static constexpr int kLobeLayers = 0;         // {"narrow", "wide"[, "diffuse"]}
  static constexpr int kCentralHaloLayers = 1;  // {"central", "halo"[, "diffuse"]}

  // The parameters must be valid (validateHazyGloss); a bad set is a bug in the caller.
  explicit HazyGloss(const HazyGlossParams& params);

  std::vector<std::vector<std::string>> layerSets() const override;
  void evalLayerSet(int set, const Vec3& wo, const Vec3& wi, std::span<Rgb> out) const override;

  // Narrow, wide and central lobe; null with a diffuse term.
  const WardLobes* wardLobes() const override { return m_hasDiffuse ? nullptr : &m_lobes; }

  const HazyGlossParams& params() const { return m_params; }
  const HaloDecomposition& decomposition() const { return m_halo; }
  // The specular compound ρ_narrow + ρ_wide without Fresnel (1/sr), for plots and correlates.
  double specular(const Vec3& wo, const Vec3& wi) const;

 private:
  friend class WardMixtureBsdf<HazyGloss>;
  Rgb fresnel(double cosThetaD) const;
  // The value from the Fresnel term and the two lobes.
  Rgb valueFrom(const Rgb& fr, double narrow, double wide) const;
  Rgb evalWith(const WardGeometry& g) const;
  void layerSetsWith(const WardGeometry& g, std::span<const int> setSizes,
                     std::span<Rgb> out) const;
  Rgb evalWithLayers(const WardGeometry& g, std::span<const int> setSizes,
                     std::span<Rgb> out) const;
  // Layer set `set` from the shared parts (fr: Fresnel, narrow and wide: the two lobes).
  void layerSetFrom(int set, const WardGeometry& g, const Rgb& fr, double narrow, double wide,
                    std::span<Rgb> out) const;

  HazyGlossParams m_params;
  HaloDecomposition m_halo;
  WardLobes m_lobes;
  bool m_hasDiffuse = false;
  bool m_greyIor = true;
};

}  // namespace apparatus::materials
