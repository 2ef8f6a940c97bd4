#include "analysis/figures.hpp"

#include "analysis/binomial.hpp"
#include "analysis/plot_canvas.hpp"
#include "analysis/surface_fit.hpp"
#include "core/error.hpp"

#include <fmt/format.h>
#include <plplot/plstream.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <ranges>

namespace apparatus::analysis {

namespace fs = std::filesystem;
using plot::Canvas;
using plot::Rgb;

std::vector<double> niceTicks(double lo, double hi, int count) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return out;
  // The 1, 2 or 5 x 10^k step whose number of steps over the range is closest to `count`.
  double range = hi - lo, mag = std::pow(10.0, std::floor(std::log10(range / std::max(1, count))));
  double step = mag, bestError = HUGE_VAL;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    double error = std::abs(range / (m * mag) - count);
    if (error < bestError) {
      bestError = error;
      step = m * mag;
    }
  }
  // Integer multiples, so that labels do not collect round-off from repeated additions.
  for (double k = std::ceil(lo / step - 1e-9); k <= std::floor(hi / step + 1e-9); k += 1)
    out.push_back(k * step);
  return out;
}

namespace {

constexpr Rgb kGrey{0.55, 0.55, 0.55};
constexpr Rgb kLightGrey{0.85, 0.85, 0.85};
constexpr Rgb kWhite{1, 1, 1};

// PLplot's default character height grows with the page (about 2.3 % of the mean of its width
// and height, measured with the cairo driver); the figures instead ask for a text height in
// pixels, tied to their panel size, so that a one-panel and a twelve-panel figure read alike.
double textScaleFor(double textPx, int width, int height) {
  return textPx / (0.023 * 0.5 * (width + height));
}

std::vector<fs::path> render(const fs::path& base, const FigureFormats& formats, int width,
                             int height, double textPx, const std::function<void(Canvas&)>& draw) {
  const double textScale = textScaleFor(textPx, width, height);
  std::vector<fs::path> files;
  auto one = [&](plot::Format format, const char* ext) {
    fs::path file = base;
    file += ext;
    Canvas canvas(file, format, width, height, textScale);
    draw(canvas);
    canvas.finish();
    files.push_back(file);
  };
  if (formats.png) one(plot::Format::Png, ".png");
  if (formats.svg) one(plot::Format::Svg, ".svg");
  return files;
}

// A tick's label with as many decimals as the ticks' step needs (0.005 apart: 0.515, 0.52 ...
// would repeat digits at 3 significant figures), at most 6.
std::string tickLabel(double v, double step = 0) {
  std::string s;
  if (step > 0 && std::isfinite(step)) {
    const int decimals = std::clamp(int(std::ceil(-std::log10(step) - 1e-9)), 0, 6);
    s = fmt::format("{:.{}f}", v, decimals);
    // Trailing zeros go, as at 3 significant figures (0.50 -> 0.5), but not digits the step needs.
    if (s.find('.') != std::string::npos) {
      while (s.back() == '0') s.pop_back();
      if (s.back() == '.') s.pop_back();
    }
  } else {
    s = fmt::format("{:.3g}", v);
  }
  return s == "-0" ? "0" : s;
}

// A page laid out in pixels; converts to PLplot's page fractions (y from the bottom).
struct Layout {
  double width, height;
  void viewport(Canvas& c, double left, double top, double w, double h) const {
    c.viewport(left / width, (left + w) / width, 1.0 - (top + h) / height, 1.0 - top / height);
  }
};

// Cells of a 2D grid of stimuli: the distinct x and y levels and each cell's mean value.
struct Grid {
  std::vector<double> xs, ys;
  std::map<std::pair<std::size_t, std::size_t>, double> cells;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // outer edges of the cells

