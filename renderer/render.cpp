#include "renderer/render.hpp"

#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "renderer/sampler.hpp"
#include "renderer/shared_scene.hpp"
#include "renderer/spatial_shading.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>

namespace apparatus::renderer {
namespace {

using materials::Bsdf;

// The share of a first pass's samples that draw a light sample at a first vertex on a clear
// side where the probe table applies (tracePath): a power of two, so that the samples that
// draw one keep a stratified subset of the light sample's numbers.
constexpr double kClearLightShare = 0.25;

double powerHeuristic(double a, double b) {
  double a2 = a * a, b2 = b * b;
  return a2 + b2 > 0 ? a2 / (a2 + b2) : 0;
}

bool isBlack(const Rgb& c) {
  return c.x == 0 && c.y == 0 && c.z == 0;
}
bool isFinite(const Rgb& c) {
  return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}

// Offset of a tent filter of radius r from a uniform number (inverse CDF).
double sampleTent(double u, double r) {
  return u < 0.5 ? r * (std::sqrt(2 * u) - 1) : r * (1 - std::sqrt(2 - 2 * u));
}

struct Frame {
  Vec3 s, t, n;
  Vec3 toLocal(const Vec3& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
  Vec3 toWorld(const Vec3& v) const { return s * v.x + t * v.y + n * v.z; }
};

constexpr int kMaxLayers = 8;

// Everything fixed for one frame, shared (read-only) by all tiles.
struct FrameContext {
  const Geometry* geometry;
  const EnvironmentLight* environment;
  const Bsdf* bsdf;
  const RenderSettings* settings;
  CameraModel camera;
  Mat3 toMap, fromMap;  // object frame <-> probe frame
  std::vector<std::vector<std::string>> layerSets;
  int layerCount = 0;  // lobe layers over all sets
  bool backgroundLayer = false;
  std::uint64_t frameSeed = 0;
  // Set when the material varies over the surface (renderer/spatial_shading.hpp).
  const materials::SpatialBsdf* spatial = nullptr;
  const SurfaceParametrization* surface = nullptr;
  int layerSetSizes[kMaxLayers] = {};  // the size of every layer set
  int layerSetCount = 0;
  // The first bounce's control variate (renderer/probe_reflection.hpp), or null.
  const ProbeReflection* probe = nullptr;
  // With it, the first vertex of a pixel's first lightShareSamples samples draws a light
  // sample on a clear side in only kClearLightShare of them (tracePath); 0 where that does not
  // apply.
  std::uint32_t lightShareSamples = 0;
  // The lobes that enter the beauty image and each layer, with their weights (reflectance
  // included); a lobe of weight 0 is left out (hazy gloss's layers use 6 of their 12 pairs).
  struct ProbeTerms {
    int count = 0;
    int lobe[ProbeReflection::kMaxLobes] = {};
    double weight[ProbeReflection::kMaxLobes] = {};
    void add(int l, double w) {
      if (w == 0) return;
      lobe[count] = l;
      weight[count++] = w;
    }
  };
  ProbeTerms probeBeauty;
  ProbeTerms probeLayers[kMaxLayers];
  // The radiance that displays as the background a transparent frame is shown over
  // (RenderSettings::shownOver): noise is measured with misses counted as it.
  double shownUnder = 0;
};

// The result of one camera sample.
struct PathSample {
  Rgb radiance;
  Rgb background;
  bool hit = false;
  Vec3 normal;  // camera space
  double depth = 0;
  std::array<Rgb, kMaxLayers> layers{};
  std::uint32_t rays = 0;
};

// Adds the control variate's per-lobe terms (its integral less its estimates, summed per lobe
// by tracePath) to the beauty image and the layers.
void addProbeTerm(const FrameContext& ctx, const Rgb* perLobe, PathSample& out) {
  // A left-out lobe would add perLobe * 0, a zero, to a sum that starts at +0 and so is never
  // -0: for finite terms the sums are the same bits.
  auto sum = [perLobe](const FrameContext::ProbeTerms& terms) {
    Rgb s;
    for (int i = 0; i < terms.count; ++i) s += perLobe[terms.lobe[i]] * terms.weight[i];
    return s;
  };
  out.radiance += sum(ctx.probeBeauty);
  for (int q = 0; q < ctx.layerCount; ++q) out.layers[q] += sum(ctx.probeLayers[q]);
}

// The ratios of one layer set of n parts: out[k] = part_k / sum of the set, per channel, and
// 1/n where the sum is not positive.
template <int N>
void setRatios(const Rgb* parts, Rgb* out, int n = N) {
  Rgb sum = parts[0];
  for (int k = 1; k < n; ++k) sum += parts[k];
  for (int c = 0; c < 3; ++c) {
    // One division per channel: the ratios then sum to 1 within rounding, as the layers do.
    const bool positive = sum[c] > 0;
    const double inv = positive ? 1 / sum[c] : 0.0;
    for (int k = 0; k < n; ++k) out[k][c] = positive ? parts[k][c] * inv : 1.0 / n;
  }
}

// Turns the parts of every layer set at one pair (Bsdf::evalLayerSets) into ratios. Sets of two
// and three parts (every shipped material's) have loops of fixed length: with a loop over the
// set's size this took 3 % of a frame.
void layerRatios(const FrameContext& ctx, const Rgb* parts, Rgb* out) {
  int offset = 0;
  for (int set = 0; set < ctx.layerSetCount; ++set) {
    const int n = ctx.layerSetSizes[set];
    if (n == 2)
      setRatios<2>(parts + offset, out + offset);
    else if (n == 3)
      setRatios<3>(parts + offset, out + offset);
    else if (n > 0)
      setRatios<0>(parts + offset, out + offset, n);
    offset += n;
  }
}

// Working arrays of tracePath, written before they are read. They live with the caller's pixel
// loop: zeroing the layers' 576 bytes for every path cost more than some of its shading, and
// zeroing the rest at every vertex showed in a profile.
struct PathScratch {
  Rgb continuationRatio[kMaxLayers];
  Rgb lightRatio[kMaxLayers];
  Rgb parts[kMaxLayers];  // the layer parts, asked for with the BSDF's value at the first vertex
  // The first bounce's control variate, per lobe: its integrand at a direction, and its terms.
  Rgb probeValues[ProbeReflection::kMaxLobes], probeTerm[ProbeReflection::kMaxLobes];
  SurfaceHit hit;  // the hit of a vertex after the first (the first's is the camera ray's)
};

// The share of the samples that draw a light sample at a vertex (tracePath, "Light
// sampling"): kClearLightShare in a pixel's first pass where the control variate applies and
// nothing can shadow the point, else 1.
double lightShare(const FrameContext& ctx, bool probeApplies, bool clearAbove,
                  std::uint32_t sampleIndex) {
  return probeApplies && clearAbove && sampleIndex < ctx.lightShareSamples ? kClearLightShare : 1.0;
}

// Whether a vertex with that share draws its light sample from first number u: those below the
// share do, with u stretched to [0, 1) (a stratified subset).
bool drawsLightSample(double share, double& u) {
  if (share >= 1) return true;
  if (!(u < share)) return false;
  u /= share;
  return true;
}

// The numbers a camera sample's first vertex draws, slots 0 to 3 of its stream, drawn for a
// packet's samples together (samplePixel): the pixel-filter pair, the light sample's pair, the
// BSDF sample's triple and the roulette number, at these offsets among a sample's numbers.
constexpr PixelSampler::SlotShape kFirstSlots[] = {
    PixelSampler::SlotShape::Pair, PixelSampler::SlotShape::Pair, PixelSampler::SlotShape::Triple,
    PixelSampler::SlotShape::Single};
constexpr int kFirstNumbers = 8, kFilterAt = 0, kLightAt = 2, kBsdfAt = 4, kRouletteAt = 7;
static_assert(PixelSampler::numbersIn(kFirstSlots) == kFirstNumbers);

// The light sample of a camera sample's first vertex, drawn with the other samples of its packet
// (samplePixel): the sample drawn from input (the light pair's u1, or u1 stretched by the clear
// sides' share where the packet expected tracePath to take that share; -1 where it drew none).
// tracePath uses the sample where it asks for the same input, else draws its own.
struct FirstLight {
  double input = -1;
  bool ok = false;
  EnvironmentLight::DirectionSample sample;
};

// A camera ray and what the packet it was traced in found: traced is false for a ray that
// passes beside the object's bounding sphere (not traced, nor counted), hit is null for a miss;
// numbers are its sample's first-vertex numbers, and light, where not null, holds the first
// vertex's light sample.
struct CameraRay {
  Ray ray;
  bool traced = false;
  const SurfaceHit* hit = nullptr;
  const double* numbers = nullptr;  // kFirstNumbers of them
  const FirstLight* light = nullptr;
};

void tracePath(const FrameContext& ctx, PixelSampler& sampler, std::uint32_t sampleIndex,
               double rasterX, double rasterY, const CameraRay& camera, PathSample& out,
               PathScratch& scratch) {
  const RenderSettings& settings = *ctx.settings;
  const Geometry& geometry = *ctx.geometry;
  const EnvironmentLight& env = *ctx.environment;
  const bool wantLayers = ctx.layerCount > 0;
  const double eps = geometry.rayEpsilon();

  Ray ray = camera.ray;
  // A spatially varying material needs the pixel's footprint at the first hit.
  Ray rayDx, rayDy;
  if (ctx.spatial) {
    rayDx = ctx.camera.generate(rasterX + 1, rasterY);
    rayDy = ctx.camera.generate(rasterX, rasterY + 1);
  }
  Rgb beta{1, 1, 1};
  double previousPdf = 0;
  Rgb* continuationRatio = scratch.continuationRatio;
  Rgb* lightRatio = scratch.lightRatio;
  Rgb* parts = scratch.parts;
  const std::span<const int> setSizes(ctx.layerSetSizes, std::size_t(ctx.layerSetCount));

  auto addLight = [&](const Rgb& c, int vertex, const Rgb* ratioAtFirstVertex) {
    out.radiance += c;
    if (!wantLayers) return;
    const Rgb* ratio = vertex == 0 ? ratioAtFirstVertex : continuationRatio;
    for (int k = 0; k < ctx.layerCount; ++k) out.layers[k] += c * ratio[k];
  };

  bool leftObject = false;  // the ray left the last vertex through a clear side
  double previousShare = 1;  // the last vertex's share of light samples (its escape's weight)
  // The probe's radiance and density in the direction of `ray`, when the first bounce's
  // control variate already looked them up (for the ray's escape, found again bit for bit).
  bool escapeKnown = false;
  Rgb escapeRadiance;
  double escapePdf = 0;
  for (int vertex = 0;; ++vertex) {
    // Not copied from the camera ray's hit, nor zeroed for every vertex: both showed in a
    // profile of the path loop.
    const SurfaceHit* hitAt;
    bool found;
    if (vertex == 0) {
      out.rays += camera.traced;
      found = camera.hit != nullptr;
      hitAt = camera.hit;
    } else if (leftObject) {
      found = false;  // left through a clear side: it would miss (not traced, nor counted)
      hitAt = nullptr;
    } else {
      ++out.rays;
      found = geometry.intersect(ray, scratch.hit);
      hitAt = &scratch.hit;
    }
    if (!found) {
      Vec3 m = ctx.toMap * ray.dir;
      if (vertex == 0) {
        if (settings.background == Background::Environment) {
          out.background = env.eval(m);
          out.radiance = out.background;
        }
        return;
      }
      double lightPdf = escapePdf;
      Rgb le = escapeKnown ? escapeRadiance : env.evalWithPdf(m, lightPdf);
      if (!isBlack(le)) {
        lightPdf *= previousShare;
        double w = env.canSample() ? powerHeuristic(previousPdf, lightPdf) : 1.0;
        // The escaping direction was sampled at vertex - 1; its layer split is the
        // continuation ratio (vertex - 1 == 0) handled by addLight's "vertex > 0" branch.
        addLight(beta * le * w, vertex, nullptr);
      }
      return;
    }
    if (vertex >= settings.maxDepth) return;
    escapeKnown = false;  // a new ray leaves from here
    const SurfaceHit& hit = *hitAt;

    Vec3 wo = -ray.dir;
    Vec3 ng = hit.geometricNormal, ns = hit.shadingNormal;
    const bool front = dot(ng, wo) >= 0;
    if (!front) {
      ng = -ng;
      ns = -ns;
    }
    // Rays from here that leave above the geometric surface miss the object for certain.
    const bool clearAbove = Geometry::leavesObject(hit, front);
    if (vertex == 0) {
      out.hit = true;
      out.normal = ctx.camera.toCameraSpace(ns);
      out.depth = ctx.camera.viewDepth(hit.position);
    }
    // A shading normal facing away from the viewer (near silhouettes of coarse meshes) is bent
    // just far enough for the view direction to lie above it.
    double cosView = dot(ns, wo);
    if (cosView < 1e-3) ns = normalize(ns + wo * (1e-3 - cosView));
    Frame frame;
    frame.n = ns;
    materials::BsdfSlot slot;
    const Bsdf* shading = ctx.bsdf;
    if (ctx.spatial) {
      SpatialShading sh = shadeSpatial(*ctx.spatial, *ctx.surface, hit.position, ng, ns,
                                       vertex == 0 ? &rayDx : nullptr,
                                       vertex == 0 ? &rayDy : nullptr, slot);
      shading = sh.bsdf;
      frame.s = sh.s;
      frame.t = sh.t;
    } else {
      core::orthonormalBasis(ns, frame.s, frame.t);
    }
    const Bsdf& bsdf = *shading;
    Vec3 woLocal = frame.toLocal(wo);
    Vec3 origin = hit.position + ng * eps;
    const std::span<Rgb> layerParts =
        wantLayers && vertex == 0 ? std::span<Rgb>(parts, std::size_t(ctx.layerCount))
                                  : std::span<Rgb>();

    // The first bounce's control variate: its integral now, its estimate from the light and
    // the BSDF sample below (renderer/probe_reflection.hpp).
    const ProbeReflection* probe = vertex == 0 ? ctx.probe : nullptr;
    // Its terms are summed per lobe (probeTerm) and added to the image and the layers once.
    ProbeReflection::Corners corners;
    Rgb* probeValues = scratch.probeValues;  // written by the probe before they are read
    Rgb* probeTerm = scratch.probeTerm;
    if (probe && !probe->cornersFacing(ctx.toMap * ns, corners)) probe = nullptr;
    if (probe) probe->expectation(corners, probeTerm);
    auto subtractProbe = [&](const Rgb& radiance, double scale) {
      for (int l = 0; l < probe->lobeCount(); ++l)
        probeTerm[l] -= probeValues[l] * radiance * scale;
    };

    // Light sampling. Where the control variate applies and nothing can shadow the point (a
    // clear side: no ray that leaves above it meets the object), the real first bounce and
    // c_l differ only by the lobe at n against the blend of the nodes' lobes, a residual the
    // BSDF sample estimates about as well on its own, but for small bright lights that the
    // difference catches (a studio probe's lamps). There, in a pixel's first pass, only a
    // share kClearLightShare of the samples draws a light sample (the first number below that
    // share, stretched to [0, 1): a stratified subset), and MIS weighs the light strategy by
    // its share of the samples, so the lamps are still found by the strategy that finds them
    // best. The light sample took about a quarter of a study frame's time and most pixels stop
    // after the first pass; the samples of a pixel that goes on all draw one again
    // (docs/renderer.md, "Light transport").
    // The first vertex's numbers were drawn with its packet's; a later vertex draws its own.
    const double* first = vertex == 0 ? camera.numbers : nullptr;
    const FirstLight* drawn = vertex == 0 ? camera.light : nullptr;
    double lu1, lu2;
    if (first) {
      lu1 = first[kLightAt];
      lu2 = first[kLightAt + 1];
    } else {
      sampler.next2D(lu1, lu2);
    }
    const double share = lightShare(ctx, probe != nullptr, clearAbove, sampleIndex);
    const bool drawLight = env.canSample() && drawsLightSample(share, lu1);
    if (drawLight) {
      std::optional<EnvironmentLight::DirectionSample> ls;
      if (drawn && drawn->input == lu1) {
        if (drawn->ok) ls = drawn->sample;
      } else {
        ls = env.sampleDirection(lu1, lu2);
      }
      // The probe's radiance is looked up only for a direction the BSDF reflects.
      if (ls) {
        const double lightPdf = share * ls->pdf;  // the strategy's density per sample
        Vec3 wi = ctx.fromMap * ls->dir;
        Vec3 wiLocal = frame.toLocal(wi);
        double bsdfPdf = 0;
        Rgb radiance;
        bool haveRadiance = false;
        const bool reflected = dot(wi, ng) > 0 && wiLocal.z > 0;
        if (reflected) {
          Rgb f = bsdf.evalWithPdfAndLayers(woLocal, wiLocal, bsdfPdf, setSizes, layerParts);
          if (!isBlack(f)) {
            double w = powerHeuristic(lightPdf, bsdfPdf);
            radiance = env.radiance(*ls);
            haveRadiance = true;
            Rgb c = beta * f * radiance * (wiLocal.z * w / lightPdf);
            if (!isBlack(c) && isFinite(c)) {
              out.rays += !clearAbove;
              if (clearAbove || !geometry.occluded({origin, wi})) {
                if (!layerParts.empty()) layerRatios(ctx, parts, lightRatio);
                addLight(c, vertex, lightRatio);
              }
            }
          }
        }
        if (probe && probe->integrand(corners, ls->dir, probeValues)) {
          // Below the surface, the BSDF sample's estimate of the control variate covers this
          // direction too, with the draws it discards there (the nodes' lobes reach a little
          // below). Its density is asked for only here: most such directions are out of every
          // node's reach, and the frame took 3 % longer when it was asked for them all.
          if (!reflected) bsdfPdf = bsdf.drawnPdf(woLocal, wiLocal);
          if (!haveRadiance) radiance = env.radiance(*ls);
          subtractProbe(radiance, powerHeuristic(lightPdf, bsdfPdf) / lightPdf);
        }
      }
    }

    // The control variate's estimate from a BSDF draw in direction m (map frame) of density
    // pdf, subtracted (the light strategy weighed by its share); the probe's radiance and
    // density there are kept for the ray's escape.
    auto subtractBsdfDraw = [&](const Vec3& m, double pdf) {
      if (!probe->integrand(corners, m, probeValues)) return false;
      escapeRadiance = env.evalWithPdf(m, escapePdf);
      subtractProbe(escapeRadiance, powerHeuristic(pdf, share * escapePdf) / pdf);
      return true;
    };

    // BSDF sampling.
    double bu1, bu2, lobeU;
    double rouletteU;
    if (first) {
      bu1 = first[kBsdfAt];
      bu2 = first[kBsdfAt + 1];
      lobeU = first[kBsdfAt + 2];
      rouletteU = first[kRouletteAt];
    } else {
      sampler.next3D(bu1, bu2, lobeU);
      rouletteU = sampler.next1D();
    }
    auto bs = bsdf.sampleWithLayers(woLocal, bu1, bu2, lobeU, setSizes, layerParts);
    const bool continues = bs && bs->pdf > 0 && bs->wi.z > 0;
    if (probe) {
      if (continues) {
        escapeKnown = subtractBsdfDraw(ctx.toMap * frame.toWorld(bs->wi), bs->pdf);
      } else if (!bs) {
        // A draw below the surface ends the path, but it still estimates the control variate,
        // whose node lobes reach a little below the surface's horizon: without it the light
        // samples alone would cover that sliver, with rare and very large values at grazing
        // views.
        if (auto drawn = bsdf.drawnDirection(woLocal, bu1, bu2, lobeU); drawn && drawn->z <= 0) {
          const double drawnPdf = bsdf.drawnPdf(woLocal, *drawn);
          if (drawnPdf > 0) subtractBsdfDraw(ctx.toMap * frame.toWorld(*drawn), drawnPdf);
        }
      }
      addProbeTerm(ctx, probeTerm, out);
    }
    if (!continues) return;
    Vec3 wi = frame.toWorld(bs->wi);
    if (dot(wi, ng) <= 0) return;  // would leave through the geometric surface
    Rgb weight = bs->value * (bs->wi.z / bs->pdf);
    if (!isFinite(weight) || isBlack(weight)) return;
    if (!layerParts.empty()) layerRatios(ctx, parts, continuationRatio);
    beta *= weight;
    previousPdf = bs->pdf;
    previousShare = share;
    if (vertex + 1 >= settings.rouletteDepth) {
      double q = std::min(1.0, maxComponent(beta));
      if (rouletteU >= q) return;
      beta = beta / q;
    }
    ray = {origin, wi};
    leftObject = clearAbove;
  }
}

std::uint64_t pixelSeed(const FrameContext& ctx, int x, int y, int width) {
  char key[32];
  auto [end, ec] = std::to_chars(key, key + sizeof key, std::uint64_t(y) * width + x);
  return core::deriveSeed(ctx.frameSeed, std::string_view(key, std::size_t(end - key)));
}

std::uint32_t roundUpToPowerOfTwo(std::uint32_t x);

// Samples of the first pass: all of them without a noise target; otherwise minSpp rounded up
// to a power of two of at least kBlocks (so that every doubling round keeps each block a
// net), at most maxSpp.
std::uint32_t firstSamples(const RenderSettings& settings);

// Running sums of one pixel. Besides the plain sums, the samples are kept in consecutive
// blocks of equal power-of-two size b, aligned on multiples of b, so that each block is itself
// a (0, m, 2)-net of the pixel's Sobol stream, and the spread of the block means estimates the
// error of the stratified estimate honestly (the i.i.d. sample variance over-estimates it by
// about 2.4x in the interior of a hazy-gloss blob). A pixel's count is a power of two 16b
// (kBlocks blocks of b) or, on its way to the next, 20b, 24b or 28b (the first 16 blocks a net
// of 16b, the next 4 one of 4b, and so on: see nextCount); the next power of two merges pairs of
// blocks.
constexpr int kBlocks = 16;
constexpr int kStepBlocks = 4;
constexpr int kMaxBlocks = 2 * kBlocks - kStepBlocks;

// The number of blocks of `size` samples that `count` samples make when they are 16, 20, 24 or
// 28 whole blocks (a power-of-two count or a step towards the next); 0 otherwise.
int stepBlocks(std::uint32_t count, std::uint32_t size) {
  if (count % size != 0) return 0;
  const std::uint32_t k = count / size;
  return k >= kBlocks && k <= kMaxBlocks && k % kStepBlocks == 0 ? int(k) : 0;
}

// The same, when the blocks hold more than one sample each, so that the block estimate applies;
// 0 otherwise (the estimate is then the i.i.d. one).
int completeBlocks(std::uint32_t count, std::uint32_t size) {
  return size > 1 ? stepBlocks(count, size) : 0;
}

struct PixelAccumulator {
  double sum[3] = {0, 0, 0};
  double sumSq[3] = {0, 0, 0};
  double background[3] = {0, 0, 0};
  double hits = 0;
  double normal[3] = {0, 0, 0};
  double depth = 0;
  double layers[kMaxLayers][3] = {};
  double block[kMaxBlocks][3] = {};
  std::uint32_t blockHits[kMaxBlocks] = {};  // samples of each block that hit the object
  std::uint32_t blockSize = 1;            // samples per block
  std::uint32_t n = 0;
  // The coverage of the pixel's footprint from the camera rays of its samples 0 .. coverageN - 1
  // (traced alone, without their paths, beyond sample n), in blocks like the samples'.
  // In use when coverageN > n: see decoupled().
  std::uint32_t coverageN = 0;
  std::uint32_t coverageHits = 0;
  std::uint32_t coverageBlockHits[kMaxBlocks] = {};
  std::uint32_t coverageBlockSize = 1;

