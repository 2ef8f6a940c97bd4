// Sessions: the plan is stored before the first trial, trials commit one by one, an abort
// keeps what was committed, a resume continues the same plan, and bad input is refused
// before the first trial.
#include "experiments/session.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "experiments/observer.hpp"
#include "stimulus_set_fixture.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <fstream>

using namespace apparatus;
using namespace apparatus::experiments;
namespace fs = std::filesystem;

namespace {

const char* kProtocol = R"(apparatus: 1
name: session-test
seed: 11
stimuli:
  space:
    alpha_w: [0.1, 0.2]
    ratio_n: [0.25, 0.5, 0.75]
  material: {model: hazy-gloss, alpha_n: 0.04, alpha_w: alpha_w, k_n: ratio_n * 0.9, k_w: (1 - ratio_n) * 0.9}
  shape: {kind: sphere}
  lighting: {kind: procedural, preset: studio}
experiment:
  task: rating
  scales:
    - {name: glossy, left: matte, right: glossy}
    - {name: hazy, left: not hazy, right: hazy}
  repetitions: 2
  practice: {trials: 2}
  breaks: {every: 5}
)";

const char* kModel = R"(observer: 1
name: test-observer
ratings:
  noise: 0.05
  scales:
    glossy: {intercept: 0.2, weights: {ratio_n: 0.8}}
    hazy: {intercept: 0.1, weights: {halo_energy: 1.0}}
)";

nlohmann::json fakeCorrelates(const std::map<std::string, double>& space) {
  // Any number the observer can read; the store test is not about its value.
  return {{"halo_energy", 1.0 - space.at("ratio_n")}};
}

// A Presenter that answers like a participant who moves every slider once, and can press
// Escape at a chosen trial. While answering it reads the store through its own connection, as
// another process would.
class ScriptedPresenter : public Presenter {
 public:
  explicit ScriptedPresenter(fs::path db, int abortAt = -1)
      : m_db(std::move(db)), m_abortAt(abortAt) {}

  ScreenResult showInstructions(const TextView& text) override {
    m_screens.push_back("text:" + text.title);
    return {};
  }
  ScreenResult showBreak(const BreakView& view) override {
    m_screens.push_back(fmt::format("break:{}/{}", view.done, view.total));
    return {};
  }
  void showEnd(const TextView&) override { m_screens.push_back("end"); }

  TrialResult present(const TrialView& view) override {
    m_screens.push_back(fmt::format("trial:{}", view.index));
    // What is committed so far, seen from a second connection.
    Store other = Store::open(m_db, {.create = false, .readOnly = true});
    auto sessions = other.sessions();
    REQUIRE(sessions.size() >= 1);
    m_storedPlanSizes.push_back(int(other.plan(sessions.back().id).size()));
    m_committedBefore.push_back(int(other.completedTrials(sessions.back().id).size()));
    REQUIRE(view.stimuli.size() == 1);
    REQUIRE(view.stimuli[0]->frames.size() == 1);
    TrialResult r;
    r.onsetNs = steadyNowNs();
    r.onsetUtcNs = utcNowNs();
    if (view.index == m_abortAt) {
      r.aborted = true;
      r.events.push_back({"escape-confirmed", steadyNowNs(), utcNowNs(), ""});
      return r;
    }
    for (std::size_t s = 0; s < view.scales.size(); ++s)
      r.ratings.push_back({view.scales[s].name, double(view.index % 10) / 10.0 + 0.01 * double(s),
                           r.onsetNs + 1, r.onsetNs + 2, 1});
    r.responseNs = steadyNowNs();
    r.rtMs = double(r.responseNs - r.onsetNs) / 1e6;
    // Ten stimulus frames a trial; trial 3 dropped two.
    r.flipSummary = {10, view.index == 3 ? 2 : 0, 60, 16.7, view.index == 3 ? 40.0 : 0.2};
    return r;
  }

  fs::path m_db;
  int m_abortAt;
  std::vector<std::string> m_screens;
  std::vector<int> m_storedPlanSizes;
  std::vector<int> m_committedBefore;
};

std::string codeOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::Error& e) {
    return e.code();
  }
  return "no error";
}

}  // namespace

