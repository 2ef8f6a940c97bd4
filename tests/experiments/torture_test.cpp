// The SIGKILL torture test: a simulated session run by the real CLI is killed at random moments
// again and again and resumed each time. Afterwards the database must be sound, every trial
// the child acknowledged (it prints a line only after the trial's commit) must be there, and
// the plan must be complete with no trial skipped or duplicated, holding exactly the answers an
// uninterrupted run gives.
//
// APPARATUS_TORTURE_KILLS overrides the number of kills (default 200).
#include "core/rng.hpp"
#include "experiments/observer.hpp"
#include "experiments/plan.hpp"
#include "experiments/store.hpp"
#include "stimulus_set_fixture.hpp"
#include "support/run_command.hpp"

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <csignal>
#include <set>
#include <thread>

using namespace apparatus;
using namespace apparatus::experiments;
namespace fs = std::filesystem;

namespace {

const char* kProtocol = R"(apparatus: 1
name: torture
seed: 5
stimuli:
  space:
    alpha_w: [0.08, 0.11, 0.14, 0.17, 0.2]
    ratio_n: [0.2, 0.4, 0.6, 0.8]
  material: {model: hazy-gloss, alpha_n: 0.04, alpha_w: alpha_w, k_n: ratio_n * 0.9, k_w: (1 - ratio_n) * 0.9}
  shape: {kind: sphere}
  lighting: {kind: procedural, preset: studio}
experiment:
  task: rating
  scales:
    - {name: glossy, left: matte, right: glossy}
    - {name: sharp, left: sharp, right: blurry}
    - {name: hazy, left: not hazy, right: hazy}
  repetitions: 150
  order: shuffle
  breaks: {every: 100}
)";

const char* kModel = R"(observer: 1
name: torture-observer
ratings:
  noise: 0.1
  bias_sd: 0.05
  scales:
    glossy: {intercept: 0.7, weights: {ratio_n: 0.5, alpha_w: -3}}
    sharp: {intercept: 0.3, weights: {ratio_n: -0.5, alpha_w: 3}}
    hazy: {intercept: 0.1, weights: {halo_energy: 1}}
)";

// The simulated observer waits this long per trial, so that kills land inside trials.
constexpr int kTrialMs = 5;

struct Child {
  pid_t pid = -1;
  int out = -1;  // read end of the child's stdout
};

Child spawn(const std::vector<std::string>& args, int trialMs) {
  int fds[2];
  REQUIRE(::pipe2(fds, O_CLOEXEC) == 0);
  pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, STDERR_FILENO);
    ::setenv("APPARATUS_SIMULATED_TRIAL_MS", std::to_string(trialMs).c_str(), 1);
    ::setenv("APPARATUS_PROGRESS", "off", 1);
    test::execOrExit(APPARATUS_BINARY, args);
  }
  ::close(fds[1]);
  return {pid, fds[0]};
}

// Reads what is available within `ms` milliseconds (or until EOF) into `buffer`.
bool drain(int fd, std::string& buffer, int ms) {
  auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  for (;;) {
    int left = int(std::chrono::duration_cast<std::chrono::milliseconds>(
                       until - std::chrono::steady_clock::now())
                       .count());
    if (left < 0) left = 0;
    pollfd p{fd, POLLIN, 0};
    int rc = ::poll(&p, 1, left);
    if (rc <= 0) return true;  // time is up, still open
    char chunk[4096];
    ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n <= 0) return false;  // EOF
    buffer.append(chunk, std::size_t(n));
  }
}

// Trial indices from complete "committed P01 trial N (D done)" lines.
void collectAcks(const std::string& text, std::set<int>& acked, int& lines) {
  std::size_t start = 0;
  for (std::size_t nl; (nl = text.find('\n', start)) != std::string::npos; start = nl + 1) {
    std::string line = text.substr(start, nl - start);
    int trial = -1, done = -1;
    if (std::sscanf(line.c_str(), "committed P01 trial %d (%d done)", &trial, &done) == 2) {
      acked.insert(trial);
      ++lines;
    }
  }
}

}  // namespace

