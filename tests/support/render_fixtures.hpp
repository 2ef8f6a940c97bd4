// Scenes, settings and comparisons that several renderer tests share.
#pragma once

#include "materials/hazy_gloss.hpp"
#include "renderer/render.hpp"

#include <catch2/catch.hpp>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace apparatus::test {

inline std::string venicePath() {
  return std::string(APPARATUS_SOURCE_DIR) + "/assets/envmaps/venice.exr";
}

// The study's hazy gloss (seed eq. 3.8): alpha_n 0.0396, k_n + k_w = 0.95 split by ratioN.
inline std::shared_ptr<const materials::Bsdf> hazyGloss(double alphaW = 0.2, double ratioN = 0.5) {
  materials::HazyGlossParams p;
  p.alphaN = 0.0396;
  p.alphaW = alphaW;
  p.kN = 0.95 * ratioN;
  p.kW = 0.95 * (1 - ratioN);
  return std::make_shared<materials::HazyGloss>(p);
}

// A size x size frame of exactly spp samples per pixel on 2 threads.
inline renderer::RenderSettings fixedSppSettings(int size, int spp) {
  renderer::RenderSettings s;
  s.width = s.height = size;
  s.noiseTarget = 0;  // fixed sample count
  s.maxSpp = s.minSpp = spp;
  s.threads = 2;
  return s;
}

// Two buffers hold the same bytes.
template <typename T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Every image of two films holds the same bytes: radiance, alpha, variance, spp, normals, depth
// and every layer.
inline void checkSameImages(const renderer::Film& a, const renderer::Film& b) {
  CHECK(sameBytes(a.rgb, b.rgb));
  CHECK(sameBytes(a.alpha, b.alpha));
  CHECK(sameBytes(a.variance, b.variance));
  CHECK(sameBytes(a.spp, b.spp));
  CHECK(sameBytes(a.normal, b.normal));
  CHECK(sameBytes(a.depth, b.depth));
  REQUIRE(a.layers.size() == b.layers.size());
  for (std::size_t k = 0; k < a.layers.size(); ++k)
    CHECK(sameBytes(a.layers[k].rgb, b.layers[k].rgb));
}

}  // namespace apparatus::test
