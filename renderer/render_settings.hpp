// How to render: image size, sampling and noise target, threads, outputs.
#pragma once

#include "renderer/display_transform.hpp"
#include "renderer/sampler.hpp"

#include <cstdint>
#include <string>

namespace apparatus::renderer {

// Pixel reconstruction filter, applied by importance sampling each sample's position within
// its pixel's footprint (so every sample belongs to exactly one pixel, and pixels stay
// independent): Box covers the pixel; Tent has radius `filterRadius` pixels (default 1), a
// triangle in x times a triangle in y.
enum class PixelFilter { Box, Tent };

// What the camera sees where no object is: nothing (alpha 0, radiance 0), or the light probe.
enum class Background { Transparent, Environment };

struct RenderOutputs {
  bool variance = true;  // "var.R/G/B", "spp", "noise" channels
  bool normal = true;    // "N.x/y/z": camera-space shading normal at the first hit
  bool depth = true;     // "Z": distance along the view axis to the first hit
  bool layers = true;    // per-lobe layers when the material has layer sets
};

// Whether the first bounce of an orthographic view of a Ward-lobe material uses the tabulated
// reflection of the probe as a control variate (renderer/probe_reflection.hpp): Auto does when
// the frame is large enough for the table's set-up to pay (Renderer::usesProbeTable).
enum class ProbeTable { Auto, On, Off };

struct RenderSettings {
  int width = 512;
  int height = 512;

  DisplayTransform display;  // defines the space in which noise is measured
  double noiseTarget = 0.5;  // standard error in 8-bit code values; <= 0 samples maxSpp
  // The display value, in [0, 1], of the background a transparent frame is shown over (the
  // experiment composites it there, experiments/gl_stimulus_pass.cpp). Noise is measured on
  // the pixel as shown: each sample that misses the object counts as the radiance that
  // displays as this value. 0 measures it over black, on the premultiplied pixel.
  double shownOver = 0;
  int minSpp = 16;
  int maxSpp = 1024;
  SamplerKind sampler = SamplerKind::Sobol;
  PixelFilter filter = PixelFilter::Tent;
  double filterRadius = 1.0;  // Tent only, in pixels

  int maxDepth = 8;       // scattering events along a path
  int rouletteDepth = 3;  // Russian roulette from this scattering event on

  ProbeTable probeTable = ProbeTable::Auto;

  Background background = Background::Transparent;
  RenderOutputs outputs;

  std::uint64_t seed = 1;
  int threads = 0;  // 0: all cores
  int tileSize = 16;
  std::string progressLabel;  // non-empty: report progress under this label
};

// Throws Error("renderer.bad-setting") naming the field when a value is out of range.
void validateSettings(const RenderSettings& settings);

}  // namespace apparatus::renderer
