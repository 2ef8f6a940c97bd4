// Where the scratches of one layer lie on the surface, and how much of a footprint they cover
// (seed section 3.2.2: the indicator 1_s and the relative area alpha_s, Fig. 3.25c, 3.26 right).
//
// The seed localises the parallel scratches of a layer by a 2D cellular noise that is
// stretched along the scratch direction, rotated and binarised. We use the cellular idea in a
// form whose footprint integral is exact: in the layer's frame (s along the scratches, t across,
// rotated by `orientation` from the surface's +u axis toward +v) the plane is cut into rows of
// height H, and each row into cells of length C, shifted along s by a random phase per row.
// Every cell holds one scratch, a rectangle of the scratch width w and a random length, at a
// random place inside its cell (a feature point per cell, as in cellular noise; binarised to
// the rectangle). Scratches of one layer therefore never overlap, and the area they cover
// inside an axis-aligned box of the layer frame is a sum of products of 1D overlaps.
//
// Sizes, from the parameters (density n per cm across the layer, mean length L, width w):
//   coverage along s   c = max(1/2, n w)  (the fraction of a row that scratches occupy)
//   row height          H = c / n          (so a line across the layer crosses n scratches per cm)
//   cell length         C = L / c
//   scratch length      L (1 + j (2 u - 1)),  j = min(1/2, 1/c - 1)  (at most C)
//   scratch position    uniform in its cell along s, and across in [0, H - w]
// The mean area fraction is n w (at most 1; n w >= 1 covers the surface completely).
//
// Footprint: the pixel's parallelogram (edge vectors a = (du/dx, dv/dx), b = (du/dy, dv/dy))
// is replaced by the box of the layer frame with the same second moments along s and t,
// full widths sqrt(a_s² + b_s²) and sqrt(a_t² + b_t²), centred on the point. alpha_s is the
// scratched area inside the box over the box area: in [0, 1]. A box that would visit more than
// kMaxCells cells (a footprint many scratches wide) takes the mean area fraction instead, which
// is what the sum tends to over such a footprint.
#pragma once

#include <cstdint>

namespace apparatus::materials {

struct ScratchLayerGeometry {
  double orientationRad = 0;  // scratch direction, from +u toward +v
  double densityPerCm = 20;   // scratches crossed per cm across the layer, > 0
  double lengthCm = 1;        // mean scratch length, > 0
  double widthCm = 0.002;     // scratch width, > 0
  std::uint64_t seed = 1;
};

// A footprint in surface coordinates (cm): centre and edge vectors.
struct Footprint {
  double u = 0, v = 0;
  double dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;
};

class ScratchLayer {
 public:
  static constexpr int kMaxCells = 512;

  // Throws core::Error("material.bad-parameter") for values out of range.
  explicit ScratchLayer(const ScratchLayerGeometry& geometry);

  // alpha_s, the relative scratched area under the footprint, in [0, 1].
  double coverage(const Footprint& footprint) const;
  // 1_s: whether the point (u, v) (cm) lies inside a scratch.
  bool indicator(double u, double v) const;
  // The mean area fraction over the plane, min(1, n w).
  double meanCoverage() const { return m_mean; }

  const ScratchLayerGeometry& geometry() const { return m_geometry; }
  double cosOrientation() const { return m_cos; }
  double sinOrientation() const { return m_sin; }
  double rowHeight() const { return m_rowHeight; }
  double cellLength() const { return m_cellLength; }

 private:
  struct Rect {
    double s0, s1, t0, t1;
  };
  double rowPhase(std::int64_t row) const;
  Rect scratchIn(std::int64_t row, std::int64_t cell) const;

  ScratchLayerGeometry m_geometry;
  double m_cos = 1, m_sin = 0;
  double m_rowHeight = 0, m_cellLength = 0, m_lengthJitter = 0, m_mean = 0;
  bool m_full = false;  // n w >= 1: the surface is completely scratched
};

}  // namespace apparatus::materials
