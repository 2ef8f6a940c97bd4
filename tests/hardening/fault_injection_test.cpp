// Faults injected into real runs of the CLI: a full disk during generation and during a session
// (a small tmpfs: writes fail with ENOSPC as on a real disk; without root, a file-size limit),
// an unwritable output folder (run as the unprivileged user nobody), a database locked by
// another process in the middle of a session, and a stimulus file altered after generation.
// Each must stop with one clear error and exit 1, leave nothing half-written, and lose nothing
// that was committed; once the fault is gone the same command finishes the job.
#include "core/file_io.hpp"
#include "core/sha256.hpp"
#include "experiments/store.hpp"
#include "experiments/stimulus_set_fixture.hpp"
#include "support/child_process.hpp"
#include "stimuli/generate.hpp"
#include "stimuli/manifest.hpp"
#include "support/test_protocols.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <sqlite3.h>

#include <sys/statvfs.h>
#include <algorithm>
#include <fstream>
#include <thread>

using namespace apparatus;
namespace fs = std::filesystem;

namespace {

const std::string kModel = test::matteObserverModel("fault-observer");

std::map<std::string, std::string> folderBytes(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "manifest.json")
      out[fs::relative(e.path(), dir).string()] = core::readFile(e.path());
  return out;
}

// Bytes the files take on a file system with `block`-byte blocks (tmpfs: whole pages).
long long footprint(const fs::path& dir, long long block) {
  long long total = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    total += e.is_regular_file()
                 ? (static_cast<long long>(e.file_size()) + block - 1) / block * block
                 : block;
  return total;
}

int countLines(const std::string& text, const std::string& prefix) {
  int n = 0;
  for (std::size_t at = 0; (at = text.find(prefix, at)) != std::string::npos; at += prefix.size())
    ++n;
  return n;
}

void checkNoTemporaries(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    INFO(e.path());
    CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
  }
}

struct SessionStudy {
  test::TempDir dir;
  std::string protocol, set, model;
  explicit SessionStudy(int repetitions) {
    const std::string text = test::sphereRatingProtocol("fault-session", 4, repetitions);
    test::writeProtocolAndSet(dir.path(), text);
    protocol = dir / "protocol.yaml";
    set = dir / "set";
    model = dir / "observer.yaml";
    std::ofstream(model) << kModel;
  }
  std::vector<std::string> runArgs(const std::string& db) const {
    return {"run", protocol, "--stimuli", set, "--db", db, "--participant", "P01",
            "--observer", model, "--log-commits"};
  }
};

}  // namespace

TEST_CASE("a full disk during generation stops it cleanly; with space the same command finishes",
          "[hardening][fault][disk]") {
  test::TempDir dir;
  core::writeFileAtomic(dir / "set.yaml", test::kTinySetProtocol);
  // The reference: the whole set generated where there is room.
  const std::string reference = dir / "reference";
  auto ok =
      test::runApparatus({"generate", dir / "set.yaml", "--out", reference, "--threads", "1"});
  INFO(ok.out << ok.err);
  REQUIRE(ok.exitCode == 0);
  const long long page = 4096;
  const long long needed = footprint(reference, page);

  test::TmpfsMount disk(needed / 2 / page * page);
  std::string out;
  test::CommandResult full;
  if (disk.mounted()) {
    out = disk / "set";
    full = test::runChild({"generate", dir / "set.yaml", "--out", out, "--threads", "1"});
  } else {
    WARN("tmpfs cannot be mounted here (not root): a file-size limit stands in for a full disk");
    out = dir / "set";
    full = test::runChild({"generate", dir / "set.yaml", "--out", out, "--threads", "1"},
                          {.fileSizeLimit = 2048});
  }
  INFO(full.out << full.err);
  CHECK(full.exitCode == 1);
  CHECK_THAT(full.err, Catch::Contains("file.disk-full"));
  CHECK_THAT(full.err, Catch::Contains("free some space"));
  CHECK(std::count(full.err.begin(), full.err.end(), '\n') <= 3);  // one error and its hint
  // Nothing half-written: no temporary file is left, and the manifest (written after each
  // complete stimulus) lists only stimuli whose every file is there with its hash.
  checkNoTemporaries(out);
  int listed = 0;
  if (fs::exists(fs::path(out) / "manifest.json")) {
    const auto manifest = stimuli::readManifest(fs::path(out) / "manifest.json");
    CHECK(stimuli::verifyFiles(out, manifest).empty());
    listed = int(manifest.stimuli.size());
  }
  CHECK(listed < 4);

  if (disk.mounted()) REQUIRE(disk.resize(needed * 4));
  auto again = test::runChild({"generate", dir / "set.yaml", "--out", out, "--threads", "1"});
  INFO(again.out << again.err);
  REQUIRE(again.exitCode == 0);
  const auto manifest = stimuli::readManifest(fs::path(out) / "manifest.json");
  CHECK(manifest.stimuli.size() == 4);
  CHECK(stimuli::verifyFiles(out, manifest).empty());
  // The interrupted set, finished, is byte for byte the set generated in one go.
  CHECK(folderBytes(out) == folderBytes(reference));
  checkNoTemporaries(out);
  fmt::print(stderr,
             "fault: full disk during generation ({}): exit {}, {} of 4 stimuli listed and "
             "verified, no temporary left; after freeing space: exit {}, 4 of 4, identical to an "
             "uninterrupted run\n",
             disk.mounted() ? fmt::format("tmpfs of {} bytes", needed / 2 / page * page)
                            : std::string("RLIMIT_FSIZE 2048 bytes"),
             full.exitCode, listed, again.exitCode);
}

