#pragma once
/// The `breakage:` section of a DEM scenario: which templates break, by which material's replacement
/// probabilities, with which pattern library, force-velocity correlation, delay, energy and damage
/// options. Read and checked when the scenario loads (errors located); the library is built (or read
/// from its HDF5 cache) when the run starts.
///
///   breakage:
///     material: ../../configs/materials/sinter_C.yaml   # pbm material (relative to the scenario)
///     classes: [50 mm, 40 mm, 25 mm, 16 mm, 10 mm, 6.3 mm]  # upper edges, coarsest first
///     breakable: [{template: 40_sinterC}]                # class from the name's leading number
///     levels: 1
///     delay: 50
///     force_velocity: {coefficient: 1673 N s/m, exponent: 0.495}   # or calibration: FILE
///     energy: {model: griffith, surface_energy: 5 J/m2}
///     damage: {model: tavares, gamma: 5}
///     cache: patterns.h5
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/schema.hpp"
#include "dem/breakage_model.hpp"
#include "pbm/material.hpp"

namespace st::dem {

/// Eq. 10.3's parameter a per template: calibrated values by template name, else the power law of
/// Figure 10.12, a = coefficient (m / reference_mass)^exponent.
struct ForceVelocity {
  double coefficient = 1673.0;  ///< [N s/m]; default: the fit of Table 10.3 (sinter B, Hooke, Tables 11.3/11.4)
  double exponent = 0.495;      ///< [-]; the same fit (sinter A's Table 12.3 gives 1659 and 0.496)
  double reference_mass = 1.0;  ///< [kg]
  std::map<std::string, double> per_template;  ///< calibrated a by template name [N s/m]
  double a(const std::string& name, double mass) const;
};

struct BreakageSetup {
  std::string file;                          ///< the scenario (for messages)
  std::shared_ptr<const pbm::Material> material;
  LibraryOptions library;
  std::vector<std::pair<std::string, std::size_t>> roots;  ///< template name, class
  BreakageSettings settings;
  ForceVelocity force_velocity;
  std::vector<double> table_energies;        ///< knots of tables generated from the breakage function [J/kg]
  double surface_factor = 1.0;               ///< of the impact surface for generated tables [-]
  double temperature = 298.15;               ///< [K]
  std::string cache;                         ///< HDF5 pattern cache (absolute), empty: none
  std::map<std::size_t, pbm::ReplacementTable> tables;  ///< per breakable class, made when the section is read

  /// Reads the section; `templates` are the scenario's (checked: known, polyhedral).
  static std::shared_ptr<const BreakageSetup> from_node(const core::ConfigNode& node, const std::string& scenario_file,
                                                        const std::vector<ParticleTemplate>& templates);
  static const core::Schema& schema();
  static const core::Schema& breakable_schema();
  static const core::Schema& calibration_schema();
  static const core::Schema& force_velocity_schema();

  /// Builds the library into `system` (or replays the cache) and the model.
  BreakageModel build(System& system, std::vector<std::string>* notes = nullptr) const;
  /// The replacement table of class `cls`: the material's, or generated from its breakage function.
  pbm::ReplacementTable table_for(std::size_t cls) const;
};

/// Reads a calibration file written by `sintertwin calibrate-force` into `fv`.
void read_force_calibration(const std::string& path, ForceVelocity& fv);

}  // namespace st::dem
