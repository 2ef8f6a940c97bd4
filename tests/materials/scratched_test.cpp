// The scratched material (seed eq. 3.13): its two branches, energy, reciprocity, sampling, the
// equality of a footprint's response with the mean of its parts, the far field and the spread.
#include "materials/scratched.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "material_checks.hpp"
#include "materials/lambertian.hpp"
#include "materials/scratch_table_cache.hpp"
#include "materials/ward.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus;
using namespace apparatus::materials;
using core::kPi;

namespace {

std::shared_ptr<const ScratchBrdf> scratchBrdf(const ScratchProfile& p, double eta = 0.145,
                                               double k = 3.19, double cone = 0.05) {
  ScratchSimulationSettings s;
  s.resolution = 32;
  s.raysPerBin = 512;
  s.eta = eta;
  s.k = k;
  return std::make_shared<ScratchBrdf>(*loadOrSimulateScratchTable(p, s, {}, true).table, cone);
}

ScratchedLayer layer(double orientationDeg, double density, double widthUm, std::uint64_t seed,
                     std::shared_ptr<const ScratchBrdf> brdf, double spreadDeg = 0) {
  ScratchedLayer l;
  l.geometry.orientationRad = orientationDeg * kPi / 180;
  l.geometry.densityPerCm = density;
  l.geometry.lengthCm = 0.5;
  l.geometry.widthCm = widthUm * 1e-4;
  l.geometry.seed = seed;
  l.spreadRad = spreadDeg * kPi / 180;
  l.brdf = std::move(brdf);
  return l;
}

SurfacePoint pointAt(double u, double v, double side) {
  SurfacePoint p;
  p.u = u;
  p.v = v;
  p.dudx = side;
  p.dvdy = side;
  return p;
}

double scalarEval(const Bsdf& b, const Vec3& wo, const Vec3& wi) {
  return b.eval(wo, wi).x;
}

// Directions near the mirror configuration of a scratch lobe of direction (dx, dy) in the
// local frame: the cone theta_i = -theta_o with some phi_i, where f is not zero.
std::pair<Vec3, Vec3> conePair(core::Pcg32& rng, double dx, double dy) {
  const double thetaO = (rng.nextDouble() - 0.5) * 2, phiO = (rng.nextDouble() - 0.5) * 2.4;
  const double thetaI = -thetaO + (rng.nextDouble() - 0.5) * 0.08,
               phiI = (rng.nextDouble() - 0.5) * 2.4;
  auto toLocal = [&](const Vec3& w) { return Vec3{w.x * dx - w.y * dy, w.x * dy + w.y * dx, w.z}; };
  return {toLocal(fromKajiya(thetaO, phiO)), toLocal(fromKajiya(thetaI, phiI))};
}

}  // namespace

TEST_CASE("eq. 3.13: the base where nothing is scratched, the scratch mean where they overlap",
          "[scratch]") {
  auto base = std::make_shared<Lambertian>(core::Rgb{0.3, 0.5, 0.7});
  auto groove = scratchBrdf(vGrooveProfile(20, 6));
  ScratchedParams params;
  params.base = base;
  params.layers = {layer(0, 100, 30, 5, groove)};
  const ScratchedMaterial one(params);
  REQUIRE(one.subLayers().size() == 1);
  const ScratchLayer& geometry = one.subLayers()[0].layer;

  // Find a point outside any scratch and one inside, with footprints far below a width.
  core::Pcg32 rng(9, 9);
  double outU = 0, outV = 0, inU = 0, inV = 0;
  bool foundOut = false, foundIn = false;
  for (int i = 0; i < 100000 && !(foundOut && foundIn); ++i) {
    const double u = rng.nextDouble(), v = rng.nextDouble();
    if (geometry.indicator(u, v) && geometry.indicator(u, v + 1e-5) &&
        geometry.indicator(u, v - 1e-5)) {
      inU = u, inV = v, foundIn = true;
    } else if (!geometry.indicator(u, v) && !geometry.indicator(u, v + 1e-5) &&
               !geometry.indicator(u, v - 1e-5)) {
      outU = u, outV = v, foundOut = true;
    }
  }
  REQUIRE(foundIn);
  REQUIRE(foundOut);
  BsdfSlot slot;
  core::Pcg32 dirs(1, 3);
  for (int i = 0; i < 200; ++i) {
    auto [wo, wi] = conePair(dirs, 1, 0);
    const Bsdf& outside = one.at(pointAt(outU, outV, 1e-7), slot);
    const core::Rgb fOut = outside.eval(wo, wi), fBase = base->eval(wo, wi);
    REQUIRE(fOut.x == fBase.x);
    REQUIRE(fOut.z == fBase.z);
    const Bsdf& inside = one.at(pointAt(inU, inV, 1e-7), slot);
    REQUIRE(scalarEval(inside, wo, wi) ==
            Approx(groove->eval(wo, wi)).epsilon(1e-12).margin(1e-300));
  }

  // Two layers that scratch the whole surface (n w >= 1): alpha_bar = 2 > 1, the base is gone
  // and the result is the mean of the two scratch BRDFs.
  auto rounded = scratchBrdf(roundedProfile(20, 8));
  params.layers = {layer(0, 600, 20, 1, groove), layer(90, 600, 20, 2, rounded)};
  const ScratchedMaterial both(params);
  const Bsdf& dense = both.at(pointAt(0.3, 0.3, 1e-3), slot);
  for (int i = 0; i < 200; ++i) {
    auto [wo, wi] = conePair(dirs, i % 2 ? 1.0 : 0.0, i % 2 ? 0.0 : 1.0);
    // The second layer runs along +v: its frame is the local frame turned by 90 degrees.
    const Vec3 wo2{wo.y, -wo.x, wo.z}, wi2{wi.y, -wi.x, wi.z};
    const double want = 0.5 * (groove->eval(wo, wi) + rounded->eval(wo2, wi2));
    const core::Rgb f = dense.eval(wo, wi);
    REQUIRE(f.x == Approx(want).epsilon(1e-12).margin(1e-300));
    REQUIRE(f.y == f.x);  // no base left
  }
}

