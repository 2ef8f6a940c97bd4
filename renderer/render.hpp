// Rendering a Scene: path tracing with multiple importance sampling of the BSDF and the light
// probe, adaptive sampling to a display-referred noise target, AOVs and per-lobe layers.
//
//   Film film = renderer::render(scene, settings);
//   core::Image image = film.toImage();            // EXR channels, see film.hpp
//
// A Renderer keeps the prepared geometry (mesh, BVH) and light probe, so animation frames
// reuse them: Renderer r(scene); for (f ...) r.renderFrame(f, settings).
//
// Determinism: every pixel draws its samples from its own stream, seeded from
// (settings.seed, frame, pixel), and accumulates them in a fixed order; the BVH is built on one
// thread. The same scene and settings therefore give the same bytes with any thread count.
#pragma once

#include "renderer/environment.hpp"
#include "renderer/film.hpp"
#include "renderer/geometry.hpp"
#include "renderer/probe_reflection.hpp"
#include "renderer/render_settings.hpp"
#include "renderer/scene.hpp"

#include <cstdint>
#include <memory>
#include <mutex>

namespace apparatus::renderer {

class Renderer {
 public:
  // Builds the geometry and loads the light probe, or shares those another renderer of the
  // process built (renderer/shared_scene.hpp). Throws core::Error for a bad shape, mesh
  // file or light probe (naming the file) and for a missing material.
  explicit Renderer(const Scene& scene);

  // Renders `frame` of the scene's animation (the scene's own `frame` is ignored here).
  Film renderFrame(int frame, const RenderSettings& settings) const;
  // The once-per-scene set-up that frames of these settings use (renderFrame does it when
  // needed): which rays leaving the object cannot come back (Geometry::prepareClearSides),
  // worth its cost only when a frame traces many camera samples per triangle; and the
  // probe's reflection table when the settings use it (usesProbeTable). A caller that times
  // renders at a reduced size calls it with the full-size settings first.
  void prepareFor(const RenderSettings& settings) const;
  // Whether frames of these settings use the probe reflection table: the material is made of
  // Ward lobes (Bsdf::wardLobes), the camera orthographic, the probe not black, and
  // settings.probeTable On, or Auto with at least 2^20 camera samples in the first pass (a
  // 256 x 256 frame of 16 spp: about where one frame without the table costs what the table's
  // three lobes take to build, 3 to 5 CPU seconds each, shared by all frames and kept on disk).
  bool usesProbeTable(const RenderSettings& settings) const;
  // Auto's bar: the camera samples of a frame's first pass from which it uses the table.
  static constexpr std::uint64_t kAutoProbeTableSamples = std::uint64_t(1) << 20;
  // The part of that rule that depends on the settings alone: On, or Auto with a large enough
  // first pass.
  static bool settingsCallForProbeTable(const RenderSettings& settings);
  // At most this much memory per frame holds first-pass sums for the second pass to continue;
  // pixels beyond it trace their first samples again (to the same sums).
  static constexpr std::uint64_t kKeptSumsBytes = 48ull << 20;
  // The most one pixel's kept sums take.
  static constexpr std::uint64_t kKeptSumsBytesPerPixel = 1224;
  // The table, built on first use; null when usesProbeTable(settings) is false.
  const ProbeReflection* probeTable(const RenderSettings& settings) const;

  const Scene& scene() const { return m_scene; }
  const Geometry& geometry() const { return *m_geometry; }
  const EnvironmentLight& environment() const { return *m_environment; }

 private:
  // Whether frames of these settings prepare the clear sides: a first pass of at least 32
  // camera samples per triangle. With the probe table they also take no light sample at a
  // first vertex on a clear side (render.cpp, tracePath), so the rule, not whether an
  // earlier frame prepared them, decides, and a frame renders the same alone or after others.
  bool framesUseClearSides(const RenderSettings& settings) const;

  Scene m_scene;
  // Shared with the process's other renderers of the same shape and probe
  // (renderer/shared_scene.hpp).
  std::shared_ptr<const Geometry> m_geometry;
  std::shared_ptr<const EnvironmentLight> m_environment;
  double m_environmentRotationDeg = 0;
  mutable std::unique_ptr<ProbeReflection> m_probeTable;
  std::unique_ptr<std::mutex> m_probeTableMutex = std::make_unique<std::mutex>();  // movable
};

// Renders scene.frame.
Film render(const Scene& scene, const RenderSettings& settings);

}  // namespace apparatus::renderer
