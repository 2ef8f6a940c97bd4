#include "experiments/plan.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "protocols/pairs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

namespace apparatus::experiments {

namespace {

using protocols::BlockKind;
using protocols::OrderKind;

struct Unit {
  std::vector<std::size_t> members;  // stimulus indices: one (rating) or two (pair: first, second)
  long expected = -1;                // stimulus index of the expected choice, or -1
};

struct Instance {
  std::size_t unit = 0;
  int repetition = 0;
  bool swapped = false;  // 2AFC: the pair's second member is shown at position 0
  int block = 0;
};

core::Pcg32 rngFor(std::uint64_t seed, const std::string& name) {
  return core::Pcg32(core::deriveSeed(seed, name), core::hash64(name));
}

template <typename T>
void shuffle(std::vector<T>& v, core::Pcg32& rng) {
  for (std::size_t i = v.size(); i > 1; --i) {
    std::size_t j = rng.nextBounded(std::uint32_t(i));
    std::swap(v[i - 1], v[j]);
  }
}

double coordinate(const PlanStimulus& s, const std::string& variable) {
  auto it = s.space.find(variable);
  if (it == s.space.end())
    throw core::Error(
        "plan.block-variable",
        fmt::format("stimulus '{}' has no coordinate '{}' to form blocks by", s.id, variable), {},
        "check experiment.blocks.variable against the stimulus space");
  return it->second;
}

PlannedTrial makeTrial(const std::vector<PlanStimulus>& stimuli, const Unit& unit,
                       const Instance& inst, protocols::TaskKind task) {
  PlannedTrial t;
  t.kind = task == protocols::TaskKind::Rating ? TrialKind::Rating : TrialKind::TwoAfc;
  t.repetition = inst.repetition;
  t.block = inst.block;
  if (t.kind == TrialKind::Rating) {
    t.stimulusIds = {stimuli[unit.members[0]].id};
    return t;
  }
  std::size_t a = unit.members[0], b = unit.members[1];
  if (inst.swapped) std::swap(a, b);
  t.stimulusIds = {stimuli[a].id, stimuli[b].id};
  if (unit.expected >= 0) t.targetPosition = std::size_t(unit.expected) == a ? 0 : 1;
  return t;
}

}  // namespace

int balancedLatinSquareRows(int n) {
  return n % 2 == 0 ? n : 2 * n;
}

std::vector<int> balancedLatinSquareRow(int n, int row) {
  APPARATUS_CHECK_GT(n, 0);
  const int rows = balancedLatinSquareRows(n);
  row = ((row % rows) + rows) % rows;
  // Williams: first row 0, 1, n-1, 2, n-2, ...; row r adds r mod n; odd n adds the reversals.
  std::vector<int> first(static_cast<std::size_t>(n));
  for (int j = 0, lo = 1, hi = n - 1; j < n; ++j) {
    if (j == 0)
      first[0] = 0;
    else if (j % 2 == 1)
      first[std::size_t(j)] = lo++;
    else
      first[std::size_t(j)] = hi--;
  }
  std::vector<int> out(static_cast<std::size_t>(n));
  const int shift = row % n;
  for (int j = 0; j < n; ++j) out[std::size_t(j)] = (first[std::size_t(j)] + shift) % n;
  if (row >= n) std::reverse(out.begin(), out.end());
  return out;
}

std::uint64_t sessionSeed(std::uint64_t protocolSeed, const std::string& participant,
                          int sessionNumber) {
  return core::deriveSeed(protocolSeed, fmt::format("session/{}/{}", participant, sessionNumber));
}

std::vector<PlanStimulus> planStimuli(const stimuli::Manifest& manifest) {
  std::vector<PlanStimulus> out;
  out.reserve(manifest.stimuli.size());
  for (const auto& s : manifest.stimuli) out.push_back({s.id, s.space});
  return out;
}

std::vector<PlannedTrial> plan(const PlanInput& input) {
  APPARATUS_CHECK(input.experiment != nullptr);
  APPARATUS_CHECK_GE(input.counterbalance, 0);
  const protocols::ExperimentSpec& ex = *input.experiment;
  const auto& stimuli = input.stimuli;
  if (stimuli.empty())
    throw core::Error("plan.empty", "the stimulus set has no stimuli to plan trials with", {},
                      "generate the stimulus set with `apparatus generate` first");
  if (ex.repetitions < 1)
    throw core::Error("plan.repetitions",
                      fmt::format("repetitions is {}; it must be at least 1", ex.repetitions));

  // Units.
  std::vector<Unit> units;
  if (ex.task == protocols::TaskKind::Rating) {
    for (std::size_t i = 0; i < stimuli.size(); ++i) units.push_back({{i}, -1});
  } else {
    std::vector<std::map<std::string, double>> coords;
    for (const auto& s : stimuli) coords.push_back(s.space);
    for (const auto& p : protocols::formPairs(ex, coords))
      units.push_back({{p.first, p.second}, p.expected});
    if (units.empty())
      throw core::Error("plan.no-pairs", "the stimulus set forms no 2AFC pairs", {},
                        "check experiment.pairs against the stimulus space");
  }
  const int reps = ex.repetitions;
  const std::size_t unitCount = units.size();

  // Instances, repetition-major, with sides.
  std::vector<Instance> instances;
  instances.reserve(unitCount * std::size_t(reps));
  for (int r = 0; r < reps; ++r)
    for (std::size_t u = 0; u < unitCount; ++u) instances.push_back({u, r, false, 0});
  if (ex.task == protocols::TaskKind::TwoAfc) {
    core::Pcg32 rng = rngFor(input.seed, "plan/sides");
    if (ex.pairs.sides == protocols::SideBalance::Random) {
      for (auto& inst : instances) inst.swapped = rng.nextBounded(2) == 1;
    } else {
      // Which pairs get the spare (odd) showing on the left: a seeded half of them.
      std::vector<std::size_t> order(unitCount);
      std::iota(order.begin(), order.end(), std::size_t(0));
      shuffle(order, rng);
      std::vector<bool> spareLeft(unitCount, false);
      for (std::size_t k = 0; k < unitCount / 2; ++k) spareLeft[order[k]] = true;
      for (std::size_t u = 0; u < unitCount; ++u) {
        int left = reps / 2 + ((reps % 2 == 1 && spareLeft[u]) ? 1 : 0);
        std::vector<int> swapped(std::size_t(reps), 1);
        for (int k = 0; k < left; ++k) swapped[std::size_t(k)] = 0;
        shuffle(swapped, rng);
        for (int r = 0; r < reps; ++r)
          instances[std::size_t(r) * unitCount + u].swapped = swapped[std::size_t(r)] != 0;
      }
    }
  }

  // Blocks.
  int blockCount = 1;
  switch (ex.blocks.kind) {
    case BlockKind::None:
      break;
    case BlockKind::Repetition:
      blockCount = reps;
      for (auto& inst : instances) inst.block = inst.repetition;
      break;
    case BlockKind::Variable: {
      std::vector<double> values;
      auto unitValue = [&](std::size_t u) {
        return coordinate(stimuli[units[u].members.back()], ex.blocks.variable);
      };
      for (std::size_t u = 0; u < unitCount; ++u) values.push_back(unitValue(u));
      std::vector<double> levels = values;
      std::sort(levels.begin(), levels.end());
      levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
      blockCount = int(levels.size());
      for (auto& inst : instances)
        inst.block =
            int(std::lower_bound(levels.begin(), levels.end(), values[inst.unit]) - levels.begin());
      break;
    }
    case BlockKind::Count: {
      const std::size_t n = instances.size();
      const std::size_t count = std::min<std::size_t>(std::size_t(std::max(1, ex.blocks.count)), n);
      blockCount = int(count);
      for (std::size_t k = 0; k < count; ++k)
        for (std::size_t i = k * n / count; i < (k + 1) * n / count; ++i)
          instances[i].block = int(k);
      break;
    }
  }
  std::vector<std::vector<Instance>> blocks(static_cast<std::size_t>(blockCount));
  for (const auto& inst : instances) blocks[std::size_t(inst.block)].push_back(inst);

  // Order within each block.
  for (int b = 0; b < blockCount; ++b) {
    auto& block = blocks[std::size_t(b)];
    switch (ex.order) {
      case OrderKind::Fixed:
        break;
      case OrderKind::Shuffle: {
        core::Pcg32 rng = rngFor(input.seed, fmt::format("plan/order/{}", b));
        shuffle(block, rng);
        break;
      }
      case OrderKind::LatinSquare: {
        std::vector<Instance> ordered;
        ordered.reserve(block.size());
        for (int r = 0; r < reps; ++r) {
          std::vector<Instance> ofRep;
          for (const auto& inst : block)
            if (inst.repetition == r) ofRep.push_back(inst);
          if (ofRep.empty()) continue;
          auto row = balancedLatinSquareRow(int(ofRep.size()), input.counterbalance + r);
          for (int j : row) ordered.push_back(ofRep[std::size_t(j)]);
        }
        block = std::move(ordered);
        break;
      }
    }
  }

  // Order of the blocks.
  std::vector<int> blockOrder(static_cast<std::size_t>(blockCount));
  std::iota(blockOrder.begin(), blockOrder.end(), 0);
  if (ex.blocks.order == OrderKind::Shuffle) {
    core::Pcg32 rng = rngFor(input.seed, "plan/blocks");
    shuffle(blockOrder, rng);
  } else if (ex.blocks.order == OrderKind::LatinSquare) {
    blockOrder = balancedLatinSquareRow(blockCount, input.counterbalance);
  }

  std::vector<PlannedTrial> out;
  // Practice first.
  if (ex.practice.trials > 0) {
    core::Pcg32 rng = rngFor(input.seed, "plan/practice");
    std::vector<std::size_t> pool;
    for (int k = 0; k < ex.practice.trials; ++k) {
      const std::size_t cycle = std::size_t(k) / unitCount;
      if (std::size_t(k) % unitCount == 0) {
        pool.resize(unitCount);
        std::iota(pool.begin(), pool.end(), std::size_t(0));
        if (ex.practice.selection == protocols::PracticeSelection::Random) shuffle(pool, rng);
      }
      // cppcheck-suppress containerOutOfBounds ; the pool is filled at k = 0, above
      Instance inst{pool[std::size_t(k) % unitCount], int(cycle), false, -1};
      if (ex.task == protocols::TaskKind::TwoAfc) inst.swapped = rng.nextBounded(2) == 1;
      PlannedTrial t = makeTrial(stimuli, units[inst.unit], inst, ex.task);
      t.practice = true;
      out.push_back(std::move(t));
    }
  }
  int mainPosition = 0;
  for (int b : blockOrder) {
    for (const auto& inst : blocks[std::size_t(b)]) {
      PlannedTrial t = makeTrial(stimuli, units[inst.unit], inst, ex.task);
      t.breakBefore =
          ex.breaks.every > 0 && mainPosition > 0 && mainPosition % ex.breaks.every == 0;
      out.push_back(std::move(t));
      ++mainPosition;
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i].index = int(i);
  return out;
}

}  // namespace apparatus::experiments
