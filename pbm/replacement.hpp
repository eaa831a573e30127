#pragma once
/// Replacement probabilities of the particle-replacement breakage model (thesis section 10.1,
/// Figure 10.3): for one parent size fraction, the probability of each resulting size class
/// (equal to the mean mass fraction of that class after one impact), piecewise linear in the
/// mass-specific impact energy E_cs. Produced by `sintertwin fit-material`, read from the material
/// file's `replacement_probabilities` list by the DEM breakage model.
///
/// YAML (one entry per breakable parent fraction):
///   - fraction: [25 mm, 40 mm]                          # lower and upper edge of the parent
///     classes: [40 mm, 25 mm, 16 mm, 10 mm, 6.3 mm]     # upper edges of the resulting classes,
///                                                       # coarsest (the parent's own) first; the last
///                                                       # class reaches down to 0 (the fines)
///     energy: [0 J/kg, 14 J/kg, 49 J/kg, 103 J/kg]      # knots, increasing
///     probability:                                      # one row per knot, one column per class,
///       - [1, 0, 0, 0, 0]                               # non-negative, each row summing to one
///       - ...
/// Between knots the probabilities are interpolated linearly, beyond the last knot they are held,
/// so they are non-negative and sum to one at every energy.
#include <Eigen/Dense>
#include <ostream>
#include <string>
#include <vector>

#include "core/config.hpp"

namespace st::pbm {

/// Linear interpolation between the rows of `values` (one row per knot, knots increasing) at `x`,
/// holding the first and last rows outside the knots.
Eigen::VectorXd interpolate_rows(const std::vector<double>& knots, const Eigen::MatrixXd& values, double x);

class ReplacementTable {
 public:
  ReplacementTable() = default;
  /// Checks the table (throws std::invalid_argument naming the problem); rows are renormalised.
  ReplacementTable(double parent_lower, double parent_upper, std::vector<double> class_upper,
                   std::vector<double> energy, Eigen::MatrixXd probability);
  /// Reads one list entry; errors are located.
  static ReplacementTable from_node(const core::ConfigNode& node);

  double parent_lower() const { return m_parent_lower; }   ///< [m]
  double parent_upper() const { return m_parent_upper; }   ///< [m]
  /// Upper edges of the resulting classes [m], coarsest first; class k spans class_lower(k)..class_upper()[k].
  const std::vector<double>& class_upper() const { return m_class_upper; }
  double class_lower(std::size_t k) const { return k + 1 < m_class_upper.size() ? m_class_upper[k + 1] : 0.0; }
  std::size_t n_classes() const { return m_class_upper.size(); }
  const std::vector<double>& energy() const { return m_energy; }   ///< knots [J/kg]
  const Eigen::MatrixXd& probability() const { return m_probability; }  ///< knots x classes [-]
  /// Probabilities [-] of the resulting classes at `e_cs` [J/kg].
  Eigen::VectorXd at(double e_cs) const;
  /// Writes the entry as a YAML list item indented by `indent` spaces.
  void write_yaml(std::ostream& out, int indent) const;

 private:
  double m_parent_lower = 0.0, m_parent_upper = 0.0;
  std::vector<double> m_class_upper;
  std::vector<double> m_energy;
  Eigen::MatrixXd m_probability;
};

}  // namespace st::pbm
