// Protocol texts that several tests share.
#pragma once

#include <string>
#include <string_view>

namespace apparatus::test {

// A rating study of four spheres (a 2 x 2 hazy-gloss space, alpha_w x ratio_n, under the
// procedural studio light: nothing to load) shown `repetitions` times each, with one scale,
// "matte", or the given scale lines (YAML list items indented by four spaces).
inline constexpr std::string_view kMatteScale = "    - {name: matte, left: glossy, right: matte}\n";
inline std::string sphereRatingProtocol(std::string_view name, int seed, int repetitions,
                                        std::string_view scales = kMatteScale) {
  std::string text = "apparatus: 1\nname: ";
  text += name;
  text += "\nseed: " + std::to_string(seed) + R"(
stimuli:
  space:
    alpha_w: [0.1, 0.2]
    ratio_n: [0.25, 0.75]
  material: {model: hazy-gloss, alpha_n: 0.04, alpha_w: alpha_w, k_n: ratio_n * 0.9, k_w: (1 - ratio_n) * 0.9}
  shape: {kind: sphere}
  lighting: {kind: procedural, preset: studio}
experiment:
  task: rating
  scales:
)";
  text += scales;
  text += "  repetitions: " + std::to_string(repetitions) + "\n";
  return text;
}

// A simulated observer for sphereRatingProtocol's "matte" scale: it rises with alpha_w.
inline std::string matteObserverModel(std::string_view name) {
  std::string text = "observer: 1\nname: ";
  text += name;
  text += R"(
ratings:
  noise: 0.05
  scales:
    matte: {intercept: 0.3, weights: {alpha_w: 1.5}}
)";
  return text;
}

// Four small hazy-gloss stimuli (2 x 2 space) of two frames each at 24 x 24 px under the venice
// probe, with a one-scale rating experiment: a second or two of rendering.
inline constexpr const char* kTinySetProtocol = R"(apparatus: 1
name: tiny-set
stimuli:
  space:
    alpha_w: [0.08, 0.2]
    ratio_n: [0.25, 0.75]
  material:
    model: hazy-gloss
    alpha_n: 0.0396
    alpha_w: alpha_w
    k_n: ratio_n * 0.95
    k_w: (1 - ratio_n) * 0.95
  shape: {kind: blob, seed: 3}
  lighting: {kind: envmap, envmap: assets/envmaps/venice.exr}
  animation: {kind: rock, frames: 2, fps: 24, amplitude_deg: 20}
  render: {size: [24, 24], min_spp: 4, max_spp: 8}
experiment:
  task: rating
  scales:
    - {name: glossy, left: matte, right: glossy}
)";

}  // namespace apparatus::test
