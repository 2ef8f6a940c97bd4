// Scratch profiles: analytic shapes, measured CSV polylines and their errors, shape hashes.
#include "materials/scratch_profile.hpp"

#include "core/error.hpp"
#include "core/file_io.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus;
using namespace apparatus::materials;

namespace {

void checkNormalised(const ScratchProfile& p) {
  REQUIRE(p.x.size() == p.z.size());
  REQUIRE(p.x.size() >= 2);
  CHECK(p.x.front() == -0.5);
  CHECK(p.x.back() == 0.5);
  CHECK(p.z.front() == 0);
  CHECK(p.z.back() == 0);
  for (std::size_t i = 0; i + 1 < p.x.size(); ++i) REQUIRE(p.x[i + 1] > p.x[i]);
  for (double z : p.z) REQUIRE(z <= 0);
}

}  // namespace

TEST_CASE("analytic scratch profiles have the requested width and depth", "[scratch]") {
  auto v = vGrooveProfile(20, 5);
  checkNormalised(v);
  CHECK(v.depthUm() == Approx(5));
  CHECK(v.z[1] == Approx(-0.25));

  // A 90-degree V-groove is half as deep as it is wide.
  CHECK(vGrooveDepthForOpening(20, 90) == Approx(10));
  CHECK(vGrooveDepthForOpening(20, 60) == Approx(10 * std::sqrt(3.0)));
  CHECK_THROWS_AS(vGrooveDepthForOpening(20, 5), core::Error);

  auto r = roundedProfile(20, 5);
  checkNormalised(r);
  CHECK(r.depthUm() == Approx(5).epsilon(1e-9));
  // Every point lies on the circle through the edges and the bottom.
  const double d = 0.25, radius = (0.25 + d * d) / (2 * d);
  for (std::size_t i = 0; i < r.x.size(); ++i)
    CHECK(std::hypot(r.x[i], r.z[i] - (radius - d)) == Approx(radius).epsilon(1e-9));
  CHECK_THROWS_AS(roundedProfile(20, 11), core::Error);  // deeper than a half circle

  auto g = gaussianProfile(20, 6);
  checkNormalised(g);
  CHECK(g.depthUm() == Approx(6).epsilon(1e-9));

  auto f = flatProfile(20);
  checkNormalised(f);
  CHECK(f.depthUm() == 0);

  CHECK_THROWS_AS(vGrooveProfile(0, 5), core::Error);
  CHECK_THROWS_AS(vGrooveProfile(20, -1), core::Error);
}

TEST_CASE("a profile's hash depends on its shape, not its size", "[scratch]") {
  CHECK(profileShapeHash(vGrooveProfile(20, 5)) == profileShapeHash(vGrooveProfile(40, 10)));
  CHECK(profileShapeHash(vGrooveProfile(20, 5)) != profileShapeHash(vGrooveProfile(20, 6)));
  CHECK(profileShapeHash(vGrooveProfile(20, 5)) != profileShapeHash(roundedProfile(20, 5)));
}

TEST_CASE("measured profiles are read from CSV and levelled", "[scratch]") {
  test::TempDir dir("apparatus-scratch");
  const std::string good = dir / "profile.csv";
  core::writeFileAtomic(good,
                        "# a tilted groove, 30 um wide\n"
                        "x_um, z_um\n"
                        "0, 1\n"
                        "10, -4\n"
                        "15; -5.5\n"
                        "20\t-3\n"
                        "30 4\n");
  ScratchProfile p = loadMeasuredProfile(good);
  checkNormalised(p);
  CHECK(p.widthUm == Approx(30));
  // The line through the ends (z = 1 at 0, z = 4 at 30) is removed: at x = 15 the level is 2.5.
  CHECK(p.z[2] * 30 == Approx(-5.5 - 2.5));
  CHECK(p.name == "measured profile.csv");

  auto expectError = [&](const std::string& text, int line, const std::string& fragment) {
    const std::string bad = dir / "bad.csv";
    core::writeFileAtomic(bad, text);
    try {
      loadMeasuredProfile(bad);
      FAIL("no error for: " << text);
    } catch (const core::Error& e) {
      CHECK(e.code() == "profile.bad-file");
      CHECK(e.location().file == bad);
      CHECK(e.location().line == line);
      CHECK_THAT(e.message(), Catch::Contains(fragment));
    }
  };
  expectError("0,0\n10,-2\n5,-1\n20,0\n", 3, "does not increase");
  expectError("0,0\n10,-2,7\n20,0\n", 2, "expected 2 numbers");
  expectError("x,z\n0,0\nten,-2\n20,0\n", 3, "not a pair of numbers");
  expectError("0,0\n20,0\n", 0, "at least 3 points");
  expectError("0,0\n10,1\n20,0\n", 0, "no point below");
  CHECK_THROWS_AS(loadMeasuredProfile(dir / "missing.csv"), core::Error);
}
