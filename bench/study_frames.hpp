// What the renderer benchmarks share: CPU time and the study's stimuli by their coordinates.
#pragma once

#include "protocols/stimulus_spec.hpp"

#include <cmath>
#include <ctime>
#include <vector>

namespace apparatus::bench {

// CPU seconds used by this process, all threads. On a machine shared with other work the wall
// time includes waiting for a core; rates per CPU second do not.
inline double cpuNow() { return double(std::clock()) / CLOCKS_PER_SEC; }

// The stimulus of the hazy-gloss study at (alpha_w, ratio_n), or null.
inline const protocols::StimulusSpec* studyStimulus(
    const std::vector<protocols::StimulusSpec>& specs, double alphaW, double ratioN) {
  for (const auto& s : specs)
    if (std::abs(s.space.at("alpha_w") - alphaW) < 1e-3 &&
        std::abs(s.space.at("ratio_n") - ratioN) < 1e-3)
      return &s;
  return nullptr;
}

}  // namespace apparatus::bench
