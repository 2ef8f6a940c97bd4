// apparatus plan-cluster PROTOCOL --shards N: per-shard estimates for a cluster job array
// (stimuli/shard_plan.hpp); scripts/slurm/submit reads `--format slurm` to fill #SBATCH lines.
#include "apps/commands.hpp"
#include "core/error.hpp"
#include "protocols/protocol.hpp"
#include "stimuli/shard_plan.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

namespace apparatus::apps {

namespace {

std::string count(std::uint64_t n) {
  if (n >= 10'000'000'000ull) return fmt::format("{:.0f} G", double(n) / 1e9);
  if (n >= 1'000'000'000ull) return fmt::format("{:.1f} G", double(n) / 1e9);
  if (n >= 10'000'000ull) return fmt::format("{:.0f} M", double(n) / 1e6);
  if (n >= 1'000'000ull) return fmt::format("{:.1f} M", double(n) / 1e6);
  if (n >= 10'000ull) return fmt::format("{:.0f} k", double(n) / 1e3);
  return fmt::format("{}", n);
}

std::string mebibytes(std::uint64_t bytes) {
  return fmt::format("{} MiB", (bytes + (1u << 20) - 1) >> 20);
}

std::string clock(double seconds) {
  if (seconds <= 0) return "-";
  const long s = long(std::ceil(seconds));
  return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
                   : fmt::format("{}:{:02}", s / 60, s % 60);
}

nlohmann::json toJson(const stimuli::ShardEstimate& e) {
  return {{"shard", e.index},
          {"stimuli", e.stimuli},
          {"renders", e.renders},
          {"frames", e.frames},
          {"pixels", e.pixels},
          {"sample_budget", e.sampleBudget},
          {"expected_samples", e.expectedSamples},
          {"memory_bytes", e.memoryBytes},
          {"seconds", e.seconds},
          {"max_seconds", e.maxSeconds}};
}

}  // namespace

void addPlanClusterCommand(CLI::App& app) {
  struct Options {
    std::string protocol;
    int shards = 1, jobs = 1, cpus = 1;
    bool preview = false, noProbe = false, allowOutside = false;
    double rate = 0, timeMargin = 2;
    int minMinutes = 2;
    std::string format = "table";
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "plan-cluster",
      "Estimate each shard's stimuli, frames, samples, memory and time for a cluster job array");
  cmd->add_option("PROTOCOL", o->protocol, "Protocol file (YAML)")->required();
  cmd->add_option("--shards,-n", o->shards, "Number of shards (job-array tasks)")
      ->required()
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--preview", o->preview, "Estimate `generate --preview`");
  cmd->add_option("--cpus", o->cpus, "Cores per task (generate --threads)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->add_option("--jobs,-j", o->jobs, "Stimuli made at the same time in a task (generate --jobs)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option(
         "--rate", o->rate,
         "Camera samples per core-second on the cluster's nodes (default: measured here with "
         "a small render)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-probe", o->noProbe, "Do not render to measure the rate (no time estimate)");
  cmd->add_option("--time-margin", o->timeMargin,
                  "Factor on the estimated time of the largest shard")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--min-minutes", o->minMinutes, "Shortest time limit to ask for")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--format", o->format,
                  "table, json, or slurm (key=value lines for scripts/slurm/submit)")
      ->check(CLI::IsMember({"table", "json", "slurm"}))
      ->capture_default_str();
  cmd->add_flag("--allow-outside-paths", o->allowOutside,
                "Let the protocol name files outside its folder and assets/");
  cmd->footer(
      "Example:\n  apparatus plan-cluster protocols/hazy-gloss-rating.yaml --shards 8 --cpus 4\n"
      "The time and memory asked for cover the largest shard with margins; see docs/cluster.md.");
  cmd->callback([o] {
    protocols::LoadOptions load;
    load.allowOutsidePaths = o->allowOutside;
    const protocols::Protocol protocol = protocols::load(o->protocol, load);
    stimuli::ShardPlanOptions options;
    options.shards = o->shards;
    options.preview = o->preview;
    options.jobs = o->jobs;
    options.cores = o->cpus;
    options.probe = !o->noProbe;
    options.samplesPerCoreSecond = o->rate;
    options.timeMargin = o->timeMargin;
    options.minMinutes = o->minMinutes;
    const stimuli::ShardPlan plan = stimuli::planShards(protocol, options);
    const std::uint64_t memoryMb = plan.requestMemoryBytes >> 20;

    if (o->format == "slurm") {
      double longest = 0;
      for (const auto& s : plan.shards) longest = std::max(longest, s.seconds);
      fmt::print(
          "protocol={}\nstimuli={}\nshards={}\ncpus_per_task={}\nmem_mb={}\ntime_minutes={}\n"
          "largest_shard={}\nlargest_seconds={:.1f}\n",
          protocol.name, plan.total.stimuli, o->shards, o->cpus, memoryMb, plan.requestMinutes,
          plan.largestShard, longest);
      // Each shard's own estimate, for comparing with what its task took.
      for (const auto& s : plan.shards)
        fmt::print("shard_{0}_stimuli={1}\nshard_{0}_seconds={2:.1f}\nshard_{0}_memory_mb={3}\n",
                   s.index, s.stimuli, s.seconds, (s.memoryBytes + (1u << 20) - 1) >> 20);
      return;
    }
    if (o->format == "json") {
      nlohmann::json shards = nlohmann::json::array();
      for (const auto& s : plan.shards) shards.push_back(toJson(s));
      fmt::print("{}\n", nlohmann::json{{"protocol", protocol.name},
                                        {"preview", o->preview},
                                        {"cpus_per_task", o->cpus},
                                        {"jobs", o->jobs},
                                        {"samples_per_core_second", plan.samplesPerCoreSecond},
                                        {"scene_seconds", plan.sceneSeconds},
                                        {"setup_seconds", plan.setupSeconds},
                                        {"spp_fraction", plan.sppFraction},
                                        {"rate_source", plan.rateSource},
                                        {"shards", shards},
                                        {"total", toJson(plan.total)},
                                        {"request",
                                         {{"mem_mb", memoryMb},
                                          {"time_minutes", plan.requestMinutes},
                                          {"largest_shard", plan.largestShard}}}}
                             .dump(2));
      return;
    }
    fmt::print("{}: {} stimuli in {} shard{}{}, {} core{} per task\n", protocol.name,
               plan.total.stimuli, o->shards, o->shards == 1 ? "" : "s",
               o->preview ? " (preview)" : "", o->cpus, o->cpus == 1 ? "" : "s");
    fmt::print("  {:>5}  {:>7}  {:>7}  {:>6}  {:>8}  {:>17}  {:>9}  {:>17}\n", "shard", "stimuli",
               "renders", "frames", "pixels", "samples (max)", "memory", "time (max)");
    auto row = [](const std::string& name, const stimuli::ShardEstimate& e) {
      fmt::print("  {:>5}  {:>7}  {:>7}  {:>6}  {:>8}  {:>17}  {:>9}  {:>17}\n", name, e.stimuli,
                 e.renders, e.frames, count(e.pixels),
                 fmt::format("{} ({})", count(e.expectedSamples), count(e.sampleBudget)),
                 mebibytes(e.memoryBytes),
                 fmt::format("{} ({})", clock(e.seconds), clock(e.maxSeconds)));
    };
    for (const auto& s : plan.shards) row(std::to_string(s.index), s);
    row("all", plan.total);
    fmt::print("rate: {}\n", plan.rateSource);
    fmt::print(
        "ask per task (largest shard {}, memory x1.25, time x{:g} up to the budget): --array=1-{} "
        "--cpus-per-task={} "
        "--mem={}M --time={}\n",
        plan.largestShard, o->timeMargin, o->shards, o->cpus, memoryMb, plan.requestMinutes);
  });
}

}  // namespace apparatus::apps
