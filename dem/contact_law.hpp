#pragma once
/// Contact laws of the DEM (thesis section 2.10): each part is one small class, a const function of an
/// explicit contact geometry and the pair's parameters, registered by name; a ContactModel composes
///   elastic    hooke (eq. 2.63: k_n = 4/3 E* sqrt(R*), k_t = 8 G* sqrt(R*), force linear in overlap) or
///              hertz_mindlin (eq. 2.58: k_n = 4/3 E* sqrt(R* d), k_t = 8 G* sqrt(R* d), force ~ d^1.5); G* either
///              the thesis's eq. 2.55 (E* / (2 (1 + nu)), the default) or Mindlin's 1/G* = (2 - nu1)/G1 + (2 - nu2)/G2;
///   damping    restitution: viscous normal and tangential damping from the coefficient of restitution,
///              either `exact` (the damping constant solved so that a binary impact rebounds with exactly
///              the configured e, including the rule that a contact never pulls) or `thesis` (eqs.
///              2.59-2.61 verbatim);
///   tangential coulomb_spring: tangential spring with history, limited by mu_s F_n, F_n the normal force applied
///              (elastic plus dashpot, never pulling; LAMMPS' granular package, LIGGGHTS) or, as the thesis's
///              eq. 2.57, its elastic part only; a stiffness that changes never lets the spring store energy the
///              bodies did not give it, and a sliding contact's friction never drives its slip;
///   rolling    cdt: constant directional torque M = -mu_r F_n |R| omega_hat (eq. 2.62, the thesis's); epsd:
///              an elastic-plastic spring (Iwashita and Oda 1998; Ai et al. 2011, model C) whose torque
///              builds up with the relative rolling angle, k_r = 2.25 k_n (mu_r |R|)^2, and is limited by
///              the same mu_r F_n |R|, so a resting contact holds still instead of reversing its spin; or none.
/// Parameters (PairParameters) are separate from contact history (ContactHistory).
#include <Eigen/Dense>
#include <memory>
#include <string>

#include "core/registry.hpp"
#include "dem/geometry.hpp"

namespace st::dem {

/// The geometry of one contact, as the narrow phase found it.
struct ContactGeometry {
  double overlap = 0.0;          ///< normal overlap delta_n > 0 [m]
  Vec3 normal = Vec3::UnitZ();   ///< unit normal pointing from body j to body i
  Vec3 velocity = Vec3::Zero();  ///< velocity of i relative to j at the contact point [m/s]
  double radius = 0.0;           ///< effective radius R* (eq. 2.53) [m]
  double mass = 0.0;             ///< effective mass m* (eq. 2.53) [kg]
};

/// Per pair of materials (Tables 10.1, 10.2 and 11.3, 11.4).
struct PairParameters {
  double youngs_modulus = 0.0;   ///< E* (eq. 2.54) [Pa]
  double shear_modulus = 0.0;    ///< G* (eq. 2.55) [Pa]
  double shear_mindlin = 0.0;    ///< G* of Mindlin, 1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j [Pa]
  double restitution = 0.5;      ///< coefficient of restitution e [-]
  double static_friction = 0.5;  ///< mu_s [-]
  double rolling_friction = 0.0; ///< mu_r [-]
  double beta = 0.0;             ///< eq. 2.61 [-]
  double zeta_linear = 0.0;      ///< damping number giving e exactly with a linear spring [-]
  double zeta_hertz = 0.0;       ///< damping number giving e exactly with a Hertz spring [-]

