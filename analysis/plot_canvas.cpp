#include "analysis/plot_canvas.hpp"

#include "core/error.hpp"

#include <plplot/plstream.h>

#include <algorithm>
#include <cmath>

namespace apparatus::analysis::plot {

namespace {

int byte(double v) { return int(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

// Viridis (matplotlib) at t = 0, 0.1, ..., 1; linear in between.
constexpr std::array<std::array<double, 3>, 11> kViridis{{
    {0.267004, 0.004874, 0.329415}, {0.282623, 0.140926, 0.457517}, {0.253935, 0.265254, 0.529983},
    {0.206756, 0.371758, 0.553117}, {0.163625, 0.471133, 0.558148}, {0.127568, 0.566949, 0.550556},
    {0.134692, 0.658636, 0.517649}, {0.266941, 0.748751, 0.440573}, {0.477504, 0.821444, 0.318195},
    {0.741388, 0.873449, 0.149561}, {0.993248, 0.906157, 0.143936}}};
constexpr int kViridisStops = 11;

}  // namespace

Rgb viridis(double t) {
  t = std::clamp(t, 0.0, 1.0) * (kViridisStops - 1);
  int i = std::min(int(t), kViridisStops - 2);
  double f = t - i;
  const auto& a = kViridis[std::size_t(i)];
  const auto& b = kViridis[std::size_t(i) + 1];
  return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])};
}

Rgb palette(int index) {
  static constexpr std::array<Rgb, 8> kOkabeIto{{{0, 0, 0},
                                                  {0.902, 0.624, 0.0},
                                                  {0.337, 0.706, 0.914},
                                                  {0.0, 0.620, 0.451},
                                                  {0.941, 0.894, 0.259},
                                                  {0.0, 0.447, 0.698},
                                                  {0.835, 0.369, 0.0},
                                                  {0.800, 0.475, 0.655}}};
  return kOkabeIto[std::size_t(((index % 8) + 8) % 8)];
}

Canvas::Canvas(const std::filesystem::path& file, Format format, int width, int height,
               double textScale)
    : m_file(file), m_textScale(textScale) {
  m_pl = std::make_unique<plstream>();
  m_pl->sdev(format == Format::Png ? "pngcairo" : "svgcairo");
  m_pl->sfnam(m_file.path().c_str());
  m_pl->spage(0, 0, width, height, 0, 0);
  m_pl->scolbg(255, 255, 255);
  m_pl->scol0(1, 0, 0, 0);
  // Cairo's text and line anti-aliasing are on by default; keep PLplot from drawing a frame.
  m_pl->init();
  m_pl->adv(0);
  m_pl->sfont(PL_FCI_SANS, PL_FCI_UPRIGHT, PL_FCI_MEDIUM);
  m_pl->schr(0, m_textScale);
  // Tick lengths follow the text size (PLplot scales both with the page).
  m_pl->smaj(0, 1.1 * m_textScale);
  m_pl->smin(0, 0.6 * m_textScale);
  m_pl->width(1.5);
  m_pl->col0(1);
}

Canvas::~Canvas() {
  // Without finish() (an exception while drawing) the temporary file is removed by m_file.
  m_pl.reset();
}

void Canvas::finish() {
  if (m_finished) return;
  m_finished = true;
  m_pl.reset();  // plend1: flushes and closes the output file
  std::error_code ec;
  if (!std::filesystem::exists(m_file.path(), ec))
    throw core::Error("analysis.plot", "PLplot wrote no file for " + m_file.target().string(), {},
                      "check that the package plplot-driver-cairo is installed");
  m_file.commit();
}

void Canvas::viewport(double x0, double x1, double y0, double y1) {
  m_vp[0] = x0, m_vp[1] = x1, m_vp[2] = y0, m_vp[3] = y1;
  m_pl->vpor(x0, x1, y0, y1);
}

namespace {
// An empty or non-finite range (every value the same, as in a study with a handful of
// responses) widened around its value, so the panel still draws.
void widen(double& lo, double& hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0;
    hi = 1;
  } else if (lo == hi) {
    const double pad = std::max(0.5 * std::abs(lo), 0.5);
    lo -= pad;
    hi += pad;
  }
}
}  // namespace

void Canvas::window(double x0, double x1, double y0, double y1) {
  widen(x0, x1);
  widen(y0, y1);
  m_win[0] = x0, m_win[1] = x1, m_win[2] = y0, m_win[3] = y1;
  m_pl->wind(x0, x1, y0, y1);
}

namespace {
// A tick step giving about `count` labelled ticks over [lo, hi]: 1, 2 or 5 x 10^k (PLplot
// labels ticks with the step's decimals, so 2.5 x 10^k would print rounded labels).
double tickStep(double lo, double hi, int count) {
  double range = std::abs(hi - lo);
  if (!(range > 0)) return 0;
  double mag = std::pow(10.0, std::floor(std::log10(range / count)));
  double best = mag, bestError = HUGE_VAL;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    double error = std::abs(range / (m * mag) - count);
    if (error < bestError) {
      bestError = error;
      best = m * mag;
    }
  }
  return best;
}
}  // namespace

void Canvas::frame(bool xNumbers, bool yNumbers, double xTick, double yTick) {
  black();
  if (xTick <= 0) xTick = tickStep(m_win[0], m_win[1], 3);
  if (yTick <= 0) yTick = tickStep(m_win[2], m_win[3], 4);
  // Ticks point inwards on all four sides; labels only where asked.
  m_pl->box(xNumbers ? "bcnst" : "bcst", xTick, 2, yNumbers ? "bcnstv" : "bcstv", yTick, 2);
}

void Canvas::color(Rgb c) {
  m_pl->scol0(15, byte(c.r), byte(c.g), byte(c.b));
  m_pl->col0(15);
}

void Canvas::black() { color({0, 0, 0}); }
void Canvas::lineWidth(double w) { m_pl->width(w); }
void Canvas::textScale(double s) { m_pl->schr(0, m_textScale * s); }
void Canvas::symbolScale(double s) { m_pl->ssym(0, m_textScale * s); }

void Canvas::text(double x, double y, double just, const std::string& s) {
  m_pl->ptex(x, y, 1, 0, just, s.c_str());
}

void Canvas::sideText(const char* side, double displacement, double position, double just,
                      const std::string& s) {
  m_pl->mtex(side, displacement, position, just, s.c_str());
}

void Canvas::fillRect(double x0, double y0, double x1, double y1, Rgb c) {
  color(c);
  PLFLT x[4] = {x0, x1, x1, x0}, y[4] = {y0, y0, y1, y1};
  m_pl->fill(4, x, y);
}

void Canvas::polyline(const double* x, const double* y, int n) { m_pl->line(n, x, y); }

void Canvas::line(double x0, double y0, double x1, double y1) { m_pl->join(x0, y0, x1, y1); }

std::array<double, 2> Canvas::worldPerMm() {
  PLFLT x0, x1, y0, y1;
  m_pl->gspa(x0, x1, y0, y1);  // subpage in mm
  double wMm = (x1 - x0) * (m_vp[1] - m_vp[0]), hMm = (y1 - y0) * (m_vp[3] - m_vp[2]);
  return {(m_win[1] - m_win[0]) / wMm, (m_win[3] - m_win[2]) / hMm};
}

double Canvas::textHeightWorld() {
  PLFLT def, ht;
  m_pl->gchr(def, ht);  // mm
  return ht * worldPerMm()[1];
}

}  // namespace apparatus::analysis::plot
