// The stimulus blocks of a protocol: material, shape, lighting, camera, animation, render,
// tone mapping, manipulations and external sources (docs/protocols.md, "stimuli").
#include "protocols/loader.hpp"

#include <algorithm>
#include <cctype>

namespace apparatus::protocols {

namespace {

using Params = StimulusParams;

std::string lowerExtension(const std::string& written) {
  std::size_t dot = written.find_last_of('.');
  std::size_t slash = written.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = written.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// A check that a file reference (constant or per point) has one of the extensions.
template <typename T>
void requireExtension(Block<T>& block, const char* key, FileRef T::*member,
                      std::vector<std::string> extensions, std::string kind) {
  if (!block.has(key)) return;
  auto acc = block.access();
  std::string what = block.qualified(key);
  block.reader().addCheck(
      block.reader().at(*block.get(key)),
      [acc, member, extensions, kind, what](Params& p) -> std::optional<Problem> {
        const FileRef& ref = acc(p).*member;
        if (ref.empty()) return std::nullopt;
        std::string ext = lowerExtension(ref.written);
        if (std::find(extensions.begin(), extensions.end(), ext) != extensions.end())
          return std::nullopt;
        return Problem{"protocol.file-type",
                       fmt::format("{} = '{}' is not {}", what, printableText(ref.written), kind),
                       fmt::format("name a file ending in .{}", fmt::join(extensions, " or ."))};
      });
}

void readFresnel(Block<FresnelSpec> b) {
  b.number("eta", &FresnelSpec::eta, Range::leftOpen(0, 100));
  b.number("k", &FresnelSpec::k, Range::closed(0, 100));
  b.finish();
}

// The two lobes of seed eq. 3.8 (alpha, k of the narrow and the wide Ward lobe).
void readHazyGloss(Block<HazyGlossSpec> b, bool withFresnel) {
  b.number("alpha_n", &HazyGlossSpec::alphaN, Range::leftOpen(0, 1), Need::Required);
  b.number("alpha_w", &HazyGlossSpec::alphaW, Range::leftOpen(0, 1), Need::Required);
  b.number("k_n", &HazyGlossSpec::kN, Range::closed(0, 1), Need::Required);
  b.number("k_w", &HazyGlossSpec::kW, Range::closed(0, 1), Need::Required);
  if (withFresnel) readFresnel(b.child("fresnel", &HazyGlossSpec::fresnel));
  auto acc = b.access();
  std::string path = b.path();
  b.reader().addCheck(b.loc(), [acc, path](Params& p) -> std::optional<Problem> {
    const HazyGlossSpec& h = acc(p);
    if (h.kN + h.kW > 1 + 1e-12)
      return Problem{
          "protocol.range",
          fmt::format("{}: k_n + k_w = {} is more than 1", path, formatNumber(h.kN + h.kW)),
          "the two lobes together cannot reflect more light than arrives; lower k_n or "
          "k_w (the seed's silver uses k_n + k_w = 0.95)"};
    if (h.alphaN > h.alphaW)
      return Problem{"protocol.range",
                     fmt::format("{}: the narrow lobe is wider than the wide one (alpha_n = {} > "
                                 "alpha_w = {})",
                                 path, formatNumber(h.alphaN), formatNumber(h.alphaW)),
                     "alpha_n is the sharp lobe and must not exceed alpha_w; swap the values"};
    return std::nullopt;
  });
}

void readLambertian(Block<LambertianSpec> b) {
  b.triple("albedo", &LambertianSpec::albedo, Range::closed(0, 1), true);
}

void readScratchLayer(Block<ScratchLayerSpec> b) {
  if (!b.given()) return;
  b.number("orientation_deg", &ScratchLayerSpec::orientationDeg, Range::closed(-360, 360));
  b.number("orientation_spread_deg", &ScratchLayerSpec::orientationSpreadDeg, Range::closed(0, 90));
  b.number("density_per_cm", &ScratchLayerSpec::densityPerCm, Range::leftOpen(0, 10000));
  b.number("length_mm", &ScratchLayerSpec::lengthMm, Range::leftOpen(0, 1000));
  b.seed("seed", &ScratchLayerSpec::seed);
  Block<ScratchProfileSpec> pb = b.child("profile", &ScratchLayerSpec::profile);
  const YamlNode* shapeNode = pb.has("shape") ? pb.get("shape") : nullptr;
  bool templated =
      shapeNode && shapeNode->isScalar() && shapeNode->value.find("${") != std::string::npos;
  pb.choice("shape", &ScratchProfileSpec::shape, Need::Optional, true);
  pb.number("width_um", &ScratchProfileSpec::widthUm, Range::leftOpen(0, 1000));
  ScratchProfileShape shape = pb.target().shape;
  if (templated || shape != ScratchProfileShape::Measured) {
    pb.number("depth_um", &ScratchProfileSpec::depthUm, Range::leftOpen(0, 1000));
  }
  if (templated || shape == ScratchProfileShape::VGroove) {
    pb.number("opening_deg", &ScratchProfileSpec::openingDeg, Range::closed(0, 178));
  }
  if (templated || shape == ScratchProfileShape::Measured) {
    pb.file("file", &ScratchProfileSpec::file, Need::Optional, true);
    requireExtension(pb, "file", &ScratchProfileSpec::file, {"csv"}, "a CSV profile");
  }
  if (!templated) {
    if (shape == ScratchProfileShape::Measured) {
      pb.unused({"depth_um", "opening_deg"}, "on a measured profile (its file gives the shape)",
                "remove it; the CSV polyline sets width and depth");
      if (!pb.has("file")) pb.missing("file", "<CSV file of x_um, z_um lines>");
    } else {
      pb.unused({"file"}, fmt::format("on a {} profile", toString(shape)),
                "remove it, or use shape: measured");
      if (shape != ScratchProfileShape::VGroove)
        pb.unused({"opening_deg"}, fmt::format("on a {} profile", toString(shape)),
                  "remove it; only a v-groove has an opening angle");
    }
  }
  auto acc = pb.access();
  std::string path = pb.path();
  b.reader().addCheck(pb.loc(), [acc, path](Params& p) -> std::optional<Problem> {
    const ScratchProfileSpec& s = acc(p);
    if (s.shape == ScratchProfileShape::Measured && s.file.empty())
      return Problem{"protocol.missing-key",
                     fmt::format("{}: a measured profile needs a file", path),
                     "add `file: <CSV file of x_um, z_um lines>`"};
    if (s.shape == ScratchProfileShape::VGroove && s.openingDeg != 0 && s.openingDeg < 10)
      return Problem{"protocol.range",
                     fmt::format("{}.opening_deg = {} is out of range [10, 178]", path,
                                 formatNumber(s.openingDeg)),
                     "use 0 (the angle follows from width and depth) or an angle in [10, 178]"};
    return std::nullopt;
  });
  pb.finish();
  b.finish();
}

void readScratched(Block<ScratchedSpec> b) {
  Block<ScratchBaseSpec> base = b.child("base", &ScratchedSpec::base);
  auto kind = base.discriminator<ScratchBaseKind>("kind", Need::Optional, ScratchBaseKind::Ward);
  if (kind) {
    base.target().kind = *kind;
    switch (*kind) {
      case ScratchBaseKind::Ward:
        base.number("alpha", &ScratchBaseSpec::alpha, Range::leftOpen(0, 1));
        base.number("k", &ScratchBaseSpec::k, Range::closed(0, 1));
        base.unused({"alpha_n", "alpha_w", "k_n", "k_w", "albedo"}, "on a ward base",
                    "remove it, or choose the base kind that uses it");
        break;
      case ScratchBaseKind::HazyGloss:
        readHazyGloss(base.view(&ScratchBaseSpec::hazyGloss), false);
        base.unused({"alpha", "k", "albedo"}, "on a hazy-gloss base",
                    "remove it, or choose the base kind that uses it");
        break;
      case ScratchBaseKind::Lambertian:
        readLambertian(base.view(&ScratchBaseSpec::lambertian));
        base.unused({"alpha", "k", "alpha_n", "alpha_w", "k_n", "k_w"}, "on a lambertian base",
                    "remove it, or choose the base kind that uses it");
        break;
    }
  }
  base.finish();

  const YamlNode* layers = b.get("layers");
  Reader& r = b.reader();
  if (!layers) {
    b.missing("layers", "[{orientation_deg: 0, density_per_cm: 20, ...}]");
  } else if (!layers->isSequence() || layers->items.empty()) {
    r.typeError(*layers, b.qualified("layers"), "a list of one or more scratch layers");
  } else if (layers->items.size() > 16) {
    r.error("protocol.range",
            fmt::format("{} has {} layers; at most 16 are allowed", b.qualified("layers"),
                        layers->items.size()),
            r.at(*layers), "combine similar layers");
  } else {
    ScratchedSpec& s = b.target();
    s.layers.assign(layers->items.size(), ScratchLayerSpec{});
    for (std::size_t i = 0; i < layers->items.size(); ++i) {
      Block<ScratchLayerSpec>::Access acc;
      if (b.access()) {
        auto outer = b.access();
        acc = [outer, i](Params& p) -> ScratchLayerSpec& { return outer(p).layers[i]; };
      }
      readScratchLayer(Block<ScratchLayerSpec>(r, &layers->items[i],
                                               fmt::format("{}[{}]", b.qualified("layers"), i),
                                               fmt::format("{}/layers/{}", b.pointer(), i),
                                               s.layers[i], acc, r.at(*layers)));
    }
  }
  readFresnel(b.child("fresnel", &ScratchedSpec::fresnel));
  b.boolean("interreflections", &ScratchedSpec::interreflections);
  b.integer("table_resolution", &ScratchedSpec::tableResolution, 16, 1024);
}

void readMaterial(Block<MaterialSpec> b) {
  auto model = b.discriminator<MaterialModel>("model", Need::Required, std::nullopt);
  if (!model) return;
  b.target().model = *model;
  switch (*model) {
    case MaterialModel::HazyGloss:
      readHazyGloss(b.view(&MaterialSpec::hazyGloss), true);
      b.unused({"halo_gain", "albedo", "base", "layers", "interreflections", "table_resolution"},
               "on a hazy-gloss material", "remove it, or choose the model that uses it");
      break;
    case MaterialModel::HazeEdit: {
      Block<HazeEditSpec> h = b.view(&MaterialSpec::hazeEdit);
      readHazyGloss(h.view(&HazeEditSpec::base), true);
      h.number("halo_gain", &HazeEditSpec::haloGain, Range::closed(0, 10), Need::Required);
      b.unused({"albedo", "base", "layers", "interreflections", "table_resolution"},
               "on a haze-edit material", "remove it, or choose the model that uses it");
      break;
    }
    case MaterialModel::Lambertian:
      readLambertian(b.view(&MaterialSpec::lambertian));
      b.unused({"alpha_n", "alpha_w", "k_n", "k_w", "fresnel", "halo_gain", "base", "layers",
                "interreflections", "table_resolution"},
               "on a lambertian material", "remove it, or choose the model that uses it");
      break;
    case MaterialModel::Scratched:
      readScratched(b.view(&MaterialSpec::scratched));
      b.unused({"alpha_n", "alpha_w", "k_n", "k_w", "halo_gain", "albedo"},
               "on a scratched material (put base-material settings under `base:`)",
               "move it under base:, or remove it");
      break;
  }
  b.finish();
}

void readShape(Block<ShapeSpec> b) {
  auto kind = b.discriminator<ShapeKind>("kind", Need::Required, std::nullopt);
  if (!kind) return;
  b.target().kind = *kind;
  b.number("size_cm", &ShapeSpec::sizeCm, Range::leftOpen(0, 1000));
  b.triple("rotate_deg", &ShapeSpec::rotateDeg, Range::closed(-3600, 3600), false);
  std::string on = fmt::format("on a {}", toString(*kind));
  std::string hint = "remove it, or choose the kind that uses it";
  switch (*kind) {
    case ShapeKind::Blob:
      b.seed("seed", &ShapeSpec::seed);
      b.number("bumpiness", &ShapeSpec::bumpiness, Range::closed(0, 0.6));
      b.integer("detail", &ShapeSpec::detail, 1, 6);
      b.unused({"curvature", "file"}, on, hint);
      break;
    case ShapeKind::Sphere:
      b.unused({"seed", "bumpiness", "detail", "curvature", "file"}, on, hint);
      break;
    case ShapeKind::Plate:
      b.number("curvature", &ShapeSpec::curvature, Range::closed(0, 2));
      b.unused({"seed", "bumpiness", "detail", "file"}, on, hint);
      break;
    case ShapeKind::Mesh:
      b.file("file", &ShapeSpec::file, Need::Required, true);
      requireExtension(b, "file", &ShapeSpec::file, {"obj", "ply"}, "an OBJ or PLY mesh");
      b.unused({"seed", "bumpiness", "detail", "curvature"}, on, hint);
      break;
  }
  b.finish();
}

void readLighting(Block<LightingSpec> b) {
  auto kind = b.discriminator<LightingKind>("kind", Need::Required, std::nullopt);
  if (!kind) return;
  b.target().kind = *kind;
  b.number("rotate_deg", &LightingSpec::rotateDeg, Range::closed(-3600, 3600));
  b.number("intensity", &LightingSpec::intensity, Range::leftOpen(0, 1000));
  if (*kind == LightingKind::Envmap) {
    b.file("envmap", &LightingSpec::envmap, Need::Required, true);
    requireExtension(b, "envmap", &LightingSpec::envmap, {"exr"}, "an OpenEXR light probe");
    b.unused({"preset"}, "with kind: envmap", "remove it, or use kind: procedural");
  } else {
    b.choice("preset", &LightingSpec::preset, Need::Required, true);
    b.unused({"envmap"}, "with kind: procedural", "remove it, or use kind: envmap");
  }
  b.finish();
}

void readCamera(Block<CameraSpec> b) {
  auto kind = b.discriminator<CameraKind>("kind", Need::Optional, CameraKind::Orthographic);
  if (!kind) return;
  b.target().kind = *kind;
  b.number("fill", &CameraSpec::fill, Range::leftOpen(0, 1));
  b.number("elevation_deg", &CameraSpec::elevationDeg, Range::closed(-89, 89));
  b.number("azimuth_deg", &CameraSpec::azimuthDeg, Range::closed(-3600, 3600));
  if (*kind == CameraKind::Perspective)
    b.number("fov_deg", &CameraSpec::fovDeg, Range::open(0, 170));
  else b.unused({"fov_deg"}, "on an orthographic camera", "remove it, or use kind: perspective");
  b.finish();
}

void readAnimation(Block<AnimationSpec> b) {
  auto kind = b.discriminator<AnimationKind>("kind", Need::Optional, AnimationKind::None);
  if (!kind) return;
  AnimationSpec& a = b.target();
  a.kind = *kind;
  if (*kind == AnimationKind::None) {
    a.frames = 1;
    b.unused({"frames", "fps", "amplitude_deg"}, "without animation (kind: none)",
             "remove it, or set kind: rock or turntable");
  } else {
    a.frames = 48;
    b.integer("frames", &AnimationSpec::frames, 1, 10000);
    b.number("fps", &AnimationSpec::fps, Range::leftOpen(0, 1000));
    if (*kind == AnimationKind::Rock)
      b.number("amplitude_deg", &AnimationSpec::amplitudeDeg, Range::leftOpen(0, 180));
    else
      b.unused({"amplitude_deg"}, "on a turntable (it turns a full circle)", "remove it");
  }
  b.finish();
}

void readRender(Block<RenderSpec> b) {
  Reader& r = b.reader();
  if (const YamlNode* size = b.get("size")) {
    std::vector<const YamlNode*> parts;
    if (size->isScalar()) parts = {size, size};
    else if (size->isSequence() && size->items.size() == 2)
      parts = {&size->items[0], &size->items[1]};
    else r.typeError(*size, b.qualified("size"), "a size in pixels, e.g. 512 or [640, 480]");
    int* out[2] = {&b.target().width, &b.target().height};
    for (std::size_t i = 0; i < parts.size(); ++i) {
      auto nv = r.number(*parts[i], b.qualified("size"), false);
      if (!nv) continue;
      if (nv->value != std::floor(nv->value) || !Range::closed(8, 8192).contains(nv->value)) {
        r.error("protocol.range",
                fmt::format("{} = {} is not a whole number of pixels in [8, 8192]",
                            b.qualified("size"), formatNumber(nv->value)),
                r.at(*parts[i]), "use e.g. 512 or [640, 480]");
        continue;
      }
      *out[i] = int(nv->value);
    }
  }
  b.number("noise", &RenderSpec::noise, Range::leftOpen(0, 64));
  b.integer("min_spp", &RenderSpec::minSpp, 1, 1 << 20);
  b.integer("max_spp", &RenderSpec::maxSpp, 1, 1 << 20);
  b.integer("max_depth", &RenderSpec::maxDepth, 1, 64);
  b.choice("filter", &RenderSpec::filter);
  b.choice("probe_table", &RenderSpec::probeTable);
  auto acc = b.access();
  std::string path = b.path();
  r.addCheck(b.loc(), [acc, path](Params& p) -> std::optional<Problem> {
    const RenderSpec& s = acc(p);
    if (s.minSpp > s.maxSpp)
      return Problem{
          "protocol.range",
          fmt::format("{}: min_spp = {} is more than max_spp = {}", path, s.minSpp, s.maxSpp),
          "raise max_spp or lower min_spp"};
    return std::nullopt;
  });
  b.finish();
}

void readToneMap(Block<ToneMapSpec> b) {
  Reader& r = b.reader();
  ToneMapSpec& t = b.target();
  b.choice("kind", &ToneMapSpec::kind);
  const YamlNode* exposure = b.get("exposure");
  if (exposure && exposure->isScalar() && !parseNumber(exposure->value) &&
      parseEnum<ExposureMode>(exposure->value)) {
    t.exposureMode = *parseEnum<ExposureMode>(exposure->value);
    if (t.exposureMode == ExposureMode::Fixed)
      r.error("protocol.type",
              fmt::format("{} = fixed needs the scale itself", b.qualified("exposure")),
              r.at(*exposure),
              "write the multiplier, e.g. `exposure: 1.5`, or `exposure: set-percentile`");
  } else if (exposure) {
    t.exposureMode = ExposureMode::Fixed;
    if (exposure->isScalar() && isIdentifier(exposure->value)) {
      r.error("protocol.unknown-value",
              fmt::format("{} = '{}' is neither a number nor set-percentile",
                          b.qualified("exposure"), printableText(exposure->value)),
              r.at(*exposure),
              closestMatch(exposure->value, {"set-percentile"}).empty()
                  ? "write a multiplier such as 1.5, or set-percentile"
                  : "did you mean 'set-percentile'?");
    } else {
      b.number("exposure", &ToneMapSpec::exposure, Range::leftOpen(0, 1e6));
    }
  }
  if (t.exposureMode == ExposureMode::SetPercentile) {
    b.number("percentile", &ToneMapSpec::percentile, Range::closed(50, 100));
    b.number("percentile_to", &ToneMapSpec::percentileTo, Range::leftOpen(0, 1));
  } else {
    b.unused({"percentile", "percentile_to"}, "with a fixed exposure",
             "remove it, or use exposure: set-percentile");
  }
  if (t.kind == ToneMapKind::Reinhard)
    b.number("white_point", &ToneMapSpec::whitePoint, Range::leftOpen(0, 1e6));
  else
    b.unused({"white_point"}, fmt::format("with kind: {}", toString(t.kind)),
             "remove it, or use kind: reinhard");
  if (const YamlNode* bits = b.get("png_bits")) {
    auto nv = r.number(*bits, b.qualified("png_bits"), false);
    if (nv && nv->value != 8 && nv->value != 16)
      r.error("protocol.range", fmt::format("{} = {} must be 8 or 16", b.qualified("png_bits"),
                                            formatNumber(nv->value)),
              r.at(*bits), "write 8 (display) or 16 (more levels for analysis)");
    else if (nv) t.pngBits = int(nv->value);
  }
  b.finish();
}

void readManipulation(Block<ManipulationSpec> b, bool fromSource, bool hasHaloLayers,
                      bool sourceHasMask) {
  if (!b.given()) return;
  Reader& r = b.reader();
  auto kind = b.discriminator<ManipulationKind>("kind", Need::Required, std::nullopt);
  if (!kind) return;
  ManipulationSpec& m = b.target();
  m.kind = *kind;
  m.loc = b.loc();
  std::string hint = "remove it, or choose the kind that uses it";
  switch (*kind) {
    case ManipulationKind::FlowWarp: {
      Block<FlowWarpSpec> f = b.view(&ManipulationSpec::flowWarp);
      f.number("alpha", &FlowWarpSpec::alpha, Range::closed(-2, 2), Need::Required);
      f.number("gamma", &FlowWarpSpec::gamma, Range::closed(0, 1.5));
      f.choice("mask", &FlowWarpSpec::mask);
      f.choice("estimator", &FlowWarpSpec::estimator);
      if (f.target().mask == WarpMask::File) {
        f.file("mask_file", &FlowWarpSpec::maskFile, Need::Required, true);
      } else {
        f.unused({"mask_file"}, fmt::format("with mask: {}", toString(f.target().mask)),
                 "remove it, or use mask: file");
      }
      if (fromSource && f.target().mask == WarpMask::Alpha && !sourceHasMask) {
        r.error("protocol.missing-key",
                fmt::format("{}: mask: alpha needs a mask image beside the source", b.path()),
                f.has("mask") ? f.keyLoc("mask") : b.loc(),
                "add `mask:` to stimuli.source, or set `mask: none` to warp the whole image");
      }
      b.unused({"gain", "operator", "beta", "pattern", "pattern_file", "pattern_scale", "anchors",
                "mix"},
               "on a flow-warp", hint);
      break;
    }
    case ManipulationKind::HaloGain: {
      Block<HaloGainSpec> h = b.view(&ManipulationSpec::haloGain);
      h.number("gain", &HaloGainSpec::gain, Range::closed(0, 10), Need::Required);
      if (!hasHaloLayers)
        r.error("protocol.manipulation",
                fmt::format("{}: halo-gain needs a rendered hazy-gloss or haze-edit material",
                            b.path()),
                b.loc(),
                "it rescales the render's halo layer; use it with material model: hazy-gloss");
      b.unused({"alpha", "gamma", "mask", "mask_file", "estimator", "operator", "beta", "pattern",
                "pattern_file", "pattern_scale", "anchors", "mix"},
               "on a halo-gain", hint);
      break;
    }
    case ManipulationKind::SurfaceFlow: {
      Block<SurfaceFlowSpec> s = b.view(&ManipulationSpec::surfaceFlow);
      auto op = s.discriminator<SurfaceFlowOperator>("operator", Need::Required, std::nullopt);
      if (op) s.target().op = *op;
      if (op == SurfaceFlowOperator::FirstOrder) {
        s.number("gamma", &SurfaceFlowSpec::gamma, Range::closed(0, 50));
        s.unused({"alpha", "beta"}, "on the first-order operator (it has only gamma)", "remove it");
      } else if (op) {
        s.number("alpha", &SurfaceFlowSpec::alpha, Range::closed(-10, 10));
        s.number("beta", &SurfaceFlowSpec::beta, Range::closed(0, 50));
        s.unused({"gamma"}, "on the second-order operator (it has alpha and beta)", "remove it");
      }
      s.choice("pattern", &SurfaceFlowSpec::pattern);
      if (s.target().pattern == SurfaceFlowPattern::File) {
        s.file("pattern_file", &SurfaceFlowSpec::patternFile, Need::Required, true);
        s.unused({"pattern_scale"}, "with a pattern file", "remove it");
      } else {
        s.number("pattern_scale", &SurfaceFlowSpec::patternScale, Range::leftOpen(0, 1));
        s.unused({"pattern_file"}, "with pattern: noise", "remove it, or use pattern: file");
      }
      s.number("mix", &SurfaceFlowSpec::mix, Range::closed(0, 1));
      if (const YamlNode* anchors = s.get("anchors")) {
        std::string what = s.qualified("anchors");
        if (!anchors->isSequence() || anchors->items.empty() || anchors->items.size() > 64) {
          r.typeError(*anchors, what, "a list of 1 to 64 points [x, y]");
        } else {
          std::vector<std::array<double, 2>> points;
          bool ok = true;
          for (const YamlNode& a : anchors->items) {
            if (!a.isSequence() || a.items.size() != 2) {
              r.typeError(a, what, "a point [x, y] in image coordinates (0 to 1)");
              ok = false;
              continue;
            }
            std::array<double, 2> pt{};
            for (int k = 0; k < 2; ++k) {
              auto nv = r.number(a.items[k], what, false);
              if (!nv) {
                ok = false;
              } else if (!Range::closed(0, 1).contains(nv->value)) {
                r.rangeError(a.items[k], what, nv->value, Range::closed(0, 1));
                ok = false;
              } else {
                pt[k] = nv->value;
              }
            }
            points.push_back(pt);
          }
          if (ok) s.target().anchors = points;
        }
      }
      if (fromSource)
        r.error("protocol.manipulation",
                fmt::format("{}: surface-flow needs the depth and normal buffers of a render",
                            b.path()),
                b.loc(),
                "use it on rendered stimuli (remove stimuli.source), or use flow-warp on images");
      b.unused({"gain", "mask", "mask_file", "estimator"}, "on a surface-flow", hint);
      break;
    }
  }
  b.finish();
}

}  // namespace

void readStimulusBlocks(Block<StimulusParams>& blocks) {
  Reader& r = blocks.reader();
  Params& base = blocks.target();
  const bool fromSource = blocks.has("source");
  const char* renderBlocks[] = {"material", "shape", "lighting", "camera", "animation", "render"};

  bool sourceHasMask = false;
  if (fromSource) {
    base.source.emplace();
    const YamlNode* node = blocks.get("source");
    Block<SourceSpec> s(
        r, node, "stimuli.source", "/source", *base.source,
        [](Params& p) -> SourceSpec& { return *p.source; }, blocks.keyLoc("source"));
    if (s.given()) s.file("image", &SourceSpec::image, Need::Required, true);
    requireExtension(s, "image", &SourceSpec::image, {"png", "exr"}, "a PNG or EXR image");
    s.file("mask", &SourceSpec::mask, Need::Optional, true);
    requireExtension(s, "mask", &SourceSpec::mask, {"png", "exr"}, "a PNG or EXR image");
    sourceHasMask = s.has("mask");
    s.finish();
    for (const char* key : renderBlocks) {
      blocks.unused({key}, "when the stimuli come from source images",
                    "remove it, or remove stimuli.source to render the stimuli");
    }
  } else {
    if (auto b = blocks.child("material", &Params::material, Need::Required); b.given())
      readMaterial(b);
    if (auto b = blocks.child("shape", &Params::shape, Need::Required); b.given()) readShape(b);
    if (auto b = blocks.child("lighting", &Params::lighting, Need::Required); b.given())
      readLighting(b);
    readCamera(blocks.child("camera", &Params::camera));
    readAnimation(blocks.child("animation", &Params::animation));
    readRender(blocks.child("render", &Params::render));
  }
  readToneMap(blocks.child("tonemap", &Params::tonemap));

  const YamlNode* manipulations = blocks.get("manipulations");
  if (manipulations && !manipulations->isNull()) {
    std::string what = "stimuli.manipulations";
    if (!manipulations->isSequence()) {
      r.typeError(*manipulations, what, "a list of manipulations ({kind: flow-warp, ...})");
    } else if (manipulations->items.size() > 16) {
      r.error("protocol.range", fmt::format("{} has {} entries; at most 16 are allowed", what,
                                            manipulations->items.size()),
              r.at(*manipulations), "combine or remove manipulations");
    } else {
      bool haloLayers = !fromSource && (base.material.model == MaterialModel::HazyGloss ||
                                        base.material.model == MaterialModel::HazeEdit);
      base.manipulations.assign(manipulations->items.size(), ManipulationSpec{});
      for (std::size_t i = 0; i < manipulations->items.size(); ++i) {
        readManipulation(Block<ManipulationSpec>(
                             r, &manipulations->items[i], fmt::format("{}[{}]", what, i),
                             fmt::format("/manipulations/{}", i), base.manipulations[i],
                             [i](Params& p) -> ManipulationSpec& { return p.manipulations[i]; },
                             r.at(*manipulations)),
                         fromSource, haloLayers, sourceHasMask);
      }
    }
  }
}

}  // namespace apparatus::protocols
