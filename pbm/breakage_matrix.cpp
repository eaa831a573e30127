#include "pbm/breakage_matrix.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace st::pbm {

std::string check_breakage_matrix(const Eigen::MatrixXd& b, double tolerance) {
  if (b.rows() != b.cols() || b.rows() == 0) return fmt::format("matrix is {}x{}, not square", b.rows(), b.cols());
  for (Eigen::Index j = 0; j < b.cols(); ++j) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < b.rows(); ++i) {
      const double v = b(i, j);
      if (!std::isfinite(v)) return fmt::format("entry ({}, {}) is not finite", i, j);
      if (v < -tolerance) return fmt::format("entry ({}, {}) = {:g} is negative", i, j, v);
      if (i < j && std::abs(v) > tolerance)
        return fmt::format("entry ({}, {}) = {:g} is above the diagonal (mass would move to a coarser class)", i, j, v);
      sum += v;
    }
    if (std::abs(sum - 1.0) > std::max(tolerance, 1e-15) * static_cast<double>(b.rows()))
      return fmt::format("column {} sums to {:.15g}, not 1", j, sum);
  }
  return {};
}

BreakageMatrix::BreakageMatrix(Eigen::MatrixXd b, double tolerance) : m_b(std::move(b)) {
  const std::string err = check_breakage_matrix(m_b, tolerance);
  if (!err.empty()) throw std::invalid_argument("invalid breakage matrix: " + err);
  // clean sub-tolerance noise so that the type's invariants hold exactly
  for (Eigen::Index j = 0; j < m_b.cols(); ++j)
    for (Eigen::Index i = 0; i < m_b.rows(); ++i)
      if (i < j || m_b(i, j) < 0.0) m_b(i, j) = 0.0;
  renormalise();
}

BreakageMatrix BreakageMatrix::identity(std::size_t n) {
  BreakageMatrix m;
  m.m_b = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  return m;
}

BreakageMatrix BreakageMatrix::after(const BreakageMatrix& first) const {
  if (first.size() != size()) throw std::invalid_argument("breakage matrices of different sizes");
  BreakageMatrix m;
  m.m_b = (m_b * first.m_b).triangularView<Eigen::Lower>();
  m.renormalise();
  return m;
}

BreakageMatrix BreakageMatrix::power(int n) const {
  if (n < 0) throw std::invalid_argument("negative number of repeated events");
  BreakageMatrix result = identity(size());
  for (int k = 0; k < n; ++k) result = after(result);
  return result;
}

BreakageMatrix BreakageMatrix::scaled(double s) const {
  if (!(s >= 0.0)) throw std::invalid_argument("breakage scale factor must be >= 0");
  const Eigen::Index n = m_b.rows();
  BreakageMatrix m;
  m.m_b = m_b;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double broken = 1.0 - m_b(j, j);  // mass leaving class j
    double s_eff = s;
    if (broken > 0.0 && s * broken > 1.0) s_eff = 1.0 / broken;  // cannot break more than everything
    for (Eigen::Index i = j + 1; i < n; ++i) m.m_b(i, j) = s_eff * m_b(i, j);
    m.m_b(j, j) = 1.0 - s_eff * broken;
  }
  m.renormalise();
  return m;
}

double BreakageMatrix::max_column_error() const {
  double e = 0.0;
  for (Eigen::Index j = 0; j < m_b.cols(); ++j) e = std::max(e, std::abs(m_b.col(j).sum() - 1.0));
  return e;
}

void BreakageMatrix::set_standard_errors(Eigen::MatrixXd se) {
  if (se.rows() != m_b.rows() || se.cols() != m_b.cols())
    throw std::invalid_argument("standard error matrix has a different size");
  m_se = std::move(se);
}

void BreakageMatrix::renormalise() {
  for (Eigen::Index j = 0; j < m_b.cols(); ++j) {
    // put the round-off into the diagonal-most largest entry: the retained mass
    const double err = m_b.col(j).sum() - 1.0;
    Eigen::Index imax = j;
    for (Eigen::Index i = j; i < m_b.rows(); ++i)
      if (m_b(i, j) > m_b(imax, j)) imax = i;
    m_b(imax, j) -= err;
  }
}

}  // namespace st::pbm
