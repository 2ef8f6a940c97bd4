// Loading a study database (experiments::Store) into tidy tables.
//
// What comes from where:
//  - sessions, their plans (trials) and responses: the Store's read API;
//  - scales, the 2AFC question and pairing rule: the protocol text stored with each session,
//    parsed with protocols::loadFromString (referenced files are not needed);
//  - each stimulus's space coordinates and resolved parameters: protocols::expand of that
//    protocol, which gives the same ids as the stimulus set the sessions ran with, or, when
//    `manifest` is given, that manifest file.
// Responses of every session count, completed or not: a response is logged once committed.
//
// 2AFC condition variable ("level"): the protocol's `correct.variable` when set, else the first
// reference variable of a reference pairing, else the first numeric space variable. The level
// is a distance, because the sign of a change only decides which member is expected: for a
// reference pairing |v(test) - v(reference)| (named "|alpha|" when the reference is 0), for
// all-pairs designs |v(first) - v(second)| ("|d alpha|"). The condition label lists the test
// member's space coordinates ("object=1, alpha=-0.5, gamma=2"; all-pairs: the level).
#pragma once

#include "analysis/tidy.hpp"
#include "experiments/store.hpp"
#include "protocols/protocol.hpp"

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace apparatus::analysis {

struct StoreLoadOptions {
  std::string protocol;                 // only sessions of this protocol name; empty: all
  std::filesystem::path manifest;       // stimulus parameters from this manifest.json instead
};

// Throws Error("store.*") for a file that is not a study database, Error("analysis.no-sessions")
// when it (or the chosen protocol) has no sessions.
TidyData loadStore(const std::filesystem::path& database, const StoreLoadOptions& options = {});

// The pieces loadStore reads, for tests and other sources.
struct SessionLog {
  experiments::SessionRecord session;
  std::vector<experiments::PlannedTrial> plan;
  std::vector<experiments::ResponseRecord> responses;
  // How it ran (summariseSession); a log built without trials and events leaves it empty.
  std::optional<SessionQuality> quality;
};

// How a session ran, from its trials' flip summaries and its events.
SessionQuality summariseSession(const experiments::SessionRecord& session,
                                const std::vector<experiments::TrialTimingRecord>& trials,
                                const std::vector<experiments::EventRecord>& events);

// Stimulus rows of a protocol's expansion (space in protocol order, parameters flattened).
std::vector<StimulusInfo> stimuliOfProtocol(const protocols::Protocol& protocol);
// Flattens canonical stimulus JSON into dotted numeric and text parameters ("material.k_n").
void flattenParameters(const nlohmann::json& json, const std::string& prefix, StimulusInfo& out);

// Joins sessions with their protocols, keyed by the protocol hash the sessions record (every
// session's protocol must be present).
TidyData tidyFromSessions(const std::vector<SessionLog>& sessions,
                          const std::map<std::string, protocols::Protocol>& protocolsByHash,
                          std::vector<StimulusInfo> stimuli, const std::string& source);

}  // namespace apparatus::analysis