  static std::vector<double> levels(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    std::vector<double> out;
    for (double x : v)
      if (out.empty() || std::abs(x - out.back()) > 1e-9 * std::max(1.0, std::abs(x)))
        out.push_back(x);
    return out;
  }
  static std::size_t find(const std::vector<double>& levels, double v) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < levels.size(); ++i)
      if (std::abs(levels[i] - v) < std::abs(levels[best] - v)) best = i;
    return best;
  }
  // Edges halfway between levels, the outer ones half a step beyond the extreme levels.
  static double edge(const std::vector<double>& l, std::size_t i, bool upper) {
    if (l.size() == 1) return l[0] + (upper ? 0.5 : -0.5);
    if (upper) return i + 1 < l.size() ? 0.5 * (l[i] + l[i + 1]) : l[i] + 0.5 * (l[i] - l[i - 1]);
    return i > 0 ? 0.5 * (l[i - 1] + l[i]) : l[i] - 0.5 * (l[i + 1] - l[i]);
  }
  double cellX0(std::size_t i) const { return edge(xs, i, false); }
  double cellX1(std::size_t i) const { return edge(xs, i, true); }
  double cellY0(std::size_t j) const { return edge(ys, j, false); }
  double cellY1(std::size_t j) const { return edge(ys, j, true); }

  static bool usable(const MapPanel& p, std::size_t k) {
    return std::isfinite(p.x[k]) && std::isfinite(p.y[k]) && std::isfinite(p.value[k]);
  }

  explicit Grid(const MapPanel& p) {
    APPARATUS_CHECK(p.x.size() == p.value.size() && p.y.size() == p.value.size());
    std::vector<double> px, py;
    for (std::size_t k = 0; k < p.value.size(); ++k)
      if (usable(p, k)) {
        px.push_back(p.x[k]);
        py.push_back(p.y[k]);
      }
    xs = levels(px);
    ys = levels(py);
    std::map<std::pair<std::size_t, std::size_t>, std::pair<double, int>> acc;
    for (std::size_t k = 0; k < p.value.size(); ++k) {
      if (!usable(p, k)) continue;
      auto& a = acc[{find(xs, p.x[k]), find(ys, p.y[k])}];
      a.first += p.value[k];
      a.second += 1;
    }
    for (const auto& [key, a] : acc) cells[key] = a.first / a.second;
    if (!xs.empty() && !ys.empty()) {
      x0 = cellX0(0), x1 = cellX1(xs.size() - 1);
      y0 = cellY0(0), y1 = cellY1(ys.size() - 1);
    }
  }
};

struct Range {
  double lo = 0, hi = 1;
  double t(double v) const { return hi > lo ? (v - lo) / (hi - lo) : 0.5; }
};

Range rangeOf(const std::vector<const MapPanel*>& panels) {
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const auto* p : panels)
    for (double v : Grid(*p).cells | std::views::values) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!(lo <= hi)) return {0, 1};
  return {lo, hi};
}

void drawCells(Canvas& c, const Grid& g, const Range& r) {
  for (const auto& [key, v] : g.cells)
    c.fillRect(g.cellX0(key.first), g.cellY0(key.second), g.cellX1(key.first), g.cellY1(key.second),
               plot::viridis(r.t(v)));
}

struct GridTransform {
  double x0, dx, y0, dy;
};

void gridToWorld(PLFLT x, PLFLT y, PLFLT* tx, PLFLT* ty, PLPointer data) {
  const auto* t = static_cast<const GridTransform*>(data);
  *tx = t->x0 + x * t->dx;
  *ty = t->y0 + y * t->dy;
}

