#include "analysis/mean_ratings.hpp"
#include "analysis/pca.hpp"
#include "analysis/rating_cube.hpp"
#include "analysis/stats.hpp"
#include "core/error.hpp"
#include "simulated_study.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus::analysis;

TEST_CASE("PCA of two variables with r = 0.8 matches the closed form", "[analysis][pca]") {
  Eigen::MatrixXd x(4, 2);
  x << 1, 1, 2, 3, 3, 2, 4, 4;  // r = 0.8
  Pca p = principalComponents(x, {"a", "b"}, {"s1", "s2", "s3", "s4"});
  // Correlation matrix [[1, r], [r, 1]]: eigenvalues 1 +- r, eigenvectors (1, 1)/sqrt2 and
  // (1, -1)/sqrt2.
  CHECK(p.eigenvalues(0) == Approx(1.8).epsilon(1e-13));
  CHECK(p.eigenvalues(1) == Approx(0.2).epsilon(1e-13));
  CHECK(p.explainedVarianceRatio(0) == Approx(0.9).epsilon(1e-13));
  CHECK(p.explainedVarianceRatio(1) == Approx(0.1).epsilon(1e-12));
  double h = std::sqrt(0.5);
  CHECK(p.eigenvectors(0, 0) == Approx(h).epsilon(1e-13));
  CHECK(p.eigenvectors(1, 0) == Approx(h).epsilon(1e-13));
  // Sign convention on an exact tie in magnitude: the first entry is positive.
  CHECK(p.eigenvectors(0, 1) == Approx(h).epsilon(1e-13));
  CHECK(p.eigenvectors(1, 1) == Approx(-h).epsilon(1e-13));
  CHECK(p.loadings(0, 0) == Approx(h * std::sqrt(1.8)).epsilon(1e-13));
  CHECK(p.loadings(1, 1) == Approx(-h * std::sqrt(0.2)).epsilon(1e-12));
  // Each scale's loading row is a unit vector in component space.
  CHECK(p.loadings.row(0).norm() == Approx(1.0).epsilon(1e-13));
  CHECK(p.loadings.row(1).norm() == Approx(1.0).epsilon(1e-13));
  // Scores: z-scored data times the eigenvectors. z of (1,2,3,4) with sd sqrt(5/3).
  double sd = std::sqrt(5.0 / 3.0);
  double za = (1 - 2.5) / sd, zb = (1 - 2.5) / sd;
  CHECK(p.scores(0, 0) == Approx(h * (za + zb)).epsilon(1e-13));
  double za2 = (2 - 2.5) / sd, zb2 = (3 - 2.5) / sd;
  CHECK(p.scores(1, 1) == Approx(h * (za2 - zb2)).epsilon(1e-12));
}

