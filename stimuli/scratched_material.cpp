#include "stimuli/scratched_material.hpp"

#include "core/error.hpp"
#include "materials/hazy_gloss.hpp"
#include "materials/lambertian.hpp"
#include "materials/scratch_table_cache.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

namespace apparatus::stimuli {
namespace p = apparatus::protocols;
namespace m = apparatus::materials;

double surfaceCmPerUnit(const p::ShapeSpec& shape) {
  const double radiusUnits = shape.kind == p::ShapeKind::Plate ? std::sqrt(2.0) : 1.0;
  return shape.sizeCm / (2 * radiusUnits);
}

m::ScratchProfile scratchProfile(const p::ScratchProfileSpec& spec) {
  switch (spec.shape) {
    case p::ScratchProfileShape::VGroove: {
      const double depth = spec.openingDeg > 0
                               ? m::vGrooveDepthForOpening(spec.widthUm, spec.openingDeg)
                               : spec.depthUm;
      return m::vGrooveProfile(spec.widthUm, depth);
    }
    case p::ScratchProfileShape::Rounded:
      return m::roundedProfile(spec.widthUm, spec.depthUm);
    case p::ScratchProfileShape::Gaussian:
      return m::gaussianProfile(spec.widthUm, spec.depthUm);
    case p::ScratchProfileShape::Measured:
      return m::loadMeasuredProfile(spec.file.resolved);
  }
  APPARATUS_CHECK(false);
  return {};
}

namespace {

std::shared_ptr<const m::Bsdf> makeBase(const p::ScratchedSpec& spec) {
  const m::ConductorIor ior = m::ConductorIor::grey(spec.fresnel.eta, spec.fresnel.k);
  switch (spec.base.kind) {
    case p::ScratchBaseKind::Ward: {
      m::HazyGlossParams params;
      params.alphaN = params.alphaW = spec.base.alpha;
      params.kN = spec.base.k;
      params.kW = 0;
      params.ior = ior;
      m::validateHazyGloss(params);
      return std::make_shared<m::HazyGloss>(params);
    }
    case p::ScratchBaseKind::HazyGloss: {
      const p::HazyGlossSpec& h = spec.base.hazyGloss;
      m::HazyGlossParams params;
      params.alphaN = h.alphaN;
      params.alphaW = h.alphaW;
      params.kN = h.kN;
      params.kW = h.kW;
      params.ior = ior;
      m::validateHazyGloss(params);
      return std::make_shared<m::HazyGloss>(params);
    }
    case p::ScratchBaseKind::Lambertian: {
      const auto& a = spec.base.lambertian.albedo;
      return std::make_shared<m::Lambertian>(core::Rgb{a[0], a[1], a[2]});
    }
  }
  APPARATUS_CHECK(false);
  return nullptr;
}

}  // namespace

std::shared_ptr<const m::ScratchedMaterial> makeScratchedMaterial(const p::ScratchedSpec& spec,
                                                                  double cmPerUnit) {
  m::ScratchSimulationSettings sim;
  sim.resolution = spec.tableResolution;
  sim.raysPerBin = kScratchRaysPerBin;
  sim.eta = spec.fresnel.eta;
  sim.k = spec.fresnel.k;
  sim.interreflections = spec.interreflections;

  m::ScratchedParams params;
  params.base = makeBase(spec);
  params.cmPerUnit = cmPerUnit;
  std::map<std::string, std::shared_ptr<const m::ScratchBrdf>> brdfs;  // by table key
  const double cone = kScratchConeHalfWidthDeg * core::kPi / 180;
  for (const p::ScratchLayerSpec& layer : spec.layers) {
    const m::ScratchProfile profile = scratchProfile(layer.profile);
    const std::string key = m::scratchTableKey(profile, sim);
    auto& brdf = brdfs[key];
    if (!brdf)
      brdf = std::make_shared<m::ScratchBrdf>(*m::loadOrSimulateScratchTable(profile, sim).table,
                                              cone);
    m::ScratchedLayer l;
    l.geometry.orientationRad = layer.orientationDeg * core::kPi / 180;
    l.geometry.densityPerCm = layer.densityPerCm;
    l.geometry.lengthCm = layer.lengthMm / 10;
    l.geometry.widthCm = profile.widthUm * 1e-4;
    l.geometry.seed = layer.seed;
    l.spreadRad = layer.orientationSpreadDeg * core::kPi / 180;
    l.brdf = brdf;
    params.layers.push_back(std::move(l));
  }
  return std::make_shared<m::ScratchedMaterial>(std::move(params));
}

}  // namespace apparatus::stimuli