  double mean(int c) const { return sum[c] / n; }
  double sampleVariance(int c) const {
    if (n < 2) return 0;
    return std::max(0.0, (sumSq[c] - sum[c] * mean(c)) / (n - 1));
  }
  bool radianceVaries() const {
    return sampleVariance(0) > 0 || sampleVariance(1) > 0 || sampleVariance(2) > 0;
  }
  bool coverageVaries() const {
    return decoupled() ? coverageHits > 0 && coverageHits < coverageN : hits > 0 && hits < n;
  }
  // Whether the pixel's coverage comes from more camera rays than it has samples. Its value as
  // shown over a background U is then a(mean radiance of the hits) + (1 - a)U, with a the
  // coverage of all coverageN camera rays: the plain mean with the samples' own coverage
  // replaced by the better one (a control variate on coverage, whose coefficient is the
  // difference the coverage makes). Premultiplied, its radiance is a times the hits' mean.
  bool decoupled() const { return coverageN > n && hits > 0; }
  double coverage() const {
    return decoupled() ? double(coverageHits) / coverageN : n > 0 ? hits / n : 0.0;
  }
  // The factor that turns the plain sums' means into the pixel's values: 1 unless decoupled.
  double coverageScale() const { return decoupled() ? coverage() / (hits / n) : 1.0; }
  int blocksComplete() const { return completeBlocks(n, blockSize); }

