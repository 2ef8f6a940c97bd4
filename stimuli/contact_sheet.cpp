#include "stimuli/contact_sheet.hpp"

#include "core/error.hpp"
#include "core/paths.hpp"
#include "stimuli/text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace apparatus::stimuli {

std::string formatParameter(double value) { return fmt::format("{:.4g}", value); }

namespace {

// Copies `src` (any size) into the cell at (x0, y0) of side `cell`, scaled to fit and centred.
void placeThumbnail(core::Image& sheet, const core::Image& src, int x0, int y0, int cell) {
  double scale = double(cell) / std::max(src.width(), src.height());
  int w = std::max(1, int(std::lround(src.width() * scale)));
  int h = std::max(1, int(std::lround(src.height() * scale)));
  core::Image thumb = src.resized(w, h);
  int ox = x0 + (cell - w) / 2, oy = y0 + (cell - h) / 2;
  const bool gray = !thumb.hasChannel("R") && thumb.hasChannel("Y");
  for (const char* name : {"R", "G", "B"}) {
    auto dst = sheet.plane(name);
    auto s = thumb.plane(gray ? "Y" : name);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) dst(ox + x, oy + y) = std::clamp(s(x, y), 0.0f, 1.0f);
  }
}

}  // namespace

core::Image makeContactSheet(const std::vector<ContactSheetItem>& items,
                             const ContactSheetOptions& o) {
  APPARATUS_CHECK(!items.empty());
  TextRenderer text(core::defaultFontFile());
  const int cell = o.cellSize, gap = std::max(4, cell / 20);
  const double labelPx = std::clamp(cell / 9.0, 11.0, 22.0);
  const int labelH = int(labelPx * 1.5);

  // Columns from the first axis; rows from the combination of the others.
  std::vector<double> columns;
  std::vector<std::vector<double>> rows;
  std::vector<std::pair<int, int>> where(items.size());
  const bool grid = !o.axes.empty();
  if (grid) {
    std::set<double> cs;
    std::set<std::vector<double>> rs;
    for (const auto& it : items) {
      cs.insert(it.coordinates.at(o.axes[0]));
      std::vector<double> key;
      for (std::size_t a = 1; a < o.axes.size(); ++a) key.push_back(it.coordinates.at(o.axes[a]));
      rs.insert(key);
    }
    columns.assign(cs.begin(), cs.end());
    rows.assign(rs.begin(), rs.end());
    for (std::size_t i = 0; i < items.size(); ++i) {
      double c = items[i].coordinates.at(o.axes[0]);
      std::vector<double> key;
      for (std::size_t a = 1; a < o.axes.size(); ++a)
        key.push_back(items[i].coordinates.at(o.axes[a]));
      where[i] = {int(std::find(rows.begin(), rows.end(), key) - rows.begin()),
                  int(std::lower_bound(columns.begin(), columns.end(), c) - columns.begin())};
    }
  } else {
    int n = int(items.size());
    int nc = int(std::ceil(std::sqrt(double(n))));
    columns.resize(nc);
    rows.resize((n + nc - 1) / nc);
    for (int i = 0; i < n; ++i) where[i] = {i / nc, i % nc};
  }

  // Row labels: "alpha_w = 0.2" style, one line per further axis.
  std::vector<std::string> rowLabels(rows.size());
  int rowLabelW = 0;
  if (grid && o.axes.size() > 1) {
    for (std::size_t r = 0; r < rows.size(); ++r) {
      std::string label;
      for (std::size_t a = 1; a < o.axes.size(); ++a)
        label += (a > 1 ? ", " : "") + o.axes[a] + " = " + formatParameter(rows[r][a - 1]);
      rowLabels[r] = label;
      rowLabelW = std::max(rowLabelW, text.measure(label, labelPx));
    }
    rowLabelW += 2 * gap;
  }
  const int titleH = o.title.empty() ? 0 : int(labelPx * 2);
  const int headerH = grid ? labelH * 2 : 0;
  const int cellH = cell + (grid ? 0 : labelH);
  const int width = rowLabelW + int(columns.size()) * (cell + gap) + gap;
  const int height = titleH + headerH + int(rows.size()) * (cellH + gap) + gap;

  core::Image sheet(width, height, {"R", "G", "B"}, o.background);
  if (!o.title.empty()) text.draw(sheet, o.title, gap, gap / 2, labelPx * 1.2, o.textValue);
  const int gridTop = titleH + headerH;
  if (grid) {
    std::string axis = o.axes[0] + " \u2192";
    text.draw(sheet, axis, rowLabelW + gap, titleH, labelPx, o.textValue);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      std::string v = formatParameter(columns[c]);
      int x = rowLabelW + gap + int(c) * (cell + gap) + (cell - text.measure(v, labelPx)) / 2;
      text.draw(sheet, v, x, titleH + labelH, labelPx, o.textValue);
    }
    for (std::size_t r = 0; r < rows.size(); ++r)
      text.draw(sheet, rowLabels[r], gap, gridTop + int(r) * (cellH + gap) + cell / 2 - labelH / 2,
                labelPx, o.textValue);
  }
  for (std::size_t i = 0; i < items.size(); ++i) {
    auto [r, c] = where[i];
    int x0 = rowLabelW + gap + c * (cell + gap), y0 = gridTop + r * (cellH + gap);
    placeThumbnail(sheet, items[i].image, x0, y0, cell);
    if (!grid) {
      std::string id = items[i].id;
      while (id.size() > 4 && text.measure(id, labelPx * 0.8) > cell) id.pop_back();
      text.draw(sheet, id, x0, y0 + cell + 2, labelPx * 0.8, o.textValue);
    }
  }
  return sheet;
}

}  // namespace apparatus::stimuli