// The fitted cubic surface over the cells' extent, and contours at the colour bar's ticks.
bool drawSurface(Canvas& c, const MapPanel& p, const Grid& g, const Range& r,
                 const std::vector<double>& ticks) {
  std::vector<double> x, y, z;
  for (std::size_t k = 0; k < p.value.size(); ++k)
    if (Grid::usable(p, k)) {
      x.push_back(p.x[k]);
      y.push_back(p.y[k]);
      z.push_back(p.value[k]);
    }
  std::optional<PolynomialSurface> surface;
  try {
    surface.emplace(x, y, z, 3);
  } catch (const core::Error&) {
    return false;
  }
  const int n = 64;
  double dx = (g.x1 - g.x0) / n, dy = (g.y1 - g.y0) / n;
  std::vector<std::vector<PLFLT>> f(n + 1, std::vector<PLFLT>(n + 1));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      f[std::size_t(i)][std::size_t(j)] = (*surface)(g.x0 + i * dx, g.y0 + j * dy);
  // The surface as 40 colour steps; runs of equal colour along x become one rectangle, which
  // keeps the SVG small. Each rectangle is a touch larger than its cells so anti-aliasing
  // leaves no seams.
  const int steps = 40;
  auto step = [&](int i, int j) {
    double v =
        0.25 * (f[std::size_t(i)][std::size_t(j)] + f[std::size_t(i) + 1][std::size_t(j)] +
                f[std::size_t(i)][std::size_t(j) + 1] + f[std::size_t(i) + 1][std::size_t(j) + 1]);
    return std::clamp(int(r.t(v) * steps), 0, steps - 1);
  };
  double ex = 0.03 * dx, ey = 0.03 * dy;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n;) {
      int k = step(i, j), end = i + 1;
      while (end < n && step(end, j) == k) ++end;
      c.fillRect(g.x0 + i * dx - ex, g.y0 + j * dy - ey, g.x0 + end * dx + ex,
                 g.y0 + (j + 1) * dy + ey, plot::viridis((k + 0.5) / steps));
      i = end;
    }
  std::vector<const PLFLT*> rows;
  for (const auto& row : f) rows.push_back(row.data());
  std::vector<PLFLT> levels;
  for (double t : ticks)
    if (t > r.lo && t < r.hi) levels.push_back(t);
  if (levels.empty()) return true;
  GridTransform tr{g.x0, dx, g.y0, dy};
  // Each contour in white over the dark half of the colour map, in black over the light half.
  c.lineWidth(1.3);
  for (PLFLT level : levels) {
    if (r.t(level) < 0.45) c.color(kWhite);
    else c.black();
    c.pl().cont(rows.data(), n + 1, n + 1, 1, n + 1, 1, n + 1, &level, 1, gridToWorld, &tr);
  }
  c.lineWidth(1.5);
  return true;
}

// A vertical colour bar in the current viewport, numbers on the right.
void drawColorBar(Canvas& c, const Range& r, const std::string& label,
                  const std::vector<double>& ticks) {
  c.window(0, 1, r.lo, r.hi);
  const int steps = 96;
  double h = (r.hi - r.lo) / steps;
  for (int i = 0; i < steps; ++i) {
    double v = r.lo + (i + 0.5) * h;
    c.fillRect(0, r.lo + i * h - 0.01 * h, 1, r.lo + (i + 1) * h + 0.01 * h, plot::viridis(r.t(v)));
  }
  c.black();
  c.pl().box("bc", 0, 0, "bc", 0, 0);
  const double step = ticks.size() >= 2 ? ticks[1] - ticks[0] : 0.0;
  std::size_t longest = 0;
  for (double t : ticks) {
    if (t < r.lo - 1e-12 || t > r.hi + 1e-12) continue;
    c.line(1.0, t, 1.35, t);
    const std::string text = tickLabel(t, step);
    longest = std::max(longest, text.size());
    c.sideText("rv", 0.9, (t - r.lo) / (r.hi - r.lo), 0.0, text);
  }
  // The label clears the longest tick label (a digit is about 0.7 character heights wide).
  if (!label.empty()) c.sideText("r", std::max(4.4, 2.0 + 0.72 * double(longest)), 0.5, 0.5, label);
}

}  // namespace

