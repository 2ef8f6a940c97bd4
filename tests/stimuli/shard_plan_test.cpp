// Sizing a sharded generation (stimuli/shard_plan.hpp): the partition agrees with generate's,
// the counts follow from the protocol, the time follows from the rate, and the request covers
// the largest shard.
#include "stimuli/shard_plan.hpp"
#include "core/error.hpp"
#include "core/exr_io.hpp"
#include "core/file_io.hpp"
#include "protocols/protocol.hpp"
#include "protocols/stimulus_spec.hpp"
#include "renderer/probe_reflection.hpp"
#include "renderer/probe_table_cache.hpp"
#include "stimuli/generate.hpp"
#include "support/run_command.hpp"
#include "support/small_probe.hpp"

#include <fmt/format.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

using namespace apparatus;

namespace {

// 3 x 2 stimuli, 128 x 128 px, 8 frames, at most 256 spp, set-percentile exposure.
const std::string kTiny = std::string(APPARATUS_TEST_DATA) + "/cluster/tiny-cluster.yaml";
constexpr std::uint64_t kPixels = 128 * 128;
constexpr int kFrames = 8;
constexpr int kPoses = 5;  // a rock of 8 frames: 0 = 4, 1 = 3, 2, 5 = 7, 6
constexpr std::uint64_t kMaxSpp = 256;
constexpr std::uint64_t kExposureSamples = 6 * 64 * 64 * 16;

// The tiny protocol with some of its text replaced, under a small Venice probe (an eighth of each
// side, written beside it), in `folder`.
protocols::Protocol tinyWith(const std::filesystem::path& folder,
                             std::vector<std::pair<std::string, std::string>> edits) {
  core::writeExr(folder / "probe.exr", *testing::smallProbe("venice", 8));
  edits.emplace_back("envmap: assets/envmaps/venice.exr", "envmap: probe.exr");
  std::string yaml = core::readFile(kTiny);
  for (const auto& [from, to] : edits) {
    const auto at = yaml.find(from);
    REQUIRE(at != std::string::npos);
    yaml.replace(at, from.size(), to);
  }
  core::writeFileAtomic(folder / "tiny.yaml", yaml);
  return protocols::load(folder / "tiny.yaml");
}

stimuli::ShardPlanOptions noProbe(int shards, double rate) {
  stimuli::ShardPlanOptions o;
  o.shards = shards;
  o.probe = false;
  o.samplesPerCoreSecond = rate;
  return o;
}

}  // namespace

TEST_CASE("shard plan: the partition is generate's and the counts follow from the protocol",
          "[stimuli][shard-plan]") {
  const auto protocol = protocols::load(kTiny);
  const auto specs = protocols::expand(protocol);
  REQUIRE(specs.size() == 6);
  const int n = 4;
  const auto plan = stimuli::planShards(protocol, noProbe(n, 1e6));
  REQUIRE(plan.shards.size() == std::size_t(n));

  std::map<int, int> expected;
  for (int shard : stimuli::assignShards(specs, n, false)) expected[shard]++;
  int stimuliSum = 0;
  std::uint64_t pixelSum = 0;
  for (const auto& s : plan.shards) {
    INFO("shard " << s.index);
    CHECK(s.stimuli == expected[s.index]);
    // Every stimulus is its own render here (no manipulations): 8 frames of 128 x 128 each,
    // of which 5 distinct poses are rendered.
    CHECK(s.renders == s.stimuli);
    CHECK(s.frames == s.stimuli * kFrames);
    CHECK(s.pixels == std::uint64_t(s.stimuli) * kPoses * kPixels);
    CHECK(s.sampleBudget == s.pixels * kMaxSpp);
    CHECK(s.expectedSamples == s.sampleBudget);  // no probe: the whole budget is expected
    stimuliSum += s.stimuli;
    pixelSum += s.pixels;
  }
  CHECK(stimuliSum == 6);
  CHECK(plan.total.stimuli == 6);
  CHECK(plan.total.pixels == pixelSum);
  CHECK(plan.total.frames == 6 * kFrames);
}

