// The image limits the image fuzz targets read with: smaller than the defaults, so that the
// largest image a fuzzer may legitimately build (2048 x 2048 x 4 floats, 64 MiB) stays far below
// the fuzzer's memory limit, and any larger allocation is a finding: something allocated from a
// header before the limits were checked.
#pragma once

#include "core/image.hpp"

namespace apparatus::fuzz {

inline core::ImageLimits fuzzImageLimits() {
  core::ImageLimits limits;
  limits.maxWidth = 2048;
  limits.maxHeight = 2048;
  limits.maxPixels = std::int64_t(2048) * 2048;
  limits.maxChannels = 16;
  limits.maxSamples = std::int64_t(2048) * 2048 * 4;
  return limits;
}

}  // namespace apparatus::fuzz
