// Canonical JSON of resolved stimulus blocks, and back. The keys are the protocol file's keys,
// so a manifest entry reads like the protocol that made it. Only the fields the chosen kind
// uses are written: a stimulus's identity never depends on settings it does not use.
#include "protocols/enum_names.hpp"
#include "protocols/stimulus_spec.hpp"

#include <fmt/format.h>

#include <cmath>

namespace apparatus::protocols {

using nlohmann::json;

double normaliseNumber(double value) {
  if (value == 0 || !std::isfinite(value)) return value == 0 ? 0.0 : value;
  std::string text = fmt::format("{:.15g}", value);
  return std::strtod(text.c_str(), nullptr);
}

namespace {

json num(double v) { return normaliseNumber(v); }
json triple(const std::array<double, 3>& a) {
  return json::array({num(a[0]), num(a[1]), num(a[2])});
}

json fresnelJson(const FresnelSpec& f) { return {{"eta", num(f.eta)}, {"k", num(f.k)}}; }

void hazyGlossFields(json& j, const HazyGlossSpec& h) {
  j["alpha_n"] = num(h.alphaN);
  j["alpha_w"] = num(h.alphaW);
  j["k_n"] = num(h.kN);
  j["k_w"] = num(h.kW);
}

json materialJson(const MaterialSpec& m) {
  json j = {{"model", toString(m.model)}};
  switch (m.model) {
    case MaterialModel::HazyGloss:
      hazyGlossFields(j, m.hazyGloss);
      j["fresnel"] = fresnelJson(m.hazyGloss.fresnel);
      break;
    case MaterialModel::HazeEdit:
      hazyGlossFields(j, m.hazeEdit.base);
      j["fresnel"] = fresnelJson(m.hazeEdit.base.fresnel);
      j["halo_gain"] = num(m.hazeEdit.haloGain);
      break;
    case MaterialModel::Lambertian: j["albedo"] = triple(m.lambertian.albedo); break;
    case MaterialModel::Scratched: {
      const ScratchedSpec& s = m.scratched;
      json base = {{"kind", toString(s.base.kind)}};
      switch (s.base.kind) {
        case ScratchBaseKind::Ward:
          base["alpha"] = num(s.base.alpha);
          base["k"] = num(s.base.k);
          break;
        case ScratchBaseKind::HazyGloss: hazyGlossFields(base, s.base.hazyGloss); break;
        case ScratchBaseKind::Lambertian: base["albedo"] = triple(s.base.lambertian.albedo); break;
      }
      json layers = json::array();
      for (const ScratchLayerSpec& l : s.layers) {
        json profile = {{"shape", toString(l.profile.shape)}, {"width_um", num(l.profile.widthUm)}};
        if (l.profile.shape == ScratchProfileShape::Measured) {
          profile["file"] = l.profile.file.written;
        } else {
          profile["depth_um"] = num(l.profile.depthUm);
          if (l.profile.shape == ScratchProfileShape::VGroove)
            profile["opening_deg"] = num(l.profile.openingDeg);
        }
        layers.push_back({{"orientation_deg", num(l.orientationDeg)},
                          {"orientation_spread_deg", num(l.orientationSpreadDeg)},
                          {"density_per_cm", num(l.densityPerCm)},
                          {"length_mm", num(l.lengthMm)},
                          {"seed", l.seed},
                          {"profile", profile}});
      }
      j["base"] = base;
      j["layers"] = layers;
      j["fresnel"] = fresnelJson(s.fresnel);
      j["interreflections"] = s.interreflections;
      j["table_resolution"] = s.tableResolution;
      break;
    }
  }
  return j;
}

json shapeJson(const ShapeSpec& s) {
  json j = {
      {"kind", toString(s.kind)}, {"size_cm", num(s.sizeCm)}, {"rotate_deg", triple(s.rotateDeg)}};
  switch (s.kind) {
    case ShapeKind::Blob:
      j["seed"] = s.seed;
      j["bumpiness"] = num(s.bumpiness);
      j["detail"] = s.detail;
      break;
    case ShapeKind::Sphere: break;
    case ShapeKind::Plate: j["curvature"] = num(s.curvature); break;
    case ShapeKind::Mesh: j["file"] = s.file.written; break;
  }
  return j;
}

json lightingJson(const LightingSpec& l) {
  json j = {{"kind", toString(l.kind)},
            {"rotate_deg", num(l.rotateDeg)},
            {"intensity", num(l.intensity)}};
  if (l.kind == LightingKind::Envmap) j["envmap"] = l.envmap.written;
  else j["preset"] = toString(l.preset);
  return j;
}

json cameraJson(const CameraSpec& c) {
  json j = {{"kind", toString(c.kind)},
            {"fill", num(c.fill)},
            {"elevation_deg", num(c.elevationDeg)},
            {"azimuth_deg", num(c.azimuthDeg)}};
  if (c.kind == CameraKind::Perspective) j["fov_deg"] = num(c.fovDeg);
  return j;
}

json animationJson(const AnimationSpec& a) {
  json j = {{"kind", toString(a.kind)}};
  if (a.kind != AnimationKind::None) {
    j["frames"] = a.frames;
    j["fps"] = num(a.fps);
  }
  if (a.kind == AnimationKind::Rock) j["amplitude_deg"] = num(a.amplitudeDeg);
  return j;
}

json renderJson(const RenderSpec& r) {
  json j = {{"size", json::array({r.width, r.height})}, {"noise", num(r.noise)},
            {"min_spp", r.minSpp},  {"max_spp", r.maxSpp},
            {"max_depth", r.maxDepth}, {"filter", toString(r.filter)}};
  // Written only when set, so that the canonical form (and with it every stimulus id and
  // render key) of a protocol that does not mention it stays what it was.
  if (r.probeTable != ProbeTableUse::Auto) j["probe_table"] = toString(r.probeTable);
  if (r.shownOver != RenderSpec{}.shownOver) j["shown_over"] = num(r.shownOver);
  return j;
}

json tonemapJson(const ToneMapSpec& t) {
  json j = {{"kind", toString(t.kind)}, {"png_bits", t.pngBits}};
  if (t.exposureMode == ExposureMode::Fixed) {
    j["exposure"] = num(t.exposure);
  } else {
    j["exposure"] = toString(t.exposureMode);
    j["percentile"] = num(t.percentile);
    j["percentile_to"] = num(t.percentileTo);
  }
  if (t.kind == ToneMapKind::Reinhard) j["white_point"] = num(t.whitePoint);
  return j;
}

json manipulationJson(const ManipulationSpec& m) {
  json j = {{"kind", toString(m.kind)}};
  switch (m.kind) {
    case ManipulationKind::FlowWarp: {
      const FlowWarpSpec& f = m.flowWarp;
      j["alpha"] = num(f.alpha);
      j["gamma"] = num(f.gamma);
      j["mask"] = toString(f.mask);
      if (f.mask == WarpMask::File) j["mask_file"] = f.maskFile.written;
      j["estimator"] = toString(f.estimator);
      break;
    }
    case ManipulationKind::HaloGain: j["gain"] = num(m.haloGain.gain); break;
    case ManipulationKind::SurfaceFlow: {
      const SurfaceFlowSpec& s = m.surfaceFlow;
      j["operator"] = toString(s.op);
      if (s.op == SurfaceFlowOperator::FirstOrder) {
        j["gamma"] = num(s.gamma);
      } else {
        j["alpha"] = num(s.alpha);
        j["beta"] = num(s.beta);
      }
      j["pattern"] = toString(s.pattern);
      if (s.pattern == SurfaceFlowPattern::File) j["pattern_file"] = s.patternFile.written;
      else j["pattern_scale"] = num(s.patternScale);
      json anchors = json::array();
      for (const auto& a : s.anchors) anchors.push_back(json::array({num(a[0]), num(a[1])}));
      j["anchors"] = anchors;
      j["mix"] = num(s.mix);
      break;
    }
  }
  return j;
}

// ----- reading back

[[noreturn]] void bad(const std::string& what, const std::string& message) {
  throw core::Error("protocol.params", fmt::format("{}: {}", what, message), {},
                    "the stimulus parameters were not written by this version of apparatus; "
                    "regenerate the stimulus set");
}

const json& at(const json& j, const char* key, const std::string& what) {
  if (!j.is_object() || !j.contains(key)) bad(what, fmt::format("missing '{}'", key));
  return j.at(key);
}
double getNum(const json& j, const char* key, const std::string& what) {
  const json& v = at(j, key, what);
  if (!v.is_number()) bad(what, fmt::format("'{}' is not a number", key));
  return v.get<double>();
}
int getInt(const json& j, const char* key, const std::string& what) {
  const json& v = at(j, key, what);
  if (!v.is_number_integer()) bad(what, fmt::format("'{}' is not an integer", key));
  return v.get<int>();
}
std::uint64_t getU64(const json& j, const char* key, const std::string& what) {
  const json& v = at(j, key, what);
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0))
    bad(what, fmt::format("'{}' is not a non-negative integer", key));
  return v.get<std::uint64_t>();
}
bool getBool(const json& j, const char* key, const std::string& what) {
  const json& v = at(j, key, what);
  if (!v.is_boolean()) bad(what, fmt::format("'{}' is not true or false", key));
  return v.get<bool>();
}
std::string getText(const json& j, const char* key, const std::string& what) {
  const json& v = at(j, key, what);
  if (!v.is_string()) bad(what, fmt::format("'{}' is not text", key));
  return v.get<std::string>();
}
template <typename E>
E getEnum(const json& j, const char* key, const std::string& what) {
  std::string text = getText(j, key, what);
  auto value = parseEnum<E>(text);
  if (!value) bad(what, fmt::format("'{}' has the unknown value '{}'", key, text));
  return *value;
}
std::array<double, 3> getTriple(const json& j, const char* key, const std::string& what) {
  const json& v = at(j, key, what);
  if (!v.is_array() || v.size() != 3)
    bad(what, fmt::format("'{}' is not a list of 3 numbers", key));
  std::array<double, 3> out{};
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number()) bad(what, fmt::format("'{}' is not a list of 3 numbers", key));
    out[i] = v[i].get<double>();
  }
  return out;
}
FileRef getFile(const json& j, const char* key, const std::string& what) {
  FileRef f;
  f.written = getText(j, key, what);
  return f;
}

