// Cross-sections of a single scratch (seed section 3.2.2, Fig. 3.26): the groove's depth
// profile across the scratch, as a polyline.
//
// A profile is stored normalised by its width: x runs from -0.5 to 0.5 (one width), z <= 0 is
// the depth below the surface in widths, and both ends lie on the surface (z = 0). The scratch
// BRDF depends only on this shape, not on the absolute size, so a 20 um x 5 um V-groove and a
// 40 um x 10 um one share a table; the absolute width sets how much surface a scratch covers.
//
// Analytic profiles (width w > 0 and depth d > 0 in micrometres):
//   V-groove  two straight walls meeting at depth d; with an opening angle A (degrees, in
//             [10, 178]) the depth is d = (w/2) / tan(A/2) instead.
//   rounded   a circular arc through both edges and the bottom point (0, -d); needs d <= w/2
//             (a half circle at most; deeper arcs would overhang).
//   gaussian  z = -d (g(x) - g(w/2)) / (1 - g(w/2)), g(x) = exp(-x^2 / (2 s^2)), s = w/6:
//             a bell-shaped groove that meets the surface at its edges.
//   flat      z = 0 everywhere: no groove at all (a mirror; the reference case of the tests).
// Measured profiles are CSV polylines (see loadMeasuredProfile).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace apparatus::materials {

struct ScratchProfile {
  std::vector<double> x;  // increasing, x.front() = -0.5, x.back() = 0.5 (widths)
  std::vector<double> z;  // <= 0, z.front() = z.back() = 0 (widths)
  double widthUm = 0;     // absolute width, micrometres
  std::string name;       // e.g. "v-groove 20 x 5 um", for reports and figures

  double depthUm() const;  // deepest point below the surface, micrometres
};

// Every constructor throws core::Error("material.bad-parameter") for out-of-range values.
ScratchProfile vGrooveProfile(double widthUm, double depthUm);
// Depth of a V-groove of the given width and opening angle (degrees).
double vGrooveDepthForOpening(double widthUm, double openingDeg);
ScratchProfile roundedProfile(double widthUm, double depthUm, int segments = 64);
ScratchProfile gaussianProfile(double widthUm, double depthUm, int segments = 64);
ScratchProfile flatProfile(double widthUm);

// A polyline in micrometres (x increasing, at least 2 points), levelled so that its two ends
// lie on the surface: the straight line through the end points is subtracted, then points that
// rise above the surface are clipped to it (pile-up ridges beside a scratch are not modelled).
ScratchProfile profileFromPolyline(const std::vector<double>& xUm, const std::vector<double>& zUm,
                                   std::string name);

// Reads a measured profile: one "x_um, z_um" pair per line (comma, semicolon, tab or spaces
// between them), x increasing; blank lines, lines starting with '#' and one header line of
// text are skipped. Errors are core::Error("profile.bad-file") naming file:line.
ScratchProfile loadMeasuredProfile(const std::filesystem::path& csv);

// SHA-256 (hex) of the normalised shape: equal shapes give equal hashes, whatever their width.
std::string profileShapeHash(const ScratchProfile& profile);

}  // namespace apparatus::materials
