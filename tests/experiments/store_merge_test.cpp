// merge-db (experiments/store_merge.hpp): studies run on several machines combine into one
// database whose analysis equals that of one machine that ran every participant; mismatched
// protocols, stimulus sets and conflicting participants are refused and nothing is written.
#include "experiments/store_merge.hpp"
#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/sha256.hpp"
#include "experiments/sqlite.hpp"
#include "experiments/store.hpp"
#include "stimulus_set_fixture.hpp"
#include "support/run_command.hpp"
#include "support/test_protocols.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace apparatus;
namespace fs = std::filesystem;

namespace {

const std::string kScales =
    "    - {name: glossy, left: matte, right: glossy}\n"
    "    - {name: hazy, left: not hazy, right: hazy}\n";
const std::string kProtocol = test::sphereRatingProtocol("merge-test", 5, 2, kScales);

const char* kModel = R"(observer: 1
name: merge-observer
ratings:
  noise: 0.08
  scales:
    glossy: {intercept: 0.3, weights: {alpha_w: 1.5}}
    hazy: {intercept: 0.2, weights: {ratio_n: 0.8}}
)";

struct Study {
  test::TempDir dir{"apparatus-merge-db"};
  std::string protocol, set, model;
  explicit Study(const std::string& yaml = kProtocol) {
    test::writeProtocolAndSet(dir.path(), yaml);
    protocol = dir / "protocol.yaml";
    set = dir / "set";
    model = dir / "observer.yaml";
    std::ofstream(model) << kModel;
  }
  // N simulated participants PREFIX01..PREFIXNN into DB (created when missing).
  void run(const std::string& db, const std::string& prefix, int n,
           const std::string& stimuli = "") const {
    auto r = test::runApparatus({"run", protocol, "--stimuli", stimuli.empty() ? set : stimuli,
                                 "--db", db, "--observer", model, "--participant", prefix,
                                 "--participants", std::to_string(n)});
    INFO(r.out << r.err);
    REQUIRE(r.exitCode == 0);
  }
};

// Every file `apparatus analyze --no-figures` writes, except the line naming the source file.
std::map<std::string, std::string> analysisOf(const std::string& db, const std::string& out) {
  auto r = test::runApparatus({"analyze", db, "-o", out, "--no-figures"});
  INFO(r.out << r.err);
  REQUIRE(r.exitCode == 0);
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (!e.is_regular_file()) continue;
    std::istringstream in(core::readFile(e.path()));
    std::string text, line;
    while (std::getline(in, line))
      if (line.find("source: ") == std::string::npos) text += line + "\n";
    files[fs::relative(e.path(), out).string()] = text;
  }
  return files;
}

// (participant, trial, scale) -> rating value, over every session of the database.
std::map<std::string, double> ratingsOf(const std::string& db) {
  experiments::Store::Options options;
  options.readOnly = true;
  auto store = experiments::Store::open(db, options);
  std::map<std::string, double> out;
  for (const auto& s : store.sessions())
    for (const auto& r : store.responses(s.id))
      out[fmt::format("{}/{}/{}", s.participant, r.trialIndex, r.scale)] = r.value.value_or(-1);
  return out;
}

std::string errorCode(const fs::path& out, const std::vector<fs::path>& inputs) {
  try {
    experiments::mergeStores(out, inputs);
  } catch (const core::Error& e) {
    return e.code();
  }
  return "no error";
}

}  // namespace

