// Scratched material: a base material carrying layers of straight scratches, combined as in
// seed eq. 3.13 (section 3.2.2, Fig. 3.25–3.28).
//
// At a shading point x with footprint P, scratch layer s covers the relative area
// alpha_s(x) (scratch_layer.hpp) and reflects with the scratch BRDF rho_s (scratch_brdf.hpp,
// eq. 3.11–3.12) turned to the layer's direction. With rho_bar = Σ alpha_s rho_s and
// alpha_bar = Σ alpha_s:
//   rho(x) = rho_bar / alpha_bar                              if alpha_bar > 1
//   rho(x) = (1 - alpha_bar) rho_b + alpha_bar (rho_bar / alpha_bar)   otherwise
// i.e. (1 - min(1, alpha_bar)) rho_b + rho_bar / max(1, alpha_bar). We read the target of
// eq. 3.13's lerp as the area-weighted mean rho_bar / alpha_bar: it is what the first branch
// uses, it makes both branches meet at alpha_bar = 1, and it keeps a scratch's contribution
// proportional to its area, so the average of close-up views equals the distant view.
// Energy: the result is a convex combination of the base and of scratch BRDFs, each with
// albedo <= 1, so its albedo is <= 1 too.
//
// Orientation spread: a layer whose scratches turn by up to ±spread about its direction is
// split into K sub-layers with directions spread evenly over that range (the seed's Fig. 3.28
// builds such distributions from several layers), each with density n / K and its own seed.
// K = 1 + ceil(2 spread / 6°), at most 16, and at most 64 sub-layers over all layers.
//
// Parameters: base (any Bsdf; seed: mirror-like Ward, hazy gloss or a diffuse paint),
// layers (geometry + a shared ScratchBrdf per profile), cmPerUnit (surface units to cm).
//
// Far field: eval/pdf/sample of the material itself use every sub-layer at its mean coverage
// with the identity Jacobian (what a footprint covering the whole surface sees).
//
// Layer set 0 = {"base", "scratches"}: (1 - min(1, alpha_bar)) rho_b and rho_bar / max(1,
// alpha_bar). Sampling: a mixture of the base and of each scratch lobe, weighted by their weights
// in rho.
#pragma once

#include "materials/scratch_brdf.hpp"
#include "materials/scratch_layer.hpp"
#include "materials/spatial_bsdf.hpp"

#include <memory>
#include <vector>

namespace apparatus::materials {

struct ScratchedLayer {
  ScratchLayerGeometry geometry;  // orientation, density, length, width, seed
  double spreadRad = 0;           // orientation spread, [0, pi/2]
  std::shared_ptr<const ScratchBrdf> brdf;
};

struct ScratchedParams {
  std::shared_ptr<const Bsdf> base;
  std::vector<ScratchedLayer> layers;  // at least one
  double cmPerUnit = 1;                // surface units (SurfacePoint) to centimetres
};

// One scratch lobe at a shading point: its weight in rho and its direction in the local frame.
struct ScratchLobe {
  const ScratchBrdf* brdf = nullptr;
  double weight = 0;
  double dirX = 1, dirY = 0;  // unit scratch direction in the local tangent plane
};

// The BSDF of one shading point (or of the far field).
class ScratchedPointBsdf final : public Bsdf {
 public:
  static constexpr int kMaxLobes = 64;

  ScratchedPointBsdf(const Bsdf* base, double baseWeight);
  void addLobe(const ScratchLobe& lobe);

  Rgb eval(const Vec3& wo, const Vec3& wi) const override;
  double pdf(const Vec3& wo, const Vec3& wi) const override;
  // Value and pdf share each lobe's frame change and table look-ups: one pass over the lobes.
  Rgb evalWithPdf(const Vec3& wo, const Vec3& wi, double& pdfOut) const override;
  std::optional<BsdfSample> sample(const Vec3& wo, double u1, double u2,
                                   double uLobe) const override;
  std::vector<std::vector<std::string>> layerSets() const override;
  void evalLayerSet(int set, const Vec3& wo, const Vec3& wi, std::span<Rgb> out) const override;

  double baseWeight() const { return m_baseWeight; }
  int lobeCount() const { return m_count; }
  const ScratchLobe& lobe(int i) const { return m_lobes[i]; }
  double scratchWeight() const { return m_scratchWeight; }

 private:
  double scratchValue(const Vec3& wo, const Vec3& wi) const;
  void valueAndPdf(const Vec3& wo, const Vec3& wi, Rgb& value, double& pdf) const;

  const Bsdf* m_base;
  double m_baseWeight;
  double m_scratchWeight = 0;
  int m_count = 0;
  ScratchLobe m_lobes[kMaxLobes];
};

class ScratchedMaterial final : public SpatialBsdf {
 public:
  static constexpr int kMaxSubLayers = 64;
  static constexpr int kMaxSubLayersPerLayer = 16;
  static constexpr double kSpreadStepDeg = 6;

  // Throws core::Error("material.bad-parameter") for an invalid set of parameters.
  explicit ScratchedMaterial(ScratchedParams params);

  const Bsdf& at(const SurfacePoint& point, BsdfSlot& slot) const override;

  Rgb eval(const Vec3& wo, const Vec3& wi) const override { return m_farField.eval(wo, wi); }
  double pdf(const Vec3& wo, const Vec3& wi) const override { return m_farField.pdf(wo, wi); }
  Rgb evalWithPdf(const Vec3& wo, const Vec3& wi, double& pdfOut) const override {
    return m_farField.evalWithPdf(wo, wi, pdfOut);
  }
  std::optional<BsdfSample> sample(const Vec3& wo, double u1, double u2,
                                   double uLobe) const override {
    return m_farField.sample(wo, u1, u2, uLobe);
  }
  std::vector<std::vector<std::string>> layerSets() const override {
    return m_farField.layerSets();
  }
  void evalLayerSet(int set, const Vec3& wo, const Vec3& wi, std::span<Rgb> out) const override {
    m_farField.evalLayerSet(set, wo, wi, out);
  }

  // The sub-layers actually used (spread expanded), with their brdf.
  struct SubLayer {
    ScratchLayer layer;
    const ScratchBrdf* brdf;
  };
  const std::vector<SubLayer>& subLayers() const { return m_subLayers; }
  // Relative areas alpha_s of every sub-layer at a point (SurfacePoint units, converted with
  // cmPerUnit); the far field gives each sub-layer's mean coverage.
  void coverages(const SurfacePoint& point, std::span<double> out) const;
  const ScratchedParams& params() const { return m_params; }

 private:
  ScratchedParams m_params;
  std::vector<SubLayer> m_subLayers;
  ScratchedPointBsdf m_farField;
};

}  // namespace apparatus::materials
