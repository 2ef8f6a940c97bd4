// Physical correlates of a stimulus's material (seed Fig. 3.19), computed by materials/ from
// the stimulus's resolved parameters, for analysis/correlations.hpp.
//
// For a hazy-gloss material (material.model = "hazy-gloss", parameters alpha_n, alpha_w, k_n,
// k_w and fresnel.eta/k), a haze-edit material ("haze-edit", plus halo_gain), or a hazy-gloss
// render followed by a halo-gain manipulation (treated as the haze edit it reproduces):
//   halo_energy       k_h = 1 - k_c/(k_n + k_w)                          (dimensionless)
//   alpha_c           RMS slope of the central lobe                        (dimensionless)
//   k_c               reflectance of the central lobe
//   excess_kurtosis   of the two-lobe slope distribution
//   hunter_2, hunter_5, hunter_20   Hunter haze H/S at 30 deg incidence, 2/5/20 deg off specular
//   slice_kurtosis_0  excess kurtosis gamma_40 - 3 of the BRDF slice at normal view (eq. 3.7)
//   slice_sd_0        sqrt(Sigma_20) of that slice, in degrees
// Other materials have no correlates (an empty list).
#pragma once

#include "analysis/correlations.hpp"
#include "analysis/tidy.hpp"

#include <vector>

namespace apparatus::analysis {

struct MaterialCorrelateOptions {
  bool sliceMoments = true;  // the two slice-moment summaries (a quadrature per stimulus)
};

std::vector<CorrelateValue> materialCorrelates(const StimulusInfo& stimulus,
                                               const MaterialCorrelateOptions& options = {});
CorrelateProvider materialCorrelateProvider(const MaterialCorrelateOptions& options = {});

}  // namespace apparatus::analysis
