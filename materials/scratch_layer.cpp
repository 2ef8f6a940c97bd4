#include "materials/scratch_layer.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace apparatus::materials {
namespace {

double uniformFrom(std::uint64_t h) {
  return double(h >> 11) * 0x1p-53;
}

std::uint64_t cellHash(std::uint64_t seed, std::int64_t row, std::int64_t cell) {
  std::uint64_t h = core::mix64(seed ^ 0x5ca7c4ed1a7e5eedULL);
  h = core::mix64(h ^ (std::uint64_t(row) * 0x9e3779b97f4a7c15ULL));
  return core::mix64(h ^ (std::uint64_t(cell) * 0xc2b2ae3d27d4eb4fULL));
}

// Length of [a0, a1] ∩ [b0, b1].
double overlap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

}  // namespace

ScratchLayer::ScratchLayer(const ScratchLayerGeometry& g) : m_geometry(g) {
  auto bad = [](const std::string& what) {
    throw core::Error("material.bad-parameter", "scratch layer: " + what);
  };
  if (!(g.densityPerCm > 0) || !std::isfinite(g.densityPerCm)) bad("density must be > 0");
  if (!(g.lengthCm > 0) || !std::isfinite(g.lengthCm)) bad("length must be > 0");
  if (!(g.widthCm > 0) || !std::isfinite(g.widthCm)) bad("width must be > 0");
  if (!std::isfinite(g.orientationRad)) bad("orientation must be finite");
  m_cos = std::cos(g.orientationRad);
  m_sin = std::sin(g.orientationRad);
  const double fraction = g.densityPerCm * g.widthCm;
  m_full = fraction >= 1;
  m_mean = std::min(1.0, fraction);
  const double c = std::min(1.0, std::max(0.5, fraction));
  m_rowHeight = c / g.densityPerCm;
  m_cellLength = g.lengthCm / c;
  m_lengthJitter = std::min(0.5, 1 / c - 1);
}

double ScratchLayer::rowPhase(std::int64_t row) const {
  return uniformFrom(cellHash(m_geometry.seed, row, std::int64_t(0x7fffffffffffLL))) * m_cellLength;
}

ScratchLayer::Rect ScratchLayer::scratchIn(std::int64_t row, std::int64_t cell) const {
  std::uint64_t h = cellHash(m_geometry.seed, row, cell);
  const double u1 = uniformFrom(h), u2 = uniformFrom(core::mix64(h + 1)),
               u3 = uniformFrom(core::mix64(h + 2));
  const double length =
      std::min(m_cellLength, m_geometry.lengthCm * (1 + m_lengthJitter * (2 * u1 - 1)));
  Rect r;
  r.s0 = rowPhase(row) + double(cell) * m_cellLength + u2 * (m_cellLength - length);
  r.s1 = r.s0 + length;
  r.t0 = double(row) * m_rowHeight + u3 * std::max(0.0, m_rowHeight - m_geometry.widthCm);
  r.t1 = r.t0 + m_geometry.widthCm;
  return r;
}

bool ScratchLayer::indicator(double u, double v) const {
  if (m_full) return true;
  const double s = u * m_cos + v * m_sin, t = -u * m_sin + v * m_cos;
  const auto row = std::int64_t(std::floor(t / m_rowHeight));
  const auto cell = std::int64_t(std::floor((s - rowPhase(row)) / m_cellLength));
  const Rect r = scratchIn(row, cell);
  return s >= r.s0 && s < r.s1 && t >= r.t0 && t < r.t1;
}

double ScratchLayer::coverage(const Footprint& f) const {
  if (m_full) return 1;
  const double s = f.u * m_cos + f.v * m_sin, t = -f.u * m_sin + f.v * m_cos;
  const double as = f.dudx * m_cos + f.dvdx * m_sin, at = -f.dudx * m_sin + f.dvdx * m_cos;
  const double bs = f.dudy * m_cos + f.dvdy * m_sin, bt = -f.dudy * m_sin + f.dvdy * m_cos;
  const double ws = std::sqrt(as * as + bs * bs), wt = std::sqrt(at * at + bt * bt);
  if (!std::isfinite(ws) || !std::isfinite(wt)) return m_mean;
  // Widths far below a scratch's size are points: the fraction along that axis is 0 or 1.
  const bool pointS = ws < 1e-9 * m_cellLength, pointT = wt < 1e-9 * m_geometry.widthCm;
  const double s0 = s - 0.5 * ws, s1 = s + 0.5 * ws, t0 = t - 0.5 * wt, t1 = t + 0.5 * wt;
  const double rowsF = std::floor(t1 / m_rowHeight) - std::floor(t0 / m_rowHeight) + 1;
  const double cellsF = ws / m_cellLength + 2;
  if (!(rowsF * cellsF <= kMaxCells)) return m_mean;
  const auto rowLo = std::int64_t(std::floor(t0 / m_rowHeight));
  const auto rowHi = std::int64_t(std::floor(t1 / m_rowHeight));
  double covered = 0;
  for (std::int64_t row = rowLo; row <= rowHi; ++row) {
    const double phase = rowPhase(row);
    const auto cellLo = std::int64_t(std::floor((s0 - phase) / m_cellLength));
    const auto cellHi = std::int64_t(std::floor((s1 - phase) / m_cellLength));
    for (std::int64_t cell = cellLo; cell <= cellHi; ++cell) {
      const Rect r = scratchIn(row, cell);
      const double fs =
          pointS ? (s >= r.s0 && s < r.s1 ? 1.0 : 0.0) : overlap(r.s0, r.s1, s0, s1) / ws;
      if (fs == 0) continue;
      const double ft =
          pointT ? (t >= r.t0 && t < r.t1 ? 1.0 : 0.0) : overlap(r.t0, r.t1, t0, t1) / wt;
      covered += fs * ft;
    }
  }
  return std::clamp(covered, 0.0, 1.0);
}

}  // namespace apparatus::materials
