// Flow-guided warping: makes the shape of a depicted object look sharper (alpha < 0) or rounder
// (alpha > 0) by deforming the image along the gradient of its compression pattern, without any
// 3D reconstruction (seed section 2.1.2, Algorithm 1, Fig. 2.13 and 2.15).
//
// Steps (each is a public function below; docs/warp.md gives the reasons for every choice):
//  1. analysis channel a: cube root of luminance over its 99th percentile (a lightness);
//  2. scale selection: per pixel, the ladder width sigma_k maximising the scale-normalised
//     response sigma_k^(2 gamma) * lambda_max(T_k), refined by a parabola in log sigma, then
//     smoothed by a confidence-weighted Gaussian in log space: the scale image s (pixels);
//  3. structure tensor T at s (integration width s, derivative width derivativeRatio * s);
//  4. continuation: T smoothed along the minor eigen-direction over continuation * s;
//  5. lambda_max of the continued tensor;
//  6. local adaptation: log lambda_max centred on its local mean and divided by its local
//     standard deviation over adaptation * s (like lightness adaptation);
//  7. guiding flow: gradient of the adapted lambda, blurred at flowSmoothing * s;
//  8. displacement: each pixel travels along the flow, on the integral curve of
//     v = s * (s grad) / sqrt(1 + |s grad|^2), for a signed parameter alpha: at most alpha * s
//     pixels (a flow map, hence free of fold-overs); the speed falls to zero over s pixels at
//     the image frame and where the mask, blurred at s / 2, crosses one half;
//  9. Gaussian smoothing of the displacement at displacementSmoothing * s, times the same
//     fall-off;
// 10. resampling of every channel through the displaced coordinates (bicubic by default),
//     out(p) = in(p + d(p)), blended with the mask: where the mask is 0 the input pixel is copied
//     bit for bit, where it is 1 the warped pixel is used.
//
// alpha = 0 returns the input unchanged. For |alpha| <= 1 the displacement map has a positive
// Jacobian determinant everywhere; a guard checks it and, should it ever fall below
// minJacobian, scales the displacement down (FlowWarpResult::shrink < 1 reports it).
#pragma once

#include "core/image.hpp"
#include "stimuli/filters.hpp"
#include "stimuli/plane.hpp"
#include "stimuli/resample.hpp"
#include "stimuli/structure_tensor.hpp"

#include <string>
#include <utility>
#include <vector>