  // Variance of the pixel mean: from the block means when every block is complete (and
  // holds more than one sample), else the i.i.d. estimate.
  double varianceOfMean(int c) const { return shownVarianceOfMean(c, 0.0); }

  // The same for the pixel as shown over a background of radiance `under` (in every channel):
  // each sample that missed the object counts as `under` instead of 0.
  double shownMean(int c, double under) const {
    if (decoupled()) return coverage() * sum[c] / hits + (1 - coverage()) * under;
    return (sum[c] + (n - hits) * under) / n;
  }
  // The variance of the pixel as shown, in two parts: that of its hits' shading and that of its
  // coverage (for a pixel with hits). To first order the error of the decoupled value is
  // a(mean of the hits - its expectation) + (mean of the hits - U)(a - coverage): the first
  // part from the samples' blocks of h_i(L_i - mean of the hits), scaled by a over the
  // samples' own coverage; the second from the blocks of the camera rays (the samples' own
  // when not decoupled).
  void splitVariance(int c, double under, double& shading, double& cover) const {
    const double own = hits / n, hitMean = sum[c] / hits;
    double v;
    if (const int k = blocksComplete()) {
      double ss = 0;
      for (int b = 0; b < k; ++b) {
        const double d = (block[b][c] - hitMean * blockHits[b]) / blockSize;
        ss += d * d;
      }
      v = ss / (k * (k - 1));
    } else {
      v = std::max(0.0, sumSq[c] - hits * hitMean * hitMean) / (double(n) * (n - 1));
    }
    const bool dec = decoupled();
    const double a = coverage();
    shading = (a / own) * (a / own) * v;
    const std::uint32_t* rayHits = dec ? coverageBlockHits : blockHits;
    const std::uint32_t size = dec ? coverageBlockSize : blockSize, count = dec ? coverageN : n;
    double va;
    if (const int k = completeBlocks(count, size)) {
      double ss = 0;
      for (int b = 0; b < k; ++b) {
        const double d = double(rayHits[b]) / size - a;
        ss += d * d;
      }
      va = ss / (k * (k - 1));
    } else {
      va = a * (1 - a) / (count - 1);
    }
    cover = (hitMean - under) * (hitMean - under) * va;
  }
  double shownVarianceOfMean(int c, double under) const {
    if (n < 2) return 0;
    if (decoupled()) {
      double shading, cover;
      splitVariance(c, under, shading, cover);
      return shading + cover;
    }
    const double m = shownMean(c, under);
    const int k = blocksComplete();
    if (!k) {
      const double misses = n - hits;
      const double sumV = sum[c] + misses * under, sumV2 = sumSq[c] + misses * under * under;
      return std::max(0.0, (sumV2 - sumV * m) / (n - 1)) / n;
    }
    double ss = 0;
    for (int b = 0; b < k; ++b) {
      const double d = (block[b][c] + double(blockSize - blockHits[b]) * under) / blockSize - m;
      ss += d * d;
    }
    return ss / (k * (k - 1));
  }
  // Standard error of the display value in 8-bit code values, the worst channel, of the pixel
  // as shown over a background of radiance `under` (0: over black).
  double noise(const DisplayTransform& display, double under) const {
    if (n < 2) return std::numeric_limits<double>::infinity();
    double worst = 0;
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, 255.0 * display.slope(shownMean(c, under)) *
                                  std::sqrt(shownVarianceOfMean(c, under)));
    return worst;
  }
  // Whether, in the worst channel as shown over `under`, the coverage's part of the variance
  // is worth more camera rays: it falls by at least half when their count doubles, at
  // kCameraRayCost of a sample each, against half the shading's part for doubling the samples.
  bool coverageWorthRays(const DisplayTransform& display, double under) const;
  // Before a count grows past kMaxBlocks blocks: pairs of blocks merge into the first half,
  // the rest empties for the new samples (or camera rays).
  static void mergeBlockHits(std::uint32_t* hitsOf) {
    for (int b = 0; b < kMaxBlocks / 2; ++b) hitsOf[b] = hitsOf[2 * b] + hitsOf[2 * b + 1];
    for (int b = kMaxBlocks / 2; b < kMaxBlocks; ++b) hitsOf[b] = 0;
  }
  void doubleCoverageBlocks() {
    mergeBlockHits(coverageBlockHits);
    coverageBlockSize *= 2;
  }
  void doubleBlocks() {
    for (int b = 0; b < kMaxBlocks / 2; ++b)
      for (int c = 0; c < 3; ++c) block[b][c] = block[2 * b][c] + block[2 * b + 1][c];
    for (int b = kMaxBlocks / 2; b < kMaxBlocks; ++b)
      for (int c = 0; c < 3; ++c) block[b][c] = 0;
    mergeBlockHits(blockHits);
    blockSize *= 2;
  }
};

static_assert(sizeof(PixelAccumulator) <= Renderer::kKeptSumsBytesPerPixel);

// What a camera ray traced alone costs, as a fraction of a whole sample (a study frame's
// samples against the coherent camera rays of bench/bench_render: about 0.1, with the
// sampler's filter pair).
constexpr double kCameraRayCost = 0.15;
// A pixel's coverage comes from at most this many camera rays per maxSpp.
constexpr std::uint32_t kMaxCoverageRaysPerSample = 16;

bool PixelAccumulator::coverageWorthRays(const DisplayTransform& display, double under) const {
  if (hits <= 0 || !coverageVaries()) return false;
  int worst = 0;
  double worstNoise = -1;
  for (int c = 0; c < 3; ++c) {
    const double v = display.slope(shownMean(c, under)) * std::sqrt(shownVarianceOfMean(c, under));
    if (v > worstNoise) {
      worstNoise = v;
      worst = c;
    }
  }
  double shading, cover;
  splitVariance(worst, under, shading, cover);
  const double rays = decoupled() ? coverageN : n;
  return cover / (kCameraRayCost * rays) > shading / n;
}

// Silhouette pixels take at least this many samples before their noise estimate is believed:
// those whose coverage varies (a few hits, possibly all at grazing angles, say little about
// the rest of the footprint), and those whose samples all agree while a neighbour's vary
// (every sample so far may have missed an object that covers a sliver of the footprint).
constexpr std::uint32_t kEdgeSpp = 256;

std::uint32_t roundUpToPowerOfTwo(std::uint32_t x) {
  std::uint32_t p = 1;
  while (p < x) p *= 2;
  return p;
}

std::uint32_t firstSamples(const RenderSettings& settings) {
  auto maxSpp = std::uint32_t(settings.maxSpp);
  if (settings.noiseTarget <= 0) return maxSpp;
  return std::min(maxSpp, roundUpToPowerOfTwo(
                              std::max<std::uint32_t>(kBlocks, std::uint32_t(settings.minSpp))));
}

// What the first pass learnt about a pixel.
enum PixelFlags : std::uint8_t { kRadianceVaries = 1, kCoverageVaries = 2 };

// The raster position of pixel (x, y)'s camera ray for pixel-filter pair (fx, fy).
void cameraRaster(const FrameContext& ctx, int x, int y, double fx, double fy, double& rasterX,
                  double& rasterY) {
  const RenderSettings& settings = *ctx.settings;
  double dx, dy;
  if (settings.filter == PixelFilter::Box) {
    dx = fx - 0.5;
    dy = fy - 0.5;
  } else {
    dx = sampleTent(fx, settings.filterRadius);
    dy = sampleTent(fy, settings.filterRadius);
  }
  rasterX = x + 0.5 + dx;
  rasterY = y + 0.5 + dy;
}

// Starts sample `index` of pixel (x, y): its pixel-filter pair, drawn first, gives the raster
// position of its camera ray.
void startCameraSample(const FrameContext& ctx, PixelSampler& sampler, int x, int y,
                       std::uint32_t index, double& rasterX, double& rasterY) {
  sampler.startSample(index);
  double fx, fy;
  sampler.next2D(fx, fy);
  cameraRaster(ctx, x, y, fx, fy, rasterX, rasterY);
}

// Traces the camera rays of pixel (x, y)'s samples from..to-1 alone, without their paths, in
// the packets the samples would trace them in; calls hit(index, found) for each, in order,
// until it returns false. A tenth of a sample's cost each.
template <typename HitFn>
void traceCameraRays(const FrameContext& ctx, int x, int y, int width, std::uint32_t from,
                     std::uint32_t to, std::uint64_t& rays, HitFn&& hit) {
  constexpr int kPacket = Geometry::kPacketRays;
  const Geometry& geometry = *ctx.geometry;
  PixelSampler sampler(pixelSeed(ctx, x, y, width), ctx.settings->sampler);
  Ray cameraRays[kPacket];
  double rasterX, rasterY;
  bool traced[kPacket], found[kPacket];
  SurfaceHit hits[kPacket];
  for (std::uint32_t n = from; n < to;) {
    const int count = int(std::min<std::uint32_t>(kPacket, to - n));
    bool any = false;
    for (int k = 0; k < count; ++k) {
      startCameraSample(ctx, sampler, x, y, n + std::uint32_t(k), rasterX, rasterY);
      cameraRays[k] = ctx.camera.generate(rasterX, rasterY);
      traced[k] = !geometry.cannotHit(cameraRays[k]);
      any |= traced[k];
      rays += traced[k];
    }
    if (any)
      geometry.intersectPacket({cameraRays, std::size_t(count)}, traced, hits, found);
    else
      std::fill(found, found + count, false);
    for (int k = 0; k < count; ++k)
      if (!hit(n + std::uint32_t(k), found[k])) return;
    n += std::uint32_t(count);
  }
}

// Whether the camera rays of pixel (x, y)'s samples from..to-1 all hit the object (hit true) or
// all miss it (hit false).
bool coverageUniform(const FrameContext& ctx, int x, int y, int width, std::uint32_t from,
                     std::uint32_t to, bool hit, std::uint64_t& rays) {
  bool uniform = true;
  traceCameraRays(ctx, x, y, width, from, to, rays, [&](std::uint32_t, bool found) {
    uniform = found == hit;
    return uniform;
  });
  return uniform;
}

// The first vertex's light samples of a packet's camera samples that hit the object (their
// indices first..first+count-1), drawn side by side (EnvironmentLight::sampleDirections): one
// alone spends most of its time waiting on its own chain of dependent steps. Whether tracePath
// will take the clear sides' share is foreseen from the hit, without the probe's facing test;
// where the guess is wrong tracePath draws the sample it needs itself, the same one. numbers
// holds kFirstNumbers for each sample.
void drawFirstLights(const FrameContext& ctx, std::uint32_t first, int count, const Ray* cameraRays,
                     const bool* found, const SurfaceHit* hits, const double* numbers,
                     FirstLight* lights) {
  constexpr int kPacket = Geometry::kPacketRays;
  double u1[kPacket], u2[kPacket];
  int which[kPacket];
  int n = 0;
  for (int k = 0; k < count; ++k) {
    if (!found[k]) continue;
    FirstLight& drawn = lights[k];
    drawn.input = -1;
    drawn.ok = false;
    const bool front = dot(hits[k].geometricNormal, -cameraRays[k].dir) >= 0;
    const double share =
        lightShare(ctx, ctx.probe != nullptr, Geometry::leavesObject(hits[k], front),
                   first + std::uint32_t(k));
    const double* light = numbers + k * kFirstNumbers + kLightAt;
    double u = light[0];
    if (!drawsLightSample(share, u)) continue;
    drawn.input = u;
    u1[n] = u;
    u2[n] = light[1];
    which[n++] = k;
  }
  EnvironmentLight::DirectionSample samples[kPacket];
  bool ok[kPacket];
  ctx.environment->sampleDirections(u1, u2, std::size_t(n), samples, ok);
  for (int i = 0; i < n; ++i) {
    lights[which[i]].ok = ok[i];
    lights[which[i]].sample = samples[i];
  }
}

// Pixel (x, y)'s samples from index acc.n up to `target`, in packets of camera rays: the
// first-vertex numbers of a packet's samples are drawn together (kFirstSlots), its camera rays
// traced together and the light samples of those that hit drawn together, then each sample's
// path continues where its stream left off, so every sample draws the numbers it would draw
// alone (and finds the same hits, but for the last bit of rare ones: see
// Geometry::intersectPacket).
void samplePixel(const FrameContext& ctx, PixelSampler& sampler, int x, int y,
                 PixelAccumulator& acc, std::uint32_t target, std::uint64_t& rays) {
  constexpr int kPacket = Geometry::kPacketRays;
  const Geometry& geometry = *ctx.geometry;
  PathSample s;
  PathScratch scratch;
  Ray cameraRays[kPacket];
  double rasterX[kPacket], rasterY[kPacket];
  bool traced[kPacket], found[kPacket];
  SurfaceHit hits[kPacket];
  PixelSampler::Position positions[kPacket];
  double numbers[kPacket * kFirstNumbers];
  FirstLight lights[kPacket];
  while (acc.n < target) {
    const int count = int(std::min<std::uint32_t>(kPacket, target - acc.n));
    sampler.drawLeadingSlots(acc.n, count, kFirstSlots, numbers, positions);
    for (int k = 0; k < count; ++k) {
      const double* filter = numbers + k * kFirstNumbers + kFilterAt;
      cameraRaster(ctx, x, y, filter[0], filter[1], rasterX[k], rasterY[k]);
      cameraRays[k] = ctx.camera.generate(rasterX[k], rasterY[k]);
      traced[k] = !geometry.cannotHit(cameraRays[k]);
    }
    geometry.intersectPacket({cameraRays, std::size_t(count)}, traced, hits, found);
    if (ctx.environment->canSample())
      drawFirstLights(ctx, acc.n, count, cameraRays, found, hits, numbers, lights);
    for (int k = 0; k < count; ++k, ++acc.n) {
      sampler.resume(positions[k]);
      s.radiance = s.background = Rgb{};
      s.hit = false;
      s.rays = 0;
      for (int l = 0; l < ctx.layerCount; ++l) s.layers[l] = Rgb{};
      tracePath(
          ctx, sampler, acc.n, rasterX[k], rasterY[k],
          {cameraRays[k], traced[k], found[k] ? &hits[k] : nullptr, numbers + k * kFirstNumbers,
           found[k] && ctx.environment->canSample() ? &lights[k] : nullptr},
          s, scratch);
      rays += s.rays;
      auto b = std::min<std::uint32_t>(kMaxBlocks - 1, acc.n / acc.blockSize);
      for (int c = 0; c < 3; ++c) {
        double r = s.radiance[c];
        acc.sum[c] += r;
        acc.sumSq[c] += r * r;
        acc.block[b][c] += r;
        acc.background[c] += s.background[c];
      }
      if (s.hit) {
        acc.hits += 1;
        acc.blockHits[b] += 1;
        for (int c = 0; c < 3; ++c) acc.normal[c] += s.normal[c];
        acc.depth += s.depth;
      }
      for (int l = 0; l < ctx.layerCount; ++l)
        for (int c = 0; c < 3; ++c) acc.layers[l][c] += s.layers[l][c];
    }
  }
}

// Doubles the camera rays a pixel's coverage comes from (from its samples' own, the first time),
// tracing the new ones alone.
void extendCoverage(const FrameContext& ctx, int x, int y, int width, PixelAccumulator& acc,
                    std::uint64_t& rays) {
  if (acc.coverageN <= acc.n) {
    acc.coverageN = acc.n;
    acc.coverageHits = std::uint32_t(acc.hits);
    acc.coverageBlockSize = acc.blockSize;
    std::copy(acc.blockHits, acc.blockHits + kMaxBlocks, acc.coverageBlockHits);
  }
  const std::uint32_t from = acc.coverageN, to = 2 * from;
  while (to > kMaxBlocks * acc.coverageBlockSize) acc.doubleCoverageBlocks();
  traceCameraRays(ctx, x, y, width, from, to, rays, [&](std::uint32_t i, bool found) {
    if (found) {
      acc.coverageHits += 1;
      acc.coverageBlockHits[std::min<std::uint32_t>(kMaxBlocks - 1, i / acc.coverageBlockSize)] +=
          1;
    }
    return true;
  });
  acc.coverageN = to;
}

void writePixel(const FrameContext& ctx, int x, int y, Film& film, const PixelAccumulator& acc,
                double noise) {
  std::size_t p = std::size_t(y) * film.width + x;
  // 1 / n, or for a decoupled pixel its coverage over that of its samples, divided by n.
  const double inv = acc.coverageScale() / acc.n;
  for (int c = 0; c < 3; ++c) film.rgb[3 * p + c] = float(acc.sum[c] * inv);
  film.alpha[p] = float(acc.decoupled() ? acc.coverage() : acc.hits * (1.0 / acc.n));
  film.spp[p] = acc.n;
  film.noise[p] = float(std::isfinite(noise) ? noise : 0.0);
  if (!film.variance.empty())
    for (int c = 0; c < 3; ++c) film.variance[3 * p + c] = float(acc.varianceOfMean(c));
  if (!film.normal.empty() && acc.hits > 0) {
    Vec3 nrm{acc.normal[0], acc.normal[1], acc.normal[2]};
    double len = length(nrm);
    if (len > 0) nrm = nrm / len;
    film.normal[3 * p + 0] = float(nrm.x);
    film.normal[3 * p + 1] = float(nrm.y);
    film.normal[3 * p + 2] = float(nrm.z);
  }
  if (!film.depth.empty() && acc.hits > 0) film.depth[p] = float(acc.depth / acc.hits);
  for (int k = 0; k < ctx.layerCount; ++k)
    for (int c = 0; c < 3; ++c) film.layers[k].rgb[3 * p + c] = float(acc.layers[k][c] * inv);
  if (ctx.backgroundLayer)
    for (int c = 0; c < 3; ++c)
      film.layers[ctx.layerCount].rgb[3 * p + c] = float(acc.background[c] * inv);
}

// Whether a pixel with this noise, count and variation takes more samples. neighbours: the
// PixelFlags of its eight neighbours' first passes, or-ed together. A silhouette pixel takes at
// least kEdgeSpp: one whose coverage varies; one whose samples all agree while a neighbour's
// do not; and one next to a pixel whose coverage varies (its samples may all have hit where
// the object covers most but not all of its footprint, and a control variate can make their
// shading agree to within the target after the first pass).
bool needsMoreSamples(const RenderSettings& settings, double noise, std::uint32_t n,
                      bool radianceVaries, bool coverageVaries, std::uint8_t neighbours) {
  const auto maxSpp = std::uint32_t(settings.maxSpp);
  if (n >= maxSpp) return false;
  if (noise > settings.noiseTarget) return true;
  const bool edge = coverageVaries || (neighbours & kCoverageVaries) ||
                    (neighbours != 0 && !radianceVaries);
  return edge && n < std::min(kEdgeSpp, maxSpp);
}

// The count a pixel that needs more samples goes on to. A pixel of 16b samples (kBlocks blocks
// of b) goes on to 32b, the next power of two, in steps of 4b: where only its noise holds it
// back (not the edge's floor), to the first step at which the noise it has predicts the target
// (the variance of the block estimate's mean falls as the number of blocks grows), and from
// there a step at a time. Doubling alone ends past the count a pixel needs by 1.44 on average
// where needs spread evenly in log count (more in practice: docs/renderer.md); the steps end
// nearer, and a pixel that misses the target at a step continues to the same 32b it would have
// taken. Silhouette pixels keep doubling (below).
std::uint32_t nextCount(const RenderSettings& settings, const PixelAccumulator& acc, double noise,
                        std::uint8_t neighbours) {
  const auto maxSpp = std::uint32_t(settings.maxSpp);
  const std::uint32_t n = acc.n, b = acc.blockSize;
  // Counts other than 16b..28b in steps of 4b are maxSpp (or below the first pass's 16).
  if (!stepBlocks(n, b)) return std::min(2 * n, maxSpp);
  const std::uint32_t doubled = std::min(2 * kBlocks * b, maxSpp);
  // The edge's floor: straight on to it. Pixels whose coverage varies keep doubling: at the
  // silhouettes of hazy materials the estimate is not reliable enough to be looked at more often
  // (docs/renderer.md, "How honest it is on the study's frames").
  if (acc.coverageVaries() ||
      needsMoreSamples(settings, 0.0, n, acc.radianceVaries(), acc.coverageVaries(), neighbours))
    return doubled;
  const double t = settings.noiseTarget;
  const double need = double(n) * (noise * noise) / (t * t);
  for (std::uint32_t step = n + kStepBlocks * b; step < 2 * kBlocks * b && step < maxSpp;
       step += kStepBlocks * b)
    if (double(step) >= need) return step;
  return doubled;
}

// Whether every sample of pixel (x, y), wherever the filter puts it, is a camera ray that
// Geometry::cannotHit rules out, with nothing behind the object to see: the pixel's samples
// would all be zero, and it is written without drawing them (to the same bytes).
bool pixelSeesNothing(const FrameContext& ctx, int x, int y) {
  const RenderSettings& settings = *ctx.settings;
  if (settings.background != Background::Transparent) return false;
  const double reach = settings.filter == PixelFilter::Box ? 0.5 : settings.filterRadius;
  return ctx.camera.rectangleMissesSphere(x + 0.5 - reach, x + 0.5 + reach, y + 0.5 - reach,
                                          y + 0.5 + reach, ctx.geometry->boundRadius());
}

// The first pass: every pixel's first samples (all of them without a noise target).
// Returns PixelFlags, which the pixel's and its neighbours' second pass look at. A pixel that
// will take more samples whatever its neighbours found keeps its sums in `kept`, so that the
// second pass continues them rather than tracing the first samples again.
std::uint8_t firstPassPixel(const FrameContext& ctx, int x, int y, Film& film,
                            std::unique_ptr<PixelAccumulator>& kept,
                            std::atomic<std::int64_t>& keepLeft, std::uint64_t& rays) {
  const RenderSettings& settings = *ctx.settings;
  PixelSampler sampler(pixelSeed(ctx, x, y, film.width), settings.sampler);
  PixelAccumulator acc;
  std::uint32_t first = firstSamples(settings);
  acc.blockSize = std::max<std::uint32_t>(1, first / kBlocks);
  if (pixelSeesNothing(ctx, x, y))
    acc.n = first;  // zeros, as drawing them would give
  else
    samplePixel(ctx, sampler, x, y, acc, first, rays);
  const double noise = acc.noise(settings.display, ctx.shownUnder);
  writePixel(ctx, x, y, film, acc, noise);
  if (settings.noiseTarget > 0 &&
      needsMoreSamples(settings, noise, acc.n, acc.radianceVaries(), acc.coverageVaries(), 0) &&
      keepLeft.fetch_sub(1, std::memory_order_relaxed) > 0)
    kept = std::make_unique<PixelAccumulator>(acc);
  return std::uint8_t((acc.radianceVaries() ? kRadianceVaries : 0) |
                      (acc.coverageVaries() ? kCoverageVaries : 0));
}

// The second pass: a pixel that needs more samples continues from its first pass's sums (kept)
// or, where the first pass did not keep them (a pixel that continues only because a
// neighbour's samples varied), starts again from its first sample (its stream is
// deterministic, so the first pass's samples come out the same); then it doubles its count
// until the noise target is met, or maxSpp. Either way the pixel's sums are the same, to the
// bit.
void secondPassPixel(const FrameContext& ctx, int x, int y, Film& film, std::uint8_t flags,
                     std::uint8_t neighbours, std::unique_ptr<PixelAccumulator> kept,
                     std::uint64_t& rays) {
  const RenderSettings& settings = *ctx.settings;
  auto maxSpp = std::uint32_t(settings.maxSpp);
  std::size_t p = std::size_t(y) * film.width + x;
  std::uint32_t first = firstSamples(settings);
  // A pixel that would go on only for the edge rule's sake because of its neighbours (its own
  // coverage does not vary and its noise meets the target) first traces the camera rays of the
  // samples it would take up to kEdgeSpp. If they all hit, or all miss, as its samples so far
  // did, the silhouette crosses no more than about 1/kEdgeSpp of its footprint, which is what
  // those samples would have found out at many times the cost: it is no edge pixel.
  bool coverageChecked = false;
  auto needsMore = [&](double noise, std::uint32_t n, bool radianceVaries, bool coverageVaries,
                       bool hit) {
    if (!needsMoreSamples(settings, noise, n, radianceVaries, coverageVaries, neighbours))
      return false;
    if (neighbours == 0 || coverageVaries || coverageChecked ||
        needsMoreSamples(settings, noise, n, radianceVaries, coverageVaries, 0))
      return true;
    coverageChecked = true;
    const std::uint32_t edgeSpp = std::min(kEdgeSpp, maxSpp);
    if (!coverageUniform(ctx, x, y, film.width, n, edgeSpp, hit, rays)) return true;
    neighbours = 0;
    return false;
  };
  // Decide from what the first pass found, without tracing its samples again.
  if (!needsMore(film.noise[p], first, flags & kRadianceVaries, flags & kCoverageVaries,
                 film.alpha[p] > 0))
    return;
  if (pixelSeesNothing(ctx, x, y)) {
    // Its samples stay zero: it takes the count they would have taken.
    PixelAccumulator acc;
    acc.n = first;
    while (needsMore(0.0, acc.n, false, false, false)) acc.n = std::min(2 * acc.n, maxSpp);
    writePixel(ctx, x, y, film, acc, acc.noise(settings.display, ctx.shownUnder));
    return;
  }
  PixelSampler sampler(pixelSeed(ctx, x, y, film.width), settings.sampler);
  PixelAccumulator fresh;
  PixelAccumulator& acc = kept ? *kept : fresh;
  if (!kept) {
    acc.blockSize = std::max<std::uint32_t>(1, first / kBlocks);
    samplePixel(ctx, sampler, x, y, acc, first, rays);
  }
  double noise = acc.noise(settings.display, ctx.shownUnder);
  // Over a transparent background, a silhouette pixel that has taken the edge's samples and
  // still misses the target lowers the noise of its coverage with camera rays alone while
  // that is the cheaper way (PixelAccumulator::decoupled, coverageWorthRays).
  const bool decouple = settings.background == Background::Transparent;
  const std::uint32_t edgeSpp = std::min(kEdgeSpp, maxSpp);
  const std::uint32_t maxRays = kMaxCoverageRaysPerSample * maxSpp;
  for (;;) {
    if (decouple && noise > settings.noiseTarget && acc.n >= edgeSpp &&
        std::max(acc.coverageN, acc.n) < maxRays &&
        acc.coverageWorthRays(settings.display, ctx.shownUnder)) {
      extendCoverage(ctx, x, y, film.width, acc, rays);
      noise = acc.noise(settings.display, ctx.shownUnder);
      continue;
    }
    if (!needsMore(noise, acc.n, acc.radianceVaries(), acc.coverageVaries(), acc.hits > 0)) break;
    const std::uint32_t next = nextCount(settings, acc, noise, neighbours);
    while (acc.decoupled() && acc.coverageN < next)
      extendCoverage(ctx, x, y, film.width, acc, rays);
    while (next > kMaxBlocks * acc.blockSize) acc.doubleBlocks();
    samplePixel(ctx, sampler, x, y, acc, next, rays);
    noise = acc.noise(settings.display, ctx.shownUnder);
  }
  writePixel(ctx, x, y, film, acc, noise);
}

}  // namespace

void validateSettings(const RenderSettings& s) {
  auto bad = [](const char* field, const std::string& what) {
    throw core::Error("renderer.bad-setting", fmt::format("render setting '{}' {}", field, what));
  };
  if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384)
    bad("size", fmt::format("{}x{} is outside 1..16384", s.width, s.height));
  if (s.minSpp < 1) bad("minSpp", "must be at least 1");
  if (s.maxSpp < 1 || s.maxSpp > (1 << 24)) bad("maxSpp", "must be in 1..16777216");
  if (s.maxDepth < 1 || s.maxDepth > 64) bad("maxDepth", "must be in 1..64");
  if (s.rouletteDepth < 1) bad("rouletteDepth", "must be at least 1");
  if (!std::isfinite(s.noiseTarget)) bad("noiseTarget", "must be finite");
  if (!(s.shownOver >= 0 && s.shownOver <= 1)) bad("shownOver", "must be in [0, 1]");
  if (!(s.display.exposure > 0) || !std::isfinite(s.display.exposure))
    bad("exposure", "must be finite and > 0");
  if (s.filter == PixelFilter::Tent && !(s.filterRadius > 0 && s.filterRadius <= 4))
    bad("filterRadius", "must be in (0, 4] pixels");
  if (s.threads < 0) bad("threads", "must be >= 0");
  if (s.tileSize < 1) bad("tileSize", "must be >= 1");
}

