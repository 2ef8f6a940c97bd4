#include "analysis/two_afc.hpp"

#include "analysis/binomial.hpp"
#include "analysis/stats.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace apparatus::analysis {

std::vector<PercentCorrect> percentCorrect(const std::vector<ChoiceRow>& choices, double level) {
  struct Acc {
    int trials = 0, correct = 0;
    double levelSum = 0;
    int levelCount = 0;
    std::vector<double> rts;
  };
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, Acc> acc;
  auto add = [&](const std::string& p, const std::string& c, const ChoiceRow& row) {
    auto key = std::make_pair(p, c);
    auto [it, added] = acc.try_emplace(key);
    if (added) order.push_back(key);
    it->second.trials += 1;
    it->second.correct += row.correct;
    if (std::isfinite(row.level)) {
      it->second.levelSum += row.level;
      it->second.levelCount += 1;
    }
    if (std::isfinite(row.rtMs)) it->second.rts.push_back(row.rtMs);
  };
  // A row counts in its condition and in its participant's total ("" condition): once when it
  // has no condition of its own.
  for (const auto& row : choices) {
    if (row.correct < 0) continue;
    if (!row.condition.empty()) add(row.participant, row.condition, row);
    add(row.participant, "", row);
  }
  for (const auto& row : choices) {
    if (row.correct < 0) continue;
    if (!row.condition.empty()) add(kAllParticipants, row.condition, row);
    add(kAllParticipants, "", row);
  }
  std::vector<PercentCorrect> out;
  for (const auto& key : order) {
    Acc& a = acc.at(key);
    PercentCorrect pc;
    std::sort(a.rts.begin(), a.rts.end());
    pc.medianRtMs = quantileSorted(a.rts, 0.5);  // NaN when none has a response time
    pc.participant = key.first;
    pc.condition = key.second;
    pc.level = !key.second.empty() && a.levelCount > 0 ? a.levelSum / a.levelCount : kNaN;
    pc.trials = a.trials;
    pc.correct = a.correct;
    pc.proportion = a.trials > 0 ? double(a.correct) / a.trials : kNaN;
    pc.ci = wilsonInterval(a.correct, a.trials, level);
    out.push_back(pc);
  }
  return out;
}

std::vector<PsychometricPoint> psychometricPoints(const std::vector<ChoiceRow>& choices,
                                                  const std::string& participant) {
  std::map<double, PsychometricPoint> byLevel;
  for (const auto& row : choices) {
    if (row.correct < 0 || !std::isfinite(row.level)) continue;
    if (participant != kAllParticipants && row.participant != participant) continue;
    auto& p = byLevel[row.level];
    p.level = row.level;
    p.trials += 1;
    p.correct += row.correct;
  }
  std::vector<PsychometricPoint> out;
  for (const auto& [level, p] : byLevel) out.push_back(p);
  return out;
}

}  // namespace apparatus::analysis
