#pragma once
/// `sintertwin fit-material`: from an evaluated impact-test series to the fits of chapter 6 and a
/// material file for the flowsheet and the DEM breakage model.
///   - absolute return fines per fraction, limited growth (eq. 6.5);
///   - relative return fines per fraction, logistic (eq. 6.6);
///   - the general curve over (E_cs - E_min)/x^2 across fractions and batches (section 6.5.7), the
///     `logistic_fines` breakage function of the material file;
///   - breakage probability per fraction and over all fractions, Weibull and lognormal (6.5.3), the
///     better one by the summed R^2 of the fractions (the thesis's criterion) unless the user chooses;
///   - t_n curves (eq. 2.37) for the n of Table 6.7, pooled over fractions;
///   - the standard deviation of relative fines over energy, exponentially modified Gaussian (Fig. 6.29);
///   - the Gaudin-Schuhmann progeny exponent of broken particles;
///   - replacement probabilities per fraction by constrained piecewise-linear regression (section 10.1).
#include <optional>
#include <string>
#include <vector>

#include "calibration/evaluation.hpp"
#include "calibration/fit.hpp"
#include "core/config.hpp"
#include "pbm/material.hpp"
#include "pbm/replacement.hpp"

namespace st::calibration {

struct CalibrationOptions {
  EvaluationOptions evaluation;
  std::vector<double> breakpoints = {14.0, 49.0};  ///< knots of the replacement tables inside the data [J/kg]
  std::string probability = "auto";               ///< weibull, lognormal or auto (better summed R^2)
  double lognormal_e_max = 2000.0;                ///< E_max of eq. 2.41, held fixed [J/kg]
  std::string zero_anchor = "auto";               ///< own: replacement row at E = 0 is the parent's own class;
                                                  ///< free: fitted; auto: own for sieve classes, free for 1D data
  std::string name;                               ///< material name (default: the CSV file stem)
};

/// t_n curve of one n (eq. 2.37) pooled over the fractions that have it.
struct TnCurve {
  double n = 0;
  std::vector<std::size_t> fractions;
  CurveFit fit;  ///< A [-], b [kg/J]
};

struct FractionFits {
  std::size_t fraction = 0;  ///< box
  double x = 0;              ///< passing size (upper edge) [m]
  double e_min = 0;          ///< breakage threshold from the base material [J/kg]
  CurveFit absolute_fines;   ///< eq. 6.5: a [g], b [kg/J]
  CurveFit relative_fines;   ///< eq. 6.6
  CurveFit weibull;          ///< per fraction: E_c [J/kg], m [-]
  CurveFit lognormal;        ///< per fraction: E50 [J/kg], sigma [-]
  double weibull_global_r2 = 0, lognormal_global_r2 = 0;  ///< R^2 of the all-fraction models on this fraction
  CurveFit fines_std;        ///< EMG peak of the STD of relative fines
  pbm::ReplacementTable replacement;  ///< section 10.1
  double replacement_rss = 0;
};

struct Calibration {
  Evaluation evaluation;
  std::string source;            ///< CSV path
  std::string name;
  std::vector<FractionFits> fractions;
  CurveFit general;              ///< eq. 6.6 over (E - E_min)/x^2: E0, E_inf [-], E_t [J/kg/mm2], p [-]
  CurveFit weibull;              ///< all fractions: E_c,ref [J/kg], m [-], s [-], x_ref [mm]
  CurveFit lognormal;            ///< all fractions: E_inf [J/kg], d0 [mm], phi [-], sigma [-]
  double weibull_r2_sum = 0, lognormal_r2_sum = 0;
  std::string probability;       ///< chosen model
  double lognormal_e_max = 2000; ///< E_max held in the lognormal fits [J/kg]
  CurveFit progeny;              ///< q [-]
  std::vector<TnCurve> tn;
  std::vector<double> knots_inside;  ///< the user's breakpoints
  std::vector<std::string> notes;    ///< warnings for the report
};

/// The base material supplies what impact tests do not measure (density, thresholds, surfaces,
/// temperature and continuous degradation). Default: the thesis values (Table 6.1, section 2.4.3).
std::string default_base_material_yaml();

/// Runs every fit. `base` gives the breakage thresholds E_min(x).
Calibration calibrate(const ImpactSeries& series, const SorterBoxes& boxes, const CalibrationOptions& options,
                      const SorterConversion& conversion, const pbm::Material& base);

/// The material file: the base's keys with the fitted breakage function and replacement tables,
/// and a comment header with every fit and its R^2. The text is checked by loading it as a Material.
std::string material_yaml(const Calibration& c, const core::ConfigNode& base_root);

/// Writes the material file, an HTML report and CSV tables (levels, fits) atomically; nothing is
/// written if anything fails before.
void write_calibration(const Calibration& c, const core::ConfigNode& base_root, const std::string& material_path,
                       const std::string& report_path, const std::string& levels_csv_path);

/// The HTML report with SVG plots (report.cpp).
std::string calibration_report_html(const Calibration& c);

}  // namespace st::calibration
