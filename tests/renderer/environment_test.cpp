// Light probes: direction mapping, clamping, and importance sampling checked against its pdf.
#include "renderer/environment.hpp"
#include "chi_square.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "renderer/cpu_features.hpp"
#include "renderer/distribution.hpp"
#include "renderer/procedural_environment.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <memory>
#include <tuple>

using namespace apparatus;
using namespace apparatus::renderer;
using core::Vec3;

namespace {

// A probe with structure at every scale: a smooth gradient, a small bright light, a black
// band (which the sampler must never pick) and a few negative pixels.
core::Image structuredProbe(int w, int h) {
  core::Image image(w, h, {"R", "G", "B"});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = 0.2 + 0.8 * x / double(w) + 0.5 * y / double(h);
      if (y >= h / 2 && y < h / 2 + 3) v = 0;  // black band below the horizon
      if (std::abs(x - w / 4) <= 1 && std::abs(y - h / 4) <= 1) v = 200;
      image.at(0, x, y) = float(v);
      image.at(1, x, y) = float(v * 0.5);
      image.at(2, x, y) = float(v * 0.25);
    }
  image.at(0, 3, 3) = -0.01f;
  image.at(2, 5, 3) = -0.02f;
  return image;
}

}  // namespace

TEST_CASE("equirectangular mapping round-trips and puts the image centre behind the object",
          "[renderer][environment]") {
  core::Pcg32 rng(5);
  for (int i = 0; i < 1000; ++i) {
    double u = rng.nextDouble(), v = 0.001 + 0.998 * rng.nextDouble();
    Vec3 d = EnvironmentLight::uvToDirection(u, v);
    CHECK(length(d) == Approx(1.0));
    double u2, v2;
    EnvironmentLight::directionToUv(d, u2, v2);
    CHECK(u2 == Approx(u).margin(1e-9));
    CHECK(v2 == Approx(v).margin(1e-9));
  }
  Vec3 centre = EnvironmentLight::uvToDirection(0.5, 0.5);
  CHECK(centre.z == Approx(-1.0));
  CHECK(EnvironmentLight::uvToDirection(0.3, 0.0).y == Approx(1.0));
  CHECK(EnvironmentLight::uvToDirection(0.75, 0.5).x == Approx(1.0));  // right of centre: +x
}

TEST_CASE("negative probe pixels are clamped to zero and counted", "[renderer][environment]") {
  EnvironmentLight env(structuredProbe(64, 32), 2.0);
  CHECK(env.clampedPixels() == 2);
  // Intensity scales radiance: pixel (10, 20) has value v, the lookup at its centre is 2 v.
  Vec3 d = EnvironmentLight::uvToDirection((10 + 0.5) / 64, (20 + 0.5) / 32);
  double v = 0.2 + 0.8 * 10 / 64.0 + 0.5 * 20 / 32.0;
  CHECK(env.eval(d).x == Approx(2 * v).epsilon(1e-6));
  CHECK(env.eval(d).y == Approx(v).epsilon(1e-6));
}

TEST_CASE("the shipped Venice probe loads with its negative pixels clamped",
          "[renderer][environment]") {
  EnvironmentLight env =
      EnvironmentLight::load(std::string(APPARATUS_SOURCE_DIR) + "/assets/envmaps/venice.exr", 1.0);
  CHECK(env.width() == 512);
  CHECK(env.height() == 256);
  CHECK(env.clampedPixels() == 233);
  CHECK(env.canSample());
}

TEST_CASE("a missing or unreadable light probe is an error naming the file",
          "[renderer][environment]") {
  test::TempDir dir;
  for (std::string name : {"nothere.exr", "junk.exr"}) {
    if (name == "junk.exr") {
      std::FILE* f = std::fopen((dir / name).c_str(), "wb");
      std::fputs("not an image", f);
      std::fclose(f);
    }
    try {
      EnvironmentLight::load(dir / name, 1.0);
      FAIL("no error");
    } catch (const core::Error& e) {
      CHECK(e.code() == "renderer.environment");
      CHECK(e.location().file == dir / name);
      CHECK(e.format().find(name) != std::string::npos);
    }
  }
}