int poseFrame(const Animation& animation, int frame) {
  const auto* rock = std::get_if<RockAnimation>(&animation);
  if (!rock || rock->frames % 2 != 0 || frame < 0 || frame >= rock->frames) return frame;
  const int n = rock->frames, mirror = ((n / 2 - frame) % n + n) % n;
  return std::min(frame, mirror);
}

double animationAngleDeg(const Animation& animation, int frame) {
  frame = poseFrame(animation, frame);  // one pose, one angle, to the bit
  return std::visit(
      [frame](const auto& a) -> double {
        using T = std::decay_t<decltype(a)>;
        if constexpr (std::is_same_v<T, RockAnimation>)
          return a.amplitudeDeg * std::sin(2 * core::kPi * frame / double(std::max(1, a.frames)));
        else if constexpr (std::is_same_v<T, TurntableAnimation>)
          return 360.0 * frame / double(std::max(1, a.frames));
        else
          return 0.0;
      },
      animation);
}

int animationFrameCount(const Animation& animation) {
  return std::visit(
      [](const auto& a) -> int {
        using T = std::decay_t<decltype(a)>;
        if constexpr (std::is_same_v<T, StillAnimation>)
          return 1;
        else
          return a.frames;
      },
      animation);
}

Renderer::Renderer(const Scene& scene) : m_scene(scene) {
  if (!m_scene.material)
    throw core::Error("renderer.bad-scene", "the scene has no material", {},
                      "set Scene::material to a materials::Bsdf");
  auto sets = m_scene.material->layerSets();
  int total = 0;
  for (const auto& s : sets) total += int(s.size());
  if (total > kMaxLayers - 1)
    throw core::Error(
        "renderer.bad-scene",
        fmt::format("the material has {} layers; at most {} are supported", total, kMaxLayers - 1));
  if (int n = animationFrameCount(m_scene.animation); n < 1)
    throw core::Error("renderer.bad-scene",
                      fmt::format("an animation needs at least one frame, not {}", n));
  m_geometry = sharedGeometry(m_scene.shape, m_scene.pose);
  m_environment = sharedEnvironment(m_scene.lighting);
  m_environmentRotationDeg =
      std::visit([](const auto& light) { return light.rotationDeg; }, m_scene.lighting);
}

