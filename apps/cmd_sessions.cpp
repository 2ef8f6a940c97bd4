// apparatus sessions STUDY.sqlite: the sessions a study database holds, their status and progress.
#include "analysis/load.hpp"
#include "apps/commands.hpp"
#include "experiments/store.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <memory>

namespace apparatus::apps {

void addSessionsCommand(CLI::App& app) {
  struct Options {
    std::string database;
    std::string participant;
    bool json = false;
    bool upgrade = false;
    bool check = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "sessions", "List the sessions of a study database: status and trials done");
  cmd->add_option("DATABASE", options->database, "Study database written by `apparatus run`")
      ->required();
  cmd->add_option("--participant", options->participant, "Only this participant's sessions");
  cmd->add_flag("--json", options->json, "Print JSON instead of a table");
  cmd->add_flag("--check", options->check, "Also run SQLite's integrity_check on the file");
  cmd->add_flag(
      "--upgrade", options->upgrade,
      "Migrate a database written by an older apparatus to the current schema (writes the file)");
  cmd->footer("Example:\n  apparatus sessions study.sqlite --participant P01");
  cmd->callback([options] {
    experiments::Store::Options open;
    open.create = false;
    open.readOnly = !options->upgrade;
    open.integrityCheck = options->check;
    experiments::Store store = experiments::Store::open(options->database, open);
    std::vector<experiments::SessionRecord> sessions;
    for (auto& s : store.sessions())
      if (options->participant.empty() || s.participant == options->participant)
        sessions.push_back(std::move(s));
    // How each ran, as the analysis report's "Sessions and timing" counts it.
    std::vector<analysis::SessionQuality> quality;
    for (const auto& s : sessions)
      quality.push_back(
          analysis::summariseSession(s, store.trialTimings(s.id), store.events(s.id)));

    if (options->json) {
      nlohmann::json all = nlohmann::json::array();
      for (std::size_t i = 0; i < sessions.size(); ++i) {
        const auto& s = sessions[i];
        const analysis::SessionQuality& q = quality[i];
        const bool measured = q.refreshHz > 0;
        nlohmann::json timing = {
            {"runs", q.runs},
            {"refresh_hz", measured ? nlohmann::json(q.refreshHz) : nlohmann::json()},
            {"flips", q.flips},
            {"dropped_frames", q.droppedFrames},
            {"trials_with_dropped_frames", q.trialsWithDrops},
            {"max_late_ms", measured ? nlohmann::json(q.maxLateMs) : nlohmann::json()},
            {"timed_out", q.timedOut},
            {"focus_lost", q.focusLosses},
            {"escapes", q.escapes},
            {"early_inputs", q.earlyInputs},
            {"late_onsets", q.lateOnsets},
            {"display", q.display}};
        all.push_back({{"id", s.id},
                       {"participant", s.participant},
                       {"protocol", s.protocolName},
                       {"protocol_hash", s.protocolHash},
                       {"stimulus_set_hash", s.stimulusSetHash},
                       {"session", s.sessionNumber},
                       {"counterbalance", s.counterbalance},
                       {"seed", std::to_string(s.seed)},
                       {"status", experiments::toString(s.status)},
                       {"trials_done", s.trialsDone},
                       {"trials_total", s.trialsTotal},
                       {"observer", s.observer},
                       {"display", s.displayName},
                       {"software_version", s.softwareVersion},
                       {"created_utc", s.createdUtc},
                       {"updated_utc", s.updatedUtc},
                       {"timing", timing}});
      }
      fmt::print("{}\n", nlohmann::json{{"database", options->database},
                                        {"schema_version", store.schemaVersion()},
                                        {"sessions", all}}
                             .dump(2));
      return;
    }
    fmt::print("{}: {} session{} (schema version {}{})\n", options->database, sessions.size(),
               sessions.size() == 1 ? "" : "s", store.schemaVersion(),
               options->check ? ", integrity ok" : "");
    if (sessions.empty()) return;
    fmt::print("  {:>4}  {:<12} {:<24} {:>3}  {:<9} {:>11}  {:<16} {:<20} {}\n", "id",
               "participant", "protocol", "#", "status", "trials", "dropped frames", "observer",
               "last change (UTC)");
    for (std::size_t i = 0; i < sessions.size(); ++i) {
      const auto& s = sessions[i];
      const analysis::SessionQuality& q = quality[i];
      const std::string dropped =
          q.refreshHz > 0 ? fmt::format("{} in {} trials", q.droppedFrames, q.trialsWithDrops)
                          : "-";
      fmt::print("  {:>4}  {:<12} {:<24} {:>3}  {:<9} {:>5}/{:<5}  {:<16} {:<20} {}\n", s.id,
                 s.participant, s.protocolName, s.sessionNumber, experiments::toString(s.status),
                 s.trialsDone, s.trialsTotal, dropped,
                 s.observer.empty() ? "person"
                                    : "simulated: " + s.observer.substr(0, s.observer.find(' ')),
                 s.updatedUtc.substr(0, 19));
    }
  });
}

}  // namespace apparatus::apps
