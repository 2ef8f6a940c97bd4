#include "analysis/material_correlates.hpp"
#include "materials/correlates.hpp"
#include "materials/halo.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus;
using analysis::StimulusInfo;

namespace {

StimulusInfo hazyGloss(double alphaW, double ratioN) {
  StimulusInfo s;
  s.id = "x";
  s.text["material.model"] = "hazy-gloss";
  s.numeric["material.alpha_n"] = 0.0396;
  s.numeric["material.alpha_w"] = alphaW;
  s.numeric["material.k_n"] = 0.95 * ratioN;
  s.numeric["material.k_w"] = 0.95 * (1 - ratioN);
  s.numeric["material.fresnel.eta"] = 0.145;
  s.numeric["material.fresnel.k"] = 3.19;
  return s;
}

double find(const std::vector<analysis::CorrelateValue>& v, const std::string& name) {
  for (const auto& c : v)
    if (c.name == name) return c.value;
  FAIL("no correlate " << name);
  return 0;
}

}  // namespace

TEST_CASE("material correlates come from the stimulus's flattened parameters",
          "[analysis][correlates]") {
  for (double aw : {0.0833, 0.2})
    for (double r : {1.0 / 6, 5.0 / 6}) {
      auto c = analysis::materialCorrelates(hazyGloss(aw, r));
      REQUIRE(c.size() == 9);
      materials::HaloDecomposition h =
          materials::haloDecomposition(0.0396, aw, 0.95 * r, 0.95 * (1 - r));
      CHECK(find(c, "halo_energy") == Approx(h.haloEnergy).epsilon(1e-12));
      CHECK(find(c, "alpha_c") == Approx(h.alphaC).epsilon(1e-12));
      CHECK(find(c, "excess_kurtosis") ==
            Approx(materials::slopeExcessKurtosis(0.0396, aw, 0.95 * r, 0.95 * (1 - r)))
                .epsilon(1e-12));
      // The faster quadrature of the slice summaries against the materials module's default.
      materials::HazyGlossParams p;
      p.alphaW = aw;
      p.kN = 0.95 * r;
      p.kW = 0.95 * (1 - r);
      materials::SliceMoments m = materials::hazyGlossMomentProfile(p, {0.0})[0];
      CHECK(find(c, "slice_kurtosis_0") == Approx(m.exKurt40).epsilon(1e-3));
      CHECK(find(c, "slice_sd_0") == Approx(std::sqrt(m.covThetaTheta) * 180 / M_PI).epsilon(1e-4));
    }
  // A later halo-gain manipulation makes it the haze edit it reproduces.
  StimulusInfo edited = hazyGloss(0.2, 0.5);
  edited.text["manipulations[0].kind"] = "halo-gain";
  edited.numeric["manipulations[0].gain"] = 2.0;
  materials::HazyGlossParams p;
  p.alphaW = 0.2;
  p.kN = p.kW = 0.475;
  auto e = analysis::materialCorrelates(edited, {false});
  CHECK(find(e, "halo_energy") ==
        Approx(materials::hazeEditCorrelates(p, 2.0).haloEnergy).epsilon(1e-12));
  CHECK(e.size() == 7);
  // Other materials, or missing parameters, have none.
  StimulusInfo lambert;
  lambert.text["material.model"] = "lambertian";
  CHECK(analysis::materialCorrelates(lambert).empty());
  StimulusInfo partial = hazyGloss(0.1, 0.5);
  partial.numeric.erase("material.k_w");
  CHECK(analysis::materialCorrelates(partial).empty());
}
