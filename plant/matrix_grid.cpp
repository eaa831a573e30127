#include "plant/matrix_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace st::plant {

void MatrixGrid::add(double x, pbm::BreakageMatrix m) {
  if (!std::isfinite(x)) throw std::invalid_argument("MatrixGrid: a grid point that is not a number");
  if (!m_m.empty() && m.size() != m_m.front().size()) throw std::invalid_argument("MatrixGrid: matrices of different sizes");
  const auto it = std::lower_bound(m_x.begin(), m_x.end(), x);
  if (it != m_x.end() && *it == x) throw std::invalid_argument("MatrixGrid: the grid point " + std::to_string(x) + " twice");
  const auto k = it - m_x.begin();
  m_x.insert(it, x);
  m_m.insert(m_m.begin() + k, std::move(m));
}

pbm::BreakageMatrix MatrixGrid::at(double x) const {
  if (m_x.empty()) throw std::logic_error("MatrixGrid: no grid point");
  if (x <= m_x.front()) return m_m.front();
  if (x >= m_x.back()) return m_m.back();
  const auto hi = static_cast<std::size_t>(std::upper_bound(m_x.begin(), m_x.end(), x) - m_x.begin());
  const std::size_t lo = hi - 1;
  const double w = (x - m_x[lo]) / (m_x[hi] - m_x[lo]);
  const pbm::BreakageMatrix& a = m_m[lo];
  const pbm::BreakageMatrix& b = m_m[hi];
  pbm::BreakageMatrix m((1.0 - w) * a.matrix() + w * b.matrix(), 1e-9);
  if (a.standard_errors() && b.standard_errors()) m.set_standard_errors((1.0 - w) * *a.standard_errors() + w * *b.standard_errors());
  return m;
}

double MatrixGrid::fines(const pbm::BreakageMatrix& m, std::size_t j, std::size_t first_fines) {
  double f = 0.0;
  for (std::size_t i = first_fines; i < m.size(); ++i) f += m(i, j);
  return f;
}

double MatrixGrid::fines_error(const pbm::BreakageMatrix& m, std::size_t j, std::size_t first_fines) {
  if (!m.standard_errors()) return 0.0;
  double s = 0.0;
  for (std::size_t i = first_fines; i < m.size(); ++i) s += (*m.standard_errors())(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  return s;
}

MatrixGrid MatrixGrid::refine(const std::function<pbm::BreakageMatrix(double)>& build, double lo, double hi, std::size_t first_fines,
                              std::size_t max_points, double k) {
  if (!(hi > lo)) throw std::invalid_argument("MatrixGrid::refine: an empty range");
  MatrixGrid g;
  g.add(lo, build(lo));
  g.add(hi, build(hi));
  // intervals to test, widest first (a stack of [a, b] by value)
  std::vector<std::pair<double, double>> todo{{lo, hi}};
  while (!todo.empty() && g.size() < max_points) {
    std::sort(todo.begin(), todo.end(), [](const auto& p, const auto& q) { return p.second - p.first < q.second - q.first; });
    const auto [a, b] = todo.back();
    todo.pop_back();
    const double mid = 0.5 * (a + b);
    const pbm::BreakageMatrix guess = g.at(mid);
    pbm::BreakageMatrix built = build(mid);
    bool misses = false;
    for (std::size_t j = 0; j < first_fines && !misses; ++j) {
      const double d = std::abs(fines(built, j, first_fines) - fines(guess, j, first_fines));
      const double se = std::hypot(fines_error(built, j, first_fines), fines_error(guess, j, first_fines));
      misses = d > k * se && d > 1e-12;
    }
    g.add(mid, std::move(built));
    if (misses) {
      todo.emplace_back(a, mid);
      todo.emplace_back(mid, b);
    }
  }
  return g;
}

}  // namespace st::plant
