#include "analysis/psychometric.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <map>

namespace apparatus::analysis {

const char* toString(PsychometricFamily family) {
  switch (family) {
    case PsychometricFamily::CumulativeGaussian: return "gaussian";
    case PsychometricFamily::Logistic: return "logistic";
    case PsychometricFamily::Weibull: return "weibull";
  }
  return "gaussian";
}

PsychometricFamily parsePsychometricFamily(const std::string& name) {
  if (name == "gaussian" || name == "cumulative-gaussian" || name == "normal")
    return PsychometricFamily::CumulativeGaussian;
  if (name == "logistic") return PsychometricFamily::Logistic;
  if (name == "weibull") return PsychometricFamily::Weibull;
  throw core::Error("analysis.bad-option", "unknown psychometric function '" + name + "'", {},
                    "use one of: gaussian, logistic, weibull");
}

double psychometricCore(PsychometricFamily family, double x, double a, double b) {
  switch (family) {
    case PsychometricFamily::CumulativeGaussian: return normalCdf((x - a) / b);
    case PsychometricFamily::Logistic: return 1.0 / (1.0 + std::exp(-(x - a) / b));
    case PsychometricFamily::Weibull: return x <= 0 ? 0.0 : -std::expm1(-std::pow(x / a, b));
  }
  return kNaN;
}

double psychometricValue(PsychometricFamily family, double x, double a, double b, double guess,
                         double lapse) {
  return guess + (1.0 - guess - lapse) * psychometricCore(family, x, a, b);
}

double psychometricThreshold(PsychometricFamily family, double a, double b) {
  if (family == PsychometricFamily::Weibull) return a * std::pow(std::log(2.0), 1.0 / b);
  return a;
}

double psychometricSlope(PsychometricFamily family, double a, double b) {
  switch (family) {
    case PsychometricFamily::CumulativeGaussian: return normalPdf(0.0) / b;
    case PsychometricFamily::Logistic: return 0.25 / b;
    case PsychometricFamily::Weibull:
      return b * std::log(2.0) / (2.0 * psychometricThreshold(family, a, b));
  }
  return kNaN;
}

double PsychometricFit::operator()(double x) const {
  return psychometricValue(family, x, a, b, guess, lapse);
}

double binomialDeviance(const std::vector<PsychometricPoint>& points,
                        const std::vector<double>& predicted) {
  double d = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    double n = points[i].trials, k = points[i].correct;
    double p = std::clamp(predicted[i], 1e-12, 1.0 - 1e-12);
    if (k > 0) d += k * std::log(k / (n * p));
    if (n - k > 0) d += (n - k) * std::log((n - k) / (n * (1.0 - p)));
  }
  return std::max(0.0, 2.0 * d);  // >= 0; round-off can leave -1e-13 for a perfect fit
}

namespace {

// theta = (location, log scale, lapse); location is log a for the Weibull.
struct Problem {
  PsychometricFamily family;
  const std::vector<PsychometricPoint>* points;
  double guess;
  bool fitLapse;
  double bestValue = HUGE_VAL;
  std::vector<double> best;

  void params(const std::vector<double>& t, double& a, double& b, double& lapse) const {
    a = family == PsychometricFamily::Weibull ? std::exp(t[0]) : t[0];
    b = std::exp(t[1]);
    lapse = fitLapse ? t[2] : 0.0;
  }

  double negLogLikelihood(const std::vector<double>& t) {
    return negLogLikelihood(t.data(), unsigned(t.size()));
  }