TEST_CASE("covariance PCA of orthogonal contrasts gives their variances", "[analysis][pca]") {
  Eigen::MatrixXd x(4, 3);
  // Columns: 1 x contrast, 3 x contrast, 2 x contrast; zero covariances.
  x << 1, 3, 2,  //
      -1, 3, -2,  //
      -1, -3, 2,  //
      1, -3, -2;
  Pca p = principalComponents(x, {"c", "a", "b"}, {"1", "2", "3", "4"}, PcaMatrix::Covariance);
  // Variances 9*4/3 = 12, 4*4/3, 1*4/3; ratios 9/14, 4/14, 1/14.
  CHECK(p.eigenvalues(0) == Approx(12.0).epsilon(1e-13));
  CHECK(p.eigenvalues(1) == Approx(16.0 / 3).epsilon(1e-13));
  CHECK(p.eigenvalues(2) == Approx(4.0 / 3).epsilon(1e-13));
  CHECK(p.explainedVarianceRatio(0) == Approx(9.0 / 14).epsilon(1e-13));
  CHECK(p.explainedVarianceRatio(2) == Approx(1.0 / 14).epsilon(1e-12));
  // Component 1 is variable "a" (row 1), with a positive sign; loadings are then 1 or 0.
  CHECK(p.eigenvectors(1, 0) == Approx(1.0).epsilon(1e-13));
  CHECK(p.eigenvectors(2, 1) == Approx(1.0).epsilon(1e-13));
  CHECK(p.eigenvectors(0, 2) == Approx(1.0).epsilon(1e-13));
  CHECK(p.loadings(1, 0) == Approx(1.0).epsilon(1e-12));
  CHECK(std::abs(p.loadings(0, 0)) < 1e-12);
  // Correlation PCA of the same data: all eigenvalues 1.
  Pca q = principalComponents(x, {"c", "a", "b"}, {"1", "2", "3", "4"});
  for (int k = 0; k < 3; ++k) CHECK(q.eigenvalues(k) == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("the sign convention makes each component's largest loading positive",
          "[analysis][pca]") {
  Eigen::MatrixXd v(3, 2);
  v << 0.1, -0.2, -0.9, 0.3, 0.4, -0.93;
  Eigen::VectorXd s = applySignConvention(v);
  CHECK(s(0) == -1.0);
  CHECK(s(1) == -1.0);
  CHECK(v(1, 0) == Approx(0.9));
  CHECK(v(2, 1) == Approx(0.93));
}

TEST_CASE("PCA drops incomplete rows and constant scales and refuses too little data",
          "[analysis][pca]") {
  Eigen::MatrixXd x(4, 3);
  x << 1, 2, 5, 2, 1, 5, 3, 4, 5, 4, std::nan(""), 5;
  Pca p = principalComponents(x, {"a", "b", "c"}, {"1", "2", "3", "4"});
  CHECK(p.observations.size() == 3);
  CHECK(p.droppedVariables == std::vector<std::string>{"c"});
  Eigen::MatrixXd tiny(1, 2);
  tiny << 1, 2;
  CHECK_THROWS_AS(principalComponents(tiny, {"a", "b"}, {"1"}), apparatus::core::Error);
}

namespace {

double angleDeg(double ax, double ay, double bx, double by) {
  double c = (ax * bx + ay * by) / std::hypot(ax, ay) / std::hypot(bx, by);
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

TEST_CASE("ratings driven by two latent factors give two components grouped as the model says",
          "[analysis][pca]") {
  apparatus::test::SimulatedStudy study;
  TidyData data = study.generate();
  std::vector<std::string> stimuli;
  for (const auto& s : data.stimuli) stimuli.push_back(s.id);
  RatingCube cube = buildRatingCube(data.ratings, stimuli, data.scaleNames());
  MeanRatings means = meanRatings(cube, {0, 0.95, 1});
  Pca p = principalComponents(means.mean, means.scales, means.stimuli);
  INFO("PC1 " << p.explainedVarianceRatio(0) << " PC2 " << p.explainedVarianceRatio(1));
  CHECK(p.explainedVarianceRatio(0) + p.explainedVarianceRatio(1) > 0.9);
  CHECK(p.explainedVarianceRatio(2) < 0.05);

  // The model's answer: the cosine between two scales' directions is the correlation of their
  // noiseless profiles over the stimuli (both are linear in the two factors).
  std::size_t K = study.scales.size();
  std::vector<std::vector<double>> truth(K);
  for (std::size_t k = 0; k < K; ++k)
    for (std::size_t i = 0; i < study.xs.size(); ++i)
      for (std::size_t j = 0; j < study.ys.size(); ++j) truth[k].push_back(study.truth(k, i, j));
  for (std::size_t a = 0; a < K; ++a)
    for (std::size_t b = a + 1; b < K; ++b) {
      double expected = std::acos(pearson(truth[a], truth[b])) * 180.0 / M_PI;
      double got = angleDeg(p.loadings(Eigen::Index(a), 0), p.loadings(Eigen::Index(a), 1),
                            p.loadings(Eigen::Index(b), 0), p.loadings(Eigen::Index(b), 1));
      INFO(study.scales[a].name << " vs " << study.scales[b].name);
      CHECK(got == Approx(expected).margin(8.0));
    }
  // Named groups: blurry (sharp scale), unpolished and matte (glossy reversed) point together;
  // hazy and coated together, orthogonal to them.
  auto dir = [&](const std::string& name) {
    for (std::size_t j = 0; j < p.variables.size(); ++j)
      if (p.variables[j] == name)
        return std::pair{p.loadings(Eigen::Index(j), 0), p.loadings(Eigen::Index(j), 1)};
    FAIL("no scale " << name);
    return std::pair{0.0, 0.0};
  };
  auto [sx, sy] = dir("sharp");
  auto [px, py] = dir("polished");
  auto [gx, gy] = dir("glossy");
  auto [hx, hy] = dir("hazy");
  auto [cx, cy] = dir("coated");
  CHECK(angleDeg(sx, sy, px, py) < 10);
  CHECK(angleDeg(sx, sy, -gx, -gy) < 10);
  CHECK(angleDeg(hx, hy, cx, cy) < 10);
  CHECK(angleDeg(sx, sy, hx, hy) == Approx(90).margin(10));
  // Both directions are nearly unit length: the plane holds almost all of each scale.
  CHECK(std::hypot(hx, hy) > 0.95);
  CHECK(std::hypot(sx, sy) > 0.95);
}
