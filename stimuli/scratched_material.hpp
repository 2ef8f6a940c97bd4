// From a protocol's `scratched` material block to materials::ScratchedMaterial (seed section
// 3.2.2, eq. 3.11-3.13; docs/scratches.md).
//
// Each layer's profile is simulated once per shape and settings (materials/scratch_table_cache:
// memory, then the on-disk cache) and shared by the layers that use it. Choices made here:
//  - the Ward base is a mirror-like Ward lobe (roughness `alpha`, reflectance `k`) times the
//    scratched metal's Fresnel, as the hazy-gloss lobes are; a hazy-gloss base takes the same
//    Fresnel; a Lambertian base is a diffuse paint without Fresnel;
//  - the cone of eq. 3.11 is widened to a tent of half-width kScratchConeHalfWidthDeg;
//  - a measured profile keeps its own width (the CSV is in micrometres); `width_um` applies to
//    the analytic profiles.
#pragma once

#include "materials/scratched.hpp"
#include "protocols/protocol.hpp"

#include <memory>

namespace apparatus::stimuli {

inline constexpr double kScratchConeHalfWidthDeg = 1.0;
inline constexpr int kScratchRaysPerBin = 4096;

// Centimetres per object unit of the renderer for this shape: the object's bounding sphere has
// diameter `size_cm` (blob, sphere and normalised meshes have radius 1; the plate is 2 units
// wide, so its half-diagonal is sqrt(2) units).
double surfaceCmPerUnit(const protocols::ShapeSpec& shape);

// Throws core::Error: "material.bad-parameter" for values out of range, "profile.bad-file" for
// a measured profile that cannot be read.
std::shared_ptr<const materials::ScratchedMaterial> makeScratchedMaterial(
    const protocols::ScratchedSpec& spec, double cmPerUnit);

// The profile a layer describes (in micrometres).
materials::ScratchProfile scratchProfile(const protocols::ScratchProfileSpec& spec);

}  // namespace apparatus::stimuli
