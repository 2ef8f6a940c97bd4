// Merging study databases: one study run on several machines (testing-room PCs, each with its
// own Store) combined into one database that analysis reads as if every session had been run
// on a single machine.
//
// What is merged. Every session of every input, with its plan (trials), responses, flips and
// events, every timestamp as recorded, and the protocols, stimulus sets and participants they
// reference. Sessions are numbered in the merged file by their start time (created_utc, then
// input order), so the result does not depend on the order the inputs are given in; within a
// session the order of responses and events is kept.
//
// What is refused (core::Error, nothing is written):
//   merge-db.no-input             no input database
//   merge-db.out-exists           OUT (or a stale OUT-wal / OUT-shm) already exists
//   merge-db.protocol-mismatch    two sessions of one protocol name with different protocol
//                                 texts (hashes), in one input or across inputs
//   merge-db.stimuli-mismatch     two sessions of one protocol with different stimulus sets
//                                 (manifest content hashes)
//   merge-db.participant-conflict one participant's session (code, protocol, session number)
//                                 in two inputs with different data
//   merge-db.schema               an input whose tables differ from this apparatus's schema
//   store.*                       an input that is not an intact apparatus study at the current
//                                 schema version (Store::open, read-only, with integrity_check)
// A session found in several inputs with identical data (the same file merged twice, or a copy
// of it) is kept once and counted in `duplicateSessions`.
//
// Counterbalancing rows are what each machine assigned: they restart at 0 in every input, so
// the merged file can hold several participants on one row (`sharedRows` counts such rows).
//
// The output is written under a temporary name beside OUT, checked (integrity_check and
// foreign_key_check), and only then linked into place: it appears complete or not at all. It is
// created with mode 0600, in WAL mode like every Store, and records its inputs in `meta`
// (merged_from, merged_utc).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace apparatus::experiments {

struct StoreMergeInput {
  std::filesystem::path file;
  int sessions = 0;    // sessions it holds
  int duplicates = 0;  // of those, already taken from an earlier input (or earlier in the file)
};

struct StoreMergeReport {
  std::vector<StoreMergeInput> inputs;
  int sessions = 0;           // in the merged database
  int duplicateSessions = 0;  // identical sessions kept once
  int participants = 0;
  std::int64_t trials = 0;
  std::int64_t responses = 0;
  std::int64_t events = 0;
  std::int64_t flips = 0;
  std::vector<std::string> protocols;  // protocol names, in order of first session
  int sharedRows = 0;     // (protocol, counterbalancing row) pairs used by >1 participant
  std::string integrity;  // "ok"
  double seconds = 0;
};

StoreMergeReport mergeStores(const std::filesystem::path& out,
                             const std::vector<std::filesystem::path>& inputs);

}  // namespace apparatus::experiments
