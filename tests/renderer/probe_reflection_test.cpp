// The probe reflection table (renderer/probe_reflection.hpp): its quadrature against Monte
// Carlo integration of the material's own lobes, its cells against the finest ones, and the
// identity that makes the control variate unbiased for any node spacing.
#include "renderer/probe_reflection.hpp"

#include "core/rng.hpp"
#include "materials/hazy_gloss.hpp"
#include "support/small_probe.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus;
using namespace apparatus::renderer;
using core::Rgb;
using core::Vec3;

namespace {

EnvironmentLight venice() {
  return EnvironmentLight::load(std::string(APPARATUS_SOURCE_DIR) + "/assets/envmaps/venice.exr",
                                1);
}

// Venice at 64 x 32: tables build in a fraction of the time.
EnvironmentLight smallVenice() {
  return EnvironmentLight(*testing::smallProbe("venice", 8), 1, "venice / 8");
}

// Lobes of one roughness each, without a Fresnel term's colour, for tests that need only a
// few wide lobes (their tables are quick to build).
materials::WardLobes wideLobes(std::vector<double> alphas) {
  materials::WardLobes lobes;
  lobes.ior = materials::ConductorIor::silver();
  lobes.alpha = alphas;
  lobes.k.assign(alphas.size(), 1.0);
  lobes.beauty.assign(alphas.size(), 1.0);
  return lobes;
}

materials::HazyGloss hazyGloss(double alphaW, double ratioN) {
  materials::HazyGlossParams p;
  p.alphaN = 0.0396;
  p.alphaW = alphaW;
  p.kN = 0.95 * ratioN;
  p.kW = 0.95 * (1 - ratioN);
  return materials::HazyGloss(p);
}

double lum(const Rgb& c) {
  return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

// ∫ F ρ_l(wo, ω; n) (n·ω) L(ω) dω for unit reflectance by drawing half vectors from the lobe
// (materials/ward.hpp), independent of the table's code: mean and standard error of the
// luminance.
std::pair<double, double> monteCarlo(const EnvironmentLight& env, const materials::WardLobes& lobes,
                                     int lobe, const Vec3& n, const Vec3& wo, int samples) {
  Vec3 s, t;
  core::orthonormalBasis(n, s, t);
  auto local = [&](const Vec3& v) { return Vec3{dot(v, s), dot(v, t), dot(v, n)}; };
  const Vec3 woL = local(wo);
  const double alpha = ProbeReflection::tableAlpha(lobes, lobe);
  core::Pcg32 rng(7, 11);
  double sum = 0, sumSq = 0;
  for (int i = 0; i < samples; ++i) {
    Vec3 h = materials::sampleWardHalfVector(rng.nextDouble(), rng.nextDouble(), alpha, alpha);
    double value = 0;
    if (auto wiL = materials::reflectAbout(woL, h)) {
      auto g = materials::wardGeometry(woL, *wiL, lobes.variant);
      if (g) {
        const double f = materials::wardIsotropicValue(*g, 1.0, alpha);
        const double pdf = materials::wardIsotropicPdf(*g, alpha);
        const Vec3 wi = s * wiL->x + t * wiL->y + n * wiL->z;
        if (pdf > 0) value = lum(lobes.fresnel(g->cosThetaD) * env.eval(wi)) * f * wiL->z / pdf;
      }
    }
    sum += value;
    sumSq += value * value;
  }
  const double mean = sum / samples;
  return {mean, std::sqrt(std::max(0.0, sumSq / samples - mean * mean) / samples)};
}

}  // namespace

TEST_CASE("the probe reflection table integrates each lobe as Monte Carlo does",
          "[renderer][probe-table]") {
  const EnvironmentLight env = venice();
  const materials::HazyGloss material = hazyGloss(0.2, 1.0 / 6);
  const materials::WardLobes& lobes = *material.wardLobes();
  REQUIRE(lobes.alpha.size() == 3);
  const Vec3 wo{0, 0, 1};
  ProbeReflection table(env, wo, lobes, /*cellsOnly=*/true);
  core::Pcg32 rng(3, 5);
  int checked = 0;
  for (int i = 0; i < 6; ++i) {
    // Normals between straight at the viewer and 70 degrees from it.
    const double theta = 1.22 * std::sqrt(rng.nextDouble()), phi = 2 * core::kPi * rng.nextDouble();
    const Vec3 n{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
    Rgb values[ProbeReflection::kMaxLobes];
    table.integrateAt(n, -1, values);
    for (int l = 0; l < 3; ++l) {
      auto [mean, error] = monteCarlo(env, lobes, l, n, wo, 400000);
      INFO("normal " << n.x << " " << n.y << " " << n.z << ", lobe " << l << ": table "
                     << lum(values[l]) << ", Monte Carlo " << mean << " +- " << error);
      REQUIRE(error < 0.02 * mean);
      CHECK(std::abs(lum(values[l]) - mean) < 4 * error + 1e-3 * mean);
      ++checked;
    }
  }
  CHECK(checked == 18);
}

TEST_CASE("the table's cells integrate as the finest cells of the probe do",
          "[renderer][probe-table]") {
  // The study's wide lobes, whose tables use cells coarser than the finest: the narrow lobe's
  // are the finest already.
  const EnvironmentLight env = venice();
  ProbeReflection table(env, normalize(Vec3{0.2, 0.1, 1}), wideLobes({0.0833, 0.1417, 0.2}), true);
  core::Pcg32 rng(9, 1);
  double worst = 0, worstLobe[3] = {0, 0, 0};
  for (int i = 0; i < 40; ++i) {
    const double theta = 1.3 * std::sqrt(rng.nextDouble()), phi = 2 * core::kPi * rng.nextDouble();
    Vec3 local{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
    Vec3 s, t;
    core::orthonormalBasis(table.viewDirection(), s, t);
    const Vec3 n = s * local.x + t * local.y + table.viewDirection() * local.z;
    Rgb coarse[ProbeReflection::kMaxLobes], fine[ProbeReflection::kMaxLobes];
    table.integrateAt(n, -1, coarse);
    table.integrateAt(n, 0, fine);
    for (int l = 0; l < 3; ++l)
      if (lum(fine[l]) > 0) {
        const double d = std::abs(lum(coarse[l]) / lum(fine[l]) - 1);
        worst = std::max(worst, d);
        worstLobe[l] = std::max(worstLobe[l], d);
      }
  }
  INFO("largest relative difference " << worst << " (alpha 0.0833: " << worstLobe[0]
                                      << ", 0.1417: " << worstLobe[1] << ", 0.2: " << worstLobe[2]
                                      << ")");
  CHECK(worst < 1.5e-3);
  CHECK(worst > 0);  // the levels differ: the comparison compares something
}

TEST_CASE("the control variate's integrand integrates to the table's interpolation",
          "[renderer][probe-table]") {
  // ∫ c_l(n; ω) dω = Σ_j w_j T_l(n_j) for a normal between nodes: the identity the renderer's
  // unbiasedness rests on, checked with the table's own cells at the finest level against a
  // quadrature of the integrand over the same cells.
  const EnvironmentLight env = venice();
  ProbeReflection table(env, Vec3{0, 0, 1}, wideLobes({0.0833, 0.1417, 0.2}));
  const Vec3 n = normalize(Vec3{0.31, -0.22, 0.9});
  ProbeReflection::Corners c;
  REQUIRE(table.cornersFacing(n, c));
  double weights = 0;
  for (double w : c.weight) weights += w;
  CHECK(weights == Approx(1));
  for (double w : c.weight) CHECK(w < 0.999);  // n lies between nodes
  Rgb expected[ProbeReflection::kMaxLobes];
  table.expectation(c, expected);
  // Quadrature of c_l over a fine grid of the sphere with the probe's bilinear radiance.
  const int w = 2 * env.width(), h = 2 * env.height();
  double sum[3] = {0, 0, 0};
  for (int y = 0; y < h; ++y) {
    const double omega = (2 * core::kPi / w) *
                         (std::cos(core::kPi * y / h) - std::cos(core::kPi * (y + 1) / h));
    for (int x = 0; x < w; ++x) {
      const double u = (x + 0.5) / w, v = (y + 0.5) / h;
      Rgb values[ProbeReflection::kMaxLobes];
      if (!table.integrand(c, EnvironmentLight::uvToDirection(u, v), values)) continue;
      for (int l = 0; l < 3; ++l) sum[l] += lum(values[l] * env.radianceAt(u, v)) * omega;
    }
  }
  for (int l = 0; l < 3; ++l) {
    INFO("lobe " << l);
    CHECK(sum[l] == Approx(lum(expected[l])).epsilon(3e-3));
  }
}

TEST_CASE("the integrand gives the nodes' lobe values summed in order to the bit",
          "[renderer][probe-table]") {
  // integrand() evaluates its four nodes side by side, in two SSE2 pairs or in one AVX2
  // register; both must give exactly what the scalar lobeValues() gives, node after node, for
  // both forms of the lobe, inside the lobes, in their tails, beyond their cut and below the
  // nodes' horizons. Without AVX2 here only the pairs are compared.
  if (!ProbeReflection::hasAvx2()) WARN("this processor has no AVX2: its version is not run");
  const EnvironmentLight env = smallVenice();
  for (auto variant : {materials::WardVariant::Original, materials::WardVariant::Balanced}) {
    materials::WardLobes lobes = wideLobes({0.0396, 0.1417, 0.06});
    lobes.variant = variant;
    const Vec3 wo = normalize(Vec3{0.2, -0.1, 1});
    ProbeReflection table(env, wo, lobes);
    core::Pcg32 rng(11);
    int compared = 0, lit = 0;
    for (int trial = 0; trial < 20000; ++trial) {
      const Vec3 n = normalize(wo * 0.6 + Vec3{rng.nextDouble() - 0.5, rng.nextDouble() - 0.5,
                                              rng.nextDouble() - 0.5});
      ProbeReflection::Corners c;
      if (!table.cornersFacing(n, c)) continue;
      // Half the directions near the mirror direction (inside the lobes), half anywhere.
      const Vec3 mirror = n * (2 * dot(n, wo)) - wo;
      const double spread = trial % 2 ? 0.15 : 2.0;
      const Vec3 omega = normalize(mirror + Vec3{rng.nextDouble() - 0.5, rng.nextDouble() - 0.5,
                                                 rng.nextDouble() - 0.5} *
                                                spread);
      const Vec3 hs = table.viewDirection() + omega;  // the table's wo, normalised again
      const Vec3 h = hs / length(hs);
      const double cd = std::max(0.0, dot(h, omega));
      double sum[3] = {0, 0, 0};
      bool any = false;
      for (int k = 0; k < 4; ++k) {
        double values[3];
        if (c.weight[k] == 0) continue;
        if (!table.lobeValues(table.nodeNormal(c.node[k]), omega, h, cd, values)) continue;
        any = true;
        for (int l = 0; l < 3; ++l) sum[l] += c.weight[k] * values[l];
      }
      ++compared;
      lit += any;
      for (auto lanes : {ProbeReflection::Lanes::Sse2, ProbeReflection::Lanes::Avx2}) {
        Rgb out[ProbeReflection::kMaxLobes];
        const bool got = table.integrand(c, omega, out, lanes);
        INFO("variant " << int(variant) << " trial " << trial << " lanes " << int(lanes));
        REQUIRE(got == any);
        if (!got) continue;
        const Rgb f = table.fresnel(cd);
        for (int l = 0; l < 3; ++l) {
          const Rgb expected = f * sum[l];
          INFO("lobe " << l);
          REQUIRE(out[l].x == expected.x);
          REQUIRE(out[l].y == expected.y);
          REQUIRE(out[l].z == expected.z);
        }
      }
    }
    CHECK(compared > 10000);
    CHECK(lit > compared / 4);        // inside the lobes
    CHECK(lit < compared - compared / 10);  // and beyond their cut
  }
}

TEST_CASE("materials that share a lobe share its table", "[renderer][probe-table]") {
  const EnvironmentLight env = smallVenice();
  ProbeReflection::clearCache();
  const materials::HazyGloss a = hazyGloss(0.2, 1.0 / 6), b = hazyGloss(0.2, 5.0 / 6),
                             c = hazyGloss(0.1417, 0.5);
  ProbeReflection ta(env, Vec3{0, 0, 1}, *a.wardLobes());
  CHECK(ProbeReflection::cachedTables() == 3);
  // The beauty image's lobes use their own roughness, the layers' central lobe the nearest of
  // 2^(j/16).
  CHECK(ta.tableAlpha(0) == a.params().alphaN);
  CHECK(ta.tableAlpha(1) == a.params().alphaW);
  CHECK(ta.tableAlpha(2) == Approx(a.decomposition().alphaC).epsilon(0.022));
  ProbeReflection tb(env, Vec3{0, 0, 1}, *b.wardLobes());
  // Same narrow and wide lobes: only a central lobe can be new.
  CHECK(ProbeReflection::cachedTables() <= 4);
  CHECK(&ta.table(0, 0) == &tb.table(0, 0));
  CHECK(&ta.table(1, 0) == &tb.table(1, 0));
  ProbeReflection tc(env, Vec3{0, 0, 1}, *c.wardLobes());
  CHECK(&ta.table(0, 0) == &tc.table(0, 0));
  CHECK(&ta.table(1, 0) != &tc.table(1, 0));
  // Another view direction is another table.
  ProbeReflection other(env, normalize(Vec3{0.3, 0, 1}), *a.wardLobes());
  CHECK(&ta.table(0, 0) != &other.table(0, 0));
  const int node = ta.resolution() * ta.resolution() / 2;
  CHECK(ta.table(0, node).x > 0);
}

TEST_CASE("a lobe's table has the same bits whichever material built it first",
          "[renderer][probe-table]") {
  // Lobes of one level are integrated in one sweep, as wide as the widest; the narrow lobe
  // must come out the same when its companions differ, or a stimulus's render would depend on
  // which stimulus a run (or a shard, or a job) rendered before it.
  const EnvironmentLight env = smallVenice();
  const materials::HazyGloss a = hazyGloss(0.2, 1.0 / 6), b = hazyGloss(0.1417, 0.5);
  const Vec3 wo = normalize(Vec3{0.3, 0.2, 1});
  ProbeReflection::clearCache();
  std::vector<Rgb> first;
  {
    ProbeReflection ta(env, wo, *a.wardLobes());
    for (int node = 0; node < ta.resolution() * ta.resolution(); ++node)
      first.push_back(ta.table(0, node));
  }
  ProbeReflection::clearCache();
  ProbeReflection tb(env, wo, *b.wardLobes());
  REQUIRE(tb.tableAlpha(0) == a.params().alphaN);
  REQUIRE(tb.resolution() * tb.resolution() == int(first.size()));
  int differ = 0;
  for (int node = 0; node < int(first.size()); ++node) {
    const Rgb& v = tb.table(0, node);
    differ += v.x != first[std::size_t(node)].x || v.y != first[std::size_t(node)].y ||
              v.z != first[std::size_t(node)].z;
  }
  CHECK(differ == 0);
}
