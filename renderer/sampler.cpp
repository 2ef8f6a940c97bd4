#include "renderer/sampler.hpp"

#include <algorithm>
#if defined(APPARATUS_AVX2_LANES)
#include <immintrin.h>
#endif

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

#if defined(APPARATUS_AVX2_LANES)
namespace {

// laineKarras, reverseBits, a byte-table lookup and the conversion to [0, 1) in eight lanes:
// integer operations, so the same bits as the scalar ones.
APPARATUS_AVX2 inline __m256i times(__m256i v, std::uint32_t c) {
  return _mm256_mullo_epi32(v, _mm256_set1_epi32(int(c)));
}

APPARATUS_AVX2 inline __m256i laineKarras8(__m256i x, std::uint32_t seed) {
  x = _mm256_xor_si256(x, times(x, 0x3d20adeau));
  x = _mm256_add_epi32(x, _mm256_set1_epi32(int(seed)));
  x = times(x, (seed >> 16) | 1u);
  x = _mm256_xor_si256(x, times(x, 0x05526c56u));
  return _mm256_xor_si256(x, times(x, 0x53a22864u));
}

APPARATUS_AVX2 inline __m256i reverseBits8(__m256i x) {
  // Each byte's bits reversed through a nibble table, then the bytes of each lane reversed.
  const __m256i nibbles = _mm256_setr_epi8(0x0, 0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5,
                                           0xd, 0x3, 0xb, 0x7, 0xf, 0x0, 0x8, 0x4, 0xc, 0x2, 0xa,
                                           0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7, 0xf);
  const __m256i low = _mm256_set1_epi8(0x0f);
  const __m256i lo = _mm256_shuffle_epi8(nibbles, _mm256_and_si256(x, low));
  const __m256i hi = _mm256_shuffle_epi8(nibbles, _mm256_and_si256(_mm256_srli_epi16(x, 4), low));
  const __m256i bytes = _mm256_or_si256(_mm256_slli_epi16(lo, 4), hi);
  const __m256i order = _mm256_setr_epi8(3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 3, 2,
                                         1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12);
  return _mm256_shuffle_epi8(bytes, order);
}

APPARATUS_AVX2 inline __m256i lookup8(const ByteTables& table, __m256i x) {
  const auto* t = reinterpret_cast<const int*>(&table.t[0][0]);
  const __m256i byte = _mm256_set1_epi32(0xff);
  __m256i r = _mm256_i32gather_epi32(t, _mm256_and_si256(x, byte), 4);
  for (int b = 1; b < 4; ++b) {
    const __m256i index = _mm256_add_epi32(_mm256_and_si256(_mm256_srli_epi32(x, 8 * b), byte),
                                           _mm256_set1_epi32(256 * b));
    r = _mm256_xor_si256(r, _mm256_i32gather_epi32(t, index, 4));
  }
  return r;
}

// double(x) * 2^-32 of the eight unsigned lanes, in two halves: x - 2^31 as a signed integer is
// exact in a double, and so is adding 2^31 back.
APPARATUS_AVX2 inline void toUnit8(__m256i x, double* out) {
  const __m256i flipped = _mm256_xor_si256(x, _mm256_set1_epi32(int(0x80000000u)));
  const __m256d offset = _mm256_set1_pd(0x1p31), unit = _mm256_set1_pd(kToUnit);
  const __m256d a = _mm256_add_pd(_mm256_cvtepi32_pd(_mm256_castsi256_si128(flipped)), offset);
  const __m256d b = _mm256_add_pd(_mm256_cvtepi32_pd(_mm256_extracti128_si256(flipped, 1)), offset);
  _mm256_storeu_pd(out, _mm256_mul_pd(a, unit));
  _mm256_storeu_pd(out + 4, _mm256_mul_pd(b, unit));
}

// The Sobol slots of PixelSampler::drawLeadingSlots, eight samples at a time (h, h2: the slots'
// scrambling seeds).
APPARATUS_AVX2 void drawSobolSlotsAvx2(const std::uint64_t* h, const std::uint64_t* h2,
                                       std::uint32_t first, int count,
                                       std::span<const PixelSampler::SlotShape> shapes,
                                       double* out) {
  using Shape = PixelSampler::SlotShape;
  const int stride = PixelSampler::numbersIn(shapes);
  for (int k0 = 0; k0 < count; k0 += 8) {
    alignas(32) std::uint32_t index[8];
    for (int l = 0; l < 8; ++l) index[l] = first + std::uint32_t(std::min(k0 + l, count - 1));
    const __m256i reversed =
        reverseBits8(_mm256_load_si256(reinterpret_cast<const __m256i*>(index)));
    const int lanesHere = std::min(8, count - k0);
    int offset = 0;
    for (std::size_t d = 0; d < shapes.size(); ++d) {
      const __m256i r = laineKarras8(reversed, std::uint32_t(h[d]));
      alignas(32) double values[3][8];
      toUnit8(reverseBits8(laineKarras8(reverseBits8(r), std::uint32_t(h[d] >> 32))), values[0]);
      int n = 1;
      if (shapes[d] != Shape::Single) {
        toUnit8(reverseBits8(laineKarras8(lookup8(kSecondReversed, r), std::uint32_t(h2[d]))),
                values[1]);
        n = 2;
      }
      if (shapes[d] == Shape::Triple) {
        toUnit8(reverseBits8(laineKarras8(lookup8(kThirdReversed, r), std::uint32_t(h2[d] >> 32))),
                values[2]);
        n = 3;
      }
      for (int l = 0; l < lanesHere; ++l)
        for (int c = 0; c < n; ++c) out[(k0 + l) * stride + offset + c] = values[c][l];
      offset += n;
    }
  }
}

}  // namespace
#endif

void PixelSampler::drawLeadingSlots(std::uint32_t first, int count,
                                    std::span<const SlotShape> shapes, double* out, Position* after,
                                    [[maybe_unused]] SimdLanes lanes) {
  const int stride = numbersIn(shapes);
  const auto slots = std::uint32_t(shapes.size());
#if defined(APPARATUS_AVX2_LANES)
  if (lanes == SimdLanes::Auto && cpuHasAvx2() && m_kind == SamplerKind::Sobol && slots > 0 &&
      slots <= kMaxSobolPairs) {
    slotSeeds(slots - 1);  // hashes every slot up to the last
    std::uint64_t h[kMaxSobolPairs], h2[kMaxSobolPairs];
    for (std::uint32_t d = 0; d < slots; ++d) {
      h[d] = m_slots[d].h;
      h2[d] = m_slots[d].h2;
    }
    drawSobolSlotsAvx2(h, h2, first, count, shapes, out);
    for (int k = 0; k < count; ++k)
      after[k] = {first + std::uint32_t(k), slots, core::Pcg32(), false};
    return;
  }
#endif
  for (int k = 0; k < count; ++k) {
    startSample(first + std::uint32_t(k));
    double* o = out + k * stride;
    for (SlotShape shape : shapes) {
      if (shape == SlotShape::Pair) {
        next2D(o[0], o[1]);
        o += 2;
      } else if (shape == SlotShape::Triple) {
        next3D(o[0], o[1], o[2]);
        o += 3;
      } else {
        *o++ = next1D();
      }
    }
    after[k] = position();
  }
}

}  // namespace apparatus::renderer
