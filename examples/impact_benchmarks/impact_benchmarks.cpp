// The particle-impact benchmarks of Chung and Ooi (2011) run by the engine: prints, as Markdown tables, the
// normal impacts against Hertz's and Hooke's closed forms, damped gross sliding (the tangential impulse against
// mu J_n, friction against the slip, the energy ledger against the energy lost), and the oblique impacts of
// alumina on a rigid plane as Chung and Ooi plot them (rebound angle, spin, Psi2 against Psi1) for the thesis's
// tangential stiffness (eq. 2.55) and Mindlin's. docs/contact_benchmarks.md holds its output.
//
//     ./build/examples/impact_benchmarks > out.md
#include <cmath>
#include <cstdio>
#include <string>

#include "dem/binary_impact.hpp"

using namespace st::dem;

namespace {

constexpr double kPi = 3.14159265358979323846;

BinaryImpact alumina(const std::string& law, double e = 1.0, double mu = 0.0) { return BinaryImpact::alumina(law, e, mu); }

void normal_impacts() {
  std::printf("## Normal impacts (tests 1 and 2), 200 steps per contact\n\n");
  std::printf("| law | case | contact time / closed form | largest overlap / closed form | largest force / closed form | rebound |\n");
  std::printf("|---|---|---|---|---|---|\n");
  struct C {
    const char* name;
    bool plane;
    double e, nu, rho, r, v;
  } cases[] = {{"glass spheres, 20 m/s", false, 4.8e10, 0.2, 2800, 0.01, 20.0},
               {"alumina on a plane, 0.2 m/s", true, 3.8e11, 0.23, 4000, 0.0025, 0.2},
               {"aluminium alloy on a plane, 0.2 m/s", true, 7.0e10, 0.33, 2700, 0.0025, 0.2}};
  for (const char* law : {"hertz_mindlin", "hooke"})
    for (const C& c : cases) {
      BinaryImpact b;
      b.elastic = law;
      b.youngs = c.e;
      b.poisson = c.nu;
      b.density = c.rho;
      b.shape.sphere_radius = c.r;
      b.plane = c.plane;
      b.velocity = Vec3(0, 0, c.plane ? -c.v : -0.5 * c.v);
      b.velocity2 = Vec3(0, 0, c.plane ? 0.0 : 0.5 * c.v);
      const BinaryImpactResult r = run_binary_impact(b);
      std::printf("| %s | %s | %.5f | %.5f | %.5f | %.5f |\n", law, c.name, r.contact_time / r.analytic_contact_time,
                  r.max_overlap / r.analytic_overlap, r.max_force / r.analytic_force, (r.velocity - r.velocity2).norm() / c.v);
    }
  std::printf("\n");
}

void damped_sliding(const char* limit) {
  std::printf("## Damped gross sliding, friction limit `%s`: alumina at 10 m/s, 60 degrees, mu 0.092\n\n", limit);
  std::printf("| law | body | e | J_t / (mu J_n) | largest cos(friction, slip) | ledger / energy lost | lowest ledger value [J] |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const char* law : {"hertz_mindlin", "hooke"})
    for (const bool plane : {true, false})
      for (const double e : {0.2, 0.5, 0.8, 1.0}) {
        BinaryImpact b = alumina(law, e, 0.092);
        b.friction_limit = limit;
        const Vec3 v(10.0 * std::sin(kPi / 3.0), 0.0, -10.0 * std::cos(kPi / 3.0));
        b.plane = plane;
        b.velocity = plane ? v : Vec3(0.5 * v);
        b.velocity2 = plane ? Vec3::Zero() : Vec3(-0.5 * v);
        const BinaryImpactResult r = run_binary_impact(b);
        const double lost = r.kinetic_before - r.kinetic_after;
        std::printf("| %s | %s | %.1f | %.4f | %+.3f | %.4f | %.3g |\n", law, plane ? "plane" : "sphere", e,
                    r.tangential_impulse / (0.092 * r.normal_impulse), r.worst_friction_along_slip,
                    lost > 0.0 ? r.dissipated / lost : 0.0, r.min_dissipated);
      }
  // sinter C on steel
  BinaryImpact b = BinaryImpact::sinter_on_steel();
  b.friction_limit = limit;
  const BinaryImpactResult r = run_binary_impact(b);
  const double lost = r.kinetic_before - r.kinetic_after;
  std::printf("| hooke | sinter C 40 mm on steel, 5 m/s | 0.43 (mu 0.3) | %.4f | %+.3f | %.4f | %.3g |\n\n",
              r.tangential_impulse / (0.3 * r.normal_impulse), r.worst_friction_along_slip, r.dissipated / lost,
              r.min_dissipated);
}

void oblique(const char* law, const char* stiffness) {
  const double e = 0.98, mu = 0.092, nu = 0.23, rad = 0.0025;
  const double chi = 2.0 * (1.0 - nu) / (2.0 - nu);  // Mindlin's k_t/k_n, which the Psi scale uses
  std::printf("## Oblique impacts on a plane (tests 4 and 5), %s, tangential stiffness `%s`\n\n", law, stiffness);
  std::printf("Alumina, e 0.98, mu 0.092. Psi1 = chi V_t / (mu V_n), Psi2 = chi V_c,r / (mu V_n) with chi = 2 (1 - nu) / (2 - nu) = %.4f; "
              "gross sliding: Psi2 = Psi1 - 3.5 chi (1 + e) = Psi1 - %.3f.\n\n", chi, 3.5 * chi * (1.0 + e));
  std::printf("| incidence [deg] | rebound angle [deg] | spin [rad/s] | spin, sliding solution | Psi1 | Psi2 | ledger / energy lost |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (double deg : {2.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0}) {
    BinaryImpact b = alumina(law, e, mu);
    b.tangential_stiffness = stiffness;
    const double th = deg * kPi / 180.0, vn = 3.9 * std::cos(th), vt = 3.9 * std::sin(th);
    b.velocity = Vec3(vt, 0.0, -vn);
    const BinaryImpactResult r = run_binary_impact(b);
    const double vc = r.velocity.x() - rad * r.angular_velocity.y();  // contact point's rebound tangential speed (omega_y > 0 moves it back)
    const double lost = r.kinetic_before - r.kinetic_after;
    std::printf("| %.0f | %.2f | %.1f | %.1f | %.3f | %.3f | %.4f |\n", deg, std::atan2(r.velocity.x(), r.velocity.z()) * 180.0 / kPi,
                r.angular_velocity.y(), 2.5 * mu * (1.0 + e) * vn / rad, chi * vt / (mu * vn), chi * vc / (mu * vn),
                lost > 1e-12 * r.kinetic_before ? r.dissipated / lost : 1.0);
  }
  std::printf("\n");
}

}  // namespace

int main() {
  normal_impacts();
  damped_sliding("applied");
  damped_sliding("elastic");
  for (const char* stiffness : {"thesis", "mindlin"}) oblique("hertz_mindlin", stiffness);
  return 0;
}
