// The protocol schema: what one protocol file says, as typed plain data.
//
// A protocol has four parts (docs/protocols.md documents every key, its type, default, range
// and an example):
//  - `stimuli`: a stimulus space (variables and their values) and the blocks that turn one point
//    of the space into a stimulus (material, shape, lighting, camera, animation, render, tone
//    mapping, image manipulations, or an external image source instead of a render). Numeric
//    parameters may be arithmetic expressions of the space's variables; they are evaluated per
//    point by `expand()` (stimulus_spec.hpp), which yields one `StimulusParams` per stimulus.
//  - `experiment`: the task (rating scales or a 2AFC question), how trials are formed,
//    repeated, blocked, ordered, practised, paused and timed, the keys and the texts.
//  - `display`: how big and how bright the stimulus appears to the participant.
//  - identity: format version, name, title and the seed every random choice derives from.
//
// Units are in the names: `_deg` degrees, `_cm` centimetres, `_um` micrometres, `_ms`
// milliseconds. Colours and levels are linear [0, 1] unless said otherwise.
//
// All structs are plain data with defaults equal to the documented defaults; only the block
// matching a `kind`/`model` discriminator is meaningful. Fields are added, never repurposed.
#pragma once

#include "core/error.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace apparatus::protocols {

// ---------------------------------------------------------------------------------------------
// File references

// A file named in a protocol. `written` is the path as the protocol spells it (with any
// ${variable} filled in, '/'-separated); it is what canonical JSON, ids and hashes use, so they
// do not depend on where the project lives. `resolved` is the absolute path checked to exist.
// Paths starting with `assets/` name the project's shipped assets; other relative paths are
// relative to the protocol's folder.
struct FileRef {
  std::string written;
  std::filesystem::path resolved;
  core::FileLoc loc;  // where the protocol names it (for errors about the file's content)

  bool empty() const { return written.empty(); }
  bool operator==(const FileRef& o) const { return written == o.written && resolved == o.resolved; }
};

// ---------------------------------------------------------------------------------------------
// Materials (materials/ implements them; seed section 3.2)

// Conductor Fresnel with complex index eta + i k. Default: silver (seed 3.2.1).
struct FresnelSpec {
  double eta = 0.145;  // > 0
  double k = 3.19;     // >= 0
  bool operator==(const FresnelSpec&) const = default;
};

// Two isotropic Ward lobes times conductor Fresnel (seed eq. 3.8).
struct HazyGlossSpec {
  double alphaN = 0.0396;  // narrow lobe roughness, (0, 1]
  double alphaW = 0.2;     // wide lobe roughness, (0, 1], usually >= alphaN
  double kN = 0.475;       // narrow lobe reflectance, [0, 1]
  double kW = 0.475;       // wide lobe reflectance, [0, 1]; kN + kW <= 1
  FresnelSpec fresnel;
  bool operator==(const HazyGlossSpec&) const = default;
};

// Hazy gloss edited through its central/halo decomposition (seed Fig. 3.20): the rendered
// material is central + haloGain * halo.
struct HazeEditSpec {
  HazyGlossSpec base;
  double haloGain = 1.0;  // [0, 10]; 1 reproduces the base material
  bool operator==(const HazeEditSpec&) const = default;
};

struct LambertianSpec {
  std::array<double, 3> albedo{0.8, 0.8, 0.8};  // linear RGB, each in [0, 1]
  bool operator==(const LambertianSpec&) const = default;
};

// Cross-section of one scratch (seed Fig. 3.26).
enum class ScratchProfileShape { VGroove, Rounded, Gaussian, Measured };
struct ScratchProfileSpec {
  ScratchProfileShape shape = ScratchProfileShape::VGroove;
  double widthUm = 20;    // (0, 1000]
  double depthUm = 5;     // (0, 1000]; for a V-groove, openingDeg (when > 0) overrides it
  double openingDeg = 0;  // V-groove opening angle, 0 = from width and depth, else [10, 178]
  FileRef file;           // Measured: CSV polyline (x_um, z_um per line)
  bool operator==(const ScratchProfileSpec&) const = default;
};

