// Plain descriptions of what to render: one object of one material under distant lighting,
// seen by one camera, possibly animated. The stimuli module maps a protocol's StimulusSpec
// onto these structs; the renderer takes nothing else.
//
// Units and frames: object units are normalised so the object's farthest point is at distance
// 1 from the origin (blob, sphere, meshes with `normalize`); the world is right-handed with +y
// up; with azimuth and elevation 0 the camera sits on +z and looks toward -z. Angles are in
// degrees.
#pragma once

#include "core/image.hpp"
#include "materials/bsdf.hpp"
#include "renderer/blob.hpp"
#include "renderer/procedural_environment.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <variant>

namespace apparatus::renderer {

// ---- shape -------------------------------------------------------------------------------
// The random blob (renderer/blob.hpp): seed, bumpiness, detail, subdivisions.
using BlobShape = BlobParams;
// An exact sphere of radius 1 at the origin (ray-traced as a sphere, not a mesh).
struct SphereShape {};
// A slightly curved square plate facing +z (renderer/primitives.hpp), not normalised.
struct PlateShape {
  double curvature = 0.2;  // 1/object units
  double size = 2.0;       // side length, object units
  int resolution = 128;    // quads per side
};
// A mesh from an OBJ or PLY file.
struct MeshShape {
  std::filesystem::path path;
  bool normalize = true;  // centre it and scale its farthest vertex to distance 1
};
using Shape = std::variant<BlobShape, SphereShape, PlateShape, MeshShape>;

// Static orientation of the object before animation: R = Ry(yaw) Rx(pitch) Rz(roll).
struct ObjectPose {
  double yawDeg = 0, pitchDeg = 0, rollDeg = 0;
};

// ---- lighting ------------------------------------------------------------------------------
// An equirectangular probe, from a file or an image already loaded (the image wins when set).
struct EnvironmentMapLight {
  std::filesystem::path path;
  std::shared_ptr<const core::Image> image;
  double rotationDeg = 0;  // right-handed turn of the probe about +y (world = Ry * map)
  double intensity = 1;    // multiplies the probe's radiance
};
struct ProceduralLight {
  EnvironmentPreset preset = EnvironmentPreset::Studio;
  double rotationDeg = 0;
  double intensity = 1;
};
using Lighting = std::variant<EnvironmentMapLight, ProceduralLight>;

// ---- camera --------------------------------------------------------------------------------
enum class Projection { Orthographic, Perspective };
struct Camera {
  Projection projection = Projection::Orthographic;
  double fovDeg = 30;       // perspective: vertical field of view
  double framing = 1.15;    // half-height of the view at the object (object units), or for
                            // perspective the radius that the view must contain
  double distance = 0;      // perspective: eye to origin; 0 fits `framing` into fovDeg
  double elevationDeg = 0;  // camera above the horizon, looking at the origin
  double azimuthDeg = 0;    // camera turned about +y (toward +x)
};

// ---- animation -----------------------------------------------------------------------------
struct StillAnimation {};
// Rotation about +y by amplitude * sin(2 pi frame / frames): back and forth, one cycle.
struct RockAnimation {
  double amplitudeDeg = 20;
  int frames = 48;
};
// Rotation about +y by 360 * frame / frames.
struct TurntableAnimation {
  int frames = 48;
};
using Animation = std::variant<StillAnimation, RockAnimation, TurntableAnimation>;

// Rotation angle about +y (degrees) of `frame` in `animation`.
double animationAngleDeg(const Animation& animation, int frame);
// Number of frames (1 for a still).
int animationFrameCount(const Animation& animation);
// The frame whose render `frame` repeats: the lowest frame of the animation that shows the object
// in the same pose. A rock's frames f and N/2 - f (mod N, N even) turn it by the same angle
// (sin is symmetric about a quarter turn), so of its 48 frames 25 are distinct; the renderer
// renders a frame as its pose frame (angle and noise seed), so frames of one pose are the same
// bytes and a set renders each pose once. Frames outside [0, N) and other animations map to
// themselves.
int poseFrame(const Animation& animation, int frame);

struct Scene {
  Shape shape = BlobShape{};
  ObjectPose pose;
  std::shared_ptr<const materials::Bsdf> material;  // required
  Lighting lighting = ProceduralLight{};
  Camera camera;
  Animation animation = StillAnimation{};
  int frame = 0;
};

}  // namespace apparatus::renderer
