#include "materials/hazy_gloss.hpp"
#include "materials/haze_edit.hpp"
#include "core/error.hpp"
#include "material_checks.hpp"
#include "materials/fresnel.hpp"
#include "materials/ward.hpp"
#include "sampling_chi2.hpp"

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

using namespace apparatus;
using namespace apparatus::materials;
using apparatus::test::viewAt;

namespace {

HazyGlossParams seedParams(double alphaW, double ratioN) {
  HazyGlossParams p;
  p.alphaN = 0.0396;
  p.alphaW = alphaW;
  p.kN = ratioN * 0.95;
  p.kW = (1 - ratioN) * 0.95;
  return p;
}

void checkLayerSetsSum(const Bsdf& bsdf, std::size_t expectedSets) {
  const auto sets = bsdf.layerSets();
  REQUIRE(sets.size() == expectedSets);
  core::Pcg32 rng(8, 2);
  std::array<Rgb, 3> parts;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 wo = test::randomUpper(rng);
    // Half of the pairs near the mirror direction, where the lobes are large.
    Vec3 wi = test::randomUpper(rng);
    if (i % 2)
      wi = core::normalize(Vec3{-wo.x + 0.05 * (rng.nextDouble() - 0.5),
                                -wo.y + 0.05 * (rng.nextDouble() - 0.5), wo.z});
    const Rgb f = bsdf.eval(wo, wi);
    for (std::size_t s = 0; s < sets.size(); ++s) {
      std::span<Rgb> out(parts.data(), sets[s].size());
      bsdf.evalLayerSet(int(s), wo, wi, out);
      Rgb sum{};
      for (const Rgb& p : out) {
        REQUIRE(p.x >= 0);
        REQUIRE(p.y >= 0);
        REQUIRE(p.z >= 0);
        sum += p;
      }
      REQUIRE(sum.x == Approx(f.x).epsilon(1e-12).margin(1e-300));
      REQUIRE(sum.y == Approx(f.y).epsilon(1e-12).margin(1e-300));
      REQUIRE(sum.z == Approx(f.z).epsilon(1e-12).margin(1e-300));
    }
  }
}

}  // namespace

TEST_CASE("hazy gloss is F(h.wi) times the sum of two Ward lobes (seed eq. 3.8)",
          "[materials][hazy-gloss]") {
  const HazyGlossParams p = seedParams(0.1417, 2.0 / 6);
  HazyGloss material(p);
  WardLobe narrow({p.alphaN, p.alphaN, p.kN, WardVariant::Original});
  WardLobe wide({p.alphaW, p.alphaW, p.kW, WardVariant::Original});
  core::Pcg32 rng(4, 4);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 wo = test::randomUpper(rng), wi = test::randomUpper(rng);
    const Vec3 h = core::normalize(wo + wi);
    const double expected = fresnelConductor(core::dot(h, wi), 0.145, 3.19) *
                            (narrow.value(wo, wi) + wide.value(wo, wi));
    const Rgb f = material.eval(wo, wi);
    REQUIRE(f.x == Approx(expected).epsilon(1e-12).margin(1e-300));
    REQUIRE(f.y == f.x);
    REQUIRE(f.z == f.x);
  }
  const auto sets = material.layerSets();
  REQUIRE(sets.size() == 2);
  CHECK(sets[0] == std::vector<std::string>{"narrow", "wide"});
  CHECK(sets[1] == std::vector<std::string>{"central", "halo"});
}

TEST_CASE("hazy-gloss layer sets sum to eval", "[materials][hazy-gloss][layers]") {
  checkLayerSetsSum(HazyGloss(seedParams(0.2, 1.0 / 6)), 2);
  HazyGlossParams coloured = seedParams(0.0833, 4.0 / 6);
  coloured.ior = {{0.143, 0.374, 1.442}, {3.983, 2.385, 1.603}};
  coloured.variant = WardVariant::Balanced;
  checkLayerSetsSum(HazyGloss(coloured), 2);
  HazyGlossParams withBase = seedParams(0.1125, 3.0 / 6);
  withBase.diffuse = {0.02, 0.03, 0.04};
  HazyGloss based(withBase);
  CHECK(based.layerSets()[0] == std::vector<std::string>{"narrow", "wide", "diffuse"});
  checkLayerSetsSum(based, 2);
}