// A layer of near-parallel scratches localised by stretched, rotated, binarised cellular
// noise (seed 3.2.2).
struct ScratchLayerSpec {
  double orientationDeg = 0;        // mean scratch direction in the surface's (u, v) frame
  double orientationSpreadDeg = 0;  // per-scratch jitter of the direction, [0, 90]
  double densityPerCm = 20;         // scratches per centimetre across the layer, (0, 10000]
  double lengthMm = 10;             // mean scratch length, (0, 1000]
  ScratchProfileSpec profile;
  std::uint64_t seed = 1;           // placement of this layer's scratches
  bool operator==(const ScratchLayerSpec&) const = default;
};

// The base material between scratches (seed eq. 3.13: rho_b).
enum class ScratchBaseKind { Ward, HazyGloss, Lambertian };
struct ScratchBaseSpec {
  ScratchBaseKind kind = ScratchBaseKind::Ward;
  double alpha = 0.02;  // Ward: roughness (0, 1]
  double k = 0.95;      // Ward: reflectance [0, 1]
  HazyGlossSpec hazyGloss;
  LambertianSpec lambertian;
  bool operator==(const ScratchBaseSpec&) const = default;
};

// Scratched material: base + scratch layers combined as in seed eq. 3.13.
struct ScratchedSpec {
  ScratchBaseSpec base;
  std::vector<ScratchLayerSpec> layers;  // at least one
  FresnelSpec fresnel;                   // of the scratched metal (eq. 3.12's rho_0)
  bool interreflections = true;          // false: NDF-only variant (no 2D inter-reflections)
  int tableResolution = 128;             // size of the (phi_o, phi_i) tables, [16, 1024]
  bool operator==(const ScratchedSpec&) const = default;
};

enum class MaterialModel { HazyGloss, HazeEdit, Lambertian, Scratched };
struct MaterialSpec {
  MaterialModel model = MaterialModel::HazyGloss;
  HazyGlossSpec hazyGloss;    // model == HazyGloss
  HazeEditSpec hazeEdit;      // model == HazeEdit
  LambertianSpec lambertian;  // model == Lambertian
  ScratchedSpec scratched;    // model == Scratched
  bool operator==(const MaterialSpec&) const = default;
};

// ---------------------------------------------------------------------------------------------
// Scene

enum class ShapeKind { Blob, Sphere, Plate, Mesh };
struct ShapeSpec {
  ShapeKind kind = ShapeKind::Blob;
  // Blob: subdivided sphere displaced by seeded smooth noise.
  std::uint64_t seed = 1;
  double bumpiness = 0.25; // [0, 0.6]: largest radius change relative to the mean radius
  int detail = 3;          // octaves of the shape noise, [1, 6]: 1 a smooth potato, 4+ small bumps
  // Plate: a slightly curved square plate.
  double curvature = 0.3;  // bend, 1 / radius in units of the plate size, [0, 2]
  // Mesh: OBJ or PLY file.
  FileRef file;
  // All shapes: the object is scaled so its bounding sphere has this diameter.
  double sizeCm = 10;                           // (0, 1000]
  std::array<double, 3> rotateDeg{0, 0, 0};     // Euler X, Y, Z applied in that order
  bool operator==(const ShapeSpec&) const = default;
};

enum class LightingKind { Envmap, Procedural };
enum class ProceduralPreset { Studio, Sky, Uniform };
struct LightingSpec {
  LightingKind kind = LightingKind::Envmap;
  FileRef envmap;                                 // Envmap: equirectangular EXR
  ProceduralPreset preset = ProceduralPreset::Studio;  // Procedural
  double rotateDeg = 0;                           // about the vertical axis, any value
  double intensity = 1;                           // radiance scale, (0, 1000]
  bool operator==(const LightingSpec&) const = default;
};

enum class CameraKind { Orthographic, Perspective };
struct CameraSpec {
  CameraKind kind = CameraKind::Orthographic;
  double fovDeg = 30;        // Perspective: vertical field of view, (0, 170)
  double fill = 0.8;         // fraction of the frame's smaller side the object spans, (0, 1]
  double elevationDeg = 0;   // [-89, 89]
  double azimuthDeg = 0;     // any value
  bool operator==(const CameraSpec&) const = default;
};

enum class AnimationKind { None, Rock, Turntable };
struct AnimationSpec {
  AnimationKind kind = AnimationKind::None;
  int frames = 1;             // [1, 10000]; None forces 1
  double fps = 24;            // (0, 1000]
  double amplitudeDeg = 20;   // Rock: peak rotation about the vertical axis, (0, 180]
  bool operator==(const AnimationSpec&) const = default;
};

