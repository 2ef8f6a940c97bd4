// Store: the study database (SQLite), the only place a response counts as logged.
//
// Durability. Every connection runs with journal_mode=WAL and synchronous=FULL, read back
// after setting them; a trial's responses, flips and events go in one transaction that has
// committed (and so reached the disk) before the runner shows the next trial. Killing the
// process at any moment loses no committed trial, and a resumed session continues at the
// first trial without a committed result, reading the plan back from `trials`.
//
// Tables (schema version kSchemaVersion; older files are migrated when opened for writing):
//   meta          key/value: schema_version, created_utc, created_by (software version)
//   protocols     name, hash (SHA-256 of the text), text
//   stimulus_sets content hash of the manifest, protocol hash, manifest JSON
//   stimuli       per set: stimulus id, seed, space and params (JSON), files with SHA-256
//   participants  pseudonymous code only (experiments/participant.hpp)
//   sessions      participant, protocol, stimulus set, session number, counterbalancing row,
//                 seed, display profile, software version, observer model, status, times
//   trials        the plan (index, block, kind, practice, repetition, stimuli, target, break)
//                 and, once answered, onset/response times and the flip summary
//   responses     one row per rating scale or 2AFC choice with onset, first touch, response
//                 times, RT and dropped frames
//   flips         per-flip intended and measured times of a trial (version 2)
//   events        session events: start, resume, pause, focus lost, escape, abort, complete
//
// Privacy: database files are created with mode 0600; participants are codes, never names.
#pragma once

#include "experiments/presenter.hpp"
#include "experiments/sqlite.hpp"
#include "experiments/trial.hpp"
#include "stimuli/manifest.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace apparatus::experiments {

inline constexpr int kSchemaVersion = 2;
// PRAGMA application_id of an apparatus study database ("APPA").
inline constexpr std::int32_t kApplicationId = 0x41505041;

enum class SessionStatus { Running, Aborted, Completed };
const char* toString(SessionStatus status);

struct ProtocolRecord {
  std::string name;
  std::string hash;  // SHA-256 of the text
  std::string text;
};

// What a new session is made of; the Store fills in ids and times.
struct NewSession {
  std::string participant;  // pseudonymous code, checked by checkParticipantCode
  ProtocolRecord protocol;
  const stimuli::Manifest* manifest = nullptr;  // required
  int sessionNumber = 1;       // 1 for a participant's first session of this protocol
  int counterbalance = 0;      // latin-square row used by the plan
  std::uint64_t seed = 0;      // the plan's seed
  std::string displayProfile;  // text of the display profile (empty: defaults)
  std::string displayName;     // profile name or "simulated"
  std::string observer;        // simulated observer model name; empty for a person
  std::string softwareVersion;
};

struct SessionRecord {
  std::int64_t id = 0;
  std::string participant;
  std::string protocolName;
  std::string protocolHash;
  std::string stimulusSetHash;  // Manifest::contentHash()
  int sessionNumber = 1;
  int counterbalance = 0;
  std::uint64_t seed = 0;
  std::string displayName;
  std::string observer;
  std::string softwareVersion;
  SessionStatus status = SessionStatus::Running;
  std::string createdUtc;
  std::string updatedUtc;
  int trialsTotal = 0;
  int trialsDone = 0;
};

// One stored response row (read side, for `apparatus sessions`, tests and analysis).
struct ResponseRecord {
  std::int64_t sessionId = 0;
  int trialIndex = 0;
  bool practice = false;
  TrialKind kind = TrialKind::Rating;
  std::string scale;                  // rating: the scale name; 2AFC: empty
  std::optional<double> value;        // rating value in [0, 1]
  std::optional<int> choicePosition;  // 2AFC
  std::string choiceKey;
  std::optional<bool> correct;  // 2AFC with a target
  std::int64_t onsetNs = 0;
  std::string onsetUtc;
  std::optional<std::int64_t> firstTouchNs;
  std::optional<std::int64_t> lastChangeNs;
  std::int64_t responseNs = 0;
  double rtMs = 0;
  int droppedFrames = 0;
};

struct EventRecord {
  std::int64_t sessionId = 0;
  std::optional<int> trialIndex;
  std::string kind;
  std::int64_t steadyNs = 0;
  std::string utc;
  std::string detail;
};

