#include "experiments/store.hpp"

#include "core/error.hpp"
#include "core/version.hpp"
#include "experiments/participant.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <ctime>

namespace apparatus::experiments {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Step 0 -> 1: the tables of ARCHITECTURE.md.
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE meta (
  key   TEXT PRIMARY KEY NOT NULL,
  value TEXT NOT NULL
) WITHOUT ROWID;
CREATE TABLE protocols (
  id          INTEGER PRIMARY KEY,
  name        TEXT NOT NULL,
  hash        TEXT NOT NULL UNIQUE,
  text        TEXT NOT NULL,
  created_utc TEXT NOT NULL
);
CREATE TABLE stimulus_sets (
  id            INTEGER PRIMARY KEY,
  content_hash  TEXT NOT NULL UNIQUE,
  protocol_hash TEXT NOT NULL,
  manifest      TEXT NOT NULL,
  created_utc   TEXT NOT NULL
);
CREATE TABLE stimuli (
  set_id      INTEGER NOT NULL REFERENCES stimulus_sets(id),
  stimulus_id TEXT NOT NULL,
  seed        TEXT NOT NULL,
  space       TEXT NOT NULL,
  params      TEXT NOT NULL,
  files       TEXT NOT NULL,
  PRIMARY KEY (set_id, stimulus_id)
) WITHOUT ROWID;
CREATE TABLE participants (
  id          INTEGER PRIMARY KEY,
  code        TEXT NOT NULL UNIQUE,
  created_utc TEXT NOT NULL
);
CREATE TABLE sessions (
  id               INTEGER PRIMARY KEY,
  participant_id   INTEGER NOT NULL REFERENCES participants(id),
  protocol_id      INTEGER NOT NULL REFERENCES protocols(id),
  stimulus_set_id  INTEGER NOT NULL REFERENCES stimulus_sets(id),
  session_number   INTEGER NOT NULL,
  counterbalance   INTEGER NOT NULL,
  seed             TEXT NOT NULL,
  display_name     TEXT NOT NULL,
  display_profile  TEXT NOT NULL,
  software_version TEXT NOT NULL,
  status           TEXT NOT NULL CHECK (status IN ('running', 'aborted', 'completed')),
  trials_total     INTEGER NOT NULL,
  created_utc      TEXT NOT NULL,
  updated_utc      TEXT NOT NULL
);
CREATE INDEX sessions_by_participant ON sessions(participant_id);
CREATE TABLE trials (
  session_id       INTEGER NOT NULL REFERENCES sessions(id),
  idx              INTEGER NOT NULL,
  block            INTEGER NOT NULL,
  kind             TEXT NOT NULL CHECK (kind IN ('rating', '2afc')),
  practice         INTEGER NOT NULL,
  repetition       INTEGER NOT NULL,
  stimulus_0       TEXT NOT NULL,
  stimulus_1       TEXT,
  target_position  INTEGER,
  break_before     INTEGER NOT NULL,
  done             INTEGER NOT NULL DEFAULT 0,
  timed_out        INTEGER,
  onset_ns         INTEGER,
  onset_utc        TEXT,
  response_ns      INTEGER,
  rt_ms            REAL,
  flips            INTEGER,
  dropped_frames   INTEGER,
  refresh_hz       REAL,
  mean_interval_ms REAL,
  max_late_ms      REAL,
  committed_utc    TEXT,
  PRIMARY KEY (session_id, idx)
) WITHOUT ROWID;
CREATE TABLE responses (
  id              INTEGER PRIMARY KEY,
  session_id      INTEGER NOT NULL,
  trial_idx       INTEGER NOT NULL,
  scale           TEXT,
  value           REAL,
  choice_position INTEGER,
  choice_key      TEXT,
  correct         INTEGER,
  onset_ns        INTEGER NOT NULL,
  onset_utc       TEXT NOT NULL,
  first_touch_ns  INTEGER,
  last_change_ns  INTEGER,
  changes         INTEGER,
  response_ns     INTEGER NOT NULL,
  rt_ms           REAL NOT NULL,
  dropped_frames  INTEGER NOT NULL,
  FOREIGN KEY (session_id, trial_idx) REFERENCES trials(session_id, idx),
  UNIQUE (session_id, trial_idx, scale)
);
CREATE TABLE events (
  id         INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions(id),
  trial_idx  INTEGER,
  kind       TEXT NOT NULL,
  steady_ns  INTEGER NOT NULL,
  utc        TEXT NOT NULL,
  detail     TEXT NOT NULL DEFAULT ''
);
CREATE INDEX events_by_session ON events(session_id);
)sql";

