// Small helpers for the renderer's AVX2 code (renderer/cpu_features.hpp): included only by the
// .cpp files that have such code, inside their APPARATUS_AVX2_LANES sections.
#pragma once

#include "renderer/cpu_features.hpp"

#if defined(APPARATUS_AVX2_LANES)
#include <immintrin.h>

namespace apparatus::renderer {

// a in the lanes where mask is set, b in the others (each lane of mask all ones or all zeros,
// as comparisons give).
APPARATUS_AVX2 inline __m256d selectLanes(__m256d mask, __m256d a, __m256d b) {
  return _mm256_blendv_pd(b, a, mask);
}

}  // namespace apparatus::renderer
#endif
