#include "analysis/reliability.hpp"

#include "analysis/stats.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace apparatus::analysis {

double fisherAverage(const std::vector<double>& correlations) {
  double sum = 0;
  int n = 0;
  for (double r : correlations) {
    if (!std::isfinite(r)) continue;
    sum += std::atanh(std::clamp(r, -0.999999, 0.999999));
    ++n;
  }
  return n > 0 ? std::tanh(sum / n) : kNaN;
}

TestRetest testRetest(const std::vector<RatingRow>& rows,
                      const std::vector<std::string>& scaleOrder) {
  // participant -> scale -> stimulus -> repetition -> rating (mean if a repetition repeats)
  using Reps = std::map<int, std::pair<double, int>>;
  std::map<std::string, std::map<std::string, std::map<std::string, Reps>>> table;
  std::vector<std::string> participants, scales = scaleOrder;
  std::set<std::string> seenP, seenS(scales.begin(), scales.end());
  for (const auto& r : rows) {
    if (!std::isfinite(r.rating)) continue;
    if (seenP.insert(r.participant).second) participants.push_back(r.participant);
    if (seenS.insert(r.scale).second) scales.push_back(r.scale);
    auto& cell = table[r.participant][r.scale][r.stimulusId][r.repetition];
    cell.first += r.rating;
    cell.second += 1;
  }
  TestRetest out;
  std::map<std::string, std::vector<double>> byScale;
  for (const auto& p : participants) {
    std::vector<double> participantRs;
    int participantStimuli = 0;
    for (const auto& scale : scales) {
      auto sit = table[p].find(scale);
      if (sit == table[p].end()) continue;
      std::set<int> reps;
      for (const auto& [stim, byRep] : sit->second)
        for (const auto& [rep, v] : byRep) reps.insert(rep);
      std::vector<int> repList(reps.begin(), reps.end());
      std::vector<double> pairRs;
      int stimuliWithPair = 0;
      for (const auto& [stim, byRep] : sit->second) stimuliWithPair += byRep.size() >= 2;
      for (std::size_t a = 0; a < repList.size(); ++a)
        for (std::size_t b = a + 1; b < repList.size(); ++b) {
          std::vector<double> xa, xb;
          for (const auto& [stim, byRep] : sit->second) {
            auto ia = byRep.find(repList[a]), ib = byRep.find(repList[b]);
            if (ia == byRep.end() || ib == byRep.end()) continue;
            xa.push_back(ia->second.first / ia->second.second);
            xb.push_back(ib->second.first / ib->second.second);
          }
          pairRs.push_back(pearson(xa, xb));
        }
      double r = fisherAverage(pairRs);
      out.perScale.push_back({p, scale, r, stimuliWithPair});
      byScale[scale].push_back(r);
      participantRs.push_back(r);
      participantStimuli = std::max(participantStimuli, stimuliWithPair);
    }
    out.perParticipant.push_back({p, "", fisherAverage(participantRs), participantStimuli});
  }
  for (const auto& scale : scales) {
    auto& v = byScale[scale];
    std::erase_if(v, [](double r) { return !std::isfinite(r); });
    std::sort(v.begin(), v.end());
    out.medianPerScale.emplace_back(scale, v.empty() ? kNaN : quantileSorted(v, 0.5));
  }
  return out;
}

std::vector<ScaleAgreement> interParticipantAgreement(const RatingCube& cube) {
  std::vector<ScaleAgreement> out;
  std::size_t P = cube.participants.size(), S = cube.stimuli.size();
  for (std::size_t k = 0; k < cube.scales.size(); ++k) {
    // Stimuli someone rated on this scale; participants who rated all of them.
    std::vector<std::size_t> stimuli, raters;
    for (std::size_t s = 0; s < S; ++s) {
      bool any = false;
      for (std::size_t p = 0; p < P && !any; ++p) any = !std::isnan(cube.at(p, s, k));
      if (any) stimuli.push_back(s);
    }
    for (std::size_t p = 0; p < P; ++p) {
      bool all = !stimuli.empty();
      for (std::size_t s : stimuli) all = all && !std::isnan(cube.at(p, s, k));
      if (all) raters.push_back(p);
    }
    Eigen::MatrixXd m(Eigen::Index(stimuli.size()), Eigen::Index(raters.size()));
    for (std::size_t i = 0; i < stimuli.size(); ++i)
      for (std::size_t j = 0; j < raters.size(); ++j)
        m(Eigen::Index(i), Eigen::Index(j)) = cube.at(raters[j], stimuli[i], k);
    out.push_back({cube.scales[k], intraclassCorrelation(m)});
  }
  return out;
}

}  // namespace apparatus::analysis
