#include "experiments/session.hpp"

#include "core/error.hpp"
#include "core/version.hpp"
#include "experiments/participant.hpp"
#include "experiments/plan.hpp"
#include "experiments/stimulus_loader.hpp"
#include "protocols/stimulus_spec.hpp"

#include <fmt/format.h>

#include <set>

namespace apparatus::experiments {
namespace fs = std::filesystem;

namespace {

// How long feedback stays up after a 2AFC choice when the protocol asks for feedback.
constexpr double kFeedbackMs = 1000;

PresenterEvent eventNow(std::string kind, std::string detail = {}) {
  return {std::move(kind), steadyNowNs(), utcNowNs(), std::move(detail)};
}

std::string defaultInstructions(const protocols::Protocol& p) {
  const auto& ex = p.experiment;
  if (ex.task == protocols::TaskKind::Rating)
    return fmt::format(
        "You will see a series of objects. Rate each one on every scale below it by moving the "
        "scale's marker anywhere between its two labels. When every scale is set, press Next (or "
        "{}).\n\nThere are no right or wrong answers: answer with your first impression.",
        ex.keys.next);
  return fmt::format(
      "{}\n\nPress {} for the {} image and {} for the {} image.", ex.question, ex.keys.left,
      ex.presentation == protocols::Presentation::SideBySide ? "left" : "first", ex.keys.right,
      ex.presentation == protocols::Presentation::SideBySide ? "right" : "second");
}

void forwardEvents(Store& store, std::int64_t sessionId, std::optional<int> trial,
                   const std::vector<PresenterEvent>& events) {
  for (const auto& e : events) store.addEvent(sessionId, trial, e);
}

}  // namespace

PreparedSession prepareSession(const SessionRequest& request) {
  APPARATUS_CHECK(request.protocol != nullptr);
  const protocols::Protocol& protocol = *request.protocol;
  checkParticipantCode(request.participant);

  PreparedSession out;
  out.manifest = stimuli::readManifest(request.stimulusDir / "manifest.json");
  const stimuli::Manifest& manifest = out.manifest;
  out.stimulusDir = request.stimulusDir;

  // The stimuli of the protocol, in expansion order, must all be in the set.
  std::vector<PlanStimulus> planned;
  std::vector<std::string> missing;
  for (const auto& spec : protocols::expand(protocol)) {
    const stimuli::ManifestStimulus* s = manifest.find(spec.id);
    if (!s)
      missing.push_back(spec.id);
    else
      planned.push_back({s->id, s->space});
  }
  if (!missing.empty())
    throw core::Error(
        "session.stimuli-incomplete",
        fmt::format("the stimulus set lacks {} of the protocol's {} stimuli (first: {})",
                    missing.size(), missing.size() + planned.size(), missing.front()),
        core::FileLoc{(request.stimulusDir / "manifest.json").string()},
        fmt::format("generate (or finish generating) the set with `apparatus generate {}`",
                    protocol.file.string()));

  // Every file the session may show is checked before the database is touched.
  {
    std::vector<std::string> ids;
    for (const auto& s : planned) ids.push_back(s.id);
    checkStimulusSet(request.stimulusDir, manifest, ids);
  }

  Store::Options options;
  options.busyTimeoutMs = request.busyTimeoutMs;
  out.store = std::make_unique<Store>(Store::open(request.database, options));
  Store& store = *out.store;
  // Before looking for an unfinished session: a second run of it must not find and resume it.
  out.lock = SessionLock::acquire(request.database, request.participant, protocol.name);

  auto unfinished = store.unfinishedSession(request.participant, protocol.name);
  if (unfinished) {
    // Resuming: the file must be sound and the inputs must be the ones the plan was made from.
    std::string integrity = store.integrityCheck();
    if (integrity != "ok")
      throw core::Error("store.corrupt", "integrity_check failed: " + integrity.substr(0, 400),
                        core::FileLoc{request.database.string()},
                        "keep a copy of the database and its -wal file; do not resume on it");
    if (unfinished->observer != request.observer)
      throw core::Error(
          "session.observer-changed",
          unfinished->observer.empty()
              ? fmt::format(
                    "participant {} has an unfinished session of '{}' run by a person; a simulated "
                    "observer may not continue it",
                    request.participant, protocol.name)
              : fmt::format("participant {} has an unfinished session of '{}' run by the simulated "
                            "observer "
                            "'{}'; it can only be resumed by that model",
                            request.participant, protocol.name, unfinished->observer),
          core::FileLoc{request.database.string()},
          "check the participant code, or resume with the same --observer model (or without one)");
    if (unfinished->protocolHash != protocol.hash)
      throw core::Error(
          "session.protocol-changed",
          fmt::format("participant {} has an unfinished session {} of '{}', started with a "
                      "different version "
                      "of the protocol (hash {} then, {} now)",
                      request.participant, unfinished->sessionNumber, protocol.name,
                      unfinished->protocolHash.substr(0, 12), protocol.hash.substr(0, 12)),
          core::FileLoc{protocol.file.string()},
          "resume with the protocol file as it was when the session started; `apparatus sessions "
          "DB` "
          "lists sessions, and the database keeps the original protocol text");
    if (unfinished->stimulusSetHash != manifest.contentHash())
      throw core::Error("session.stimuli-changed",
                        fmt::format("participant {} has an unfinished session {} of '{}', started "
                                    "with a different stimulus "
                                    "set (content hash {} then, {} now)",
                                    request.participant, unfinished->sessionNumber, protocol.name,
                                    unfinished->stimulusSetHash.substr(0, 12),
                                    manifest.contentHash().substr(0, 12)),
                        core::FileLoc{(request.stimulusDir / "manifest.json").string()},
                        "resume with the stimulus set the session started with");
    out.sessionId = unfinished->id;
    out.plan = store.plan(out.sessionId);
    out.resumed = true;
    auto pending = store.firstPendingTrial(out.sessionId);
    if (!pending) {
      // Killed between the last commit and the status update: the session is complete.
      store.setStatus(out.sessionId, SessionStatus::Completed);
      out.alreadyComplete = true;
      out.firstTrial = int(out.plan.size());
    } else {
      out.firstTrial = *pending;
    }
    out.record = store.session(out.sessionId);
    return out;
  }

  auto earlier = store.sessionsOf(request.participant, protocol.name);
  if (!earlier.empty() && !request.anotherSession)
    throw core::Error(
        "session.already-completed",
        fmt::format("participant {} already completed {} session{} of '{}' in this database",
                    request.participant, earlier.size(), earlier.size() == 1 ? "" : "s",
                    protocol.name),
        core::FileLoc{request.database.string()},
        "check the participant code; pass --another-session to record a further session");

  NewSession ns;
  ns.participant = request.participant;
  ns.protocol = {protocol.name, protocol.hash, protocol.text};
  ns.manifest = &manifest;
  ns.sessionNumber = int(earlier.size()) + 1;
  // A participant keeps their counterbalancing row across sessions; a new one takes the next.
  ns.counterbalance =
      earlier.empty() ? store.participantsOf(protocol.name) : earlier.front().counterbalance;
  ns.seed = sessionSeed(protocol.seed, request.participant, ns.sessionNumber);
  ns.displayProfile = request.displayProfile;
  ns.displayName = request.displayName;
  ns.observer = request.observer;
  ns.softwareVersion = std::string(core::softwareVersion());

  PlanInput input{&protocol.experiment, planned, ns.counterbalance, ns.seed};
  out.plan = plan(input);
  out.sessionId = store.createSession(ns, out.plan);
  out.record = store.session(out.sessionId);
  out.firstTrial = 0;
  return out;
}

TrialView trialView(const protocols::Protocol& protocol, const PlannedTrial& t, int total) {
  const auto& ex = protocol.experiment;
  TrialView v;
  v.index = t.index;
  v.total = total;
  v.block = t.block;
  v.practice = t.practice;
  v.kind = t.kind;
  v.stimulusIds = t.stimulusIds;
  if (t.kind == TrialKind::Rating)
    for (const auto& s : ex.scales) v.scales.push_back({s.name, s.left, s.right, s.question});
  v.layout = ex.presentation == protocols::Presentation::Sequential ? TwoAfcLayout::Sequential
                                                                    : TwoAfcLayout::SideBySide;
  v.question = ex.question;
  v.responseKeys = {ex.keys.left, ex.keys.right};
  v.nextKey = ex.keys.next;
  v.targetPosition = t.targetPosition;
  v.feedback = t.kind == TrialKind::TwoAfc && t.targetPosition >= 0 &&
               (t.practice ? ex.practice.feedback : ex.feedback);
  v.timing.fixationMs = ex.durations.fixationMs;
  v.timing.stimulusMs = ex.durations.presentationMs;
  v.timing.isiMs =
      t.kind == TrialKind::TwoAfc && ex.presentation == protocols::Presentation::Sequential
          ? ex.durations.isiMs
          : 0;
  v.timing.responseTimeoutMs = ex.durations.responseWindowMs;
  v.timing.feedbackMs = v.feedback ? kFeedbackMs : 0;
  v.timing.itiMs = ex.durations.itiMs;
  v.stimulusDeg = protocol.display.stimulusDeg;
  return v;
}

RunResult runSession(PreparedSession& session, const protocols::Protocol& protocol,
                     Presenter& presenter, const RunHooks& hooks) {
  // The lock is released when this run ends, however it ends.
  struct ReleaseLock {
    SessionLock& lock;
    ~ReleaseLock() { lock.release(); }
  } releaseLock{session.lock};
  Store& store = *session.store;
  const std::int64_t id = session.sessionId;
  const auto& plan = session.plan;
  const auto& ex = protocol.experiment;
  const int total = int(plan.size());
  RunResult result;
  result.trialsTotal = total;
  result.trialsDone = session.firstTrial;
  if (session.alreadyComplete) return result;

  auto abort = [&](std::optional<int> trial) {
    store.addEvent(id, trial, eventNow("abort", "escape confirmed"));
    store.setStatus(id, SessionStatus::Aborted);
    presenter.end();
    result.outcome = SessionOutcome::Aborted;
    return result;
  };
  // A trial's responses, flips and events in one transaction; only then does it count.
  auto commit = [&](const PlannedTrial& t, const TrialResult& r, int i) {
    store.commitTrial(id, t, r);
    ++result.trialsRun;
    result.trialsDone = i + 1;
    result.flips += r.flipSummary.flips;
    result.droppedFrames += r.flipSummary.droppedFrames;
    result.trialsWithDrops += r.flipSummary.droppedFrames > 0;
    if (hooks.onCommitted) hooks.onCommitted(t, i + 1);
  };

  SessionView sv;
  sv.protocolName = protocol.name;
  sv.participant = session.record.participant;
  sv.sessionNumber = session.record.sessionNumber;
  sv.resumed = session.resumed;
  sv.firstTrial = session.firstTrial;
  sv.total = total;
  sv.nextKey = ex.keys.next;
  presenter.begin(sv);
  if (session.resumed) {
    store.addEvent(id, session.firstTrial,
                   eventNow("resume", fmt::format("at trial {}", session.firstTrial)));
    if (session.record.status != SessionStatus::Running)
      store.setStatus(id, SessionStatus::Running);
  } else {
    store.addEvent(id, std::nullopt, eventNow("start"));
  }
  if (const std::string display = presenter.describe(); !display.empty())
    store.addEvent(id, std::nullopt, eventNow("display", display));

  TextView intro;
  intro.title = session.resumed ? "Welcome back" : protocol.title;
  intro.body =
      ex.texts.instructions.empty() ? defaultInstructions(protocol) : ex.texts.instructions;
  if (session.resumed)
    intro.body = fmt::format("The session continues where it stopped ({} of {} trials done).\n\n{}",
                             session.firstTrial, total, intro.body);
  ScreenResult screen = presenter.showInstructions(intro);
  forwardEvents(store, id, std::nullopt, screen.events);
  if (screen.aborted) return abort(std::nullopt);

  StimulusLoader loader(session.stimulusDir, session.manifest, ex.loopAnimation);
  if (session.firstTrial < total)
    loader.prefetch(plan[std::size_t(session.firstTrial)].stimulusIds);

  for (int i = session.firstTrial; i < total; ++i) {
    const PlannedTrial& t = plan[std::size_t(i)];
    const bool firstPractice = t.practice && (i == 0 || !plan[std::size_t(i - 1)].practice);
    const bool practiceOver = !t.practice && i > 0 && plan[std::size_t(i - 1)].practice;
    if (firstPractice && !ex.texts.practice.empty()) {
      screen = presenter.showInstructions({"Practice", ex.texts.practice, "Start"});
      forwardEvents(store, id, i, screen.events);
      if (screen.aborted) return abort(i);
    }
    if (practiceOver) {
      screen = presenter.showInstructions(
          {"Practice over", "The practice is over. The experiment starts now.", "Start"});
      forwardEvents(store, id, i, screen.events);
      if (screen.aborted) return abort(i);
    }
    if (t.breakBefore && i != session.firstTrial) {
      int mainDone = 0, mainTotal = 0;
      for (const auto& p : plan)
        if (!p.practice) {
          ++mainTotal;
          mainDone += p.index < i;
        }
      store.addEvent(id, i, eventNow("break"));
      screen = presenter.showBreak({mainDone, mainTotal, ex.breaks.minSeconds, ex.texts.breakText});
      forwardEvents(store, id, i, screen.events);
      if (screen.aborted) return abort(i);
    }

    TrialView view = trialView(protocol, t, total);
    for (const auto& sid : t.stimulusIds) view.stimuli.push_back(loader.get(sid));
    // Load the next trial's frames while this one is on screen.
    if (i + 1 < total) {
      std::vector<std::string> keep = t.stimulusIds;
      const auto& next = plan[std::size_t(i) + 1].stimulusIds;
      keep.insert(keep.end(), next.begin(), next.end());
      loader.retainOnly(keep);
      loader.prefetch(next);
    }

    TrialResult r = presenter.present(view);
    if (r.aborted) {
      // A choice made before the abort (Escape during 2AFC feedback) was given: it is a
      // response like any other and is kept.
      if (r.choice) {
        commit(t, r, i);
      } else {
        forwardEvents(store, id, i, r.events);
      }
      return abort(i);
    }
    commit(t, r, i);
  }

  store.setStatus(id, SessionStatus::Completed);
  store.addEvent(id, std::nullopt, eventNow("complete"));
  TextView end;
  end.title = "Thank you";
  end.body =
      ex.texts.end.empty() ? "The session is complete. Thank you for taking part." : ex.texts.end;
  end.continueLabel.clear();
  presenter.showEnd(end);
  presenter.end();
  return result;
}

}  // namespace apparatus::experiments