// Step 1 -> 2: per-flip records, and the simulated observer model of a session.
constexpr const char* kSchemaV2 = R"sql(
ALTER TABLE sessions ADD COLUMN observer TEXT NOT NULL DEFAULT '';
CREATE TABLE flips (
  session_id  INTEGER NOT NULL,
  trial_idx   INTEGER NOT NULL,
  seq         INTEGER NOT NULL,
  position    INTEGER NOT NULL,
  frame       INTEGER NOT NULL,
  intended_ns INTEGER NOT NULL,
  measured_ns INTEGER NOT NULL,
  PRIMARY KEY (session_id, trial_idx, seq),
  FOREIGN KEY (session_id, trial_idx) REFERENCES trials(session_id, idx)
) WITHOUT ROWID;
)sql";

std::string nowUtc() {
  return formatUtc(utcNowNs());
}

SessionStatus statusFromString(const std::string& s) {
  if (s == "running") return SessionStatus::Running;
  if (s == "aborted") return SessionStatus::Aborted;
  if (s == "completed") return SessionStatus::Completed;
  throw core::InternalError("unknown session status '" + s + "'");
}

constexpr const char* kSessionColumns = R"sql(
  s.id, p.code, pr.name, pr.hash, ss.content_hash, s.session_number, s.counterbalance, s.seed,
  s.display_name, s.observer, s.software_version, s.status, s.created_utc, s.updated_utc,
  s.trials_total, (SELECT COUNT(*) FROM trials t WHERE t.session_id = s.id AND t.done = 1)
  FROM sessions s
  JOIN participants p ON p.id = s.participant_id
  JOIN protocols pr ON pr.id = s.protocol_id
  JOIN stimulus_sets ss ON ss.id = s.stimulus_set_id
)sql";

}  // namespace

const char* toString(SessionStatus status) {
  switch (status) {
    case SessionStatus::Running:
      return "running";
    case SessionStatus::Aborted:
      return "aborted";
    case SessionStatus::Completed:
      return "completed";
  }
  return "?";
}

std::string formatUtc(std::int64_t utcNs) {
  std::int64_t seconds = utcNs / 1000000000;
  std::int64_t micros = (utcNs % 1000000000) / 1000;
  if (micros < 0) {
    micros += 1000000;
    seconds -= 1;
  }
  std::time_t t = std::time_t(seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:06}Z", tm.tm_year + 1900, tm.tm_mon + 1,
                     tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, micros);
}

const std::vector<std::string>& schemaMigrations() {
  static const std::vector<std::string> steps = {kSchemaV1, kSchemaV2};
  return steps;
}

// ---------------------------------------------------------------------------------------------
// Opening

Store Store::open(const fs::path& file, const Options& options) {
  using Mode = sql::Database::Mode;
  if (!options.create || options.readOnly) {
    std::error_code ec;
    if (!fs::exists(file, ec))
      throw core::Error("store.not-found", "the database does not exist",
                        core::FileLoc{file.string()},
                        "check the path; `apparatus run` creates a new database");
  }
  if (fs::is_directory(file))
    throw core::Error("store.cannot-open", "the database path is a folder",
                      core::FileLoc{file.string()}, "give a file name such as study.sqlite");
  Mode mode = options.readOnly ? Mode::ReadOnly : options.create ? Mode::Create : Mode::ReadWrite;
  Store store(sql::Database(file, mode, options.busyTimeoutMs));
  store.configure(options);
  return store;
}

