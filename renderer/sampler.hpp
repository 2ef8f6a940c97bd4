// Per-pixel sample streams: Owen-scrambled, shuffled 2D Sobol points (Burley 2020, "Practical
// Hash-based Owen Scrambling"), or independent PCG32 numbers.
//
// Every pixel has its own 64-bit seed (core::deriveSeed of the render seed, the frame and the
// pixel), so its samples do not depend on which thread renders it or in which order. Each
// sample index i draws dimension pairs d = 0, 1, 2, ...: pair d is the i-th point of the
// first two Sobol dimensions, with its index shuffled and both coordinates nested-uniform
// scrambled by hashes of (seed, d). Any power-of-two prefix of a pixel's samples is then a
// (0, m, 2)-net in every pair, and different pairs are decorrelated ("padding"). Pairs beyond
// kMaxSobolPairs fall back to PCG32. Triples (next3D) take one slot like a pair.
#pragma once

#include "core/rng.hpp"
#include "renderer/cpu_features.hpp"

#include <cstdint>
#include <span>

namespace apparatus::renderer {

enum class SamplerKind { Sobol, Independent };

// The 32 bits of x in reverse order (a building block, exposed for tests).
inline std::uint32_t reverseBits(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

class PixelSampler {
 public:
  static constexpr std::uint32_t kMaxSobolPairs = 64;

  // cppcheck-suppress uninitMemberVar ; m_slots is written as slots are hashed (m_slotsHashed)
  PixelSampler(std::uint64_t pixelSeed, SamplerKind kind) : m_seed(pixelSeed), m_kind(kind) {}

  void startSample(std::uint32_t index) {
    m_index = index;
    m_reversedIndex = reverseBits(index);
    m_dimension = 0;
    m_rngSeeded = false;
  }
  // Where the current sample's stream stands. resume() continues it later with the numbers one
  // uninterrupted pass would have drawn: the integrator draws the pixel-filter pairs of a whole
  // packet of camera rays before it traces any of their paths.
  struct Position {
    std::uint32_t index = 0, dimension = 0;
    core::Pcg32 rng;
    bool rngSeeded = false;
  };
  Position position() const { return {m_index, m_dimension, m_rng, m_rngSeeded}; }
  void resume(const Position& p) {
    m_index = p.index;
    m_reversedIndex = reverseBits(p.index);
    m_dimension = p.dimension;
    m_rng = p.rng;
    m_rngSeeded = p.rngSeeded;
  }

  // Next pair of the current sample, both in [0, 1).
  void next2D(double& u1, double& u2);
  // Next triple of the current sample: the first three Sobol dimensions of one shuffled
  // index, each Owen-scrambled. A BSDF that picks a lobe with u3 then still gets a well
  // stratified subset of (u1, u2) for each lobe, which padded pairs would not give it.
  void next3D(double& u1, double& u2, double& u3);
  // The first number of what next2D would return (the slot is used up the same way).
  double next1D();

  // The first slots of samples first..first+count-1, drawn together: for each sample in turn,
  // the numbers next2D (Pair), next3D (Triple) or next1D (Single) would draw for slots 0, 1, ...
  // in the order of `shapes` (2, 3 or 1 numbers each), written one sample after another to out;
  // after[k] is where sample first + k's stream then stands. The same bits as drawing them one
  // at a time; Sobol slots are computed for eight samples side by side where the processor
  // has AVX2.
  enum class SlotShape { Pair, Triple, Single };
  static constexpr int numbersIn(std::span<const SlotShape> shapes) {
    int n = 0;
    for (SlotShape shape : shapes)
      n += shape == SlotShape::Pair ? 2 : shape == SlotShape::Triple ? 3 : 1;
    return n;
  }
  void drawLeadingSlots(std::uint32_t first, int count, std::span<const SlotShape> shapes,
                        double* out, Position* after, SimdLanes lanes = SimdLanes::Auto);

 private:
  // The scrambling seeds of slot d depend only on the pixel's seed and d, not on the sample:
  // they are hashed once per pixel, when a sample first reaches slot d.
  struct SlotSeeds {
    std::uint64_t h, h2;  // filled before first use
  };
  const SlotSeeds& slotSeeds(std::uint32_t d);
  // The PCG32 stream of the current sample, for the independent sampler and for slots beyond
  // kMaxSobolPairs; seeded on first use, since most samples never need it.
  core::Pcg32& rng() {
    if (!m_rngSeeded) {
      m_rng.seedWith(m_seed, m_index);
      m_rngSeeded = true;
    }
    return m_rng;
  }

  std::uint64_t m_seed;
  SamplerKind m_kind;
  std::uint32_t m_index = 0;
  std::uint32_t m_reversedIndex = 0;  // reverseBits(m_index), which every slot starts from
  std::uint32_t m_dimension = 0;
  core::Pcg32 m_rng;
  bool m_rngSeeded = false;
  std::uint32_t m_slotsHashed = 0;
  SlotSeeds m_slots[kMaxSobolPairs];
};

// Building blocks, exposed for tests.
// Nested uniform (Owen) scrambling of the bits of x, most significant first.
std::uint32_t owenScramble(std::uint32_t x, std::uint32_t seed);
// Second Sobol dimension (the first is reverseBits(index)).
std::uint32_t sobolSecond(std::uint32_t index);
// Third Sobol dimension (primitive polynomial x^2 + x + 1, initial numbers 1, 3).
std::uint32_t sobolThird(std::uint32_t index);

}  // namespace apparatus::renderer
