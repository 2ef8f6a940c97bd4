#include "analysis/mean_ratings.hpp"

#include "analysis/stats.hpp"
#include "core/rng.hpp"

#include <cmath>

namespace apparatus::analysis {

namespace {

// Mean over the drawn participants of each cell; `weights[p]` = times participant p was drawn.
void cellMeans(const RatingCube& cube, const std::vector<int>& weights, Eigen::MatrixXd& out,
               Eigen::MatrixXi* counts) {
  std::size_t S = cube.stimuli.size(), K = cube.scales.size();
  Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(Eigen::Index(S), Eigen::Index(K));
  Eigen::MatrixXi n = Eigen::MatrixXi::Zero(Eigen::Index(S), Eigen::Index(K));
  for (std::size_t p = 0; p < cube.participants.size(); ++p) {
    int w = weights[p];
    if (w == 0) continue;
    const double* cell = &cube.cells[cube.index(p, 0, 0)];
    for (std::size_t s = 0; s < S; ++s)
      for (std::size_t k = 0; k < K; ++k, ++cell)
        if (!std::isnan(*cell)) {
          sums(Eigen::Index(s), Eigen::Index(k)) += w * *cell;
          n(Eigen::Index(s), Eigen::Index(k)) += w;
        }
  }
  out.resize(Eigen::Index(S), Eigen::Index(K));
  for (Eigen::Index s = 0; s < out.rows(); ++s)
    for (Eigen::Index k = 0; k < out.cols(); ++k)
      out(s, k) = n(s, k) > 0 ? sums(s, k) / n(s, k) : kNaN;
  if (counts) *counts = n;
}

}  // namespace

MeanRatings meanRatings(const RatingCube& cube, const BootstrapOptions& options) {
  MeanRatings result;
  result.stimuli = cube.stimuli;
  result.scales = cube.scales;
  std::size_t P = cube.participants.size();
  std::vector<int> weights(P, 1);
  cellMeans(cube, weights, result.mean, &result.n);
  auto S = result.mean.rows(), K = result.mean.cols();
  result.ciLow = Eigen::MatrixXd::Constant(S, K, kNaN);
  result.ciHigh = Eigen::MatrixXd::Constant(S, K, kNaN);
  if (options.replicates <= 0 || P == 0) return result;

  core::Pcg32 rng(core::deriveSeed(options.seed, "analysis/bootstrap/participants"));
  result.replicates.resize(std::size_t(options.replicates));
  for (auto& replicate : result.replicates) {
    std::fill(weights.begin(), weights.end(), 0);
    for (std::size_t i = 0; i < P; ++i) weights[rng.nextBounded(std::uint32_t(P))] += 1;
    cellMeans(cube, weights, replicate, nullptr);
  }
  std::vector<double> samples(result.replicates.size());
  for (Eigen::Index s = 0; s < S; ++s)
    for (Eigen::Index k = 0; k < K; ++k) {
      if (result.n(s, k) == 0) continue;
      for (std::size_t b = 0; b < result.replicates.size(); ++b)
        samples[b] = result.replicates[b](s, k);
      Interval ci = percentileInterval(samples, options.level);
      result.ciLow(s, k) = ci.low;
      result.ciHigh(s, k) = ci.high;
    }
  return result;
}

}  // namespace apparatus::analysis
