#pragma once
/// Studies: the thesis's validation and application cases as runnable, reported comparisons
/// (`sintertwin study FILE`). A study is a flowsheet, one transfer point of it resolved by the DEM, and a
/// list of options (flowsheet overrides: another device, another speed, another feed); each option's
/// matrix is built from `replicates` independent DEM runs (seeds), and each replicate gives its own
/// outcome, so every figure has a mean and a spread over replicates as the thesis reports them:
///
///   increase of mass fraction per class   dq_i = (B_r p)_i - p_i   (p: the node's inflow PSD, B_r: the
///                                          matrix of replicate r's fed particles)
///   fines made                            the sum of dq_i over the classes below the return-fines cut
///   mass broken                           sum_j p_j (1 - B_jj): the feed that left its class
///   a rotating wall's torque and power    (a turbine's blades) from the replicate's torque record
///   the plant's return fines              with the forecast's 95 % interval (bootstrap of the matrices)
///
/// The thesis's statements live in one reference file (`configs/studies/thesis_reference.yaml`), each a
/// check of a registered kind (fines ratio, fines difference, the option with the least fines, ...) that
/// turns our figures into a number beside the thesis's and an honest verdict.
///
/// Matrices are cached (the DEM source's content-keyed cache): a study that stops is resumed by running it
/// again; the options already built are read, not rebuilt.
#include <Eigen/Dense>

#include <functional>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/schema.hpp"
#include "coupling/dem_source.hpp"

namespace st::study {

/// One option of a study: the overrides that make it from the study's flowsheet.
struct StudyOption {
  std::string label;               ///< as printed and as the reference's checks name it
  std::vector<std::string> sets;   ///< "unit.key=value", applied after the study's own
  std::string doc;                 ///< one line
  std::string unit;                ///< the transfer point this option changes and is measured at (default: the study's node)
  core::ConfigNode node;           ///< where it was given (located errors)
};

/// A statement of the thesis that a study checks.
struct ReferenceCheck {
  std::string kind;                ///< registered check kind (see check_kinds())
  std::string option, baseline;    ///< the options it compares (labels); baseline empty: the study's
  double value = std::numeric_limits<double>::quiet_NaN();  ///< the thesis's number, in the kind's unit [-]
  double tolerance = 0.0;          ///< what counts as agreement beyond our interval, in the same unit [-]
  std::string expected;            ///< the thesis's answer when it is a label (lowest_fines)
  std::string text;                ///< the thesis's words
  std::string source;              ///< section, table or figure
  std::string compared;            ///< a statement not compared by number: why, and what is shown instead
  core::ConfigNode node;           ///< where it was given
};

/// A study file (`configs/studies/*.yaml`), read against schema() with located errors.
struct StudyDefinition {
  std::string file;                ///< the study file
  std::string name;                ///< its stem
  std::string title, sections, description;
  std::string discussion;          ///< what the results mean, and the likely reasons where they disagree (the validation page)
  std::string flowsheet;           ///< resolved against the study file
  std::string node;                ///< the transfer point studied
  int replicates = 3;              ///< independent DEM runs (seeds) per option [-]
  std::uint32_t seed = 1;          ///< seed of the first replicate [-]
  std::string matrix;              ///< the node's `matrix` map as YAML flow text (replicates and a single round added)
  std::vector<std::string> sets;   ///< overrides common to every option
  std::vector<StudyOption> options;
  std::string baseline;            ///< the option ratios and differences refer to by default
  /// Also resolve the node by the analytic model (the material's breakage function at the device's
  /// impacts: what the impact tests give) and put it beside the DEM's
  bool analytic = false;
  std::string reference_file;      ///< resolved; empty: no reference
  std::string reference_key;       ///< the study's entry in it
  std::string reference_source;    ///< the entry's `source` line
  std::vector<ReferenceCheck> checks;
  std::string comparison_note;     ///< the entry's `compared` text: what stands in for the thesis's lost figures

