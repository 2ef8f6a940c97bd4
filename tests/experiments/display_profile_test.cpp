// Display profiles: parsing, validation errors with file:line:col, the response model and its
// inverse, and degrees of visual angle to pixels.
#include "experiments/display_profile.hpp"

#include "core/error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>

using namespace apparatus;
using experiments::DisplayProfile;
using experiments::ResponseModel;

namespace {

const std::string kData = std::string(APPARATUS_TEST_DATA) + "/display/";

// Parses `text` and returns the error it must raise.
core::Error parseError(const std::string& text) {
  try {
    experiments::parseDisplayProfile(text, "bad.yaml");
  } catch (const core::Error& e) {
    return e;
  }
  FAIL("the profile was accepted:\n" << text);
  throw std::logic_error("unreachable");
}

const std::string kValidHead =
    "display_profile: 1\n"
    "screen: {width_cm: 50, resolution: [1920, 1080]}\n";

}  // namespace

TEST_CASE("a gamma profile is read with every field", "[display][profile]") {
  DisplayProfile p = experiments::loadDisplayProfile(kData + "gamma-profile.yaml");
  CHECK(p.name == "test-lab-gamma");
  CHECK(p.measured);
  CHECK(p.screenWidthCm == 53.1);
  CHECK(p.resolutionX == 1920);
  CHECK(p.resolutionY == 1080);
  CHECK(p.refreshHz == 60);
  CHECK(p.whiteCdM2 == 110.5);
  CHECK(p.blackCdM2 == 0.4);
  CHECK(p.background == 0.5);
  CHECK(p.model == ResponseModel::Gamma);
  CHECK(p.gamma[0] == 2.2);
  CHECK(p.gamma[1] == 2.1);
  CHECK(p.gamma[2] == 2.3);
  // Inverse of n(c) = c^gamma, per channel.
  CHECK(p.encode(0, 0.2) == Approx(std::pow(0.2, 1 / 2.2)).epsilon(1e-12));
  CHECK(p.encode(2, 0.2) == Approx(std::pow(0.2, 1 / 2.3)).epsilon(1e-12));
  for (double v : {0.0, 0.01, 0.18, 0.5, 0.9, 1.0})
    for (int c = 0; c < 3; ++c) CHECK(p.response(c, p.encode(c, v)) == Approx(v).margin(1e-12));
}

TEST_CASE("degrees of visual angle become pixels through the screen geometry",
          "[display][profile]") {
  DisplayProfile p = experiments::loadDisplayProfile(kData + "gamma-profile.yaml");
  // 10 deg at 57 cm: 2 * 57 * tan(5 deg) = 9.9742 cm; 1920 px / 53.1 cm = 36.158 px/cm: 360.63 px.
  const double expected = 2 * 57 * std::tan(5 * std::numbers::pi / 180) * 1920 / 53.1;
  CHECK(p.degreesToPixels(10) == Approx(expected).epsilon(1e-12));
  CHECK(p.degreesToPixels(10) == Approx(360.63).margin(0.01));
  // Twice the distance, about twice the size for small angles; an explicit distance wins.
  CHECK(p.degreesToPixels(1, 114) == Approx(2 * p.degreesToPixels(1, 57)).epsilon(1e-4));
  CHECK(p.degreesToPixels(0) == 0);
}

TEST_CASE("a measured lookup table is inverted exactly at its measurements", "[display][profile]") {
  DisplayProfile p = experiments::loadDisplayProfile(kData + "lut-profile.yaml");
  CHECK(p.model == ResponseModel::Lut);
  REQUIRE(p.lut[0].code.size() == 9);
  // Normalised luminance at code 128: (26.0 - 0.3) / (120 - 0.3).
  const double n128 = (26.0 - 0.3) / (120.0 - 0.3);
  for (int c = 0; c < 3; ++c) {
    CHECK(p.response(c, 128.0 / 255) == Approx(n128).epsilon(1e-12));
    CHECK(p.encode(c, n128) * 255 == Approx(128).epsilon(1e-12));
    CHECK(p.encode(c, 0) == 0);
    CHECK(p.encode(c, 1) == Approx(1));
  }
  // Between measurements the inverse is linear in luminance: halfway between codes 64 and 96.
  const double n64 = (6.2 - 0.3) / 119.7, n96 = (14.1 - 0.3) / 119.7;
  CHECK(p.encode(1, (n64 + n96) / 2) * 255 == Approx(80).epsilon(1e-12));
  // The shader's table samples v = u^2 for u uniform: entry 512 of 1025 is v = 0.25.
  std::vector<float> table = p.inverseTable(0, 1025);
  CHECK(table[512] == Approx(p.encode(0, 0.25)).epsilon(1e-6));
}