FresnelSpec fresnelFrom(const json& j, const std::string& what) {
  return {getNum(j, "eta", what), getNum(j, "k", what)};
}
void hazyGlossFrom(const json& j, HazyGlossSpec& h, const std::string& what) {
  h.alphaN = getNum(j, "alpha_n", what);
  h.alphaW = getNum(j, "alpha_w", what);
  h.kN = getNum(j, "k_n", what);
  h.kW = getNum(j, "k_w", what);
}

MaterialSpec materialFrom(const json& j, const std::string& w) {
  MaterialSpec m;
  m.model = getEnum<MaterialModel>(j, "model", w);
  switch (m.model) {
    case MaterialModel::HazyGloss:
      hazyGlossFrom(j, m.hazyGloss, w);
      m.hazyGloss.fresnel = fresnelFrom(at(j, "fresnel", w), w);
      break;
    case MaterialModel::HazeEdit:
      hazyGlossFrom(j, m.hazeEdit.base, w);
      m.hazeEdit.base.fresnel = fresnelFrom(at(j, "fresnel", w), w);
      m.hazeEdit.haloGain = getNum(j, "halo_gain", w);
      break;
    case MaterialModel::Lambertian: m.lambertian.albedo = getTriple(j, "albedo", w); break;
    case MaterialModel::Scratched: {
      ScratchedSpec& s = m.scratched;
      const json& base = at(j, "base", w);
      s.base.kind = getEnum<ScratchBaseKind>(base, "kind", w);
      switch (s.base.kind) {
        case ScratchBaseKind::Ward:
          s.base.alpha = getNum(base, "alpha", w);
          s.base.k = getNum(base, "k", w);
          break;
        case ScratchBaseKind::HazyGloss: hazyGlossFrom(base, s.base.hazyGloss, w); break;
        case ScratchBaseKind::Lambertian:
          s.base.lambertian.albedo = getTriple(base, "albedo", w);
          break;
      }
      const json& layers = at(j, "layers", w);
      if (!layers.is_array()) bad(w, "'layers' is not a list");
      for (const json& lj : layers) {
        ScratchLayerSpec l;
        l.orientationDeg = getNum(lj, "orientation_deg", w);
        l.orientationSpreadDeg = getNum(lj, "orientation_spread_deg", w);
        l.densityPerCm = getNum(lj, "density_per_cm", w);
        l.lengthMm = getNum(lj, "length_mm", w);
        l.seed = getU64(lj, "seed", w);
        const json& p = at(lj, "profile", w);
        l.profile.shape = getEnum<ScratchProfileShape>(p, "shape", w);
        l.profile.widthUm = getNum(p, "width_um", w);
        if (l.profile.shape == ScratchProfileShape::Measured) {
          l.profile.file = getFile(p, "file", w);
        } else {
          l.profile.depthUm = getNum(p, "depth_um", w);
          if (l.profile.shape == ScratchProfileShape::VGroove)
            l.profile.openingDeg = getNum(p, "opening_deg", w);
        }
        s.layers.push_back(l);
      }
      s.fresnel = fresnelFrom(at(j, "fresnel", w), w);
      s.interreflections = getBool(j, "interreflections", w);
      s.tableResolution = getInt(j, "table_resolution", w);
      break;
    }
  }
  return m;
}