TEST_CASE("hazy-gloss draws below the surface match their density over the whole sphere",
          "[materials][hazy-gloss][chi2]") {
  // The renderer's control variate uses the half-vector draws that sample() discards below the
  // surface (they matter at grazing views): their density must be the one drawnPdf reports.
  struct Case {
    double alphaW, ratio, view;
  };
  const Case cases[] = {{0.2, 1.0 / 6, 75}, {0.0833, 5.0 / 6, 85}, {0.0833, 5.0 / 6, 89},
                        {0.2, 5.0 / 6, 88}};
  int n = 0;
  for (const Case& c : cases) {
    HazyGloss material(seedParams(c.alphaW, c.ratio));
    const Vec3 wo = viewAt(c.view, -35);
    test::Chi2Settings s;
    s.maxAngle = 2.5;
    s.samples = 200000;
    s.seed = 700 + n++;
    s.drawn = true;
    s.centre = -wo;
    auto r = test::chi2TestSampling(material, wo, s);
    INFO("alpha_w " << c.alphaW << " ratio_n " << c.ratio << " theta_o " << c.view << ": "
                    << r.describe());
    CHECK(r.pValue > 1e-3);
    test::logChi2(r);
    // Above the surface they are sample()'s draws, with pdf()'s density; below, sample() has
    // none.
    core::Pcg32 rng(900 + n, 3);
    int below = 0;
    for (int k = 0; k < 20000; ++k) {
      const double u1 = rng.nextDouble(), u2 = rng.nextDouble(), u3 = rng.nextDouble();
      auto drawn = material.drawnDirection(wo, u1, u2, u3);
      auto sample = material.sample(wo, u1, u2, u3);
      if (sample) {
        REQUIRE(drawn);
        CHECK(drawn->x == sample->wi.x);
        CHECK(drawn->y == sample->wi.y);
        CHECK(drawn->z == sample->wi.z);
        CHECK(material.drawnPdf(wo, *drawn) == material.pdf(wo, *drawn));
      } else if (drawn) {
        CHECK(drawn->z <= 0);
        CHECK(material.drawnPdf(wo, *drawn) > 0);
        ++below;
      }
    }
    CHECK(below > 100);  // at these views a good share of the draws fall below
  }
}

TEST_CASE("hazy-gloss sampling passes a chi-square test against its mixture pdf",
          "[materials][hazy-gloss][chi2]") {
  // The seed's two extreme corners at normal, oblique and grazing views, the other two corners
  // at one view each.
  struct Case {
    double alphaW, ratio, view;
  };
  const Case cases[] = {{0.2, 1.0 / 6, 0},    {0.2, 1.0 / 6, 40},    {0.2, 1.0 / 6, 75},
                        {0.0833, 5.0 / 6, 0}, {0.0833, 5.0 / 6, 40}, {0.0833, 5.0 / 6, 75},
                        {0.2, 5.0 / 6, 40},   {0.0833, 1.0 / 6, 75}};
  int n = 0;
  for (const Case& c : cases) {
    HazyGloss material(seedParams(c.alphaW, c.ratio));
    test::Chi2Settings s;
    s.maxAngle = 2.5;
    s.samples = 200000;
    s.seed = 300 + n++;
    auto r = test::chi2TestSampling(material, viewAt(c.view, -35), s);
    INFO("alpha_w " << c.alphaW << " ratio_n " << c.ratio << " theta_o " << c.view << ": "
                    << r.describe());
    CHECK(r.pValue > 1e-3);
    test::logChi2(r);
    test::checkSamplesConsistent(material, viewAt(c.view, -35));
  }
  HazyGlossParams withBase = seedParams(0.2, 0.5);
  withBase.diffuse = {0.2, 0.2, 0.2};
  HazyGloss based(withBase);
  test::Chi2Settings s;
  s.samples = 300000;
  auto r = test::chi2TestSampling(based, viewAt(50), s);
  INFO("with a diffuse base: " << r.describe());
  CHECK(r.pValue > 1e-3);
  test::logChi2(r);
  test::checkSamplesConsistent(based, viewAt(50));
  WARN(test::chi2Summary());
}

