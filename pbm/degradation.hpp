#pragma once
/// Continuous degradation (vibration and abrasion on belts, in screens and in bunkers):
///   dm_i/dt = -S_i m_i + sum_j b_ij S_j m_j,   S_j(t) = I S_ref (x_j/x_ref)^alpha / (1 + t/t0) * max(0, 1 - c w_f)
/// with intensity I of the unit, age t of the material in the unit (the logarithmic trend of
/// section 2.4.8) and the fines fraction w_f (cushioning, section 2.4.2).
#include <Eigen/Dense>

#include "pbm/material.hpp"
#include "pbm/stream.hpp"

namespace st::pbm {

class DegradationKinetics {
 public:
  DegradationKinetics() = default;
  /// `intensity` [-] scales the material's reference rate (1 = conveying on a belt).
  DegradationKinetics(const SizeClasses& classes, const Material& material, double intensity);
  bool active() const { return m_active; }
  std::size_t size() const { return static_cast<std::size_t>(m_s0.size()); }
  /// dm/dt [kg/s per s] of class masses `m` [kg or kg/s] of material aged `age` [s]. Fines entries
  /// of dmdt are the fines made (fines are not broken further).
  void rate(const double* m, double age, double* dmdt) const;
  /// Adds factor K p to `dpdt` for a part `p` of the coarse classes [kg or kg/s] (for example the mass a
  /// screen misplaced): the part breaks at the rates of the whole, whose `factor` it shares. Rates into
  /// the fines are not added (they are the fines made, counted by rate()).
  void add_coarse_part_rate(const double* p, double factor, double* dpdt) const;
  /// The scalar that multiplies the base rates: cushioning by the fines of `m` over the age trend [-].
  double factor(const double* m, double age) const;
  /// The rate matrix K (dm/dt = factor * K m): K_jj = -S0_j, K_ij = b_ij S0_j [1/s].
  Eigen::MatrixXd generator() const;
  const Eigen::VectorXd& base_rates() const { return m_s0; }
  const Eigen::MatrixXd& daughters() const { return m_b; }

 private:
  bool m_active = false;
  std::size_t m_first_fines = 0;
  Eigen::VectorXd m_s0;
  Eigen::MatrixXd m_b;
  double m_t0 = 60.0, m_cushion = 0.0;
};

/// Plug flow through a unit: integrates the kinetics with CVODE over `residence_time` [s] and
/// attributes the fines made to `origin`. Mass is conserved to round-off (the CVODE result is
/// projected onto the mass invariant; the correction is below the tolerance). Returns the
/// relative correction applied (a diagnostic). Misplaced coarse mass (Stream::misplaced) is carried
/// through the transfer matrix of the same exposure, exactly (the kinetics are linear at a given factor).
/// `exposure`, when given, receives the integral of factor() over the residence time [s]: the
/// exposure that plug_flow_operator() turns into the unit's transfer matrix.
double degrade_plug_flow(Stream& stream, const SizeClasses& classes, const DegradationKinetics& kinetics,
                         double residence_time, std::size_t origin, double* exposure = nullptr);

/// The transfer matrix exp(exposure K) of plug flow with the cushioning frozen along a known trajectory:
/// exact without cushioning, the linearisation around that trajectory with it. A valid breakage matrix
/// (lower triangular, columns summing to one), so dynamic runs apply it like an impact.
BreakageMatrix plug_flow_operator(const DegradationKinetics& kinetics, double exposure);

}  // namespace st::pbm
