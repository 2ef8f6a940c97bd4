// The report's figures, drawn with PLplot (cairo) as PNG and SVG, from plain data.
//
//  - Map figure (seed Fig. 3.18 left, Fig. 3.19): one panel per quantity over a 2D stimulus
//    space; every stimulus is a cell coloured by its value (viridis). With `sharedRange` all
//    panels use one colour range (the seed normalises mean ratings across all stimuli and
//    scales); otherwise each panel has its own range and colour bar. With `surfaceRow` a second
//    row shows a third-order polynomial surface fitted to each panel (surface_fit.hpp), in the
//    same colours, with contour lines at the colour bar's ticks.
//  - Direction figure (Fig. 3.18 right): each scale as its loading vector in the PC1-PC2 plane
//    inside the unit circle, the axes labelled with their explained variance.
//  - Psychometric figure: proportion correct per level with Wilson intervals, the fitted
//    function, the threshold with its bootstrap interval, one panel per participant or pooled.
// Sizes, fonts and line widths are set for a printed page: a map panel is 300 px wide with text
// 24 px high (PLplot's size unit), a psychometric panel 420 x 300 px with 19 px text, at scale 1,
// so that the figures stay legible when a report shrinks them to a page's width.
#pragma once

#include "analysis/psychometric.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace apparatus::analysis {

struct FigureFormats {
  bool png = true;
  bool svg = true;
  double scale = 1.0;  // multiplies every size (2 for high-resolution PNGs)
};

struct MapPanel {
  std::string title;
  std::string subtitle;            // second title line, e.g. "r = 0.93"
  std::vector<double> x, y, value; // one entry per stimulus (cells with equal x, y are averaged)
};

struct MapFigure {
  std::string title;
  std::string xLabel, yLabel;
  std::string valueLabel;          // colour bar label
  std::vector<MapPanel> panels;
  bool sharedRange = true;
  bool surfaceRow = false;
  int columns = 0;                 // panels per row; 0: all in one row
};

struct DirectionFigure {
  std::string title;
  std::vector<std::string> labels;
  std::vector<double> pc1, pc2;    // loadings (each scale's unit vector projected on the plane)
  double explained1 = 0, explained2 = 0;  // fractions of variance
};

struct PsychometricPanel {
  std::string title;
  std::vector<PsychometricPoint> points;
  PsychometricFit fit;             // drawn when fit.ok
  double level = 0.95;             // of the Wilson intervals
};

struct PsychometricFigure {
  std::string title;
  std::string xLabel;
  std::vector<PsychometricPanel> panels;
  int columns = 0;
};

// Each writes base.png and/or base.svg and returns the files written. Throws Error
// ("analysis.plot") when PLplot's cairo driver is missing or a file cannot be written.
std::vector<std::filesystem::path> drawMapFigure(const MapFigure& figure,
                                                 const std::filesystem::path& base,
                                                 const FigureFormats& formats = {});
std::vector<std::filesystem::path> drawDirectionFigure(const DirectionFigure& figure,
                                                       const std::filesystem::path& base,
                                                       const FigureFormats& formats = {});
std::vector<std::filesystem::path> drawPsychometricFigure(const PsychometricFigure& figure,
                                                          const std::filesystem::path& base,
                                                          const FigureFormats& formats = {});

// "nice" tick positions inside [lo, hi]: multiples of the 1, 2 or 5 x 10^k step that divides the
// range into the number of steps closest to `count`.
std::vector<double> niceTicks(double lo, double hi, int count = 5);

}  // namespace apparatus::analysis
