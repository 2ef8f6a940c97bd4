#include "renderer/probe_reflection.hpp"

#include "core/color.hpp"
#include "core/error.hpp"
#include "renderer/probe_table_cache.hpp"

#include <fmt/format.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// The AVX2 integrand: GCC and Clang on x86-64 compile it for AVX2 (without FMA, so that it
// rounds as SSE2 does) beside the baseline code, and it runs only where the processor has AVX2
// (renderer/cpu_features.hpp).
#include "renderer/avx2_lanes.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace apparatus::renderer {
namespace {

// The lobes are cut where tan²θh/α² exceeds this (e^−12 ≈ 6e-6 of the peak). The cut lobe is
// what the table integrates and what the integrand subtracts, so the cut costs no accuracy:
// the real estimate carries the tails on its own, as it carries all light without the table.
constexpr double kCut = 12;
// A lobe of roughness α is integrated over cells no wider than this fraction of its spread in
// ω, √2 α: the study's narrow and central lobes over half-texel cells, its wide lobes over
// coarser ones that agree with half-texel cells within 7e-4 (measured in
// tests/renderer/probe_reflection_test.cpp; with 0.25 the narrow lobe's texel cells differed
// from half-texel ones by up to 0.45 %).
constexpr double kCellFraction = 0.15;
// Node spacing, as a fraction of the narrowest lobe's spread in n, α/√2.
constexpr double kNodeFraction = 0.25;
constexpr int kFresnelSteps = 4096;

// e^(−x) for 0 <= x <= kCut, to about 2e-6 relative: 2^(−x log2 e) split into an integer
// power of two (written into the exponent bits) and a polynomial for the rest. Cheaper than
// std::exp (the renderer calls it up to 24 times per camera sample); the table and the
// integrand both use it, so its error adds no difference between the two.
double expCut(double x) {
  const double y = x * 1.4426950408889634;  // log2 e
  const double k = std::floor(y);
  const double f = (y - k) * -0.6931471805599453;  // in (−ln 2, 0]
  // e^f by its Taylor series to f^7 (|f| < 0.7: remainder below 2e-6 relative).
  double p = 1.0 / 5040;
  p = p * f + 1.0 / 720;
  p = p * f + 1.0 / 120;
  p = p * f + 1.0 / 24;
  p = p * f + 1.0 / 6;
  p = p * f + 0.5;
  p = p * f + 1;
  p = p * f + 1;
  const auto bits = std::uint64_t(1023 - std::int64_t(k)) << 52;  // 2^−k, k <= 37
  return p * std::bit_cast<double>(bits);
}

#if defined(__SSE2__)
// expCut in both lanes, bit for bit (0 <= x <= kCut), in SSE2's double operations, which round
// as the scalar ones do. The scalar floor becomes the magic-number rounding of x log2 e (exact
// below 2^51), stepped down where it rounded up; 2^−k comes from the low bits of k + 2^52,
// which hold k.
inline __m128d expCut2(__m128d x) {
  const __m128d big = _mm_set1_pd(0x1p52);
  const __m128d y = _mm_mul_pd(x, _mm_set1_pd(1.4426950408889634));
  __m128d k = _mm_sub_pd(_mm_add_pd(y, big), big);
  k = _mm_sub_pd(k, _mm_and_pd(_mm_cmpgt_pd(k, y), _mm_set1_pd(1.0)));
  const __m128d f = _mm_mul_pd(_mm_sub_pd(y, k), _mm_set1_pd(-0.6931471805599453));
  __m128d p = _mm_set1_pd(1.0 / 5040);
  for (double c : {1.0 / 720, 1.0 / 120, 1.0 / 24, 1.0 / 6, 0.5, 1.0, 1.0})
    p = _mm_add_pd(_mm_mul_pd(p, f), _mm_set1_pd(c));
  const __m128i bits = _mm_sub_epi64(_mm_set1_epi64x(std::int64_t(1023) << 52),
                                     _mm_slli_epi64(_mm_castpd_si128(_mm_add_pd(k, big)), 52));
  return _mm_mul_pd(p, _mm_castsi128_pd(bits));
}

// a where mask, else b.
inline __m128d select(__m128d mask, __m128d a, __m128d b) {
  return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b));
}
#endif

#if defined(APPARATUS_AVX2_LANES)
// expCut2 in four lanes: the same operations in 256-bit registers, so the same bits.
APPARATUS_AVX2 inline __m256d expCut4(__m256d x) {
  const __m256d big = _mm256_set1_pd(0x1p52);
  const __m256d y = _mm256_mul_pd(x, _mm256_set1_pd(1.4426950408889634));
  __m256d k = _mm256_sub_pd(_mm256_add_pd(y, big), big);
  k = _mm256_sub_pd(k, _mm256_and_pd(_mm256_cmp_pd(k, y, _CMP_GT_OQ), _mm256_set1_pd(1.0)));
  const __m256d f = _mm256_mul_pd(_mm256_sub_pd(y, k), _mm256_set1_pd(-0.6931471805599453));
  __m256d p = _mm256_set1_pd(1.0 / 5040);
  for (double c : {1.0 / 720, 1.0 / 120, 1.0 / 24, 1.0 / 6, 0.5, 1.0, 1.0})
    p = _mm256_add_pd(_mm256_mul_pd(p, f), _mm256_set1_pd(c));
  const __m256i bits =
      _mm256_sub_epi64(_mm256_set1_epi64x(std::int64_t(1023) << 52),
                       _mm256_slli_epi64(_mm256_castpd_si256(_mm256_add_pd(k, big)), 52));
  return _mm256_mul_pd(p, _mm256_castsi256_pd(bits));
}

