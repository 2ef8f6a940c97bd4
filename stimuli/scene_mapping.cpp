#include "stimuli/scene_mapping.hpp"

#include "core/error.hpp"
#include "materials/haze_edit.hpp"
#include "materials/hazy_gloss.hpp"
#include "materials/lambertian.hpp"
#include "stimuli/scratched_material.hpp"
#include "stimuli/shown_material.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace apparatus::stimuli {
namespace p = apparatus::protocols;

std::shared_ptr<const materials::Bsdf> makeMaterial(const p::MaterialSpec& spec,
                                                    const core::FileLoc& where) {
  try {
    switch (spec.model) {
      case p::MaterialModel::HazyGloss: {
        auto params = hazyGlossParams(spec.hazyGloss);
        materials::validateHazyGloss(params);
        return std::make_shared<materials::HazyGloss>(params);
      }
      case p::MaterialModel::HazeEdit: {
        auto params = hazyGlossParams(spec.hazeEdit.base);
        materials::validateHazeEdit(params, spec.hazeEdit.haloGain);
        return std::make_shared<materials::HazeEdit>(params, spec.hazeEdit.haloGain);
      }
      case p::MaterialModel::Lambertian: {
        const auto& a = spec.lambertian.albedo;
        return std::make_shared<materials::Lambertian>(core::Rgb{a[0], a[1], a[2]});
      }
      case p::MaterialModel::Scratched:
        // Without a shape, the scale of a 10 cm object: position-blind callers (layer names,
        // the far field) do not depend on it; makeScene passes the shape's own scale.
        return makeScratchedMaterial(spec.scratched, 5.0);
    }
  } catch (const core::Error& e) {
    if (where.file.empty()) throw;
    throw core::Error(e.code(), e.message(), where, e.hint());
  }
  throw core::Error("material.unsupported",
                    fmt::format("the '{}' material cannot be rendered by this version of apparatus",
                                p::toString(spec.model)),
                    where);
}

renderer::Scene makeScene(const p::StimulusParams& params) {
  renderer::Scene scene;
  const p::ShapeSpec& shape = params.shape;
  switch (shape.kind) {
    case p::ShapeKind::Blob: {
      renderer::BlobShape blob;
      blob.seed = shape.seed;
      blob.bumpiness = shape.bumpiness;
      blob.detail = shape.detail;
      scene.shape = blob;
      break;
    }
    case p::ShapeKind::Sphere: scene.shape = renderer::SphereShape{}; break;
    case p::ShapeKind::Plate: {
      // The protocol gives the bend in units of the plate size; the renderer works in object
      // units where the plate is 2 wide.
      renderer::PlateShape plate;
      plate.size = 2.0;
      plate.curvature = shape.curvature / plate.size;
      scene.shape = plate;
      break;
    }
    case p::ShapeKind::Mesh: scene.shape = renderer::MeshShape{shape.file.resolved, true}; break;
  }
  // Protocol rotations are Euler angles about X, Y and Z; the renderer's pose names them
  // pitch, yaw and roll.
  scene.pose.pitchDeg = shape.rotateDeg[0];
  scene.pose.yawDeg = shape.rotateDeg[1];
  scene.pose.rollDeg = shape.rotateDeg[2];

  scene.material = params.material.model == p::MaterialModel::Scratched
                       ? makeScratchedMaterial(params.material.scratched, surfaceCmPerUnit(shape))
                       : makeMaterial(params.material);

  const p::LightingSpec& light = params.lighting;
  if (light.kind == p::LightingKind::Envmap) {
    renderer::EnvironmentMapLight env;
    env.path = light.envmap.resolved;
    env.rotationDeg = light.rotateDeg;
    env.intensity = light.intensity;
    scene.lighting = env;
  } else {
    renderer::ProceduralLight env;
    env.preset = light.preset == p::ProceduralPreset::Studio ? renderer::EnvironmentPreset::Studio
                 : light.preset == p::ProceduralPreset::Sky  ? renderer::EnvironmentPreset::Sky
                                                             : renderer::EnvironmentPreset::Uniform;
    env.rotationDeg = light.rotateDeg;
    env.intensity = light.intensity;
    scene.lighting = env;
  }

  // The object's bounding sphere has radius 1; `fill` is the fraction of the frame's smaller
  // side it spans, so the view's half-height at the object is 1 / fill.
  const p::CameraSpec& cam = params.camera;
  scene.camera.projection = cam.kind == p::CameraKind::Orthographic
                                ? renderer::Projection::Orthographic
                                : renderer::Projection::Perspective;
  scene.camera.fovDeg = cam.fovDeg;
  scene.camera.framing = 1.0 / cam.fill;
  scene.camera.elevationDeg = cam.elevationDeg;
  scene.camera.azimuthDeg = cam.azimuthDeg;

  scene.animation = makeAnimation(params.animation);
  return scene;
}

