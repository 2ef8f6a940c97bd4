// What material a stimulus shows, for its physical correlates (seed Fig. 3.19).
//
// A hazy-gloss or haze-edit material block gives it directly. An image-space halo gain on a
// render (seed Fig. 3.20: the halo layer scaled before it is added back to the central layer)
// shows exactly the haze-edit material with that gain, so the gains multiply in. Other
// materials (Lambertian, scratched) and external images have no hazy-gloss correlates.
#pragma once

#include "materials/correlates.hpp"
#include "materials/hazy_gloss.hpp"
#include "protocols/protocol.hpp"

#include <nlohmann/json.hpp>

#include <optional>

namespace apparatus::stimuli {

materials::HazyGlossParams hazyGlossParams(
    const protocols::HazyGlossSpec& spec,
    materials::WardVariant variant = materials::WardVariant::Original);

struct ShownHazyGloss {
  materials::HazyGlossParams params;
  double haloGain = 1;  // 1: the hazy-gloss material itself
};
std::optional<ShownHazyGloss> shownHazyGloss(
    const protocols::StimulusParams& stimulus,
    materials::WardVariant variant = materials::WardVariant::Original);

materials::HazyGlossCorrelates correlatesOf(const ShownHazyGloss& shown);

// {"halo_energy", "alpha_c", "k_c", "excess_kurtosis", "hunter_2", "hunter_5", "hunter_20"}, or
// null when the stimulus shows no hazy-gloss material. Written into manifest params as
// "correlates", where simulated observers and the analysis find them.
nlohmann::json correlatesJson(const protocols::StimulusParams& stimulus);

}  // namespace apparatus::stimuli
