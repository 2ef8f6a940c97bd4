// Protocol texts that several tests share.
#pragma once

namespace apparatus::test {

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