// The four nodes' n·v, in the order of the SSE2 pairs' dot2.
APPARATUS_AVX2 inline __m256d dot4(__m256d nx, __m256d ny, __m256d nz, const Vec3& v) {
  return _mm256_add_pd(
      _mm256_add_pd(_mm256_mul_pd(nx, _mm256_set1_pd(v.x)), _mm256_mul_pd(ny, _mm256_set1_pd(v.y))),
      _mm256_mul_pd(nz, _mm256_set1_pd(v.z)));
}

// What integrandAvx2 reads of the table: the four nodes' normals, cosines and view factors,
// their weights, and the lobes.
struct IntegrandInputs {
  const Vec3* normals[4];
  double cosView[4], viewFactor[4], weight[4];
  const double* inv2;
  double inv2Min, cd;
  int lobeCount;
  bool original;
};

// What the integrand's SSE2 pairs compute, for the four nodes at once: per node the same
// operations in the same order, with the same comparison predicates, so each node's term is
// the same bits, and the sums add them in the same order. Returns whether any node is in reach
// of a lobe; sum[l] is written for l < lobeCount.
APPARATUS_AVX2 bool integrandAvx2(const IntegrandInputs& in, const Vec3& omega, const Vec3& h,
                                  double* sum) {
  const __m256d zero = _mm256_setzero_pd();
  const Vec3 &n0 = *in.normals[0], &n1 = *in.normals[1], &n2 = *in.normals[2],
             &n3 = *in.normals[3];
  const __m256d nx = _mm256_set_pd(n3.x, n2.x, n1.x, n0.x),
                ny = _mm256_set_pd(n3.y, n2.y, n1.y, n0.y),
                nz = _mm256_set_pd(n3.z, n2.z, n1.z, n0.z);
  const __m256d co = _mm256_loadu_pd(in.cosView), weight = _mm256_loadu_pd(in.weight);
  const __m256d ci = dot4(nx, ny, nz, omega), ch = dot4(nx, ny, nz, h);
  const __m256d ch2 = _mm256_mul_pd(ch, ch);
  const __m256d tan2 =
      _mm256_div_pd(_mm256_max_pd(_mm256_sub_pd(_mm256_set1_pd(1.0), ch2), zero), ch2);
  __m256d valid = _mm256_and_pd(
      _mm256_and_pd(_mm256_cmp_pd(co, zero, _CMP_GT_OQ), _mm256_cmp_pd(ci, zero, _CMP_GT_OQ)),
      _mm256_cmp_pd(ch, zero, _CMP_GT_OQ));
  valid = _mm256_and_pd(valid, _mm256_cmp_pd(_mm256_mul_pd(tan2, _mm256_set1_pd(in.inv2Min)),
                                             _mm256_set1_pd(kCut), _CMP_LT_OQ));
  valid = _mm256_and_pd(valid, _mm256_cmp_pd(weight, zero, _CMP_NEQ_UQ));
  if (_mm256_movemask_pd(valid) == 0) return false;
  __m256d factor;
  if (in.original) {
    factor =
        _mm256_mul_pd(_mm256_sqrt_pd(selectLanes(valid, ci, zero)), _mm256_loadu_pd(in.viewFactor));
  } else {
    const __m256d d = _mm256_mul_pd(
        _mm256_mul_pd(_mm256_set1_pd(4 * core::kPi * in.cd * in.cd), ch2), ch2);
    factor = _mm256_div_pd(ci, selectLanes(valid, d, _mm256_set1_pd(1.0)));
  }
  for (int l = 0; l < in.lobeCount; ++l) {
    const __m256d inv2 = _mm256_set1_pd(in.inv2[l]);
    const __m256d x = _mm256_mul_pd(tan2, inv2);
    const __m256d lit =
        _mm256_and_pd(valid, _mm256_cmp_pd(x, _mm256_set1_pd(kCut), _CMP_LT_OQ));
    if (_mm256_movemask_pd(lit) == 0) {
      sum[l] = 0;
      continue;
    }
    const __m256d e = expCut4(selectLanes(lit, x, zero));
    const __m256d value = _mm256_mul_pd(_mm256_mul_pd(inv2, e), factor);
    alignas(32) double t[4];
    _mm256_store_pd(t, selectLanes(lit, _mm256_mul_pd(weight, value), zero));
    sum[l] = ((t[0] + t[1]) + t[2]) + t[3];
  }
  return true;
}
#endif

}  // namespace