renderer::Animation makeAnimation(const p::AnimationSpec& anim) {
  switch (anim.kind) {
    case p::AnimationKind::None: return renderer::StillAnimation{};
    case p::AnimationKind::Rock: return renderer::RockAnimation{anim.amplitudeDeg, anim.frames};
    case p::AnimationKind::Turntable: return renderer::TurntableAnimation{anim.frames};
  }
  return renderer::StillAnimation{};
}

renderer::DisplayTransform makeDisplayTransform(const p::ToneMapSpec& tonemap, double exposure) {
  renderer::DisplayTransform t;
  t.exposure = exposure;
  t.curve = renderer::TransferCurve::Srgb;
  t.tone = tonemap.kind == p::ToneMapKind::Linear     ? renderer::ToneOperator::Clip
           : tonemap.kind == p::ToneMapKind::Reinhard ? renderer::ToneOperator::Reinhard
                                                      : renderer::ToneOperator::Filmic;
  return t;
}

renderer::RenderSettings makeRenderSettings(const p::RenderSpec& render,
                                            const renderer::DisplayTransform& display,
                                            std::uint64_t seed, bool preview) {
  renderer::RenderSettings s;
  s.width = render.width;
  s.height = render.height;
  s.noiseTarget = render.noise;
  s.minSpp = render.minSpp;
  s.maxSpp = render.maxSpp;
  s.maxDepth = render.maxDepth;
  s.filter = render.filter == p::PixelFilter::Box ? renderer::PixelFilter::Box
                                                  : renderer::PixelFilter::Tent;
  s.probeTable = render.probeTable == p::ProbeTableUse::On    ? renderer::ProbeTable::On
                 : render.probeTable == p::ProbeTableUse::Off ? renderer::ProbeTable::Off
                                                              : renderer::ProbeTable::Auto;
  s.display = display;
  s.shownOver = render.shownOver;
  s.seed = seed;
  if (preview) {
    s.width = std::max(32, render.width / 4);
    s.height = std::max(32, render.height / 4);
    s.maxSpp = std::min(s.maxSpp, 64);
    s.minSpp = std::min(s.minSpp, 8);
    s.noiseTarget = std::max(s.noiseTarget, 2.0);
  }
  return s;
}

std::vector<int> framesToRender(const p::AnimationSpec& animation, bool preview) {
  int frames = animation.kind == p::AnimationKind::None ? 1 : animation.frames;
  std::vector<int> out;
  if (!preview || frames <= kPreviewFrames) {
    for (int f = 0; f < frames; ++f) out.push_back(f);
    return out;
  }
  for (int i = 0; i < kPreviewFrames; ++i) out.push_back(i * frames / kPreviewFrames);
  return out;
}

int posesToRender(const p::AnimationSpec& animation, bool preview) {
  const renderer::Animation a = makeAnimation(animation);
  std::set<int> poses;
  for (int f : framesToRender(animation, preview)) poses.insert(renderer::poseFrame(a, f));
  return int(poses.size());
}

}  // namespace apparatus::stimuli
