// Per-pixel sample streams: power-of-two prefixes are (0, m, 2)-nets in every dimension pair,
// streams are reproducible, and different pixels and pairs are decorrelated.
#include "renderer/sampler.hpp"
#include "renderer/cpu_features.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <set>
#include <vector>

using namespace apparatus::renderer;

TEST_CASE("Owen scrambling is a bijection that keeps high bits' strata", "[renderer][sampler]") {
  std::set<std::uint32_t> seen;
  for (std::uint32_t x = 0; x < 4096; ++x) seen.insert(owenScramble(x << 20, 12345u) >> 20);
  CHECK(seen.size() == 4096);  // permutes the 12 leading bits among themselves
  CHECK(reverseBits(1u) == 0x80000000u);
  CHECK(sobolSecond(1) == 0x80000000u);
  CHECK(sobolSecond(2) == 0xc0000000u);
  CHECK(sobolSecond(3) == 0x40000000u);
}

TEST_CASE("every power-of-two prefix of a pixel's samples is a (0,m,2)-net",
          "[renderer][sampler]") {
  for (std::uint64_t seed : {1ull, 0xdeadbeefull}) {
    for (int pair = 0; pair < 4; ++pair) {
      for (int m = 2; m <= 8; ++m) {
        std::uint32_t n = 1u << m;
        PixelSampler sampler(seed, SamplerKind::Sobol);
        std::vector<std::pair<double, double>> pts;
        for (std::uint32_t i = 0; i < n; ++i) {
          sampler.startSample(i);
          double u1 = 0, u2 = 0;
          for (int d = 0; d <= pair; ++d) sampler.next2D(u1, u2);
          REQUIRE(u1 >= 0);
          REQUIRE(u1 < 1);
          pts.emplace_back(u1, u2);
        }
        // Each elementary interval of area 1/n (2^a x 2^(m-a) cells) holds exactly one point.
        for (int a = 0; a <= m; ++a) {
          int cx = 1 << a, cy = 1 << (m - a);
          std::vector<int> count(n, 0);
          for (auto [x, y] : pts) count[int(y * cy) * cx + int(x * cx)]++;
          bool ok = true;
          for (int c : count) ok = ok && c == 1;
          CAPTURE(seed, pair, m, a);
          CHECK(ok);
        }
      }
    }
  }
}

TEST_CASE("triples are stratified in each dimension and form (1,m,3)-nets", "[renderer][sampler]") {
  // The first three Sobol dimensions form a (1, 3)-sequence: every elementary box of volume
  // 2 / n holds exactly two of the first n points; each coordinate alone is a (0, 1)-sequence.
  for (int m = 2; m <= 8; ++m) {
    std::uint32_t n = 1u << m;
    PixelSampler sampler(12345, SamplerKind::Sobol);
    std::vector<std::array<double, 3>> pts;
    for (std::uint32_t i = 0; i < n; ++i) {
      sampler.startSample(i);
      double a, b, c;
      sampler.next2D(a, b);  // a pair first, as the renderer does
      sampler.next3D(a, b, c);
      pts.push_back({a, b, c});
    }
    for (int d = 0; d < 3; ++d) {
      std::vector<int> count(n, 0);
      for (const auto& p : pts) count[int(p[d] * n)]++;
      bool ok = true;
      for (int c : count) ok = ok && c == 1;
      CAPTURE(m, d);
      CHECK(ok);
    }
    for (int a = 0; a <= m - 1; ++a)
      for (int b = 0; a + b <= m - 1; ++b) {
        int c = m - 1 - a - b;
        int na = 1 << a, nb = 1 << b, nc = 1 << c;
        std::vector<int> count(std::size_t(na) * nb * nc, 0);
        for (const auto& p : pts)
          count[(std::size_t(p[2] * nc) * nb + std::size_t(p[1] * nb)) * na +
                std::size_t(p[0] * na)]++;
        bool ok = true;
        for (int k : count) ok = ok && k == 2;
        CAPTURE(m, a, b, c);
        CHECK(ok);
      }
  }
  CHECK(sobolThird(1) == 0x80000000u);
  CHECK(sobolThird(2) == 0xc0000000u);  // m_2 = 3
}