TEST_CASE("1D distribution samples follow its pdf (chi-square)", "[renderer][environment]") {
  std::vector<double> values = {0, 1, 3, 0, 0, 7, 2, 0.5};
  Distribution1D d(values);
  CHECK(d.integral() == Approx(13.5 / 8));
  std::vector<double> observed(values.size()), expected(values.size());
  core::Pcg32 rng(3);
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    auto s = d.sample(rng.nextDouble());
    REQUIRE(values[s.index] > 0);
    CHECK(s.pdf == Approx(d.pdf(s.x)));
    observed[std::size_t(s.x * values.size())] += 1;
  }
  for (std::size_t i = 0; i < values.size(); ++i) expected[i] = n * values[i] / 13.5;
  auto r = test::chiSquare(observed, expected);
  CAPTURE(r.statistic, r.degreesOfFreedom);
  CHECK(r.pValue > 0.001);
}

TEST_CASE("1D distribution search finds the cell a scan of the CDF finds",
          "[renderer][environment]") {
  // The search counts its way through short stretches of the CDF and halves long ones; both
  // must land where a plain scan does: the first cell whose upper CDF entry is above u (its
  // empty cells, repeated entries, skipped). Tables with empty runs of every length, a spike
  // that owns most of [0, 1), and the smallest sizes; u at random, at every CDF entry and
  // just below and above it.
  core::Pcg32 rng(11);
  std::vector<std::vector<double>> tables = {{1}, {0, 2}, {3, 0}, {1, 1, 1}, {0, 0, 0, 5, 0}};
  for (int t = 0; t < 40; ++t) {
    std::vector<double> v(std::size_t(1 + rng.nextU32() % 300));
    for (double& x : v) {
      const double r = rng.nextDouble();
      x = r < 0.4 ? 0.0 : r < 0.98 ? rng.nextDouble() : 1e3 * rng.nextDouble();
    }
    v[rng.nextU32() % v.size()] += 0.5;  // a positive integral
    tables.push_back(v);
  }
  std::size_t checked = 0, longSpans = 0;
  for (const auto& values : tables) {
    const std::size_t n = values.size();
    std::vector<float> cdf(Distribution1D::cdfEntries(n));
    std::vector<std::uint32_t> guide(Distribution1D::guideEntries(n));
    Distribution1D::buildTable(values, cdf.data(), guide.data());
    const CdfTable table = CdfTable::over(cdf.data(), guide.data(), n);
    for (std::size_t j = 0; j + 1 < n; ++j) longSpans += guide[j + 1] + 1 - guide[j] > 4;
    std::vector<double> us;
    for (int k = 0; k < 2000; ++k) us.push_back(rng.nextDouble());
    for (float c : std::span(cdf).first(n + 1)) {  // the entries, not the padding after them
      us.push_back(c);
      us.push_back(std::nextafter(double(c), 0.0));
      us.push_back(std::nextafter(double(c), 1.0));
    }
    for (double u : us) {
      if (!(u >= 0 && u < 1)) continue;
      std::size_t scan = 0;
      while (scan + 1 < n && cdf[scan + 1] <= u) ++scan;
      const auto s = Distribution1D::sampleTable(table, u);
      CAPTURE(n, u, scan);
      REQUIRE(s.index == scan);
      REQUIRE(values[s.index] > 0);
      ++checked;
    }
  }
  CHECK(checked > 80000);
  CHECK(longSpans > 0);  // the halving path is reached too, not only the counting one
}

namespace {

bool sameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Uniform pairs, then the corners of the unit square and numbers just inside them.
std::vector<std::pair<double, double>> testPairs(core::Pcg32& rng, int count) {
  std::vector<std::pair<double, double>> pairs;
  for (int k = 0; k < count; ++k) pairs.emplace_back(rng.nextDouble(), rng.nextDouble());
  const double edges[] = {0.0, 0x1p-40, 0.5, std::nextafter(1.0, 0.0)};
  for (double a : edges)
    for (double b : edges) pairs.emplace_back(a, b);
  return pairs;
}

}  // namespace