TEST_CASE("a session stores its plan first and commits each trial before the next",
          "[experiments][session]") {
  test::TempDir dir;
  auto protocol = test::writeProtocolAndSet(dir.path(), kProtocol, 1, fakeCorrelates);
  SessionRequest req{&protocol, dir / "set", dir / "study.sqlite", "P01"};
  PreparedSession s = prepareSession(req);
  REQUIRE(s.plan.size() == 14);  // 2 practice + 6 stimuli x 2
  CHECK_FALSE(s.resumed);
  ScriptedPresenter presenter(dir / "study.sqlite");
  int acknowledged = 0;
  RunResult r = runSession(s, protocol, presenter, {[&](const PlannedTrial& t, int done) {
                             CHECK(t.index == done - 1);
                             ++acknowledged;
                           }});
  CHECK(r.outcome == SessionOutcome::Completed);
  CHECK(r.trialsDone == 14);
  CHECK(acknowledged == 14);
  CHECK(r.flips == 140);
  CHECK(r.droppedFrames == 2);
  CHECK(r.trialsWithDrops == 1);
  for (std::size_t i = 0; i < presenter.m_storedPlanSizes.size(); ++i) {
    CHECK(presenter.m_storedPlanSizes[i] == 14);      // the whole plan was stored before trial 0
    CHECK(presenter.m_committedBefore[i] == int(i));  // and trial i-1 had committed
  }
  // Screens: instructions, the practice over notice, breaks every 5 main trials, the end.
  auto& sc = presenter.m_screens;
  CHECK(sc.front() == "text:");
  CHECK(std::find(sc.begin(), sc.end(), "text:Practice over") - sc.begin() == 3);
  CHECK(std::count_if(sc.begin(), sc.end(),
                      [](const std::string& x) { return x.starts_with("break:"); }) == 2);
  CHECK(std::find(sc.begin(), sc.end(), "break:5/12") != sc.end());
  CHECK(sc.back() == "end");

  Store store = Store::open(dir / "study.sqlite", {.create = false, .integrityCheck = true});
  SessionRecord rec = store.session(s.sessionId);
  CHECK(rec.status == SessionStatus::Completed);
  CHECK(rec.protocolHash == protocol.hash);
  auto responses = store.responses(s.sessionId);
  CHECK(responses.size() == 28);
  CHECK(std::count_if(responses.begin(), responses.end(),
                      [](const auto& x) { return x.practice; }) == 4);
  auto events = store.events(s.sessionId);
  CHECK(events.front().kind == "start");
  CHECK(events.back().kind == "complete");
}

TEST_CASE("an aborted session resumes at the first uncommitted trial with the same plan",
          "[experiments][session]") {
  test::TempDir dir;
  auto protocol = test::writeProtocolAndSet(dir.path(), kProtocol, 1, fakeCorrelates);
  SessionRequest req{&protocol, dir / "set", dir / "study.sqlite", "P01"};
  std::vector<PlannedTrial> firstPlan;
  {
    PreparedSession s = prepareSession(req);
    firstPlan = s.plan;
    ScriptedPresenter presenter(dir / "study.sqlite", 6);
    RunResult r = runSession(s, protocol, presenter);
    CHECK(r.outcome == SessionOutcome::Aborted);
    CHECK(r.trialsDone == 6);
  }
  {
    Store store = Store::open(dir / "study.sqlite", {.create = false});
    auto sessions = store.sessions();
    REQUIRE(sessions.size() == 1);
    CHECK(sessions[0].status == SessionStatus::Aborted);
    CHECK(sessions[0].trialsDone == 6);
    CHECK(store.responses(sessions[0].id).size() == 12);
  }
  PreparedSession again = prepareSession(req);
  CHECK(again.resumed);
  CHECK(again.firstTrial == 6);
  CHECK(again.plan == firstPlan);
  ScriptedPresenter presenter(dir / "study.sqlite");
  RunResult r = runSession(again, protocol, presenter);
  CHECK(r.outcome == SessionOutcome::Completed);
  CHECK(r.trialsRun == 8);
  CHECK(presenter.m_screens.front() == "text:Welcome back");
  CHECK(presenter.m_screens[1] == "trial:6");
  Store store = Store::open(dir / "study.sqlite", {.create = false, .integrityCheck = true});
  CHECK(store.completedTrials(again.sessionId).size() == 14);
  CHECK(store.responses(again.sessionId).size() == 28);
  auto events = store.events(again.sessionId);
  CHECK(std::count_if(events.begin(), events.end(),
                      [](const auto& e) { return e.kind == "abort"; }) == 1);
  CHECK(std::count_if(events.begin(), events.end(),
                      [](const auto& e) { return e.kind == "resume"; }) == 1);
  CHECK(std::count_if(events.begin(), events.end(),
                      [](const auto& e) { return e.kind == "escape-confirmed"; }) == 1);
  // A completed participant needs --another-session for a further one, which gets its own seed.
  CHECK(codeOf([&] { prepareSession(req); }) == "session.already-completed");
  req.anotherSession = true;
  PreparedSession second = prepareSession(req);
  CHECK(second.record.sessionNumber == 2);
  CHECK(second.record.counterbalance == again.record.counterbalance);
  CHECK(second.record.seed != again.record.seed);
}