TEST_CASE("scratched materials conserve energy and are reciprocal", "[scratch]") {
  // The worst case for energy: a white diffuse base and scratches of a perfect mirror metal.
  auto white = std::make_shared<Lambertian>(core::Rgb{1, 1, 1});
  auto mirrorGroove = scratchBrdf(vGrooveProfile(20, 10), 1, 1e4);
  auto mirrorRound = scratchBrdf(roundedProfile(20, 9), 1, 1e4);
  ScratchedParams params;
  params.base = white;
  params.layers = {layer(10, 300, 25, 1, mirrorGroove), layer(80, 200, 25, 2, mirrorRound, 20)};
  const ScratchedMaterial material(params);
  BsdfSlot slot;
  core::Pcg32 rng(6, 1);
  for (int i = 0; i < 12; ++i) {
    const SurfacePoint p =
        pointAt(rng.nextDouble(), rng.nextDouble(), std::pow(10.0, -4 + 2 * rng.nextDouble()));
    const auto& point = static_cast<const ScratchedPointBsdf&>(material.at(p, slot));
    for (double thetaDeg : {0.0, 40.0, 75.0}) {
      const Vec3 wo = test::viewAt(thetaDeg, 30 * i);
      const double albedo = test::albedoMonteCarlo(point, wo, 128);
      INFO("point " << i << ", view " << thetaDeg << ": albedo " << albedo << ", base weight "
                    << point.baseWeight() << ", scratch weight " << point.scratchWeight());
      CHECK(albedo <= 1.01);
      CHECK(point.baseWeight() + point.scratchWeight() <= 1 + 1e-12);
    }
    test::checkReciprocity(point, 2000);
  }
}

TEST_CASE("scratched material sampling reports its own value and pdf, and is unbiased",
          "[scratch]") {
  WardParams ward;
  ward.alphaU = ward.alphaV = 0.05;
  ward.k = 0.9;
  auto base = std::make_shared<WardLobe>(ward);
  auto groove = scratchBrdf(vGrooveProfile(20, 8));
  ScratchedParams params;
  params.base = base;
  params.layers = {layer(25, 150, 30, 3, groove), layer(-50, 100, 30, 4, groove, 10)};
  const ScratchedMaterial material(params);
  BsdfSlot slot;
  const auto& point =
      static_cast<const ScratchedPointBsdf&>(material.at(pointAt(0.41, 0.07, 0.01), slot));
  REQUIRE(point.lobeCount() >= 2);
  // The one-pass evalWithPdf gives what eval and pdf give separately, at a shading point and in
  // the far field, near the scratch cones (where both are large) and anywhere.
  core::Pcg32 pairs(4, 2);
  for (int i = 0; i < 400; ++i) {
    const ScratchLobe& l = point.lobe(i % point.lobeCount());
    auto [wo, wi] =
        i % 2 ? conePair(pairs, l.dirX, l.dirY)
              : std::pair{test::viewAt(80 * pairs.nextDouble(), 360 * pairs.nextDouble()),
                          test::viewAt(80 * pairs.nextDouble(), 360 * pairs.nextDouble())};
    for (const Bsdf* b : {static_cast<const Bsdf*>(&point), static_cast<const Bsdf*>(&material)}) {
      double pdf = -1;
      const core::Rgb f = b->evalWithPdf(wo, wi, pdf);
      const core::Rgb want = b->eval(wo, wi);
      CHECK(f.x == want.x);
      CHECK(f.y == want.y);
      CHECK(f.z == want.z);
      CHECK(pdf == b->pdf(wo, wi));
    }
  }
  for (double thetaDeg : {10.0, 50.0}) {
    const Vec3 wo = test::viewAt(thetaDeg, 70);
    test::checkSamplesConsistent(point, wo);
    // The mixture's estimate equals the weighted sum of each part's own estimate.
    double want = point.baseWeight() * test::albedoMonteCarlo(*base, wo, 200);
    for (int i = 0; i < point.lobeCount(); ++i) {
      const ScratchLobe& l = point.lobe(i);
      const Vec3 local{wo.x * l.dirX + wo.y * l.dirY, -wo.x * l.dirY + wo.y * l.dirX, wo.z};
      core::Pcg32 rng(8, 8);
      double sum = 0;
      const int n = 200;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
          if (auto s =
                  l.brdf->sample(local, (a + rng.nextDouble()) / n, (b + rng.nextDouble()) / n))
            sum += s->value * s->wi.z / s->pdf;
      want += l.weight * sum / (n * n);
    }
    CHECK(test::albedoMonteCarlo(point, wo, 300) == Approx(want).epsilon(0.01));
  }
}