TEST_CASE("four 2D samples side by side are the samples drawn one at a time to the bit",
          "[renderer][environment]") {
  // Power-of-two and other sizes (their x is a product by 1/n or a quotient); rows of spikes
  // among long empty runs, so that both the counted search and the halving one are reached in
  // the vector lanes.
  INFO("AVX2: " << cpuHasAvx2());
  core::Pcg32 rng(23);
  for (auto [w, h] : {std::pair{64, 32}, std::pair{90, 45}, std::pair{512, 256}, std::pair{7, 3}}) {
    std::vector<double> values(std::size_t(w) * std::size_t(h));
    for (double& x : values) {
      const double r = rng.nextDouble();
      x = r < 0.5 ? 0.0 : r < 0.97 ? rng.nextDouble() : 1e3 * rng.nextDouble();
    }
    values[rng.nextU32() % values.size()] += 1;
    const Distribution2D dist(values, std::size_t(w), std::size_t(h));
    // Which conditional searches halve a stretch: rebuilt from the same values.
    std::vector<std::vector<std::uint32_t>> guides(static_cast<std::size_t>(h));
    for (int v = 0; v < h; ++v) {
      std::vector<float> cdf(Distribution1D::cdfEntries(std::size_t(w)));
      guides[std::size_t(v)].resize(Distribution1D::guideEntries(std::size_t(w)));
      Distribution1D::buildTable(std::span(values).subspan(std::size_t(v * w), std::size_t(w)),
                                 cdf.data(), guides[std::size_t(v)].data());
    }
    const auto pairs = testPairs(rng, 4000);
    std::size_t halved = 0;
    for (std::size_t k = 0; k + 4 <= pairs.size(); k += 4) {
      double u1[4], u2[4];
      for (int l = 0; l < 4; ++l) std::tie(u1[l], u2[l]) = pairs[k + std::size_t(l)];
      Distribution2D::Sample four[4];
      dist.sampleFour(u1, u2, four);
      for (int l = 0; l < 4; ++l) {
        const auto one = dist.sample(u1[l], u2[l]);
        CAPTURE(w, h, u1[l], u2[l]);
        REQUIRE(sameBits(four[l].u, one.u));
        REQUIRE(sameBits(four[l].v, one.v));
        REQUIRE(sameBits(four[l].pdf, one.pdf));
        const auto& g = guides[std::min(std::size_t(one.v * h), std::size_t(h - 1))];
        const auto j = std::min(std::size_t(u1[l] * w), std::size_t(w - 1));
        halved += std::min<std::uint32_t>(g[j + 1] + 1, std::uint32_t(w - 1)) - g[j] > 4;
      }
    }
    if (w >= 64) CHECK(halved > 0);
  }
}

TEST_CASE("light samples drawn four at a time are the samples drawn one at a time to the bit",
          "[renderer][environment]") {
  // The shipped probe, a structured one of another size (with a black band: directions that
  // have no sample), and a count that leaves a short last group.
  INFO("AVX2: " << cpuHasAvx2());
  core::Pcg32 rng(29);
  std::vector<EnvironmentLight> probes;
  probes.push_back(EnvironmentLight::load(
      std::string(APPARATUS_SOURCE_DIR) + "/assets/envmaps/venice.exr", 1.0));
  probes.emplace_back(structuredProbe(96, 40), 1.5);
  for (const EnvironmentLight& env : probes) {
    const auto pairs = testPairs(rng, 20003);
    std::vector<double> u1, u2;
    for (auto [a, b] : pairs) {
      u1.push_back(a);
      u2.push_back(b);
    }
    std::vector<EnvironmentLight::DirectionSample> out(pairs.size());
    std::unique_ptr<bool[]> ok(new bool[pairs.size()]);
    env.sampleDirections(u1.data(), u2.data(), pairs.size(), out.data(), ok.get());
    std::size_t none = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto one = env.sampleDirection(u1[k], u2[k]);
      CAPTURE(env.width(), u1[k], u2[k]);
      REQUIRE(ok[k] == one.has_value());
      if (!one) {
        ++none;
        continue;
      }
      REQUIRE(sameBits(out[k].dir.x, one->dir.x));
      REQUIRE(sameBits(out[k].dir.y, one->dir.y));
      REQUIRE(sameBits(out[k].dir.z, one->dir.z));
      REQUIRE(sameBits(out[k].pdf, one->pdf));
      REQUIRE(sameBits(out[k].u, one->u));
      REQUIRE(sameBits(out[k].v, one->v));
    }
    CHECK(none < pairs.size() / 100);
  }
}