TEST_CASE("sessions of new participants take the next counterbalancing row",
          "[experiments][session]") {
  test::TempDir dir;
  auto protocol = test::writeProtocolAndSet(dir.path(), kProtocol, 1, fakeCorrelates);
  for (int p = 0; p < 3; ++p) {
    SessionRequest req{&protocol, dir / "set", dir / "study.sqlite", fmt::format("P{:02}", p + 1)};
    PreparedSession s = prepareSession(req);
    CHECK(s.record.counterbalance == p);
  }
}

TEST_CASE("bad input is refused before the first trial, with the reason",
          "[experiments][session]") {
  test::TempDir dir;
  auto protocol = test::writeProtocolAndSet(dir.path(), kProtocol, 1, fakeCorrelates);
  const fs::path db = dir / "study.sqlite";
  SessionRequest req{&protocol, dir / "set", db, "P01"};

  SECTION("an e-mail address as participant code") {
    req.participant = "ann@example.org";
    CHECK(codeOf([&] { prepareSession(req); }) == "participant.looks-like-email");
    CHECK_FALSE(fs::exists(db));
  }
  SECTION("a database in a folder that does not exist") {
    req.database = dir / "missing/study.sqlite";
    CHECK(codeOf([&] { prepareSession(req); }) == "store.cannot-open");
  }
  SECTION("a missing stimulus file") {
    const auto first = stimuli::readManifest(dir / "set/manifest.json").stimuli.front();
    fs::remove(fs::path(dir / "set") / first.files.front().path);
    CHECK(codeOf([&] { prepareSession(req); }) == "stimuli.missing");
    CHECK_FALSE(fs::exists(db));  // refused before the database was created
  }
  SECTION("a stimulus file altered after generation") {
    const auto last = stimuli::readManifest(dir / "set/manifest.json").stimuli.back();
    {
      std::fstream f(fs::path(dir / "set") / last.files.front().path,
                     std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(50);
      f.put('\x7f');
    }
    CHECK(codeOf([&] { prepareSession(req); }) == "stimuli.modified");
  }
  SECTION("a stimulus set that lacks stimuli of the protocol") {
    auto m = stimuli::readManifest(dir / "set/manifest.json");
    m.stimuli.pop_back();
    stimuli::writeManifest(dir / "set/manifest.json", m);
    CHECK(codeOf([&] { prepareSession(req); }) == "session.stimuli-incomplete");
  }
  SECTION("resuming against a changed protocol or stimulus set") {
    {
      PreparedSession s = prepareSession(req);
      ScriptedPresenter presenter(db, 3);
      runSession(s, protocol, presenter);
    }
    // The same protocol with another text for the end screen: another hash.
    std::string edited = std::string(kProtocol) + "  texts: {end: Thanks!}\n";
    test::TempDir other;
    auto changed = test::writeProtocolAndSet(other.path(), edited, 1, fakeCorrelates);
    REQUIRE(changed.hash != protocol.hash);
    SessionRequest r2 = req;
    r2.protocol = &changed;
    CHECK(codeOf([&] { prepareSession(r2); }) == "session.protocol-changed");
    // The same protocol with a regenerated (different) stimulus set.
    test::TempDir regenerated;
    test::writeProtocolAndSet(regenerated.path(), kProtocol, 2, fakeCorrelates);
    SessionRequest r3 = req;
    r3.stimulusDir = regenerated / "set";
    CHECK(codeOf([&] { prepareSession(r3); }) == "session.stimuli-changed");
    // A simulated observer may not continue a person's session.
    SessionRequest r4 = req;
    r4.observer = "test-observer 0123";
    CHECK(codeOf([&] { prepareSession(r4); }) == "session.observer-changed");
    // The original inputs still resume.
    CHECK(prepareSession(req).firstTrial == 3);
  }
}

TEST_CASE("a simulated observer runs the same plan and store code",
          "[experiments][session][observer]") {
  test::TempDir dir;
  auto protocol = test::writeProtocolAndSet(dir.path(), kProtocol, 1, fakeCorrelates);
  auto model = parseObserverModel(kModel, "model.yaml");
  auto manifest = stimuli::readManifest(dir / "set/manifest.json");
  checkObserverFits(model, protocol.experiment, manifest);
  std::vector<std::vector<double>> values;
  for (const char* db : {"a.sqlite", "b.sqlite"}) {
    SessionRequest req{&protocol, dir / "set", dir / db, "sim01"};
    req.observer = "test-observer";
    PreparedSession s = prepareSession(req);
    SimulatedPresenter presenter(model, s.manifest, core::deriveSeed(s.record.seed, "observer"));
    CHECK(runSession(s, protocol, presenter).outcome == SessionOutcome::Completed);
    Store store = Store::open(dir / db, {.create = false});
    std::vector<double> v;
    for (const auto& r : store.responses(s.sessionId)) {
      REQUIRE(r.value.has_value());
      CHECK(*r.value >= 0.0);
      CHECK(*r.value <= 1.0);
      v.push_back(*r.value);
    }
    CHECK(v.size() == 28);
    CHECK(store.session(s.sessionId).observer == "test-observer");
    values.push_back(v);
  }
  // Same participant code, same protocol: the same plan and the same simulated answers.
  CHECK(values[0] == values[1]);
}

TEST_CASE("a simulated 2AFC session stores one scored choice per trial",
          "[experiments][session][observer]") {
  test::TempDir dir;
  auto protocol = test::writeProtocolAndSet(dir.path(), R"(apparatus: 1
name: two-afc-test
seed: 4
stimuli:
  space:
    object: [1, 2]
    alpha: [0, -0.5, -1]
  material: {model: hazy-gloss, alpha_n: 0.04, alpha_w: 0.1, k_n: 0.6, k_w: 0.35}
  shape: {kind: blob, seed: object}
  lighting: {kind: procedural, preset: studio}
  manipulations:
    - {kind: flow-warp, alpha: alpha, gamma: 0.7, mask: alpha}
experiment:
  task: 2afc
  question: In which image does the shape look sharper?
  pairs: {kind: reference, reference: {alpha: 0}, sides: counterbalanced}
  correct: {choose: lower, variable: alpha}
  repetitions: 10
  practice: {trials: 2, feedback: true}
)");
  auto model = loadObserverModel(APPARATUS_SOURCE_DIR "/protocols/observers/warp-observer.yaml");
  auto manifest = stimuli::readManifest(dir / "set/manifest.json");
  checkObserverFits(model, protocol.experiment, manifest);
  SessionRequest req{&protocol, dir / "set", dir / "study.sqlite", "sim01"};
  req.observer = "warp-observer";
  PreparedSession s = prepareSession(req);
  REQUIRE(s.plan.size() == 2 + 4 * 10);
  // The warped member is the expected answer; it is on each side in half of the main trials.
  int targetLeft = 0;
  for (const auto& t : s.plan) {
    REQUIRE(t.kind == TrialKind::TwoAfc);
    REQUIRE(t.targetPosition >= 0);
    if (!t.practice) targetLeft += t.targetPosition == 0;
  }
  CHECK(targetLeft == 20);
  TrialView practiceView = trialView(protocol, s.plan[0], int(s.plan.size()));
  CHECK(practiceView.feedback);
  CHECK(practiceView.responseKeys == std::vector<std::string>{"f", "j"});
  CHECK_FALSE(trialView(protocol, s.plan[2], int(s.plan.size())).feedback);

  SimulatedPresenter presenter(model, s.manifest, core::deriveSeed(s.record.seed, "observer"));
  REQUIRE(runSession(s, protocol, presenter).outcome == SessionOutcome::Completed);
  Store store = Store::open(dir / "study.sqlite", {.create = false});
  auto responses = store.responses(s.sessionId);
  REQUIRE(responses.size() == 42);
  int correct = 0, main = 0;
  for (const auto& r : responses) {
    REQUIRE(r.kind == TrialKind::TwoAfc);
    REQUIRE(r.choicePosition.has_value());
    REQUIRE(r.correct.has_value());
    CHECK(r.choiceKey == (*r.choicePosition == 0 ? "f" : "j"));
    if (!r.practice) {
      ++main;
      correct += *r.correct;
    }
  }
  // The model's expected rate over |alpha| = 0.5 and 1 is about 92 %; 40 trials of a binomial.
  CHECK(main == 40);
  CHECK(correct >= 28);
}
