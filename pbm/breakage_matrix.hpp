#pragma once
/// A breakage (transfer) matrix of one event: column j is the size distribution that a unit mass of
/// class j becomes. Lower triangular (nothing grows), non-negative, every column sums to one.
/// Analytic material models, matrix files and (later) DEM runs fill it through the same type.
#include <Eigen/Dense>
#include <optional>
#include <string>

namespace st::pbm {

class BreakageMatrix {
 public:
  BreakageMatrix() = default;
  /// Takes a matrix and checks it (throws std::invalid_argument describing the first violation).
  explicit BreakageMatrix(Eigen::MatrixXd b, double tolerance = 1e-12);
  static BreakageMatrix identity(std::size_t n);

  std::size_t size() const { return static_cast<std::size_t>(m_b.rows()); }
  const Eigen::MatrixXd& matrix() const { return m_b; }
  double operator()(std::size_t i, std::size_t j) const { return m_b(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)); }

  /// This event after `first` (apply `first`, then this): the product this * first.
  BreakageMatrix after(const BreakageMatrix& first) const;
  /// `n` repeated events (eq. 2.31 for the diagonal): B^n.
  BreakageMatrix power(int n) const;
  /// Scales the breakage of the event by `s` >= 0: I + s (B - I), clamped so the diagonal stays >= 0.
  /// Used for impact surfaces (s = 0.34 onto a sinter bed, section 2.4.3) and hot sinter.
  BreakageMatrix scaled(double s) const;
  /// Applies the event to class masses (any unit).
  Eigen::VectorXd apply(const Eigen::VectorXd& masses) const { return m_b * masses; }

  /// Largest |column sum - 1| (a conservation diagnostic).
  double max_column_error() const;
  /// Standard errors of the entries when the matrix is an estimate (DEM); empty for analytic ones.
  const std::optional<Eigen::MatrixXd>& standard_errors() const { return m_se; }
  void set_standard_errors(Eigen::MatrixXd se);

  /// Renormalises every column to sum exactly to one (after products accumulate round-off).
  void renormalise();

 private:
  Eigen::MatrixXd m_b;
  std::optional<Eigen::MatrixXd> m_se;
};

/// Checks a matrix and returns an empty string or the first violation ("column 3 sums to 0.98").
std::string check_breakage_matrix(const Eigen::MatrixXd& b, double tolerance);

}  // namespace st::pbm
