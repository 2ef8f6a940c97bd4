#include "renderer/display_transform.hpp"

#include "core/color.hpp"

#include <algorithm>
#include <cmath>

namespace apparatus::renderer {
namespace {

double toneValue(ToneOperator op, double x) {
  switch (op) {
    case ToneOperator::Clip:
      return x;
    case ToneOperator::Reinhard:
      return x / (1 + x);
    case ToneOperator::Filmic:
      return x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
  }
  return x;
}

double toneSlope(ToneOperator op, double x) {
  switch (op) {
    case ToneOperator::Clip:
      return 1;
    case ToneOperator::Reinhard:
      return 1 / ((1 + x) * (1 + x));
    case ToneOperator::Filmic: {
      double n = x * (2.51 * x + 0.03), dn = 5.02 * x + 0.03;
      double d = x * (2.43 * x + 0.59) + 0.14, dd = 4.86 * x + 0.59;
      return (dn * d - n * dd) / (d * d);
    }
  }
  return 1;
}

double curveSlope(TransferCurve curve, double t) {
  if (curve == TransferCurve::Linear) return 1;
  if (t <= core::kSrgbLinearThreshold) return 12.92;
  return 1.055 / 2.4 * std::pow(t, 1.0 / 2.4 - 1.0);
}

}  // namespace

double DisplayTransform::apply(double linear) const {
  double x = std::max(0.0, exposure * linear);
  double t = std::clamp(toneValue(tone, x), 0.0, 1.0);
  return curve == TransferCurve::Srgb ? core::linearToSrgb(t) : t;
}

double DisplayTransform::slope(double linear) const {
  double x = std::max(0.0, exposure * linear);
  double t = toneValue(tone, x);
  if (t >= 1) return 0;
  return exposure * toneSlope(tone, x) * curveSlope(curve, std::max(0.0, t));
}

double DisplayTransform::inverse(double display) const {
  display = std::clamp(display, 0.0, 1.0);
  if (display <= 0) return 0;
  // apply() is continuous and non-decreasing: bracket, then bisect to double precision.
  double lo = 0, hi = 1 / exposure;
  for (int i = 0; i < 200 && apply(hi) < display - 1e-9; ++i) {
    lo = hi;
    hi *= 2;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (apply(mid) < display ? lo : hi) = mid;
  }
  return hi;
}

std::optional<ToneOperator> parseToneOperator(std::string_view name) {
  if (name == "clip" || name == "none" || name == "linear") return ToneOperator::Clip;
  if (name == "reinhard") return ToneOperator::Reinhard;
  if (name == "filmic") return ToneOperator::Filmic;
  return std::nullopt;
}

std::optional<TransferCurve> parseTransferCurve(std::string_view name) {
  if (name == "linear") return TransferCurve::Linear;
  if (name == "srgb") return TransferCurve::Srgb;
  return std::nullopt;
}

}  // namespace apparatus::renderer
