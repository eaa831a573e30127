#pragma once
/// Calibration of the breakage model's inputs by simulated impact tests (sections 10.4 and 10.5):
///   calibrate_force        for each breakable body (the roots and every breakable fragment), `impacts`
///                          particles in random orientation hit a plate at each velocity; the median of
///                          their peak compressive forces gives a of eq. 10.3 (least squares through the
///                          origin), and a over mass gives the power law of Figure 10.12;
///   calibrate_restitution  the pair restitution of the contact law that makes the polyhedra rebound
///                          with a measured coefficient (normal rebound speed over impact speed, mean over
///                          random orientations), found by bisection.
/// Both run on the scenario's materials, pairs, contact model and time step, without gravity, with the
/// particles far enough apart never to touch each other; every orientation comes from one mt19937.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/scenario.hpp"

namespace st::dem {

struct ImpactOptions {
  std::vector<double> velocities{6.0, 12.0, 18.0, 24.0};  ///< impact speeds [m/s]
  int impacts = 1000;                                     ///< particles per speed [-]
  std::uint32_t seed = 1;                                 ///< orientations [-]
  std::string wall_material;                              ///< the plate (default: the first wall's)
  /// At most this many breakable bodies of each (class, level) are impact-tested (the roots always); the
  /// others take the power law a(m) fitted to the tested ones (Figure 10.12). 0: every body [-].
  int per_class_level = 0;
  /// Threads of each impact system (the impacts are the same on any number) [-].
  int threads = 1;
};

/// One template's impacts.
struct TemplateForce {
  std::string name;
  double mass = 0.0;                  ///< [kg]
  std::vector<double> median_force;   ///< per velocity [N]
  double a = 0.0;                     ///< eq. 10.3 [N s/m]
  double r2 = 0.0;                    ///< of the line through the origin [-]
};

struct ForceCalibrationResult {
  std::vector<double> velocities;     ///< [m/s]
  int impacts = 0;
  std::vector<TemplateForce> templates;
  double coefficient = 0.0;           ///< a = coefficient (m / 1 kg)^exponent [N s/m]
  double exponent = 0.5;              ///< [-] (held at 0.5, sqrt(k m), when only one mass is calibrated)
  double r2 = 0.0;                    ///< of the log-log fit [-]
};

using CalibrationProgress = std::function<void(const std::string& what, std::size_t done, std::size_t total)>;

/// Peak compressive force of each of `impacts` random orientations of template `t` hitting a plane of
/// `wall_material` at `speed` [N], in particle order; `rebound` receives each normal rebound speed over
/// the impact speed [-].
std::vector<double> impact_peak_forces(const MaterialTable& materials, const ContactModel& model, const ParticleTemplate& t,
                                       int wall_material, double speed, double dt, int impacts, std::mt19937& rng,
                                       std::vector<double>* rebound = nullptr, int threads = 1);


/// The breakage section's bodies (or, without one, every polyhedral template).
ForceCalibrationResult calibrate_force(const Scenario& s, const ImpactOptions& options, const CalibrationProgress& progress = {});
/// Writes the calibration file that a scenario's `breakage.calibration` reads (atomically).
void write_force_calibration(const std::string& path, const ForceCalibrationResult& r, const std::string& scenario);

struct RestitutionResult {
  double pair_restitution = 0.0;   ///< the contact law's e to use [-]
  double measured = 0.0;           ///< the simulated polyhedra's mean rebound coefficient with it [-]
  std::vector<std::pair<double, double>> iterations;  ///< (law e, simulated rebound)
};
/// Bisection on the pair restitution of `tmpl`'s material against `wall_material` for a target rebound.
RestitutionResult calibrate_restitution(const Scenario& s, const std::string& tmpl, double target, double speed, int impacts,
                                        const std::string& wall_material, std::uint32_t seed, const CalibrationProgress& progress = {});

}  // namespace st::dem