TEST_CASE("a footprint reflects the mean of its parts (close-up and distant views agree)",
          "[scratch]") {
  // Layers along u and along v, so that the square footprints are boxes of both layer frames
  // and alpha_s of a square is exactly the mean of its 16 sub-squares.
  auto base = std::make_shared<Lambertian>(core::Rgb{0.2, 0.2, 0.2});
  auto groove = scratchBrdf(vGrooveProfile(20, 6));
  ScratchedParams params;
  params.base = base;
  params.layers = {layer(0, 60, 40, 11, groove), layer(90, 40, 40, 12, groove)};
  params.cmPerUnit = 2;  // surface units are 2 cm
  const ScratchedMaterial material(params);
  BsdfSlot slot, subSlot;
  core::Pcg32 rng(3, 3);
  int used = 0, scratched = 0;
  for (int i = 0; i < 300; ++i) {
    const double u = rng.nextDouble(), v = rng.nextDouble(), side = 0.004;
    const Bsdf& whole = material.at(pointAt(u, v, side), slot);
    const auto& w = static_cast<const ScratchedPointBsdf&>(whole);
    if (w.scratchWeight() > 0) ++scratched;
    auto [wo, wi] = conePair(rng, 1, 0);
    double mean = 0;
    bool linear = true;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        const SurfacePoint sub =
            pointAt(u + side * ((a + 0.5) / 4 - 0.5), v + side * ((b + 0.5) / 4 - 0.5), side / 4);
        double alpha[2];
        material.coverages(sub, alpha);
        if (alpha[0] + alpha[1] > 1) linear = false;
        mean += material.at(sub, subSlot).eval(wo, wi).x / 16;
      }
    if (!linear) continue;  // where scratches cross, eq. 3.13 divides by alpha_bar
    ++used;
    REQUIRE(mean == Approx(whole.eval(wo, wi).x).epsilon(1e-9).margin(1e-12));
  }
  CHECK(used > 200);
  CHECK(scratched > 30);

  // The far field is what a footprint covering the whole surface sees.
  SurfacePoint far;
  far.farField = true;
  const Bsdf& farBsdf = material.at(far, slot);
  const Bsdf& huge = material.at(pointAt(0.2, 0.1, 500), subSlot);
  core::Pcg32 dirs(2, 2);
  for (int i = 0; i < 100; ++i) {
    auto [wo, wi] = conePair(dirs, 1, 0);
    REQUIRE(farBsdf.eval(wo, wi).x ==
            Approx(material.eval(wo, wi).x).epsilon(1e-12).margin(1e-300));
    REQUIRE(huge.eval(wo, wi).x == Approx(material.eval(wo, wi).x).epsilon(1e-9).margin(1e-300));
  }
}

TEST_CASE("an orientation spread becomes evenly turned sub-layers", "[scratch]") {
  auto base = std::make_shared<Lambertian>(core::Rgb{0.5, 0.5, 0.5});
  auto groove = scratchBrdf(vGrooveProfile(20, 6));
  ScratchedParams params;
  params.base = base;
  params.layers = {layer(30, 90, 20, 1, groove, 15)};
  const ScratchedMaterial material(params);
  // K = 1 + ceil(2 * 15 / 6) = 6 sub-layers over [15, 45] degrees, each with a sixth of the
  // density.
  REQUIRE(material.subLayers().size() == 6);
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& g = material.subLayers()[i].layer.geometry();
    CHECK(g.orientationRad * 180 / kPi == Approx(15 + 30 * (i + 0.5) / 6));
    CHECK(g.densityPerCm == Approx(15));
  }
  params.layers[0].spreadRad = 0;
  CHECK(ScratchedMaterial(params).subLayers().size() == 1);

  params.layers.clear();
  CHECK_THROWS_AS(ScratchedMaterial(params), core::Error);
  params.layers = {layer(0, 10, 20, 1, groove, 100)};
  CHECK_THROWS_AS(ScratchedMaterial(params), core::Error);
  params.layers = {layer(0, 10, 20, 1, groove)};
  params.base = nullptr;
  CHECK_THROWS_AS(ScratchedMaterial(params), core::Error);
}
