// `apparatus run` and `apparatus sessions` through the real CLI: simulated participants, and
// bad input refused before the session starts with exit code 1 and the reason.
#include "experiments/store.hpp"
#include "stimulus_set_fixture.hpp"
#include "support/child_process.hpp"
#include "support/run_command.hpp"
#include "support/test_protocols.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <fstream>

using namespace apparatus;
namespace fs = std::filesystem;

namespace {

const std::string kProtocol = test::sphereRatingProtocol("cli-test", 3, 3);
const std::string kModel = test::matteObserverModel("cli-observer");

struct Study {
  test::TempDir dir;
  std::string protocol, set, model;
  Study() {
    test::writeProtocolAndSet(dir.path(), kProtocol);
    protocol = dir / "protocol.yaml";
    set = dir / "set";
    model = dir / "observer.yaml";
    std::ofstream(model) << kModel;
  }
};

}  // namespace

TEST_CASE("apparatus run with simulated participants, then apparatus sessions",
          "[experiments][cli]") {
  Study s;
  const std::string db = s.dir / "pilot.sqlite";
  auto run = test::runApparatus({"run", s.protocol, "--stimuli", s.set, "--db", db, "--observer",
                                 s.model, "--participants", "3"});
  INFO(run.out << run.err);
  REQUIRE(run.exitCode == 0);
  CHECK_THAT(run.out, Catch::Contains("sim03: session complete, 12 of 12 trials committed"));

  auto list = test::runApparatus({"sessions", db});
  INFO(list.err);
  REQUIRE(list.exitCode == 0);
  CHECK_THAT(list.out, Catch::Contains("3 sessions"));
  CHECK_THAT(list.out, Catch::Contains("simulated: cli-observer"));
  auto json = test::runApparatus({"sessions", db, "--json", "--check", "--participant", "sim02"});
  REQUIRE(json.exitCode == 0);
  auto j = nlohmann::json::parse(json.out);
  REQUIRE(j["sessions"].size() == 1);
  CHECK(j["sessions"][0]["participant"] == "sim02");
  CHECK(j["sessions"][0]["status"] == "completed");
  CHECK(j["sessions"][0]["trials_done"] == 12);
  CHECK(j["sessions"][0]["counterbalance"] == 1);
  // A simulated observer is shown nothing: no flips, no measured refresh.
  CHECK(j["sessions"][0]["timing"]["runs"] == 1);
  CHECK(j["sessions"][0]["timing"]["flips"] == 0);
  CHECK(j["sessions"][0]["timing"]["refresh_hz"].is_null());
  CHECK(j["schema_version"] == experiments::kSchemaVersion);

  // Running the same participants again is refused: they have completed the protocol.
  auto again = test::runApparatus({"run", s.protocol, "--stimuli", s.set, "--db", db, "--observer",
                                   s.model, "--participant", "sim01"});
  CHECK(again.exitCode == 1);
  CHECK_THAT(again.err, Catch::Contains("session.already-completed"));
}