TEST_CASE("shard plan: time from the rate, memory from the frames held, request with margins",
          "[stimuli][shard-plan]") {
  const auto protocol = protocols::load(kTiny);
  const double rate = 2e5;
  const auto plan = stimuli::planShards(protocol, noProbe(3, rate));
  CHECK(plan.samplesPerCoreSecond == rate);
  CHECK(plan.sceneSeconds == 0);
  for (const auto& s : plan.shards) {
    INFO("shard " << s.index);
    if (s.stimuli == 0) {
      CHECK(s.seconds == 0);
      CHECK(s.memoryBytes == stimuli::kProcessBytes);
      continue;
    }
    // Every shard also renders the exposure probe of the whole set (set-percentile).
    CHECK(s.seconds == Approx(double(kExposureSamples + s.sampleBudget) / rate));
    CHECK(s.maxSeconds == Approx(s.seconds));
    // Process, the 512 x 256 light probe, and at least one render's frames in float RGBA.
    CHECK(s.memoryBytes > stimuli::kProcessBytes + 512 * 256 * 32 + kFrames * kPixels * 16);
  }
  // Two cores halve the sampling time.
  auto twoCores = noProbe(3, rate);
  twoCores.cores = 2;
  const auto faster = stimuli::planShards(protocol, twoCores);
  CHECK(faster.shards[0].seconds == Approx(plan.shards[0].seconds / 2));

  // Two stimuli at once hold two renders' frames: the difference is one render's worth.
  auto twoJobs = noProbe(1, rate);
  twoJobs.jobs = 2;
  const auto one = stimuli::planShards(protocol, noProbe(1, rate));
  const auto two = stimuli::planShards(protocol, twoJobs);
  const std::uint64_t render = two.total.memoryBytes - one.total.memoryBytes;
  CHECK(render >= (kFrames + 3) * kPixels * 13 * 4);

  // The request covers the largest shard: memory x 1.25 in 64 MiB steps, time x 2 (but no
  // more than 1.25 x the whole budget) in minutes.
  std::uint64_t memory = 0;
  double seconds = 0;
  int largest = 0;
  std::uint64_t budget = 0;
  for (const auto& s : plan.shards) {
    memory = std::max(memory, s.memoryBytes);
    seconds = std::max(seconds, s.seconds);
    if (s.sampleBudget > budget) budget = s.sampleBudget, largest = s.index;
  }
  CHECK(plan.largestShard == largest);
  CHECK(plan.requestMemoryBytes % (64ull << 20) == 0);
  CHECK(plan.requestMemoryBytes >= memory * 5 / 4);
  CHECK(plan.requestMemoryBytes < memory * 5 / 4 + (64ull << 20));
  const int minutes = std::max(2, int(std::ceil(std::min(2 * seconds, 1.25 * seconds) / 60)));
  CHECK(plan.requestMinutes == minutes);

  // A slow node: the same work asks for more time.
  const auto slow = stimuli::planShards(protocol, noProbe(3, rate / 100));
  CHECK(slow.requestMinutes ==
        int(std::ceil(std::min(2 * seconds * 100, 1.25 * seconds * 100) / 60)));
}

TEST_CASE("shard plan: more shards than stimuli leaves empty tasks; bad options are refused",
          "[stimuli][shard-plan]") {
  const auto protocol = protocols::load(kTiny);
  const auto plan = stimuli::planShards(protocol, noProbe(10, 1e6));
  int empty = 0, stimuliSum = 0;
  for (const auto& s : plan.shards) {
    empty += s.stimuli == 0 ? 1 : 0;
    stimuliSum += s.stimuli;
  }
  CHECK(empty >= 4);
  CHECK(stimuliSum == 6);
  CHECK(plan.requestMinutes >= 2);

  auto bad = noProbe(0, 1e6);
  CHECK_THROWS_AS(stimuli::planShards(protocol, bad), core::Error);
  bad = noProbe(2, 1e6);
  bad.cores = 0;
  CHECK_THROWS_AS(stimuli::planShards(protocol, bad), core::Error);

  // Without a rate and without probing there is no time estimate, only the minimum.
  const auto unknown = stimuli::planShards(protocol, noProbe(2, 0));
  CHECK(unknown.samplesPerCoreSecond == 0);
  CHECK(unknown.shards[0].seconds == 0);
  CHECK(unknown.requestMinutes == 2);
}

