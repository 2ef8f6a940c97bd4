#include "renderer/sampler.hpp"

namespace apparatus::renderer {
namespace {

// Approximates a random Owen scramble on reversed bits: each bit is changed only by the bits
// below it (Laine and Karras 2011; constants from Vegdahl's improved hash, 2021).
std::uint32_t laineKarras(std::uint32_t x, std::uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

constexpr double kToUnit = 0x1p-32;

}  // namespace

std::uint32_t owenScramble(std::uint32_t x, std::uint32_t seed) {
  return reverseBits(laineKarras(reverseBits(x), seed));
}

namespace {

// Direction numbers of the second Sobol dimension: v_1 = 2^31, v_{i+1} = v_i ^ (v_i >> 1).
// Of the third (primitive polynomial x^2 + x + 1): m_1 = 1, m_2 = 3 and
// m_i = 2 m_{i-1} ^ 4 m_{i-2} ^ m_{i-2}, v_i = m_i << (32 - i).
struct DirectionNumbers {
  std::uint32_t second[32], third[32];
  DirectionNumbers() {
    std::uint32_t v = 1u << 31;
    for (int i = 0; i < 32; ++i, v ^= v >> 1) second[i] = v;
    std::uint64_t m[33] = {0, 1, 3};
    for (int i = 3; i <= 32; ++i) m[i] = (2 * m[i - 1]) ^ (4 * m[i - 2]) ^ m[i - 2];
    for (int i = 1; i <= 32; ++i) third[i - 1] = std::uint32_t(m[i] << (32 - i));
  }
};

// A Sobol dimension is linear over GF(2) in the bits of the index: the XOR of the direction
// numbers of its set bits. The tables hold that XOR for every value of each index byte, so a
// point costs four lookups instead of a loop over the bits.
struct ByteTables {
  std::uint32_t t[4][256];
  explicit ByteTables(const std::uint32_t (&v)[32]) {
    for (int b = 0; b < 4; ++b)
      for (int x = 0; x < 256; ++x) {
        std::uint32_t r = 0;
        for (int bit = 0; bit < 8; ++bit)
          if (x & (1 << bit)) r ^= v[8 * b + bit];
        t[b][x] = r;
      }
  }
  std::uint32_t operator()(std::uint32_t index) const {
    return t[0][index & 0xff] ^ t[1][(index >> 8) & 0xff] ^ t[2][(index >> 16) & 0xff] ^
           t[3][index >> 24];
  }
};

// The same dimension seen through reversed bits on both sides: reverseBits(S(reverseBits(r))).
// It is linear too, with direction number reverseBits(v[31 - j]) for bit j of r. The sampler
// scrambles in the reversed domain, where these tables save it two reversals a dimension.
struct ReversedDirections {
  std::uint32_t v[32];
  explicit ReversedDirections(const std::uint32_t (&forward)[32]) {
    for (int j = 0; j < 32; ++j) v[j] = reverseBits(forward[31 - j]);
  }
};

const DirectionNumbers kDirections;
const ByteTables kSecond(kDirections.second);
const ByteTables kThird(kDirections.third);
const ByteTables kSecondReversed(ReversedDirections(kDirections.second).v);
const ByteTables kThirdReversed(ReversedDirections(kDirections.third).v);

}  // namespace

std::uint32_t sobolSecond(std::uint32_t index) {
  return kSecond(index);
}

std::uint32_t sobolThird(std::uint32_t index) {
  return kThird(index);
}

const PixelSampler::SlotSeeds& PixelSampler::slotSeeds(std::uint32_t d) {
  for (; m_slotsHashed <= d; ++m_slotsHashed) {
    SlotSeeds& s = m_slots[m_slotsHashed];
    s.h = core::mix64(m_seed ^ (std::uint64_t(m_slotsHashed + 1) * 0x9e3779b97f4a7c15ULL));
    s.h2 = core::mix64(s.h);
  }
  return m_slots[d];
}

// What the slots compute, written out (R = reverseBits, LK = laineKarras, so that
// owenScramble(x, s) = R(LK(R(x), s)); D1 = sobolSecond, D2 = sobolThird):
//   index = owenScramble(sampleIndex, shuffleSeed)
//   u_0 = owenScramble(R(index), seed_0),  u_k = owenScramble(D_k(index), seed_k)
// With r = LK(R(sampleIndex), shuffleSeed), index = R(r), and R(D_k(R(r))) is D'_k(r), a
// lookup in the reversed tables above. So
//   u_0 = R(LK(R(r), seed_0)),  u_k = R(LK(D'_k(r), seed_k)),
// the same bits with three reversals instead of five for a pair, four instead of seven for a
// triple. R(sampleIndex) is computed once per sample (startSample).
void PixelSampler::next3D(double& u1, double& u2, double& u3) {
  std::uint32_t d = m_dimension++;
  if (m_kind == SamplerKind::Independent || d >= kMaxSobolPairs) {
    core::Pcg32& rng = this->rng();
    u1 = rng.nextDouble();
    u2 = rng.nextDouble();
    u3 = rng.nextDouble();
    return;
  }
  const SlotSeeds& seeds = slotSeeds(d);
  std::uint64_t h = seeds.h, h2 = seeds.h2;
  const std::uint32_t r = laineKarras(m_reversedIndex, std::uint32_t(h));
  u1 = double(reverseBits(laineKarras(reverseBits(r), std::uint32_t(h >> 32)))) * kToUnit;
  u2 = double(reverseBits(laineKarras(kSecondReversed(r), std::uint32_t(h2)))) * kToUnit;
  u3 = double(reverseBits(laineKarras(kThirdReversed(r), std::uint32_t(h2 >> 32)))) * kToUnit;
}

double PixelSampler::next1D() {
  std::uint32_t d = m_dimension++;
  if (m_kind == SamplerKind::Independent || d >= kMaxSobolPairs) {
    core::Pcg32& rng = this->rng();
    double u1 = rng.nextDouble();
    rng.nextDouble();  // the second number of the pair, as next2D draws it
    return u1;
  }
  const SlotSeeds& seeds = slotSeeds(d);
  std::uint64_t h = seeds.h;
  const std::uint32_t r = laineKarras(m_reversedIndex, std::uint32_t(h));
  return double(reverseBits(laineKarras(reverseBits(r), std::uint32_t(h >> 32)))) * kToUnit;
}

void PixelSampler::next2D(double& u1, double& u2) {
  std::uint32_t d = m_dimension++;
  if (m_kind == SamplerKind::Independent || d >= kMaxSobolPairs) {
    core::Pcg32& rng = this->rng();
    u1 = rng.nextDouble();
    u2 = rng.nextDouble();
    return;
  }
  const SlotSeeds& seeds = slotSeeds(d);
  std::uint64_t h = seeds.h;
  auto shuffleSeed = std::uint32_t(h), xSeed = std::uint32_t(h >> 32);
  auto ySeed = std::uint32_t(seeds.h2);
  const std::uint32_t r = laineKarras(m_reversedIndex, shuffleSeed);
  std::uint32_t x = reverseBits(laineKarras(reverseBits(r), xSeed));
  std::uint32_t y = reverseBits(laineKarras(kSecondReversed(r), ySeed));
  // Full 32-bit resolution; the jitter inside the finest stratum is left to the scramble.
  u1 = double(x) * kToUnit;
  u2 = double(y) * kToUnit;
}

}  // namespace apparatus::renderer