bool Renderer::usesProbeTable(const RenderSettings& settings) const {
  if (settings.probeTable == ProbeTable::Off) return false;
  if (!m_scene.material->wardLobes() || m_scene.camera.projection != Projection::Orthographic ||
      !m_environment->canSample() ||
      dynamic_cast<const materials::SpatialBsdf*>(m_scene.material.get()))
    return false;
  return settingsCallForProbeTable(settings);
}

bool Renderer::settingsCallForProbeTable(const RenderSettings& settings) {
  if (settings.probeTable != ProbeTable::Auto) return settings.probeTable == ProbeTable::On;
  return double(settings.width) * settings.height * firstSamples(settings) >=
         double(kAutoProbeTableSamples);
}

const ProbeReflection* Renderer::probeTable(const RenderSettings& settings) const {
  if (!usesProbeTable(settings)) return nullptr;
  std::lock_guard lock(*m_probeTableMutex);
  if (!m_probeTable) {
    // The view direction in the probe's frame is the same for every frame: the object turns,
    // the camera and the probe stay.
    CameraModel camera(m_scene.camera, settings.width, settings.height);
    Vec3 wo = rotationY(m_environmentRotationDeg).transposed() * (-camera.forward());
    m_probeTable =
        std::make_unique<ProbeReflection>(*m_environment, wo, *m_scene.material->wardLobes());
  }
  return m_probeTable.get();
}