void Store::configure(const Options& options) {
  const std::string where = m_db.file().string();
  if (!options.readOnly) {
    if (m_db.readOnly())
      throw core::Error("store.unwritable", "the database is read-only for this user",
                        core::FileLoc{where},
                        "check the permissions of the file and its folder, or copy it somewhere "
                        "writable");
    // WAL: a commit appends to FILE-wal and fsyncs it; readers never block the writer.
    std::string mode = m_db.queryText("PRAGMA journal_mode=WAL").value_or("");
    if (mode != "wal")
      throw core::Error(
          "store.journal-mode",
          fmt::format("SQLite refused write-ahead logging (journal_mode is '{}')", mode),
          core::FileLoc{where},
          "keep the database on a local disk (WAL needs shared memory; network file "
          "systems often lack it)");
  }
  m_db.exec("PRAGMA synchronous=FULL");
  m_db.exec("PRAGMA foreign_keys=ON");
  if (int level = synchronousLevel(); level != 2)
    throw core::Error("store.synchronous",
                      fmt::format("SQLite reports synchronous={} instead of FULL (2)", level),
                      core::FileLoc{where});

  if (options.integrityCheck) {
    std::string result = integrityCheck();
    if (result != "ok")
      throw core::Error("store.corrupt", "integrity_check failed: " + result.substr(0, 400),
                        core::FileLoc{where},
                        "keep a copy of the file and of FILE-wal; do not run sessions on it");
  }

  const std::int64_t tables = m_db.queryInt("SELECT COUNT(*) FROM sqlite_schema");
  const std::int64_t appId = m_db.queryInt("PRAGMA application_id");
  if (tables > 0 && appId != kApplicationId)
    throw core::Error(
        "store.not-apparatus", "the file is an SQLite database, but not an apparatus study",
        core::FileLoc{where}, "give the path of an apparatus study database, or a new file name");
  if (options.readOnly) {
    if (tables == 0)
      throw core::Error("store.empty", "the database holds no study yet", core::FileLoc{where},
                        "run a session with `apparatus run` first");
    int version = schemaVersion();
    if (version > kSchemaVersion)
      throw core::Error("store.newer-schema",
                        fmt::format("the database has schema version {}, newer than this apparatus "
                                    "understands ({})",
                                    version, kSchemaVersion),
                        core::FileLoc{where}, "use a newer apparatus to open it");
    if (version < kSchemaVersion)
      throw core::Error(
          "store.older-schema",
          fmt::format("the database has schema version {} (current: {})", version, kSchemaVersion),
          core::FileLoc{where},
          "open it once for writing (`apparatus sessions --upgrade FILE`) to migrate it");
    return;
  }
  migrate();
}

int Store::schemaVersion() {
  const std::int64_t hasMeta =
      m_db.queryInt("SELECT COUNT(*) FROM sqlite_schema WHERE type = 'table' AND name = 'meta'");
  if (!hasMeta) return 0;
  auto value = m_db.queryText("SELECT value FROM meta WHERE key = 'schema_version'");
  if (!value)
    throw core::Error("store.not-apparatus", "the database has no schema version",
                      core::FileLoc{m_db.file().string()});
  return std::stoi(*value);
}

void Store::migrate() {
  // Version check and upgrade under one write lock, so that two processes opening a new file
  // at once cannot both create the schema.
  sql::Transaction tx(m_db);
  const int version = schemaVersion();
  if (version > kSchemaVersion)
    throw core::Error("store.newer-schema",
                      fmt::format("the database has schema version {}, newer than this apparatus "
                                  "understands ({})",
                                  version, kSchemaVersion),
                      core::FileLoc{m_db.file().string()}, "use a newer apparatus to open it");
  if (version == kSchemaVersion) {
    tx.commit();
    return;
  }
  const auto& steps = schemaMigrations();
  APPARATUS_CHECK_EQ(int(steps.size()), kSchemaVersion);
  for (int v = version; v < kSchemaVersion; ++v) m_db.exec(steps[std::size_t(v)]);
  if (version == 0) {
    m_db.exec(fmt::format("PRAGMA application_id = {}", kApplicationId));
    auto put = m_db.prepare("INSERT INTO meta(key, value) VALUES (?, ?)");
    put.bind(1, "created_utc").bind(2, nowUtc()).run();
    put.bind(1, "created_by").bind(2, std::string(core::softwareVersion())).run();
  }
  auto setVersion =
      m_db.prepare("INSERT OR REPLACE INTO meta(key, value) VALUES ('schema_version', ?)");
  setVersion.bind(1, std::to_string(kSchemaVersion)).run();
  tx.commit();
}