TEST_CASE("sample streams are reproducible and differ between pixels", "[renderer][sampler]") {
  PixelSampler a(7, SamplerKind::Sobol), b(7, SamplerKind::Sobol), c(8, SamplerKind::Sobol);
  int same = 0;
  for (std::uint32_t i = 0; i < 64; ++i) {
    a.startSample(i);
    b.startSample(i);
    c.startSample(i);
    double a1, a2, b1, b2, c1, c2;
    a.next2D(a1, a2);
    b.next2D(b1, b2);
    c.next2D(c1, c2);
    CHECK(a1 == b1);
    CHECK(a2 == b2);
    same += a1 == c1;
  }
  CHECK(same < 2);

  // Pairs 0 and 1 of one pixel are not the same sequence.
  PixelSampler s(99, SamplerKind::Sobol);
  int equal = 0;
  for (std::uint32_t i = 0; i < 64; ++i) {
    s.startSample(i);
    double x0, y0, x1, y1;
    s.next2D(x0, y0);
    s.next2D(x1, y1);
    equal += x0 == x1;
  }
  CHECK(equal < 2);
}

TEST_CASE("next1D is the first number of the pair next2D would give", "[renderer][sampler]") {
  // The sampler computes only what a one-number slot needs; the stream must not change.
  for (auto kind : {SamplerKind::Sobol, SamplerKind::Independent}) {
    PixelSampler pairs(5, kind), singles(5, kind);
    for (std::uint32_t i = 0; i < 300; ++i) {
      pairs.startSample(i);
      singles.startSample(i);
      // Past kMaxSobolPairs slots both kinds draw from PCG32: cover those slots too.
      for (std::uint32_t d = 0; d < PixelSampler::kMaxSobolPairs + 4; ++d) {
        double u1, u2;
        pairs.next2D(u1, u2);
        CHECK(singles.next1D() == u1);
      }
      double a1, a2, b1, b2;
      pairs.next2D(a1, a2);
      singles.next2D(b1, b2);
      CHECK(a1 == b1);
      CHECK(a2 == b2);
    }
  }
}

TEST_CASE("Sobol dimensions 2 and 3 match their direction-number definitions",
          "[renderer][sampler]") {
  // The bit-by-bit definitions: the XOR of the direction numbers of the index's set bits.
  std::uint32_t second[32], third[32];
  std::uint32_t v = 1u << 31;
  for (int i = 0; i < 32; ++i, v ^= v >> 1) second[i] = v;
  std::uint64_t m[33] = {0, 1, 3};
  for (int i = 3; i <= 32; ++i) m[i] = (2 * m[i - 1]) ^ (4 * m[i - 2]) ^ m[i - 2];
  for (int i = 1; i <= 32; ++i) third[i - 1] = std::uint32_t(m[i] << (32 - i));
  auto bitwise = [](const std::uint32_t(&dirs)[32], std::uint32_t index) {
    std::uint32_t r = 0;
    for (int i = 0; index; index >>= 1, ++i)
      if (index & 1) r ^= dirs[i];
    return r;
  };
  std::vector<std::uint32_t> indices;
  for (std::uint32_t i = 0; i < 4096; ++i) indices.push_back(i);
  for (std::uint32_t k = 0, i = 1; k < 20; ++k, i *= 3) indices.push_back(i);
  indices.push_back(0xffffffffu);
  for (std::uint32_t i : indices) {
    CHECK(sobolSecond(i) == bitwise(second, i));
    CHECK(sobolThird(i) == bitwise(third, i));
  }
  // Points 1 to 4 of dimension 2 are the textbook ones: 1/2, 3/4, 1/4, 5/8.
  CHECK(sobolSecond(1) == 0x80000000u);
  CHECK(sobolSecond(2) == 0xc0000000u);
  CHECK(sobolSecond(3) == 0x40000000u);
  CHECK(sobolSecond(4) == 0xa0000000u);
}