TEST_CASE("hazy gloss is reciprocal", "[materials][hazy-gloss]") {
  test::checkReciprocity(HazyGloss(seedParams(0.2, 0.5)));
  HazyGlossParams p = seedParams(0.1417, 1.0 / 6);
  p.variant = WardVariant::Balanced;
  p.ior = {{0.143, 0.374, 1.442}, {3.983, 2.385, 1.603}};
  p.diffuse = {0.1, 0.05, 0.0};
  test::checkReciprocity(HazyGloss(p));
}

TEST_CASE("hazy-gloss directional albedo stays <= 1", "[materials][hazy-gloss][albedo]") {
  // The seed's corner materials. Balanced lobes: <= 1 at every view. The seed's normalisation:
  // <= 1 up to 89.5 degrees; it diverges like 1/sqrt(cos theta_o) in the last fraction of a
  // degree (ward.hpp), which the curve shows.
  std::string curve =
      "hazy-gloss albedo, theta_o: original (a_w 0.2, r 1/6), balanced (same), "
      "original (a_w 0.0833, r 5/6)\n";
  HazyGlossParams wideOriginal = seedParams(0.2, 1.0 / 6);
  HazyGlossParams wideBalanced = wideOriginal;
  wideBalanced.variant = WardVariant::Balanced;
  HazyGlossParams narrowOriginal = seedParams(0.0833, 5.0 / 6);
  HazyGloss a(wideOriginal), b(wideBalanced), c(narrowOriginal);
  for (double view :
       {0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 75.0, 80.0, 85.0, 88.0, 89.5, 89.9, 89.99}) {
    const double aa = test::albedoMonteCarlo(a, viewAt(view), 256);
    const double ab = test::albedoMonteCarlo(b, viewAt(view), 256);
    const double ac = test::albedoMonteCarlo(c, viewAt(view), 256);
    curve += fmt::format("  {:6.2f}  {:.4f}  {:.4f}  {:.4f}\n", view, aa, ab, ac);
    INFO("theta_o " << view);
    CHECK(ab <= 1.0);
    if (view <= 89.5) {
      CHECK(aa <= 1.0);
      CHECK(ac <= 1.0);
    }
  }
  WARN(curve);
}

TEST_CASE("hazy-gloss parameters are validated with a hint", "[materials][hazy-gloss]") {
  HazyGlossParams p;
  CHECK_NOTHROW(validateHazyGloss(p));
  p.alphaW = 0;
  CHECK_THROWS_AS(validateHazyGloss(p), core::Error);
  try {
    validateHazyGloss(p);
  } catch (const core::Error& e) {
    CHECK(e.code() == "material.bad-parameter");
    CHECK_THAT(e.message(), Catch::Contains("alpha_w"));
    CHECK_FALSE(e.hint().empty());
  }
  p = {};
  p.kN = p.kW = 0;
  CHECK_THROWS_AS(validateHazyGloss(p), core::Error);
  p = {};
  p.diffuse = {0, 1.5, 0};
  CHECK_THROWS_AS(validateHazyGloss(p), core::Error);
  p = {};
  p.ior.eta = {0.145, -1, 0.145};
  CHECK_THROWS_AS(validateHazyGloss(p), core::Error);
}