std::string Store::journalMode() {
  return m_db.queryText("PRAGMA journal_mode").value_or("");
}
int Store::synchronousLevel() {
  return int(m_db.queryInt("PRAGMA synchronous"));
}

std::string Store::integrityCheck() {
  auto s = m_db.prepare("PRAGMA integrity_check");
  std::string out;
  while (s.step()) {
    if (!out.empty()) out += "; ";
    out += s.columnText(0);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Sessions

SessionRecord Store::readSession(sql::Statement& s) {
  SessionRecord r;
  r.id = s.columnInt(0);
  r.participant = s.columnText(1);
  r.protocolName = s.columnText(2);
  r.protocolHash = s.columnText(3);
  r.stimulusSetHash = s.columnText(4);
  r.sessionNumber = int(s.columnInt(5));
  r.counterbalance = int(s.columnInt(6));
  r.seed = std::stoull(s.columnText(7));
  r.displayName = s.columnText(8);
  r.observer = s.columnText(9);
  r.softwareVersion = s.columnText(10);
  r.status = statusFromString(s.columnText(11));
  r.createdUtc = s.columnText(12);
  r.updatedUtc = s.columnText(13);
  r.trialsTotal = int(s.columnInt(14));
  r.trialsDone = int(s.columnInt(15));
  return r;
}

std::vector<SessionRecord> Store::sessionsOf(const std::string& participant,
                                             const std::string& protocolName) {
  auto s = m_db.prepare(
      fmt::format("SELECT {} WHERE p.code = ? AND pr.name = ? ORDER BY s.id", kSessionColumns));
  s.bind(1, participant).bind(2, protocolName);
  std::vector<SessionRecord> out;
  while (s.step()) out.push_back(readSession(s));
  return out;
}

std::optional<SessionRecord> Store::unfinishedSession(const std::string& participant,
                                                      const std::string& protocolName) {
  auto all = sessionsOf(participant, protocolName);
  for (auto it = all.rbegin(); it != all.rend(); ++it)
    if (it->status != SessionStatus::Completed) return *it;
  return std::nullopt;
}

int Store::participantsOf(const std::string& protocolName) {
  auto s = m_db.prepare(
      "SELECT COUNT(DISTINCT s.participant_id) FROM sessions s JOIN protocols pr ON pr.id = "
      "s.protocol_id WHERE pr.name = ?");
  s.bind(1, protocolName);
  APPARATUS_CHECK(s.step());
  return int(s.columnInt(0));
}

std::vector<SessionRecord> Store::sessions() {
  auto s = m_db.prepare(fmt::format("SELECT {} ORDER BY s.id", kSessionColumns));
  std::vector<SessionRecord> out;
  while (s.step()) out.push_back(readSession(s));
  return out;
}

SessionRecord Store::session(std::int64_t sessionId) {
  auto s = m_db.prepare(fmt::format("SELECT {} WHERE s.id = ?", kSessionColumns));
  s.bind(1, sessionId);
  if (!s.step()) throw core::InternalError(fmt::format("no session {} in the store", sessionId));
  return readSession(s);
}

std::int64_t Store::upsertProtocol(const ProtocolRecord& protocol) {
  auto ins = m_db.prepare(
      "INSERT OR IGNORE INTO protocols(name, hash, text, created_utc) VALUES (?, ?, ?, ?)");
  ins.bind(1, protocol.name).bind(2, protocol.hash).bind(3, protocol.text).bind(4, nowUtc()).run();
  auto sel = m_db.prepare("SELECT id, name FROM protocols WHERE hash = ?");
  sel.bind(1, protocol.hash);
  APPARATUS_CHECK(sel.step());
  return sel.columnInt(0);
}

std::int64_t Store::upsertStimulusSet(const stimuli::Manifest& manifest) {
  const std::string hash = manifest.contentHash();
  auto sel = m_db.prepare("SELECT id FROM stimulus_sets WHERE content_hash = ?");
  sel.bind(1, hash);
  if (sel.step()) return sel.columnInt(0);
  auto ins = m_db.prepare(
      "INSERT INTO stimulus_sets(content_hash, protocol_hash, manifest, created_utc) VALUES (?, ?, "
      "?, ?)");
  ins.bind(1, hash)
      .bind(2, manifest.protocolHash)
      .bind(3, stimuli::toJson(manifest).dump())
      .bind(4, nowUtc())
      .run();
  const std::int64_t setId = m_db.lastInsertRowid();
  auto stim = m_db.prepare(
      "INSERT INTO stimuli(set_id, stimulus_id, seed, space, params, files) VALUES (?, ?, ?, ?, ?, "
      "?)");
  for (const auto& s : manifest.stimuli) {
    json files = json::array();
    for (const auto& f : s.files)
      files.push_back(
          {{"path", f.path}, {"role", f.role}, {"frame", f.frame}, {"sha256", f.sha256}});
    stim.bind(1, setId)
        .bind(2, s.id)
        .bind(3, std::to_string(s.seed))
        .bind(4, json(s.space).dump())
        .bind(5, s.params.dump())
        .bind(6, files.dump())
        .run();
  }
  return setId;
}

std::int64_t Store::upsertParticipant(const std::string& code) {
  auto ins = m_db.prepare("INSERT OR IGNORE INTO participants(code, created_utc) VALUES (?, ?)");
  ins.bind(1, code).bind(2, nowUtc()).run();
  auto sel = m_db.prepare("SELECT id FROM participants WHERE code = ?");
  sel.bind(1, code);
  APPARATUS_CHECK(sel.step());
  return sel.columnInt(0);
}

std::int64_t Store::createSession(const NewSession& ns, const std::vector<PlannedTrial>& plan) {
  APPARATUS_CHECK(ns.manifest != nullptr);
  APPARATUS_CHECK(!plan.empty());
  checkParticipantCode(ns.participant);
  sql::Transaction tx(m_db);
  const std::int64_t protocolId = upsertProtocol(ns.protocol);
  const std::int64_t setId = upsertStimulusSet(*ns.manifest);
  const std::int64_t participantId = upsertParticipant(ns.participant);
  const std::string now = nowUtc();
  auto ins = m_db.prepare(R"sql(
    INSERT INTO sessions(participant_id, protocol_id, stimulus_set_id, session_number,
                         counterbalance, seed, display_name, display_profile, software_version,
                         observer, status, trials_total, created_utc, updated_utc)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 'running', ?, ?, ?))sql");
  ins.bind(1, participantId)
      .bind(2, protocolId)
      .bind(3, setId)
      .bind(4, ns.sessionNumber)
      .bind(5, ns.counterbalance)
      .bind(6, std::to_string(ns.seed))
      .bind(7, ns.displayName)
      .bind(8, ns.displayProfile)
      .bind(9, ns.softwareVersion)
      .bind(10, ns.observer)
      .bind(11, int(plan.size()))
      .bind(12, now)
      .bind(13, now)
      .run();
  const std::int64_t sessionId = m_db.lastInsertRowid();
  auto trial = m_db.prepare(R"sql(
    INSERT INTO trials(session_id, idx, block, kind, practice, repetition, stimulus_0, stimulus_1,
                       target_position, break_before)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?))sql");
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const PlannedTrial& t = plan[i];
    APPARATUS_CHECK_EQ(t.index, int(i));
    APPARATUS_CHECK(t.stimulusIds.size() == (t.kind == TrialKind::Rating ? 1u : 2u));
    trial.bind(1, sessionId)
        .bind(2, t.index)
        .bind(3, t.block)
        .bind(4, toString(t.kind))
        .bind(5, t.practice ? 1 : 0)
        .bind(6, t.repetition)
        .bind(7, t.stimulusIds[0]);
    if (t.stimulusIds.size() > 1)
      trial.bind(8, t.stimulusIds[1]);
    else
      trial.bindNull(8);
    if (t.targetPosition >= 0)
      trial.bind(9, t.targetPosition);
    else
      trial.bindNull(9);
    trial.bind(10, t.breakBefore ? 1 : 0).run();
  }
  tx.commit();
  return sessionId;
}

