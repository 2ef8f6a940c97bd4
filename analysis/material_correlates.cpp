#include "analysis/material_correlates.hpp"

#include "materials/correlates.hpp"
#include "materials/haze_edit.hpp"
#include "materials/hazy_gloss.hpp"
#include "materials/slice_moments.hpp"

#include <cmath>
#include <optional>

namespace apparatus::analysis {

namespace {

std::optional<double> number(const StimulusInfo& s, const std::string& name) {
  auto it = s.numeric.find(name);
  if (it == s.numeric.end()) return std::nullopt;
  return it->second;
}

std::string text(const StimulusInfo& s, const std::string& name) {
  auto it = s.text.find(name);
  return it == s.text.end() ? std::string() : it->second;
}

}  // namespace

std::vector<CorrelateValue> materialCorrelates(const StimulusInfo& s,
                                               const MaterialCorrelateOptions& options) {
  std::string model = text(s, "material.model");
  if (model != "hazy-gloss" && model != "haze-edit") return {};
  auto an = number(s, "material.alpha_n"), aw = number(s, "material.alpha_w");
  auto kn = number(s, "material.k_n"), kw = number(s, "material.k_w");
  if (!an || !aw || !kn || !kw) return {};
  materials::HazyGlossParams p;
  p.alphaN = *an;
  p.alphaW = *aw;
  p.kN = *kn;
  p.kW = *kw;
  if (auto eta = number(s, "material.fresnel.eta"), k = number(s, "material.fresnel.k"); eta && k)
    p.ior = materials::ConductorIor::grey(*eta, *k);
  // A halo gain from the material itself or from a later image manipulation.
  std::optional<double> gain;
  if (model == "haze-edit") gain = number(s, "material.halo_gain");
  for (int i = 0; i < 16; ++i) {
    std::string prefix = "manipulations[" + std::to_string(i) + "]";
    std::string kind = text(s, prefix + ".kind");
    if (kind.empty()) break;
    if (kind == "halo-gain")
      if (auto g = number(s, prefix + ".gain")) gain = gain.value_or(1.0) * *g;
  }
  try {
    if (gain) materials::validateHazeEdit(p, *gain);
    else materials::validateHazyGloss(p);
  } catch (const core::Error&) {
    return {};  // a material the renderer would refuse as well
  }
  materials::HazyGlossCorrelates c =
      gain ? materials::hazeEditCorrelates(p, *gain) : materials::hazyGlossCorrelates(p);
  std::vector<CorrelateValue> out{{"halo_energy", c.haloEnergy},
                                  {"alpha_c", c.alphaC},
                                  {"k_c", c.kC},
                                  {"excess_kurtosis", c.excessKurtosis},
                                  {"hunter_2", c.hunter2},
                                  {"hunter_5", c.hunter5},
                                  {"hunter_20", c.hunter20}};
  if (options.sliceMoments) {
    // Panels of half the sharper lobe's alpha next to the peak, as hazyGlossMomentProfile does,
    // but 4 nodes per panel and faster-growing panels: 8x fewer evaluations, and for the seed's
    // materials the kurtosis and spread agree with the default quadrature to 2e-4 relative
    // (tests/analysis/material_correlates_test.cpp).
    materials::SliceQuadrature q;
    q.peakWidth = 0.5 * std::min(p.alphaN, p.alphaW);
    q.nodesPerPanel = 4;
    q.growth = 1.6;
    materials::SliceMoments m = gain
                                    ? materials::sliceMoments(materials::HazeEdit(p, *gain), 0.0, q)
                                    : materials::sliceMoments(materials::HazyGloss(p), 0.0, q);
    out.push_back({"slice_kurtosis_0", m.exKurt40});
    out.push_back({"slice_sd_0", std::sqrt(m.covThetaTheta) * 180.0 / M_PI});
  }
  return out;
}

CorrelateProvider materialCorrelateProvider(const MaterialCorrelateOptions& options) {
  return [options](const StimulusInfo& s) { return materialCorrelates(s, options); };
}

}  // namespace apparatus::analysis