TEST_CASE("environment sampling matches its pdf (chi-square) and the pdf integrates to one",
          "[renderer][environment]") {
  const int w = 64, h = 32;
  EnvironmentLight env(structuredProbe(w, h), 1.0);
  REQUIRE(env.canSample());

  // Bins: 32 x 16 cells of the (u, v) square, each 2 x 2 probe pixels. The expected mass of a
  // bin is the integral of pdf(direction) over its solid angle, by a midpoint rule aligned with
  // the pixels (exact for a pdf that is constant per pixel in (u, v)).
  const int bu = 32, bv = 16, sub = 4;
  std::vector<double> expected(bu * bv), observed(bu * bv);
  double total = 0;
  for (int j = 0; j < bv; ++j)
    for (int i = 0; i < bu; ++i) {
      double mass = 0;
      for (int sj = 0; sj < sub * (h / bv); ++sj)
        for (int si = 0; si < sub * (w / bu); ++si) {
          double u = (i + (si + 0.5) / (sub * (w / bu))) / bu;
          double v = (j + (sj + 0.5) / (sub * (h / bv))) / bv;
          double sinTheta = std::sin(core::kPi * v);
          double dOmega =
              2 * core::kPi * core::kPi * sinTheta / (bu * bv * sub * sub * (w / bu) * (h / bv));
          mass += env.pdf(EnvironmentLight::uvToDirection(u, v)) * dOmega;
        }
      expected[j * bu + i] = mass;
      total += mass;
    }
  CHECK(total == Approx(1.0).epsilon(1e-3));

  const int n = 400000;
  core::Pcg32 rng(17);
  int mismatches = 0;
  for (int k = 0; k < n; ++k) {
    auto s = env.sample(rng.nextDouble(), rng.nextDouble());
    REQUIRE(s);
    double u, v;
    EnvironmentLight::directionToUv(s->dir, u, v);
    int i = std::min(bu - 1, int(u * bu)), j = std::min(bv - 1, int(v * bv));
    observed[j * bu + i] += 1;
    double p = env.pdf(s->dir);
    if (std::abs(p - s->pdf) > 1e-6 * p) ++mismatches;
    if (k < 2000) {
      Rgb e = env.eval(s->dir);
      CHECK(s->radiance.x == Approx(e.x));
    }
  }
  CHECK(mismatches == 0);
  for (double& e : expected) e *= n;
  auto r = test::chiSquare(observed, expected);
  CAPTURE(r.statistic, r.degreesOfFreedom);
  CHECK(r.pValue > 0.001);
}

TEST_CASE("procedural probes are positive, finite and sampleable", "[renderer][environment]") {
  for (auto preset :
       {EnvironmentPreset::Studio, EnvironmentPreset::Sky, EnvironmentPreset::Uniform}) {
    core::Image image = makeProceduralEnvironment(preset, 256);
    EnvironmentLight env(image, 1.0);
    CHECK(env.clampedPixels() == 0);
    CHECK(env.canSample());
    CHECK(parseEnvironmentPreset(presetName(preset)) == preset);
  }
  EnvironmentLight uniform(makeProceduralEnvironment(EnvironmentPreset::Uniform, 64), 1.0);
  CHECK(uniform.meanRadiance().x == Approx(1.0));
  // The studio's key light is brighter than its walls.
  EnvironmentLight studio(makeProceduralEnvironment(EnvironmentPreset::Studio, 512), 1.0);
  double el = 35 * core::kPi / 180, az = -45 * core::kPi / 180;
  Vec3 key{std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
  CHECK(studio.eval(key).x > 5.0);
  CHECK(studio.eval({0, -1, 0}).x < 0.1);
}
