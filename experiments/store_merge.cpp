#include "experiments/store_merge.hpp"

#include "core/error.hpp"
#include "core/sha256.hpp"
#include "experiments/presenter.hpp"
#include "experiments/sqlite.hpp"
#include "experiments/store.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <set>

namespace apparatus::experiments {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The tables that hang off a session, with the order that makes their rows canonical.
struct ChildTable {
  const char* name;
  const char* order;
};
constexpr ChildTable kChildTables[] = {
    {"trials", "idx"},
    {"responses", "id"},
    {"flips", "trial_idx, seq"},
    {"events", "id"},
};

// Columns of `table` in `schema`, in declaration order.
std::vector<std::string> columnsOf(sql::Database& db, const std::string& schema,
                                   const std::string& table) {
  auto s = db.prepare("SELECT name FROM pragma_table_info(?, ?) ORDER BY cid");
  s.bind(1, table).bind(2, schema);
  std::vector<std::string> out;
  while (s.step()) out.push_back(s.columnText(0));
  return out;
}

std::vector<std::string> without(std::vector<std::string> columns,
                                 const std::set<std::string>& drop) {
  columns.erase(std::remove_if(columns.begin(), columns.end(),
                               [&](const std::string& c) { return drop.count(c) > 0; }),
                columns.end());
  return columns;
}

std::string joined(const std::vector<std::string>& columns, const std::string& prefix = "") {
  std::string out;
  for (const auto& c : columns) {
    if (!out.empty()) out += ", ";
    out += prefix + c;
  }
  return out;
}

// One text value per row that keeps every value's type and exact value (quote() writes reals
// with enough digits to read back the same double).
std::string quotedRow(const std::vector<std::string>& columns, const std::string& prefix) {
  std::string out;
  for (const auto& c : columns) {
    if (!out.empty()) out += " || ',' || ";
    out += "quote(" + prefix + c + ")";
  }
  return out;
}

// A file name for ATTACH that opens the input read-only: a URI with mode=ro where this SQLite
// reads URIs (Debian's does), else the plain path (the input is then only read, never written).
std::string attachName(sql::Database& db, const fs::path& file) {
  const std::string path = fs::absolute(file).lexically_normal().string();
  if (db.queryInt("SELECT sqlite_compileoption_used('USE_URI')") == 0) return path;
  std::string uri = "file:";
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~')
      uri += char(c);
    else
      uri += fmt::format("%{:02X}", int(c));
  }
  return uri + "?mode=ro";
}

// Attaches an input as `src` for the lifetime of the object. Statements on `src` must be
// finished before it goes out of scope (SQLite refuses to detach a database in use).
class Attached {
 public:
  Attached(sql::Database& db, const fs::path& file) : m_db(db) {
    auto s = m_db.prepare("ATTACH DATABASE ? AS src");
    s.bind(1, attachName(db, file)).run();
  }
  ~Attached() {
    try {
      m_db.exec("DETACH DATABASE src");
    } catch (...) {
      // Closing the connection detaches it in any case.
    }
  }
  Attached(const Attached&) = delete;
  Attached& operator=(const Attached&) = delete;

 private:
  sql::Database& m_db;
};

struct SourceSession {
  std::size_t input = 0;
  std::int64_t id = 0;  // in the input
  std::string participant;
  std::string participantCreatedUtc;
  std::string protocolName;
  std::string protocolHash;
  std::string setHash;
  int sessionNumber = 0;
  std::string createdUtc;
  std::string fingerprint;  // SHA-256 of every stored value of the session and its rows
};

// What one input contributes, and where everything the merged file holds comes from.
struct Origin {
  std::size_t input = 0;
  std::int64_t newId = 0;
};

// Removes the temporary output (and its WAL files) unless released.
class TemporaryFile {
 public:
  explicit TemporaryFile(fs::path path) : m_path(std::move(path)) {}
  ~TemporaryFile() {
    if (m_path.empty()) return;
    std::error_code ec;
    for (const char* suffix : {"", "-wal", "-shm", "-journal"})
      fs::remove(fs::path(m_path.string() + suffix), ec);
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  const fs::path& path() const { return m_path; }

 private:
  fs::path m_path;
};

std::string shortHash(const std::string& hash) {
  return hash.substr(0, 12);
}

}  // namespace