std::vector<fs::path> drawMapFigure(const MapFigure& fig, const fs::path& base,
                                    const FigureFormats& formats) {
  const double s = formats.scale;
  const int n = int(fig.panels.size());
  if (n == 0) return {};
  const int cols = fig.columns > 0 ? std::min(fig.columns, n) : n;
  const int panelRows = (n + cols - 1) / cols;
  const int rows = panelRows * (fig.surfaceRow ? 2 : 1);
  const double P = 300 * s, gap = (fig.sharedRange ? 26 : 150) * s, left = 110 * s, bottom = 85 * s;
  const double titleH = (fig.title.empty() ? 18 : 76) * s,
               rowTitle = (fig.panels[0].subtitle.empty() ? 40 : 76) * s;
  const double right = (fig.sharedRange ? 200 : 110) * s, rowGap = (fig.sharedRange ? 22 : 34) * s;
  Layout page{left + cols * P + (cols - 1) * gap + right,
              titleH + rows * (P + rowTitle) + (rows - 1) * rowGap + bottom};

  std::vector<const MapPanel*> all;
  for (const auto& p : fig.panels) all.push_back(&p);
  Range shared = rangeOf(all);

  auto draw = [&](Canvas& c) {
    if (!fig.title.empty()) {
      c.viewport(0, 1, 0, 1);
      c.window(0, 1, 0, 1);
      c.textScale(1.25);
      c.black();
      c.text(0.5, 1.0 - 30 * s / page.height, 0.5, fig.title);
      c.textScale(1.0);
    }
    for (int k = 0; k < n; ++k) {
      const MapPanel& p = fig.panels[std::size_t(k)];
      Grid g(p);
      Range r = fig.sharedRange ? shared : rangeOf({&p});
      // A panel's own colour bar sits in the gap to the next panel: few, short labels.
      std::vector<double> ticks = niceTicks(r.lo, r.hi, fig.sharedRange ? 5 : 4);
      int col = k % cols, prow = k / cols;
      for (int layer = 0; layer < (fig.surfaceRow ? 2 : 1); ++layer) {
        int row = prow * (fig.surfaceRow ? 2 : 1) + layer;
        double x = left + col * (P + gap), y = titleH + row * (P + rowTitle + rowGap) + rowTitle;
        page.viewport(c, x, y, P, P);
        c.window(g.x0, g.x1, g.y0, g.y1);
        if (g.xs.size() < 2 || g.ys.size() < 2) {
          c.black();
          c.text(0.5 * (g.x0 + g.x1), 0.5 * (g.y0 + g.y1), 0.5, "needs two numeric axes");
        } else if (layer == 0) {
          drawCells(c, g, r);
        } else if (!drawSurface(c, p, g, r, ticks)) {
          c.black();
          const double mid = 0.5 * (g.x0 + g.x1), h = g.y1 - g.y0;
          c.text(mid, g.y0 + 0.55 * h, 0.5, "too few levels");
          c.text(mid, g.y0 + 0.45 * h, 0.5, "for a cubic surface");
        }
        bool bottomRow = row == rows - 1 || (k + cols >= n && layer == (fig.surfaceRow ? 1 : 0));
        c.frame(bottomRow, col == 0);
        c.black();
        if (layer == 0) {
          c.textScale(1.1);
          c.sideText("t", p.subtitle.empty() ? 0.9 : 2.6, 0.5, 0.5, p.title);
          c.textScale(0.95);
          if (!p.subtitle.empty()) c.sideText("t", 0.7, 0.5, 0.5, p.subtitle);
          c.textScale(1.0);
        }
        if (bottomRow) c.sideText("b", 2.8, 0.5, 0.5, fig.xLabel);
        if (col == 0) c.sideText("l", 3.9, 0.5, 0.5, fig.yLabel);
        if (col == 0 && fig.surfaceRow) {
          page.viewport(c, 0, 0, page.width, page.height);
          c.window(0, page.width, page.height, 0);
          c.black();
          c.textScale(1.4);
          c.text(18 * s, y - 14 * s, 0.0, layer == 0 ? "a" : "b");
          c.textScale(1.0);
        }
        if (!fig.sharedRange) {
          page.viewport(c, x + P + 14 * s, y, 16 * s, P);
          drawColorBar(c, r, "", ticks);
        }
      }
    }
    if (fig.sharedRange) {
      double x = left + cols * P + (cols - 1) * gap + 28 * s;
      double top = titleH + rowTitle, h = rows * (P + rowTitle + rowGap) - rowGap - rowTitle;
      page.viewport(c, x, top, 20 * s, h);
      drawColorBar(c, shared, fig.valueLabel, niceTicks(shared.lo, shared.hi, 8));
    }
  };
  return render(base, formats, int(std::lround(page.width)), int(std::lround(page.height)), 24 * s,
                draw);
}

