// The interface every reflectance model offers the renderer and the analysis.
//
// Conventions (shared by all models in materials/ and by renderer/):
//  - Directions live in the local shading frame: the surface normal is +z. Both `wo` (toward
//    the viewer) and `wi` (toward the light) point away from the surface and are unit length.
//  - `eval` returns the BRDF value f(wo, wi) in 1/sr, WITHOUT the cos(theta_i) factor.
//    Directions below the surface (wo.z <= 0 or wi.z <= 0) give zero.
//  - `sample` draws wi for a given wo from the model's own pdf (solid-angle measure) and returns
//    the value f(wo, wi) and that pdf; "no sample" (e.g. the drawn direction is below the
//    surface) is std::nullopt, never an error. `pdf(wo, wi)` must equal the pdf that `sample`
//    would report for the same pair (the renderer's MIS relies on this).
//  - A model made of additive parts can report each part's value, grouped in "layer sets"
//    (hazy gloss: {narrow, wide} and {central, halo}); the renderer writes each part as an
//    image layer, and within a set the layers sum to the beauty image (seed Fig. 3.20).
#pragma once

#include "core/vec.hpp"

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace apparatus::materials {

using core::Rgb;
using core::Vec3;

struct WardLobes;

struct BsdfSample {
  Vec3 wi;        // sampled direction toward the light, local frame
  Rgb value;      // f(wo, wi), 1/sr, without the cosine
  double pdf = 0; // solid-angle pdf of wi
};

class Bsdf {
 public:
  virtual ~Bsdf() = default;

  virtual Rgb eval(const Vec3& wo, const Vec3& wi) const = 0;
  virtual double pdf(const Vec3& wo, const Vec3& wi) const = 0;
  // u1, u2: a 2D sample in [0,1)^2 for the direction; uLobe in [0,1) picks a lobe when the
  // model samples a mixture.
  virtual std::optional<BsdfSample> sample(const Vec3& wo, double u1, double u2,
                                           double uLobe) const = 0;

  // What sample() draws before it discards a direction at or below the surface, for an
  // estimator of a function that is not zero there (the renderer's control variate, whose
  // nodes' hemispheres differ slightly from the surface's): drawnDirection gives the direction
  // sample() draws from the same numbers, on either side of the surface (nothing when it draws
  // none), and drawnPdf the density of such draws over the whole sphere, equal to pdf() above
  // the surface. The defaults draw nothing below it.
  virtual std::optional<Vec3> drawnDirection(const Vec3& wo, double u1, double u2,
                                             double uLobe) const {
    auto s = sample(wo, u1, u2, uLobe);
    return s ? std::optional<Vec3>(s->wi) : std::nullopt;
  }
  virtual double drawnPdf(const Vec3& wo, const Vec3& wi) const {
    return wi.z > 0 ? pdf(wo, wi) : 0.0;
  }

  // The model as isotropic Ward lobes under one Fresnel factor (materials/ward_lobes.hpp), for
  // a renderer that integrates the lobes against distant light one by one; null for a model
  // that is not of that form. The description must give exactly eval() and the layer parts.
  virtual const WardLobes* wardLobes() const { return nullptr; }

  // Names of the layer sets this model can split into (e.g. {"narrow","wide"} and
  // {"central","halo"} for hazy gloss); each set's values sum to eval(). The default is none.
  virtual std::vector<std::vector<std::string>> layerSets() const { return {}; }
  // Values of the parts of layer set `set` (same order as layerSets()[set]).
  virtual void evalLayerSet(int set, const Vec3& wo, const Vec3& wi, std::span<Rgb> out) const {}

  // The same values as the calls above, in one call: a renderer asks for them together at every
  // light sample, and a model whose parts share work (the half vector, the Fresnel term) can
  // compute it once by overriding these. The results must equal the separate calls.
  virtual Rgb evalWithPdf(const Vec3& wo, const Vec3& wi, double& pdfOut) const {
    pdfOut = pdf(wo, wi);
    return eval(wo, wi);
  }
  // Every layer set's parts, concatenated in layerSets() order; setSizes[s] is the size of set
  // s (out.size() is their sum).
  virtual void evalLayerSets(const Vec3& wo, const Vec3& wi, std::span<const int> setSizes,
                             std::span<Rgb> out) const {
    std::size_t offset = 0;
    for (std::size_t set = 0; set < setSizes.size(); ++set) {
      auto n = std::size_t(setSizes[set]);
      evalLayerSet(int(set), wo, wi, out.subspan(offset, n));
      offset += n;
    }
  }
  // evalWithPdf and, when `layers` is not empty, evalLayerSets at the same pair.
  virtual Rgb evalWithPdfAndLayers(const Vec3& wo, const Vec3& wi, double& pdfOut,
                                   std::span<const int> setSizes, std::span<Rgb> layers) const {
    Rgb f = evalWithPdf(wo, wi, pdfOut);
    if (!layers.empty()) evalLayerSets(wo, wi, setSizes, layers);
    return f;
  }
  // sample and, when `layers` is not empty and a direction was drawn, evalLayerSets at the
  // sampled pair (layers are left untouched when there is no sample).
  virtual std::optional<BsdfSample> sampleWithLayers(const Vec3& wo, double u1, double u2,
                                                     double uLobe, std::span<const int> setSizes,
                                                     std::span<Rgb> layers) const {
    auto s = sample(wo, u1, u2, uLobe);
    if (s && !layers.empty()) evalLayerSets(wo, s->wi, setSizes, layers);
    return s;
  }
};

}  // namespace apparatus::materials
