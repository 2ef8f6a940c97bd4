// A PLplot page set up for figures meant for a paper, and the few drawing helpers the figures
// share. Internal to the analysis module (figures.cpp); nothing outside sees PLplot.
//
// PLplot's defaults are a black background, red axes and thin lines. A Canvas instead starts a
// white page with black axes, DejaVu Sans text (cairo picks the system sans font), a
// perceptually uniform colour map (viridis) in cmap1 and the Okabe-Ito colour-blind-safe
// palette in cmap0. The file is written to a temporary name and renamed into place when the
// canvas finishes, so a half-drawn figure never appears under the final name.
#pragma once

#include "core/file_io.hpp"

#include <array>
#include <filesystem>
#include <memory>
#include <string>

class plstream;

namespace apparatus::analysis::plot {

enum class Format { Png, Svg };

struct Rgb {
  double r, g, b;  // [0, 1]
};

// Viridis colour map sampled at t in [0, 1] (clamped).
Rgb viridis(double t);
// Okabe & Ito (2008) palette: 0 black, 1 orange, 2 sky blue, 3 bluish green, 4 yellow, 5 blue,
// 6 vermillion, 7 reddish purple; wraps around.
Rgb palette(int index);

class Canvas {
 public:
  // width x height pixels (PNG) or points (SVG). `textScale` multiplies PLplot's default
  // character height.
  Canvas(const std::filesystem::path& file, Format format, int width, int height, double textScale);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  plstream& pl() { return *m_pl; }

  // Viewport in page fractions and the world window it shows.
  void viewport(double x0, double x1, double y0, double y1);
  void window(double x0, double x1, double y0, double y1);
  // A black frame with outward ticks; labels on the bottom/left when asked.
  void frame(bool xNumbers, bool yNumbers, double xTick = 0, double yTick = 0);
  void color(Rgb c);
  void black();
  void lineWidth(double w);
  void textScale(double s);
  // Size of point symbols (plpoin), relative to the text.
  void symbolScale(double s);
  // Text at world (x, y); just 0 = left, 0.5 = centre, 1 = right; vertically centred.
  void text(double x, double y, double just, const std::string& s);
  // Text outside the viewport: side "t", "b", "l", "r" (PLplot's mtex); "lv" for a horizontal
  // label on the left.
  void sideText(const char* side, double displacement, double position, double just,
                const std::string& s);
  void fillRect(double x0, double y0, double x1, double y1, Rgb c);
  void polyline(const double* x, const double* y, int n);
  void line(double x0, double y0, double x1, double y1);
  // Height of a capital letter in world y units of the current window.
  double textHeightWorld();
  // World units per millimetre on the page, x and y.
  std::array<double, 2> worldPerMm();

  // Ends the page, writes the file and renames it into place.
  void finish();

 private:
  std::unique_ptr<plstream> m_pl;
  core::AtomicFile m_file;
  double m_textScale;
  double m_vp[4] = {0, 1, 0, 1};
  double m_win[4] = {0, 1, 0, 1};
  bool m_finished = false;
};

}  // namespace apparatus::analysis::plot