enum class PixelFilter { Box, Tent };
// Whether the renderer's first bounce uses the tabulated reflection of the probe
// (docs/renderer.md, light transport): auto (when a frame is large enough), on, off.
enum class ProbeTableUse { Auto, On, Off };
struct RenderSpec {
  int width = 512;            // [8, 8192]
  int height = 512;           // [8, 8192]
  double noise = 0.5;         // target standard error in 8-bit code values after tone
                              // mapping, (0, 64]
  int minSpp = 16;            // [1, maxSpp]
  int maxSpp = 1024;          // [1, 1048576]
  int maxDepth = 8;           // path length limit, [1, 64]
  PixelFilter filter = PixelFilter::Tent;
  ProbeTableUse probeTable = ProbeTableUse::Auto;
  // Not a key of its own: the display value of the background the frames are shown over
  // (the protocol's display.background, copied here by expand()), over which the noise
  // target is measured. [0, 1]
  double shownOver = 0.5;
  bool operator==(const RenderSpec&) const = default;
};

enum class ToneMapKind { Linear, Reinhard, Filmic };
enum class ExposureMode { Fixed, SetPercentile };
struct ToneMapSpec {
  ToneMapKind kind = ToneMapKind::Linear;
  ExposureMode exposureMode = ExposureMode::SetPercentile;
  double exposure = 1;        // Fixed: linear multiplier, (0, 1e6]
  double percentile = 99.5;   // SetPercentile: luminance percentile over the whole set, [50, 100]
  double percentileTo = 0.9;  // ... mapped to this display value, (0, 1]
  double whitePoint = 4;      // Reinhard: input value mapped to white, (0, 1e6]
  int pngBits = 8;            // 8 or 16
  bool operator==(const ToneMapSpec&) const = default;
};

// ---------------------------------------------------------------------------------------------
// Image manipulations, applied in order after rendering (or to the source image)

enum class ManipulationKind { FlowWarp, HaloGain, SurfaceFlow };
enum class WarpMask { None, Alpha, File };
enum class WarpEstimator { StructureTensor, Mls };
enum class SurfaceFlowOperator { FirstOrder, SecondOrder };
enum class SurfaceFlowPattern { Noise, File };

// Flow-guided warping (seed 2.1.2, Algorithm 1).
struct FlowWarpSpec {
  double alpha = 0;            // signed displacement in units of the scale s, [-2, 2];
                               // < 0 sharper, > 0 rounder, 0 the identity
  double gamma = 0.5;  // scale-selection bias, [0, 1.5]: larger values alter larger features
  WarpMask mask = WarpMask::Alpha;  // Alpha: the render's alpha or the source's mask
  FileRef maskFile;            // mask == File
  WarpEstimator estimator = WarpEstimator::StructureTensor;
  bool operator==(const FlowWarpSpec&) const = default;
};

// Recombination of the central and halo layers (seed Fig. 3.20): central + gain * halo.
struct HaloGainSpec {
  double gain = 1;  // [0, 10]
  bool operator==(const HaloGainSpec&) const = default;
};

// Surface-flow deformation of a pattern from the depth or normal buffer (seed eq. 2.10-2.11).
struct SurfaceFlowSpec {
  SurfaceFlowOperator op = SurfaceFlowOperator::SecondOrder;
  double gamma = 5;     // first order: magnitude, [0, 50]
  double alpha = 1;     // second order: signed magnitude, [-10, 10]
  double beta = 0;      // second order: rate toward silhouettes, [0, 50]
  SurfaceFlowPattern pattern = SurfaceFlowPattern::Noise;
  FileRef patternFile;  // pattern == File
  double patternScale = 0.1;  // Noise: feature size as a fraction of the image width, (0, 1]
  std::vector<std::array<double, 2>> anchors{{0.5, 0.5}};  // image coordinates in [0, 1]^2
  double mix = 1;       // blend of the deformed pattern over the image, [0, 1]
  bool operator==(const SurfaceFlowSpec&) const = default;
};

struct ManipulationSpec {
  ManipulationKind kind = ManipulationKind::FlowWarp;
  FlowWarpSpec flowWarp;
  HaloGainSpec haloGain;
  SurfaceFlowSpec surfaceFlow;
  core::FileLoc loc;  // where the manipulation starts in the protocol (not compared)
  bool operator==(const ManipulationSpec& o) const {
    return kind == o.kind && flowWarp == o.flowWarp && haloGain == o.haloGain &&
           surfaceFlow == o.surfaceFlow;
  }
};