TEST_CASE("a full disk during a session stops it with store.disk-full and loses nothing",
          "[hardening][fault][disk]") {
  SessionStudy s(100);  // 400 trials
  test::TmpfsMount disk(8 << 20);
  if (!disk.mounted()) {
    // tests/experiments/run_cli_test.cpp covers this case with a file-size limit.
    WARN("tmpfs cannot be mounted here (not root): skipped");
    return;
  }
  const std::string db = disk / "study.sqlite";
  // The session starts with room to spare; after 20 trials another file takes every free
  // block, as when another program fills the disk, and the write-ahead log can grow no more.
  test::Child session(s.runArgs(db), {.env = {{"APPARATUS_SIMULATED_TRIAL_MS", "10"}}});
  REQUIRE(session.waitForOutput("committed P01 trial 20 "));
  {
    const int fd = ::open((disk / "ballast").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    REQUIRE(fd >= 0);
    const std::string block(64 * 1024, 'x');
    while (::write(fd, block.data(), block.size()) > 0) {
    }
    const std::string page(512, 'x');
    while (::write(fd, page.data(), page.size()) > 0) {
    }
    ::close(fd);
  }
  auto full = session.finish();
  INFO(full.out << full.err);
  CHECK(full.exitCode == 1);
  CHECK_THAT(full.err, Catch::Contains("store.disk-full"));
  CHECK_THAT(full.err, Catch::Contains("every committed response is safe"));
  const int acknowledged = countLines(full.out, "committed P01 trial");
  REQUIRE(acknowledged > 0);
  REQUIRE(acknowledged < 400);
  {
    // What is on the full disk is a sound database holding every acknowledged trial.
    experiments::Store store =
        experiments::Store::open(db, {.create = false, .readOnly = true, .integrityCheck = true});
    CHECK(store.integrityCheck() == "ok");
    const auto done = store.completedTrials(store.sessions().at(0).id);
    CHECK(int(done.size()) >= acknowledged);
    CHECK(int(done.size()) <= acknowledged + 1);  // a commit whose line was not printed
  }
  fs::remove(disk / "ballast");
  auto resumed = test::runChild(s.runArgs(db));
  INFO(resumed.out << resumed.err);
  REQUIRE(resumed.exitCode == 0);
  CHECK_THAT(resumed.out, Catch::Contains("resuming session 1"));
  experiments::Store store =
      experiments::Store::open(db, {.create = false, .integrityCheck = true});
  const auto sessions = store.sessions();
  REQUIRE(sessions.size() == 1);
  CHECK(sessions[0].status == experiments::SessionStatus::Completed);
  CHECK(store.responses(sessions[0].id).size() == 400);
  const int after = countLines(resumed.out, "committed P01 trial");
  CHECK(acknowledged + after >= 400);
  CHECK(acknowledged + after <= 401);
  fmt::print(stderr,
             "fault: full disk during a session (tmpfs of 8 MiB filled after trial 20): exit {}, "
             "store.disk-full after {} acknowledged trials, integrity ok; resumed: exit {}, "
             "400 of 400 trials, {} responses\n",
             full.exitCode, acknowledged, resumed.exitCode, store.responses(sessions[0].id).size());
}

TEST_CASE("an unwritable output folder is refused with the folder's name and nothing written",
          "[hardening][fault][permissions]") {
  if (const std::string why = test::whyNobodyCannotRun(); !why.empty()) {
    WARN("the permission tests run as user nobody; skipped: " << why);
    return;
  }
  test::TempDir dir;
  core::writeFileAtomic(dir / "set.yaml", test::kTinySetProtocol);
  fs::create_directories(dir / "locked");
  test::openToEveryone(dir.path());  // nobody may read everything, but write nowhere
  SECTION("apparatus generate") {
    auto r = test::runChild({"generate", dir / "set.yaml", "--out", dir / "locked/set"},
                            {.uid = test::kNobody});
    INFO(r.out << r.err);
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("file.permission"));
    CHECK_THAT(r.err, Catch::Contains("locked/set"));
    CHECK_THAT(r.err, Catch::Contains("Permission denied"));
    CHECK_FALSE(fs::exists(dir / "locked/set"));
    fmt::print(stderr, "fault: unwritable output folder, apparatus generate: exit {}, "
                       "file.permission naming locked/set, nothing written\n", r.exitCode);
  }
  SECTION("apparatus export") {
    SessionStudy s(1);
    const std::string db = s.dir / "study.sqlite";
    REQUIRE(test::runApparatus(s.runArgs(db)).exitCode == 0);
    test::openToEveryone(s.dir.path());
    // SQLite reads a WAL database only where it can create FILE-shm: the database's folder
    // stays writable here, so that the one fault is the output folder.
    fs::permissions(s.dir.path(), fs::perms::all);
    auto r = test::runChild({"export", db, "-o", dir / "locked/study.csv"}, {.uid = test::kNobody});
    INFO(r.out << r.err);
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains("file.permission"));
    CHECK_THAT(r.err, Catch::Contains("locked/study.csv"));
    CHECK(fs::is_empty(dir / "locked"));
    fmt::print(stderr, "fault: unwritable output folder, apparatus export: exit {}, "
                       "file.permission naming locked/study.csv, nothing written\n", r.exitCode);
  }
}