std::vector<fs::path> drawDirectionFigure(const DirectionFigure& fig, const fs::path& base,
                                          const FigureFormats& formats) {
  const double s = formats.scale;
  // Equal scales on both axes, with room left and right of the circle for the labels.
  const double pageW = 1000 * s, pageH = 750 * s;
  const double vpLeft = 120 * s, vpTop = 84 * s, vpH = 580 * s, vpW = pageW - vpLeft - 30 * s;
  const double hh = 1.3, w = hh * vpW / vpH;
  Layout page{pageW, pageH};
  auto draw = [&](Canvas& c) {
    page.viewport(c, vpLeft, vpTop, vpW, vpH);
    c.window(-w, w, -hh, hh);
    // Axes through the origin and the unit circle.
    c.color(kLightGrey);
    c.lineWidth(1.0);
    c.line(-w, 0, w, 0);
    c.line(0, -hh, 0, hh);
    std::vector<double> cx, cy;
    for (int i = 0; i <= 180; ++i) {
      cx.push_back(std::cos(i * M_PI / 90));
      cy.push_back(std::sin(i * M_PI / 90));
    }
    c.color(kGrey);
    c.pl().lsty(2);
    c.polyline(cx.data(), cy.data(), int(cx.size()));
    c.pl().lsty(1);
    c.frame(true, true, 0.5, 0.5);
    double h = c.textHeightWorld();
    struct Label {
      double x, y, just;
      std::string text;
    };
    std::vector<Label> labels;
    for (std::size_t k = 0; k < fig.labels.size(); ++k) {
      double x = fig.pc1[k], y = fig.pc2[k], len = std::hypot(x, y);
      if (!(len > 1e-9)) continue;
      double dx = x / len, dy = y / len;
      double head = 0.07;
      c.color(plot::palette(5));
      c.lineWidth(2.6);
      c.line(0, 0, x - 0.6 * head * dx, y - 0.6 * head * dy);
      PLFLT tx[3] = {x, x - head * dx - 0.45 * head * dy, x - head * dx + 0.45 * head * dy};
      PLFLT ty[3] = {y, y - head * dy + 0.45 * head * dx, y - head * dy - 0.45 * head * dx};
      c.pl().fill(3, tx, ty);
      double just = dx > 0.3 ? 0.0 : dx < -0.3 ? 1.0 : 0.5;
      labels.push_back(
          {x + 0.06 * dx,
           y + 0.06 * dy - 0.35 * h + (std::abs(dx) <= 0.3 ? (dy > 0 ? 0.6 : -0.9) * h : 0), just,
           fig.labels[k]});
    }
    // Push apart labels on the same side that would overlap (clustered scales).
    for (int iter = 0; iter < 60; ++iter)
      for (std::size_t a = 0; a < labels.size(); ++a)
        for (std::size_t b = a + 1; b < labels.size(); ++b) {
          auto& la = labels[a];
          auto& lb = labels[b];
          if (la.just != lb.just || std::abs(la.x - lb.x) > 0.6) continue;
          double dyl = lb.y - la.y, need = 1.25 * h;
          if (std::abs(dyl) >= need) continue;
          double push = 0.5 * (need - std::abs(dyl)) * (dyl >= 0 ? 1 : -1);
          la.y -= push;
          lb.y += push;
        }
    // Keep long labels inside the frame (width estimated from the character count).
    for (auto& l : labels) {
      double width = 0.62 * 1.05 * h * double(l.text.size());
      double left = l.x - l.just * width, right = left + width;
      if (right > w - 0.03) l.x -= right - (w - 0.03);
      if (left < -w + 0.03) l.x += (-w + 0.03) - left;
    }
    c.black();
    c.lineWidth(1.5);
    c.textScale(1.05);
    for (const auto& l : labels) c.text(l.x, l.y, l.just, l.text);
    c.textScale(1.0);
    c.sideText("b", 3.0, 0.5, 0.5, fmt::format("PC1 ({:.1f} % of variance)", 100 * fig.explained1));
    c.sideText("l", 4.0, 0.5, 0.5, fmt::format("PC2 ({:.1f} % of variance)", 100 * fig.explained2));
    c.textScale(1.1);
    c.sideText("t", 2.6, 0.5, 0.5, fig.title);
    c.textScale(0.95);
    c.sideText("t", 1.0, 0.5, 0.5,
               fmt::format("PC1 + PC2: {:.1f} % of the variance of the mean ratings",
                           100 * (fig.explained1 + fig.explained2)));
    c.textScale(1.0);
  };
  return render(base, formats, int(pageW), int(pageH), 20 * s, draw);
}

