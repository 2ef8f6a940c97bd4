// sin(2πu) and cos(2πu) together, for the renderer's sampling code, where the angle is a
// fraction of a turn (a uniform number, a map coordinate) and the library's sincos was one of
// the larger costs per sample.
//
// The turn fraction is reduced exactly: r = u - nearest integer lies in [-1/2, 1/2], and
// 4r = q + f with q an integer quarter turn and |f| <= 1/2 (both steps are exact in binary
// floating point for |u| < 2^50). sin and cos of a = f·π/2, |a| <= π/4, are Taylor series to the
// a^15 and a^16 terms, whose first omitted terms are below 5e-17 and 3e-18 there; the quarter
// turns then swap and negate them exactly. The result is within a few units in the last place
// of the library's (tested over a million arguments: absolute error below 4e-16).
//
// turnsOf(y, x) is atan2(y, x) in turns, for the light probe's map coordinates of a direction
// (two per lookup: the library's atan2 and acos were a third of a lookup's instructions). The
// ratio t of the smaller to the larger of |x| and |y| lies in [0, 1]; above tan(π/8),
// atan t = π/4 + atan((t − 1)/(t + 1)), so the series runs over |r| <= tan(π/8): atan(r)/(2πr)
// as a polynomial of degree 10 in r², a Chebyshev fit whose error is below 4e-17 relative
// there, summed in Estrin's scheme (pairs of terms side by side: as one chain of Horner steps
// the bench's frame took about 1.5 % longer). Octants are then unfolded exactly (1/4 − a,
// 1/2 − a and the sign of y), without branches. Within a few units in the last place of the
// library's atan2/(2π) (tested).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace apparatus::core {

// x rounded to the nearest integer (ties to even), exactly, for |x| < 2^51: adding and removing
// 1.5·2^52 leaves no fraction bits. (std::nearbyint is a library call without SSE4.1.)
inline double roundToInteger(double x) {
  constexpr double kShift = 0x1.8p52;
  return (x + kShift) - kShift;
}

// For |u| < 2^50.
inline void sinCos2Pi(double u, double& sinOut, double& cosOut) {
  const double r = u - roundToInteger(u);  // [-1/2, 1/2]
  const double t = 4 * r;                   // [-2, 2] quarter turns
  const double q = roundToInteger(t);
  const double a = (t - q) * 1.57079632679489661923;  // |a| <= π/4
  const double a2 = a * a;
  // Horner in a²: sin a = a (1 - a²/3! + a⁴/5! - ...), cos a = 1 - a²/2! + a⁴/4! - ...
  double s = -1.0 / 1307674368000.0;  // -1/15!
  s = s * a2 + 1.0 / 6227020800.0;    // 1/13!
  s = s * a2 - 1.0 / 39916800.0;      // -1/11!
  s = s * a2 + 1.0 / 362880.0;        // 1/9!
  s = s * a2 - 1.0 / 5040.0;          // -1/7!
  s = s * a2 + 1.0 / 120.0;           // 1/5!
  s = s * a2 - 1.0 / 6.0;             // -1/3!
  s = a + a * a2 * s;
  double c = 1.0 / 20922789888000.0;  // 1/16!
  c = c * a2 - 1.0 / 87178291200.0;   // -1/14!
  c = c * a2 + 1.0 / 479001600.0;     // 1/12!
  c = c * a2 - 1.0 / 3628800.0;       // -1/10!
  c = c * a2 + 1.0 / 40320.0;         // 1/8!
  c = c * a2 - 1.0 / 720.0;           // -1/6!
  c = c * a2 + 1.0 / 24.0;            // 1/4!
  c = c * a2 - 0.5;                   // -1/2!
  c = 1.0 + a2 * c;
  // The quarter turns pick (s, c), (c, -s), (-s, -c) or (-c, s), chosen with bit masks: the
  // quadrant of a uniform angle is a coin toss that a branch on it mispredicts most of the time.
  // Negation flips the sign bit, as the unary minus does.
  const auto quadrant = std::uint64_t(int(q) & 3);  // q in [-2, 2]; & 3 maps -1 to 3, -2 to 2
  const std::uint64_t sBits = std::bit_cast<std::uint64_t>(s),
                      cBits = std::bit_cast<std::uint64_t>(c);
  const std::uint64_t swap = 0 - (quadrant & 1);  // all ones for odd quarter turns
  const std::uint64_t sinBits = (sBits & ~swap) | (cBits & swap);
  const std::uint64_t cosBits = (cBits & ~swap) | (sBits & swap);
  sinOut = std::bit_cast<double>(sinBits ^ ((quadrant & 2) << 62));
  cosOut = std::bit_cast<double>(cosBits ^ (((quadrant + 1) & 2) << 62));
}

// atan2(y, x)/(2π), in [-1/2, 1/2], for finite x and y; the signs of zero are atan2's.
inline double turnsOf(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool steep = ay > ax;
  const double lo = steep ? ax : ay, hi = steep ? ay : ax;
  if (!(hi > 0)) return hi == 0 ? std::copysign(std::signbit(x) ? 0.5 : 0.0, y) : x + y;
  const double t = lo / hi;                  // [0, 1]
  const bool far = t > 0.41421356237309503;  // tan(π/8)
  const double r = (far ? t - 1 : t) / (far ? t + 1 : 1.0);
  const double z = r * r, z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  // The polynomial in Estrin's scheme: its terms in parallel, not one long chain of steps.
  const double p =
      (0.15915494309189532 - 0.053051647697290656 * z) +  // 1/(2π)
      z2 * (0.03183098861655692 - 0.02273642027500392 * z) +
      z4 * ((0.017683874718384725 - 0.014468414713824675 * z) +
            z2 * (0.012238941110840396 - 0.01056826053314365 * z)) +
      z8 * ((0.00905328897479615 - 0.00692014002952943 * z) + z2 * 0.0033637991121386406);
  double a = (far ? 0.125 : 0.0) + r * p;  // atan(t)/(2π), [0, 1/8]
  a = steep ? 0.25 - a : a;
  a = std::signbit(x) ? 0.5 - a : a;
  return std::copysign(a, y);
}

}  // namespace apparatus::core
