#pragma once
/// Synthetic impact-test series: no raw data of the thesis exist, so a test series is simulated from a
/// known material model with the scatter the thesis reports (wide and size dependent, section 6.5.2;
/// particle masses scattering within a fraction, section 5.1; fines lost from box 1, eq. 6.4; shots
/// with a lost large fragment, section 6.4; the 1D sorter's shift of Table 6.6). Used to test that
/// `fit-material` recovers what generated the data, and to ship an example CSV.
///
/// Per shot: m0 lognormal about the fraction's mean mass; v normal about the level's nominal velocity;
/// the particle breaks (eq. 6.7 sense) with the material's breakage probability P(E); unbroken
/// particles chip (relative fines in [0, 0.08)), broken ones keep less than 88 % in their own class
/// (and, for the 1D sorter, the next finer one); the two regimes' mean fines are chosen so that the
/// overall mean is the material's relative fines mu(E) exactly where that is feasible (where broken
/// particles must lose their 10 % as fines and mu < 0.1 P, it is not: such shots are clamped and
/// counted). Fines
/// scatter by Beta distributions of concentration kappa (x / x_ref)^gamma; the coarse fragments of
/// broken particles by a Dirichlet about the material's progeny.
#include <cstdint>
#include <string>
#include <vector>

#include "calibration/evaluation.hpp"
#include "calibration/impact_tests.hpp"
#include "core/config.hpp"
#include "core/schema.hpp"
#include "pbm/material.hpp"

namespace st::calibration {

struct GeneratorFraction {
  std::size_t box = 0;               ///< initial size fraction
  std::string batch;                 ///< optional batch label
  double mean_mass = 0.0;            ///< mean initial mass [kg]
  std::vector<double> velocities;    ///< nominal level velocities [m/s]
};

struct GeneratorSpec {
  std::string name;
  std::uint32_t seed = 1;
  std::string material_path;         ///< the truth
  SorterBoxes boxes = SorterBoxes::standard();
  Sorting sorting = Sorting::one_d;
  std::size_t shots_per_level = 50;  ///< valid shots per level; invalid ones come on top
  std::vector<GeneratorFraction> fractions;
  bool pressure_column = true;       ///< write the nominal air-tank pressure of each level
  double mass_sigma = 0.35;          ///< sigma of ln m0 [-]
  double velocity_sd = 0.2;          ///< [m/s]
  double fines_concentration = 6.0;  ///< Beta concentration kappa at the reference size [-]
  double concentration_exponent = 0.7;  ///< gamma: larger particles scatter less [-]
  double reference_size = 0.04;      ///< [m]
  double progeny_concentration = 30.0;  ///< Dirichlet concentration of broken particles' fragments [-]
  double lost_fines = 0.04;          ///< up to this share of the fines is not found in box 1 [-]
  double invalid_share = 0.03;       ///< share of shots that lose a large fragment [-]
  double weighing_sd = 1e-5;         ///< weigh-cell noise [kg]

  static const core::Schema& schema();
  static const core::Schema& scatter_schema();
  static const core::Schema& fraction_schema();
  static GeneratorSpec load(const std::string& path);
  static GeneratorSpec from_node(const core::ConfigNode& root);
};

struct GeneratedSeries {
  ImpactSeries series;
  std::size_t made_invalid = 0;      ///< shots given a lost fragment
  std::size_t clamped = 0;           ///< shots where the material's mu and P were inconsistent with eq. 6.7
};

/// Simulates the series; the same spec and seed give the same shots.
GeneratedSeries generate_impact_tests(const GeneratorSpec& spec, const pbm::Material& truth);

/// The air-tank pressure [Pa] written for a nominal velocity (a plausible monotone cannon curve,
/// p = 0.05 bar (v / (m/s))^2; Figure 6.12 is lost).
double nominal_pressure(double velocity);

}  // namespace st::calibration
