#pragma once
/// Transfer points, as other libraries see them. A transfer unit is a registered device (its geometry keys)
/// plus a registered matrix source that turns the public description of the point, a TransferSpec, into its
/// breakage matrix:
///   analytic  the device's impacts and the material's breakage function (this library);
///   file      a CSV matrix (this library);
///   dem       a polyhedral-breakage DEM run of the point (registered by the coupling library; plant never
///             links the DEM).
/// The flowsheet key is `matrix`: a source name, or a map with `source` and the source's own keys.
#include <Eigen/Dense>

#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/registry.hpp"
#include "pbm/breakage_matrix.hpp"
#include "pbm/material.hpp"

namespace st::plant {

/// The geometry a device works with (SI).
struct TransferGeometry {
  double drop_height = 0.0;      ///< total height from the discharge pulley to the receiving surface [m]
  double feed_speed = 0.0;       ///< speed of the discharging belt [m/s]
  double receiving_speed = 0.0;  ///< speed of the receiving belt [m/s]
  double feed_incline = 0.0;     ///< incline of the discharging belt at its head pulley, rising forward [rad]
  double receiving_incline = 0.0;  ///< incline of the receiving belt, rising in its running direction [rad]
  std::string surface;           ///< receiving surface (a surface of the material)
};

/// The stream's velocity (along the discharging belt x, up z) where it lands `drop` below the head pulley,
/// having left it along the belt's incline: (v cos a_f, -sqrt((v sin a_f)^2 + 2 g drop)) [m/s]. The
/// analytic devices and the DEM scenes take it from here.
Eigen::Vector2d landing_velocity(const TransferGeometry& g, double drop);
/// The speed of a dynamic chute's chains: the receiving belt's, or the feed's when nothing receives the
/// stream on a belt [m/s].
double chain_speed(const TransferGeometry& g);

/// One impact of the analytic model: speeds normal and tangential to the surface hit.
struct Impact {
  std::string what;              ///< "baffle plate", "receiving surface", ...
  double normal_speed = 0.0;     ///< [m/s]
  double tangential_speed = 0.0; ///< [m/s]
  std::string surface;           ///< material surface name
};

/// The impacts that damaged a transfer point's feed: counts by what gave the impact (a device part, the
/// receiving surface, other particles), by feed class and by specific impact energy E_cs; a DEM matrix
/// carries the breakage model's judged impacts (every decision on a feed body, E_cs from its peak force).
struct ImpactSpectrum {
  std::vector<double> edges;       ///< E_cs bin edges, increasing [J/kg]; the end bins also take what lies beyond
  std::vector<std::string> parts;  ///< what gave the peak force: wall names, then "particles"
  std::size_t classes = 0;         ///< feed classes (the flowsheet's) [-]
  std::vector<double> counts;      ///< impacts per (part, class, bin), row major [-]
  std::vector<double> particles;   ///< fed particles per class (impacts per particle = counts / particles) [-]

