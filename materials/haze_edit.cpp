#include "materials/haze_edit.hpp"

#include "core/color.hpp"
#include "core/error.hpp"

#include <cmath>

namespace apparatus::materials {

void validateHazeEdit(const HazyGlossParams& params, double gain) {
  validateHazyGloss(params);
  if (!(gain >= 0) || !std::isfinite(gain)) {
    throw core::Error("material.bad-parameter",
                      fmt::format("haze-edit halo gain = {} is out of range", gain), {},
                      "the halo gain must be >= 0 (1 keeps the material as it is)");
  }
}

HazeEdit::HazeEdit(const HazyGlossParams& params, double haloGain)
    : WardMixtureBsdf(params.variant),
      m_params(params),
      m_halo(haloDecomposition(params.alphaN, params.alphaW, params.kN, params.kW)),
      m_gain(haloGain) {
  APPARATUS_CHECK_GE(haloGain, 0.0);
  m_hasDiffuse = maxComponent(params.diffuse) > 0;
  m_sampler.addLobe(params.alphaN, m_gain * params.kN);
  m_sampler.addLobe(params.alphaW, m_gain * params.kW);
  m_sampler.addLobe(m_halo.alphaC, std::max(0.0, 1 - m_gain) * m_halo.kC);
  m_sampler.setDiffuseWeight(
      m_hasDiffuse
          ? std::max(1e-3, core::luminance(params.diffuse.x, params.diffuse.y, params.diffuse.z))
          : 0.0);
  m_sampler.normalize();
}

HazeEdit::Parts HazeEdit::parts(const WardGeometry& g) const {
  const double narrow = wardIsotropicValue(g, m_params.kN, m_params.alphaN);
  const double wide = wardIsotropicValue(g, m_params.kW, m_params.alphaW);
  const double central = wardIsotropicValue(g, m_halo.kC, m_halo.alphaC);
  const Rgb fr = g.fresnel([this](double c) {
    return m_params.ior.isGrey()
               ? Rgb(1, 1, 1) * fresnelConductor(c, m_params.ior.eta.x, m_params.ior.k.x)
               : fresnelConductor(c, m_params.ior);
  });
  return {fr, central, std::max(0.0, narrow + wide - central)};
}

Rgb HazeEdit::valueFrom(const Parts& p) const {
  Rgb f = p.fresnel * (p.central + m_gain * p.halo);
  if (m_hasDiffuse) f += m_params.diffuse * core::kInvPi;
  return f;
}

Rgb HazeEdit::evalWith(const WardGeometry& g) const {
  return valueFrom(parts(g));
}

Rgb HazeEdit::evalWithLayers(const WardGeometry& g, std::span<const int> setSizes,
                             std::span<Rgb> out) const {
  const Parts p = parts(g);
  layerSetsFrom(p, setSizes, out);
  return valueFrom(p);
}

std::vector<std::vector<std::string>> HazeEdit::layerSets() const {
  if (m_hasDiffuse) return {{"central", "halo", "diffuse"}};
  return {{"central", "halo"}};
}

void HazeEdit::evalLayerSet(int set, const Vec3& wo, const Vec3& wi, std::span<Rgb> out) const {
  APPARATUS_CHECK_EQ(set, 0);
  APPARATUS_CHECK_EQ(out.size(), std::size_t(m_hasDiffuse ? 3 : 2));
  auto g = wardGeometry(wo, wi, m_params.variant);
  if (!g) {
    for (Rgb& o : out) o = {};
    return;
  }
  partsInto(parts(*g), out);
}

void HazeEdit::layerSetsWith(const WardGeometry& g, std::span<const int> setSizes,
                             std::span<Rgb> out) const {
  layerSetsFrom(parts(g), setSizes, out);
}

void HazeEdit::layerSetsFrom(const Parts& p, std::span<const int> setSizes,
                             std::span<Rgb> out) const {
  APPARATUS_CHECK_EQ(setSizes.size(), std::size_t(1));
  APPARATUS_CHECK_EQ(out.size(), std::size_t(m_hasDiffuse ? 3 : 2));
  partsInto(p, out);
}

void HazeEdit::partsInto(const Parts& p, std::span<Rgb> out) const {
  out[0] = p.fresnel * p.central;
  out[1] = p.fresnel * (m_gain * p.halo);
  if (m_hasDiffuse) out[2] = m_params.diffuse * core::kInvPi;
}

}  // namespace apparatus::materials
