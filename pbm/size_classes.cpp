#include "pbm/size_classes.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace st::pbm {

SizeClasses::SizeClasses(std::vector<double> edges, double fines_cut) : m_cut(fines_cut) {
  if (edges.size() < 3) throw std::invalid_argument("size classes need at least three edges (two classes)");
  for (std::size_t i = 0; i + 1 < edges.size(); ++i)
    if (!(edges[i + 1] > edges[i])) throw std::invalid_argument("size class edges must be strictly increasing");
  if (edges.front() < 0.0) throw std::invalid_argument("size class edges must not be negative");
  std::size_t cut_index = edges.size();
  for (std::size_t i = 0; i < edges.size(); ++i)
    if (std::abs(edges[i] - fines_cut) <= 1e-9 * std::max(1.0, fines_cut)) cut_index = i;
  if (cut_index == edges.size() || cut_index == 0 || cut_index == edges.size() - 1)
    throw std::invalid_argument(fmt::format("the return-fines cut {:g} mm must be an inner class edge",
                                            fines_cut * 1e3));
  const std::size_t n = edges.size() - 1;
  for (std::size_t k = 0; k < n; ++k) {
    m_upper.push_back(edges[n - k]);
    m_lower.push_back(edges[n - k - 1]);
  }
  // classes with upper <= cut are fines; the coarsest of them has upper == cut
  m_first_fines = n - cut_index;
}

SizeClasses SizeClasses::standard() {
  return SizeClasses({0.0, 6.3e-3, 10e-3, 16e-3, 25e-3, 40e-3, 50e-3, 100e-3}, 6.3e-3);
}

SizeClasses SizeClasses::from_uppers(const std::vector<double>& u, double fines_cut) {
  if (u.size() < 2) throw std::invalid_argument("size classes: at least two classes");
  for (std::size_t k = 1; k < u.size(); ++k)
    if (!(u[k] < u[k - 1] && u[k] > 0.0)) throw std::invalid_argument("size classes: upper edges decreasing (coarsest first) and positive");
  std::vector<double> edges{0.0};
  for (std::size_t k = u.size(); k-- > 0;) edges.push_back(u[k]);
  return SizeClasses(edges, fines_cut > 0.0 ? fines_cut : u.back());
}

std::size_t ascending_class_index(const std::vector<double>& upper_ascending, double size) {
  std::size_t k = 0;
  while (k < upper_ascending.size() && size > upper_ascending[k] * (1.0 + 1e-9)) ++k;
  return k;
}

std::size_t SizeClasses::index_of(double x) const {
  // m_upper is descending: walk from the finest class up
  for (std::size_t k = m_upper.size(); k-- > 0;)
    if (!(x > m_upper[k] * (1.0 + 1e-9))) return k;
  return m_upper.size();
}

double SizeClasses::mean_size(std::size_t i) const {
  return m_lower[i] > 0.0 ? std::sqrt(m_lower[i] * m_upper[i]) : 0.5 * m_upper[i];
}

std::string SizeClasses::label(std::size_t i) const {
  if (m_lower[i] <= 0.0) return fmt::format("<{:g} mm", m_upper[i] * 1e3);
  return fmt::format("{:g}-{:g} mm", m_lower[i] * 1e3, m_upper[i] * 1e3);
}

std::vector<double> SizeClasses::edges() const {
  std::vector<double> e;
  e.push_back(m_lower.back());
  for (std::size_t k = size(); k-- > 0;) e.push_back(m_upper[k]);
  return e;
}

}  // namespace st::pbm