namespace {

// The one-call forms the renderer uses must give exactly the values of the separate calls.
void checkFusedCallsEqualSeparate(const Bsdf& bsdf) {
  const auto sets = bsdf.layerSets();
  std::vector<int> sizes;
  std::size_t total = 0;
  for (const auto& s : sets) {
    sizes.push_back(int(s.size()));
    total += s.size();
  }
  core::Pcg32 rng(21, 4);
  std::vector<Rgb> fused(total), separate(total);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 wo = test::randomUpper(rng);
    Vec3 wi = test::randomUpper(rng);
    if (i % 3 == 1)
      wi = core::normalize(Vec3{-wo.x + 0.05 * (rng.nextDouble() - 0.5), -wo.y, wo.z});
    if (i % 3 == 2) wi.z = -wi.z;  // below the surface: zero everywhere
    double pdf = -1;
    const Rgb f = bsdf.evalWithPdf(wo, wi, pdf);
    const Rgb f0 = bsdf.eval(wo, wi);
    REQUIRE(pdf == bsdf.pdf(wo, wi));
    REQUIRE(f.x == f0.x);
    REQUIRE(f.y == f0.y);
    REQUIRE(f.z == f0.z);
    bsdf.evalLayerSets(wo, wi, sizes, fused);
    std::size_t offset = 0;
    for (std::size_t s = 0; s < sets.size(); ++s) {
      bsdf.evalLayerSet(int(s), wo, wi, std::span<Rgb>(separate.data() + offset, sets[s].size()));
      offset += sets[s].size();
    }
    for (std::size_t k = 0; k < total; ++k) {
      REQUIRE(fused[k].x == separate[k].x);
      REQUIRE(fused[k].y == separate[k].y);
      REQUIRE(fused[k].z == separate[k].z);
    }
    // Value, pdf and layers in one call.
    std::vector<Rgb> all(total);
    double pdfAll = -1;
    const Rgb fAll = bsdf.evalWithPdfAndLayers(wo, wi, pdfAll, sizes, all);
    REQUIRE(pdfAll == pdf);
    REQUIRE((fAll.x == f.x && fAll.y == f.y && fAll.z == f.z));
    for (std::size_t k = 0; k < total; ++k)
      REQUIRE((all[k].x == separate[k].x && all[k].y == separate[k].y &&
               all[k].z == separate[k].z));
    // A sample with its layers: the same direction, value and pdf as sample(), and the value,
    // pdf and layers of the sampled pair (within rounding: a Ward mixture's sample keeps the
    // half vector it drew rather than working it out again from the pair).
    const double u1 = rng.nextDouble(), u2 = rng.nextDouble(), u3 = rng.nextDouble();
    const auto plain = bsdf.sample(wo, u1, u2, u3);
    std::vector<Rgb> sampledLayers(total);
    const auto withLayers = bsdf.sampleWithLayers(wo, u1, u2, u3, sizes, sampledLayers);
    REQUIRE(bool(plain) == bool(withLayers));
    if (plain) {
      REQUIRE(plain->pdf == withLayers->pdf);
      REQUIRE((plain->wi.x == withLayers->wi.x && plain->wi.y == withLayers->wi.y &&
               plain->wi.z == withLayers->wi.z));
      REQUIRE((plain->value.x == withLayers->value.x && plain->value.y == withLayers->value.y &&
               plain->value.z == withLayers->value.z));
      // Within 1e-9 of the pair's value. Worked out again from wo + wi, the half vector
      // loses digits at grazing pairs (measured up to 1.5e-12 relative at wo.z = 0.001), and
      // a halo part is a difference of lobes (narrow plus wide less central), so its rounding
      // is relative to theirs; a wrong lobe or factor would be off by far more.
      const double scale = 1e-9 * std::max({plain->value.x, plain->value.y, plain->value.z});
      auto close = [scale](const Rgb& a, const Rgb& b) {
        for (int c = 0; c < 3; ++c) REQUIRE(std::abs(a[c] - b[c]) <= scale);
      };
      double pairPdf = -1;
      close(plain->value, bsdf.evalWithPdf(wo, plain->wi, pairPdf));
      REQUIRE(plain->pdf == Approx(pairPdf).epsilon(1e-9));
      bsdf.evalLayerSets(wo, plain->wi, sizes, fused);
      for (std::size_t k = 0; k < total; ++k) close(sampledLayers[k], fused[k]);
    }
  }
}

}  // namespace

TEST_CASE("hazy gloss and the haze edit: the one-call forms equal the separate calls",
          "[materials][hazy-gloss]") {
  checkFusedCallsEqualSeparate(HazyGloss(seedParams(0.2, 1.0 / 6)));
  HazyGlossParams coloured = seedParams(0.0833, 5.0 / 6);
  coloured.ior = ConductorIor{{0.2, 0.9, 1.1}, {3.9, 2.4, 2.2}};
  coloured.diffuse = {0.05, 0.02, 0.01};
  coloured.variant = WardVariant::Balanced;
  checkFusedCallsEqualSeparate(HazyGloss(coloured));
  // A model without overrides takes the defaults of Bsdf.
  checkFusedCallsEqualSeparate(WardLobe(WardParams{0.1, 0.3, 0.8, WardVariant::Original}));
  checkFusedCallsEqualSeparate(HazeEdit(seedParams(0.2, 1.0 / 6), 2.5));
}