TEST_CASE("a sample resumed from its position continues its stream unchanged",
          "[renderer][sampler]") {
  // The integrator draws the first slot of 16 samples, traces their camera rays together, then
  // resumes each sample in turn: the numbers must be those of one uninterrupted pass, for both
  // kinds and past kMaxSobolPairs (where both draw from PCG32, whose state the position holds).
  for (auto kind : {SamplerKind::Sobol, SamplerKind::Independent}) {
    PixelSampler straight(11, kind), interleaved(11, kind);
    constexpr std::uint32_t kPacket = 16, kSlots = PixelSampler::kMaxSobolPairs + 6;
    for (std::uint32_t first = 0; first < 64; first += kPacket) {
      std::vector<PixelSampler::Position> positions;
      std::vector<double> firstSlot;
      for (std::uint32_t k = 0; k < kPacket; ++k) {
        interleaved.startSample(first + k);
        double u1, u2;
        interleaved.next2D(u1, u2);
        firstSlot.insert(firstSlot.end(), {u1, u2});
        positions.push_back(interleaved.position());
      }
      for (std::uint32_t k = 0; k < kPacket; ++k) {
        straight.startSample(first + k);
        double a1, a2, b1, b2, b3, c1, c2, c3;
        straight.next2D(a1, a2);
        CHECK(a1 == firstSlot[2 * k]);
        CHECK(a2 == firstSlot[2 * k + 1]);
        interleaved.resume(positions[k]);
        for (std::uint32_t d = 1; d < kSlots; ++d) {
          if (d % 3 == 1) {
            straight.next3D(b1, b2, b3);
            interleaved.next3D(c1, c2, c3);
            CHECK(b3 == c3);
          } else if (d % 3 == 2) {
            b1 = straight.next1D();
            c1 = interleaved.next1D();
            b2 = c2 = 0;
          } else {
            straight.next2D(b1, b2);
            interleaved.next2D(c1, c2);
          }
          REQUIRE(b1 == c1);
          REQUIRE(b2 == c2);
        }
      }
    }
  }
}

TEST_CASE("leading slots drawn for many samples at once are the slots drawn one at a time",
          "[renderer][sampler]") {
  // The integrator draws the first vertex's slots of a packet's samples together (eight side
  // by side with AVX2): every number must be the one a sample drawn alone gets, to the bit, and
  // each stream must then go on as it would have (past kMaxSobolPairs too).
  INFO("AVX2: " << cpuHasAvx2());
  using Shape = PixelSampler::SlotShape;
  const std::vector<std::vector<Shape>> layouts = {
      {Shape::Pair, Shape::Pair, Shape::Triple, Shape::Single},
      {Shape::Single},
      {Shape::Triple, Shape::Pair, Shape::Single, Shape::Triple, Shape::Pair}};
  for (auto kind : {SamplerKind::Sobol, SamplerKind::Independent})
    for (const auto& shapes : layouts)
      for (std::uint32_t first : {0u, 5u, 1000u, 0x7ffffff9u, 0xfffffff0u})
        for (int count : {1, 7, 8, 9, 16}) {
          CAPTURE(int(kind), shapes.size(), first, count);
          PixelSampler batch(0x1234'5678'9abcull + first, kind);
          PixelSampler alone(0x1234'5678'9abcull + first, kind);
          const int stride = PixelSampler::numbersIn(shapes);
          std::vector<double> numbers(std::size_t(stride * count));
          std::vector<PixelSampler::Position> after(static_cast<std::size_t>(count));
          batch.drawLeadingSlots(first, count, shapes, numbers.data(), after.data());
          for (int k = 0; k < count; ++k) {
            alone.startSample(first + std::uint32_t(k));
            const double* got = numbers.data() + k * stride;
            for (Shape shape : shapes) {
              double a = 0, b = 0, c = 0;
              if (shape == Shape::Pair) {
                alone.next2D(a, b);
                REQUIRE(got[0] == a);
                REQUIRE(got[1] == b);
                got += 2;
              } else if (shape == Shape::Triple) {
                alone.next3D(a, b, c);
                REQUIRE(got[0] == a);
                REQUIRE(got[1] == b);
                REQUIRE(got[2] == c);
                got += 3;
              } else {
                REQUIRE(*got++ == alone.next1D());
              }
            }
            batch.resume(after[std::size_t(k)]);
            for (std::uint32_t d = 0; d < PixelSampler::kMaxSobolPairs + 2; ++d) {
              double a1, a2, b1, b2;
              alone.next2D(a1, a2);
              batch.next2D(b1, b2);
              REQUIRE(a1 == b1);
              REQUIRE(a2 == b2);
            }
          }
        }
}