// External images instead of a render.
struct SourceSpec {
  FileRef image;  // PNG or EXR
  FileRef mask;   // optional grey-scale object mask, same size
  bool operator==(const SourceSpec&) const = default;
};

// Everything that makes one stimulus: all values resolved (no expressions left).
// When `source` is set, material/shape/lighting/camera/animation are unused.
struct StimulusParams {
  MaterialSpec material;
  ShapeSpec shape;
  LightingSpec lighting;
  CameraSpec camera;
  AnimationSpec animation;
  RenderSpec render;
  ToneMapSpec tonemap;
  std::vector<ManipulationSpec> manipulations;
  std::optional<SourceSpec> source;
  bool operator==(const StimulusParams&) const = default;
};

// ---------------------------------------------------------------------------------------------
// Stimulus space

// One variable of the space. Numeric variables have `numbers`; text variables (file names,
// profile shapes) have `labels`, and their coordinate in a StimulusSpec is the level index.
struct SpaceVariable {
  std::string name;
  bool isText = false;
  std::vector<double> numbers;
  std::vector<std::string> labels;
  core::FileLoc loc;
  std::size_t size() const { return isText ? labels.size() : numbers.size(); }
};

// A factor is crossed with the others; its levels advance its variables together. A plain
// variable is a factor of one; `zip` groups and `points` lists make factors of several.
struct SpaceFactor {
  std::vector<std::string> variables;  // names, in file order
  std::size_t levels = 0;
  // levelIndex[level][i]: index into variables[i]'s values. Empty when level L of the factor
  // is value L of every one of its variables (a plain variable or a zip group).
  std::vector<std::vector<std::size_t>> levelIndex;
};

// The space is the full factorial of its factors, the first factor varying slowest.
struct SpaceSpec {
  std::vector<SpaceVariable> variables;  // file order
  std::vector<SpaceFactor> factors;      // file order of their first variable
  std::uint64_t size() const;            // 1 for an empty space
  const SpaceVariable* find(const std::string& name) const;
};

// A named value computed from the space for each point (`stimuli.define`).
struct Definition {
  std::string name;
  std::string expression;  // canonical text
  core::FileLoc loc;
};

// An expression-valued parameter, for display and docs; expand() evaluates it.
struct ParameterBinding {
  std::string path;        // e.g. "material.k_n", "manipulations[0].alpha", "source.image"
  std::string expression;  // canonical text (numbers) or template text (file names)
  core::FileLoc loc;
};

namespace detail {
struct StimulusTemplate;  // the compiled bindings (opaque; built by load, used by expand)
}

struct StimuliSpec {
  SpaceSpec space;
  std::vector<Definition> definitions;
  StimulusParams base;                     // every constant value (and defaults)
  std::vector<ParameterBinding> bindings;  // the values that depend on the space
  std::shared_ptr<const detail::StimulusTemplate> compiled;
  core::FileLoc loc;
};

// ---------------------------------------------------------------------------------------------
// Experiment (experiments/ plans and runs it)

enum class TaskKind { Rating, TwoAfc };

// A continuous rating scale with labelled ends; the response is stored in [0, 1]
// (0 at `left`, 1 at `right`).
struct ScaleSpec {
  std::string name;      // identifier, unique within the protocol
  std::string left;      // label at 0
  std::string right;     // label at 1
  std::string question;  // optional prompt shown above the slider
  core::FileLoc loc;
  bool operator==(const ScaleSpec& o) const {
    return name == o.name && left == o.left && right == o.right && question == o.question;
  }
};

// How 2AFC pairs are formed from the stimulus set.
enum class PairingKind {
  Reference,  // each stimulus against its reference: the stimulus with the same coordinates
              // except those listed in `reference` (e.g. original vs each warped version)
  AllPairs,   // every unordered pair of distinct stimuli
};
enum class SideBalance {
  Counterbalanced,  // each pair appears equally often with each member on the left (first)
  Random,           // side drawn at random per trial
};
struct PairingSpec {
  PairingKind kind = PairingKind::Reference;
  // Reference: variable -> coordinate of the reference level (the level index for text
  // variables, as in StimulusSpec::space).
  std::map<std::string, double> reference;
  SideBalance sides = SideBalance::Counterbalanced;
  bool operator==(const PairingSpec&) const = default;
};