std::vector<fs::path> drawPsychometricFigure(const PsychometricFigure& fig, const fs::path& base,
                                             const FigureFormats& formats) {
  const double s = formats.scale;
  const int n = int(fig.panels.size());
  if (n == 0) return {};
  const int cols = fig.columns > 0 ? std::min(fig.columns, n) : std::min(n, 4);
  const int rows = (n + cols - 1) / cols;
  const double W = 420 * s, H = 300 * s, gap = 50 * s, left = 95 * s, bottom = 80 * s,
               rowTitle = 84 * s;
  const double titleH = (fig.title.empty() ? 24 : 64) * s, right = 30 * s, rowGap = 56 * s;
  Layout page{left + cols * W + (cols - 1) * gap + right,
              titleH + rows * (H + rowTitle) + (rows - 1) * rowGap + bottom};
  double xmin = HUGE_VAL, xmax = -HUGE_VAL;
  for (const auto& p : fig.panels)
    for (const auto& pt : p.points) {
      xmin = std::min(xmin, pt.level);
      xmax = std::max(xmax, pt.level);
    }
  // Levels that are distances (all >= 0) start the axis at 0, where performance is at chance;
  // thresholds near the data are brought into view.
  bool distances = xmin >= 0;
  double span = xmax - xmin;
  for (const auto& p : fig.panels)
    if (p.fit.ok && std::isfinite(p.fit.threshold) && p.fit.threshold > xmin - span &&
        p.fit.threshold < xmax + span) {
      xmin = std::min(xmin, p.fit.threshold);
      xmax = std::max(xmax, p.fit.threshold);
    }
  if (distances) xmin = 0;
  if (!(xmax > xmin)) {
    xmin -= 0.5;
    xmax += 0.5;
  }
  double pad = 0.06 * (xmax - xmin);
  if (!distances) xmin -= pad;
  xmax += pad;
  auto draw = [&](Canvas& c) {
    if (!fig.title.empty()) {
      c.viewport(0, 1, 0, 1);
      c.window(0, 1, 0, 1);
      c.black();
      c.textScale(1.2);
      c.text(0.5, 1.0 - 24 * s / page.height, 0.5, fig.title);
      c.textScale(1.0);
    }
    for (int k = 0; k < n; ++k) {
      const auto& p = fig.panels[std::size_t(k)];
      int col = k % cols, row = k / cols;
      double x = left + col * (W + gap), y = titleH + row * (H + rowTitle + rowGap) + rowTitle;
      page.viewport(c, x, y, W, H);
      const double ylo = 0.35, yhi = 1.03;
      c.window(xmin, xmax, ylo, yhi);
      c.color(kGrey);
      c.lineWidth(1.0);
      c.pl().lsty(2);
      c.line(xmin, 0.5, xmax, 0.5);
      c.pl().lsty(1);
      if (p.fit.ok) {
        std::vector<double> fx, fy;
        for (int i = 0; i <= 200; ++i) {
          double v = xmin + (xmax - xmin) * i / 200.0;
          if (p.fit.family == PsychometricFamily::Weibull && v <= 0) continue;
          fx.push_back(v);
          fy.push_back(p.fit(v));
        }
        c.color(plot::palette(5));
        c.lineWidth(2.4);
        c.polyline(fx.data(), fy.data(), int(fx.size()));
        double t = p.fit.threshold, pt = p.fit(t);
        if (std::isfinite(t) && t > xmin && t < xmax) {
          c.color(plot::palette(6));
          c.lineWidth(1.4);
          c.pl().lsty(3);
          c.line(t, ylo, t, pt);
          c.pl().lsty(1);
          if (std::isfinite(p.fit.thresholdCi.low)) {
            double lo = std::max(xmin, p.fit.thresholdCi.low),
                   hi = std::min(xmax, p.fit.thresholdCi.high);
            c.lineWidth(2.0);
            c.line(lo, pt, hi, pt);
            c.line(lo, pt - 0.015, lo, pt + 0.015);
            c.line(hi, pt - 0.015, hi, pt + 0.015);
          }
        }
      }
      // Data: proportion correct with Wilson intervals.
      c.black();
      c.lineWidth(1.4);
      for (const auto& pt : p.points) {
        if (pt.trials <= 0) continue;
        Interval ci = wilsonInterval(pt.correct, pt.trials, p.level);
        PLFLT px = pt.level, py = double(pt.correct) / pt.trials;
        PLFLT lo = ci.low, hi = ci.high;
        c.pl().erry(1, &px, &lo, &hi);
        c.symbolScale(2.2);
        c.pl().poin(1, &px, &py, 17);
      }
      c.frame(row == rows - 1 || k + cols >= n, col == 0);
      c.black();
      // Title, then the fit's summary in two short lines above the panel, clear of the data.
      c.textScale(1.1);
      c.sideText("t", 3.9, 0.5, 0.5, p.title);
      c.textScale(0.85);
      if (p.fit.ok) {
        std::string a = fmt::format("threshold {:.3g}", p.fit.threshold);
        if (std::isfinite(p.fit.thresholdCi.low))
          a += fmt::format(" [{:.3g}, {:.3g}]", p.fit.thresholdCi.low, p.fit.thresholdCi.high);
        std::string b = fmt::format("slope {:.3g}", p.fit.slope);
        if (std::isfinite(p.fit.slopeCi.low))
          b += fmt::format(" [{:.3g}, {:.3g}]", p.fit.slopeCi.low, p.fit.slopeCi.high);
        b += fmt::format(", lapse {:.3f}", p.fit.lapse);
        c.sideText("t", 2.2, 0.5, 0.5, a);
        c.sideText("t", 0.8, 0.5, 0.5, b);
      } else if (!p.fit.problem.empty()) {
        c.sideText("t", 1.4, 0.5, 0.5, "no fit: " + p.fit.problem);
      }
      c.textScale(1.0);
      if (row == rows - 1 || k + cols >= n) c.sideText("b", 2.8, 0.5, 0.5, fig.xLabel);
      if (col == 0) c.sideText("l", 3.6, 0.5, 0.5, "proportion correct");
    }
  };
  return render(base, formats, int(std::lround(page.width)), int(std::lround(page.height)), 19 * s,
                draw);
}

}  // namespace apparatus::analysis