void Store::setStatus(std::int64_t sessionId, SessionStatus status) {
  sql::Transaction tx(m_db);
  auto s = m_db.prepare("UPDATE sessions SET status = ?, updated_utc = ? WHERE id = ?");
  s.bind(1, toString(status)).bind(2, nowUtc()).bind(3, sessionId).run();
  APPARATUS_CHECK_EQ(m_db.changes(), 1);
  tx.commit();
}

ProtocolRecord Store::protocolOf(std::int64_t sessionId) {
  auto s = m_db.prepare(
      "SELECT pr.name, pr.hash, pr.text FROM sessions s JOIN protocols pr ON pr.id = s.protocol_id "
      "WHERE s.id = ?");
  s.bind(1, sessionId);
  if (!s.step()) throw core::InternalError(fmt::format("no session {} in the store", sessionId));
  return {s.columnText(0), s.columnText(1), s.columnText(2)};
}

stimuli::Manifest Store::stimulusSetOf(std::int64_t sessionId) {
  auto s = m_db.prepare(
      "SELECT ss.manifest FROM sessions s JOIN stimulus_sets ss ON ss.id = s.stimulus_set_id "
      "WHERE s.id = ?");
  s.bind(1, sessionId);
  if (!s.step()) throw core::InternalError(fmt::format("no session {} in the store", sessionId));
  json manifest = json::parse(s.columnText(0), nullptr, false);
  if (manifest.is_discarded())
    throw core::Error("store.damaged",
                      fmt::format("the stimulus set of session {} is not valid JSON", sessionId),
                      core::FileLoc{file().string()},
                      "the database is damaged; check it with `apparatus sessions --check`");
  return stimuli::manifestFromJson(manifest, file().string());
}

