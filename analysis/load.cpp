#include "analysis/load.hpp"

#include "analysis/csv.hpp"
#include "analysis/stats.hpp"
#include "core/error.hpp"
#include "protocols/stimulus_spec.hpp"
#include "stimuli/manifest.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <map>
#include <set>

namespace apparatus::analysis {

namespace fs = std::filesystem;
using nlohmann::json;

void flattenParameters(const json& j, const std::string& prefix, StimulusInfo& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      flattenParameters(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      flattenParameters(j[i], fmt::format("{}[{}]", prefix, i), out);
  } else if (j.is_number()) {
    out.numeric[prefix] = j.get<double>();
  } else if (j.is_boolean()) {
    out.numeric[prefix] = j.get<bool>() ? 1.0 : 0.0;
  } else if (j.is_string()) {
    out.text[prefix] = j.get<std::string>();
  }
}

namespace {

StimulusInfo stimulusInfo(const std::string& id,
                          const std::vector<protocols::SpaceVariable>& variables,
                          const std::map<std::string, double>& space,
                          const std::map<std::string, std::string>& labels, const json& params,
                          const std::map<std::string, double>& derived) {
  StimulusInfo s;
  s.id = id;
  for (const auto& v : variables)
    if (auto it = space.find(v.name); it != space.end()) s.space.emplace_back(v.name, it->second);
  for (const auto& [name, value] : space) {
    bool listed = false;
    for (const auto& [n, x] : s.space) listed = listed || n == name;
    if (!listed) s.space.emplace_back(name, value);
  }
  for (const auto& [name, label] : labels) s.text[name] = label;
  if (params.is_object() && params.contains("stimulus"))
    flattenParameters(params["stimulus"], "", s);
  for (const auto& [name, value] : derived)
    if (!s.value(name)) s.numeric[name] = value;
  return s;
}

struct ChoiceLevel {
  std::string name;
  double value = kNaN;
  std::string condition;
};

std::string coordinateText(const StimulusInfo& s, const std::string& name, double value) {
  if (auto it = s.text.find(name); it != s.text.end()) return it->second;
  return csvNumber(value);
}

ChoiceLevel choiceLevel(const protocols::ExperimentSpec& e, const StimulusInfo* a,
                        const StimulusInfo* b, const std::vector<std::string>& spaceOrder) {
  ChoiceLevel out;
  std::string variable;
  if (!e.correct.variable.empty()) variable = e.correct.variable;
  else if (e.pairs.kind == protocols::PairingKind::Reference && !e.pairs.reference.empty())
    variable = e.pairs.reference.begin()->first;
  else if (!spaceOrder.empty()) variable = spaceOrder.front();
  if (variable.empty()) return out;
  const bool reference = e.pairs.kind == protocols::PairingKind::Reference;
  auto ref = e.pairs.reference.find(variable);
  const bool hasReference = reference && ref != e.pairs.reference.end();
  // Difficulty is the distance from the reference (or between the two members): the sign of a
  // change decides which member is expected, not how hard the trial is.
  if (hasReference)
    out.name = ref->second == 0 ? fmt::format("|{}|", variable)
                                : fmt::format("|{} - {}|", variable, csvNumber(ref->second));
  else
    out.name = fmt::format("|d {}|", variable);
  if (!a || !b) return out;
  auto va = a->value(variable), vb = b->value(variable);
  if (!va || !vb) return out;
  if (hasReference) {
    const StimulusInfo* test = (*vb == ref->second && *va != ref->second) ? a : b;
    out.value = std::abs(*test->value(variable) - ref->second);
    std::vector<std::string> parts;
    for (const auto& [name, value] : test->space)
      parts.push_back(fmt::format("{}={}", name, coordinateText(*test, name, value)));
    out.condition = fmt::format("{}", fmt::join(parts, ", "));
  } else {
    out.value = std::abs(*va - *vb);
    out.condition = fmt::format("{}={}", out.name, csvNumber(out.value));
  }
  return out;
}

}  // namespace

std::vector<StimulusInfo> stimuliOfProtocol(const protocols::Protocol& protocol) {
  std::vector<StimulusInfo> out;
  protocols::expandEach(protocol, [&](const protocols::StimulusSpec& spec) {
    out.push_back(stimulusInfo(spec.id, protocol.stimuli.space.variables, spec.space, spec.labels,
                               spec.params, spec.derived));
  });
  return out;
}

TidyData tidyFromSessions(const std::vector<SessionLog>& sessions,
                          const std::map<std::string, protocols::Protocol>& byHash,
                          std::vector<StimulusInfo> stimuli, const std::string& source) {
  TidyData data;
  data.source = source;
  data.stimuli = std::move(stimuli);
  std::map<std::string, const StimulusInfo*> stimulusById;
  for (const auto& s : data.stimuli) stimulusById[s.id] = &s;
  auto findStimulus = [&](const std::string& id) -> const StimulusInfo* {
    auto it = stimulusById.find(id);
    return it == stimulusById.end() ? nullptr : it->second;
  };
  std::vector<std::string> names, hashes;
  std::set<std::string> scaleNames;
  for (const auto& [stored, p] : byHash) {
    names.push_back(p.name);
    hashes.push_back(stored);
    for (const auto& s : p.experiment.scales)
      if (scaleNames.insert(s.name).second) data.scales.push_back({s.name, s.left, s.right});
    if (p.experiment.task == protocols::TaskKind::TwoAfc && data.question.empty())
      data.question = p.experiment.question;
  }
  data.protocolName = fmt::format("{}", fmt::join(names, " + "));
  data.protocolHash = fmt::format("{}", fmt::join(hashes, " + "));

  std::set<std::string> models;
  for (const auto& log : sessions) {
    ++data.sessions;
    if (log.quality) data.sessionQuality.push_back(*log.quality);
    if (!log.session.observer.empty()) {
      ++data.simulatedSessions;
      if (models.insert(log.session.observer).second)
        data.observerModels.push_back(log.session.observer);
    }
    auto pit = byHash.find(log.session.protocolHash);
    APPARATUS_CHECK(pit != byHash.end());
    const protocols::Protocol& protocol = pit->second;
    std::vector<std::string> spaceOrder;
    for (const auto& v : protocol.stimuli.space.variables) spaceOrder.push_back(v.name);
    std::map<int, const experiments::PlannedTrial*> plan;
    for (const auto& t : log.plan) plan[t.index] = &t;
    std::string session = fmt::format("{}", log.session.id);
    for (const auto& r : log.responses) {
      auto tit = plan.find(r.trialIndex);
      if (tit == plan.end())
        throw core::Error(
            "analysis.bad-store",
            fmt::format("session {} has a response to trial {}, which its plan does not hold",
                        log.session.id, r.trialIndex),
            {}, "the database is damaged; check it with `apparatus sessions`");
      const experiments::PlannedTrial& t = *tit->second;
      if (r.kind == experiments::TrialKind::Rating) {
        RatingRow row;
        row.participant = log.session.participant;
        row.session = session;
        row.trial = t.index;
        row.block = t.block;
        row.repetition = t.repetition + 1;
        row.stimulusId = t.stimulusIds.empty() ? "" : t.stimulusIds[0];
        row.scale = r.scale;
        row.rating = r.value ? *r.value : kNaN;
        row.rtMs = r.rtMs;
        row.droppedFrames = r.droppedFrames;
        row.practice = r.practice || t.practice;
        data.ratings.push_back(std::move(row));
      } else {
        ChoiceRow row;
        row.participant = log.session.participant;
        row.session = session;
        row.trial = t.index;
        row.block = t.block;
        row.repetition = t.repetition + 1;
        row.stimulusFirst = t.stimulusIds.size() > 0 ? t.stimulusIds[0] : "";
        row.stimulusSecond = t.stimulusIds.size() > 1 ? t.stimulusIds[1] : "";
        if (!r.choicePosition) continue;  // a missed response (time-out) carries no choice
        row.chosen = *r.choicePosition;
        row.correct = r.correct ? (*r.correct ? 1 : 0) : -1;
        ChoiceLevel level = choiceLevel(protocol.experiment, findStimulus(row.stimulusFirst),
                                        findStimulus(row.stimulusSecond), spaceOrder);
        if (data.levelName.empty()) data.levelName = level.name;
        row.level = level.value;
        row.condition = level.condition;
        row.rtMs = r.rtMs;
        row.droppedFrames = r.droppedFrames;
        row.practice = r.practice || t.practice;
        data.choices.push_back(std::move(row));
      }
    }
  }
  return data;
}

SessionQuality summariseSession(const experiments::SessionRecord& session,
                                const std::vector<experiments::TrialTimingRecord>& trials,
                                const std::vector<experiments::EventRecord>& events) {
  SessionQuality q;
  q.participant = session.participant;
  q.sessionNumber = session.sessionNumber;
  q.status = experiments::toString(session.status);
  q.observer = session.observer;
  q.displayName = session.displayName;
  q.trialsDone = session.trialsDone;
  q.trialsTotal = session.trialsTotal;
  std::vector<double> refresh;
  for (const auto& t : trials) {
    q.timedOut += t.timedOut;
    q.flips += t.flips.flips;
    q.droppedFrames += t.flips.droppedFrames;
    q.trialsWithDrops += t.flips.droppedFrames > 0;
    q.maxLateMs = std::max(q.maxLateMs, t.flips.maxLateMs);
    if (t.flips.refreshHz > 0) refresh.push_back(t.flips.refreshHz);
  }
  if (!refresh.empty()) {
    std::sort(refresh.begin(), refresh.end());
    q.refreshHz = quantileSorted(refresh, 0.5);
  }
  for (const auto& e : events) {
    if (e.kind == "start" || e.kind == "resume") ++q.runs;
    else if (e.kind == "display") q.display = e.detail;
    else if (e.kind == "focus-lost") ++q.focusLosses;
    else if (e.kind == "escape-cancelled" || e.kind == "escape-confirmed") ++q.escapes;
    else if (e.kind == "early-input" || e.kind == "early-response") ++q.earlyInputs;
    else if (e.kind == "preload-late") ++q.lateOnsets;
  }
  return q;
}

TidyData loadStore(const fs::path& database, const StoreLoadOptions& options) {
  experiments::Store::Options so;
  so.create = false;
  so.readOnly = true;
  experiments::Store store = experiments::Store::open(database, so);
  std::vector<SessionLog> logs;
  std::map<std::string, experiments::ProtocolRecord> protocolTexts;
  std::map<std::string, stimuli::Manifest> storedSets;  // by content hash
  std::set<std::string> allNames;
  for (const auto& s : store.sessions()) {
    allNames.insert(s.protocolName);
    if (!options.protocol.empty() && s.protocolName != options.protocol) continue;
    SessionLog log;
    log.session = s;
    log.plan = store.plan(s.id);
    log.responses = store.responses(s.id);
    log.quality = summariseSession(s, store.trialTimings(s.id), store.events(s.id));
    if (!protocolTexts.count(s.protocolHash))
      protocolTexts[s.protocolHash] = store.protocolOf(s.id);
    if (!storedSets.count(s.stimulusSetHash))
      storedSets[s.stimulusSetHash] = store.stimulusSetOf(s.id);
    logs.push_back(std::move(log));
  }
  if (logs.empty())
    throw core::Error(
        "analysis.no-sessions",
        options.protocol.empty()
            ? "the database holds no sessions"
            : fmt::format("the database holds no sessions of protocol '{}'", options.protocol),
        core::FileLoc{database.string(), 0, 0},
        allNames.empty()
            ? "run a session first (apparatus run)"
            : fmt::format("protocols in this database: {}", fmt::join(allNames, ", ")));
  std::map<std::string, protocols::Protocol> protocols;
  std::vector<StimulusInfo> stimuli;
  std::set<std::string> seen;
  for (const auto& [hash, record] : protocolTexts) {
    protocols::LoadOptions lo;
    lo.checkFiles = false;
    lo.allowOutsidePaths = true;
    lo.displayName =
        fmt::format("{} (protocol '{}' stored in the database)", database.string(), record.name);
    protocols::Protocol p =
        protocols::loadFromString(record.text, lo.displayName, database.parent_path(), lo);
    protocols.emplace(hash, std::move(p));
  }
  // Stimulus parameters come from the stimulus set each session ran with, as the store keeps
  // it (or from a manifest the user names); they do not depend on how this version of
  // apparatus would expand the stored protocol.
  std::vector<stimuli::Manifest> manifests;
  if (!options.manifest.empty()) manifests.push_back(stimuli::readManifest(options.manifest));
  else
    for (auto& [hash, m] : storedSets) manifests.push_back(std::move(m));
  for (const auto& manifest : manifests) {
    std::vector<protocols::SpaceVariable> variables;
    for (const auto& [stored, p] : protocols)
      if (p.hash == manifest.protocolHash || stored == manifest.protocolHash)
        variables = p.stimuli.space.variables;
    for (const auto& m : manifest.stimuli) {
      std::map<std::string, std::string> labels;
      if (m.params.contains("labels") && m.params["labels"].is_object())
        for (auto it = m.params["labels"].begin(); it != m.params["labels"].end(); ++it)
          if (it.value().is_string()) labels[it.key()] = it.value().get<std::string>();
      if (seen.insert(m.id).second)
        stimuli.push_back(stimulusInfo(m.id, variables, m.space, labels, m.params, {}));
    }
  }
  // Stimulus ids are slug + hash of the resolved parameters; a newer apparatus may resolve a
  // protocol to slightly different parameters (a new default) and so give other ids than the
  // ones the sessions ran with. Such ids are matched by their slug, i.e. their space
  // coordinates, and the report says so.
  std::map<std::string, std::size_t> byId, bySlug;
  std::set<std::string> ambiguous;
  auto slugOf = [](const std::string& id) {
    auto dash = id.rfind('-');
    return dash == std::string::npos ? id : id.substr(0, dash);
  };
  for (std::size_t i = 0; i < stimuli.size(); ++i) {
    byId[stimuli[i].id] = i;
    if (!bySlug.emplace(slugOf(stimuli[i].id), i).second) ambiguous.insert(slugOf(stimuli[i].id));
  }
  std::map<std::string, std::string> renamed;
  int unknown = 0;
  for (const auto& log : logs)
    for (const auto& t : log.plan)
      for (const auto& id : t.stimulusIds) {
        if (byId.count(id) || renamed.count(id)) continue;
        auto it = bySlug.find(slugOf(id));
        if (it != bySlug.end() && !ambiguous.count(it->first) && !byId.count(id)) {
          renamed[id] = stimuli[it->second].id;
        } else {
          ++unknown;
          renamed[id] = "";
        }
      }
  std::vector<std::string> notes;
  int matched = 0;
  for (const auto& [dbId, expanded] : renamed) {
    if (expanded.empty()) continue;
    // Keep the database's id, with the parameters of this version's expansion.
    stimuli[byId.at(expanded)].id = dbId;
    ++matched;
  }
  if (matched > 0)
    notes.push_back(fmt::format(
        "{} stimulus ids in the database differ from those this version of apparatus gives the "
        "stored protocol (its resolved parameters changed); they were matched by their space "
        "coordinates, and their parameters are this version's",
        matched));
  if (unknown > 0)
    notes.push_back(
        fmt::format("{} stimuli of the sessions' plans are not in their stored stimulus set: their "
                    "parameters are unknown (give the stimulus set's manifest with --manifest)",
                    unknown));
  TidyData data = tidyFromSessions(logs, protocols, std::move(stimuli), database.string());
  data.notes.insert(data.notes.end(), notes.begin(), notes.end());
  return data;
}

}  // namespace apparatus::analysis
