// The display transform that defines the adaptive-sampling noise target.
//
// display(L) = curve(tone(exposure * L)), clamped to [0, 1], applied per channel to linear
// radiance L. An 8-bit code value is 255 * display(L). The renderer keeps sampling a pixel
// until 255 * |display'(mean)| * (standard error of the mean) is below the target in every
// channel (first-order propagation of the error through the transform).
//  - exposure: linear multiplier (> 0).
//  - tone: Clip (none), Reinhard x / (1 + x), or Filmic (Narkowicz's fit of the ACES curve,
//    x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)).
//  - curve: Linear (code = 255 x) or Srgb (the IEC 61966-2-1 encoding).
// The stimulus tone mapping should use the same transform so that the target means what it
// says on the participant's screen.
#pragma once

#include <optional>
#include <string_view>

namespace apparatus::renderer {

enum class ToneOperator { Clip, Reinhard, Filmic };
enum class TransferCurve { Linear, Srgb };

struct DisplayTransform {
  double exposure = 1.0;
  ToneOperator tone = ToneOperator::Clip;
  TransferCurve curve = TransferCurve::Srgb;

  // Display value in [0, 1].
  double apply(double linear) const;
  // d apply / d linear (0 where clipped).
  double slope(double linear) const;
  // The smallest radiance whose display value is `display` (in [0, 1]); where the transform
  // never reaches it (a Reinhard curve's 1), the radiance at which it comes within 1e-9.
  double inverse(double display) const;
};

std::optional<ToneOperator> parseToneOperator(std::string_view name);
std::optional<TransferCurve> parseTransferCurve(std::string_view name);

}  // namespace apparatus::renderer
