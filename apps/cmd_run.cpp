// apparatus run PROTOCOL.yaml: one session (a person in a window) or N simulated participants.
#include "apps/commands.hpp"
#include "core/color.hpp"
#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/rng.hpp"
#include "core/sha256.hpp"
#include "experiments/display_profile.hpp"
#include "experiments/observer.hpp"
#include "experiments/session.hpp"
#include "experiments/window_presenter.hpp"
#include "protocols/protocol.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <memory>

namespace apparatus::apps {

namespace {

struct RunOptions {
  std::string protocol;
  std::string stimuli;
  std::string database;
  std::string participant;
  std::string display;
  bool windowed = false;
  int monitor = 0;
  std::string observer;
  int participants = 1;
  bool anotherSession = false;
  bool logCommits = false;
};

void describeStart(const experiments::PreparedSession& s, const std::string& database) {
  const auto& r = s.record;
  if (s.alreadyComplete)
    fmt::print("{}: session {} of {} was already complete ({} trials); marked completed\n",
               r.participant, r.sessionNumber, r.protocolName, r.trialsTotal);
  else if (s.resumed)
    fmt::print("{}: resuming session {} of {} at trial {} of {} ({})\n", r.participant,
               r.sessionNumber, r.protocolName, s.firstTrial + 1, r.trialsTotal, database);
  else
    fmt::print("{}: session {} of {}, {} trials planned and stored ({})\n", r.participant,
               r.sessionNumber, r.protocolName, r.trialsTotal, database);
  std::fflush(stdout);
}

void describeEnd(const experiments::PreparedSession& s, const experiments::RunResult& result) {
  if (s.alreadyComplete) return;
  if (result.outcome == experiments::SessionOutcome::Aborted)
    fmt::print(
        "{}: session aborted after {} of {} trials; every committed trial is kept. Run the same "
        "command to resume.\n",
        s.record.participant, result.trialsDone, result.trialsTotal);
  else
    fmt::print("{}: session complete, {} of {} trials committed ({} in this run)\n",
               s.record.participant, result.trialsDone, result.trialsTotal, result.trialsRun);
  // Shown on a display (a simulated observer flips nothing): say at once whether the stimuli
  // were shown as intended, so the experimenter need not wait for the analysis.
  if (result.flips > 0) {
    if (result.droppedFrames == 0)
      fmt::print("{}: no frame dropped in this run ({} stimulus frames shown)\n",
                 s.record.participant, result.flips);
    else
      fmt::print("{}: {} frame{} dropped in {} of this run's {} trials; see apparatus sessions\n",
                 s.record.participant, result.droppedFrames, result.droppedFrames == 1 ? "" : "s",
                 result.trialsWithDrops, result.trialsRun);
  }
  std::fflush(stdout);
}

experiments::RunHooks hooksFor(const RunOptions& o, const std::string& participant) {
  experiments::RunHooks hooks;
  if (o.logCommits)
    hooks.onCommitted = [participant](const experiments::PlannedTrial& t, int done) {
      // Printed only after the transaction committed: a line here is a durable response.
      fmt::print("committed {} trial {} ({} done)\n", participant, t.index, done);
      std::fflush(stdout);
    };
  return hooks;
}

void run(const RunOptions& o) {
  const protocols::Protocol protocol = protocols::load(o.protocol);

  // The display profile is validated before anything is written.
  experiments::DisplayProfile profile = experiments::defaultDisplayProfile();
  std::string profileText;
  std::filesystem::path profileFile = o.display;
  if (profileFile.empty() && !protocol.display.profile.empty())
    profileFile = protocol.display.profile.resolved;
  if (!profileFile.empty()) {
    profile = experiments::loadDisplayProfile(profileFile);
    profileText = core::readFile(profileFile, std::size_t(1) << 20);
  }
  // The background is part of the experiment's design, so the protocol's level wins over the
  // profile's. The protocol gives it in the stimuli's own (sRGB) encoding, so that 0.5 matches
  // a stimulus pixel of code 128; the display works in linear values.
  profile.background = core::srgbToLinear(protocol.display.background);

  experiments::SessionRequest request;
  request.protocol = &protocol;
  request.stimulusDir = o.stimuli;
  request.database = o.database;
  request.displayProfile = profileText;
  request.displayName = profile.name;
  request.anotherSession = o.anotherSession;

  if (!o.observer.empty()) {
    const experiments::ObserverModel model = experiments::loadObserverModel(o.observer);
    const stimuli::Manifest manifest =
        stimuli::readManifest(std::filesystem::path(o.stimuli) / "manifest.json");
    experiments::checkObserverFits(model, protocol.experiment, manifest);
    request.observer = fmt::format("{} {}", model.name, core::sha256Hex(model.text).substr(0, 12));
    request.displayName = "simulated";
    const std::string prefix = o.participant.empty() ? "sim" : o.participant;
    for (int k = 1; k <= o.participants; ++k) {
      request.participant = o.participants == 1 && !o.participant.empty()
                                ? o.participant
                                : fmt::format("{}{:02}", prefix, k);
      experiments::PreparedSession session = experiments::prepareSession(request);
      describeStart(session, o.database);
      experiments::SimulatedPresenter presenter(model, session.manifest,
                                                core::deriveSeed(session.record.seed, "observer"));
      auto result =
          experiments::runSession(session, protocol, presenter, hooksFor(o, request.participant));
      describeEnd(session, result);
    }
    return;
  }

  if (o.participant.empty())
    throw core::Error("run.participant", "no participant code given", {},
                      "pass --participant CODE (a pseudonymous code such as P01)");
  if (o.participants != 1)
    throw core::Error(
        "run.participants", "--participants needs --observer", {},
        "a person runs one session at a time; --participants N runs N simulated observers");
  request.participant = o.participant;
  experiments::PreparedSession session = experiments::prepareSession(request);
  describeStart(session, o.database);
  if (session.alreadyComplete) return;
  const bool windowed = o.windowed || !protocol.display.fullscreen;
  const int monitor = o.monitor >= 0 ? o.monitor : protocol.display.monitor;
  std::unique_ptr<experiments::Presenter> presenter = experiments::makeWindowPresenter(
      profile, windowed, monitor, protocol.display.viewingDistanceCm);
  auto result =
      experiments::runSession(session, protocol, *presenter, hooksFor(o, request.participant));
  describeEnd(session, result);
}

}  // namespace

void addRunCommand(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  o->monitor = -1;
  CLI::App* cmd = app.add_subcommand("run",
                                     "Run an experiment session: a person in a window, or "
                                     "simulated observers; resumes interrupted sessions");
  cmd->add_option("PROTOCOL", o->protocol, "Protocol file (YAML)")->required();
  cmd->add_option("--stimuli", o->stimuli,
                  "Stimulus set folder (holds manifest.json), from `apparatus generate`")
      ->required();
  cmd->add_option("--db", o->database, "Study database (SQLite); created when missing")->required();
  cmd->add_option(
      "--participant", o->participant,
      "Pseudonymous participant code (letters, digits, - _ .; never a name or e-mail). With "
      "--observer and --participants N, the prefix of the N codes");
  cmd->add_option("--display", o->display,
                  "Display profile (YAML); default: the protocol's, else nominal sRGB");
  cmd->add_flag("--windowed", o->windowed, "Show the session in a window instead of full screen");
  cmd->add_option("--monitor", o->monitor,
                  "Monitor for full screen (default: the protocol's display.monitor)");
  cmd->add_option(
      "--observer", o->observer,
      "Simulated observer model (YAML, e.g. protocols/observers/hazy-gloss-observer.yaml): for "
      "pilots and tests, never evidence");
  cmd->add_option("--participants", o->participants,
                  "With --observer: how many simulated participants")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--another-session", o->anotherSession,
                "Record a further session for a participant who already completed the protocol");
  cmd->add_flag("--log-commits", o->logCommits,
                "Print a line after each trial's commit (for scripts)");
  cmd->footer(
      "Examples:\n"
      "  apparatus run protocols/hazy-gloss-rating.yaml --stimuli out/hazy --db study.sqlite "
      "--participant P01\n"
      "  apparatus run protocols/hazy-gloss-rating.yaml --stimuli out/hazy --db pilot.sqlite \\\n"
      "      --observer protocols/observers/hazy-gloss-observer.yaml --participants 14\n"
      "Running the first command again after an interruption resumes P01's session at the first\n"
      "trial without a committed response.");
  cmd->callback([o] { run(*o); });
}

}  // namespace apparatus::apps
