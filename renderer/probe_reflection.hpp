// The light probe's unoccluded reflection by each Ward lobe of a material, tabulated over
// surface normals for one view direction: the control variate of the first bounce of an
// orthographic view (docs/renderer.md, "The first bounce's control variate").
//
// For the view direction wo and a lobe l of a materials::WardLobes model (unit reflectance),
//   T_l(n) = ∫ F(ĥ·ω) ρ_l(wo, ω; n) (n·ω)⁺ L(ω) dω
// is what the lobe reflects toward wo from a surface with normal n that nothing shadows. The
// table holds T_l at the nodes n_j of a grid over the hemisphere of normals facing wo. The
// renderer never interpolates T itself: at a normal n it uses the integrand
//   c_l(n; ω) = Σ_j w_j(n) F(ĥ·ω) ρ_l(wo, ω; n_j) (n_j·ω)⁺ L(ω)
// (w_j: bilinear weights of the four nodes around n), whose integral is exactly
// Σ_j w_j(n) T_l(n_j) whatever the weights, adds that integral and subtracts its MIS estimate
// from the same light and BSDF samples that estimate the real first bounce (where nothing can
// shadow the point, with light samples in only a share of the first pass: render.cpp,
// tracePath). Where nothing shadows the point the two estimates nearly cancel; where something
// does, the difference is the light it takes away. The estimate stays unbiased for any node
// spacing; the only error is the quadrature of T at the nodes (see the .cpp and the tests).
//
// The lobes are cut where e^(−tan²θh/α²) < e^−12 in both the table and c_l, so the cut adds
// no difference between the two. Directions and normals are in the probe's (map) frame.
#pragma once

#include "materials/ward_lobes.hpp"
#include "renderer/environment.hpp"

#include <array>
#include <memory>
#include <cstdint>
#include <vector>

namespace apparatus::renderer {

class ProbeReflection {
 public:
  static constexpr int kMaxLobes = 4;

  // wo: unit view direction (toward the viewer) in the map frame. lobes.alpha.size() must be in
  // 1..kMaxLobes. Takes the lobes' tables from the process's cache, else from the disk cache
  // (renderer/probe_table_cache.hpp: a table is used once kCheckedNodes of its nodes computed
  // again agree to the bit), else builds them with all threads of the calling arena (3 to 5
  // CPU seconds a lobe over the study's, at the shipped probes' 512 x 256) and
  // stores them there.
  // cellsOnly prepares the probe's cells for integrateAt and builds no table (tests);
  // otherwise the cells are freed once the tables are built (they take about buildBytes at
  // their peak).
  ProbeReflection(const EnvironmentLight& env, const Vec3& wo, const materials::WardLobes& lobes,
                  bool cellsOnly = false);
  // The memory the build holds at its peak, for a probe of width x height texels: the cells
  // of every level and the per-cell values of the finest.
  static std::uint64_t buildBytes(std::uint64_t width, std::uint64_t height);

  int lobeCount() const { return m_lobeCount; }
  int resolution() const { return m_resolution; }
  const Vec3& viewDirection() const { return m_wo; }
  const materials::WardLobes& lobes() const { return m_lobes; }

  // The four nodes around normal n (unit, map frame) and their bilinear weights, or false
  // where n or a node is within kMinCosView of facing away from the viewer (the original Ward
  // lobe grows as 1/√(n·wo) there). Near grazing views a node's lobe reaches a little below
  // the surface's own horizon; the renderer's BSDF sample covers that sliver with its draws
  // below the surface (Bsdf::drawnDirection), without which the light samples alone covered
  // it, with rare, very large values (at 0.03 a silhouette pixel ended negative at a noise of
  // 102 code values; the limit was 0.1 until the sliver was covered).
  static constexpr double kMinCosView = 0.01;
  struct Corners {
    int node[4];
    double weight[4];
  };
  bool cornersFacing(const Vec3& n, Corners& out) const;

