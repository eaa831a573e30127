#pragma once
/// A bulk material (a sinter batch): breakage threshold over size (Table 6.1 / Figure 6.6), a
/// registered breakage function, impact-surface factors (section 2.4.3), the temperature effect
/// (Figure 2.14) and continuous degradation (first-order kinetics with a logarithmic time trend,
/// section 2.4.8, and cushioning by fines, section 2.4.2). Read from a material YAML file.
#include <Eigen/Dense>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/schema.hpp"
#include "pbm/breakage_function.hpp"
#include "pbm/breakage_matrix.hpp"
#include "pbm/replacement.hpp"
#include "pbm/size_classes.hpp"

namespace st::pbm {

/// First-order continuous degradation parameters (vibration and abrasion on belts, screens, bunkers).
struct ContinuousDegradation {
  double rate = 0.0;            ///< selection rate at the reference size and zero age [1/s]
  double reference_size = 0.04; ///< [m]
  double size_exponent = 1.0;   ///< S ~ x^alpha [-]
  double log_time = 60.0;       ///< t0 of S(t) = S0 / (1 + t/t0): broken mass grows with ln(1 + t/t0) [s]
  double cushioning = 1.33;     ///< c of S *= max(0, 1 - c w_fines) [-]
  double abrasion_share = 0.7;  ///< share of degraded mass that goes straight to fines [-]
  double progeny_exponent = 1.0;///< Gaudin-Schuhmann q of the rest [-]
  double fines_exponent = 0.7;  ///< q within the fines [-]
};

class Material {
 public:
  /// Reads a material file (see configs/materials/*.yaml and `sintertwin schema`).
  static Material load(const std::string& path);
  static Material from_node(const core::ConfigNode& root);
  /// The schema of the top-level keys (sub-structures are described by their own schemas).
  static const core::Schema& schema();
  static const core::Schema& continuous_schema();
  static const core::Schema& temperature_schema();
  static const core::Schema& threshold_schema();

  const std::string& name() const { return m_name; }
  /// The file it was read from (empty when built from a string).
  const std::string& file() const { return m_file; }
  double density() const { return m_density; }            ///< particle density [kg/m3]
  double bulk_density() const { return m_bulk_density; }  ///< [kg/m3]
  /// Minimum specific impact energy for any breakage of a particle of passing size x [m] -> [J/kg].
  double breakage_threshold(double x) const;
  /// Degradation factor of an impact surface relative to steel; throws std::out_of_range if unknown.
  double surface_factor(const std::string& surface) const;
  std::vector<std::string> surfaces() const;
  /// Breakage multiplier of hot sinter at temperature T [K] (1 at and below the reference temperature).
  double temperature_factor(double temperature) const;
  const BreakageFunction& breakage_function() const { return *m_function; }
  const ContinuousDegradation& continuous() const { return m_continuous; }
  /// Replacement probabilities of the DEM breakage model, one table per breakable parent fraction
  /// (optional key `replacement_probabilities`, written by `sintertwin fit-material`).
  const std::vector<ReplacementTable>& replacement_tables() const { return m_replacement; }
  /// The table whose parent fraction has upper edge `parent_upper` [m]; nullptr if there is none.
  const ReplacementTable* replacement_table(double parent_upper) const;

  /// The breakage matrix of one impact at `e_cs` [J/kg] on a surface of factor `surface_factor`
  /// for material at `temperature` [K].
  BreakageMatrix impact_matrix(const SizeClasses& classes, double e_cs, double surface_factor,
                               double temperature) const;
  /// Daughter distribution b_ij of continuous degradation (zero diagonal; columns of coarse classes
  /// sum to one, fines columns are zero).
  Eigen::MatrixXd continuous_daughters(const SizeClasses& classes) const;

 private:
  std::string m_file;
  std::string m_name;
  double m_density = 3717.0;
  double m_bulk_density = 1642.0;
  std::vector<double> m_threshold_size, m_threshold_energy;
  std::shared_ptr<const BreakageFunction> m_function;
  std::map<std::string, double> m_surfaces;
  double m_t_ref = 298.15, m_t_coeff = 0.0;
  ContinuousDegradation m_continuous;
  std::vector<ReplacementTable> m_replacement;
};

}  // namespace st::pbm