// ---------------------------------------------------------------------------------------------
// Plan and progress

std::vector<PlannedTrial> Store::plan(std::int64_t sessionId) {
  auto s = m_db.prepare(R"sql(
    SELECT idx, block, kind, practice, repetition, stimulus_0, stimulus_1, target_position,
           break_before
    FROM trials WHERE session_id = ? ORDER BY idx)sql");
  s.bind(1, sessionId);
  std::vector<PlannedTrial> out;
  while (s.step()) {
    PlannedTrial t;
    t.index = int(s.columnInt(0));
    t.block = int(s.columnInt(1));
    t.kind = s.columnText(2) == "rating" ? TrialKind::Rating : TrialKind::TwoAfc;
    t.practice = s.columnInt(3) != 0;
    t.repetition = int(s.columnInt(4));
    t.stimulusIds.push_back(s.columnText(5));
    if (!s.isNull(6)) t.stimulusIds.push_back(s.columnText(6));
    t.targetPosition = s.isNull(7) ? -1 : int(s.columnInt(7));
    t.breakBefore = s.columnInt(8) != 0;
    out.push_back(std::move(t));
  }
  return out;
}

std::optional<int> Store::firstPendingTrial(std::int64_t sessionId) {
  auto s = m_db.prepare("SELECT MIN(idx) FROM trials WHERE session_id = ? AND done = 0");
  s.bind(1, sessionId);
  APPARATUS_CHECK(s.step());
  if (s.isNull(0)) return std::nullopt;
  return int(s.columnInt(0));
}

std::vector<int> Store::completedTrials(std::int64_t sessionId) {
  auto s = m_db.prepare("SELECT idx FROM trials WHERE session_id = ? AND done = 1 ORDER BY idx");
  s.bind(1, sessionId);
  std::vector<int> out;
  while (s.step()) out.push_back(int(s.columnInt(0)));
  return out;
}