namespace apparatus::stimuli {

// How the compression measure lambda of steps 3-5 is estimated: the Gaussian structure tensor
// with continuation (Algorithm 1), or the non-oriented MLS gradient field with the isotropic
// linear basis (seed eq. 2.2-2.3, stimuli/mls_gradient.hpp), whose circular basis follows curved
// structures by itself, so no continuation step follows it. Its lambda is the fitted alignment
// mu divided by the weight mass pi r^2 / 3 of the support of radius r = 2 s (at most
// kMaxMlsSupport pixels), so it is a mean gradient energy like the tensor's lambda_max.
enum class FlowEstimator { StructureTensor, Mls };
inline constexpr double kMaxMlsSupport = 32.0;

struct FlowWarpParams {
  double alpha = 0.0;            // signed warp strength: -1 sharpens, +1 rounds (|alpha| <= 2)
  double gamma = 0.5;            // scale bias in [0, 1.5]: larger values select larger features
  double minScale = 1.0;         // smallest feature width considered, pixels
  double maxScale = 0.0;         // largest, pixels; 0 = min(32, min(width, height) / 8)
  int levelsPerOctave = 2;       // density of the scale ladder
  double scaleSmoothing = 1.5;   // width of the smoothing of the scale image, x maxScale
  double derivativeRatio = 0.5;  // derivative width / integration width of the tensors
  double continuation = 1.0;     // smoothing width along the structures, x s; 0 = off
  double adaptation = 2.0;       // neighbourhood of local adaptation, x s
  double flowSmoothing = 0.5;    // blur of the adapted lambda before its gradient, x s
  double displacementSmoothing = 1.0;  // Gaussian smoothing of the displacement, x s
  double stepPixels = 0.5;  // smallest integration step of the displacement (s / 8 above)
  Interpolation interpolation = Interpolation::Bicubic;
  bool clampToNeighbours = true;  // no overshoot beyond the 2x2 nearest source pixels
  double minJacobian = 0.1;       // fold-over guard threshold
  FlowEstimator estimator = FlowEstimator::StructureTensor;
};

// Intermediate fields, for figures (seed Fig. 2.13) and tests. All have the image's size.
struct FlowWarpFields {
  Plane analysis;       // step 1
  Plane scale;          // step 2, pixels
  Plane lambdaRaw;      // lambda_max before continuation
  Plane lambda;         // step 5
  Plane lambdaAdapted;  // step 6
  Plane flowX, flowY;   // step 7
  Plane dispX, dispY;   // step 9, after the guard: out(p) = in(p + d(p))
  Plane mask;           // the blend weight in [0, 1] (1 without a mask)
};

struct FlowWarpResult {
  core::Image image;
  FlowWarpFields fields;
  double minJacobian = 1.0;  // smallest det(I + grad d) over the image, after the guard
  double shrink = 1.0;       // factor the guard applied to the displacement (1 = none)
  // Wall time of each step, in order (for benchmarks; not part of the result's content).
  std::vector<std::pair<std::string, double>> stepSeconds;
};

// The warp. `mask` (optional) has the image's size; its "Y", "A" or "R" channel (else its first)
// is the gray-scale weight, clamped to [0, 1].
core::Image flowWarp(const core::Image& image, const FlowWarpParams& params,
                     const core::Image* mask = nullptr);
FlowWarpResult flowWarpDetailed(const core::Image& image, const FlowWarpParams& params,
                                const core::Image* mask = nullptr);

// ---- the steps ----

// Throws Error("warp.invalid-parameter") for values out of their documented ranges.
void validate(const FlowWarpParams& params);
// The gray-scale weight of a mask image; Error("warp.mask-size") when sizes differ.
Plane maskWeight(const core::Image& mask, int width, int height);
// Luminance of R, G, B (else "Y", else the first channel other than "A").
Plane luminancePlane(const core::Image& image);
// Step 1: cbrt(max(Y, 0) / p99), p99 taken over pixels with mask >= 0.5.
Plane analysisChannel(const core::Image& image, const Plane* mask);
ScaleLadder warpLadder(int width, int height, const FlowWarpParams& params);

struct ScaleSelection {
  Plane scale;       // smoothed, pixels
  Plane rawScale;    // per-pixel maximiser before smoothing, pixels
  Plane confidence;  // the maximal normalised response (0 outside the mask)
};
// Step 2. With `levels`, the tensor of every ladder level is moved there (for step 3).
ScaleSelection selectScale(const Plane& analysis, const ScaleLadder& ladder, double gamma,
                           double smoothingSigma, double derivativeRatio, const Plane* mask,
                           std::vector<TensorField>* levels = nullptr);
// Step 6.
Plane localAdaptation(const Plane& lambda, const Plane& scale, const ScaleLadder& ladder,
                      double factor, const Plane* mask);
// Step 7.
Gradient guidingFlow(const Plane& adapted, const Plane& scale, const ScaleLadder& ladder,
                     double factor);
// Step 8: the displacement d with p + d(p) the end of the integral curve from p. `speed` in
// [0, 1] multiplies the velocity (zero outside the object).
Gradient displaceAlongFlow(const Gradient& flow, const Plane& scale, const Plane& speed,
                           double alpha, double stepPixels);
// det(I + grad d) per pixel, central differences.
Plane jacobianDeterminant(const Plane& dispX, const Plane& dispY);
// The largest f in (0, 1] with det(I + f grad d) >= minDet everywhere (1 when already so).
double foldFreeFactor(const Plane& dispX, const Plane& dispY, double minDet);

// The sharpness measure that checks the direction of the warp (docs/warp.md): the compression
// index sum(lambda^2) / sum(lambda), the lambda-weighted mean of lambda_max of the structure
// tensor of the analysis channel at integration width `sigma` (derivative width sigma / 2),
// over pixels with mask >= 0.5. lambda_max is the magnitude of compression of the image along
// its dominant orientation (seed eq. 2.4); the index is the compression of the strongest
// features. Compressing them (shape sharpening) raises it, spreading them (rounding) lowers it.
double compressionIndex(const core::Image& image, const Plane* mask = nullptr, double sigma = 2.0);

}  // namespace apparatus::stimuli