TEST_CASE("merge-db: two machines' databases analyse like one machine that ran everyone",
          "[experiments][merge-db]") {
  Study s;
  const std::string a = s.dir / "room-a.sqlite", b = s.dir / "room-b.sqlite",
                    all = s.dir / "one-machine.sqlite";
  // One machine runs everybody; two others run half each (counterbalancing rows restart at 0
  // on each, which a shuffled order does not use).
  s.run(all, "roomA", 2);
  s.run(all, "roomB", 2);
  s.run(a, "roomA", 2);
  s.run(b, "roomB", 2);

  const std::string merged = s.dir / "merged.sqlite";
  const std::string hashA = core::sha256FileHex(a), hashB = core::sha256FileHex(b);
  auto r = test::runApparatus({"merge-db", merged, a, b});
  INFO(r.out << r.err);
  REQUIRE(r.exitCode == 0);
  // The inputs are only read.
  CHECK(core::sha256FileHex(a) == hashA);
  CHECK(core::sha256FileHex(b) == hashB);
  CHECK_THAT(r.out, Catch::Contains("4 sessions of 4 participants (merge-test), 64 responses"));
  CHECK_THAT(r.out, Catch::Contains("2 counterbalancing rows are used by more than one"));

  CHECK(ratingsOf(merged) == ratingsOf(all));
  CHECK(ratingsOf(merged).size() == 64);
  const auto expected = analysisOf(all, s.dir / "analysis-one");
  REQUIRE(expected.count("mean_ratings.csv") == 1);
  REQUIRE(expected.count("pca.csv") == 1);
  CHECK(analysisOf(merged, s.dir / "analysis-merged") == expected);

  // The merged file is an ordinary study database: intact, schema current, listed by sessions.
  {
    experiments::Store::Options options;
    options.readOnly = true;
    options.integrityCheck = true;
    auto store = experiments::Store::open(merged, options);
    CHECK(store.schemaVersion() == experiments::kSchemaVersion);
    CHECK(store.journalMode() == "wal");
    auto sessions = store.sessions();
    REQUIRE(sessions.size() == 4);
    for (const auto& session : sessions) {
      CHECK(session.status == experiments::SessionStatus::Completed);
      CHECK(session.trialsDone == 8);
    }
    CHECK((fs::status(merged).permissions() & fs::perms::others_read) == fs::perms::none);
  }
  auto list = test::runApparatus({"sessions", merged, "--check"});
  INFO(list.err);
  CHECK(list.exitCode == 0);

  // The order of the inputs does not matter, and the same database given twice (or a copy of
  // it) is merged once.
  const std::string copy = s.dir / "room-a-copy.sqlite";
  fs::copy_file(a, copy);
  const auto report = experiments::mergeStores(s.dir / "merged2.sqlite", {b, a, copy});
  CHECK(report.sessions == 4);
  CHECK(report.duplicateSessions == 2);
  CHECK(report.inputs[2].duplicates == 2);
  CHECK(report.responses == 64);
  CHECK(analysisOf(s.dir / "merged2.sqlite", s.dir / "analysis-merged2") == expected);
}

TEST_CASE("merge-db refuses mismatched protocols, stimulus sets and participants",
          "[experiments][merge-db]") {
  Study s;
  const std::string a = s.dir / "a.sqlite", b = s.dir / "b.sqlite";
  s.run(a, "P01", 1);
  s.run(b, "Q01", 1);
  const fs::path out = s.dir / "out.sqlite";

  SECTION("another version of the protocol under the same name") {
    Study other(test::sphereRatingProtocol("merge-test", 5, 3, kScales));
    const std::string c = other.dir / "c.sqlite";
    other.run(c, "R01", 1);
    CHECK(errorCode(out, {a, c}) == "merge-db.protocol-mismatch");
  }
  SECTION("the same protocol with another stimulus set") {
    const auto protocol = protocols::load(s.protocol);
    std::vector<test::FixtureStimulus> list;
    for (const auto& spec : protocols::expand(protocol)) {
      test::FixtureStimulus f;
      f.id = spec.id;
      f.space = spec.space;
      f.params = spec.params;
      list.push_back(f);
    }
    const std::string bigger = s.dir / "set-16px";
    test::writeStimulusSet(bigger, list, 16, protocol.name, protocol.hash);
    const std::string c = s.dir / "c.sqlite";
    s.run(c, "R01", 1, bigger);
    CHECK(errorCode(out, {a, b, c}) == "merge-db.stimuli-mismatch");
  }
  SECTION("one participant code with two different sessions") {
    // Another run of the same code: the same plan and ratings, other times.
    const std::string c = s.dir / "c.sqlite";
    s.run(c, "P01", 1);
    CHECK(errorCode(out, {a, b, c}) == "merge-db.participant-conflict");
    // A copy of a whose one response was changed afterwards.
    const std::string d = s.dir / "d.sqlite";
    fs::copy_file(a, d);
    {
      experiments::sql::Database db(d, experiments::sql::Database::Mode::ReadWrite, 1000);
      db.exec("UPDATE responses SET value = 0.5 WHERE id = 1");
    }
    CHECK(errorCode(out, {a, d}) == "merge-db.participant-conflict");
    // Through the CLI: exit code 1 with the reason.
    auto r = test::runApparatus({"merge-db", out.string(), a, d});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("participant 'P01' has a session 1 of 'merge-test'"));
  }
  SECTION("an existing output, no input, or an input that is no study database") {
    core::writeFileAtomic(out, "keep me");
    CHECK(errorCode(out, {a, b}) == "merge-db.out-exists");
    CHECK(core::readFile(out) == "keep me");
    fs::remove(out);
    CHECK(errorCode(out, {}) == "merge-db.no-input");
    const std::string text = s.dir / "notes.sqlite";
    core::writeFileAtomic(text, "not a database at all, but long enough to have a header....");
    CHECK_THAT(errorCode(out, {a, text}), Catch::StartsWith("store."));
  }
  // Nothing is left behind by a refused merge: no output, no temporary file.
  CHECK_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(s.dir.path()))
    CHECK(e.path().filename().string().find(".merge-") == std::string::npos);
}
