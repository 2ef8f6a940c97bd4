// Flow-guided warping (seed Algorithm 1): identity at alpha = 0, no fold-overs, masks, the
// direction of the effect on a rendered-like blob and on photographs, determinism.
#include "core/error.hpp"
#include "stimuli/flow_warp.hpp"
#include "warp_images.hpp"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>

using namespace apparatus;
using namespace apparatus::stimuli;

namespace {

// Pixels whose whole (2r+1)^2 neighbourhood is inside the mask.
Plane erode(const Plane& m, int r) {
  Plane out(m.width, m.height);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      float v = 1.0f;
      for (int j = -r; j <= r && v > 0.0f; ++j)
        for (int i = -r; i <= r; ++i) {
          const int xx = std::clamp(x + i, 0, m.width - 1), yy = std::clamp(y + j, 0, m.height - 1);
          v = std::min(v, m(xx, yy));
        }
      out(x, y) = v;
    }
  return out;
}

double maxDisplacement(const FlowWarpFields& f) {
  double m = 0.0;
  for (std::size_t i = 0; i < f.dispX.size(); ++i)
    m = std::max(m, double(std::hypot(f.dispX.data[i], f.dispY.data[i])));
  return m;
}

bool sameBytes(const core::Image& a, const core::Image& b) {
  if (a.channelNames() != b.channelNames() || a.width() != b.width() || a.height() != b.height())
    return false;
  for (int c = 0; c < a.channelCount(); ++c)
    if (std::memcmp(a.channel(c).data(), b.channel(c).data(), a.pixelCount() * sizeof(float)) != 0)
      return false;
  return true;
}

void checkFoldFree(const core::Image& image, const core::Image* mask, double gamma) {
  for (double alpha : {-1.0, -0.5, 0.5, 1.0}) {
    FlowWarpParams p;
    p.alpha = alpha;
    p.gamma = gamma;
    FlowWarpResult r = flowWarpDetailed(image, p, mask);
    INFO("alpha " << alpha << " gamma " << gamma);
    // The warp does something, and without help from the guard.
    CHECK(maxDisplacement(r.fields) > 0.5 * std::abs(alpha));
    CHECK(r.shrink == 1.0);
    Plane det = jacobianDeterminant(r.fields.dispX, r.fields.dispY);
    const float minDet = *std::min_element(det.data.begin(), det.data.end());
    CHECK(minDet > 0.0f);
    CHECK(minDet == Approx(r.minJacobian));
  }
}

// compressionIndex of the warped images at alpha = -1 and +1, relative to the input.
std::pair<double, double> sharpnessChanges(
    const core::Image& image, const core::Image* mask, const Plane* region, double gamma,
    FlowEstimator estimator = FlowEstimator::StructureTensor) {
  const double before = compressionIndex(image, region);
  double change[2];
  int k = 0;
  for (double alpha : {-1.0, 1.0}) {
    FlowWarpParams p;
    p.alpha = alpha;
    p.gamma = gamma;
    p.estimator = estimator;
    change[k++] = compressionIndex(flowWarp(image, p, mask), region) / before - 1.0;
  }
  return {change[0], change[1]};
}

}  // namespace

TEST_CASE("Flow warp with alpha = 0 returns the input exactly", "[warp][flow]") {
  test::BlobImage blob = test::shadedBlob(96);
  blob.image.attributes()["stimulus_id"] = "blob";
  FlowWarpParams p;
  p.alpha = 0.0;
  p.gamma = 0.6;
  core::Image out = flowWarp(blob.image, p);
  CHECK(sameBytes(out, blob.image));
  CHECK(out.attributes() == blob.image.attributes());
  CHECK(sameBytes(flowWarp(blob.image, p, &blob.mask), blob.image));
}

TEST_CASE("Flow warp has no fold-over on the blob for |alpha| <= 1", "[warp][flow]") {
  test::BlobImage blob = test::shadedBlob(160);
  checkFoldFree(blob.image, &blob.mask, 0.3);
  checkFoldFree(blob.image, &blob.mask, 0.7);
  checkFoldFree(blob.image, nullptr, 0.5);
}

