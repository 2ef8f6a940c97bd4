// Haze edit: a hazy-gloss material whose halo is scaled by a gain while its central lobe is
// kept unchanged (seed section 3.2.1, Fig. 3.20).
//
//   f(wo, wi) = F(ĥ·wi) · (ρ_central + gain · ρ_halo) + diffuse/π,
//   ρ_halo = ρ_narrow + ρ_wide − ρ_central >= 0   (halo.hpp)
//
// Parameters: a HazyGlossParams (hazy_gloss.hpp) and gain >= 0 (dimensionless; 1 gives the
// hazy-gloss material itself, 0 leaves the central lobe alone, > 1 makes the material hazier).
// The specular reflectance becomes k_c + gain·(k_n + k_w − k_c).
//
// Sampling. Written as a sum of Ward lobes the specular term is
//   gain·ρ_narrow + gain·ρ_wide + (1 − gain)·ρ_central.
// For gain <= 1 every coefficient is >= 0, so wi is drawn from the mixture of the three lobes
// with weights gain·k_n : gain·k_w : (1 − gain)·k_c (plus the diffuse base), which follows the
// specular term's half-vector distribution exactly. For gain > 1 the central coefficient is
// negative and cannot be a mixture weight; then wi is drawn from the narrow/wide mixture
// (weights k_n : k_w), which dominates the edited term: f_spec <= gain·(ρ_narrow + ρ_wide), so
// the sample weight f·cosθi/pdf stays within gain times that of the hazy-gloss material. In
// both cases pdf() returns that same mixture, so it matches sample().
//
// Layer set 0 = {central, halo[, diffuse]}: F·ρ_central and F·gain·ρ_halo; it sums to eval().
#pragma once

#include "materials/hazy_gloss.hpp"

namespace apparatus::materials {

// Throws core::Error "material.bad-parameter" for a bad material or a negative gain.
void validateHazeEdit(const HazyGlossParams& params, double gain);

class HazeEdit final : public WardMixtureBsdf<HazeEdit> {
 public:
  HazeEdit(const HazyGlossParams& params, double haloGain);

  std::vector<std::vector<std::string>> layerSets() const override;
  void evalLayerSet(int set, const Vec3& wo, const Vec3& wi, std::span<Rgb> out) const override;

  const HazyGlossParams& params() const { return m_params; }
  const HaloDecomposition& decomposition() const { return m_halo; }
  double haloGain() const { return m_gain; }

 private:
  friend class WardMixtureBsdf<HazeEdit>;
  struct Parts {
    Rgb fresnel;
    double central;
    double halo;
  };
  Parts parts(const WardGeometry& g) const;
  Rgb valueFrom(const Parts& p) const;
  Rgb evalWith(const WardGeometry& g) const;
  Rgb evalWithLayers(const WardGeometry& g, std::span<const int> setSizes,
                     std::span<Rgb> out) const;
  void layerSetsFrom(const Parts& p, std::span<const int> setSizes, std::span<Rgb> out) const;
  void layerSetsWith(const WardGeometry& g, std::span<const int> setSizes,
                     std::span<Rgb> out) const;
  void partsInto(const Parts& p, std::span<Rgb> out) const;

  HazyGlossParams m_params;
  HaloDecomposition m_halo;
  double m_gain;
  bool m_hasDiffuse = false;
};

}  // namespace apparatus::materials