ShapeSpec shapeFrom(const json& j, const std::string& w) {
  ShapeSpec s;
  s.kind = getEnum<ShapeKind>(j, "kind", w);
  s.sizeCm = getNum(j, "size_cm", w);
  s.rotateDeg = getTriple(j, "rotate_deg", w);
  switch (s.kind) {
    case ShapeKind::Blob:
      s.seed = getU64(j, "seed", w);
      s.bumpiness = getNum(j, "bumpiness", w);
      s.detail = getInt(j, "detail", w);
      break;
    case ShapeKind::Sphere: break;
    case ShapeKind::Plate: s.curvature = getNum(j, "curvature", w); break;
    case ShapeKind::Mesh: s.file = getFile(j, "file", w); break;
  }
  return s;
}

ManipulationSpec manipulationFrom(const json& j, const std::string& w) {
  ManipulationSpec m;
  m.kind = getEnum<ManipulationKind>(j, "kind", w);
  switch (m.kind) {
    case ManipulationKind::FlowWarp:
      m.flowWarp.alpha = getNum(j, "alpha", w);
      m.flowWarp.gamma = getNum(j, "gamma", w);
      m.flowWarp.mask = getEnum<WarpMask>(j, "mask", w);
      if (m.flowWarp.mask == WarpMask::File) m.flowWarp.maskFile = getFile(j, "mask_file", w);
      m.flowWarp.estimator = getEnum<WarpEstimator>(j, "estimator", w);
      break;
    case ManipulationKind::HaloGain: m.haloGain.gain = getNum(j, "gain", w); break;
    case ManipulationKind::SurfaceFlow: {
      SurfaceFlowSpec& s = m.surfaceFlow;
      s.op = getEnum<SurfaceFlowOperator>(j, "operator", w);
      if (s.op == SurfaceFlowOperator::FirstOrder) {
        s.gamma = getNum(j, "gamma", w);
      } else {
        s.alpha = getNum(j, "alpha", w);
        s.beta = getNum(j, "beta", w);
      }
      s.pattern = getEnum<SurfaceFlowPattern>(j, "pattern", w);
      if (s.pattern == SurfaceFlowPattern::File) s.patternFile = getFile(j, "pattern_file", w);
      else s.patternScale = getNum(j, "pattern_scale", w);
      const json& anchors = at(j, "anchors", w);
      if (!anchors.is_array()) bad(w, "'anchors' is not a list");
      s.anchors.clear();
      for (const json& a : anchors) {
        if (!a.is_array() || a.size() != 2 || !a[0].is_number() || !a[1].is_number())
          bad(w, "an anchor is not a pair of numbers");
        s.anchors.push_back({a[0].get<double>(), a[1].get<double>()});
      }
      s.mix = getNum(j, "mix", w);
      break;
    }
  }
  return m;
}

}  // namespace

