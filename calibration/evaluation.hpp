#pragma once
/// The evaluation of an impact-test series as chapter 6 defines it: valid shots (section 6.4), E_cs
/// (eq. 2.13), return fines by difference (eq. 6.4), breakage by eq. 6.7, energy levels, mean PSD per
/// level (6.5.1), variability (6.5.2), breakage probability (6.5.3), t_n values (6.5.4, Table 6.7),
/// and the 1D-sorter / 2D-sieve conversion of Table 6.6.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "calibration/impact_tests.hpp"

namespace st::calibration {

/// How the fragments were classified: the tester's vibrating sorter passes a particle by its smallest
/// dimension (1D), a conventional sieve by the second smallest (2D, square mesh).
enum class Sorting { one_d, two_d };

/// Table 6.6 (and the extrapolation of Figure 6.17): the share of a sieve (2D) size class that the
/// sorter (1D) puts into the same class; the rest goes one class finer. Return fines stay fines.
class SorterConversion {
 public:
  /// Shares per box (index as SorterBoxes; box 0 is ignored and taken as 1).
  explicit SorterConversion(std::vector<double> same_class_share);
  /// Table 6.6 on `boxes`: 10-16 mm 36.9 %, 16-25 mm 54.8 %, 25-40 mm 89 % (extrapolated, Figure 6.17);
  /// boxes without data keep 100 % (identity).
  static SorterConversion table_6_6(const SorterBoxes& boxes);
  double share(std::size_t box) const { return box == 0 ? 1.0 : m_share[box]; }
  /// Sieve (2D) masses per box -> sorter (1D) masses per box (exactly mass conserving).
  Eigen::VectorXd to_sorter(const Eigen::VectorXd& sieve) const;
  /// Sorter (1D) masses -> sieve (2D) masses: the exact linear inverse, from the coarsest box down
  /// (mass conserving). Applied to one shot it gives that shot's expected sieve masses, which may be
  /// negative in a box (a whole particle lands in one box of the sorter); means over shots are what
  /// the conversion is for, and linearity makes them exact.
  Eigen::VectorXd to_sieve(const Eigen::VectorXd& sorter) const;
  /// Sorter (1D) masses -> sieve (2D) masses for one PSD to be shown or used on its own: the sieve masses
  /// x >= 0 of the same total whose sorter masses are nearest (least squares, Lawson-Hanson, the total as a
  /// weighted equation) to `sorter`; mass is conserved to round-off. Where the exact
  /// inverse is nonnegative it is returned unchanged; never a negative share. Not for means over shots
  /// (not linear): to_sieve is.
  Eigen::VectorXd to_sieve_nonnegative(const Eigen::VectorXd& sorter) const;
  /// The conversion as a matrix: sorter masses = matrix() * sieve masses (n x n, lower bidiagonal).
  Eigen::MatrixXd matrix(Eigen::Index n) const;

 private:
  std::vector<double> m_share;
};

struct EvaluationOptions {
  Sorting sorting = Sorting::one_d;   ///< how the series' fragments were classified
  bool to_sieve = false;              ///< convert 1D-sorted PSDs to 2D sieve classes (Table 6.6)
  double validity_tolerance = 0.05;   ///< a shot is valid if |sum m_i - m0| < tol m0 (section 6.4) [-]
  double broken_loss = 0.1;           ///< broken if the own (and, 1D, the next finer) class keeps < 1 - loss (eq. 6.7) [-]
  std::size_t min_shots = 50;         ///< valid shots a level needs to enter the fits (thesis 50, 30 re-sorted)
  double level_gap = 0.5;             ///< velocity gap that separates energy levels when no pressure/level column [m/s]
};

/// One shot, evaluated.
struct ShotResult {
  std::string id;           ///< shot id as in the file
  bool valid = false;
  double deviation = 0.0;   ///< (sum m_i - m0) / m0 [-]
  double e_cs = 0.0;        ///< v^2 / 2 [J/kg]
  double fines = 0.0;       ///< m_RF by eq. 6.4 [kg]
  double rel_fines = 0.0;   ///< m_RF / m0 [-]
  double lost_fines = 0.0;  ///< (m_RF - m1) / m0: fines not found in box 1 [-]
  bool broken = false;      ///< eq. 6.7 (1D) or m_i < 0.9 m0 (2D), on the data as sorted
  Eigen::VectorXd psd;      ///< mass fraction per box (box 0 = m_RF / m0), sums to 1; converted if to_sieve
                            ///< (then single entries may be slightly negative, see SorterConversion)
  std::size_t level = 0;    ///< index into Evaluation::levels
};

/// Quartiles for a box plot.
struct BoxStats {
  double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;
};

/// One energy level: the valid shots of one batch and fraction at (about) the same velocity.
struct Level {
  std::string batch;
  std::size_t fraction = 0;        ///< box of the initial fraction
  std::string key;                 ///< level label, pressure or velocity cluster
  std::vector<std::size_t> shots;  ///< valid shots (indices into the series)
  std::size_t n_invalid = 0;
  bool used = false;               ///< enough valid shots to enter the fits
  double v_mean = 0, v_std = 0;    ///< [m/s]
  double e_mean = 0;               ///< mean E_cs [J/kg]
  double m0_mean = 0;              ///< [kg]
  Eigen::VectorXd psd_mean;        ///< mean PSD per box [-] (section 6.5.1)
  double fines_mean = 0;           ///< mean m_RF [kg]
  double rel_fines_mean = 0, rel_fines_std = 0;  ///< [-]
  BoxStats rel_fines_box;          ///< variability (Figures 6.26-6.28)
  double p_broken = 0;             ///< breakage probability [-]
  std::vector<double> tn_n;        ///< n of the t_n values (x / mesh, Table 6.7), n > 1
  std::vector<double> tn_mean;     ///< mean t_n [-]
};

struct Evaluation {
  SorterBoxes boxes = SorterBoxes::standard();
  EvaluationOptions options;
  std::vector<ShotResult> shots;   ///< one per series shot
  std::vector<Level> levels;
  std::size_t n_valid = 0, n_invalid = 0;
  std::vector<std::size_t> fractions() const;  ///< boxes that have at least one used level
};

/// Evaluates a series; throws std::invalid_argument if no level has enough valid shots.
Evaluation evaluate(const ImpactSeries& series, const SorterBoxes& boxes, const EvaluationOptions& options,
                    const SorterConversion& conversion);

/// Cumulative passing t_n for a shot's PSD: share below the upper edge of box `mesh_box`.
double passing(const Eigen::VectorXd& psd, std::size_t mesh_box);

}  // namespace st::calibration