  /// Empty spectrum of `parts` over `classes` with `bins` log-spaced bins from `lo` to `hi` [J/kg].
  static ImpactSpectrum log_bins(std::vector<std::string> parts, std::size_t classes, double lo, double hi, std::size_t bins);
  std::size_t bins() const { return edges.empty() ? 0 : edges.size() - 1; }
  std::size_t bin_of(double e_cs) const;
  double& at(std::size_t part, std::size_t cls, std::size_t bin) { return counts[(part * classes + cls) * bins() + bin]; }
  double at(std::size_t part, std::size_t cls, std::size_t bin) const { return counts[(part * classes + cls) * bins() + bin]; }
  void add(std::size_t part, std::size_t cls, double e_cs) { at(part, cls, bin_of(e_cs)) += 1.0; }
  /// Impacts of a part, all classes and bins [-].
  double total(std::size_t part) const;
  /// Adds another spectrum of the same parts, classes and bins (replicates); throws std::invalid_argument otherwise.
  void merge(const ImpactSpectrum& other);
};

/// A transfer device (registered strategy, selector key `model`): its impacts for the analytic matrix.
class TransferDevice {
 public:
  virtual ~TransferDevice() = default;
  virtual std::vector<Impact> impacts(const TransferGeometry& g) const = 0;
  /// Surfaces the device uses besides the receiving one (checked against the material).
  virtual std::vector<std::string> surfaces() const { return {}; }
  /// False for a device whose geometry only a DEM run knows (a user's STL mesh): no analytic matrix.
  virtual bool has_impact_model() const { return true; }
};

/// The public description of a transfer point: everything a matrix source may use. The device is named
/// and its keys are given as read from the flowsheet, so a DEM scenario of a `chute_baffle` is built from
/// the very keys the flowsheet's `chute_baffle` has.
struct TransferSpec {
  std::string node;                         ///< unit name
  std::string flowsheet;                    ///< flowsheet file (for messages and relative paths)
  core::ConfigNode unit_node;               ///< the unit's YAML (located errors)
  std::string device;                       ///< registered device name (free_drop, chute_baffle, ...)
  core::Params device_params;               ///< the device's keys, SI (defaults filled)
  const TransferDevice* device_model = nullptr;  ///< the device's analytic model
  TransferGeometry geometry;                ///< drop height, belt speeds (defaults from the neighbours), surface
  double tangential_weight = 0.2;           ///< w of E_cs = (v_n^2 + w v_t^2) / 2 [-]
  int count = 1;                            ///< identical transfers in series [-]
  const pbm::SizeClasses* classes = nullptr;
  const pbm::Material* material = nullptr;
  std::string material_file;                ///< the material's file (its contents are part of a DEM cache key)
  std::string matrix_file;                  ///< `matrix_file` key, resolved (file source)
  core::ConfigNode matrix_file_node;        ///< where it was given
  // ----- the inflow, when the matrix is asked for -----
  Eigen::VectorXd inflow_psd;               ///< mass fractions, coarsest first [-]
  double mass_flow = 0.0;                   ///< [kg/s]
  double temperature = 298.15;              ///< [K]
};

/// A source of breakage matrices for transfer points (registered strategy, selector key `source`).
class MatrixSource {
 public:
  virtual ~MatrixSource() = default;
  /// The transfer point's breakage matrix for the spec's inflow (lower triangular, columns summing to one).
  /// Called in every sweep of the steady solver and in every evaluation of the dynamic run: sources that
  /// are expensive to evaluate build once and keep their matrix.
  virtual const pbm::BreakageMatrix& matrix(const TransferSpec& spec) = 0;
  /// Lines for the report after the last matrix() call (impacts, the DEM run, the cache).
  virtual std::vector<std::pair<std::string, std::string>> details(const TransferSpec&) const { return {}; }
  /// Whether the matrix is an estimate with a sampling distribution that draw() can resample (a DEM
  /// matrix from its fed particles); analytic matrices and matrix files are exact.
  virtual bool uncertain() const { return false; }
  /// Makes matrix() return a bootstrap draw of the estimate taken from `rng`, or the estimate again when
  /// `rng` is null (the forecast's intervals: every uncertain source draws, the flowsheet is solved again).
  virtual void draw(std::mt19937* rng) { (void)rng; }
  /// Two-way coupling: whether the matrix was made for a particular inflow (a DEM run fed its PSD).
  virtual bool depends_on_inflow() const { return false; }
  /// The largest class difference between the inflow PSD of the last matrix() call and the one the matrix
  /// was made for [-].
  virtual double drift() const { return 0.0; }
  /// The drift above which the flowsheet asks for a rebuild [-].
  virtual double drift_tolerance() const { return 1.0; }
  /// Rebuilds the matrix for the inflow of the last matrix() call.
  virtual void rebuild() {}
  /// The impacts behind the matrix (a DEM matrix's judged impacts), or null.
  virtual const ImpactSpectrum* spectrum() const { return nullptr; }
};

using MatrixSourceRegistry = core::Registry<MatrixSource, const TransferSpec&>;
/// The matrix sources: `analytic` (default) and `file`; other libraries add theirs (the coupling adds
/// `dem`) before flowsheets are loaded.
MatrixSourceRegistry& matrix_sources();

/// The built-in transfer devices.
const core::Registry<TransferDevice>& transfer_devices();

}  // namespace st::plant
