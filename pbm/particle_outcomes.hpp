#pragma once
/// A breakage matrix estimated from particles (a DEM run, a drop-test series): every fed particle of feed
/// class j ends as masses in the classes. The matrix is the ratio estimate
///
///   B_ij = sum_p y_pi / sum_p m_p   over the particles p of class j  (y_pi: its mass ending in class i),
///
/// its standard errors are the ratio estimator's (delta method), and a bootstrap draw resamples each
/// column's particles with replacement, so a draw keeps the column's correlations (a particle that makes
/// fines makes fewer coarse fragments) and conserves mass exactly as the estimate does.
#include <Eigen/Dense>
#include <cstdint>
#include <random>
#include <vector>

#include "pbm/breakage_matrix.hpp"

namespace st::pbm {

/// A share of a column and its uncertainty.
struct ShareEstimate {
  double mean = 0.0;            ///< mass fraction [-]
  double standard_error = 0.0;  ///< [-]
  std::size_t particles = 0;    ///< the sample [-]
  /// Half width of the normal 95 % interval [-].
  double half_width95() const { return 1.959963984540054 * standard_error; }
};

class ParticleOutcomes {
 public:
  ParticleOutcomes() = default;
  explicit ParticleOutcomes(std::size_t classes) : m_classes(classes), m_count(classes, 0) {}

  /// Adds a particle of `feed_class` and `mass` [kg] whose material ended as `collected` [kg per class];
  /// throws std::invalid_argument when the outcome does not conserve the particle's mass (1e-9 relative),
  /// puts mass into a coarser class than the feed class, or has the wrong size.
  void add(std::size_t feed_class, double mass, const std::vector<double>& collected);
  /// Appends another sample of the same classes (replicates joined in order).
  void append(const ParticleOutcomes& other);

  std::size_t classes() const { return m_classes; }
  std::size_t size() const { return m_feed.size(); }          ///< particles [-]
  std::size_t count(std::size_t feed_class) const { return m_count.at(feed_class); }  ///< particles of a class [-]
  const std::vector<std::uint64_t>& feed_classes() const { return m_feed; }
  const std::vector<double>& masses() const { return m_mass; }                  ///< [kg]
  /// Row-major (particle, class) masses [kg].
  const std::vector<double>& outcomes() const { return m_out; }
  /// Rebuilds from stored arrays (a cache file); the same checks as add().
  static ParticleOutcomes from_arrays(std::size_t classes, const std::vector<std::uint64_t>& feed, const std::vector<double>& mass,
                                      const std::vector<double>& outcomes);

  /// The estimate with its standard errors; identity columns for classes without particles.
  BreakageMatrix matrix() const;
  /// Mass fed per class [kg].
  Eigen::VectorXd fed() const;
  /// Mass collected per (class, feed class) [kg].
  Eigen::MatrixXd collected() const;
  /// The share of feed class j that ends in classes first_row and finer (the fines fraction when
  /// first_row is the first fines class), with the ratio estimator's standard error.
  ShareEstimate share(std::size_t j, std::size_t first_row) const;
  /// A bootstrap draw of the matrix: each column from its particles drawn with replacement (seeded).
  BreakageMatrix resample(std::mt19937& rng) const;

 private:
  std::size_t m_classes = 0;
  std::vector<std::uint64_t> m_feed;
  std::vector<double> m_mass;
  std::vector<double> m_out;
  std::vector<std::size_t> m_count;
};

}  // namespace st::pbm
