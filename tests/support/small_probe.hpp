// A shipped light probe box-filtered to a smaller size, for tests whose set-up scales with the
// probe's texels (the probe reflection table): the same light, a sixteenth of the cells.
#pragma once

#include "core/image.hpp"
#include "core/image_io.hpp"

#include <memory>
#include <string>

namespace apparatus::testing {

inline std::shared_ptr<const core::Image> smallProbe(const std::string& name, int factor) {
  const core::Image full =
      core::readImage(std::string(APPARATUS_SOURCE_DIR) + "/assets/envmaps/" + name + ".exr");
  const int w = full.width() / factor, h = full.height() / factor;
  auto small = std::make_shared<core::Image>(w, h, std::vector<std::string>{"R", "G", "B"});
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    const int from = full.channelIndex(names[c]);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double sum = 0;
        for (int dy = 0; dy < factor; ++dy)
          for (int dx = 0; dx < factor; ++dx)
            sum += full.at(from, factor * x + dx, factor * y + dy);
        small->at(c, x, y) = float(sum / (factor * factor));
      }
  }
  return small;
}

}  // namespace apparatus::testing
