#pragma once
/// A material stream: mass flow per size class, temperature, and the attribution of its mass to the
/// units responsible for it reaching the return fines, so that every tonne of return fines is traced to
/// exactly one origin however it travels:
///  - fines (below the cut) belong to the unit that made them (the source for its own fines);
///  - coarse mass that a screen sent into its undersize is "misplaced by" that screen until it breaks
///    (what it breaks into belongs to the unit that broke it) or another screen puts it back on the
///    oversize; coarse mass that no screen misplaced is unmarked.
#include <Eigen/Dense>

#include "pbm/breakage_matrix.hpp"
#include "pbm/size_classes.hpp"

namespace st::pbm {

struct Stream {
  Eigen::VectorXd mass;          ///< mass flow per class [kg/s] (or mass [kg] for holdups), coarsest first
  Eigen::MatrixXd fines_origin;  ///< fines per (origin unit, fines class) [kg/s]; column sums equal the fines of `mass`
  Eigen::MatrixXd misplaced;     ///< coarse mass per (screen that misplaced it, coarse class) [kg/s]; column sums
                                 ///< at most the coarse classes of `mass` (the rest is unmarked)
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
  /// Applies a breakage event; fines made from coarse classes are attributed to `origin`; misplaced coarse
  /// mass that stays coarse stays misplaced by its screen.
  void apply(const BreakageMatrix& b, const SizeClasses& classes, std::size_t origin);
  /// A screen's undersize: every unmarked coarse tonne becomes misplaced by `screen` (marks kept).
  void mark_misplaced(std::size_t screen);
  /// A screen's oversize: coarse mass back on its way is no longer misplaced.
  void clear_misplaced() { misplaced.setZero(); }
  /// Coarse mass per class that no screen misplaced [kg/s] (coarse classes of `mass` less the marks).
  Eigen::VectorXd unmarked_coarse() const;
  /// The part of this stream that a per-class fraction `to_first` sends to the first outlet; the
  /// other outlet is returned in `rest`. Exact: first + rest == this, class by class and origin by origin.
  Stream split(const Eigen::VectorXd& to_first, const SizeClasses& classes, Stream& rest) const;
  /// Largest inconsistency between `fines_origin` and the fines classes of `mass`, or marks that exceed the
  /// coarse mass or are negative [kg/s].
  double attribution_error(const SizeClasses& classes) const;
};

}  // namespace st::pbm
