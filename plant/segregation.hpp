#pragma once
/// Size segregation at bunker discharge (section 12.1). A bunker filled by a belt forms a heap whose
/// overrun carries the coarse particles to its outer and lower zones; a core flow then discharges the fine
/// centre first and the coarse rim last (Figure 12.2: the small classes from about 80 % of the discharge
/// down to about 10 %). A cross-flow turbine above the heap spreads the stream and removes most of it
/// (Figure 12.5).
///
/// The model: a `SegregationProfile` is the discharge PSD of a charged bunker against the discharged
/// fraction (equal bins, first discharged first). The bunker's holdup is kept per class; each class leaves
/// with a relative mobility, the hazard rate of its profile,
///     mu_i(phi) = g_i(phi) / (1 - G_i(phi)),   g_i = discharge fraction / charge fraction, G_i = integral of g_i
/// (exact for the profile's bins, g constant within each),
/// so the discharge is r mu_i m_i / sum_j mu_j m_j. This conserves every class to round-off whatever the
/// inflow, gives exactly the profile for a bunker charged with the profile's PSD and emptied without
/// inflow, and in a steady state (inflow = discharge) the holdup adjusts until the discharge equals the
/// inflow class by class. phi is the bunker's emptiness, 1 - holdup / capacity: the profile is read as the
/// discharge of a full bunker against its filling level (Figure 12.2's axis).
///
/// Profiles come from a registered source (selector `source`): `mixed` (none: the well-mixed holdup),
/// `file` (a CSV of discharge PSDs, e.g. measured), and the coupling's `dem` (the DEM of the filling,
/// discharged by position).
#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/registry.hpp"
#include "pbm/material.hpp"
#include "pbm/size_classes.hpp"

namespace st::plant {

class SegregationProfile {
 public:
  SegregationProfile() = default;
  /// `discharge`: one row per equal bin of the discharged fraction (the first row discharged first), one
  /// column per size class (coarsest first): the mass fractions of the discharge in that bin, rows summing
  /// to one [-]. A class with no mass in any row is absent: it leaves as the holdup's mix does.
  /// Throws std::invalid_argument for negative entries or rows that do not sum to one (1e-6).
  explicit SegregationProfile(Eigen::MatrixXd discharge);

  bool empty() const { return m_discharge.rows() == 0; }
  std::size_t bins() const { return static_cast<std::size_t>(m_discharge.rows()); }
  std::size_t classes() const { return static_cast<std::size_t>(m_discharge.cols()); }
  const Eigen::MatrixXd& discharge() const { return m_discharge; }  ///< [-] per (bin, class)
  /// The charge's PSD: the mean of the bins [-].
  Eigen::VectorXd charge() const { return m_discharge.colwise().mean().transpose(); }
  /// The mobility of every class at discharged fraction `phi` (0: full, 1: empty): the exact hazard rate of
  /// the profile taken as constant within each bin [1/unit of discharged fraction].
  /// `bin` >= 0: the formula of that bin (a dynamic run keeps the bin between its events, so that the
  /// right-hand side is smooth between them; the bin's edges are root functions).
  Eigen::VectorXd mobility(double phi, int bin = -1) const;
  /// The mobility a holdup discharges by: mobility() plus a thousandth of the well-mixed holdup's
  /// 1 / (1 - phi), so that a class the profile holds back still leaves, continuously, once a holdup of
  /// another mix than the profile's charge has run out of the mobile ones [1/unit of discharged fraction].
  Eigen::VectorXd discharge_mobility(double phi, int bin = -1) const;
  /// The bin that holds discharged fraction `phi` [-].
  std::size_t bin_of(double phi) const;
  /// The discharge PSD from a holdup of class masses `holdup` at discharged fraction `phi` [-].
  Eigen::VectorXd discharge_from(const Eigen::VectorXd& holdup, double phi, int bin = -1) const;
  /// The largest and smallest share of classes `first..last` (indices, inclusive) over the bins [-].
  std::pair<double, double> share_range(std::size_t first, std::size_t last) const;
  /// CSV text: a header of class upper edges in mm, then one row per bin in % (what `file` reads).
  std::string csv(const pbm::SizeClasses& classes) const;

 private:
  Eigen::MatrixXd m_discharge;
  Eigen::MatrixXd m_relative;  // g: discharge share over charge share per (bin, class); 1 for absent classes
};

/// Reads a profile CSV: '#' comments, an optional header row, then one row per equal bin of the discharged
/// fraction (first discharged first) with the discharge's mass fraction of each of `n` classes (any scale:
/// each row is normalised). Errors name file:line:column.
SegregationProfile read_segregation_csv(const std::string& path, const core::ConfigNode& where, std::size_t n);

/// What a segregation source may use: the bunker and what fills it.
struct SegregationSpec {
  std::string node;                   ///< bunker unit name
  std::string flowsheet;              ///< flowsheet file (messages, relative paths)
  core::ConfigNode unit_node;         ///< the bunker's YAML (located errors)
  const pbm::SizeClasses* classes = nullptr;
  const pbm::Material* material = nullptr;
  std::string material_file;          ///< the material's file (part of a cache key)
  double capacity = 0.0;              ///< [kg]
  double cross_section = 0.0;         ///< [m2]
  double depth = 0.0;                 ///< bunker height at capacity [m]
  double drop_above_rim = 0.0;        ///< drop from the feeding discharge to the rim [m]
  double bulk_density = 0.0;          ///< [kg/m3]
  // ----- the inflow, when the profile is asked for -----
  Eigen::VectorXd inflow_psd;         ///< mass fractions, coarsest first [-]
  double mass_flow = 0.0;             ///< [kg/s]
};

/// A source of segregation profiles (registered strategy, selector key `source`).
class SegregationSource {
 public:
  virtual ~SegregationSource() = default;
  /// The profile for the spec's inflow; empty: the holdup is well mixed. Expensive sources build once.
  virtual const SegregationProfile& profile(const SegregationSpec& spec) = 0;
  /// Lines for the report after the last profile() call.
  virtual std::vector<std::pair<std::string, std::string>> details(const SegregationSpec&) const { return {}; }
};

using SegregationSourceRegistry = core::Registry<SegregationSource, const SegregationSpec&>;
/// `mixed` (default) and `file`; the coupling adds `dem` before flowsheets are loaded.
SegregationSourceRegistry& segregation_sources();

}  // namespace st::plant
