#pragma once
/// The probabilistic particle-replacement model of chapter 10, its building blocks:
///   BreakageState / advance   the per-particle history of eq. 10.7 (CF(t-2), CF(t-1), maxCF, timer),
///                             the peak test (eq. 10.8, see advance) and the breakage delay (10.8.2);
///   choose_class              one uniform draw against the replacement probabilities at E_cs;
///   Pattern / make_pattern    a Voronoi breakage pattern registered as fragment templates, named as in
///                             Figure 10.11 ("40_ptc_2_v0");
///   replace_particle          the parent replaced by the pattern's fragments in its pose, each with the
///                             parent's rigid-body velocity field v + omega x r, so mass, momentum and
///                             angular momentum are conserved (Replacement reports the errors).
#include <cstdint>
#include <string>
#include <vector>

#include "dem/system.hpp"
#include "dem/tessellation.hpp"

namespace st::dem {

/// Eq. 10.7: the custom properties of a breakable particle.
struct BreakageState {
  double cf_2 = 0.0;    ///< compressive force two steps ago, CF(t-2) [N]
  double cf_1 = 0.0;    ///< compressive force one step ago, CF(t-1) [N]
  double max_cf = 0.0;  ///< the peak force of the current impact, maxCF [N]
  int timer = 0;        ///< steps until the replacement is decided (0: idle) [-]
  int partner_1 = -2;   ///< what exerted the strongest normal force one step ago (System::compressive_partner) [-]
  int max_partner = -2; ///< the same at the peak maxCF: what the impact is attributed to [-]
};

/// The thresholds of the replacement algorithm.
struct BreakageRule {
  double min_force = 0.0;  ///< minimum breakage force (from E_min and eq. 10.3) [N]
  int delay = 50;          ///< breakage delay (50 for sinter C, 100 for sinter B in the thesis) [steps]
};

/// One step of section 10.8.3 with the current compressive force `cf` [N]. A peak is a strict local
/// maximum at the previous step, CF(t-2) < CF(t-1) > CF(t), with CF(t-1) >= min_force. Eq. 10.8 as
/// printed, CF(t-2) < CF(t) < CF(t-1), also demands CF(t) > CF(t-2): it misses every symmetric peak
/// (CF(t) = CF(t-2)) and every contact that ends abruptly after its maximum, so it is read as the
/// local maximum its text describes ("it is evaluated if the compressive force peaked in the
/// previous time step"). On a peak the timer is (re)set to the delay and maxCF keeps the largest
/// peak of the impact (the thesis sets maxCF = CF(t-1); with several peaks in one impact, as polyhedra
/// give, the largest is the impact's). Returns maxCF [N] on the step the timer reaches 1 (the decision
/// is due; maxCF is then reset), else 0. `partner`: what exerted the strongest normal force this step
/// (a wall index, -1 a particle, -2 none); the partner of the largest peak is kept in max_partner.
double advance(BreakageState& state, double cf, const BreakageRule& rule, int partner = -2);

/// Index k of the class drawn by `u` in [0, 1) against `probabilities` (summing to 1): the first k
/// whose cumulative probability exceeds u.
int choose_class(const std::vector<double>& probabilities, double u);

/// A breakage pattern: fragments as templates of the system with their pose in the parent's frame.
struct Pattern {
  std::string name;                  ///< e.g. "40_ptc_2" (fragments "40_ptc_2_v0", ...)
  std::vector<int> templates;        ///< fragment templates in the system
  std::vector<Quat> rotations;       ///< fragment body frame in the parent's body frame
  std::vector<Vec3> offsets;         ///< fragment centroid in the parent's body frame [m]
};

/// Registers the fragments of a tessellation of the parent template (a polyhedron) as templates
/// named `<name>_v<k>`, with the parent's material and density.
Pattern make_pattern(System& system, int parent_template, const std::vector<Fragment>& fragments, const std::string& name);

/// The outcome of one replacement.
struct Replacement {
  std::vector<std::uint64_t> fragments;  ///< ids of the new particles
  double mass_error = 0.0;               ///< |sum m_k - m| / m [-]
  double momentum_error = 0.0;           ///< |sum p_k - p| / (m |v| + m omega r) [-]
  double angular_momentum_error = 0.0;   ///< about the parent's centre, relative [-]
};

/// Replaces particle `index` by the pattern's fragments in its pose and velocity field; the fragments'
/// first half kick uses their rigid share of the parent's last force and torque.
Replacement replace_particle(System& system, std::size_t index, const Pattern& pattern);

}  // namespace st::dem
