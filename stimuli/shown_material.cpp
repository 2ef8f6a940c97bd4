#include "stimuli/shown_material.hpp"

#include "materials/haze_edit.hpp"
#include "protocols/stimulus_spec.hpp"

namespace apparatus::stimuli {
namespace p = apparatus::protocols;

materials::HazyGlossParams hazyGlossParams(const p::HazyGlossSpec& spec,
                                           materials::WardVariant variant) {
  materials::HazyGlossParams m;
  m.alphaN = spec.alphaN;
  m.alphaW = spec.alphaW;
  m.kN = spec.kN;
  m.kW = spec.kW;
  m.ior = materials::ConductorIor::grey(spec.fresnel.eta, spec.fresnel.k);
  m.variant = variant;
  return m;
}

std::optional<ShownHazyGloss> shownHazyGloss(const p::StimulusParams& stimulus,
                                             materials::WardVariant variant) {
  if (stimulus.source) return std::nullopt;
  ShownHazyGloss shown;
  if (stimulus.material.model == p::MaterialModel::HazyGloss) {
    shown.params = hazyGlossParams(stimulus.material.hazyGloss, variant);
  } else if (stimulus.material.model == p::MaterialModel::HazeEdit) {
    shown.params = hazyGlossParams(stimulus.material.hazeEdit.base, variant);
    shown.haloGain = stimulus.material.hazeEdit.haloGain;
  } else {
    return std::nullopt;
  }
  for (const auto& m : stimulus.manipulations)
    if (m.kind == p::ManipulationKind::HaloGain) shown.haloGain *= m.haloGain.gain;
  return shown;
}

materials::HazyGlossCorrelates correlatesOf(const ShownHazyGloss& shown) {
  return shown.haloGain == 1 ? materials::hazyGlossCorrelates(shown.params)
                             : materials::hazeEditCorrelates(shown.params, shown.haloGain);
}

nlohmann::json correlatesJson(const p::StimulusParams& stimulus) {
  auto shown = shownHazyGloss(stimulus);
  if (!shown) return nullptr;
  materials::HazyGlossCorrelates c = correlatesOf(*shown);
  auto n = [](double v) { return p::normaliseNumber(v); };
  return {{"halo_energy", n(c.haloEnergy)},
          {"alpha_c", n(c.alphaC)},
          {"k_c", n(c.kC)},
          {"excess_kurtosis", n(c.excessKurtosis)},
          {"hunter_2", n(c.hunter2)},
          {"hunter_5", n(c.hunter5)},
          {"hunter_20", n(c.hunter20)}};
}

}  // namespace apparatus::stimuli