TEST_CASE("Flow warp has no fold-over on photographs for |alpha| <= 1", "[warp][flow]") {
  checkFoldFree(test::veniceCrop(40, 80, 200, 80), nullptr, 0.3);
  checkFoldFree(test::veniceCrop(264, 96, 240, 128), nullptr, 0.7);
}

TEST_CASE("Flow warp leaves masked-out pixels untouched, bit for bit", "[warp][flow]") {
  test::BlobImage blob = test::shadedBlob(128);
  // A gray-scale mask: 1 on the left half of the blob, a ramp, 0 elsewhere.
  core::Image mask(128, 128, {"Y"});
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x)
      mask.at(0, x, y) = blob.mask.at(0, x, y) * float(std::clamp((70 - x) / 10.0, 0.0, 1.0));
  FlowWarpParams p;
  p.alpha = -1.0;
  p.gamma = 0.5;
  core::Image out = flowWarp(blob.image, p, &mask);
  int changedInside = 0;
  for (int c = 0; c < out.channelCount(); ++c)
    for (std::size_t i = 0; i < out.pixelCount(); ++i) {
      const float m = mask.channel(0)[i];
      if (m == 0.0f)
        REQUIRE(std::memcmp(&out.channel(c)[i], &blob.image.channel(c)[i], sizeof(float)) == 0);
      else if (m == 1.0f && out.channel(c)[i] != blob.image.channel(c)[i])
        ++changedInside;
    }
  CHECK(changedInside > 500);
}

TEST_CASE("Negative alpha sharpens and positive alpha rounds the rendered-like blob",
          "[warp][flow]") {
  test::BlobImage blob = test::shadedBlob(192);
  // The warp fades out towards the silhouette, which stays in place; measure the interior.
  Plane interior = erode(maskWeight(blob.mask, 192, 192), 12);
  for (double gamma : {0.3, 0.7}) {
    auto [sharper, rounder] = sharpnessChanges(blob.image, &blob.mask, &interior, gamma);
    INFO("gamma " << gamma << ": alpha -1 " << sharper << ", alpha +1 " << rounder);
    CHECK(sharper > 0.05);
    CHECK(rounder < -0.05);
  }
}

TEST_CASE("The MLS estimator also sharpens and rounds the blob, without fold-over",
          "[warp][flow]") {
  test::BlobImage blob = test::shadedBlob(128);
  Plane interior = erode(maskWeight(blob.mask, 128, 128), 10);
  auto [sharper, rounder] =
      sharpnessChanges(blob.image, &blob.mask, &interior, 0.5, FlowEstimator::Mls);
  INFO("MLS: alpha -1 " << sharper << ", alpha +1 " << rounder);
  CHECK(sharper > 0.05);
  CHECK(rounder < -0.05);
  FlowWarpParams p;
  p.alpha = -1.0;
  p.gamma = 0.5;
  p.estimator = FlowEstimator::Mls;
  FlowWarpResult mls = flowWarpDetailed(blob.image, p, &blob.mask);
  CHECK(mls.shrink == 1.0);
  CHECK(mls.minJacobian > 0.0);
  // The two estimators agree on where the shape is pushed: the displacement fields point the
  // same way on the whole (cosine similarity over the object).
  p.estimator = FlowEstimator::StructureTensor;
  FlowWarpResult tensor = flowWarpDetailed(blob.image, p, &blob.mask);
  double dot = 0, a2 = 0, b2 = 0;
  for (std::size_t i = 0; i < mls.fields.dispX.size(); ++i) {
    const double ax = mls.fields.dispX.data[i], ay = mls.fields.dispY.data[i];
    const double bx = tensor.fields.dispX.data[i], by = tensor.fields.dispY.data[i];
    dot += ax * bx + ay * by;
    a2 += ax * ax + ay * ay;
    b2 += bx * bx + by * by;
  }
  const double cosine = dot / std::sqrt(a2 * b2);
  INFO("cosine similarity of the displacements: " << cosine);
  CHECK(cosine > 0.8);
  CHECK_FALSE(sameBytes(mls.image, tensor.image));
}

