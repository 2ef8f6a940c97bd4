#include "analysis/exclusions.hpp"

#include "analysis/reliability.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace apparatus::analysis {

namespace {

template <typename Row>
void dropRows(std::vector<Row>& rows, const ExclusionRules& rules, ExclusionReport& report) {
  std::erase_if(rows, [&](const Row& r) {
    if (r.practice && !rules.keepPractice) {
      ++report.practiceDropped;
      return true;
    }
    if (rules.minRtMs > 0 && std::isfinite(r.rtMs) && r.rtMs < rules.minRtMs) {
      ++report.tooFastDropped;
      return true;
    }
    if (rules.maxRtMs > 0 && std::isfinite(r.rtMs) && r.rtMs > rules.maxRtMs) {
      ++report.tooSlowDropped;
      return true;
    }
    if (rules.maxDroppedFrames >= 0 && r.droppedFrames > rules.maxDroppedFrames) {
      ++report.droppedFramesDropped;
      return true;
    }
    return false;
  });
}

template <typename Row>
void dropParticipants(std::vector<Row>& rows, const std::set<std::string>& excluded,
                      ExclusionReport& report) {
  std::erase_if(rows, [&](const Row& r) {
    bool out = excluded.count(r.participant) > 0;
    report.participantRowsDropped += out;
    return out;
  });
}

}  // namespace

TidyData applyExclusions(const TidyData& data, const ExclusionRules& rules,
                         ExclusionReport* reportOut) {
  ExclusionReport report;
  TidyData out = data;
  dropRows(out.ratings, rules, report);
  dropRows(out.choices, rules, report);

  std::set<std::string> excluded;
  auto exclude = [&](const std::string& p, std::string reason) {
    if (excluded.insert(p).second) report.participants.push_back({p, std::move(reason)});
  };
  std::vector<std::string> present = out.participants();
  std::set<std::string> presentSet(present.begin(), present.end());
  for (const auto& p : rules.participants)
    if (presentSet.count(p)) exclude(p, "listed for exclusion");

  if (rules.minCompletion > 0) {
    std::map<std::string, int> counts;
    for (const auto& r : out.ratings) counts[r.participant]++;
    for (const auto& c : out.choices) counts[c.participant]++;
    int most = 0;
    for (const auto& [p, n] : counts) most = std::max(most, n);
    for (const auto& p : present) {
      int n = counts[p];
      if (n < rules.minCompletion * most)
        exclude(p, fmt::format("{} of {} responses ({:.0f} % < {:.0f} %)", n, most,
                               100.0 * n / most, 100.0 * rules.minCompletion));
    }
  }
  if (std::isfinite(rules.minRetest) && !out.ratings.empty()) {
    std::vector<RatingRow> kept;
    for (const auto& r : out.ratings)
      if (!excluded.count(r.participant)) kept.push_back(r);
    TestRetest retest = testRetest(kept, out.scaleNames());
    for (const auto& row : retest.perParticipant)
      if (!std::isfinite(row.r) || row.r < rules.minRetest)
        exclude(row.participant,
                fmt::format("test-retest r = {:.2f} < {:.2f}", row.r, rules.minRetest));
  }
  dropParticipants(out.ratings, excluded, report);
  dropParticipants(out.choices, excluded, report);
  report.ratingsKept = int(out.ratings.size());
  report.choicesKept = int(out.choices.size());
  if (reportOut) *reportOut = report;
  return out;
}

std::vector<std::string> ExclusionReport::describe(const ExclusionRules& rules) const {
  std::vector<std::string> lines;
  lines.push_back(rules.keepPractice
                      ? "practice trials kept"
                      : fmt::format("practice responses dropped: {}", practiceDropped));
  if (rules.minRtMs > 0)
    lines.push_back(
        fmt::format("responses faster than {} ms dropped: {}", rules.minRtMs, tooFastDropped));
  if (rules.maxRtMs > 0)
    lines.push_back(
        fmt::format("responses slower than {} ms dropped: {}", rules.maxRtMs, tooSlowDropped));
  if (rules.maxDroppedFrames >= 0)
    lines.push_back(fmt::format("responses of trials that dropped more than {} frame{} dropped: {}",
                                rules.maxDroppedFrames, rules.maxDroppedFrames == 1 ? "" : "s",
                                droppedFramesDropped));
  if (rules.minCompletion > 0)
    lines.push_back(
        fmt::format("participants need at least {:.0f} % of the most complete participant's "
                    "responses",
                    100.0 * rules.minCompletion));
  if (std::isfinite(rules.minRetest))
    lines.push_back(fmt::format("participants need a test-retest correlation of at least {:.2f}",
                                rules.minRetest));
  for (const auto& p : participants)
    lines.push_back(fmt::format("participant {} excluded: {}", p.participant, p.reason));
  if (!participants.empty())
    lines.push_back(
        fmt::format("responses of excluded participants dropped: {}", participantRowsDropped));
  return lines;
}

}  // namespace apparatus::analysis