void Store::commitTrial(std::int64_t sessionId, const PlannedTrial& trial,
                        const TrialResult& result) {
  APPARATUS_CHECK(!result.aborted);
  const bool answered = !result.timedOut;
  if (answered && trial.kind == TrialKind::Rating) APPARATUS_CHECK(!result.ratings.empty());
  if (answered && trial.kind == TrialKind::TwoAfc) APPARATUS_CHECK(result.choice.has_value());
  const std::string onsetUtc = formatUtc(result.onsetUtcNs);
  const std::string now = nowUtc();

  sql::Transaction tx(m_db);
  auto upd = m_db.prepare(R"sql(
    UPDATE trials SET done = 1, timed_out = ?, onset_ns = ?, onset_utc = ?, response_ns = ?,
                      rt_ms = ?, flips = ?, dropped_frames = ?, refresh_hz = ?,
                      mean_interval_ms = ?, max_late_ms = ?, committed_utc = ?
    WHERE session_id = ? AND idx = ? AND done = 0)sql");
  const FlipSummary& fs = result.flipSummary;
  upd.bind(1, result.timedOut ? 1 : 0)
      .bind(2, result.onsetNs)
      .bind(3, onsetUtc)
      .bind(4, result.responseNs)
      .bind(5, result.rtMs)
      .bind(6, fs.flips)
      .bind(7, fs.droppedFrames)
      .bind(8, fs.refreshHz)
      .bind(9, fs.meanIntervalMs)
      .bind(10, fs.maxLateMs)
      .bind(11, now)
      .bind(12, sessionId)
      .bind(13, trial.index)
      .run();
  if (m_db.changes() != 1)
    throw core::InternalError(fmt::format("trial {} of session {} is unknown or already committed",
                                          trial.index, sessionId));

  auto resp = m_db.prepare(R"sql(
    INSERT INTO responses(session_id, trial_idx, scale, value, choice_position, choice_key, correct,
                          onset_ns, onset_utc, first_touch_ns, last_change_ns, changes, response_ns,
                          rt_ms, dropped_frames)
    VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?))sql");
  auto common = [&](sql::Statement& s) {
    s.bind(1, sessionId).bind(2, trial.index);
    s.bind(8, result.onsetNs).bind(9, onsetUtc).bind(13, result.responseNs).bind(14, result.rtMs);
    s.bind(15, fs.droppedFrames);
  };
  if (answered && trial.kind == TrialKind::Rating) {
    for (const ScaleRating& r : result.ratings) {
      APPARATUS_CHECK(r.value >= 0.0 && r.value <= 1.0);
      common(resp);
      resp.bind(3, r.scale).bind(4, r.value).bindNull(5).bindNull(6).bindNull(7);
      resp.bind(10, r.firstTouchNs).bind(11, r.lastChangeNs).bind(12, r.changes);
      resp.run();
    }
  } else if (answered) {
    const Choice& c = *result.choice;
    APPARATUS_CHECK(c.position == 0 || c.position == 1);
    common(resp);
    resp.bindNull(3).bindNull(4).bind(5, c.position).bind(6, c.key);
    if (trial.targetPosition >= 0)
      resp.bind(7, c.position == trial.targetPosition ? 1 : 0);
    else
      resp.bindNull(7);
    resp.bindNull(10).bindNull(11).bindNull(12);
    resp.run();
  }

  if (!result.flips.empty()) {
    auto flip = m_db.prepare(R"sql(
      INSERT INTO flips(session_id, trial_idx, seq, position, frame, intended_ns, measured_ns)
      VALUES (?, ?, ?, ?, ?, ?, ?))sql");
    for (std::size_t i = 0; i < result.flips.size(); ++i) {
      const FlipRecord& f = result.flips[i];
      flip.bind(1, sessionId)
          .bind(2, trial.index)
          .bind(3, std::int64_t(i))
          .bind(4, f.position)
          .bind(5, f.frame)
          .bind(6, f.intendedNs)
          .bind(7, f.measuredNs)
          .run();
    }
  }

  auto ev = m_db.prepare(
      "INSERT INTO events(session_id, trial_idx, kind, steady_ns, utc, detail) VALUES (?, ?, ?, ?, "
      "?, ?)");
  for (const PresenterEvent& e : result.events) {
    ev.bind(1, sessionId).bind(2, trial.index).bind(3, e.kind).bind(4, e.steadyNs);
    ev.bind(5, formatUtc(e.utcNs)).bind(6, e.detail).run();
  }
  auto touch = m_db.prepare("UPDATE sessions SET updated_utc = ? WHERE id = ?");
  touch.bind(1, now).bind(2, sessionId).run();
  tx.commit();
}

void Store::addEvent(std::int64_t sessionId, std::optional<int> trialIndex,
                     const PresenterEvent& e) {
  sql::Transaction tx(m_db);
  auto ev = m_db.prepare(
      "INSERT INTO events(session_id, trial_idx, kind, steady_ns, utc, detail) VALUES (?, ?, ?, ?, "
      "?, ?)");
  ev.bind(1, sessionId).bind(2, trialIndex).bind(3, e.kind).bind(4, e.steadyNs);
  ev.bind(5, formatUtc(e.utcNs)).bind(6, e.detail).run();
  tx.commit();
}