StoreMergeReport mergeStores(const fs::path& out, const std::vector<fs::path>& inputs) {
  const auto start = std::chrono::steady_clock::now();
  if (inputs.empty())
    throw core::Error("merge-db.no-input", "no input database given", {},
                      "name the study databases to merge after OUT");
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) {
    const fs::path p = out.string() + suffix;
    if (fs::exists(fs::symlink_status(p, ec)))
      throw core::Error("merge-db.out-exists",
                        std::string(*suffix ? "a stale " : "") + "file of that name already exists",
                        core::FileLoc{p.string()},
                        *suffix ? "remove it (it belongs to no database), or choose another name"
                                : "merge into a new file; merge-db never overwrites a database");
  }

  // Every input must be an intact apparatus study at the current schema version.
  for (const auto& file : inputs) {
    Store::Options options;
    options.readOnly = true;
    options.integrityCheck = true;
    Store::open(file, options);
  }

  // The output starts as an empty Store (schema, application id, WAL, mode 0600) under a
  // temporary name in OUT's folder, so that the final link is a rename on one file system.
  const fs::path folder = out.has_parent_path() ? out.parent_path() : fs::path(".");
  const fs::path temporaryPath =
      folder / fmt::format(".{}.merge-{}", out.filename().string(), ::getpid());
  for (const char* suffix : {"", "-wal", "-shm"})
    fs::remove(fs::path(temporaryPath.string() + suffix), ec);  // left by a killed merge
  TemporaryFile temporary(temporaryPath);
  Store::open(temporary.path());
  sql::Database db(temporary.path(), sql::Database::Mode::ReadWrite, 3000);
  db.exec("PRAGMA synchronous=FULL");
  // Rows arrive input by input while ids follow the merged order; the references are checked
  // once at the end (foreign_key_check) instead of row by row.
  db.exec("PRAGMA foreign_keys=OFF");

  const std::vector<std::string> tables = {"protocols",    "stimulus_sets", "stimuli",
                                           "participants", "sessions",      "trials",
                                           "responses",    "flips",         "events"};
  std::map<std::string, std::vector<std::string>> columns;
  for (const auto& t : tables) columns[t] = columnsOf(db, "main", t);
  std::map<std::string, std::vector<std::string>> childColumns;
  for (const auto& child : kChildTables)
    childColumns[child.name] = without(columns[child.name], {"id", "session_id"});
  const std::vector<std::string> sessionColumns =
      without(columns["sessions"], {"id", "participant_id", "protocol_id", "stimulus_set_id"});

  StoreMergeReport report;

  // ---- pass 1: read every input's sessions, fingerprint them, check that they agree -------
  std::vector<SourceSession> chosen;
  std::map<std::string, std::size_t> byKey;  // participant, protocol, session number
  struct Seen {
    std::string hash;
    std::size_t input;
  };
  std::map<std::string, Seen> protocolOfName;  // protocol name -> hash
  std::map<std::string, Seen> setOfProtocol;   // protocol hash -> stimulus-set content hash
  std::map<std::string, std::string> participantCreated;  // code -> earliest created_utc

  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const fs::path& file = inputs[k];
    StoreMergeInput summary;
    summary.file = file;
    Attached attached(db, file);
    for (const auto& t : tables) {
      if (columnsOf(db, "src", t) != columns[t])
        throw core::Error("merge-db.schema",
                          fmt::format("its table '{}' has other columns than this apparatus's "
                                      "schema version {}",
                                      t, kSchemaVersion),
                          core::FileLoc{file.string()},
                          "merge only databases written by apparatus, unchanged");
    }
    std::vector<SourceSession> sessions;
    {
      auto s = db.prepare(R"sql(
        SELECT s.id, p.code, p.created_utc, pr.name, pr.hash, ss.content_hash, s.session_number,
               s.created_utc
        FROM src.sessions s
        JOIN src.participants p ON p.id = s.participant_id
        JOIN src.protocols pr ON pr.id = s.protocol_id
        JOIN src.stimulus_sets ss ON ss.id = s.stimulus_set_id
        ORDER BY s.id)sql");
      while (s.step()) {
        SourceSession r;
        r.input = k;
        r.id = s.columnInt(0);
        r.participant = s.columnText(1);
        r.participantCreatedUtc = s.columnText(2);
        r.protocolName = s.columnText(3);
        r.protocolHash = s.columnText(4);
        r.setHash = s.columnText(5);
        r.sessionNumber = int(s.columnInt(6));
        r.createdUtc = s.columnText(7);
        sessions.push_back(std::move(r));
      }
    }
    // A session missing its participant, protocol or set would drop out of the join above.
    if (db.queryInt("SELECT COUNT(*) FROM src.sessions") != std::int64_t(sessions.size()))
      throw core::Error("merge-db.schema", "some sessions reference rows that do not exist",
                        core::FileLoc{file.string()},
                        "check it with `apparatus sessions --check FILE`");

    auto sessionRow = db.prepare(fmt::format(R"sql(
      SELECT quote(p.code) || ',' || quote(pr.hash) || ',' || quote(ss.content_hash) || ',' || {}
      FROM src.sessions s
      JOIN src.participants p ON p.id = s.participant_id
      JOIN src.protocols pr ON pr.id = s.protocol_id
      JOIN src.stimulus_sets ss ON ss.id = s.stimulus_set_id
      WHERE s.id = ?)sql",
                                             quotedRow(sessionColumns, "s.")));
    std::vector<sql::Statement> childRows;
    for (const auto& child : kChildTables)
      childRows.push_back(db.prepare(
          fmt::format("SELECT {} FROM src.{} WHERE session_id = ? ORDER BY {}",
                      quotedRow(childColumns[child.name], ""), child.name, child.order)));

    for (SourceSession& r : sessions) {
      // The protocol and the stimulus set must be the same for every session of a protocol.
      auto [p, newName] = protocolOfName.emplace(r.protocolName, Seen{r.protocolHash, k});
      if (!newName && p->second.hash != r.protocolHash)
        throw core::Error(
            "merge-db.protocol-mismatch",
            fmt::format("sessions of protocol '{}' ran with another protocol text here (hash {}) "
                        "than in {} (hash {})",
                        r.protocolName, shortHash(r.protocolHash), inputs[p->second.input].string(),
                        shortHash(p->second.hash)),
            core::FileLoc{file.string()},
            "merge only sessions of one version of the protocol; give an edited protocol a new "
            "name, or analyse the databases separately");
      auto [set, newSet] = setOfProtocol.emplace(r.protocolHash, Seen{r.setHash, k});
      if (!newSet && set->second.hash != r.setHash)
        throw core::Error(
            "merge-db.stimuli-mismatch",
            fmt::format("sessions of protocol '{}' showed another stimulus set here (manifest "
                        "hash {}) than in {} (hash {})",
                        r.protocolName, shortHash(r.setHash), inputs[set->second.input].string(),
                        shortHash(set->second.hash)),
            core::FileLoc{file.string()},
            "run every machine with the same stimulus set: generate it once and copy the "
            "folder (`apparatus verify DIR` checks a copy)");

      std::string text;
      sessionRow.bind(1, r.id);
      while (sessionRow.step()) text += sessionRow.columnText(0) + "\n";
      sessionRow.reset();
      for (std::size_t c = 0; c < childRows.size(); ++c) {
        text += std::string("#") + kChildTables[c].name + "\n";
        childRows[c].bind(1, r.id);
        while (childRows[c].step()) text += childRows[c].columnText(0) + "\n";
        childRows[c].reset();
      }
      r.fingerprint = core::sha256Hex(text);

      auto [created, newCode] = participantCreated.emplace(r.participant, r.participantCreatedUtc);
      if (!newCode) created->second = std::min(created->second, r.participantCreatedUtc);

      ++summary.sessions;
      const std::string key =
          fmt::format("{}\n{}\n{}", r.participant, r.protocolName, r.sessionNumber);
      auto [at, fresh] = byKey.emplace(key, chosen.size());
      if (fresh) {
        chosen.push_back(std::move(r));
        continue;
      }
      const SourceSession& first = chosen[at->second];
      if (first.fingerprint != r.fingerprint)
        throw core::Error(
            "merge-db.participant-conflict",
            fmt::format("participant '{}' has a session {} of '{}' here and in {}, with "
                        "different data",
                        r.participant, r.sessionNumber, r.protocolName,
                        inputs[first.input].string()),
            core::FileLoc{file.string()},
            "if they are two people, the code was given twice: recode one of them in its "
            "database before merging; if one file is an older copy of the other, merge only the "
            "newer one");
      ++summary.duplicates;
      ++report.duplicateSessions;
    }
    report.inputs.push_back(summary);
  }

  // ---- the merged order: sessions by start time; everything else by first use ------------
  std::stable_sort(chosen.begin(), chosen.end(),
                   [](const SourceSession& a, const SourceSession& b) {
                     if (a.createdUtc != b.createdUtc) return a.createdUtc < b.createdUtc;
                     if (a.input != b.input) return a.input < b.input;
                     return a.id < b.id;
                   });
  std::map<std::string, Origin> protocols, sets, participants;
  auto place = [](std::map<std::string, Origin>& table, const std::string& key, std::size_t input) {
    table.emplace(key, Origin{input, std::int64_t(table.size()) + 1});
  };
  for (const auto& r : chosen) {
    if (!protocols.count(r.protocolHash)) report.protocols.push_back(r.protocolName);
    place(protocols, r.protocolHash, r.input);
    place(sets, r.setHash, r.input);
    place(participants, r.participant, r.input);
  }

  // ---- pass 2: copy each input's share under the merged ids --------------------------------
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    Attached attached(db, inputs[k]);
    sql::Transaction tx(db);
    {
      const auto protocolCols = without(columns["protocols"], {"id"});
      auto copyProtocol = db.prepare(
          fmt::format("INSERT INTO main.protocols(id, {0}) SELECT ?, {0} FROM src.protocols "
                      "WHERE hash = ?",
                      joined(protocolCols)));
      for (const auto& [hash, origin] : protocols) {
        if (origin.input != k) continue;
        copyProtocol.bind(1, origin.newId).bind(2, hash).run();
        APPARATUS_CHECK_EQ(db.changes(), 1);
      }

      const auto setCols = without(columns["stimulus_sets"], {"id"});
      const auto stimulusCols = without(columns["stimuli"], {"set_id"});
      auto copySet = db.prepare(fmt::format(
          "INSERT INTO main.stimulus_sets(id, {0}) SELECT ?, {0} FROM src.stimulus_sets WHERE "
          "content_hash = ?",
          joined(setCols)));
      auto copyStimuli = db.prepare(
          fmt::format("INSERT INTO main.stimuli(set_id, {0}) SELECT ?, {1} FROM src.stimuli s JOIN "
                      "src.stimulus_sets ss ON ss.id = s.set_id WHERE ss.content_hash = ? ORDER BY "
                      "s.stimulus_id",
                      joined(stimulusCols), joined(stimulusCols, "s.")));
      for (const auto& [hash, origin] : sets) {
        if (origin.input != k) continue;
        copySet.bind(1, origin.newId).bind(2, hash).run();
        APPARATUS_CHECK_EQ(db.changes(), 1);
        copyStimuli.bind(1, origin.newId).bind(2, hash).run();
      }

      const auto participantCols = without(columns["participants"], {"id"});
      auto copyParticipant = db.prepare(fmt::format(
          "INSERT INTO main.participants(id, {0}) SELECT ?, {0} FROM src.participants WHERE "
          "code = ?",
          joined(participantCols)));
      auto earliest = db.prepare("UPDATE main.participants SET created_utc = ? WHERE id = ?");
      for (const auto& [code, origin] : participants) {
        if (origin.input != k) continue;
        copyParticipant.bind(1, origin.newId).bind(2, code).run();
        APPARATUS_CHECK_EQ(db.changes(), 1);
        earliest.bind(1, participantCreated.at(code)).bind(2, origin.newId).run();
      }

      auto copySession = db.prepare(fmt::format(
          "INSERT INTO main.sessions(id, participant_id, protocol_id, stimulus_set_id, {0}) "
          "SELECT ?, ?, ?, ?, {0} FROM src.sessions WHERE id = ?",
          joined(sessionColumns)));
      std::vector<sql::Statement> copyChildren;
      for (const auto& child : kChildTables) {
        const auto& cols = childColumns[child.name];
        copyChildren.push_back(db.prepare(fmt::format(
            "INSERT INTO main.{0}(session_id, {1}) SELECT ?, {1} FROM src.{0} WHERE session_id = ? "
            "ORDER BY {2}",
            child.name, joined(cols), child.order)));
      }
      for (std::size_t i = 0; i < chosen.size(); ++i) {
        const SourceSession& r = chosen[i];
        if (r.input != k) continue;
        const std::int64_t newId = std::int64_t(i) + 1;
        copySession.bind(1, newId)
            .bind(2, participants.at(r.participant).newId)
            .bind(3, protocols.at(r.protocolHash).newId)
            .bind(4, sets.at(r.setHash).newId)
            .bind(5, r.id)
            .run();
        APPARATUS_CHECK_EQ(db.changes(), 1);
        for (auto& copy : copyChildren) copy.bind(1, newId).bind(2, r.id).run();
      }
    }
    tx.commit();
  }

  // ---- check, record the provenance, and put the file in place ----------------------------
  {
    auto s = db.prepare("PRAGMA main.foreign_key_check");
    if (s.step())
      throw core::InternalError(
          fmt::format("merged database breaks a reference in table '{}'", s.columnText(0)));
  }
  {
    sql::Transaction tx(db);
    json from = json::array();
    for (const auto& in : report.inputs)
      from.push_back(
          {{"file", in.file.string()}, {"sessions", in.sessions}, {"duplicates", in.duplicates}});
    auto put = db.prepare("INSERT OR REPLACE INTO main.meta(key, value) VALUES (?, ?)");
    put.bind(1, "merged_from").bind(2, from.dump()).run();
    put.bind(1, "merged_utc").bind(2, formatUtc(utcNowNs())).run();
    tx.commit();
  }
  report.sessions = int(chosen.size());
  report.participants = int(participants.size());
  report.trials = db.queryInt("SELECT COUNT(*) FROM main.trials");
  report.responses = db.queryInt("SELECT COUNT(*) FROM main.responses");
  report.events = db.queryInt("SELECT COUNT(*) FROM main.events");
  report.flips = db.queryInt("SELECT COUNT(*) FROM main.flips");
  report.sharedRows = int(db.queryInt(
      "SELECT COUNT(*) FROM (SELECT 1 FROM main.sessions GROUP BY protocol_id, counterbalance "
      "HAVING COUNT(DISTINCT participant_id) > 1)"));
  {
    auto s = db.prepare("PRAGMA main.integrity_check");
    std::string result;
    while (s.step()) result += (result.empty() ? "" : "; ") + s.columnText(0);
    if (result != "ok")
      throw core::InternalError("merged database fails integrity_check: " + result.substr(0, 400));
    report.integrity = result;
  }
  // Fold the WAL into the file so that the database is one self-contained file.
  db.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  db = sql::Database();

  if (::link(temporary.path().c_str(), out.c_str()) != 0) {
    const int err = errno;
    if (err == EEXIST)
      throw core::Error("merge-db.out-exists", "a file of that name appeared during the merge",
                        core::FileLoc{out.string()}, "merge into a new file");
    throw core::Error("merge-db.write",
                      fmt::format("cannot create the merged database: {}", std::strerror(err)),
                      core::FileLoc{out.string()},
                      "check that the folder is writable and on a local file system");
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace apparatus::experiments