TEST_CASE("Negative alpha sharpens and positive alpha rounds photographs", "[warp][flow]") {
  // Two crops of the Venice probe as stored: the buildings by the quay, and trees and houses.
  const core::Image buildings = test::veniceCrop(40, 80, 200, 80);
  const core::Image trees = test::veniceCrop(120, 90, 140, 60);
  for (const core::Image* photo : {&buildings, &trees})
    for (double gamma : {0.3, 0.7}) {
      auto [sharper, rounder] = sharpnessChanges(*photo, nullptr, nullptr, gamma);
      INFO(photo->width() << " x " << photo->height() << ", gamma " << gamma << ": alpha -1 "
                          << sharper << ", alpha +1 " << rounder);
      CHECK(sharper > 0.02);
      CHECK(rounder < -0.02);
    }
}

TEST_CASE("Scale selection picks wider features and larger scales with larger gamma",
          "[warp][flow]") {
  // Vertical edges blurred by 1.5 and by 5 pixels.
  auto edges = [](double blur) {
    Plane p(96, 64);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 96; ++x)
        p(x, y) = float(0.5 + 0.5 * std::erf((x % 48 - 24) / (blur * std::sqrt(2.0))));
    return p;
  };
  ScaleLadder ladder = ScaleLadder::spanning(1.0, 24.0, 2);
  auto rawAtEdge = [&](const Plane& p, double gamma) {
    return selectScale(p, ladder, gamma, 0.0, 0.5, nullptr).rawScale(24, 32);
  };
  const Plane sharp = edges(1.5), soft = edges(5.0);
  CHECK(rawAtEdge(soft, 0.5) > 1.5 * rawAtEdge(sharp, 0.5));
  double previous = 0.0;
  for (double gamma : {0.2, 0.5, 0.8}) {
    const double s = rawAtEdge(soft, gamma);
    CHECK(s > previous);
    previous = s;
  }
  // The smoothed scale image of the blob grows with gamma too.
  test::BlobImage blob = test::shadedBlob(128);
  auto median = [&](double gamma) {
    FlowWarpParams p;
    p.alpha = 1.0;
    p.gamma = gamma;
    std::vector<float> s = flowWarpDetailed(blob.image, p, &blob.mask).fields.scale.data;
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    return s[s.size() / 2];
  };
  CHECK(median(0.2) < median(0.5));
  CHECK(median(0.5) < median(0.9));
}

TEST_CASE("Flow warp gives the same bytes whatever the thread count", "[warp][flow]") {
  test::BlobImage blob = test::shadedBlob(128);
  FlowWarpParams p;
  p.alpha = -0.8;
  p.gamma = 0.5;
  core::Image one, many;
  // More threads than this machine may have cores: the split of the rows changes, not the result.
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 5);
  tbb::task_arena(1).execute([&] { one = flowWarp(blob.image, p, &blob.mask); });
  tbb::task_arena(5).execute([&] { many = flowWarp(blob.image, p, &blob.mask); });
  CHECK(sameBytes(one, many));
}

TEST_CASE("Flow warp rejects bad parameters and mismatched masks", "[warp][flow]") {
  core::Image image(32, 32, {"R", "G", "B"}, 0.5f);
  FlowWarpParams p;
  p.alpha = 3.0;
  try {
    flowWarp(image, p);
    FAIL("no error");
  } catch (const core::Error& e) {
    CHECK(e.code() == "warp.invalid-parameter");
    CHECK_THAT(e.message(), Catch::Contains("alpha"));
  }
  p.alpha = 0.5;
  p.gamma = -1.0;
  CHECK_THROWS_AS(flowWarp(image, p), core::Error);
  p.gamma = 0.5;
  core::Image mask(16, 32, {"Y"}, 1.0f);
  try {
    flowWarp(image, p, &mask);
    FAIL("no error");
  } catch (const core::Error& e) {
    CHECK(e.code() == "warp.mask-size");
  }
  // A flat image has nothing to warp: the output equals the input.
  core::Image flat = flowWarp(image, p);
  for (float v : flat.channel("R")) REQUIRE(v == Approx(0.5f));
}