void Renderer::prepareFor(const RenderSettings& settings) const {
  probeTable(settings);
  // Skipping the rays that leave the object's convex hull pays once a frame's first pass
  // traces at least 32 camera samples per triangle; small frames (the set's exposure renders)
  // do without the set-up.
  if (framesUseClearSides(settings)) m_geometry->prepareClearSides();
}

bool Renderer::framesUseClearSides(const RenderSettings& settings) const {
  return double(settings.width) * settings.height * firstSamples(settings) >=
         32.0 * double(m_geometry->triangleCount());
}

Film Renderer::renderFrame(int frameIndex, const RenderSettings& settings) const {
  validateSettings(settings);
  auto start = std::chrono::steady_clock::now();

  // Object-space tracing: the object turns by the animation, so rays and lighting turn back.
  // Frames of one pose are rendered as the first of them, with its angle and its noise.
  frameIndex = poseFrame(m_scene.animation, frameIndex);
  Mat3 objectToWorld = rotationY(animationAngleDeg(m_scene.animation, frameIndex));
  Mat3 worldToObject = objectToWorld.transposed();
  Mat3 toMap = rotationY(m_environmentRotationDeg).transposed() * objectToWorld;
  FrameContext ctx{m_geometry.get(),
                   m_environment.get(),
                   m_scene.material.get(),
                   &settings,
                   CameraModel(m_scene.camera, settings.width, settings.height, worldToObject),
                   toMap,
                   toMap.transposed(),
                   {},
                   0,
                   false,
                   core::deriveSeed(settings.seed, fmt::format("renderer/frame/{}", frameIndex))};
  if (settings.background == Background::Transparent)
    ctx.shownUnder = settings.display.inverse(settings.shownOver);
  prepareFor(settings);
  SurfaceParametrization surface(m_scene.shape, m_scene.pose);
  ctx.spatial = dynamic_cast<const materials::SpatialBsdf*>(m_scene.material.get());
  if (ctx.spatial) ctx.surface = &surface;

  Film film;
  film.width = settings.width;
  film.height = settings.height;
  std::size_t pixels = std::size_t(film.width) * film.height;
  film.rgb.assign(3 * pixels, 0.0f);
  film.alpha.assign(pixels, 0.0f);
  film.spp.assign(pixels, 0);
  film.noise.assign(pixels, 0.0f);
  if (settings.outputs.variance) film.variance.assign(3 * pixels, 0.0f);
  if (settings.outputs.normal) film.normal.assign(3 * pixels, 0.0f);
  if (settings.outputs.depth) film.depth.assign(pixels, 0.0f);
  if (settings.outputs.layers) {
    ctx.layerSets = m_scene.material->layerSets();
    for (const auto& set : ctx.layerSets)
      for (const auto& name : set) film.layers.push_back({name, std::vector<float>(3 * pixels)});
    ctx.layerCount = int(film.layers.size());
    for (const auto& set : ctx.layerSets) ctx.layerSetSizes[ctx.layerSetCount++] = int(set.size());
    film.layerSets = ctx.layerSets;
    if (ctx.layerCount > 0 && settings.background == Background::Environment) {
      ctx.backgroundLayer = true;
      film.layers.push_back({"background", std::vector<float>(3 * pixels)});
    }
  }

  ctx.probe = probeTable(settings);
  // Only an adaptive frame's first pass: with a studio probe's lamps, a pixel that needs many
  // samples is noisier with the share in all of them (in a test frame, 142 pixels at the 1024
  // cap missed the target instead of 20), and a fixed sample count has no later samples.
  if (ctx.probe && framesUseClearSides(settings) && settings.noiseTarget > 0)
    ctx.lightShareSamples = firstSamples(settings);
  if (ctx.probe) {
    const materials::WardLobes& lobes = ctx.probe->lobes();
    for (int l = 0; l < ctx.probe->lobeCount(); ++l) {
      ctx.probeBeauty.add(l, lobes.beauty[std::size_t(l)] * lobes.k[std::size_t(l)]);
      for (int q = 0; q < ctx.layerCount; ++q)
        ctx.probeLayers[q].add(
            l, lobes.layers[std::size_t(q)][std::size_t(l)] * lobes.k[std::size_t(l)]);
    }
    APPARATUS_CHECK(ctx.layerCount == 0 || lobes.layers.size() == std::size_t(ctx.layerCount));
  }

  // Two passes over tiles: first every pixel takes its first samples; then each pixel that
  // needs more continues, knowing whether its neighbours' first samples varied. A pixel's
  // result depends only on its own sample stream and its neighbours' first pass, never on
  // the order in which tiles run.
  std::vector<std::uint8_t> flags(pixels, 0);
  std::vector<std::unique_ptr<PixelAccumulator>> kept(pixels);  // first-pass sums to continue
  // Which pixels keep theirs depends on the order tiles run in, but not what they write.
  std::atomic<std::int64_t> keepLeft{
      std::int64_t(Renderer::kKeptSumsBytes / sizeof(PixelAccumulator))};
  bool adaptive = settings.noiseTarget > 0;
  int tile = settings.tileSize;
  int tilesX = (film.width + tile - 1) / tile, tilesY = (film.height + tile - 1) / tile;
  int tiles = tilesX * tilesY;
  std::atomic<std::uint64_t> rays{0};
  std::unique_ptr<core::Progress> progress;
  if (!settings.progressLabel.empty())
    progress = std::make_unique<core::Progress>(settings.progressLabel,
                                                (adaptive ? 2 : 1) * std::int64_t(tiles), "tiles");
  auto forEachTile = [&](auto&& pixelFn) {
    return [&, pixelFn](const tbb::blocked_range<int>& range) {
      for (int t = range.begin(); t != range.end(); ++t) {
        int x0 = (t % tilesX) * tile, y0 = (t / tilesX) * tile;
        std::uint64_t tileRays = 0;
        for (int y = y0; y < std::min(y0 + tile, film.height); ++y)
          for (int x = x0; x < std::min(x0 + tile, film.width); ++x) pixelFn(x, y, tileRays);
        rays += tileRays;
        if (progress) progress->advance();
      }
    };
  };
  auto firstPass = forEachTile([&](int x, int y, std::uint64_t& tileRays) {
    const std::size_t p = std::size_t(y) * film.width + x;
    flags[p] = firstPassPixel(ctx, x, y, film, kept[p], keepLeft, tileRays);
  });
  auto secondPass = forEachTile([&](int x, int y, std::uint64_t& tileRays) {
    std::uint8_t neighbours = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        int qx = x + dx, qy = y + dy;
        if ((dx || dy) && qx >= 0 && qy >= 0 && qx < film.width && qy < film.height)
          neighbours |= flags[std::size_t(qy) * film.width + qx];
      }
    std::size_t p = std::size_t(y) * film.width + x;
    secondPassPixel(ctx, x, y, film, flags[p], neighbours, std::move(kept[p]), tileRays);
  });
  int threads = settings.threads > 0 ? settings.threads : tbb::task_arena::automatic;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), firstPass, tbb::simple_partitioner());
    if (adaptive)
      tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), secondPass,
                        tbb::simple_partitioner());
  });
  if (progress) progress->finish();

  RenderStats& st = film.stats;
  st.sppMin = std::numeric_limits<int>::max();
  double noiseSum = 0;
  std::size_t converged = 0;
  for (std::size_t p = 0; p < pixels; ++p) {
    st.samples += film.spp[p];
    if (pixelSeesNothing(ctx, int(p % std::size_t(film.width)), int(p / std::size_t(film.width))))
      st.samplesSkipped += film.spp[p];
    st.sppMin = std::min(st.sppMin, int(film.spp[p]));
    st.sppMax = std::max(st.sppMax, int(film.spp[p]));
    noiseSum += film.noise[p];
    st.noiseMax = std::max(st.noiseMax, double(film.noise[p]));
    converged += settings.noiseTarget > 0 && film.noise[p] <= settings.noiseTarget;
  }
  st.sppMean = double(st.samples) / double(pixels);
  st.noiseMean = noiseSum / double(pixels);
  st.convergedFraction = double(converged) / double(pixels);
  st.rays = rays.load();
  st.clampedProbePixels = m_environment->clampedPixels();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return film;
}

Film render(const Scene& scene, const RenderSettings& settings) {
  return Renderer(scene).renderFrame(scene.frame, settings);
}

}  // namespace apparatus::renderer
