// From a protocol's resolved stimulus blocks to what the renderer and the material models take.
//
// This is the one place where protocol vocabulary (docs/protocols.md) meets renderer
// vocabulary (docs/renderer.md); each mapping that is not one-to-one is explained next to it.
#pragma once

#include "materials/bsdf.hpp"
#include "protocols/protocol.hpp"
#include "renderer/render_settings.hpp"
#include "renderer/scene.hpp"

#include <memory>

namespace apparatus::stimuli {

// The reflectance model of a material block. Throws core::Error naming the protocol location
// when the block cannot be built.
std::shared_ptr<const materials::Bsdf> makeMaterial(const protocols::MaterialSpec& spec,
                                                    const core::FileLoc& where = {});

// Scene for frame 0 (the renderer's Renderer::renderFrame takes the frame index).
renderer::Scene makeScene(const protocols::StimulusParams& params);

// The display transform a stimulus set is tone mapped with (exposure resolved for the set).
renderer::DisplayTransform makeDisplayTransform(const protocols::ToneMapSpec& tonemap,
                                                double exposure);

// Render settings; `preview` divides each side by 4 (at least 32 pixels), caps samples at 64
// and relaxes the noise target to 2 code values.
renderer::RenderSettings makeRenderSettings(const protocols::RenderSpec& render,
                                            const renderer::DisplayTransform& display,
                                            std::uint64_t seed, bool preview);

// Frames a stimulus has (preview keeps at most kPreviewFrames, evenly spread over the cycle).
inline constexpr int kPreviewFrames = 4;
std::vector<int> framesToRender(const protocols::AnimationSpec& animation, bool preview);
// How many of those frames must be rendered: frames of one pose share a render
// (renderer::poseFrame), so a rock of 48 frames needs 25.
int posesToRender(const protocols::AnimationSpec& animation, bool preview);
// The renderer's animation for a protocol's.
renderer::Animation makeAnimation(const protocols::AnimationSpec& animation);

}  // namespace apparatus::stimuli
