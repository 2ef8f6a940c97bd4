#include "analysis/surface_fit.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace apparatus::analysis {

namespace {
int termCount(int degree) { return (degree + 1) * (degree + 2) / 2; }
}  // namespace

PolynomialSurface::PolynomialSurface(std::span<const double> x, std::span<const double> y,
                                     std::span<const double> z, int degree)
    : m_degree(degree) {
  APPARATUS_CHECK(x.size() == y.size() && y.size() == z.size());
  APPARATUS_CHECK_GE(degree, 0);
  auto [xmin, xmax] = std::minmax_element(x.begin(), x.end());
  auto [ymin, ymax] = std::minmax_element(y.begin(), y.end());
  if (x.empty() || int(x.size()) < termCount(degree))
    throw core::Error("analysis.surface-too-few-points",
                      fmt::format("a degree-{} surface needs at least {} points, got {}", degree,
                                  termCount(degree), x.size()));
  m_x0 = 0.5 * (*xmin + *xmax);
  m_y0 = 0.5 * (*ymin + *ymax);
  m_xScale = *xmax > *xmin ? 2.0 / (*xmax - *xmin) : 1.0;
  m_yScale = *ymax > *ymin ? 2.0 / (*ymax - *ymin) : 1.0;
  auto n = Eigen::Index(x.size());
  Eigen::MatrixXd a(n, termCount(degree));
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.row(i) = basis(x[std::size_t(i)], y[std::size_t(i)]).transpose();
    b(i) = z[std::size_t(i)];
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < a.cols())
    throw core::Error("analysis.surface-too-few-points",
                      fmt::format("the stimulus space does not determine a degree-{} surface "
                                  "(rank {} of {}); it needs at least {} distinct levels per axis",
                                  degree, qr.rank(), a.cols(), degree + 1));
  m_coefficients = qr.solve(b);
  Eigen::VectorXd residual = a * m_coefficients - b;
  double ssTotal = (b.array() - b.mean()).square().sum();
  m_rSquared = ssTotal > 0 ? 1.0 - residual.squaredNorm() / ssTotal : 1.0;
}

Eigen::VectorXd PolynomialSurface::basis(double x, double y) const {
  double u = (x - m_x0) * m_xScale, v = (y - m_y0) * m_yScale;
  Eigen::VectorXd out(termCount(m_degree));
  int t = 0;
  for (int total = 0; total <= m_degree; ++total)
    for (int j = 0; j <= total; ++j) out(t++) = std::pow(u, total - j) * std::pow(v, j);
  return out;
}

double PolynomialSurface::operator()(double x, double y) const {
  return basis(x, y).dot(m_coefficients);
}

}  // namespace apparatus::analysis