  /// Loads and checks a study file; `overrides` ("unit.key=value") are added to every option (command
  /// line --set). Throws core::ConfigError (located) on bad input.
  /// `matrix_keys` ("key=value") are merged into the study's `matrix` (a quick look: `particles=30`).
  static StudyDefinition load(const std::string& path, const std::vector<std::string>& overrides = {},
                              const std::vector<std::string>& matrix_keys = {});
  /// Keeps only the options of `labels` (a quick look at a few); checks that compare options left out,
  /// and the rankings over all options, are dropped and counted in `dropped_checks`. Throws
  /// std::invalid_argument naming a label that is not an option.
  void select(const std::vector<std::string>& labels);
  int dropped_checks = 0;          ///< checks dropped by select() [-]
  static const core::Schema& schema();
  static const core::Schema& option_schema();
  static const core::Schema& check_schema();
};

/// One replicate's figures.
struct ReplicateFigures {
  Eigen::VectorXd psd_after;       ///< mass fractions after the node, coarsest first [-]
  Eigen::VectorXd increase;        ///< psd_after - inflow [-]
  double fines = 0.0;              ///< increase of the fines classes together [-]
  /// Mass fraction of the inflow that left its class (broken into finer ones): sum_j p_j (1 - B_jj) [-]
  double broken = 0.0;
  std::size_t particles = 0;       ///< fed breakable particles [-]
  /// Rotating walls (the first one: a turbine's blades), NaN without one:
  double torque_mean = std::numeric_limits<double>::quiet_NaN();  ///< mean over the time the stream passes [N m]
  double torque_peak = std::numeric_limits<double>::quiet_NaN();  ///< largest of the smoothed torque (0.1 s moving mean) [N m]
  double power = std::numeric_limits<double>::quiet_NaN();        ///< work of the particles on it / the time the stream passes [W]
  /// The thesis's power output (section 12.4.4): the peak of the smoothed torque times the rotation speed [W]
  double power_peak = std::numeric_limits<double>::quiet_NaN();
};

/// A mean and its spread over replicates.
struct Spread {
  double mean = 0.0;               ///< [figure's unit]
  double sd = 0.0;                 ///< sample standard deviation over replicates [figure's unit]
  int n = 0;                       ///< replicates [-]
  double standard_error() const;   ///< of the mean: sd / sqrt(n) [figure's unit]
  /// Half width of the 95 % interval of the mean (Student t with n - 1 degrees of freedom) [figure's unit]
  double half_width95() const;
};
Spread spread_of(const std::vector<double>& values);

struct OptionResult {
  std::string label;
  std::string node;                ///< the transfer point measured
  Eigen::VectorXd inflow;          ///< the node's inflow PSD [-]
  std::vector<ReplicateFigures> replicates;
  std::vector<Spread> increase;    ///< per class [-]
  Spread fines;                    ///< [-]
  Spread broken;                   ///< [-]
  std::optional<Spread> torque_mean, torque_peak, power, power_peak;  ///< [N m], [N m], [W], [W]
  double rotor_speed = 0.0;        ///< rotation speed of the rotating wall [rad/s]
  /// The first replicate's torque on the rotating wall in the sense of rotation, smoothed (0.1 s moving
  /// mean), against time from the start of its run: Figure 12.15's curves [s], [N m]
  std::vector<double> torque_time, torque_smoothed;
  /// The analytic model's increase per class and fines for the same inflow (`analytic: true`) [-]
  std::optional<Eigen::VectorXd> analytic_increase;
  double analytic_fines = std::numeric_limits<double>::quiet_NaN();
  std::string analytic_note;       ///< why there is none (a device without an impact model)
  /// Convergence with sample size (Figure 11.4): after k replicates, their particles and the sum over the
  /// classes of the squared deviation of the cumulative mean PSD from the final mean, and from the
  /// analytic model's (eq. 11.1 with those in place of the lost test results T_i) [-], [%^2], [%^2]
  std::vector<std::size_t> convergence_particles;
  std::vector<double> convergence_to_final, convergence_to_analytic;
  double return_fines = 0.0;       ///< the plant's return fines [kg/s]
  std::optional<std::pair<double, double>> return_fines95;  ///< its 95 % interval [kg/s]
  /// The plant's return fines minus the baseline option's, with the 95 % interval of paired bootstrap draws
  /// (draw k of both: the matrices they share cancel, as in `compare --node`) [kg/s]
  double return_fines_difference = 0.0;
  std::optional<std::pair<double, double>> return_fines_difference95;
  double inflow_mass = 0.0;        ///< the node's inflow [kg/s]
  coupling::NodeReport report;     ///< the node's DEM matrix
  double wall_seconds = 0.0;       ///< building this option's DEM matrix, as its file records it (also when read from the cache) [s]
};

/// A check's outcome.
struct CheckResult {
  ReferenceCheck check;
  std::string ours;                ///< our figure as text, with its interval
  std::string theirs;              ///< the thesis's figure as text
  std::string verdict;             ///< "agrees", "disagrees", "inconclusive" (within our spread), "not compared"
  std::string why;                 ///< one line: the interval test, or the likely reason
};

struct StudyResult {
  StudyDefinition definition;
  std::vector<std::string> class_labels;
  std::size_t first_fines = 0;     ///< first class below the return-fines cut
  std::vector<OptionResult> options;
  std::vector<CheckResult> checks;
  double wall_seconds = 0.0;       ///< this run [s]
  double build_seconds = 0.0;      ///< the options' DEM builds, as their matrix files record them [s]
  std::string machine;             ///< cores and CPU of the machine that ran it
  std::string command;             ///< the command line that produced it
};

/// A registered kind of reference check: turns a study's results into our number and a verdict.
struct CheckKind {
  std::string name, doc;
  std::function<CheckResult(const StudyResult&, const ReferenceCheck&)> evaluate;
};
const std::vector<CheckKind>& check_kinds();

/// Runs every option of the study (the DEM source of `dem` builds or reads the node's matrices; the study
/// keeps the node's matrix through `dem.on_matrix`) and evaluates the checks. `log` receives a line per
/// option. Throws with the option's label when an option fails (a blockage, a guard: the DEM source's
/// located error, naming the replicate).
StudyResult run_study(const StudyDefinition& s, coupling::DemContext& dem, const std::function<void(const std::string&)>& log = {});

/// The per-replicate figures of a node's matrix: its fed particles split by replicate (the matrix's
/// `replicate_particles`), each replicate's matrix applied `count` times to `inflow`.
std::vector<ReplicateFigures> replicate_figures(const coupling::DemMatrix& m, const Eigen::VectorXd& inflow, int count,
                                                std::size_t first_fines);
/// A rotor record's torque in the sense of rotation, smoothed by a centred moving mean over `window`
/// seconds: times of the bin centres [s] and the smoothed torque [N m].
std::pair<std::vector<double>, std::vector<double>> smoothed_torque(const coupling::RotorRecord& r, double window);

void print_study(std::ostream& out, const StudyResult& r);
/// study.csv: one row per (option, class) and per (option, figure), full precision.
void write_study_csv(const std::string& path, const StudyResult& r);
/// study.h5: every figure per option and replicate (h5py reads it).
void write_study_h5(const std::string& path, const StudyResult& r);
/// study.html: the tables, a chart of the increase per class with error bars (one standard deviation over
/// replicates, as the thesis's figures), the fines and the rotor figures per option, the checks.
void write_study_html(const std::string& path, const StudyResult& r);
/// validation.md: the study's section of the validation page (docs/validation.md).
void write_validation_section(std::ostream& out, const StudyResult& r);
/// The validation page of several studies: what it is, a summary of the verdicts, then each study's section.
void write_validation_page(std::ostream& out, const std::vector<StudyResult>& studies);

}  // namespace st::study