  // Negative log-likelihood and, when `grad` is not null, its gradient in theta.
  double negLogLikelihood(const double* t, unsigned n, double* grad = nullptr) {
    double a = family == PsychometricFamily::Weibull ? std::exp(t[0]) : t[0];
    double b = std::exp(t[1]);
    double lapse = fitLapse ? t[2] : 0.0;
    double range = 1.0 - guess - lapse;
    double nll = 0, g0 = 0, g1 = 0, g2 = 0;
    for (const auto& pt : *points) {
      // F and its derivatives in theta[0] (location) and theta[1] (log scale).
      double f, df0, df1;
      switch (family) {
        case PsychometricFamily::CumulativeGaussian: {
          double z = (pt.level - a) / b, density = normalPdf(z);
          f = normalCdf(z);
          df0 = -density / b;
          df1 = -density * z;
          break;
        }
        case PsychometricFamily::Logistic: {
          double z = (pt.level - a) / b;
          f = 1.0 / (1.0 + std::exp(-z));
          df0 = -f * (1 - f) / b;
          df1 = -f * (1 - f) * z;
          break;
        }
        default: {
          if (pt.level <= 0) {
            f = df0 = df1 = 0;
            break;
          }
          double w = std::pow(pt.level / a, b), e = std::exp(-w);
          f = -std::expm1(-w);
          df0 = -e * b * w;
          df1 = e * w * b * std::log(pt.level / a);
          break;
        }
      }
      double p = std::clamp(guess + range * f, 1e-12, 1.0 - 1e-12);
      double k = pt.correct, m = pt.trials - pt.correct;
      nll -= k * std::log(p) + m * std::log1p(-p);
      double dp = -(k / p - m / (1.0 - p));  // d nll / d p
      g0 += dp * range * df0;
      g1 += dp * range * df1;
      g2 += dp * -f;
    }
    if (grad) {
      grad[0] = g0;
      grad[1] = g1;
      if (fitLapse) grad[2] = g2;
    }
    if (nll < bestValue) {
      bestValue = nll;
      best.assign(t, t + n);
    }
    return nll;
  }
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  return static_cast<Problem*>(data)->negLogLikelihood(x, n, grad);
}

struct Bounds {
  std::vector<double> lower, upper;
};

Bounds boundsFor(PsychometricFamily family, double xmin, double xmax, bool fitLapse,
                 double lapseMax) {
  double range = std::max(xmax - xmin, 1e-9 * std::max(1.0, std::abs(xmax)));
  Bounds b;
  if (family == PsychometricFamily::Weibull) {
    b.lower = {std::log(xmin) - 3.0, std::log(0.1)};
    b.upper = {std::log(xmax) + 3.0, std::log(50.0)};
  } else {
    b.lower = {xmin - 2.0 * range, std::log(range / 1000.0)};
    b.upper = {xmax + 2.0 * range, std::log(20.0 * range)};
  }
  if (fitLapse) {
    b.lower.push_back(0.0);
    b.upper.push_back(lapseMax);
  }
  return b;
}

// Local refinement from `start`; returns the best point the optimiser visited.
std::vector<double> refine(Problem& problem, std::vector<double> start, const Bounds& bounds,
                           double tolerance) {
  unsigned dim = unsigned(start.size());
  for (unsigned i = 0; i < dim; ++i)
    start[i] = std::clamp(start[i], bounds.lower[i], bounds.upper[i]);
  problem.bestValue = HUGE_VAL;
  problem.negLogLikelihood(start);
  nlopt::opt opt(nlopt::LD_LBFGS, dim);
  opt.set_lower_bounds(bounds.lower);
  opt.set_upper_bounds(bounds.upper);
  opt.set_min_objective(objective, &problem);
  opt.set_xtol_rel(tolerance);
  opt.set_ftol_abs(tolerance * 1e-3);
  opt.set_maxeval(3000);
  std::vector<double> step(dim);
  for (unsigned i = 0; i < dim; ++i)
    step[i] = std::max(1e-4, 0.1 * (bounds.upper[i] - bounds.lower[i]));
  if (problem.fitLapse) step[dim - 1] = std::max(1e-3, 0.25 * bounds.upper[dim - 1]);
  opt.set_initial_step(step);
  double value = 0;
  std::vector<double> x = start;
  try {
    opt.optimize(x, value);
  } catch (const std::exception&) {
    // Round-off limits and similar stops still leave the best visited point, kept below.
  }
  return problem.best;
}

struct Estimate {
  double a, b, lapse, nll;
  std::vector<double> theta;
};

// Tolerances: the reported fit is refined to 1e-7 (relative, in the parameters); bootstrap
// refits only feed percentiles and stop at 1e-5, far below the spread of the replicates.
constexpr double kFitTolerance = 1e-7, kBootstrapTolerance = 1e-5;

Estimate estimate(Problem& problem, const std::vector<double>& start, const Bounds& bounds,
                  double tolerance) {
  std::vector<double> t = refine(problem, start, bounds, tolerance);
  Estimate e;
  problem.params(t, e.a, e.b, e.lapse);
  e.nll = problem.bestValue;
  e.theta = t;
  return e;
}

// The best point of a grid over location and scale (lapse at a small value), or `incumbent`
// when it is better: a start that is not in a flat region of the likelihood.
std::vector<double> gridStart(Problem& problem, double xmin, double xmax,
                              const PsychometricOptions& options, int nLocation, int nScale,
                              const std::vector<double>& incumbent) {
  std::vector<double> start = incumbent;
  double best = incumbent.empty() ? HUGE_VAL : problem.negLogLikelihood(incumbent);
  for (int i = 0; i < nLocation; ++i)
    for (int j = 0; j < nScale; ++j) {
      double u = (i + 0.5) / nLocation, v = (j + 0.5) / nScale;
      std::vector<double> t;
      if (problem.family == PsychometricFamily::Weibull) {
        double lo = std::log(xmin) - 0.5, hi = std::log(xmax) + 0.5;
        t = {lo + u * (hi - lo), std::log(0.5) + v * (std::log(20.0) - std::log(0.5))};
      } else {
        double range = xmax - xmin;
        t = {xmin - 0.25 * range + u * 1.5 * range, std::log(range / 50.0) + v * std::log(100.0)};
      }
      if (options.fitLapse) t.push_back(std::min(0.01, options.lapseMax));
      double value = problem.negLogLikelihood(t);
      if (value < best) {
        best = value;
        start = t;
      }
    }
  return start;
}

std::vector<PsychometricPoint> mergeLevels(std::vector<PsychometricPoint> points) {
  std::map<double, PsychometricPoint> merged;
  for (const auto& p : points) {
    if (!std::isfinite(p.level) || p.trials <= 0) continue;
    auto& m = merged[p.level];
    m.level = p.level;
    m.trials += p.trials;
    m.correct += p.correct;
  }
  std::vector<PsychometricPoint> out;
  for (const auto& [level, p] : merged) out.push_back(p);
  return out;
}

}  // namespace