// Which member of a 2AFC pair is the correct (or expected) choice, for feedback and analysis.
enum class CorrectChoice { None, Lower, Higher };
struct CorrectSpec {
  CorrectChoice choose = CorrectChoice::None;  // the member with the lower/higher value of...
  std::string variable;                        // ... this numeric space variable
  bool operator==(const CorrectSpec&) const = default;
};

enum class Presentation {
  SideBySide,  // both stimuli at once, left and right
  Sequential,  // first then second, separated by durations.isiMs
};

enum class OrderKind {
  Fixed,        // the expansion order, repetition after repetition
  Shuffle,      // seeded shuffle per participant
  LatinSquare,  // row (participant index mod n) of a balanced Latin square
};

enum class BlockKind {
  None,        // one block
  Repetition,  // one block per repetition
  Variable,    // one block per level of `variable`
  Count,       // `count` blocks of (nearly) equal size
};
struct BlockSpec {
  BlockKind kind = BlockKind::None;
  std::string variable;             // Variable
  int count = 1;                    // Count, [1, 1000]
  OrderKind order = OrderKind::Fixed;  // order of blocks across participants
  bool operator==(const BlockSpec&) const = default;
};

enum class PracticeSelection { Random, First };
struct PracticeSpec {
  int trials = 0;  // [0, 1000]; 0 = no practice. Practice trials are flagged, never analysed.
  PracticeSelection selection = PracticeSelection::Random;
  bool feedback = false;
  bool operator==(const PracticeSpec&) const = default;
};

struct BreakSpec {
  int every = 0;          // a break after every N trials, [0, 100000]; 0 = no breaks
  double minSeconds = 0;  // the break lasts at least this long, [0, 3600]
  bool operator==(const BreakSpec&) const = default;
};

// 0 means "not used" where noted.
struct DurationsSpec {
  double fixationMs = 500;        // fixation mark before each trial, [0, 60000]
  double presentationMs = 0;      // stimulus on screen; 0 = until the response, [0, 600000]
  double isiMs = 500;             // Sequential 2AFC: blank between the two, [0, 60000]
  double responseWindowMs = 0;    // 0 = no limit; else a late response is recorded as missed
  double itiMs = 500;             // blank after the response, [0, 60000]
  bool operator==(const DurationsSpec&) const = default;
};

// Key names: a-z, 0-9, left, right, up, down, space, enter, tab, backspace (escape is reserved:
// it pauses and asks whether to abort).
struct KeysSpec {
  std::string left = "f";       // 2AFC: choose the left (or first) stimulus
  std::string right = "j";      // 2AFC: choose the right (or second) stimulus
  std::string next = "space";   // confirm ratings, leave instructions and breaks
  bool operator==(const KeysSpec&) const = default;
};

struct TextsSpec {
  std::string instructions;  // shown before the first trial
  std::string practice;      // shown before the practice trials
  std::string breakText;     // shown during breaks (progress is added)
  std::string end;           // shown after the last trial
  bool operator==(const TextsSpec&) const = default;
};

struct ExperimentSpec {
  TaskKind task = TaskKind::Rating;
  std::vector<ScaleSpec> scales;  // Rating: at least one
  std::string question;           // TwoAfc: required
  PairingSpec pairs;              // TwoAfc
  CorrectSpec correct;            // TwoAfc, optional
  Presentation presentation = Presentation::SideBySide;  // TwoAfc
  bool feedback = false;          // TwoAfc: show whether the choice was correct (needs correct)
  int repetitions = 1;            // each trial is shown this many times, [1, 1000]
  OrderKind order = OrderKind::Shuffle;  // trial order within a block
  BlockSpec blocks;
  PracticeSpec practice;
  BreakSpec breaks;
  DurationsSpec durations;
  KeysSpec keys;
  TextsSpec texts;
  bool loopAnimation = true;      // animated stimuli loop until the response
  core::FileLoc loc;
  bool operator==(const ExperimentSpec& o) const {
    return task == o.task && scales == o.scales && question == o.question && pairs == o.pairs &&
           correct == o.correct && presentation == o.presentation && feedback == o.feedback &&
           repetitions == o.repetitions && order == o.order && blocks == o.blocks &&
           practice == o.practice && breaks == o.breaks && durations == o.durations &&
           keys == o.keys && texts == o.texts && loopAnimation == o.loopAnimation;
  }
};