  // Node j's normal n_j (unit, map frame).
  const Vec3& nodeNormal(int node) const { return m_normals[std::size_t(node)]; }
  // T_l(n_j) for unit reflectance, for the lobe of roughness tableAlpha(l).
  const Rgb& table(int lobe, int node) const {
    return (*m_tables[std::size_t(lobe)])[std::size_t(node)];
  }
  // The roughness lobe l's table and integrand use: the lobe's own for a lobe of the beauty
  // image; for a lobe only layers use (hazy gloss's central lobe, whose roughness differs with
  // every material), the nearest of 2^(j/16). Any lobe gives an unbiased control variate; a
  // near one keeps most of its effect, and the set's 25 materials then share a few tables.
  double tableAlpha(int lobe) const { return m_alpha[lobe]; }
  static double tableAlpha(const materials::WardLobes& lobes, int lobe);
  // Tables are kept for the process and shared by equal probes, views, Fresnel terms, grids
  // and lobes; those no renderer holds are dropped beyond kCacheBytes.
  static constexpr std::uint64_t kCacheBytes = 64ull << 20;
  static void clearCache();
  static std::size_t cachedTables();
  // Σ_j w_j T_l(n_j) of every lobe: the integral of c_l(n; ·).
  void expectation(const Corners& c, Rgb* out) const;
  // c_l(n; ω)/L(ω) of every lobe (ω unit, map frame); false where every lobe is zero (out is
  // then left as it was). It is Σ_j w_j lobeValues(n_j, …) times fresnel(ĥ·ω), bit for bit,
  // with the four nodes evaluated side by side in SIMD registers where the machine has them.
  // The renderer calls it twice per camera sample that hits the object. Lanes picks the
  // registers: Auto takes all four nodes in one AVX2 register where the processor has AVX2,
  // else two SSE2 pairs; every choice gives the same bits (tested), so a set rendered on any
  // x86-64 processor is the same. Asking for Avx2 without it gives the SSE2 pairs.
  enum class Lanes { Auto, Sse2, Avx2 };
  bool integrand(const Corners& c, const Vec3& omega, Rgb* out, Lanes lanes = Lanes::Auto) const;
  // Whether this processor runs the AVX2 version.
  static bool hasAvx2();

  // ρ_l(wo, ω; n)(n·ω)⁺ of every lobe for unit reflectance, as the table integrates it (cut as
  // above); h is the half vector of wo and ω. False where all are zero (out unset).
  bool lobeValues(const Vec3& n, const Vec3& omega, const Vec3& h, double cosThetaD,
                  double* out) const;
  // F(cosθd), linearly interpolated in a table of 4097 values (within 1e-8 of the exact term
  // for silver; the table and the integrand both use it).
  Rgb fresnel(double cosThetaD) const;

  // The table's quadrature at one normal, over the cells of `level` (0 finest; -1: each lobe's
  // own level, as the table). For tests (cellsOnly); not thread-safe.
  void integrateAt(const Vec3& n, int level, Rgb* out) const;

 private:
  struct Cell {
    Vec3 dir;  // luminance-weighted centroid
    Rgb energy;  // ∫ L dω over the cell
  };
  struct Level {
    int width = 0, height = 0;
    std::vector<Cell> cells;
  };
  struct Prepared {
    Vec3 dir, h;
    double cosThetaD2 = 0;
    Rgb fresnelEnergy;
    bool lit = false;
  };
  void buildLevels(const EnvironmentLight& env);
  // The level of cells a lobe of roughness alpha is integrated over, for a level 0 of
  // baseHeight rows.
  static int levelFor(double alpha, int baseHeight);
  Corners corners(const Vec3& n) const;  // cornersFacing without the test
  // The nodes at which a table loaded from the disk cache is computed again and compared.
  static constexpr int kCheckedNodes = 16;
  std::vector<int> checkedNodes() const;
  void prepareLevel(int level) const;  // not thread-safe: the constructor and integrateAt
  void integrate(const Vec3& n, const int* lobeLevels, const bool* want, Rgb* out) const;

  materials::WardLobes m_lobes;
  Vec3 m_wo, m_s, m_t;  // the grid's frame: wo is its pole
  int m_lobeCount = 0;
  int m_resolution = 0;
  double m_alpha[kMaxLobes] = {};
  double m_inv2[kMaxLobes] = {};
  double m_inv2Min = 0;  // the widest lobe's
  std::vector<Vec3> m_normals;
  std::vector<double> m_nodeCosView, m_nodeViewFactor;  // n_j·wo and 1/(4π√(n_j·wo))
  std::vector<std::shared_ptr<const std::vector<Rgb>>> m_tables;  // per lobe, per node
  std::vector<Rgb> m_fresnel;
  std::vector<Level> m_levels;  // the probe's cells, level 0 finest
  mutable std::vector<std::vector<Prepared>> m_prepared;  // per level, empty until used
};

}  // namespace apparatus::renderer
