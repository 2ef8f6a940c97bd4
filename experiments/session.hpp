// A session: preparing it (every check that can refuse it, before the first trial) and
// running it (the loop that shows each trial and commits its result before the next).
//
// prepareSession, in this order, refuses with a reason:
//   an invalid participant code                                  participant.*
//   a manifest that cannot be read                               manifest.*
//   a stimulus set that lacks stimuli of the protocol            session.stimuli-incomplete
//   missing or altered stimulus files (SHA-256 vs the manifest)  stimuli.missing / .modified
//   a database that cannot be created, opened or written         store.*
//   the participant's session of this protocol running elsewhere  session.in-use
//     (experiments/session_lock.hpp; taken before anything is read from the database)
//   a damaged database (integrity_check, when resuming)          store.corrupt
// (the stimulus files are checked before the database is opened or created).
//   a resume against a changed protocol or stimulus set          session.protocol-changed /
//                                                                session.stimuli-changed
//   a resume by another kind of observer (person vs model)       session.observer-changed
//   a participant who already completed the protocol             session.already-completed
// It then either finds the participant's unfinished session (resume: same plan, read back
// from the store, continuing at the first trial without a committed result) or plans a new
// one and stores the whole plan.
//
// runSession shows instructions, practice, breaks and trials through a Presenter. Each trial's
// result is committed in its own transaction before the next trial starts; `onCommitted` runs
// right after each commit (the CLI prints an acknowledgement line there). Escape confirmed
// marks the session aborted and keeps every committed trial.
#pragma once

#include "experiments/presenter.hpp"
#include "experiments/session_lock.hpp"
#include "experiments/store.hpp"
#include "experiments/trial.hpp"
#include "protocols/protocol.hpp"
#include "stimuli/manifest.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace apparatus::experiments {

struct SessionRequest {
  const protocols::Protocol* protocol = nullptr;
  std::filesystem::path stimulusDir;  // the set folder (holds manifest.json)
  std::filesystem::path database;
  std::string participant;
  std::string displayProfile;  // profile text for the record (empty: default)
  std::string displayName = "default";
  std::string observer;         // simulated observer ("name sha256-prefix"); empty for a person
  bool anotherSession = false;  // allow a further session after a completed one
  int busyTimeoutMs = 3000;
};

struct PreparedSession {
  // Held from before the unfinished session is looked up until runSession returns.
  SessionLock lock;
  std::unique_ptr<Store> store;
  stimuli::Manifest manifest;
  std::filesystem::path stimulusDir;
  std::int64_t sessionId = 0;
  SessionRecord record;
  std::vector<PlannedTrial> plan;
  int firstTrial = 0;  // first trial without a committed result
  bool resumed = false;
  bool alreadyComplete = false;  // resume found every trial committed (status now completed)
};

PreparedSession prepareSession(const SessionRequest& request);

enum class SessionOutcome { Completed, Aborted };

struct RunResult {
  SessionOutcome outcome = SessionOutcome::Completed;
  int trialsRun = 0;   // trials committed by this run
  int trialsDone = 0;  // trials committed in the session so far
  int trialsTotal = 0;
  // Over the trials this run committed: stimulus frames flipped, and refreshes on which the
  // intended frame was not shown (0 and 0 for a simulated observer, who is shown nothing).
  int flips = 0;
  int droppedFrames = 0;
  int trialsWithDrops = 0;
};

struct RunHooks {
  // After each committed trial: the trial and the number now committed in the session.
  std::function<void(const PlannedTrial&, int done)> onCommitted;
};

// The TrialView of one planned trial, without its frames (filled in by runSession).
TrialView trialView(const protocols::Protocol& protocol, const PlannedTrial& trial, int total);

RunResult runSession(PreparedSession& session, const protocols::Protocol& protocol,
                     Presenter& presenter, const RunHooks& hooks = {});

}  // namespace apparatus::experiments