TEST_CASE("apparatus run refuses bad input before the session starts", "[experiments][cli]") {
  Study s;
  const std::string db = s.dir / "study.sqlite";
  auto runWith = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"run", s.protocol, "--stimuli", s.set, "--db", db};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runApparatus(args);
  };
  SECTION("an invalid display profile") {
    std::ofstream(s.dir / "profile.yaml")
        << "display_profile: 1\nscreen: {width_cm: -3, resolution: [1920, 1080]}\n"
           "response: {model: gamma, gamma: 2.2}\n";
    auto r = runWith({"--participant", "P01", "--display", s.dir / "profile.yaml"});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("profile.yaml:2"));
    CHECK_THAT(r.err, Catch::Contains("display-profile."));
    CHECK_FALSE(fs::exists(db));
  }
  SECTION("a missing stimulus file") {
    auto m = stimuli::readManifest(s.dir / "set/manifest.json");
    fs::remove(fs::path(s.set) / m.stimuli[1].files[0].path);
    auto r = runWith({"--participant", "P01", "--observer", s.model});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("stimuli.missing"));
    CHECK_THAT(r.err, Catch::Contains(m.stimuli[1].files[0].path + " (missing)"));
    CHECK_FALSE(fs::exists(db));
  }
  SECTION("a participant code that is an e-mail address") {
    auto r = runWith({"--participant", "someone@example.org", "--observer", s.model});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("participant.looks-like-email"));
    CHECK_FALSE(fs::exists(db));
  }
  SECTION("several participants without a simulated observer") {
    auto r = runWith({"--participant", "P01", "--participants", "4"});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("--participants needs --observer"));
  }
  SECTION("an observer model that does not fit the protocol") {
    std::ofstream(s.model)
        << "observer: 1\nname: wrong\nratings: {scales: {glossy: {intercept: 0.5}}}\n";
    auto r = runWith({"--participant", "P01", "--observer", s.model});
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("observer.missing-scale"));
    CHECK_FALSE(fs::exists(db));
  }
  SECTION("an unwritable database") {
    if (!test::whyNobodyCannotRun().empty()) {
      // Without root a read-only folder is enough. Root writes into one anyway and needs user
      // nobody to test with, which cannot run a binary it cannot reach: then skip.
      if (::geteuid() == 0) {
        WARN("unwritable database: skipped: " << test::whyNobodyCannotRun());
        return;
      }
      fs::create_directories(s.dir / "locked");
      fs::permissions(s.dir / "locked", fs::perms(0555));
      auto denied = test::runApparatus({"run", s.protocol, "--stimuli", s.set, "--db",
                                        s.dir / "locked/study.sqlite", "--participant", "P01",
                                        "--observer", s.model});
      CHECK(denied.exitCode == 1);
      CHECK_THAT(denied.err, Catch::Contains("store.unwritable"));
      fs::permissions(s.dir / "locked", fs::perms(0755));
      return;
    }
    test::openToEveryone(s.dir.path());
    // A folder the user may not write into: the database cannot be created.
    auto denied = test::runChild({"run", s.protocol, "--stimuli", s.set, "--db", db,
                                  "--participant", "P01", "--observer", s.model},
                                 {.uid = test::kNobody});
    INFO(denied.err);
    CHECK(denied.exitCode == 1);
    CHECK_THAT(denied.err, Catch::Contains("store.unwritable"));
    CHECK_THAT(denied.err, Catch::Contains("study.sqlite"));
    CHECK_FALSE(fs::exists(db));
    // An existing study the user may read but not write.
    REQUIRE(runWith({"--participant", "P01", "--observer", s.model}).exitCode == 0);
    fs::permissions(db, fs::perms(0644));
    auto readOnly = test::runChild({"run", s.protocol, "--stimuli", s.set, "--db", db,
                                    "--participant", "P02", "--observer", s.model},
                                   {.uid = test::kNobody});
    INFO(readOnly.err);
    CHECK(readOnly.exitCode == 1);
    CHECK_THAT(readOnly.err, Catch::Contains("store.unwritable"));
    // Nothing was written: the study still has one session.
    auto list = test::runApparatus({"sessions", db, "--json"});
    CHECK(nlohmann::json::parse(list.out)["sessions"].size() == 1);
  }
}

TEST_CASE("a full disk during a session stops it cleanly; it resumes once there is space",
          "[experiments][cli]") {
  Study s;
  const std::string db = s.dir / "study.sqlite";
  // 100 repetitions x 4 stimuli = 400 trials: more than 256 KiB of log and database.
  const std::string longer = test::sphereRatingProtocol("cli-test", 3, 100);
  test::writeProtocolAndSet(s.dir.path(), longer);
  const std::vector<std::string> args = {"run",        s.protocol, "--stimuli",     s.set,
                                         "--db",       db,         "--participant", "P01",
                                         "--observer", s.model,    "--log-commits"};
  auto full = test::runChild(args, {.fileSizeLimit = 256 * 1024});
  INFO(full.out << full.err);
  CHECK(full.exitCode == 1);
  CHECK_THAT(full.err, Catch::Contains("store.disk-full"));
  CHECK_THAT(full.err, Catch::Contains("every committed response is safe"));
  const auto acknowledged =
      std::count(full.out.begin(), full.out.end(), '\n') - 1;  // minus the start line
  REQUIRE(acknowledged > 0);
  REQUIRE(acknowledged < 400);

  auto resumed = test::runApparatus(args);
  INFO(resumed.out << resumed.err);
  REQUIRE(resumed.exitCode == 0);
  CHECK_THAT(resumed.out, Catch::Contains("resuming session 1"));
  experiments::Store store =
      experiments::Store::open(db, {.create = false, .integrityCheck = true});
  auto sessions = store.sessions();
  REQUIRE(sessions.size() == 1);
  CHECK(sessions[0].trialsDone == 400);
  CHECK(sessions[0].status == experiments::SessionStatus::Completed);
  CHECK(store.responses(sessions[0].id).size() == 400);
  // Every trial acknowledged before the disk filled up was kept, and none was run twice.
  const auto after =
      std::count(resumed.out.begin(), resumed.out.end(), '\n') - 2;  // start and end lines
  CHECK(acknowledged + after >= 400);
  CHECK(acknowledged + after <= 401);
}
