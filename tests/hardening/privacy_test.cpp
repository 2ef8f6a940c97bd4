// Privacy through the real CLI (docs/privacy.md): identities are refused as participant codes
// before anything is written; the database keeps a code and nothing else about the person;
// its files are private (mode 0600) whatever the umask; the export carries no free text.
#include "core/file_io.hpp"
#include "experiments/stimulus_set_fixture.hpp"
#include "support/child_process.hpp"

#include <catch2/catch.hpp>
#include <sqlite3.h>

#include <sys/stat.h>
#include <filesystem>
#include <fstream>
#include <set>

using namespace apparatus;
namespace fs = std::filesystem;

namespace {

const char* kProtocol = R"(apparatus: 1
name: privacy-test
seed: 5
stimuli:
  space:
    alpha_w: [0.1, 0.2]
  material: {model: hazy-gloss, alpha_n: 0.04, alpha_w: alpha_w, k_n: 0.45, k_w: 0.45}
  shape: {kind: sphere}
  lighting: {kind: procedural, preset: studio}
experiment:
  task: rating
  scales:
    - {name: matte, left: glossy, right: matte}
  repetitions: 2
)";

const char* kModel = R"(observer: 1
name: privacy-observer
ratings:
  noise: 0.05
  scales:
    matte: {intercept: 0.3, weights: {alpha_w: 1.5}}
)";

// A display profile whose free-text fields carry a marker the export must not contain.
const char* kProfile = R"(display_profile: 1
name: lab-3-monitor
measured: 2024-05-02 by Marker-Annabel-Q
notes: calibrated by Marker-Annabel-Q after the move
screen:
  width_cm: 53.1
  resolution: [1920, 1080]
  refresh_hz: 60
viewing_distance_cm: 57
white_cd_m2: 110.5
black_cd_m2: 0.4
background: 0.5
response:
  model: gamma
  gamma: [2.2, 2.2, 2.2]
)";

struct Study {
  test::TempDir dir;
  std::string db;
  Study() {
    test::writeProtocolAndSet(dir.path(), kProtocol);
    std::ofstream(dir / "observer.yaml") << kModel;
    std::ofstream(dir / "profile.yaml") << kProfile;
    db = dir / "study.sqlite";
  }
  std::vector<std::string> run(const std::string& participant) const {
    return {"run",       dir / "protocol.yaml", "--stimuli",     dir / "set",
            "--db",      db,                    "--observer",    dir / "observer.yaml",
            "--display", dir / "profile.yaml",  "--participant", participant};
  }
};

// Column `column` of every row the query returns, as text.
std::vector<std::string> query(const std::string& db, const std::string& sql, int column) {
  sqlite3* handle = nullptr;
  REQUIRE(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  REQUIRE(sqlite3_prepare_v2(handle, sql.c_str(), -1, &s, nullptr) == SQLITE_OK);
  std::vector<std::string> out;
  while (sqlite3_step(s) == SQLITE_ROW) {
    const unsigned char* text = sqlite3_column_text(s, column);
    out.emplace_back(text ? reinterpret_cast<const char*>(text) : "");
  }
  sqlite3_finalize(s);
  sqlite3_close(handle);
  return out;
}

std::set<std::string> columnsOf(const std::string& db, const std::string& table) {
  const auto names = query(db, "PRAGMA table_info(" + table + ")", 1);
  return {names.begin(), names.end()};
}

int modeOf(const fs::path& file) {
  struct stat st {};
  REQUIRE(::stat(file.c_str(), &st) == 0);
  return int(st.st_mode & 0777);
}

}  // namespace

TEST_CASE("codes that look like an identity are refused before anything is written",
          "[hardening][privacy]") {
  Study s;
  struct Case {
    const char* code;
    const char* error;
  };
  for (const Case& c : {Case{"ann.smith@uni-lab.org", "participant.looks-like-email"},
                        Case{"Ann Smith", "participant.invalid-code"},
                        Case{"P01/2", "participant.invalid-code"},
                        Case{"p-0123456789-0123456789-0123456789", "participant.invalid-code"}}) {
    INFO(c.code);
    const auto r = test::runApparatus(s.run(c.code));
    INFO(r.out << r.err);
    CHECK(r.exitCode == 1);
    CHECK_THAT(r.err, Catch::Contains(c.error));
    CHECK_THAT(r.err, Catch::Contains("pseudonymous code such as P01"));
    CHECK_FALSE(fs::exists(s.db));
    CHECK_FALSE(fs::exists(s.db + ".lock"));
  }
}

TEST_CASE("the database is private, keeps only a code per person, and the export has no free text",
          "[hardening][privacy]") {
  Study s;
  const mode_t old = ::umask(0);  // the most permissive umask: the files must still be 0600
  const auto r = test::runApparatus(s.run("P01"));
  ::umask(old);
  INFO(r.out << r.err);
  REQUIRE(r.exitCode == 0);
  CHECK(modeOf(s.db) == 0600);
  CHECK(modeOf(s.db + ".lock") == 0600);
  for (const char* companion : {"-wal", "-shm"})
    if (fs::exists(s.db + companion)) CHECK(modeOf(s.db + companion) == 0600);

  // A person is a code: the participants table has no other column.
  CHECK(columnsOf(s.db, "participants") == std::set<std::string>{"id", "code", "created_utc"});
  // The lab's free text is in the database (the display profile as it was used)...
  const auto profiles = query(s.db, "SELECT display_profile FROM sessions", 0);
  REQUIRE(profiles.size() == 1);
  CHECK_THAT(profiles[0], Catch::Contains("Marker-Annabel-Q"));
  CHECK(query(s.db, "SELECT code FROM participants", 0) == std::vector<std::string>{"P01"});

  // ... but not in the export, which names the participant by code only.
  const std::string csv = s.dir / "study.csv";
  const auto e = test::runApparatus({"export", s.db, "-o", csv});
  INFO(e.out << e.err);
  REQUIRE(e.exitCode == 0);
  const std::string table = core::readFile(csv), sidecar = core::readFile(s.dir / "study.json");
  CHECK_THAT(table, Catch::Contains("P01"));
  CHECK(table.find("Marker-Annabel-Q") == std::string::npos);
  CHECK(sidecar.find("Marker-Annabel-Q") == std::string::npos);
  CHECK(table.find("lab-3-monitor") == std::string::npos);
  CHECK(table.find("escape") == std::string::npos);
}
