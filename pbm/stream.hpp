#pragma once
/// A material stream: mass flow per size class, temperature, and the attribution of its return fines
/// to the unit that made them (so that every tonne of return fines is traced to its origin).
#include <Eigen/Dense>

#include "pbm/breakage_matrix.hpp"
#include "pbm/size_classes.hpp"

namespace st::pbm {

struct Stream {
  Eigen::VectorXd mass;          ///< mass flow per class [kg/s] (or mass [kg] for holdups), coarsest first
  Eigen::MatrixXd fines_origin;  ///< fines per (origin unit, fines class) [kg/s]; column sums equal the fines of `mass`
  double temperature = 298.15;   ///< [K]

  /// An empty stream for `classes` with `n_origins` attribution rows.
  static Stream empty(const SizeClasses& classes, std::size_t n_origins);
  /// A stream of `total` [kg/s] with mass fractions `psd` whose fines are attributed to `origin`.
  static Stream from_psd(const SizeClasses& classes, std::size_t n_origins, double total,
                         const Eigen::VectorXd& psd, std::size_t origin, double temperature);

  double total() const { return mass.sum(); }           ///< [kg/s]
  double fines() const { return fines_origin.sum(); }   ///< [kg/s] below the return-fines cut
  Eigen::VectorXd psd() const;                          ///< mass fractions (zero vector for an empty stream)
  std::size_t n_origins() const { return static_cast<std::size_t>(fines_origin.rows()); }

  /// Adds another stream (temperature mixed by mass).
  void add(const Stream& other);
  /// Scales every flow by `s` (temperature unchanged).
  Stream scaled(double s) const;
  /// Applies a breakage event; fines made from coarse classes are attributed to `origin`.
  void apply(const BreakageMatrix& b, const SizeClasses& classes, std::size_t origin);
  /// The part of this stream that a per-class fraction `to_first` sends to the first outlet; the
  /// other outlet is returned in `rest`. Exact: first + rest == this, class by class and origin by origin.
  Stream split(const Eigen::VectorXd& to_first, const SizeClasses& classes, Stream& rest) const;
  /// Largest inconsistency between `fines_origin` and the fines classes of `mass` [kg/s].
  double attribution_error(const SizeClasses& classes) const;
};

}  // namespace st::pbm
