#include "materials/scratched.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace apparatus::materials {
namespace {

Vec3 toScratchFrame(const Vec3& w, const ScratchLobe& l) {
  return {w.x * l.dirX + w.y * l.dirY, -w.x * l.dirY + w.y * l.dirX, w.z};
}
Vec3 fromScratchFrame(const Vec3& w, const ScratchLobe& l) {
  return {w.x * l.dirX - w.y * l.dirY, w.x * l.dirY + w.y * l.dirX, w.z};
}

}  // namespace

// ---- one shading point ---------------------------------------------------------------------

ScratchedPointBsdf::ScratchedPointBsdf(const Bsdf* base, double baseWeight)
    : m_base(base), m_baseWeight(base ? baseWeight : 0) {
  APPARATUS_CHECK(baseWeight >= 0 && baseWeight <= 1 + 1e-12);
}

void ScratchedPointBsdf::addLobe(const ScratchLobe& lobe) {
  APPARATUS_CHECK(lobe.brdf);
  if (!(lobe.weight > 0)) return;
  APPARATUS_CHECK_LT(m_count, kMaxLobes);
  m_lobes[m_count++] = lobe;
  m_scratchWeight += lobe.weight;
}

double ScratchedPointBsdf::scratchValue(const Vec3& wo, const Vec3& wi) const {
  double f = 0;
  for (int i = 0; i < m_count; ++i) {
    const ScratchLobe& l = m_lobes[i];
    f += l.weight * l.brdf->eval(toScratchFrame(wo, l), toScratchFrame(wi, l));
  }
  return f;
}

Rgb ScratchedPointBsdf::eval(const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0 || wi.z <= 0) return {};
  Rgb f{};
  if (m_baseWeight > 0) f = m_base->eval(wo, wi) * m_baseWeight;
  const double s = scratchValue(wo, wi);
  return f + Rgb{s, s, s};
}

void ScratchedPointBsdf::valueAndPdf(const Vec3& wo, const Vec3& wi, Rgb& value,
                                     double& pdf) const {
  value = {};
  pdf = 0;
  if (wo.z <= 0 || wi.z <= 0) return;
  const double total = m_baseWeight + m_scratchWeight;
  if (!(total > 0)) return;
  if (m_baseWeight > 0) {
    value = m_base->eval(wo, wi) * m_baseWeight;
    pdf = m_baseWeight * m_base->pdf(wo, wi);
  }
  double s = 0;
  for (int i = 0; i < m_count; ++i) {
    const ScratchLobe& l = m_lobes[i];
    const Vec3 o = toScratchFrame(wo, l), in = toScratchFrame(wi, l);
    s += l.weight * l.brdf->eval(o, in);
    pdf += l.weight * l.brdf->pdf(o, in);
  }
  value += Rgb{s, s, s};
  pdf /= total;
}

double ScratchedPointBsdf::pdf(const Vec3& wo, const Vec3& wi) const {
  Rgb f;
  double p;
  valueAndPdf(wo, wi, f, p);
  return p;
}

Rgb ScratchedPointBsdf::evalWithPdf(const Vec3& wo, const Vec3& wi, double& pdfOut) const {
  Rgb f;
  valueAndPdf(wo, wi, f, pdfOut);
  return f;
}

std::optional<BsdfSample> ScratchedPointBsdf::sample(const Vec3& wo, double u1, double u2,
                                                     double uLobe) const {
  if (wo.z <= 0) return std::nullopt;
  const double total = m_baseWeight + m_scratchWeight;
  if (!(total > 0)) return std::nullopt;
  double pick = uLobe * total;
  Vec3 wi;
  if (pick < m_baseWeight) {
    auto s = m_base->sample(wo, u1, u2, std::min(pick / m_baseWeight, 1 - 1e-12));
    if (!s) return std::nullopt;
    wi = s->wi;
  } else {
    pick -= m_baseWeight;
    int chosen = m_count - 1;
    for (int i = 0; i < m_count; ++i) {
      if (pick < m_lobes[i].weight) {
        chosen = i;
        break;
      }
      pick -= m_lobes[i].weight;
    }
    if (chosen < 0) return std::nullopt;
    const ScratchLobe& l = m_lobes[chosen];
    auto s = l.brdf->sample(toScratchFrame(wo, l), u1, u2);
    if (!s) return std::nullopt;
    wi = fromScratchFrame(s->wi, l);
  }
  if (wi.z <= 0) return std::nullopt;
  BsdfSample out;
  out.wi = wi;
  valueAndPdf(wo, wi, out.value, out.pdf);
  if (!(out.pdf > 0)) return std::nullopt;
  return out;
}

std::vector<std::vector<std::string>> ScratchedPointBsdf::layerSets() const {
  return {{"base", "scratches"}};
}

