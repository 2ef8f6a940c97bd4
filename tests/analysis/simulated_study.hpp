// A simulated rating study with a known structure, for the analysis tests and benchmarks.
//
// Stimuli form a full factorial grid over two space coordinates (alpha_w x ratio_n, like the
// hazy-gloss study). Two latent factors are functions of the coordinates; each scale's
// noiseless population rating is base + w1 f1 + w2 f2. Each simulated participant adds a
// personal offset and gain per scale and independent Gaussian response noise on every trial.
#pragma once

#include "analysis/psychometric.hpp"
#include "analysis/tidy.hpp"
#include "core/rng.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace apparatus::test {

struct SimulatedScale {
  std::string name, left, right;
  double base = 0.5, w1 = 0, w2 = 0;
};

struct SimulatedStudy {
  std::vector<double> xs{0.0833, 0.1125, 0.1417, 0.1708, 0.2};
  std::vector<double> ys{1.0 / 6, 2.0 / 6, 3.0 / 6, 4.0 / 6, 5.0 / 6};
  // Latent factors over normalised coordinates u, v in [0, 1].
  std::function<double(double, double)> f1 = [](double u, double v) { return 0.5 - v; };
  std::function<double(double, double)> f2 = [](double u, double v) { return u - 0.5; };
  std::vector<SimulatedScale> scales{
      {"glossy", "matte", "glossy", 0.5, 0.6, 0.0},
      {"sharp", "sharp", "blurry", 0.5, -0.6, 0.0},
      {"polished", "polished", "unpolished", 0.5, -0.5, 0.0},
      {"hazy", "not hazy", "hazy", 0.5, 0.0, 0.6},
      {"coated", "not coated", "coated", 0.5, 0.0, 0.5},
      {"friction", "low friction", "high friction", 0.3, -0.3, 0.0},
  };
  int participants = 14;
  int repetitions = 2;
  double noise = 0.08;          // sd of the response noise on one trial
  double offsetSd = 0.04;       // sd of a participant's offset per scale
  double gainSd = 0.1;          // sd of a participant's gain around 1
  bool clamp = true;            // keep ratings on the slider [0, 1]
  std::uint64_t seed = 7;

  double u(double x) const { return (x - xs.front()) / (xs.back() - xs.front()); }
  double v(double y) const { return (y - ys.front()) / (ys.back() - ys.front()); }
  static std::string stimulusId(std::size_t i, std::size_t j) { return fmt::format("s{}{}", i, j); }

  // Noiseless population mean of scale k at grid point (i, j).
  double truth(std::size_t k, std::size_t i, std::size_t j) const {
    const auto& s = scales[k];
    return s.base + s.w1 * f1(u(xs[i]), v(ys[j])) + s.w2 * f2(u(xs[i]), v(ys[j]));
  }

  analysis::TidyData generate() const {
    analysis::TidyData data;
    data.protocolName = "simulated-hazy-gloss";
    data.source = "simulation";
    for (const auto& s : scales) data.scales.push_back({s.name, s.left, s.right});
    for (std::size_t i = 0; i < xs.size(); ++i)
      for (std::size_t j = 0; j < ys.size(); ++j) {
        analysis::StimulusInfo st;
        st.id = stimulusId(i, j);
        st.space = {{"alpha_w", xs[i]}, {"ratio_n", ys[j]}};
        st.numeric = {{"material.alpha_w", xs[i]}, {"material.k_n", ys[j] * 0.95}};
        st.text = {{"material.model", "hazy-gloss"}};
        data.stimuli.push_back(st);
      }
    core::Pcg32 rng(seed, 11);
    auto gauss = [&rng] {
      double u1 = std::max(rng.nextDouble(), 1e-300), u2 = rng.nextDouble();
      return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    };
    for (int p = 0; p < participants; ++p) {
      std::string pid = fmt::format("P{:02d}", p + 1);
      std::vector<double> offset, gain;
      for (std::size_t k = 0; k < scales.size(); ++k) {
        offset.push_back(offsetSd * gauss());
        gain.push_back(1.0 + gainSd * gauss());
      }
      int trial = 0;
      for (int r = 1; r <= repetitions; ++r)
        for (std::size_t i = 0; i < xs.size(); ++i)
          for (std::size_t j = 0; j < ys.size(); ++j, ++trial)
            for (std::size_t k = 0; k < scales.size(); ++k) {
              analysis::RatingRow row;
              row.participant = pid;
              row.session = pid + "-1";
              row.trial = trial;
              row.block = r - 1;
              row.repetition = r;
              row.stimulusId = stimulusId(i, j);
              row.scale = scales[k].name;
              double t = truth(k, i, j);
              double value =
                  scales[k].base + gain[k] * (t - scales[k].base) + offset[k] + noise * gauss();
              row.rating = clamp ? std::clamp(value, 0.0, 1.0) : value;
              row.rtMs = 800 + 400 * rng.nextDouble() + 300 * double(k);
              data.ratings.push_back(row);
            }
    }
    return data;
  }
};

// A simulated 2AFC study: each trial pairs a reference with a test stimulus at one level of the
// condition variable; the observer picks the expected stimulus with probability psi(level) of
// a cumulative Gaussian with a per-participant threshold.
struct SimulatedTwoAfc {
  std::vector<double> levels{0.05, 0.1, 0.15, 0.2, 0.3, 0.45};
  int participants = 6;
  int trialsPerLevel = 20;
  double threshold = 0.18, sd = 0.06, lapse = 0.02, thresholdSd = 0.02;
  std::uint64_t seed = 5;

  void addTo(analysis::TidyData& data) const {
    data.levelName = "warp.alpha";
    data.question = "In which image does the shape appear sharper?";
    analysis::StimulusInfo ref;
    ref.id = "warp-0";
    ref.space = {{"warp.alpha", 0.0}};
    data.stimuli.push_back(ref);
    for (double l : levels) {
      analysis::StimulusInfo s;
      s.id = fmt::format("warp-{}", l);
      s.space = {{"warp.alpha", l}};
      data.stimuli.push_back(s);
    }
    core::Pcg32 rng(seed, 3);
    for (int p = 0; p < participants; ++p) {
      std::string pid = fmt::format("W{:02d}", p + 1);
      double u1 = std::max(rng.nextDouble(), 1e-300), u2 = rng.nextDouble();
      double t =
          threshold + thresholdSd * std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
      int trial = 0;
      for (int r = 0; r < trialsPerLevel; ++r)
        for (double l : levels) {
          analysis::ChoiceRow c;
          c.participant = pid;
          c.session = pid + "-1";
          c.trial = trial++;
          c.repetition = r + 1;
          bool testFirst = rng.nextDouble() < 0.5;
          std::string test = fmt::format("warp-{}", l);
          c.stimulusFirst = testFirst ? test : "warp-0";
          c.stimulusSecond = testFirst ? "warp-0" : test;
          double p = analysis::psychometricValue(analysis::PsychometricFamily::CumulativeGaussian,
                                                 l, t, sd, 0.5, lapse);
          bool right = rng.nextDouble() < p;
          c.correct = right ? 1 : 0;
          c.chosen = (right == testFirst) ? 0 : 1;
          c.level = l;
          c.condition = fmt::format("warp.alpha={}", l);
          c.rtMs = 600 + 300 * rng.nextDouble();
          data.choices.push_back(c);
        }
    }
  }
};

}  // namespace apparatus::test
