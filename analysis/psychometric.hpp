// Psychometric functions for two-alternative forced choice, fitted by maximum likelihood.
//
//   psi(x) = gamma + (1 - gamma - lambda) F(x; a, b)
//
// gamma: guess rate, fixed (0.5 for 2AFC); lambda: lapse rate, free in [0, lapseMax]
// (default 0.06, Wichmann & Hill 2001) or fixed at 0. F is one of
//   CumulativeGaussian  F = Phi((x - a) / b)                  a: location, b > 0: sd (units of x)
//   Logistic            F = 1 / (1 + exp(-(x - a) / b))       a: location, b > 0: scale
//   Weibull             F = 1 - exp(-(x / a)^b), x > 0        a > 0: scale, b > 0: shape
// Every family reports the same two summaries, so they can be compared:
//   threshold t = F^-1(0.5) (x where performance is halfway between guess and 1 - lambda;
//                 75 % correct without lapses): a, a, a (ln 2)^(1/b);
//   slope       = dF/dx at t (1 / units of x): phi(0)/b, 1/(4b), b ln2 / (2t).
// The likelihood is binomial over the levels. The fit starts from the best point of a coarse
// grid over (a, b) and refines theta = (a, log b, lambda) (log a for the Weibull) with NLopt's
// bounded L-BFGS on the analytic gradient. Deviance is
// twice the log-likelihood ratio against the saturated model. Parametric bootstrap
// (Wichmann & Hill 2001): draw new counts from the fitted psi at the same levels and trial
// counts, refit, and take percentile intervals of threshold and slope; the same replicates give
// the deviance's p-value (share of replicate deviances at least as large as the observed one).
#pragma once

#include "analysis/stats.hpp"
#include "analysis/tidy.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace apparatus::analysis {

enum class PsychometricFamily { CumulativeGaussian, Logistic, Weibull };

const char* toString(PsychometricFamily family);
// "gaussian" (or "cumulative-gaussian", "normal"), "logistic", "weibull".
PsychometricFamily parsePsychometricFamily(const std::string& name);

struct PsychometricPoint {
  double level = 0;
  int trials = 0;
  int correct = 0;
};

struct PsychometricOptions {
  double guess = 0.5;
  bool fitLapse = true;
  double lapseMax = 0.06;
  int bootstrap = 1000;        // parametric-bootstrap replicates (0: no intervals)
  double level = 0.95;
  std::uint64_t seed = 1;
};

struct PsychometricFit {
  PsychometricFamily family = PsychometricFamily::CumulativeGaussian;
  bool ok = false;             // false when the data cannot be fitted (see `problem`)
  std::string problem;
  std::string note;            // a caveat of a fit that is ok (e.g. only two levels)
  double a = kNaN, b = kNaN, lapse = 0, guess = 0.5;
  double threshold = kNaN, slope = kNaN;
  Interval thresholdCi{kNaN, kNaN};
  Interval slopeCi{kNaN, kNaN};
  double logLikelihood = kNaN;
  double deviance = kNaN;
  int devianceDof = 0;         // levels minus free parameters
  double devianceP = kNaN;     // from the bootstrap; NaN without it
  int trials = 0;
  int bootstrapOk = 0;         // replicates whose refit succeeded

  double operator()(double x) const;  // psi(x)
};

// The sigmoid F of a family with parameters (a, b).
double psychometricCore(PsychometricFamily family, double x, double a, double b);
// psi(x) for given parameters.
double psychometricValue(PsychometricFamily family, double x, double a, double b, double guess,
                         double lapse);
// Threshold and slope of (a, b) as defined above.
double psychometricThreshold(PsychometricFamily family, double a, double b);
double psychometricSlope(PsychometricFamily family, double a, double b);

// Merges points at equal levels; needs at least 2 distinct levels (and x > 0 for Weibull),
// otherwise returns ok = false with the reason. With exactly 2 levels the lapse rate is fixed
// at 0 (two parameters from two levels; `note` says so and the deviance has 0 df).
PsychometricFit fitPsychometric(std::vector<PsychometricPoint> points, PsychometricFamily family,
                                const PsychometricOptions& options);

// Binomial deviance of predicted proportions against the saturated model.
double binomialDeviance(const std::vector<PsychometricPoint>& points,
                        const std::vector<double>& predicted);

}  // namespace apparatus::analysis