// How one answered trial was presented (read side): its row of `trials`.
struct TrialTimingRecord {
  int trialIndex = 0;
  bool practice = false;
  bool timedOut = false;
  FlipSummary flips;  // refreshHz 0: unknown (simulated)
};

// UTC wall-clock nanoseconds as "2024-05-01T12:00:00.123456Z".
std::string formatUtc(std::int64_t utcNs);

class Store {
 public:
  struct Options {
    bool create = true;           // create the file when missing (mode 0600)
    bool readOnly = false;        // for listing and analysis; never migrates
    int busyTimeoutMs = 3000;     // wait this long for another process's lock
    bool integrityCheck = false;  // run PRAGMA integrity_check and refuse a damaged file
  };

  // Opens the database, checks that it is an apparatus store, migrates an older schema,
  // and confirms WAL + synchronous=FULL (writable stores). Throws Error("store.*").
  static Store open(const std::filesystem::path& file, const Options& options);
  static Store open(const std::filesystem::path& file) { return open(file, Options{}); }

  const std::filesystem::path& file() const { return m_db.file(); }
  int schemaVersion();
  // The pragmas as SQLite reports them now ("wal", 2 for FULL).
  std::string journalMode();
  int synchronousLevel();
  // "ok", or SQLite's list of problems.
  std::string integrityCheck();

  // --- sessions -------------------------------------------------------------------------
  // The participant's sessions of a protocol (by protocol name), oldest first.
  std::vector<SessionRecord> sessionsOf(const std::string& participant,
                                        const std::string& protocolName);
  // The most recent session of the participant for that protocol that is not completed.
  std::optional<SessionRecord> unfinishedSession(const std::string& participant,
                                                 const std::string& protocolName);
  // Number of participants with a session of this protocol: the next counterbalancing row.
  int participantsOf(const std::string& protocolName);
  std::vector<SessionRecord> sessions();
  SessionRecord session(std::int64_t sessionId);

  // Registers protocol, stimulus set, participant and session and writes the whole plan, in
  // one transaction. Returns the session id.
  std::int64_t createSession(const NewSession& session, const std::vector<PlannedTrial>& plan);
  void setStatus(std::int64_t sessionId, SessionStatus status);

  // --- the plan and its progress --------------------------------------------------------
  std::vector<PlannedTrial> plan(std::int64_t sessionId);
  // Index of the first trial without a committed result; nullopt when every trial is done.
  std::optional<int> firstPendingTrial(std::int64_t sessionId);
  std::vector<int> completedTrials(std::int64_t sessionId);
  // The stored protocol text of a session.
  ProtocolRecord protocolOf(std::int64_t sessionId);
  // The manifest of the stimulus set a session ran with, as stored when it started: every
  // stimulus's id, resolved parameters (with material correlates) and file hashes.
  stimuli::Manifest stimulusSetOf(std::int64_t sessionId);

  // Commits one answered trial: its responses (one row per scale or the choice), the flip
  // summary and records, and the trial's events, in a single transaction. A trial that was
  // already committed is a bug (InternalError): the runner never shows a trial twice.
  void commitTrial(std::int64_t sessionId, const PlannedTrial& trial, const TrialResult& result);
  // Commits one event outside a trial (start, resume, break, abort, complete).
  void addEvent(std::int64_t sessionId, std::optional<int> trialIndex, const PresenterEvent& event);

  // --- read side ------------------------------------------------------------------------
  std::vector<ResponseRecord> responses(std::int64_t sessionId);
  std::vector<EventRecord> events(std::int64_t sessionId);
  // The answered trials of a session, in plan order.
  std::vector<TrialTimingRecord> trialTimings(std::int64_t sessionId);
  int flipCount(std::int64_t sessionId, int trialIndex);

 private:
  explicit Store(sql::Database db) : m_db(std::move(db)) {}
  void configure(const Options& options);
  void migrate();
  std::int64_t upsertProtocol(const ProtocolRecord& protocol);
  std::int64_t upsertStimulusSet(const stimuli::Manifest& manifest);
  std::int64_t upsertParticipant(const std::string& code);
  SessionRecord readSession(sql::Statement& s);

  sql::Database m_db;
};

// The migration steps: step i brings a database from schema version i to i + 1. Exposed so
// that tests can build a database at an older version and check that opening upgrades it.
const std::vector<std::string>& schemaMigrations();

}  // namespace apparatus::experiments
