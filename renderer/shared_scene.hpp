// The parts of a scene that renderers of one process share: the geometry (mesh, BVH, clear
// sides) of a shape in a pose, and a light probe with its sampling tables.
//
// A study's stimuli differ in material and mostly share one shape and one probe; each renderer
// used to build its own, so a look at one frame (`apparatus render`, whose set exposure renders
// every stimulus small) built 26 BVHs of the same blob and read the probe 26 times. Both are
// immutable once built (the clear sides are prepared once, thread-safely, inside Geometry), so
// sharing them changes no render. Entries are found by what defines them: the shape's and
// pose's parameters (to the bit), the probe file's path, size and modification time and the
// intensity, or the procedural preset. Mesh files and probes given as images are not shared.
// Entries no renderer holds are kept, the kKeep most recently used of each kind.
#pragma once

#include "renderer/environment.hpp"
#include "renderer/geometry.hpp"
#include "renderer/scene.hpp"

#include <cstddef>
#include <memory>

namespace apparatus::renderer {

constexpr std::size_t kKeepSharedScenes = 4;

// Throws what Geometry's and EnvironmentLight's constructors throw (a bad shape, a probe that
// cannot be read), and caches nothing then.
std::shared_ptr<const Geometry> sharedGeometry(const Shape& shape, const ObjectPose& pose);
std::shared_ptr<const EnvironmentLight> sharedEnvironment(const Lighting& lighting);

// For tests: how many of each are kept, and forgetting them.
struct SharedSceneCounts {
  std::size_t geometries = 0, environments = 0;
  std::size_t geometriesBuilt = 0, environmentsBuilt = 0;  // over the process
};
SharedSceneCounts sharedSceneCounts();
void clearSharedScenes();

}  // namespace apparatus::renderer
