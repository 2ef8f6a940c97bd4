// The result of a render: linear radiance with per-pixel statistics, AOVs and per-lobe layers.
//
// Radiance is linear, scene-referred RGB in the units of the light probe. Alpha is the fraction
// of the pixel filter's samples that hit the object. N (camera space: x right, y up, z toward
// the viewer) and Z (distance from the camera along the view axis, object units) are averaged
// over the samples that hit; they are 0 where alpha is 0. Each layer is an RGB image; within a
// layer set (e.g. {narrow, wide}) the layers plus the "background" layer (present when the
// background is the environment) sum to the beauty image up to float rounding.
#pragma once

#include "core/image.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace apparatus::renderer {

struct RenderStats {
  double sppMean = 0;
  int sppMin = 0;
  int sppMax = 0;
  double noiseMean = 0;  // mean over pixels of the reached noise, 8-bit code values
  double noiseMax = 0;
  double convergedFraction = 0;  // pixels that reached the target before maxSpp
  double seconds = 0;
  std::uint64_t samples = 0;   // camera samples (paths), as the spp image counts them
  // Of those, the samples of pixels written without drawing them: every ray of their footprint
  // misses the object's bounding sphere (renderer.md, noise and adaptive sampling).
  std::uint64_t samplesSkipped = 0;
  std::uint64_t rays = 0;      // rays traced: closest-hit and shadow
  int clampedProbePixels = 0;  // negative light-probe pixels set to 0
};

struct FilmLayer {
  std::string name;        // "narrow", "halo", "background", ...
  std::vector<float> rgb;  // interleaved, width * height * 3
};

struct Film {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  // interleaved RGB
  std::vector<float> alpha;
  std::vector<float> variance;  // interleaved RGB: variance of the pixel mean (empty if off)
  std::vector<std::uint32_t> spp;
  std::vector<float> noise;   // reached standard error, 8-bit code values
  std::vector<float> normal;  // interleaved xyz (empty if off)
  std::vector<float> depth;   // (empty if off)
  std::vector<FilmLayer> layers;
  std::vector<std::vector<std::string>> layerSets;  // names of the layers in each set
  RenderStats stats;

  // Channels: R G B A, var.R var.G var.B spp noise, N.x N.y N.z, Z, <layer>.R/G/B.
  // Render statistics go into string attributes ("render.sppMean", ...).
  core::Image toImage() const;
  const FilmLayer* layer(const std::string& name) const;
};

}  // namespace apparatus::renderer
