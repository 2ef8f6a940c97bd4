#include "analysis/csv.hpp"
#include "analysis/tidy_csv.hpp"
#include "core/error.hpp"
#include "simulated_study.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

using namespace apparatus::analysis;

namespace {

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void requireSame(const TidyData& a, const TidyData& b) {
  CHECK(a.protocolName == b.protocolName);
  CHECK(a.protocolHash == b.protocolHash);
  CHECK(a.question == b.question);
  CHECK(a.levelName == b.levelName);
  CHECK(a.sessions == b.sessions);
  CHECK(a.simulatedSessions == b.simulatedSessions);
  CHECK(a.observerModels == b.observerModels);
  REQUIRE(a.scales.size() == b.scales.size());
  for (std::size_t i = 0; i < a.scales.size(); ++i) {
    CHECK(a.scales[i].name == b.scales[i].name);
    CHECK(a.scales[i].left == b.scales[i].left);
    CHECK(a.scales[i].right == b.scales[i].right);
  }
  REQUIRE(a.stimuli.size() == b.stimuli.size());
  for (std::size_t i = 0; i < a.stimuli.size(); ++i) {
    CHECK(a.stimuli[i].id == b.stimuli[i].id);
    CHECK(a.stimuli[i].space == b.stimuli[i].space);
    CHECK(a.stimuli[i].numeric == b.stimuli[i].numeric);
    CHECK(a.stimuli[i].text == b.stimuli[i].text);
  }
  REQUIRE(a.ratings.size() == b.ratings.size());
  for (std::size_t i = 0; i < a.ratings.size(); ++i) {
    const auto &x = a.ratings[i], &y = b.ratings[i];
    bool equal = x.participant == y.participant && x.session == y.session && x.trial == y.trial &&
                 x.block == y.block && x.repetition == y.repetition &&
                 x.stimulusId == y.stimulusId && x.scale == y.scale && same(x.rating, y.rating) &&
                 same(x.rtMs, y.rtMs) && x.practice == y.practice;
    if (!equal) FAIL("rating row " << i << " differs");
  }
  REQUIRE(a.choices.size() == b.choices.size());
  for (std::size_t i = 0; i < a.choices.size(); ++i) {
    const auto &x = a.choices[i], &y = b.choices[i];
    bool equal = x.participant == y.participant && x.session == y.session && x.trial == y.trial &&
                 x.stimulusFirst == y.stimulusFirst && x.stimulusSecond == y.stimulusSecond &&
                 x.chosen == y.chosen && x.correct == y.correct && x.condition == y.condition &&
                 same(x.level, y.level) && same(x.rtMs, y.rtMs) && x.practice == y.practice &&
                 x.repetition == y.repetition && x.block == y.block;
    if (!equal) FAIL("choice row " << i << " differs");
  }
}

}  // namespace

TEST_CASE("CSV fields are quoted and parsed as RFC 4180 says", "[analysis][csv]") {
  CHECK(csvField("plain") == "plain");
  CHECK(csvField("a,b") == "\"a,b\"");
  CHECK(csvField("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(csvNumber(0.1) == "0.1");
  CHECK(csvNumber(1.0 / 3.0) == "0.3333333333333333");
  CHECK(std::stod(csvNumber(1.0 / 3.0)) == 1.0 / 3.0);
  CHECK(csvNumber(std::nan("")) == "n/a");
  CsvTable t = parseCsv("a,b,c\r\n1,\"x, \"\"y\"\"\",\"multi\nline\"\n,,\n", "t.csv");
  REQUIRE(t.rows.size() == 2);
  CHECK(t.rows[0][1] == "x, \"y\"");
  CHECK(t.rows[0][2] == "multi\nline");
  CHECK(t.rows[1] == std::vector<std::string>{"", "", ""});
  CHECK(parseCsv("a\n1", "t.csv").rows.size() == 1);  // no final line break
  try {
    parseCsv("a,b\n1,2\n3\n", "bad.csv");
    FAIL("no error");
  } catch (const apparatus::core::Error& e) {
    CHECK(e.code() == "csv.malformed");
    CHECK(e.location().line == 3);
  }
  CHECK_THROWS_AS(parseCsv("a,b\n\"open,2\n", "bad.csv"), apparatus::core::Error);
  CHECK_THROWS_AS(parseCsv("a,b\n\"x\"y,2\n", "bad.csv"), apparatus::core::Error);
  CHECK_THROWS_AS(csvParseNumber("1.5x", "f.csv", 0, "rating"), apparatus::core::Error);
  CHECK(std::isnan(csvParseNumber("n/a", "f.csv", 0, "rating")));
}

TEST_CASE("the tidy CSV export round-trips ratings and choices", "[analysis][csv]") {
  apparatus::test::SimulatedStudy study;
  study.participants = 3;
  TidyData data = study.generate();
  data.protocolHash = "abc123";
  data.sessions = 3;
  data.simulatedSessions = 2;
  data.observerModels = {"model-a"};
  data.scales[0].left = "matte, dull";             // a comma in a label
  data.stimuli[0].text["note"] = "a \"quoted\" note";
  data.ratings[5].rtMs = std::nan("");             // a missing value
  data.ratings[7].practice = true;
  data.levelName = "warp.alpha";
  data.question = "Which looks sharper?";
  for (int i = 0; i < 20; ++i) {
    ChoiceRow c;
    c.participant = "P0" + std::to_string(1 + i % 3);
    c.session = c.participant + "-2";
    c.trial = i;
    c.repetition = 1 + i / 10;
    c.stimulusFirst = data.stimuli[std::size_t(i % 5)].id;
    c.stimulusSecond = data.stimuli[std::size_t(5 + i % 7)].id;
    c.chosen = i % 2;
    c.correct = i % 3 == 0 ? -1 : i % 2;
    c.condition = i % 4 == 0 ? "" : "alpha=0.5";
    c.level = 0.1 * i;
    c.rtMs = 500 + i;
    data.choices.push_back(c);
  }
  TidyCsv out = tidyToCsv(data);
  // Every column is described in the sidecar.
  CsvTable table = parseCsv(out.csv, "x.csv");
  for (const auto& name : table.header) {
    INFO(name);
    CHECK(out.sidecar.contains(name));
  }
  CHECK(table.column("alpha_w") >= 0);
  CHECK(table.column("first.alpha_w") >= 0);
  CHECK(table.column("second.material.k_n") >= 0);
  CHECK(out.sidecar["rt_ms"]["Units"] == "ms");
  CHECK(out.sidecar["scale"]["Levels"]["glossy"] == "matte, dull (0) to glossy (1)");
  TidyData back = tidyFromCsv(out.csv, out.sidecar, "x.csv");
  requireSame(data, back);

  // Through files, as `apparatus export` writes them.
  apparatus::test::TempDir dir;
  writeTidyCsv(data, dir / "study.csv");
  CHECK(std::filesystem::exists(dir / "study.json"));
  requireSame(data, readTidyCsv(dir / "study.csv"));
  // A file that is not an export names itself in the error.
  std::ofstream(dir / "other.csv") << "x,y\n1,2\n";
  std::ofstream(dir / "other.json") << "{}";
  try {
    readTidyCsv(dir / "other.csv");
    FAIL("no error");
  } catch (const apparatus::core::Error& e) {
    CHECK(e.code() == "csv.not-tidy");
  }
}
