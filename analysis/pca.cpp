#include "analysis/pca.hpp"

#include "core/error.hpp"

#include <cmath>

namespace apparatus::analysis {

Eigen::VectorXd applySignConvention(Eigen::MatrixXd& vectors) {
  Eigen::VectorXd signs = Eigen::VectorXd::Ones(vectors.cols());
  for (Eigen::Index c = 0; c < vectors.cols(); ++c) {
    Eigen::Index best = 0;
    for (Eigen::Index r = 1; r < vectors.rows(); ++r)
      // A relative margin keeps round-off from choosing between entries equal in magnitude.
      if (std::abs(vectors(r, c)) > std::abs(vectors(best, c)) * (1 + 1e-12)) best = r;
    if (vectors.rows() > 0 && vectors(best, c) < 0) {
      vectors.col(c) *= -1.0;
      signs(c) = -1.0;
    }
  }
  return signs;
}

Pca principalComponents(const Eigen::MatrixXd& data, const std::vector<std::string>& variables,
                        const std::vector<std::string>& observations, PcaMatrix matrix) {
  APPARATUS_CHECK_EQ(std::size_t(data.cols()), variables.size());
  APPARATUS_CHECK_EQ(std::size_t(data.rows()), observations.size());
  Pca out;
  out.matrix = matrix;
  std::vector<Eigen::Index> rows, cols;
  for (Eigen::Index r = 0; r < data.rows(); ++r)
    if (data.row(r).allFinite()) rows.push_back(r);
  if (rows.size() < 2)
    throw core::Error("analysis.pca-too-small",
                      "PCA needs at least two stimuli with a mean rating on every scale", {},
                      "check the exclusions and that the study holds rating responses");
  for (Eigen::Index c = 0; c < data.cols(); ++c) {
    double m = 0;
    for (auto r : rows) m += data(r, c);
    m /= double(rows.size());
    double ss = 0;
    for (auto r : rows) ss += (data(r, c) - m) * (data(r, c) - m);
    double sd = std::sqrt(ss / double(rows.size() - 1));
    if (matrix == PcaMatrix::Correlation && !(sd > 1e-12 * std::max(1.0, std::abs(m))))
      out.droppedVariables.push_back(variables[std::size_t(c)]);
    else
      cols.push_back(c);
  }
  if (cols.size() < 2)
    throw core::Error("analysis.pca-too-small",
                      "PCA needs at least two scales that vary across stimuli", {},
                      "a scale rated the same for every stimulus carries no direction");
  auto n = Eigen::Index(rows.size()), p = Eigen::Index(cols.size());
  Eigen::MatrixXd x(n, p);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < p; ++j) x(i, j) = data(rows[std::size_t(i)], cols[std::size_t(j)]);
  for (auto r : rows) out.observations.push_back(observations[std::size_t(r)]);
  for (auto c : cols) out.variables.push_back(variables[std::size_t(c)]);

  out.means = x.colwise().mean().transpose();
  Eigen::MatrixXd centred = x.rowwise() - out.means.transpose();
  out.sds = (centred.colwise().squaredNorm() / double(n - 1)).cwiseSqrt().transpose();
  Eigen::MatrixXd z = centred;
  if (matrix == PcaMatrix::Correlation)
    for (Eigen::Index j = 0; j < p; ++j) z.col(j) /= out.sds(j);
  Eigen::MatrixXd c = (z.transpose() * z) / double(n - 1);
  c = 0.5 * (c + c.transpose());

  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(c);
  APPARATUS_CHECK(solver.info() == Eigen::Success);
  out.eigenvalues = solver.eigenvalues().reverse().cwiseMax(0.0);
  out.eigenvectors = solver.eigenvectors().rowwise().reverse();
  applySignConvention(out.eigenvectors);
  double total = out.eigenvalues.sum();
  out.explainedVarianceRatio = total > 0 ? Eigen::VectorXd(out.eigenvalues / total)
                                         : Eigen::VectorXd::Zero(p);
  out.loadings.resize(p, p);
  for (Eigen::Index j = 0; j < p; ++j)
    for (Eigen::Index k = 0; k < p; ++k) {
      double scale = matrix == PcaMatrix::Correlation ? 1.0 : out.sds(j);
      out.loadings(j, k) =
          scale > 0 ? out.eigenvectors(j, k) * std::sqrt(out.eigenvalues(k)) / scale : 0.0;
    }
  out.scores = z * out.eigenvectors;
  return out;
}

}  // namespace apparatus::analysis