PsychometricFit fitPsychometric(std::vector<PsychometricPoint> input, PsychometricFamily family,
                                const PsychometricOptions& requested) {
  PsychometricOptions options = requested;
  PsychometricFit fit;
  fit.family = family;
  fit.guess = options.guess;
  std::vector<PsychometricPoint> points = mergeLevels(std::move(input));
  for (const auto& p : points) fit.trials += p.trials;
  if (points.size() < 2) {
    fit.problem = "needs at least 2 distinct levels of the condition variable";
    return fit;
  }
  if (points.size() == 2 && options.fitLapse) {
    // Two levels determine two parameters: the location and scale, with no lapse.
    options.fitLapse = false;
    fit.note =
        "two levels: the lapse rate is fixed at 0 and no degrees of freedom are left to test the "
        "fit";
  }
  double xmin = points.front().level, xmax = points.back().level;
  if (family == PsychometricFamily::Weibull && xmin <= 0) {
    fit.problem = "the Weibull function needs levels above 0";
    return fit;
  }
  Bounds bounds = boundsFor(family, xmin, xmax, options.fitLapse, options.lapseMax);
  Problem problem{family, &points, options.guess, options.fitLapse};

  std::vector<double> start = gridStart(problem, xmin, xmax, options, 15, 10, {});
  Estimate e = estimate(problem, start, bounds, kFitTolerance);
  fit.ok = std::isfinite(e.nll);
  if (!fit.ok) {
    fit.problem = "the likelihood could not be maximised";
    return fit;
  }
  fit.a = e.a;
  fit.b = e.b;
  fit.lapse = e.lapse;
  fit.threshold = psychometricThreshold(family, e.a, e.b);
  fit.slope = psychometricSlope(family, e.a, e.b);
  fit.logLikelihood = -e.nll;
  std::vector<double> predicted;
  for (const auto& p : points) predicted.push_back(fit(p.level));
  fit.deviance = binomialDeviance(points, predicted);
  fit.devianceDof = int(points.size()) - (options.fitLapse ? 3 : 2);

  if (options.bootstrap <= 0) return fit;
  core::Pcg32 rng(
      core::deriveSeed(options.seed, std::string("analysis/psychometric/") + toString(family)));
  std::vector<double> thresholds, slopes;
  int devianceAtLeast = 0;
  std::vector<PsychometricPoint> simulated = points;
  Problem replicate{family, &simulated, options.guess, options.fitLapse};
  for (int r = 0; r < options.bootstrap; ++r) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      int k = 0;
      for (int t = 0; t < points[i].trials; ++t) k += rng.nextDouble() < predicted[i];
      simulated[i].correct = k;
    }
    // Refit from the fit itself, then look for a better start on a coarse grid: in a flat
    // likelihood (a step between two levels) the first refit barely moves and the interval
    // would be falsely narrow.
    Estimate re = estimate(replicate, e.theta, bounds, kBootstrapTolerance);
    std::vector<double> other = gridStart(replicate, xmin, xmax, options, 6, 4, re.theta);
    if (other != re.theta) {
      Estimate again = estimate(replicate, other, bounds, kBootstrapTolerance);
      if (again.nll < re.nll) re = std::move(again);
    }
    if (!std::isfinite(re.nll)) continue;
    ++fit.bootstrapOk;
    thresholds.push_back(psychometricThreshold(family, re.a, re.b));
    slopes.push_back(psychometricSlope(family, re.a, re.b));
    std::vector<double> rePredicted;
    for (const auto& p : simulated)
      rePredicted.push_back(
          psychometricValue(family, p.level, re.a, re.b, options.guess, re.lapse));
    devianceAtLeast += binomialDeviance(simulated, rePredicted) >= fit.deviance;
  }
  if (fit.bootstrapOk > 0) {
    fit.thresholdCi = percentileInterval(thresholds, options.level);
    fit.slopeCi = percentileInterval(slopes, options.level);
    // With no degrees of freedom left the deviance tests nothing.
    if (fit.devianceDof > 0) fit.devianceP = double(devianceAtLeast) / fit.bootstrapOk;
  }
  return fit;
}

}  // namespace apparatus::analysis
