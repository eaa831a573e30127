#include "pbm/particle_outcomes.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace st::pbm {

void ParticleOutcomes::add(std::size_t j, double mass, const std::vector<double>& y) {
  if (y.size() != m_classes) throw std::invalid_argument("particle outcome: " + std::to_string(y.size()) + " classes, expected " + std::to_string(m_classes));
  if (j >= m_classes) throw std::invalid_argument("particle outcome: feed class " + std::to_string(j) + " of " + std::to_string(m_classes));
  if (!(mass > 0.0) || !std::isfinite(mass)) throw std::invalid_argument("particle outcome: a particle mass of " + std::to_string(mass) + " kg");
  double sum = 0.0;
  for (std::size_t i = 0; i < m_classes; ++i) {
    if (!(y[i] >= 0.0) || !std::isfinite(y[i])) throw std::invalid_argument("particle outcome: a negative or non-finite mass in class " + std::to_string(i));
    if (i < j && y[i] > 0.0) throw std::invalid_argument("particle outcome: mass in class " + std::to_string(i) + ", coarser than its feed class " + std::to_string(j));
    sum += y[i];
  }
  if (std::abs(sum - mass) > 1e-9 * mass)
    throw std::invalid_argument("particle outcome: " + std::to_string(sum) + " kg collected of a " + std::to_string(mass) + " kg particle");
  m_feed.push_back(j);
  m_mass.push_back(mass);
  m_out.insert(m_out.end(), y.begin(), y.end());
  ++m_count[j];
}

void ParticleOutcomes::append(const ParticleOutcomes& o) {
  if (o.m_classes != m_classes) throw std::invalid_argument("particle outcomes of different class grids");
  m_feed.insert(m_feed.end(), o.m_feed.begin(), o.m_feed.end());
  m_mass.insert(m_mass.end(), o.m_mass.begin(), o.m_mass.end());
  m_out.insert(m_out.end(), o.m_out.begin(), o.m_out.end());
  for (std::size_t j = 0; j < m_classes; ++j) m_count[j] += o.m_count[j];
}

ParticleOutcomes ParticleOutcomes::from_arrays(std::size_t n, const std::vector<std::uint64_t>& feed, const std::vector<double>& mass,
                                               const std::vector<double>& out) {
  if (mass.size() != feed.size() || out.size() != feed.size() * n)
    throw std::invalid_argument("particle outcomes: " + std::to_string(feed.size()) + " classes, " + std::to_string(mass.size()) + " masses and " +
                                std::to_string(out.size()) + " outcome numbers do not fit " + std::to_string(n) + " classes");
  ParticleOutcomes p(n);
  for (std::size_t k = 0; k < feed.size(); ++k)
    p.add(static_cast<std::size_t>(feed[k]), mass[k], std::vector<double>(out.begin() + static_cast<std::ptrdiff_t>(k * n), out.begin() + static_cast<std::ptrdiff_t>((k + 1) * n)));
  return p;
}

Eigen::VectorXd ParticleOutcomes::fed() const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m_classes));
  for (std::size_t k = 0; k < m_feed.size(); ++k) f(static_cast<Eigen::Index>(m_feed[k])) += m_mass[k];
  return f;
}

Eigen::MatrixXd ParticleOutcomes::collected() const {
  const auto n = static_cast<Eigen::Index>(m_classes);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < m_feed.size(); ++k)
    for (std::size_t i = 0; i < m_classes; ++i) c(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(m_feed[k])) += m_out[k * m_classes + i];
  return c;
}

BreakageMatrix ParticleOutcomes::matrix() const {
  const auto n = static_cast<Eigen::Index>(m_classes);
  Eigen::MatrixXd b = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd se = Eigen::MatrixXd::Zero(n, n);
  const Eigen::VectorXd f = fed();
  const Eigen::MatrixXd c = collected();
  for (Eigen::Index j = 0; j < n; ++j)
    if (m_count[static_cast<std::size_t>(j)] > 0) b.col(j) = c.col(j) / f(j);
  // ratio estimator R = sum y / sum m: var(R) ~ sum (y_p - R m_p)^2 / (n (n - 1) mbar^2)
  Eigen::MatrixXd s2 = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < m_feed.size(); ++k) {
    const auto j = static_cast<Eigen::Index>(m_feed[k]);
    for (Eigen::Index i = 0; i < n; ++i) s2(i, j) += std::pow(m_out[k * m_classes + static_cast<std::size_t>(i)] - b(i, j) * m_mass[k], 2);
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto nj = static_cast<double>(m_count[static_cast<std::size_t>(j)]);
    if (nj < 1.0) continue;
    const double mbar = f(j) / nj;
    for (Eigen::Index i = 0; i < n; ++i)
      se(i, j) = nj > 1.0 ? std::sqrt(s2(i, j) / (nj * (nj - 1.0))) / mbar : std::sqrt(std::max(0.0, b(i, j) * (1.0 - b(i, j))));
  }
  BreakageMatrix m(b, 1e-9);
  m.set_standard_errors(se);
  return m;
}

ShareEstimate ParticleOutcomes::share(std::size_t j, std::size_t first_row) const {
  ShareEstimate s;
  s.particles = m_count.at(j);
  if (s.particles == 0) return s;
  double y = 0.0, m = 0.0;
  for (std::size_t k = 0; k < m_feed.size(); ++k)
    if (m_feed[k] == j) {
      for (std::size_t i = first_row; i < m_classes; ++i) y += m_out[k * m_classes + i];
      m += m_mass[k];
    }
  s.mean = y / m;
  if (s.particles < 2) return s;
  double s2 = 0.0;
  for (std::size_t k = 0; k < m_feed.size(); ++k)
    if (m_feed[k] == j) {
      double yk = 0.0;
      for (std::size_t i = first_row; i < m_classes; ++i) yk += m_out[k * m_classes + i];
      s2 += std::pow(yk - s.mean * m_mass[k], 2);
    }
  const auto nj = static_cast<double>(s.particles);
  s.standard_error = std::sqrt(s2 / (nj * (nj - 1.0))) / (m / nj);
  return s;
}

BreakageMatrix ParticleOutcomes::resample(std::mt19937& rng) const {
  const auto n = static_cast<Eigen::Index>(m_classes);
  std::vector<std::vector<std::size_t>> of(m_classes);
  for (std::size_t k = 0; k < m_feed.size(); ++k) of[m_feed[k]].push_back(k);
  Eigen::MatrixXd b = Eigen::MatrixXd::Identity(n, n);
  for (std::size_t j = 0; j < m_classes; ++j) {
    if (of[j].empty()) continue;
    std::uniform_int_distribution<std::size_t> pick(0, of[j].size() - 1);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
    double m = 0.0;
    for (std::size_t d = 0; d < of[j].size(); ++d) {
      const std::size_t k = of[j][pick(rng)];
      for (std::size_t i = 0; i < m_classes; ++i) y(static_cast<Eigen::Index>(i)) += m_out[k * m_classes + i];
      m += m_mass[k];
    }
    b.col(static_cast<Eigen::Index>(j)) = y / m;
  }
  return BreakageMatrix(b, 1e-9);
}

}  // namespace st::pbm