TEST_CASE("SIGKILL at random moments loses no acknowledged response and resumes the same plan",
          "[experiments][torture]") {
  test::TempDir dir;
  auto protocol = test::writeProtocolAndSet(dir.path(), kProtocol, 1, [](const auto& space) {
    return nlohmann::json{{"halo_energy", 0.9 * (1 - space.at("ratio_n"))}};
  });
  { std::ofstream(dir / "observer.yaml") << kModel; }
  const std::string db = dir / "study.sqlite";
  const std::vector<std::string> args = {"run",           dir / "protocol.yaml",
                                         "--stimuli",     dir / "set",
                                         "--db",          db,
                                         "--participant", "P01",
                                         "--observer",    dir / "observer.yaml",
                                         "--log-commits"};
  int kills = 200;
  if (const char* k = std::getenv("APPARATUS_TORTURE_KILLS")) kills = std::max(1, std::atoi(k));

  core::Pcg32 rng(20240501);
  std::set<int> acked;
  int ackLines = 0, killsWithProgress = 0, killsBeforeFirstCommit = 0, runs = 0, timedKills = 0;
  int killsInStartup = 0;  // before the session was ready (checks, opening the database, planning)
  double firstCommitMs = 100;  // measured below, on each run killed after some trials
  const auto started = std::chrono::steady_clock::now();
  for (int k = 0; k < kills; ++k) {
    Child child = spawn(args, kTrialMs);
    ++runs;
    std::string out;
    bool open = true;
    if (k % 2 == 0) {
      // At a random time: start-up, the pre-session checks, opening or creating the database,
      // or the first trials.
      ++timedKills;
      open = drain(child.out, out, int(rng.nextBounded(std::uint32_t(firstCommitMs + 50))));
    } else {
      // After a random number of acknowledged trials, then a random part of a trial's cycle
      // (the observer's wait, the commit, the acknowledgement).
      const int wanted = 1 + int(rng.nextBounded(15));
      const auto spawned = std::chrono::steady_clock::now();
      std::set<int> seen;
      int lines = 0;
      bool measured = false;
      while (open && lines < wanted) {
        open = drain(child.out, out, 5);
        seen.clear();
        lines = 0;
        collectAcks(out, seen, lines);
        if (lines > 0 && !measured) {
          measured = true;
          // How long this machine takes from start to the first commit: timed kills spread over
          // that interval plus some 10 trials, so they hit start-up and mid-session alike.
          firstCommitMs =
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - spawned)
                  .count();
        }
        if (std::chrono::steady_clock::now() - started > std::chrono::minutes(5)) break;
      }
      std::this_thread::sleep_for(
          std::chrono::microseconds(rng.nextBounded(kTrialMs * 1000 + 3000)));
    }
    ::kill(child.pid, SIGKILL);
    int status = 0;
    ::waitpid(child.pid, &status, 0);
    while (open) open = drain(child.out, out, 1000);  // whatever it wrote before dying
    ::close(child.out);
    if (WIFEXITED(status)) {
      INFO(out);
      FAIL("the session ended before it was killed (exit " << WEXITSTATUS(status) << ")");
    }
    REQUIRE(WTERMSIG(status) == SIGKILL);
    if (out.find("resuming session") == std::string::npos &&
        out.find("planned and stored") == std::string::npos)
      ++killsInStartup;
    const std::size_t before = acked.size();
    int lines = 0;
    collectAcks(out, acked, lines);
    ackLines += lines;
    if (acked.size() > before) ++killsWithProgress;
    if (acked.empty()) ++killsBeforeFirstCommit;
  }

  // Run to the end without interruption.
  Child last = spawn(args, 0);
  ++runs;
  std::string out;
  while (drain(last.out, out, 60000)) {
  }
  ::close(last.out);
  int status = 0;
  ::waitpid(last.pid, &status, 0);
  INFO(out);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  collectAcks(out, acked, ackLines);
  CHECK_THAT(out, Catch::Contains("session complete"));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  // The database is sound and complete.
  Store store = Store::open(db, {.create = false, .integrityCheck = true});
  CHECK(store.integrityCheck() == "ok");
  auto sessions = store.sessions();
  REQUIRE(sessions.size() == 1);
  const auto& s = sessions[0];
  CHECK(s.status == SessionStatus::Completed);
  const int total = s.trialsTotal;
  CHECK(total == 20 * 150);
  auto done = store.completedTrials(s.id);
  REQUIRE(int(done.size()) == total);
  for (int i = 0; i < total; ++i) REQUIRE(done[std::size_t(i)] == i);  // none skipped
  // Every acknowledged trial is committed (here: all are), and each trial holds one row per
  // scale: nothing duplicated.
  int missing = 0;
  for (int t : acked) missing += !std::binary_search(done.begin(), done.end(), t);
  CHECK(missing == 0);
  // No trial was acknowledged twice, so none was run twice. (A kill between a commit and its
  // acknowledgement leaves a committed trial without a line: committed >= acknowledged.)
  CHECK(ackLines == int(acked.size()));
  auto responses = store.responses(s.id);
  CHECK(int(responses.size()) == 3 * total);
  std::map<int, int> perTrial;
  for (const auto& r : responses) ++perTrial[r.trialIndex];
  for (const auto& [t, n] : perTrial) REQUIRE(n == 3);
  auto events = store.events(s.id);
  const auto resumes =
      std::count_if(events.begin(), events.end(), [](const auto& e) { return e.kind == "resume"; });

  // The answers are exactly those an uninterrupted run gives: the plan from the same seed, and
  // the observer's per-trial draws.
  PlanInput input{&protocol.experiment,
                  planStimuli(stimuli::readManifest(dir / "set/manifest.json")), s.counterbalance,
                  s.seed};
  const auto expectedPlan = plan(input);
  CHECK(store.plan(s.id) == expectedPlan);
  const ObserverModel model = loadObserverModel(dir / "observer.yaml");
  const SimulatedObserver observer(model, core::deriveSeed(s.seed, "observer"));
  const auto manifest = stimuli::readManifest(dir / "set/manifest.json");
  std::size_t differing = 0;
  for (std::size_t i = 0; i < responses.size(); ++i) {
    const auto& r = responses[i];
    const auto& t = expectedPlan[std::size_t(r.trialIndex)];
    auto values = observer.rate({"glossy", "sharp", "hazy"},
                                stimulusFeatures(*manifest.find(t.stimulusIds[0])), t.index);
    differing += r.scale != std::vector<std::string>{"glossy", "sharp", "hazy"}[i % 3] ||
                 *r.value != values[i % 3];
  }
  CHECK(differing == 0);

  fmt::print(stderr,
             "torture: {} SIGKILLs ({} at random times, {} after random numbers of trials; {} "
             "during start-up, "
             "{} with new commits, {} before the first commit), {} runs, {} resumes logged, {} "
             "trials acknowledged / {} committed / {} "
             "planned, {} response rows, acknowledged but missing: {}, differing from an "
             "uninterrupted run: {}, "
             "{:.1f} s\n",
             kills, timedKills, kills - timedKills, killsInStartup, killsWithProgress,
             killsBeforeFirstCommit, runs, resumes, acked.size(), done.size(), total,
             responses.size(), missing, differing, seconds);
  CHECK(killsWithProgress >= kills - timedKills);  // the counted kills all landed mid-session
}