  /// From physical targets: E*, G* [Pa], restitution, static and rolling friction [-]; solves the
  /// damping numbers once (a few ms) so that contacts never do.
  /// `shear_mindlin` 0: the same as `shear`.
  static PairParameters from_targets(double youngs, double shear, double restitution, double static_friction,
                                     double rolling_friction, double shear_mindlin = 0.0);
};

/// Per contact, kept while the contact lasts (keyed by the stable ids of the two bodies).
struct ContactHistory {
  Vec3 tangential_displacement = Vec3::Zero();  ///< delta_t [m]
  double tangential_stiffness = 0.0;            ///< k_t the spring had at the last step (0: new contact) [N/m]
  double max_overlap = 0.0;                     ///< [m]
  Vec3 rolling_torque = Vec3::Zero();           ///< torque of a rolling spring on body i (epsd) [N m]
};

/// Stiffnesses at the current overlap.
struct Stiffness {
  double normal_force = 0.0;  ///< elastic normal force |k_n delta_n| [N]
  double k_n = 0.0;           ///< normal stiffness of eq. 2.58 / 2.63 [N/m]
  double k_t = 0.0;           ///< tangential stiffness [N/m]
  double s_n = 0.0;           ///< S_n of eq. 2.60 (Hooke: 2 E* sqrt(R*)) [N/m]
  double s_t = 0.0;           ///< S_t of eq. 2.60 [N/m]
  double energy = 0.0;        ///< elastic energy stored in the normal spring [J]
  double exponent = 1.0;      ///< F_n ~ delta^exponent (1 Hooke, 1.5 Hertz) [-]
};

class ElasticLaw {
 public:
  virtual ~ElasticLaw() = default;
  virtual Stiffness stiffness(const ContactGeometry& g, const PairParameters& p) const = 0;
  virtual const char* name() const = 0;
  /// Duration of an undamped binary impact at `speed` [m/s] (Hooke: independent of speed) [s].
  virtual double contact_time(double radius, double mass, const PairParameters& p, double speed) const = 0;
};

/// Viscous damping constants gamma_n, gamma_t [kg/s] of one contact.
struct Damping {
  double gamma_n = 0.0, gamma_t = 0.0;
};

class DampingLaw {
 public:
  virtual ~DampingLaw() = default;
  virtual Damping damping(const ContactGeometry& g, const PairParameters& p, const Stiffness& s) const = 0;
};

/// Result of the tangential part: force and the dissipated work of this step.
struct TangentialResult {
  Vec3 force = Vec3::Zero();  ///< on body i [N]
  double dissipated = 0.0;    ///< [J]
  double elastic = 0.0;       ///< energy stored in the tangential spring [J]
};

class TangentialLaw {
 public:
  virtual ~TangentialLaw() = default;
  /// Updates the history by one step `dt` [s] and returns the tangential force on i; `limit_force` is the
  /// normal force that bounds friction (friction_normal_force) [N].
  virtual TangentialResult force(const ContactGeometry& g, const PairParameters& p, const Stiffness& s,
                                 const Damping& d, double limit_force, double dt, ContactHistory& h) const = 0;
  /// The normal force that limits sliding and rolling friction, from the elastic part and the force applied
  /// (elastic plus dashpot, never pulling) [N].
  virtual double friction_normal_force(double elastic, double applied) const = 0;
};

/// What a rolling law sees of one contact.
struct RollingGeometry {
  double normal_force = 0.0;     ///< normal force that limits rolling (TangentialLaw::friction_normal_force) [N]
  double k_n = 0.0;              ///< normal stiffness at this overlap [N/m]
  Vec3 normal = Vec3::UnitZ();   ///< unit normal pointing from body j to body i
  Vec3 lever = Vec3::Zero();     ///< contact point minus the centre of body i, R of eq. 2.62 [m]
  Vec3 omega = Vec3::Zero();     ///< angular velocity of i relative to j [1/s]
  double inertia = 0.0;          ///< rolling inertia of the pair about the contact point [kg m2]
};

/// Result of the rolling part: the torque on i (j gets its opposite) and the energies of this step.
struct RollingResult {
  Vec3 torque = Vec3::Zero();  ///< on body i [N m]
  double dissipated = 0.0;     ///< [J]
  double elastic = 0.0;        ///< energy stored in a rolling spring [J]
};

class RollingLaw {
 public:
  virtual ~RollingLaw() = default;
  /// Updates the history by one step `dt` [s] and returns the rolling torque on i.
  virtual RollingResult torque(const RollingGeometry& g, const PairParameters& p, double dt, ContactHistory& h) const = 0;
  /// Whether the law reads RollingGeometry::inertia (the contact kernel computes it only then).
  virtual bool uses_inertia() const { return false; }
};

/// The composed model: one of each part.
struct ContactModel {
  std::shared_ptr<const ElasticLaw> elastic;
  std::shared_ptr<const DampingLaw> damping;
  std::shared_ptr<const TangentialLaw> tangential;
  std::shared_ptr<const RollingLaw> rolling;
};

using ElasticRegistry = core::Registry<ElasticLaw>;
using DampingRegistry = core::Registry<DampingLaw>;
using TangentialRegistry = core::Registry<TangentialLaw>;
using RollingRegistry = core::Registry<RollingLaw>;
const ElasticRegistry& elastic_laws();
const DampingRegistry& damping_laws();
const TangentialRegistry& tangential_laws();
const RollingRegistry& rolling_laws();

/// Builds a model from code: elastic "hooke" or "hertz_mindlin", damping calibration "exact" or
/// "thesis", rolling "cdt", "epsd" or "none", friction limit "applied" or "elastic" (eq. 2.57),
/// tangential stiffness "thesis" (eq. 2.55) or "mindlin".
ContactModel make_contact_model(const std::string& elastic, const std::string& damping_calibration = "exact",
                                const std::string& rolling = "cdt", const std::string& friction_limit = "applied",
                                const std::string& tangential_stiffness = "thesis");

/// beta of eq. 2.61 for a restitution e [-].
double beta_of_restitution(double e);
/// Restitution of a binary impact of the damped law with damping number `zeta` in its dimensionless
/// form (integrated with RK4 to 1e-9): Hooke x'' = -x - 2 zeta x', Hertz x'' = -x^1.5 - 2 zeta x^0.25 x',
/// with the force never attractive.
double restitution_of_damping(bool hertz, double zeta);
/// The inverse (bisection on restitution_of_damping in ln zeta).
double damping_for_restitution(bool hertz, double e);

/// Shear modulus G and Poisson's ratio nu -> Young's modulus E = 2 G (1 + nu).
double youngs_from_shear(double g, double nu);
/// E* of eq. 2.54 from both materials' E and nu [Pa]; a rigid wall (E = inf) gives E_i / (1 - nu_i^2).
double effective_youngs(double e_i, double nu_i, double e_j, double nu_j);
/// G* of Mindlin: 1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j [Pa]; a rigid wall (G = inf) adds nothing.
double effective_shear_mindlin(double g_i, double nu_i, double g_j, double nu_j);
/// Rayleigh time step of eq. 2.52 [s].
double rayleigh_time_step(double radius, double density, double shear_modulus, double nu);

}  // namespace st::dem