// ---------------------------------------------------------------------------------------------
// Display

struct DisplaySpec {
  double viewingDistanceCm = 57;  // (0, 1000]; at 57 cm, 1 cm on screen is about 1 degree
  double stimulusDeg = 10;        // stimulus width in degrees of visual angle, (0, 120]
  double background = 0.5;        // display-referred grey level around the stimulus, [0, 1]
  FileRef profile;                // optional display-profile YAML (gamma/LUT, luminance, size)
  int monitor = 0;                // [0, 16]
  bool fullscreen = true;
  bool operator==(const DisplaySpec&) const = default;
};

// ---------------------------------------------------------------------------------------------
// The whole protocol

struct Protocol {
  static constexpr int kFormatVersion = 1;

  int formatVersion = kFormatVersion;  // `apparatus: 1`
  std::string name;                    // identifier-like: [a-z0-9][a-z0-9._-]*
  std::string title;                   // free text, optional
  std::string description;             // free text, optional
  std::uint64_t seed = 1;              // every stimulus and plan seed derives from it

  StimuliSpec stimuli;
  ExperimentSpec experiment;
  DisplaySpec display;

  std::filesystem::path file;    // the protocol file as given to load()
  std::filesystem::path folder;  // its folder (absolute); relative paths resolve here
  std::string text;              // the file's bytes, for the session log
  std::string hash;              // protocolHash(*this), computed by load()
};

struct LoadOptions {
  // Let file references point anywhere (default: inside the protocol's folder or assets/).
  bool allowOutsidePaths = false;
  // Check that referenced files exist (off only for tools that inspect a protocol elsewhere).
  bool checkFiles = true;
  // The project's assets folder; empty = core::assetsDir().
  std::filesystem::path assetsDir;
  // The name used for the file in messages; empty = the path as given.
  std::string displayName;
};

// Limits checked before any work proportional to them (docs/protocols.md, "Limits").
inline constexpr std::size_t kMaxFileBytes = std::size_t(1) << 20;  // 1 MiB
inline constexpr int kMaxNestingDepth = 64;
inline constexpr std::uint64_t kMaxStimuli = 1'000'000;

// Reads, validates and compiles a protocol. Every problem found is reported at once: throws
// ProtocolError (diagnostics.hpp) holding one Diagnostic per problem, each with file:line:col
// and a hint. Never crashes or hangs on hostile input.
Protocol load(const std::filesystem::path& path, const LoadOptions& options = {});
// The same from text already in memory; `name` is used in messages, `folder` for relative paths.
Protocol loadFromString(const std::string& text, const std::string& name,
                        const std::filesystem::path& folder, const LoadOptions& options = {});

// The canonical form of a protocol: every key with its value (defaults filled in), objects with
// sorted keys, numbers normalised, expressions re-printed in one spelling. Comments, key order,
// quoting, flow vs block style and number spelling do not change it.
nlohmann::json canonicalJson(const Protocol& protocol);
// SHA-256 (hex) of canonicalJson(protocol).dump().
std::string protocolHash(const Protocol& protocol);
// The canonical JSON of the experiment and display blocks (parts of canonicalJson).
nlohmann::json toJson(const ExperimentSpec& experiment);
nlohmann::json toJson(const DisplaySpec& display);

// Names for enums, as written in protocol files ("hazy-gloss", "2afc", ...).
std::string toString(MaterialModel);
std::string toString(ShapeKind);
std::string toString(LightingKind);
std::string toString(ProceduralPreset);
std::string toString(CameraKind);
std::string toString(AnimationKind);
std::string toString(PixelFilter);
std::string toString(ProbeTableUse);
std::string toString(ToneMapKind);
std::string toString(ExposureMode);
std::string toString(ManipulationKind);
std::string toString(WarpMask);
std::string toString(WarpEstimator);
std::string toString(SurfaceFlowOperator);
std::string toString(SurfaceFlowPattern);
std::string toString(ScratchProfileShape);
std::string toString(ScratchBaseKind);
std::string toString(TaskKind);
std::string toString(PairingKind);
std::string toString(SideBalance);
std::string toString(CorrectChoice);
std::string toString(Presentation);
std::string toString(OrderKind);
std::string toString(BlockKind);
std::string toString(PracticeSelection);

}  // namespace apparatus::protocols
