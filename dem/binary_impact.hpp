#pragma once
/// One binary impact without gravity: a sphere (or a polyhedron) against a rigid plane or against a second
/// body, run by the engine and measured as the particle-impact benchmarks of Chung and Ooi (2011, Granular
/// Matter 13:643-656) measure it: contact time, largest overlap and force, rebound velocities and spins,
/// the impulses, and the energy ledger against the mechanical energy lost. Used by the benchmark tests and
/// by examples/impact_benchmarks.
#include <string>

#include "dem/system.hpp"

namespace st::dem {

struct BinaryImpact {
  // the contact model (make_contact_model's names)
  std::string elastic = "hertz_mindlin";      ///< hooke | hertz_mindlin
  std::string friction_limit = "applied";     ///< applied | elastic (eq. 2.57)
  std::string tangential_stiffness = "thesis";///< thesis (eq. 2.55) | mindlin
  std::string rolling = "none";
  // the material of both bodies (a plane is rigid)
  double youngs = 3.8e11;     ///< E [Pa] (alumina, Chung and Ooi's tests 2-6)
  double poisson = 0.23;      ///< nu [-]
  double density = 4000.0;    ///< [kg/m3]
  double restitution = 1.0;   ///< e [-]
  double friction = 0.0;      ///< mu_s [-]
  // the bodies
  Shape shape;                ///< body 1 (default: a sphere of radius 2.5 mm)
  bool plane = true;          ///< body 2 a rigid plane z = 0 (else `shape2`)
  Shape shape2;               ///< body 2 when not a plane (default: as body 1)
  Quat orientation = Quat::Identity(), orientation2 = Quat::Identity();
  Vec3 velocity = Vec3(0, 0, -1);       ///< body 1 [m/s]; body 2 moves with `velocity2`
  Vec3 angular_velocity = Vec3::Zero(); ///< body 1 [1/s]
  Vec3 velocity2 = Vec3::Zero(), angular_velocity2 = Vec3::Zero();
  Vec3 direction = Vec3::UnitZ();       ///< line of centres at first touch, from body 2 to body 1
  double steps_per_contact = 200.0;     ///< time step = Hooke's or Hertz's contact time / this [-]
  double touch_phase = 0.37;            ///< the first touch falls this fraction of a step into the run [-]

  /// Chung and Ooi's alumina sphere (R 2.5 mm) on a rigid plane with restitution `e` and friction `mu`.
  static BinaryImpact alumina(const std::string& law, double e, double mu);
  /// A 40 mm sphere of sinter C (G 10 MPa, nu 0.25, 1455 kg/m3, Table 10.1) on rigid steel at 5 m/s and
  /// 60 degrees from the normal, e 0.43, mu 0.3, Hooke, 400 steps per contact: damped gross sliding.
  static BinaryImpact sinter_on_steel();
  /// The thesis's 40 mm body of sinter C as an n x n UV sphere (section 10.1), Hooke, e = 1, frictionless,
  /// falling at 1 m/s onto the rigid plane.
  static BinaryImpact uv_sinter(int n);
};

struct BinaryImpactResult {
  double time_step = 0.0;         ///< [s]
  double contact_time = 0.0;      ///< first to last touch, interpolated to the zero crossings of the overlap [s]
  double max_overlap = 0.0;       ///< along `direction`, interpolated at the peak [m]
  double max_force = 0.0;         ///< largest normal contact force, interpolated at the peak [N]
  double analytic_contact_time = 0.0, analytic_overlap = 0.0, analytic_force = 0.0;  ///< the law's closed forms
  Vec3 velocity = Vec3::Zero(), angular_velocity = Vec3::Zero();    ///< body 1 after the impact
  Vec3 velocity2 = Vec3::Zero(), angular_velocity2 = Vec3::Zero();  ///< body 2 after the impact (a plane: zero)
  double normal_impulse = 0.0;      ///< on body 1: the sum over the steps of F.n dt, n the line of centres then [N s]
  double tangential_impulse = 0.0;  ///< on body 1: the sum over the steps of |F_t| dt [N s]
  double kinetic_before = 0.0, kinetic_after = 0.0;  ///< translational + rotational, both bodies [J]
  double dissipated = 0.0;        ///< the ledger's, at the end [J]
  double min_dissipated = 0.0;    ///< the ledger's lowest value during the impact [J]
  double worst_friction_along_slip = -1.0;  ///< largest cos(friction, slip velocity) over the steps with both [-]
  double energy_error = 0.0;      ///< largest |total - total at start| / kinetic energy at start over the steps [-]
  long steps = 0;                 ///< steps run [-]
};

/// Runs the impact until the bodies have separated (and at most 40 contact times); throws
/// std::runtime_error if they never touch.
BinaryImpactResult run_binary_impact(const BinaryImpact& setup);

}  // namespace st::dem
