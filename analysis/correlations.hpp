// Physical correlates joined with mean ratings (seed Fig. 3.19): for every correlate and
// scale, the Pearson and Spearman correlations across stimuli between the correlate's value
// and the stimulus's mean rating, with percentile-bootstrap intervals.
//
// The intervals resample participants, not stimuli: the stimuli are the fixed design points
// of the study, and what varies from one study to the next is who rated them. Each bootstrap
// replicate of the mean ratings (mean_ratings.hpp, the same draws as the rating intervals)
// gives one replicate of every correlation. The intervals are bias-corrected percentile
// intervals (stats.hpp): a participant resample repeats some participants and so has noisier
// means, which pulls replicate correlations towards zero; the correction keeps the interval
// around the estimate.
#pragma once

#include "analysis/mean_ratings.hpp"
#include "analysis/stats.hpp"
#include "analysis/tidy.hpp"

#include <Eigen/Dense>

#include <functional>
#include <string>
#include <vector>

namespace apparatus::analysis {

struct CorrelateValue {
  std::string name;   // "halo_energy"
  double value = kNaN;
};

// The correlates of one stimulus (empty when the stimulus's material has none). Every stimulus
// of a study must give the same names in the same order. Called from several threads at once
// (one stimulus each), so it must not touch shared mutable state.
using CorrelateProvider = std::function<std::vector<CorrelateValue>(const StimulusInfo&)>;

struct CorrelateTable {
  std::vector<std::string> names;      // correlates
  std::vector<std::string> stimuli;    // rows, in the order asked for
  Eigen::MatrixXd values;              // stimuli x correlates; NaN where a stimulus has none
};

// Calls `provider` for each stimulus id (in `stimulusOrder`); ids missing from `data` get NaN.
CorrelateTable correlateTable(const TidyData& data, const std::vector<std::string>& stimulusOrder,
                              const CorrelateProvider& provider);

struct Correlation {
  std::string correlate;
  std::string scale;
  int n = 0;                  // stimuli with both values
  double pearson = kNaN;
  double spearman = kNaN;
  Interval pearsonCi{kNaN, kNaN};
  Interval spearmanCi{kNaN, kNaN};
};

// Correlates x scales, correlate-major. `correlates.stimuli` must equal `means.stimuli`.
std::vector<Correlation> correlateWithRatings(const CorrelateTable& correlates,
                                              const MeanRatings& means, double level = 0.95);

}  // namespace apparatus::analysis
