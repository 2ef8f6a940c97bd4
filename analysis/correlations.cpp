#include "analysis/correlations.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <map>
#include <thread>

namespace apparatus::analysis {

CorrelateTable correlateTable(const TidyData& data, const std::vector<std::string>& stimulusOrder,
                              const CorrelateProvider& provider) {
  CorrelateTable table;
  table.stimuli = stimulusOrder;
  if (!provider) return table;
  // Stimuli are independent: split them over the cores. Each result lands in its own slot, so
  // the table does not depend on the thread count.
  std::vector<std::vector<CorrelateValue>> rows(stimulusOrder.size());
  std::size_t workers = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8);
  std::vector<std::future<void>> jobs;
  for (std::size_t w = 0; w < workers; ++w)
    jobs.push_back(std::async(std::launch::async, [&, w] {
      for (std::size_t i = w; i < stimulusOrder.size(); i += workers)
        if (const StimulusInfo* s = data.findStimulus(stimulusOrder[i])) rows[i] = provider(*s);
    }));
  for (auto& j : jobs) j.get();
  for (std::size_t i = 0; i < stimulusOrder.size(); ++i) {
    for (const auto& c : rows[i]) {
      bool known = false;
      for (const auto& n : table.names) known = known || n == c.name;
      if (!known) table.names.push_back(c.name);
    }
  }
  table.values = Eigen::MatrixXd::Constant(Eigen::Index(stimulusOrder.size()),
                                           Eigen::Index(table.names.size()), kNaN);
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (const auto& c : rows[i])
      for (std::size_t j = 0; j < table.names.size(); ++j)
        if (table.names[j] == c.name) table.values(Eigen::Index(i), Eigen::Index(j)) = c.value;
  return table;
}

std::vector<Correlation> correlateWithRatings(const CorrelateTable& correlates,
                                              const MeanRatings& means, double level) {
  APPARATUS_CHECK(correlates.stimuli == means.stimuli);
  const auto S = means.mean.rows();
  const std::size_t J = correlates.names.size(), K = means.scales.size();
  std::vector<Correlation> out(J * K);
  // Replicate ratings of one scale on one set of stimuli, and their ranks: shared by every
  // correlate defined on the same stimuli (usually all of them).
  struct Replicates {
    std::vector<std::vector<double>> y, rankY;  // only the complete replicates
  };
  for (std::size_t k = 0; k < K; ++k) {
    std::map<std::vector<Eigen::Index>, Replicates> cache;
    for (std::size_t j = 0; j < J; ++j) {
      Correlation& c = out[j * K + k];
      c.correlate = correlates.names[j];
      c.scale = means.scales[k];
      // Stimuli with a correlate and a mean rating.
      std::vector<Eigen::Index> rows;
      for (Eigen::Index s = 0; s < S; ++s)
        if (std::isfinite(correlates.values(s, Eigen::Index(j))) &&
            std::isfinite(means.mean(s, Eigen::Index(k))))
          rows.push_back(s);
      c.n = int(rows.size());
      std::vector<double> x, y;
      for (auto s : rows) {
        x.push_back(correlates.values(s, Eigen::Index(j)));
        y.push_back(means.mean(s, Eigen::Index(k)));
      }
      c.pearson = pearson(x, y);
      c.spearman = spearman(x, y);
      if (means.replicates.empty() || rows.size() < 3) continue;
      auto [it, added] = cache.try_emplace(rows);
      Replicates& reps = it->second;
      if (added) {
        for (const auto& rep : means.replicates) {
          std::vector<double> v(rows.size());
          bool complete = true;
          for (std::size_t i = 0; i < rows.size(); ++i) {
            v[i] = rep(rows[i], Eigen::Index(k));
            complete = complete && std::isfinite(v[i]);
          }
          if (!complete) continue;
          reps.rankY.push_back(ranks(v));
          reps.y.push_back(std::move(v));
        }
      }
      std::vector<double> rankX = ranks(x), ps, ss;
      ps.reserve(reps.y.size());
      ss.reserve(reps.y.size());
      for (std::size_t b = 0; b < reps.y.size(); ++b) {
        ps.push_back(pearson(x, reps.y[b]));
        ss.push_back(pearson(rankX, reps.rankY[b]));
      }
      c.pearsonCi = biasCorrectedInterval(ps, c.pearson, level);
      c.spearmanCi = biasCorrectedInterval(ss, c.spearman, level);
    }
  }
  return out;
}

}  // namespace apparatus::analysis
