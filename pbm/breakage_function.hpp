#pragma once
/// Breakage functions: what one impact of specific energy E_cs does to a particle of a size class,
/// as registered strategies with their own schemas:
///   logistic_fines  relative return fines from the general logistic curve over E_cs/x^2 (eq. 6.6,
///                   section 6.5.7), breakage probability from a registered probability model, and
///                   the non-fines mass of broken particles spread by a Gaudin-Schuhmann progeny;
///   tn_beta         t10 from eq. 2.38 and the t_n family from the incomplete beta function (eq. 2.39).
/// Fines classes (below the return-fines cut) are not broken further: they are return fines already.
#include <Eigen/Dense>
#include <memory>

#include "pbm/probability.hpp"
#include "core/registry.hpp"
#include "pbm/size_classes.hpp"

namespace st::pbm {

class BreakageFunction {
 public:
  virtual ~BreakageFunction() = default;
  /// Mass fractions [-] (coarsest class first, summing to one) into which a unit mass of class `parent`
  /// goes at one impact of `e_cs` [J/kg]; `e_min` [J/kg] is the class's breakage threshold.
  virtual Eigen::VectorXd column(const SizeClasses& classes, std::size_t parent, double e_cs, double e_min) const = 0;
  /// Mean relative return fines [-] of one impact (for reports and calibration plots).
  virtual double relative_fines(const SizeClasses& classes, std::size_t parent, double e_cs, double e_min) const;
  /// Probability [-] that one impact breaks the particle in the sense of eq. 6.7 (it loses 10 % or
  /// more of its mass from its own class); used by the impact-test generator. Default: the share of
  /// the non-fines mass that leaves the parent class (breakage taken as all or nothing).
  virtual double breakage_probability(const SizeClasses& classes, std::size_t parent, double e_cs, double e_min) const;
  /// Mass fractions [-] over the coarse classes (summing to one) of the non-fines mass of a particle
  /// that broke. Default: the column's non-fines mass below the parent class, renormalised.
  virtual Eigen::VectorXd broken_progeny(const SizeClasses& classes, std::size_t parent, double e_cs,
                                         double e_min) const;
};

using BreakageFunctionRegistry = core::Registry<BreakageFunction>;
const BreakageFunctionRegistry& breakage_functions();

/// Spreads `mass` over classes first..last (inclusive, coarse to fine) by a Gaudin-Schuhmann
/// cumulative passing (d / d_top)^q between `d_bottom` and `d_top` [m]; adds into `column`.
void spread_gaudin_schuhmann(const SizeClasses& classes, std::size_t first, std::size_t last, double d_top,
                             double d_bottom, double q, double mass, Eigen::VectorXd& column);

/// Relative fines of the logistic curve, eq. 6.6: (E0 - E_inf) / (1 + (E/E_t)^p) + E_inf.
double logistic_fines(double scaled_energy, double e0, double e_inf, double e_t, double p);

}  // namespace st::pbm
