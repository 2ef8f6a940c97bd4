// A specular model made of isotropic Ward lobes under one conductor Fresnel factor, described
// lobe by lobe for a renderer that integrates each lobe against distant light on its own
// (renderer/probe_reflection.hpp).
//
//   f(wo, wi) = F(ĥ·wi) · Σ_l beauty[l] · k[l] · ρ(α[l]; wo, wi)
//
// with ρ the unit-reflectance Ward lobe of materials/ward.hpp in the model's normalisation.
// Each image layer the model reports (Bsdf::layerSets, flattened in order) is a linear
// combination of the same lobes: layer q = F · Σ_l layers[q][l] · k[l] · ρ(α[l]). Hazy gloss
// without a diffuse term is of this form: lobes narrow, wide and central (the central lobe of
// materials/halo.hpp), beauty = narrow + wide, halo = narrow + wide − central.
#pragma once

#include "materials/fresnel.hpp"
#include "materials/ward.hpp"

#include <vector>

namespace apparatus::materials {

struct WardLobes {
  WardVariant variant = WardVariant::Original;
  ConductorIor ior;
  std::vector<double> alpha;                // roughness of each lobe
  std::vector<double> k;                    // reflectance of each lobe
  std::vector<double> beauty;               // weight of each lobe in f
  std::vector<std::vector<double>> layers;  // per layer, the weight of each lobe

  Rgb fresnel(double cosThetaD) const {
    if (ior.isGrey()) {
      const double f = fresnelConductor(cosThetaD, ior.eta.x, ior.k.x);
      return {f, f, f};
    }
    return fresnelConductor(cosThetaD, ior);
  }
};

}  // namespace apparatus::materials
