// One running session per participant and protocol: a second `apparatus run` of a session that
// is running is refused cleanly (session.in-use, exit 1) and leaves the first one alone; a
// killed run leaves no lock behind.
#include "core/error.hpp"
#include "experiments/session_lock.hpp"
#include "experiments/store.hpp"
#include "experiments/stimulus_set_fixture.hpp"
#include "support/child_process.hpp"
#include "support/test_protocols.hpp"

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <fstream>

using namespace apparatus;
using namespace apparatus::experiments;
namespace fs = std::filesystem;

namespace {

const std::string kProtocol = test::sphereRatingProtocol("lock-test", 11, 10);
const std::string kModel = test::matteObserverModel("lock-observer");

std::string codeOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::Error& e) {
    return e.code();
  }
  return "no error";
}

struct LockStudy {
  test::TempDir dir;
  std::string db;
  std::vector<std::string> args;
  LockStudy() {
    test::writeProtocolAndSet(dir.path(), kProtocol);
    std::ofstream(dir / "observer.yaml") << kModel;
    db = dir / "study.sqlite";
    args = {"run",           dir / "protocol.yaml", "--stimuli",  dir / "set",
            "--db",          db,                    "--observer", dir / "observer.yaml",
            "--participant", "P01",                 "--log-commits"};
  }
};

}  // namespace

TEST_CASE("a session lock excludes a second holder of the same participant and protocol only",
          "[hardening][lock]") {
  test::TempDir dir;
  const fs::path db = dir / "study.sqlite";
  ::umask(0022);
  {
    SessionLock first = SessionLock::acquire(db, "P01", "study-a");
    CHECK(first.held());
    struct stat st {};
    REQUIRE(::stat(SessionLock::lockFile(db).c_str(), &st) == 0);
    CHECK((st.st_mode & 0777) == 0600);
    // Another open of the lock file (as a second process makes) is refused for the same pair.
    CHECK(codeOf([&] { SessionLock::acquire(db, "P01", "study-a"); }) == "session.in-use");
    // Other participants and other protocols run beside it.
    CHECK_NOTHROW(SessionLock::acquire(db, "P02", "study-a"));
    CHECK_NOTHROW(SessionLock::acquire(db, "P01", "study-b"));
    // The pair is one key: ("P01", "study-a") is not ("P01s", "tudy-a").
    CHECK_NOTHROW(SessionLock::acquire(db, "P01s", "tudy-a"));
    SessionLock moved = std::move(first);
    CHECK_FALSE(first.held());
    CHECK(codeOf([&] { SessionLock::acquire(db, "P01", "study-a"); }) == "session.in-use");
  }
  // Released with its owner.
  CHECK_NOTHROW(SessionLock::acquire(db, "P01", "study-a"));
  try {
    SessionLock held = SessionLock::acquire(db, "P07", "study-a");
    SessionLock::acquire(db, "P07", "study-a");
    FAIL("expected session.in-use");
  } catch (const core::Error& e) {
    CHECK_THAT(e.format(), Catch::Contains("participant P07"));
    CHECK_THAT(e.format(), Catch::Contains("running in another apparatus process"));
    CHECK_THAT(e.format(), Catch::Contains("study.sqlite"));
  }
  CHECK(codeOf([&] { SessionLock::acquire(dir / "missing/study.sqlite", "P01", "x"); }) ==
        "store.cannot-open");
}

TEST_CASE("a second apparatus run of a running session is refused and the first completes",
          "[hardening][lock][cli]") {
  LockStudy s;
  // 40 trials of 50 ms: the first run is still going when the second one starts.
  test::Child first(s.args, {.env = {{"APPARATUS_SIMULATED_TRIAL_MS", "50"}}});
  REQUIRE(first.waitForOutput("committed P01 trial 2 "));
  const auto second = test::runChild(s.args, {.env = {{"APPARATUS_SIMULATED_TRIAL_MS", "50"}}});
  INFO(second.out << second.err);
  CHECK(second.exitCode == 1);
  CHECK_THAT(second.err, Catch::Contains("session.in-use"));
  CHECK_THAT(second.err, Catch::Contains("running in another apparatus process"));
  CHECK(second.out.find("committed") == std::string::npos);  // it showed and stored nothing

  const auto done = first.finish();
  INFO(done.out << done.err);
  REQUIRE(done.exitCode == 0);
  CHECK_THAT(done.out, Catch::Contains("session complete, 40 of 40 trials committed"));
  Store store = Store::open(s.db, {.create = false, .integrityCheck = true});
  auto sessions = store.sessions();
  REQUIRE(sessions.size() == 1);
  CHECK(sessions[0].status == SessionStatus::Completed);
  CHECK(store.responses(sessions[0].id).size() == 40);
  CHECK(store.completedTrials(sessions[0].id).size() == 40);
}

TEST_CASE("a killed run holds no lock: the next run resumes its session at once",
          "[hardening][lock][cli]") {
  LockStudy s;
  test::Child first(s.args, {.env = {{"APPARATUS_SIMULATED_TRIAL_MS", "50"}}});
  REQUIRE(first.waitForOutput("committed P01 trial 3 "));
  first.kill(SIGKILL);
  const auto killed = first.finish();
  REQUIRE(killed.exitCode == 128 + SIGKILL);
  const auto resumed = test::runChild(s.args);
  INFO(resumed.out << resumed.err);
  REQUIRE(resumed.exitCode == 0);
  CHECK_THAT(resumed.out, Catch::Contains("resuming session 1"));
  Store store = Store::open(s.db, {.create = false, .integrityCheck = true});
  CHECK(store.responses(store.sessions().at(0).id).size() == 40);
}

TEST_CASE("simulated participants of one run each take and release their own lock",
          "[hardening][lock][cli]") {
  LockStudy s;
  auto args = s.args;
  args.erase(std::find(args.begin(), args.end(), "--participant"), args.end());
  args.insert(args.end(), {"--participants", "3"});
  // While P01's session runs, a run of three simulated participants (sim01..sim03) is not held up.
  test::Child person(s.args, {.env = {{"APPARATUS_SIMULATED_TRIAL_MS", "50"}}});
  REQUIRE(person.waitForOutput("committed P01 trial 1 "));
  const auto sims = test::runChild(args);
  INFO(sims.out << sims.err);
  CHECK(sims.exitCode == 0);
  CHECK_THAT(sims.out, Catch::Contains("sim03: session complete, 40 of 40"));
  CHECK(person.finish().exitCode == 0);
}