namespace {

// The process's tables, shared by every renderer whose probe, view, Fresnel term, node grid,
// cells and lobe are the same: the 25 stimuli of the hazy-gloss set need 1 narrow, 5 wide and
// a few central tables instead of 75. Entries nobody holds are dropped beyond kCacheBytes.
std::mutex g_cacheMutex;
std::map<std::string, std::shared_ptr<const std::vector<Rgb>>> g_cache;

void trimCache() {
  std::uint64_t bytes = 0;
  for (const auto& [key, table] : g_cache) bytes += table->size() * sizeof(Rgb);
  for (auto it = g_cache.begin(); it != g_cache.end() && bytes > ProbeReflection::kCacheBytes;) {
    if (it->second.use_count() == 1) {
      bytes -= it->second->size() * sizeof(Rgb);
      it = g_cache.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace

double ProbeReflection::tableAlpha(const materials::WardLobes& lobes, int lobe) {
  const double alpha = lobes.alpha[std::size_t(lobe)];
  if (!lobes.beauty.empty() && lobes.beauty[std::size_t(lobe)] != 0) return alpha;
  // A lobe only layers use: the nearest of 2^(j/16), about 4.4 % apart.
  return std::exp2(std::round(16 * std::log2(alpha)) / 16);
}

void ProbeReflection::clearCache() {
  std::lock_guard lock(g_cacheMutex);
  g_cache.clear();
}

std::size_t ProbeReflection::cachedTables() {
  std::lock_guard lock(g_cacheMutex);
  return g_cache.size();
}

ProbeReflection::ProbeReflection(const EnvironmentLight& env, const Vec3& wo,
                                 const materials::WardLobes& lobes, bool cellsOnly)
    : m_lobes(lobes), m_wo(normalize(wo)), m_lobeCount(int(lobes.alpha.size())) {
  APPARATUS_CHECK(m_lobeCount >= 1 && m_lobeCount <= kMaxLobes);
  APPARATUS_CHECK_EQ(lobes.k.size(), lobes.alpha.size());
  APPARATUS_CHECK(lobes.beauty.empty() || lobes.beauty.size() == lobes.alpha.size());
  // The node spacing follows the narrowest lobe of the beauty image (all lobes when none is
  // marked), so that materials sharing it share the grid and their tables.
  double alphaMin = std::numeric_limits<double>::infinity();
  for (int l = 0; l < m_lobeCount; ++l) {
    APPARATUS_CHECK_GT(lobes.alpha[std::size_t(l)], 0.0);
    m_alpha[l] = tableAlpha(lobes, l);
    m_inv2[l] = 1.0 / (m_alpha[l] * m_alpha[l]);
    if (lobes.beauty.empty() || lobes.beauty[std::size_t(l)] != 0)
      alphaMin = std::min(alphaMin, lobes.alpha[std::size_t(l)]);
  }
  if (!std::isfinite(alphaMin))
    for (int l = 0; l < m_lobeCount; ++l) alphaMin = std::min(alphaMin, m_alpha[l]);
  m_inv2Min = *std::min_element(m_inv2, m_inv2 + m_lobeCount);
  core::orthonormalBasis(m_wo, m_s, m_t);

  m_fresnel.resize(kFresnelSteps + 1);
  for (int i = 0; i <= kFresnelSteps; ++i)
    m_fresnel[std::size_t(i)] = lobes.fresnel(double(i) / kFresnelSteps);

  // The hemisphere of normals facing wo on a square grid: the octahedral map of the upper
  // hemisphere, turned by 45 degrees so that the diamond |p| + |q| <= 1 fills the square.
  // Neighbouring nodes are 1.4/(R − 1) to 2/(R − 1) radians apart.
  const double spacing = kNodeFraction * alphaMin / std::sqrt(2.0);
  m_resolution = std::clamp(int(std::ceil(1.8 / spacing)) + 1, 33, 513);
  const int r = m_resolution;
  m_normals.resize(std::size_t(r) * r);
  for (int j = 0; j < r; ++j)
    for (int i = 0; i < r; ++i) {
      double a = -1 + 2.0 * i / (r - 1), b = -1 + 2.0 * j / (r - 1);
      double p = 0.5 * (a + b), q = 0.5 * (a - b);
      double z = std::max(0.0, 1 - std::abs(p) - std::abs(q));
      m_normals[std::size_t(j) * r + i] = normalize(m_s * p + m_t * q + m_wo * z);
    }
  // What lobeValues computes from the node and the view alone, for the integrand.
  m_nodeCosView.resize(m_normals.size());
  m_nodeViewFactor.resize(m_normals.size());
  for (std::size_t j = 0; j < m_normals.size(); ++j) {
    const double co = dot(m_normals[j], m_wo);
    m_nodeCosView[j] = co;
    m_nodeViewFactor[j] = co > 0 ? 1 / (4 * core::kPi * std::sqrt(co)) : 0.0;
  }

  // The cells' level of each lobe depends only on the probe's size, so it is known (and part
  // of the cache key) before any cell is built.
  int levels[kMaxLobes];
  for (int l = 0; l < m_lobeCount; ++l) levels[l] = levelFor(m_alpha[l], 2 * env.height());
  const std::string common =
      fmt::format("{:016x} {}x{} wo {:a} {:a} {:a} {} eta {:a} {:a} {:a} k {:a} {:a} {:a} R {}",
                  env.fingerprint(), env.width(), env.height(), m_wo.x, m_wo.y, m_wo.z,
                  int(lobes.variant), lobes.ior.eta.x, lobes.ior.eta.y, lobes.ior.eta.z,
                  lobes.ior.k.x, lobes.ior.k.y, lobes.ior.k.z, r);
  m_tables.resize(std::size_t(m_lobeCount));
  if (cellsOnly) {
    buildLevels(env);
    return;
  }
  std::string keys[kMaxLobes];
  bool want[kMaxLobes] = {};
  bool any = false;
  std::lock_guard lock(g_cacheMutex);
  for (int l = 0; l < m_lobeCount; ++l) {
    keys[l] = fmt::format("{} alpha {:a} level {}", common, m_alpha[l], levels[l]);
    if (auto it = g_cache.find(keys[l]); it != g_cache.end()) {
      m_tables[std::size_t(l)] = it->second;
    } else {
      want[l] = true;
      any = true;
    }
  }
  if (!any) return;
  // Tables kept on disk by an earlier run (renderer/probe_table_cache.hpp) stand in for a
  // build once they agree, to the bit, with a fresh computation at kCheckedNodes nodes.
  std::shared_ptr<std::vector<Rgb>> stored[kMaxLobes];
  bool check[kMaxLobes] = {};
  bool anyStored = false;
  for (int l = 0; l < m_lobeCount; ++l)
    if (want[l] && (stored[l] = probe_table_cache::load(keys[l], std::size_t(r) * r)))
      check[l] = anyStored = true;
  buildLevels(env);
  if (anyStored) {
    for (int l = 0; l < m_lobeCount; ++l)
      if (check[l]) prepareLevel(levels[l]);
    for (int node : checkedNodes()) {
      Rgb fresh[kMaxLobes];
      integrate(m_normals[std::size_t(node)], levels, check, fresh);
      for (int l = 0; l < m_lobeCount; ++l) {
        if (!check[l]) continue;
        const Rgb& kept = (*stored[l])[std::size_t(node)];
        if (fresh[l].x == kept.x && fresh[l].y == kept.y && fresh[l].z == kept.z) continue;
        probe_table_cache::reject(
            keys[l],
            fmt::format("node {} holds ({:a}, {:a}, {:a}), a fresh computation gives ({:a}, {:a}, "
                        "{:a}) (a table of another version, or of another machine's arithmetic)",
                        node, kept.x, kept.y, kept.z, fresh[l].x, fresh[l].y, fresh[l].z));
        check[l] = false;
      }
    }
    for (int l = 0; l < m_lobeCount; ++l) {
      if (!check[l]) continue;
      probe_table_cache::countLoaded();
      m_tables[std::size_t(l)] = stored[l];
      g_cache[keys[l]] = stored[l];
      want[l] = false;
    }
  }
  if (std::none_of(want, want + m_lobeCount, [](bool w) { return w; })) {
    trimCache();
    m_levels = {};
    m_prepared = {};
    return;
  }
  for (int l = 0; l < m_lobeCount; ++l)
    if (want[l]) prepareLevel(levels[l]);
  std::vector<Rgb> values(std::size_t(r) * r * m_lobeCount);
  tbb::parallel_for(tbb::blocked_range<int>(0, r * r, 64),
                    [&](const tbb::blocked_range<int>& range) {
                      for (int node = range.begin(); node != range.end(); ++node)
                        integrate(m_normals[std::size_t(node)], levels, want,
                                  &values[std::size_t(node) * m_lobeCount]);
                    });
  for (int l = 0; l < m_lobeCount; ++l) {
    if (!want[l]) continue;
    auto table = std::make_shared<std::vector<Rgb>>(std::size_t(r) * r);
    for (int node = 0; node < r * r; ++node)
      (*table)[std::size_t(node)] = values[std::size_t(node) * m_lobeCount + l];
    m_tables[std::size_t(l)] = table;
    g_cache[keys[l]] = table;
    probe_table_cache::countBuilt();
    probe_table_cache::store(keys[l], *table);
  }
  trimCache();
  m_levels = {};
  m_prepared = {};
}

std::uint64_t ProbeReflection::buildBytes(std::uint64_t width, std::uint64_t height) {
  // Level 0 has 4 cells a texel, the coarser levels a third of that together; the finest
  // level's per-cell values are the largest share.
  const std::uint64_t cells = 4 * width * height;
  return cells * sizeof(Cell) * 4 / 3 + cells * sizeof(Prepared);
}

void ProbeReflection::buildLevels(const EnvironmentLight& env) {
  // Level 0: cells of half a probe pixel, so that each lies within one patch of the bilinear
  // interpolation (patches run between pixel centres) and the midpoint rule integrates the
  // radiance over it exactly but for the sin θ of the solid angle.
  Level base;
  base.width = 2 * env.width();
  base.height = 2 * env.height();
  base.cells.resize(std::size_t(base.width) * base.height);
  const double du = 2 * core::kPi / base.width;
  for (int y = 0; y < base.height; ++y) {
    const double v = (y + 0.5) / base.height;
    const double omega =
        du * (std::cos(core::kPi * y / base.height) - std::cos(core::kPi * (y + 1) / base.height));
    for (int x = 0; x < base.width; ++x) {
      const double u = (x + 0.5) / base.width;
      Cell& c = base.cells[std::size_t(y) * base.width + x];
      c.dir = EnvironmentLight::uvToDirection(u, v);
      c.energy = env.radianceAt(u, v) * omega;
    }
  }
  m_levels.clear();
  m_levels.push_back(std::move(base));
  // Coarser levels merge 2 x 2 cells: their energies add, the direction is the
  // luminance-weighted mean of the four (the solid-angle-weighted one where all are black).
  while (m_levels.back().height > 8) {
    const Level& fine = m_levels.back();
    Level coarse;
    coarse.width = (fine.width + 1) / 2;
    coarse.height = (fine.height + 1) / 2;
    coarse.cells.resize(std::size_t(coarse.width) * coarse.height);
    for (int y = 0; y < coarse.height; ++y)
      for (int x = 0; x < coarse.width; ++x) {
        Vec3 weighted, plain;
        Rgb energy;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) {
            int fx = 2 * x + dx, fy = 2 * y + dy;
            if (fx >= fine.width || fy >= fine.height) continue;
            const Cell& f = fine.cells[std::size_t(fy) * fine.width + fx];
            energy += f.energy;
            weighted += f.dir * core::luminance(f.energy.x, f.energy.y, f.energy.z);
            plain += f.dir;
          }
        Cell& c = coarse.cells[std::size_t(y) * coarse.width + x];
        c.energy = energy;
        c.dir = normalize(length(weighted) > 0 ? weighted : plain);
      }
    m_levels.push_back(std::move(coarse));
  }
}

void ProbeReflection::prepareLevel(int levelIndex) const {
  // What depends on a cell alone (its half vector with wo, the Fresnel factor times its
  // energy).
  m_prepared.resize(m_levels.size());
  auto& prepared = m_prepared[std::size_t(levelIndex)];
  if (!prepared.empty()) return;
  const Level& level = m_levels[std::size_t(levelIndex)];
  prepared.resize(level.cells.size());
  for (std::size_t i = 0; i < level.cells.size(); ++i) {
    const Cell& c = level.cells[i];
    Prepared& p = prepared[i];
    p.dir = c.dir;
    const Vec3 hs = m_wo + c.dir;
    const double len = length(hs);
    p.lit = len > 0 && !(c.energy.x == 0 && c.energy.y == 0 && c.energy.z == 0);
    if (!p.lit) continue;
    p.h = hs / len;
    const double cd = std::max(0.0, dot(p.h, c.dir));
    p.cosThetaD2 = cd * cd;
    p.fresnelEnergy = fresnel(cd) * c.energy;
  }
}

int ProbeReflection::levelFor(double alpha, int baseHeight) {
  // The levels buildLevels makes: heights baseHeight, then halved (rounded up) while above 8.
  const double widest = kCellFraction * std::sqrt(2.0) * alpha;
  int level = 0, height = baseHeight;
  // NOLINTNEXTLINE(bugprone-integer-division): the next level's height, halved rounded up.
  while (height > 8 && core::kPi / ((height + 1) / 2) <= widest) {
    height = (height + 1) / 2;
    ++level;
  }
  return level;
}

bool ProbeReflection::lobeValues(const Vec3& n, const Vec3& omega, const Vec3& h, double cosThetaD,
                                 double* out) const {
  const double co = dot(n, m_wo), ci = dot(n, omega), ch = dot(n, h);
  if (!(co > 0 && ci > 0 && ch > 0)) return false;
  const double ch2 = ch * ch;
  const double tan2 = std::max(0.0, 1 - ch2) / ch2;
  if (!(tan2 * m_inv2Min < kCut)) return false;  // beyond every lobe's cut
  const double factor = m_lobes.variant == materials::WardVariant::Original
                            ? std::sqrt(ci) * (1 / (4 * core::kPi * std::sqrt(co)))
                            : ci / (4 * core::kPi * cosThetaD * cosThetaD * ch2 * ch2);
  for (int l = 0; l < m_lobeCount; ++l) {
    const double x = tan2 * m_inv2[l];
    out[l] = x < kCut ? m_inv2[l] * expCut(x) * factor : 0.0;
  }
  return true;
}

Rgb ProbeReflection::fresnel(double cosThetaD) const {
  const double x = std::clamp(cosThetaD, 0.0, 1.0) * kFresnelSteps;
  const int i = std::min(kFresnelSteps - 1, int(x));
  const double t = x - i;
  return m_fresnel[std::size_t(i)] * (1 - t) + m_fresnel[std::size_t(i) + 1] * t;
}

void ProbeReflection::integrate(const Vec3& n, const int* lobeLevels, const bool* want,
                                Rgb* out) const {
  for (int l = 0; l < m_lobeCount; ++l) out[l] = Rgb{};
  const double co = dot(n, m_wo);
  if (!(co > 0)) return;
  const Vec3 mirror = n * (2 * co) - m_wo;
  const double thetaR = std::acos(std::clamp(mirror.y, -1.0, 1.0));
  double uR, vR;
  EnvironmentLight::directionToUv(mirror, uR, vR);
  const bool original = m_lobes.variant == materials::WardVariant::Original;
  const double viewFactor = 1 / (4 * core::kPi * std::sqrt(co));
  // Lobes sharing a level are integrated in one sweep over that level's cells.
  for (int l = 0; l < m_lobeCount; ++l) {
    if (!want[l]) continue;
    bool first = true;
    for (int m = 0; m < l; ++m) first = first && !(want[m] && lobeLevels[m] == lobeLevels[l]);
    if (!first) continue;
    const Level& level = m_levels[std::size_t(lobeLevels[l])];
    const std::vector<Prepared>& prepared = m_prepared[std::size_t(lobeLevels[l])];
    // The widest lobe of this level bounds the sweep: a cut lobe lies within
    // 2 atan(√kCut α) of the mirror direction (reflection about a half vector θh from n
    // turns the mirror direction by at most 2 θh).
    double alphaMax = 0;
    int members[kMaxLobes], memberCount = 0;
    for (int m = 0; m < m_lobeCount; ++m)
      if (want[m] && lobeLevels[m] == lobeLevels[l]) {
        members[memberCount++] = m;
        alphaMax = std::max(alphaMax, m_alpha[m]);
      }
    const double inv2Min = 1 / (alphaMax * alphaMax);
    const double cell = core::kPi / level.height;
    const double radius = std::min(core::kPi, 2 * std::atan(std::sqrt(kCut) * alphaMax) + 2 * cell);
    const double cosRadius = std::cos(radius);
    int y0 = std::max(0, int(std::floor((thetaR - radius) / core::kPi * level.height)));
    int y1 =
        std::min(level.height - 1, int(std::floor((thetaR + radius) / core::kPi * level.height)));
    int x0 = 0, x1 = level.width - 1;
    if (thetaR - radius > 0 && thetaR + radius < core::kPi) {
      double halfWidth =
          std::asin(std::min(1.0, std::sin(radius) / std::sin(thetaR))) / (2 * core::kPi) +
          1.5 / level.width;
      if (halfWidth < 0.5) {
        x0 = int(std::floor((uR - halfWidth) * level.width));
        x1 = int(std::floor((uR + halfWidth) * level.width));
      }
    }
    // The columns x0..x1 modulo the width, as at most two runs in ascending order: every
    // lobe's sum then adds its cells in the same order whatever lobes share the sweep (a wider
    // one widens the runs by cells where this lobe is cut), so a lobe's table does not depend
    // on the material it was first built for, nor on which renderer built it first.
    const int w = level.width;
    int runs[2][2] = {{0, w - 1}, {1, 0}};  // the second empty
    if (x1 - x0 + 1 < w) {
      if (x0 < 0) {
        runs[0][1] = x1;
        runs[1][0] = x0 + w;
        runs[1][1] = w - 1;
      } else if (x1 >= w) {
        runs[0][1] = x1 - w;
        runs[1][0] = x0;
        runs[1][1] = w - 1;
      } else {
        runs[0][0] = x0;
        runs[0][1] = x1;
      }
    }
    Rgb sum[kMaxLobes];
    // One cell's terms: lobeValues, with what depends on the cell alone computed once per cell.
    auto addCell = [&](const Prepared& c) {
      if (!c.lit || dot(c.dir, mirror) < cosRadius) return;
      const double ci = dot(n, c.dir), ch = dot(n, c.h);
      if (!(ci > 0 && ch > 0)) return;
      const double ch2 = ch * ch;
      const double tan2 = std::max(0.0, 1 - ch2) / ch2;
      if (!(tan2 * inv2Min < kCut)) return;
      const double factor = original ? std::sqrt(ci) * viewFactor
                                     : ci / (4 * core::kPi * c.cosThetaD2 * ch2 * ch2);
      for (int k = 0; k < memberCount; ++k) {
        const int m = members[k];
        const double xm = tan2 * m_inv2[m];
        if (xm < kCut) sum[m] += c.fresnelEnergy * (m_inv2[m] * expCut(xm) * factor);
      }
    };
#if defined(__SSE2__)
    // Two neighbouring cells at a time: the same operations as addCell in SSE2's two lanes,
    // then each lit cell's terms added in the cells' order, so the sums are addCell's to the bit
    // (tests/renderer/probe_reflection_test.cpp) and tables in the disk cache stay valid.
    const __m128d zero = _mm_setzero_pd();
    const __m128d mx = _mm_set1_pd(mirror.x), my = _mm_set1_pd(mirror.y),
                  mz = _mm_set1_pd(mirror.z);
    const __m128d px = _mm_set1_pd(n.x), py = _mm_set1_pd(n.y), pz = _mm_set1_pd(n.z);
    auto addPair = [&](const Prepared& a, const Prepared& b) {
      auto dot2 = [](__m128d x, __m128d y, __m128d z, __m128d vx, __m128d vy, __m128d vz) {
        return _mm_add_pd(_mm_add_pd(_mm_mul_pd(x, vx), _mm_mul_pd(y, vy)), _mm_mul_pd(z, vz));
      };
      const __m128d dx = _mm_set_pd(b.dir.x, a.dir.x), dy = _mm_set_pd(b.dir.y, a.dir.y),
                    dz = _mm_set_pd(b.dir.z, a.dir.z);
      const __m128d lit = _mm_castsi128_pd(_mm_set_epi64x(b.lit ? -1 : 0, a.lit ? -1 : 0));
      // !(d·mirror < cosRadius): not less, NaN included, as the scalar test reads.
      __m128d valid = _mm_and_pd(
          lit, _mm_cmpnlt_pd(dot2(dx, dy, dz, mx, my, mz), _mm_set1_pd(cosRadius)));
      if (_mm_movemask_pd(valid) == 0) return;
      const __m128d ci = dot2(px, py, pz, dx, dy, dz);
      const __m128d ch = dot2(px, py, pz, _mm_set_pd(b.h.x, a.h.x), _mm_set_pd(b.h.y, a.h.y),
                              _mm_set_pd(b.h.z, a.h.z));
      valid = _mm_and_pd(valid, _mm_and_pd(_mm_cmpgt_pd(ci, zero), _mm_cmpgt_pd(ch, zero)));
      const __m128d ch2 = _mm_mul_pd(ch, ch);
      const __m128d tan2 = _mm_div_pd(_mm_max_pd(_mm_sub_pd(_mm_set1_pd(1.0), ch2), zero), ch2);
      valid = _mm_and_pd(valid, _mm_cmplt_pd(_mm_mul_pd(tan2, _mm_set1_pd(inv2Min)),
                                             _mm_set1_pd(kCut)));
      const int validBits = _mm_movemask_pd(valid);
      if (validBits == 0) return;
      __m128d factor;
      if (original) {
        factor = _mm_mul_pd(_mm_sqrt_pd(select(valid, ci, zero)), _mm_set1_pd(viewFactor));
      } else {
        const __m128d d = _mm_mul_pd(
            _mm_mul_pd(_mm_mul_pd(_mm_set1_pd(4 * core::kPi),
                                  _mm_set_pd(b.cosThetaD2, a.cosThetaD2)),
                       ch2),
            ch2);
        factor = _mm_div_pd(ci, select(valid, d, _mm_set1_pd(1.0)));
      }
      double value[kMaxLobes][2];
      int litBits[kMaxLobes];
      for (int k = 0; k < memberCount; ++k) {
        const __m128d inv2 = _mm_set1_pd(m_inv2[members[k]]);
        const __m128d x = _mm_mul_pd(tan2, inv2);
        const __m128d on = _mm_and_pd(valid, _mm_cmplt_pd(x, _mm_set1_pd(kCut)));
        litBits[k] = _mm_movemask_pd(on);
        if (litBits[k] == 0) continue;
        _mm_storeu_pd(value[k],
                      _mm_mul_pd(_mm_mul_pd(inv2, expCut2(select(on, x, zero))), factor));
      }
      for (int lane = 0; lane < 2; ++lane) {
        const Prepared& c = lane == 0 ? a : b;
        for (int k = 0; k < memberCount; ++k)
          if (litBits[k] >> lane & 1) sum[members[k]] += c.fresnelEnergy * value[k][lane];
      }
    };
#endif
    for (int y = y0; y <= y1; ++y)
      for (int run = 0; run < 2; ++run) {
        const Prepared* row = prepared.data() + std::size_t(y) * w;
        int x = runs[run][0];
#if defined(__SSE2__)
        for (; x + 1 <= runs[run][1]; x += 2) addPair(row[x], row[x + 1]);
#endif
        for (; x <= runs[run][1]; ++x) addCell(row[x]);
      }
    for (int k = 0; k < memberCount; ++k) out[members[k]] = sum[members[k]];
  }
}

void ProbeReflection::integrateAt(const Vec3& n, int level, Rgb* out) const {
  APPARATUS_CHECK(!m_levels.empty());  // built with cellsOnly
  int levels[kMaxLobes] = {};
  bool want[kMaxLobes] = {};
  for (int l = 0; l < m_lobeCount; ++l) {
    levels[l] = level < 0 ? levelFor(m_alpha[l], m_levels.front().height) : level;
    want[l] = true;
  }
  for (int l = 0; l < m_lobeCount; ++l) prepareLevel(levels[l]);
  integrate(normalize(n), levels, want, out);
}

std::vector<int> ProbeReflection::checkedNodes() const {
  // Nodes spread over the grid by a fixed sequence, among those facing the viewer well enough
  // for every lobe to reflect light there.
  std::vector<int> nodes;
  const std::uint64_t count = std::uint64_t(m_resolution) * std::uint64_t(m_resolution);
  std::uint64_t x = 0x9e3779b97f4a7c15ull;
  for (int tries = 0; tries < 4096 && nodes.size() < std::size_t(kCheckedNodes); ++tries) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    const int node = int((x >> 33) % count);
    if (dot(m_normals[std::size_t(node)], m_wo) > 0.2) nodes.push_back(node);
  }
  return nodes;
}

ProbeReflection::Corners ProbeReflection::corners(const Vec3& n) const {
  const double x = dot(n, m_s), y = dot(n, m_t), z = std::max(0.0, dot(n, m_wo));
  const double d = std::abs(x) + std::abs(y) + z;
  const double p = d > 0 ? x / d : 0, q = d > 0 ? y / d : 0;
  const int r = m_resolution;
  const double gx = std::clamp(0.5 * (p + q + 1) * (r - 1), 0.0, double(r - 1));
  const double gy = std::clamp(0.5 * (p - q + 1) * (r - 1), 0.0, double(r - 1));
  const int i = std::min(r - 2, int(gx)), j = std::min(r - 2, int(gy));
  const double fx = gx - i, fy = gy - j;
  Corners c;
  c.node[0] = j * r + i;
  c.node[1] = j * r + i + 1;
  c.node[2] = (j + 1) * r + i;
  c.node[3] = (j + 1) * r + i + 1;
  c.weight[0] = (1 - fx) * (1 - fy);
  c.weight[1] = fx * (1 - fy);
  c.weight[2] = (1 - fx) * fy;
  c.weight[3] = fx * fy;
  return c;
}

bool ProbeReflection::cornersFacing(const Vec3& n, Corners& out) const {
  if (dot(n, m_wo) < kMinCosView) return false;
  out = corners(n);
  for (int k = 0; k < 4; ++k)
    if (m_nodeCosView[std::size_t(out.node[k])] < kMinCosView) return false;
  return true;
}

void ProbeReflection::expectation(const Corners& c, Rgb* out) const {
  // The tables' entries are read through plain pointers, taken once: through table() the
  // compiler reloads the vectors for every entry, since out might alias them.
  const Rgb* tables[kMaxLobes];
  for (int l = 0; l < m_lobeCount; ++l) tables[l] = m_tables[std::size_t(l)]->data();
  for (int l = 0; l < m_lobeCount; ++l) {
    Rgb sum;
    for (int k = 0; k < 4; ++k) sum += tables[l][std::size_t(c.node[k])] * c.weight[k];
    out[l] = sum;
  }
}

bool ProbeReflection::hasAvx2() {
  return cpuHasAvx2();
}

bool ProbeReflection::integrand(const Corners& c, const Vec3& omega, Rgb* out,
                                [[maybe_unused]] Lanes lanes) const {
  Vec3 hs = m_wo + omega;
  const double len = length(hs);
  if (!(len > 0)) return false;
  const Vec3 h = hs / len;
  const double cd = std::max(0.0, dot(h, omega));
  double sum[kMaxLobes] = {};
  // Every version ends here: the nodes' sums times the Fresnel term.
  auto withFresnel = [&] {
    const Rgb f = fresnel(cd);
    for (int l = 0; l < m_lobeCount; ++l) out[l] = f * sum[l];
    return true;
  };
  bool any = false;
#if defined(APPARATUS_AVX2_LANES)
  if (lanes != Lanes::Sse2 && hasAvx2()) {
    IntegrandInputs in;
    for (int k = 0; k < 4; ++k) {
      const auto j = std::size_t(c.node[k]);
      in.normals[k] = &m_normals[j];
      in.cosView[k] = m_nodeCosView[j];
      in.viewFactor[k] = m_nodeViewFactor[j];
      in.weight[k] = c.weight[k];
    }
    in.inv2 = m_inv2;
    in.inv2Min = m_inv2Min;
    in.cd = cd;
    in.lobeCount = m_lobeCount;
    in.original = m_lobes.variant == materials::WardVariant::Original;
    return integrandAvx2(in, omega, h, sum) && withFresnel();
  }
#endif
#if defined(__SSE2__)
  // lobeValues at the four nodes, two nodes at a time, in the same operations: the sums are
  // those of the scalar loop below (a node it skips adds +0 here).
  const bool original = m_lobes.variant == materials::WardVariant::Original;
  const __m128d zero = _mm_setzero_pd();
  __m128d terms[2][kMaxLobes];
  for (int pair = 0; pair < 2; ++pair) {
    const auto a = std::size_t(c.node[2 * pair]), b = std::size_t(c.node[2 * pair + 1]);
    const Vec3 &na = m_normals[a], &nb = m_normals[b];
    const __m128d nx = _mm_set_pd(nb.x, na.x), ny = _mm_set_pd(nb.y, na.y),
                  nz = _mm_set_pd(nb.z, na.z);
    const __m128d co = _mm_set_pd(m_nodeCosView[b], m_nodeCosView[a]);
    const __m128d weight = _mm_set_pd(c.weight[2 * pair + 1], c.weight[2 * pair]);
    auto dot2 = [&](const Vec3& v) {
      return _mm_add_pd(
          _mm_add_pd(_mm_mul_pd(nx, _mm_set1_pd(v.x)), _mm_mul_pd(ny, _mm_set1_pd(v.y))),
          _mm_mul_pd(nz, _mm_set1_pd(v.z)));
    };
    const __m128d ci = dot2(omega), ch = dot2(h);
    const __m128d ch2 = _mm_mul_pd(ch, ch);
    const __m128d tan2 = _mm_div_pd(_mm_max_pd(_mm_sub_pd(_mm_set1_pd(1.0), ch2), zero), ch2);
    __m128d valid = _mm_and_pd(_mm_and_pd(_mm_cmpgt_pd(co, zero), _mm_cmpgt_pd(ci, zero)),
                               _mm_cmpgt_pd(ch, zero));
    valid = _mm_and_pd(valid, _mm_cmplt_pd(_mm_mul_pd(tan2, _mm_set1_pd(m_inv2Min)),
                                           _mm_set1_pd(kCut)));
    valid = _mm_and_pd(valid, _mm_cmpneq_pd(weight, zero));
    if (_mm_movemask_pd(valid) == 0) {  // both beyond every lobe's cut, or not facing
      for (int l = 0; l < m_lobeCount; ++l) terms[pair][l] = zero;
      continue;
    }
    any = true;
    __m128d factor;
    if (original) {
      const __m128d viewFactor = _mm_set_pd(m_nodeViewFactor[b], m_nodeViewFactor[a]);
      factor = _mm_mul_pd(_mm_sqrt_pd(select(valid, ci, zero)), viewFactor);
    } else {
      const __m128d d = _mm_mul_pd(_mm_mul_pd(_mm_set1_pd(4 * core::kPi * cd * cd), ch2), ch2);
      factor = _mm_div_pd(ci, select(valid, d, _mm_set1_pd(1.0)));
    }
    for (int l = 0; l < m_lobeCount; ++l) {
      const __m128d inv2 = _mm_set1_pd(m_inv2[l]);
      const __m128d x = _mm_mul_pd(tan2, inv2);
      const __m128d lit = _mm_and_pd(valid, _mm_cmplt_pd(x, _mm_set1_pd(kCut)));
      if (_mm_movemask_pd(lit) == 0) {
        terms[pair][l] = zero;
        continue;
      }
      const __m128d e = expCut2(select(lit, x, zero));
      const __m128d value = _mm_mul_pd(_mm_mul_pd(inv2, e), factor);
      terms[pair][l] = select(lit, _mm_mul_pd(weight, value), zero);
    }
  }
  if (!any) return false;
  for (int l = 0; l < m_lobeCount; ++l) {
    double t[4];
    _mm_storeu_pd(t, terms[0][l]);
    _mm_storeu_pd(t + 2, terms[1][l]);
    sum[l] = ((t[0] + t[1]) + t[2]) + t[3];
  }
#else
  double values[kMaxLobes];
  for (int k = 0; k < 4; ++k) {
    if (c.weight[k] == 0) continue;
    if (!lobeValues(m_normals[std::size_t(c.node[k])], omega, h, cd, values)) continue;
    any = true;
    for (int l = 0; l < m_lobeCount; ++l) sum[l] += c.weight[k] * values[l];
  }
  if (!any) return false;
#endif
  return withFresnel();
}

}  // namespace apparatus::renderer
