#include "protocols/stimulus_spec.hpp"
#include "protocol_test_support.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sstream>

using namespace apparatus;
using apparatus::test::runApparatus;
using apparatus::test::sourcePath;

namespace {
std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}
}  // namespace

TEST_CASE("apparatus validate: exit 0 for valid files, 1 with located errors on stderr",
          "[protocols][cli]") {
  auto ok = runApparatus({"validate", sourcePath("protocols/hazy-gloss-rating.yaml"),
                          sourcePath("protocols/warp-sharpness-2afc.yaml"),
                          sourcePath("protocols/scratched-metal-rating.yaml")});
  CHECK(ok.exitCode == 0);
  CHECK(ok.err.empty());
  CHECK(lines(ok.out).size() == 3);
  CHECK(ok.out.find("hazy-gloss-rating.yaml: ok (25 stimuli") != std::string::npos);

  std::string bad = std::string(APPARATUS_TEST_DATA) + "/protocols/bad/unknown-key-material.yaml";
  auto fail = runApparatus({"validate", sourcePath("protocols/hazy-gloss-rating.yaml"), bad});
  CHECK(fail.exitCode == 1);
  CHECK(fail.err.find(bad + ":9:5: error: unknown key 'alpha_ww' in stimuli.material "
                            "[protocol.unknown-key]\n  hint: did you mean 'alpha_w'?") !=
        std::string::npos);
  CHECK(fail.err.find("1 of 2 files have problems") != std::string::npos);

  auto missing = runApparatus({"validate", "/nonexistent/protocol.yaml"});
  CHECK(missing.exitCode == 1);
  CHECK(missing.err.find("/nonexistent/protocol.yaml: error: no such protocol file") !=
        std::string::npos);
}

TEST_CASE("apparatus expand: one row per stimulus, id first", "[protocols][cli]") {
  std::string file = sourcePath("protocols/hazy-gloss-rating.yaml");
  auto csv = runApparatus({"expand", file, "--format", "csv"});
  REQUIRE(csv.exitCode == 0);
  std::vector<std::string> rows = lines(csv.out);
  REQUIRE(rows.size() == 26);
  CHECK(rows[0].rfind("stimulus_id,alpha_w,ratio_n,k_total,seed,", 0) == 0);
  CHECK(rows[0].find(",material.k_n,") != std::string::npos);
  auto stimuli = protocols::expand(protocols::load(file, test::testOptions()));
  for (std::size_t i = 0; i < stimuli.size(); ++i)
    CHECK(rows[i + 1].rfind(stimuli[i].id + ",", 0) == 0);

  auto json = runApparatus({"expand", file, "--format", "json"});
  REQUIRE(json.exitCode == 0);
  auto doc = nlohmann::json::parse(json.out);
  CHECK(doc["protocol"] == "hazy-gloss-rating");
  REQUIRE(doc["stimuli"].size() == 25);
  CHECK(doc["stimuli"][24]["stimulus_id"] == stimuli[24].id);
  CHECK(doc["stimuli"][24]["stimulus"]["material"]["alpha_w"] == 0.2);

  std::string bad = std::string(APPARATUS_TEST_DATA) + "/protocols/bad/path-escape.yaml";
  auto refused = runApparatus({"expand", bad});
  CHECK(refused.exitCode == 1);
  CHECK(refused.err.find("protocol.path-outside") != std::string::npos);
  CHECK(refused.out.empty());
}
