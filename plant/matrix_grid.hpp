#pragma once
/// Breakage matrices over one operating parameter (a bunker's fill level, a belt speed, a mass flow):
/// built at grid points, interpolated linearly between neighbours. A convex combination of two
/// stochastic, lower-triangular matrices is stochastic and lower triangular, and every entry (so every
/// fines fraction) lies between its neighbours' values: the interpolation never overshoots (monotone
/// between grid points). The grid can be refined where the interpolation misses a built matrix by more
/// than the matrices' own standard errors.
#include <functional>
#include <vector>

#include "pbm/breakage_matrix.hpp"

namespace st::plant {

class MatrixGrid {
 public:
  /// Adds a grid point (kept in order); throws std::invalid_argument for a point given twice or a matrix
  /// of another size.
  void add(double x, pbm::BreakageMatrix m);
  std::size_t size() const { return m_x.size(); }
  const std::vector<double>& points() const { return m_x; }
  const pbm::BreakageMatrix& matrix(std::size_t k) const { return m_m.at(k); }
  /// The matrix at x: linear between the neighbouring grid points, the end matrices beyond them; the
  /// standard errors interpolate likewise. Throws std::logic_error on an empty grid.
  pbm::BreakageMatrix at(double x) const;

  /// Fines fraction of column j (rows first_fines and finer) and a conservative standard error of it
  /// (the sum of the entries' standard errors: never below the true one, whatever their covariance).
  static double fines(const pbm::BreakageMatrix& m, std::size_t j, std::size_t first_fines);
  static double fines_error(const pbm::BreakageMatrix& m, std::size_t j, std::size_t first_fines);

  /// An adaptive grid on [lo, hi]: `build` at both ends, then at the midpoint of every interval whose
  /// interpolated fines fractions miss the midpoint's built ones by more than `k` combined standard errors
  /// in some column (k = 2: a 95 % test), recursively, while fewer than `max_points` points exist. Every
  /// matrix built is kept (a midpoint that passes the test is a grid point too).
  static MatrixGrid refine(const std::function<pbm::BreakageMatrix(double)>& build, double lo, double hi, std::size_t first_fines,
                           std::size_t max_points, double k = 2.0);

 private:
  std::vector<double> m_x;
  std::vector<pbm::BreakageMatrix> m_m;
};

}  // namespace st::plant