TEST_CASE("the built-in default is a nominal sRGB screen", "[display][profile]") {
  DisplayProfile p = experiments::defaultDisplayProfile();
  CHECK_FALSE(p.measured);
  CHECK(p.model == ResponseModel::Srgb);
  CHECK(p.encode(0, 0.0031308) == Approx(0.04045).margin(1e-6));
  CHECK(p.encode(1, 0.5) == Approx(0.7353569).margin(1e-6));
  nlohmann::json j = experiments::toJson(p);
  CHECK(j["response"]["model"] == "srgb");
  CHECK(j["screen"]["resolution"][0] == 1920);
}

TEST_CASE("an invalid profile file is refused with its file, line and reason",
          "[display][profile]") {
  const std::string file = kData + "invalid-nonmonotonic.yaml";
  try {
    experiments::loadDisplayProfile(file);
    FAIL("the non-monotonic table was accepted");
  } catch (const core::Error& e) {
    CHECK(e.code() == "display-profile.not-monotonic");
    CHECK(e.location().file == file);
    CHECK(e.location().line == 15);
    CHECK(e.location().column == 7);
    CHECK_THAT(e.format(), Catch::Contains("invalid-nonmonotonic.yaml:15:7: error:"));
    CHECK_THAT(e.message(), Catch::Contains("response.gray[5] = 25"));
    CHECK_FALSE(e.hint().empty());
  }
}

TEST_CASE("profile mistakes name their line and what to change", "[display][profile]") {
  SECTION("unknown key, with a suggestion") {
    core::Error e = parseError(kValidHead + "white_cd_m3: 100\nresponse: {model: srgb}\n");
    CHECK(e.code() == "display-profile.unknown-key");
    CHECK(e.location().line == 3);
    CHECK(e.location().column == 1);
    CHECK_THAT(e.hint(), Catch::Contains("white_cd_m2"));
  }
  SECTION("a key that is no name (a tag on an empty key)") {
    core::Error e = parseError(
        "display_profile: 1\nscreen: {width_cm: 59.8, !esolution: [2560, 1440]}\n"
        "response: {model: srgb}\n");
    CHECK(e.code() == "display-profile.type");
    CHECK(e.location().line == 2);
    CHECK_THAT(e.message(), Catch::Contains("in 'screen'"));
    CHECK_THAT(e.hint(), Catch::Contains("resolution"));
  }
  SECTION("gamma out of range") {
    core::Error e = parseError(kValidHead + "response:\n  model: gamma\n  gamma: [2.2, 9, 2.2]\n");
    CHECK(e.code() == "display-profile.range");
    CHECK(e.location().line == 5);
    CHECK_THAT(e.message(), Catch::Contains("response.gamma[1]"));
  }
  SECTION("missing screen") {
    core::Error e = parseError("display_profile: 1\nresponse: {model: srgb}\n");
    CHECK(e.code() == "display-profile.missing-key");
    CHECK_THAT(e.message(), Catch::Contains("screen"));
  }
  SECTION("negative width") {
    core::Error e = parseError(
        "display_profile: 1\nscreen: {width_cm: -3, resolution: [10, 10]}\n"
        "response: {model: srgb}\n");
    CHECK(e.code() == "display-profile.range");
    CHECK(e.location().line == 2);
    CHECK(e.location().column == 20);
  }
  SECTION("a table that does not reach white") {
    core::Error e = parseError(kValidHead +
                               "response:\n  model: lut\n  code: [0, 128, 200]\n"
                               "  gray: [0.1, 20, 90]\n");
    CHECK(e.code() == "display-profile.range");
    CHECK(e.location().line == 5);
    CHECK_THAT(e.message(), Catch::Contains("end at 255"));
  }
  SECTION("lists of different lengths") {
    core::Error e = parseError(kValidHead +
                               "response:\n  model: lut\n  code: [0, 128, 255]\n"
                               "  red: [0.1, 20, 90]\n  green: [0.1, 20]\n  blue: [0.1, 5, 9]\n");
    CHECK(e.code() == "display-profile.length");
    CHECK(e.location().line == 7);
  }
  SECTION("a YAML syntax error") {
    core::Error e = parseError(kValidHead + "response: {model: gamma, gamma: [2.2\n");
    CHECK(e.code() == "display-profile.syntax");
    CHECK(e.location().line >= 3);
  }
  SECTION("a newer format") {
    core::Error e = parseError("display_profile: 2\n");
    CHECK(e.code() == "display-profile.version");
    CHECK(e.location().line == 1);
  }
  SECTION("a text where a number belongs") {
    core::Error e = parseError(kValidHead + "background: grey\nresponse: {model: srgb}\n");
    CHECK(e.code() == "display-profile.type");
    CHECK(e.location().line == 3);
    CHECK_THAT(e.message(), Catch::Contains("'grey'"));
  }
  SECTION("a missing file") {
    CHECK_THROWS_AS(experiments::loadDisplayProfile(kData + "no-such-profile.yaml"), core::Error);
  }
}