TEST_CASE("shard plan: probe renders measure a rate; plan-cluster prints the request",
          "[stimuli][shard-plan][cli]") {
  const auto protocol = protocols::load(kTiny);
  stimuli::ShardPlanOptions o;
  o.shards = 3;
  o.preview = true;
  const auto plan = stimuli::planShards(protocol, o);
  CHECK(plan.samplesPerCoreSecond > 1e3);
  CHECK(plan.sppFraction > 0);
  CHECK(plan.sppFraction <= 1);
  // Preview: quarter size (32 x 32) and at most 64 spp; of the frames 0, 2, 4, 6 it keeps,
  // 4 shows frame 0's pose, so three are rendered.
  for (const auto& s : plan.shards) {
    CHECK(s.frames == s.stimuli * 4);
    CHECK(s.pixels == std::uint64_t(s.stimuli) * 3 * 32 * 32);
    CHECK(s.sampleBudget == s.pixels * 64);
    CHECK(s.expectedSamples <= s.sampleBudget);
  }

  auto r = test::runApparatus({"plan-cluster", kTiny, "--shards", "3", "--rate", "1e6",
                               "--no-probe", "--cpus", "2", "--format", "json"});
  INFO(r.err);
  REQUIRE(r.exitCode == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["shards"].size() == 3);
  CHECK(j["total"]["stimuli"] == 6);
  CHECK(j["cpus_per_task"] == 2);
  const auto given = noProbe(3, 1e6);
  stimuli::ShardPlanOptions twoCores = given;
  twoCores.cores = 2;
  const auto expected = stimuli::planShards(protocol, twoCores);
  CHECK(j["request"]["mem_mb"] == (expected.requestMemoryBytes >> 20));
  CHECK(j["request"]["time_minutes"] == expected.requestMinutes);

  auto slurm = test::runApparatus(
      {"plan-cluster", kTiny, "--shards", "3", "--no-probe", "--format", "slurm"});
  REQUIRE(slurm.exitCode == 0);
  CHECK_THAT(slurm.out, Catch::Contains("shards=3\n"));
  CHECK_THAT(slurm.out, Catch::Contains("time_minutes=2\n"));
  CHECK_THAT(
      slurm.out,
      Catch::Contains(fmt::format(
          "mem_mb={}\n", stimuli::planShards(protocol, noProbe(3, 0)).requestMemoryBytes >> 20)));

  auto zero = test::runApparatus({"plan-cluster", kTiny, "--shards", "0"});
  CHECK(zero.exitCode == 1);
}

TEST_CASE(
    "shard plan: the probes time the probe tables' build, whatever this machine's cache holds",
    "[stimuli][shard-plan][cache]") {
  // The cluster's disk cache may be cold: a plan made where the tables are already on disk must
  // not promise shards the time of reading them. A small probe keeps the build short.
  test::TempDir dir;
  const std::filesystem::path folder(dir.path());
  const auto protocol =
      tinyWith(folder, {{"render: {size: [128, 128], noise: 1.0, max_spp: 256}",
                         "render: {size: [64, 64], noise: 1.0, max_spp: 64, probe_table: on}"}});

  renderer::probe_table_cache::setDirectory(folder / "cache");
  renderer::ProbeReflection::clearCache();
  stimuli::ShardPlanOptions o;
  o.shards = 2;
  const auto s0 = renderer::probe_table_cache::stats();
  const auto first = stimuli::planShards(protocol, o);
  const auto s1 = renderer::probe_table_cache::stats();
  CHECK(s1.stored > s0.stored);  // built, and kept for the runs to come
  CHECK(first.setupSeconds > 0);
  CHECK_THAT(first.rateSource, Catch::Contains("64 px wide"));
  CHECK_THAT(first.rateSource, Catch::Contains("probe tables built"));

  // A second plan, as a new process would make it: the tables are on disk, and built again.
  renderer::ProbeReflection::clearCache();
  const auto second = stimuli::planShards(protocol, o);
  const auto s2 = renderer::probe_table_cache::stats();
  CHECK(s2.loaded == s1.loaded);
  CHECK(s2.stored - s1.stored == s1.stored - s0.stored);
  CHECK(second.setupSeconds > 0);

  renderer::probe_table_cache::useEnvironment();
  renderer::ProbeReflection::clearCache();
}

TEST_CASE("shard plan: a frame of a fixed sample count is probed narrower, at its whole count",
          "[stimuli][shard-plan]") {
  // 64 x 64 at 1536 spp is 6.3 M samples; a fixed count needs only the rate, from at most
  // 2^22 samples: 52 px wide. One stimulus, so one probe.
  test::TempDir dir;
  const auto protocol = tinyWith(
      dir.path(),
      {{"alpha_w: [0.0833, 0.1417, 0.2]", "alpha_w: [0.1417]"},
       {"ratio_n: [1/6, 4/6]", "ratio_n: [1/6]"},
       {"render: {size: [128, 128], noise: 1.0, max_spp: 256}",
        "render: {size: [64, 64], noise: 1.0, min_spp: 1536, max_spp: 1536, probe_table: off}"}});
  stimuli::ShardPlanOptions o;
  const auto plan = stimuli::planShards(protocol, o);
  CHECK_THAT(plan.rateSource, Catch::Contains("1 probe render 52 px wide reached 100 %"));
  CHECK(plan.sppFraction == 1);
  CHECK(plan.total.expectedSamples == plan.total.sampleBudget);
}