json toJson(const StimulusParams& p) {
  json j;
  json manipulations = json::array();
  for (const auto& m : p.manipulations) manipulations.push_back(manipulationJson(m));
  j["manipulations"] = manipulations;
  j["tonemap"] = tonemapJson(p.tonemap);
  if (p.source) {
    json source = {{"image", p.source->image.written}};
    if (!p.source->mask.empty()) source["mask"] = p.source->mask.written;
    j["source"] = source;
    return j;
  }
  j["material"] = materialJson(p.material);
  j["shape"] = shapeJson(p.shape);
  j["lighting"] = lightingJson(p.lighting);
  j["camera"] = cameraJson(p.camera);
  j["animation"] = animationJson(p.animation);
  j["render"] = renderJson(p.render);
  return j;
}

StimulusParams stimulusParamsFromJson(const json& j, const std::string& w) {
  if (!j.is_object()) bad(w, "the parameters are not a JSON object");
  StimulusParams p;
  const json& manipulations = at(j, "manipulations", w);
  if (!manipulations.is_array()) bad(w, "'manipulations' is not a list");
  for (const json& m : manipulations) p.manipulations.push_back(manipulationFrom(m, w));
  const json& t = at(j, "tonemap", w);
  p.tonemap.kind = getEnum<ToneMapKind>(t, "kind", w);
  p.tonemap.pngBits = getInt(t, "png_bits", w);
  const json& exposure = at(t, "exposure", w);
  if (exposure.is_number()) {
    p.tonemap.exposureMode = ExposureMode::Fixed;
    p.tonemap.exposure = exposure.get<double>();
  } else {
    p.tonemap.exposureMode = getEnum<ExposureMode>(t, "exposure", w);
    p.tonemap.percentile = getNum(t, "percentile", w);
    p.tonemap.percentileTo = getNum(t, "percentile_to", w);
  }
  if (p.tonemap.kind == ToneMapKind::Reinhard) p.tonemap.whitePoint = getNum(t, "white_point", w);
  if (j.contains("source")) {
    const json& s = j.at("source");
    SourceSpec source;
    source.image = getFile(s, "image", w);
    if (s.is_object() && s.contains("mask")) source.mask = getFile(s, "mask", w);
    p.source = source;
    return p;
  }
  p.material = materialFrom(at(j, "material", w), w);
  p.shape = shapeFrom(at(j, "shape", w), w);
  const json& l = at(j, "lighting", w);
  p.lighting.kind = getEnum<LightingKind>(l, "kind", w);
  p.lighting.rotateDeg = getNum(l, "rotate_deg", w);
  p.lighting.intensity = getNum(l, "intensity", w);
  if (p.lighting.kind == LightingKind::Envmap) p.lighting.envmap = getFile(l, "envmap", w);
  else p.lighting.preset = getEnum<ProceduralPreset>(l, "preset", w);
  const json& c = at(j, "camera", w);
  p.camera.kind = getEnum<CameraKind>(c, "kind", w);
  p.camera.fill = getNum(c, "fill", w);
  p.camera.elevationDeg = getNum(c, "elevation_deg", w);
  p.camera.azimuthDeg = getNum(c, "azimuth_deg", w);
  if (p.camera.kind == CameraKind::Perspective) p.camera.fovDeg = getNum(c, "fov_deg", w);
  const json& a = at(j, "animation", w);
  p.animation.kind = getEnum<AnimationKind>(a, "kind", w);
  if (p.animation.kind != AnimationKind::None) {
    p.animation.frames = getInt(a, "frames", w);
    p.animation.fps = getNum(a, "fps", w);
  } else {
    p.animation.frames = 1;
  }
  if (p.animation.kind == AnimationKind::Rock)
    p.animation.amplitudeDeg = getNum(a, "amplitude_deg", w);
  const json& r = at(j, "render", w);
  const json& size = at(r, "size", w);
  if (!size.is_array() || size.size() != 2 || !size[0].is_number_integer() ||
      !size[1].is_number_integer())
    bad(w, "'size' is not [width, height]");
  p.render.width = size[0].get<int>();
  p.render.height = size[1].get<int>();
  p.render.noise = getNum(r, "noise", w);
  p.render.minSpp = getInt(r, "min_spp", w);
  p.render.maxSpp = getInt(r, "max_spp", w);
  p.render.maxDepth = getInt(r, "max_depth", w);
  p.render.filter = getEnum<PixelFilter>(r, "filter", w);
  if (r.contains("probe_table")) p.render.probeTable = getEnum<ProbeTableUse>(r, "probe_table", w);
  if (r.contains("shown_over")) {
    p.render.shownOver = getNum(r, "shown_over", w);
    if (!(p.render.shownOver >= 0 && p.render.shownOver <= 1))
      bad(w, "'shown_over' is outside [0, 1]");
  }
  return p;
}

}  // namespace apparatus::protocols