TEST_CASE("a database locked by another process mid-session stops it cleanly; it resumes after",
          "[hardening][fault][locked]") {
  SessionStudy s(10);  // 40 trials
  const std::string db = s.dir / "study.sqlite";
  test::Child run(s.runArgs(db), {.env = {{"APPARATUS_SIMULATED_TRIAL_MS", "50"}}});
  REQUIRE(run.waitForOutput("committed P01 trial 3 "));

  // Another process takes the write lock and keeps it longer than the run waits (3 s).
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t holder = ::fork();
  REQUIRE(holder >= 0);
  if (holder == 0) {
    sqlite3* other = nullptr;
    if (sqlite3_open(db.c_str(), &other) != SQLITE_OK) _exit(1);
    if (sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr) != SQLITE_OK) _exit(2);
    if (::write(ready[1], "L", 1) != 1) _exit(3);
    std::this_thread::sleep_for(std::chrono::milliseconds(4500));
    sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_close(other);
    _exit(0);
  }
  char c = 0;
  REQUIRE(::read(ready[0], &c, 1) == 1);
  const auto stopped = run.finish();
  int status = 0;
  ::waitpid(holder, &status, 0);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  INFO(stopped.out << stopped.err);
  CHECK(stopped.exitCode == 1);
  CHECK_THAT(stopped.err, Catch::Contains("store.locked"));
  CHECK_THAT(stopped.err, Catch::Contains("locked by another process"));
  CHECK_THAT(stopped.err, Catch::Contains("nothing was lost"));
  const int acknowledged = countLines(stopped.out, "committed P01 trial");
  REQUIRE(acknowledged >= 4);
  REQUIRE(acknowledged < 40);

  auto resumed = test::runChild(s.runArgs(db));
  INFO(resumed.out << resumed.err);
  REQUIRE(resumed.exitCode == 0);
  experiments::Store store =
      experiments::Store::open(db, {.create = false, .integrityCheck = true});
  const auto sessions = store.sessions();
  REQUIRE(sessions.size() == 1);
  CHECK(store.responses(sessions[0].id).size() == 40);
  CHECK(acknowledged + countLines(resumed.out, "committed P01 trial") == 40);
  fmt::print(stderr,
             "fault: database locked by another process for 4.5 s mid-session: exit {}, "
             "store.locked after {} acknowledged trials; resumed: exit {}, 40 of 40 responses\n",
             stopped.exitCode, acknowledged, resumed.exitCode);
}

TEST_CASE(
    "a stimulus file altered after generation is refused before the session touches the database",
    "[hardening][fault][integrity]") {
  SessionStudy s(2);
  const std::string db = s.dir / "study.sqlite";
  // A session interrupted after some trials, to be resumed.
  {
    test::Child run(s.runArgs(db), {.env = {{"APPARATUS_SIMULATED_TRIAL_MS", "50"}}});
    REQUIRE(run.waitForOutput("committed P01 trial 1 "));
    run.kill(SIGKILL);
    run.finish();
  }
  const auto manifest = stimuli::readManifest(fs::path(s.set) / "manifest.json");
  const std::string victim = manifest.stimuli[2].files[0].path;
  {
    std::fstream f(fs::path(s.set) / victim, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(60);
    f.put('\x55');
  }
  const std::string before = core::sha256FileHex(db);
  auto refused = test::runApparatus(s.runArgs(db));
  INFO(refused.out << refused.err);
  CHECK(refused.exitCode == 1);
  CHECK_THAT(refused.err, Catch::Contains("stimuli.modified"));
  CHECK_THAT(refused.err, Catch::Contains(victim));
  CHECK(refused.out.find("resuming") == std::string::npos);
  CHECK(core::sha256FileHex(db) == before);  // not even opened
  // A new database is not created for a damaged set either.
  auto fresh = test::runApparatus(s.runArgs(s.dir / "other.sqlite"));
  CHECK(fresh.exitCode == 1);
  CHECK_FALSE(fs::exists(s.dir / "other.sqlite"));
  fmt::print(stderr,
             "fault: one byte of {} altered after generation: exit {}, stimuli.modified naming "
             "the file, database unchanged (SHA-256), no new database created\n",
             victim, refused.exitCode);
}