void ScratchedPointBsdf::evalLayerSet(int set, const Vec3& wo, const Vec3& wi,
                                      std::span<Rgb> out) const {
  APPARATUS_CHECK_EQ(set, 0);
  APPARATUS_CHECK_GE(out.size(), std::size_t(2));
  out[0] = out[1] = Rgb{};
  if (wo.z <= 0 || wi.z <= 0) return;
  if (m_baseWeight > 0) out[0] = m_base->eval(wo, wi) * m_baseWeight;
  const double s = scratchValue(wo, wi);
  out[1] = {s, s, s};
}

// ---- the material --------------------------------------------------------------------------

ScratchedMaterial::ScratchedMaterial(ScratchedParams params)
    : m_params(std::move(params)), m_farField(nullptr, 0) {
  auto bad = [](const std::string& what) {
    throw core::Error("material.bad-parameter", "scratched material: " + what);
  };
  if (!m_params.base) bad("no base material");
  if (m_params.layers.empty()) bad("at least one scratch layer is needed");
  if (!(m_params.cmPerUnit > 0) || !std::isfinite(m_params.cmPerUnit))
    bad("the surface scale (cm per unit) must be > 0");
  const int layerCount = int(m_params.layers.size());
  const int perLayerCap = std::max(1, std::min(kMaxSubLayersPerLayer, kMaxSubLayers / layerCount));
  for (const ScratchedLayer& layer : m_params.layers) {
    if (!layer.brdf) bad("a layer has no scratch BRDF");
    if (!(layer.spreadRad >= 0 && layer.spreadRad <= core::kPi / 2 + 1e-12))
      bad("an orientation spread is outside [0, 90] degrees");
    const double spreadDeg = layer.spreadRad * 180 / core::kPi;
    int k = spreadDeg > 0 ? 1 + int(std::ceil(2 * spreadDeg / kSpreadStepDeg - 1e-9)) : 1;
    k = std::min(k, perLayerCap);
    if (int(m_subLayers.size()) + k > kMaxSubLayers) bad("too many scratch layers");
    for (int i = 0; i < k; ++i) {
      ScratchLayerGeometry g = layer.geometry;
      if (k > 1) {
        g.orientationRad += layer.spreadRad * (2 * (i + 0.5) / k - 1);
        g.densityPerCm /= k;
        g.seed = core::deriveSeed(layer.geometry.seed, fmt::format("scratch-sublayer/{}", i));
      }
      m_subLayers.push_back({ScratchLayer(g), layer.brdf.get()});
    }
  }
  double alphaSum = 0;
  for (const SubLayer& s : m_subLayers) alphaSum += s.layer.meanCoverage();
  m_farField = ScratchedPointBsdf(m_params.base.get(), 1 - std::min(1.0, alphaSum));
  for (const SubLayer& s : m_subLayers)
    m_farField.addLobe({s.brdf, s.layer.meanCoverage() / std::max(1.0, alphaSum),
                        s.layer.cosOrientation(), s.layer.sinOrientation()});
}

void ScratchedMaterial::coverages(const SurfacePoint& p, std::span<double> out) const {
  APPARATUS_CHECK_GE(out.size(), m_subLayers.size());
  const double cm = m_params.cmPerUnit;
  Footprint f{p.u * cm, p.v * cm, p.dudx * cm, p.dvdx * cm, p.dudy * cm, p.dvdy * cm};
  for (std::size_t i = 0; i < m_subLayers.size(); ++i)
    out[i] = p.farField ? m_subLayers[i].layer.meanCoverage() : m_subLayers[i].layer.coverage(f);
}

const Bsdf& ScratchedMaterial::at(const SurfacePoint& p, BsdfSlot& slot) const {
  double alpha[kMaxSubLayers];
  coverages(p, std::span<double>(alpha, m_subLayers.size()));
  double alphaSum = 0;
  for (std::size_t i = 0; i < m_subLayers.size(); ++i) alphaSum += alpha[i];
  auto& bsdf = slot.emplace<ScratchedPointBsdf>(m_params.base.get(), 1 - std::min(1.0, alphaSum));
  const double scale = 1 / std::max(1.0, alphaSum);
  for (std::size_t i = 0; i < m_subLayers.size(); ++i) {
    if (!(alpha[i] > 0)) continue;
    const ScratchLayer& layer = m_subLayers[i].layer;
    // The layer's direction in (u, v), mapped to the local frame through the Jacobian.
    const double c = layer.cosOrientation(), s = layer.sinOrientation();
    double dx = p.j00 * c + p.j01 * s, dy = p.j10 * c + p.j11 * s;
    const double len = std::sqrt(dx * dx + dy * dy);
    if (len > 0) {
      dx /= len;
      dy /= len;
    } else {
      dx = c;
      dy = s;
    }
    bsdf.addLobe({m_subLayers[i].brdf, alpha[i] * scale, dx, dy});
  }
  return bsdf;
}

}  // namespace apparatus::materials