// ---------------------------------------------------------------------------------------------
// Read side

std::vector<ResponseRecord> Store::responses(std::int64_t sessionId) {
  auto s = m_db.prepare(R"sql(
    SELECT r.session_id, r.trial_idx, t.practice, t.kind, r.scale, r.value, r.choice_position,
           r.choice_key, r.correct, r.onset_ns, r.onset_utc, r.first_touch_ns, r.last_change_ns,
           r.response_ns, r.rt_ms, r.dropped_frames
    FROM responses r JOIN trials t ON t.session_id = r.session_id AND t.idx = r.trial_idx
    WHERE r.session_id = ? ORDER BY r.trial_idx, r.id)sql");
  s.bind(1, sessionId);
  std::vector<ResponseRecord> out;
  while (s.step()) {
    ResponseRecord r;
    r.sessionId = s.columnInt(0);
    r.trialIndex = int(s.columnInt(1));
    r.practice = s.columnInt(2) != 0;
    r.kind = s.columnText(3) == "rating" ? TrialKind::Rating : TrialKind::TwoAfc;
    r.scale = s.columnText(4);
    r.value = s.columnOptionalDouble(5);
    if (auto p = s.columnOptionalInt(6)) r.choicePosition = int(*p);
    r.choiceKey = s.columnText(7);
    if (auto c = s.columnOptionalInt(8)) r.correct = *c != 0;
    r.onsetNs = s.columnInt(9);
    r.onsetUtc = s.columnText(10);
    r.firstTouchNs = s.columnOptionalInt(11);
    r.lastChangeNs = s.columnOptionalInt(12);
    r.responseNs = s.columnInt(13);
    r.rtMs = s.columnDouble(14);
    r.droppedFrames = int(s.columnInt(15));
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<EventRecord> Store::events(std::int64_t sessionId) {
  auto s = m_db.prepare(
      "SELECT session_id, trial_idx, kind, steady_ns, utc, detail FROM events WHERE session_id = ? "
      "ORDER BY id");
  s.bind(1, sessionId);
  std::vector<EventRecord> out;
  while (s.step()) {
    EventRecord e;
    e.sessionId = s.columnInt(0);
    if (auto t = s.columnOptionalInt(1)) e.trialIndex = int(*t);
    e.kind = s.columnText(2);
    e.steadyNs = s.columnInt(3);
    e.utc = s.columnText(4);
    e.detail = s.columnText(5);
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<TrialTimingRecord> Store::trialTimings(std::int64_t sessionId) {
  auto s = m_db.prepare(
      "SELECT idx, practice, timed_out, flips, dropped_frames, refresh_hz, mean_interval_ms, "
      "max_late_ms FROM trials WHERE session_id = ? AND done = 1 ORDER BY idx");
  s.bind(1, sessionId);
  std::vector<TrialTimingRecord> out;
  while (s.step()) {
    TrialTimingRecord t;
    t.trialIndex = int(s.columnInt(0));
    t.practice = s.columnInt(1) != 0;
    t.timedOut = s.columnOptionalInt(2).value_or(0) != 0;
    t.flips.flips = int(s.columnOptionalInt(3).value_or(0));
    t.flips.droppedFrames = int(s.columnOptionalInt(4).value_or(0));
    t.flips.refreshHz = s.columnOptionalDouble(5).value_or(0);
    t.flips.meanIntervalMs = s.columnOptionalDouble(6).value_or(0);
    t.flips.maxLateMs = s.columnOptionalDouble(7).value_or(0);
    out.push_back(t);
  }
  return out;
}

int Store::flipCount(std::int64_t sessionId, int trialIndex) {
  auto s = m_db.prepare("SELECT COUNT(*) FROM flips WHERE session_id = ? AND trial_idx = ?");
  s.bind(1, sessionId).bind(2, trialIndex);
  APPARATUS_CHECK(s.step());
  return int(s.columnInt(0));
}

}  // namespace apparatus::experiments
