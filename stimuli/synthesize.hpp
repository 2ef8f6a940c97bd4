// Making one stimulus: scene from its spec -> render (or load the external source) ->
// manipulations -> tone mapping -> files.
//
//   base frames   renderBase() or loadSource(): linear HDR frames with every AOV channel
//   manipulated   applyManipulations(): the protocol's flow-warp / halo-gain / surface-flow, in
//                 order, on each linear frame
//   display       toneMap(): RGBA with straight alpha, display-referred and sRGB encoded
//
// The base render depends only on the blocks that change what the renderer sees (material,
// shape, lighting, camera, animation, render settings, and the display transform that sets the
// noise target), so stimuli that differ only in their manipulations share one render: same
// pixels, same noise. Its seed is derived from those blocks (renderKey), not from the
// stimulus id, which is what makes the sharing exact.
#pragma once

#include "core/image.hpp"
#include "protocols/stimulus_spec.hpp"
#include "renderer/display_transform.hpp"
#include "stimuli/manifest.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace apparatus::stimuli {

struct SynthesisSettings {
  bool preview = false;
  double exposure = 1;             // linear exposure of the whole set
  std::uint64_t protocolSeed = 1;
  int threads = 0;                 // renderer threads; 0 = all cores
  std::string progressLabel;       // non-empty: per-frame render progress under this label
};

struct BaseFrames {
  std::vector<int> frameIndices;   // animation frames, in order
  // The distinct images: linear, premultiplied radiance + AOVs (see renderer/film.hpp). Frames
  // of one pose share one (renderer::poseFrame), so a rock holds about half its frames.
  std::vector<core::Image> images;
  std::vector<std::size_t> imageOf;  // per frame (as frameIndices): its entry in images
  RenderStats stats;               // spp, noise, seconds over all frames
  double fps = 0;                  // 0 for a still
  bool rendered = false;           // false: loaded from an external source

  std::size_t frameCount() const { return frameIndices.size(); }
  const core::Image& frame(std::size_t i) const { return images[imageOf[i]]; }
};

// Identity of the base render of a stimulus (SHA-256 hex); equal keys give identical renders.
std::string renderKey(const protocols::StimulusParams& params, const SynthesisSettings& settings);

// Renders every frame of the stimulus (preview: fewer, smaller, noisier).
BaseFrames renderBase(const protocols::StimulusParams& params, const SynthesisSettings& settings);
// Loads the stimulus's external image (and mask, into "A"). Errors name the protocol line.
BaseFrames loadSource(const protocols::SourceSpec& source);
// renderBase or loadSource, whichever the stimulus asks for.
BaseFrames makeBase(const protocols::StimulusParams& params, const SynthesisSettings& settings);

// The protocol's manipulations, in order, applied to one linear frame. Random patterns
// (surface-flow noise) derive from `protocolSeed` alone, so every stimulus of a set deforms the
// same pattern and only the manipulation's parameters differ between them.
core::Image applyManipulations(const core::Image& frame,
                               const std::vector<protocols::ManipulationSpec>& manipulations,
                               std::uint64_t protocolSeed = 1);

// The surface-flow noise pattern: grey, values in [0, 1], features about `featureFraction` of
// the width across, tiling seamlessly in both directions (periodic bicubic interpolation of a
// seeded random lattice).
core::Image surfaceFlowNoise(int width, int height, double featureFraction, std::uint64_t seed);

// Display-referred RGBA (straight alpha): R, G, B sRGB-encoded through the set's tone mapping,
// A the coverage. Pixels with no coverage are black.
core::Image toneMap(const core::Image& linear, const renderer::DisplayTransform& display);

// The exposure that maps `percentile` of object luminance (alpha >= 0.5 pixels of `frames`)
// to the display value `to` through the tone operator. 1 when no pixel is covered.
double exposureFromPercentile(const std::vector<const core::Image*>& frames, double percentile,
                              double to, renderer::ToneOperator tone);

}  // namespace apparatus::stimuli
