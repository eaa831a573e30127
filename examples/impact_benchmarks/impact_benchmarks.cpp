// The particle-impact benchmarks of Chung and Ooi (2011) run by the engine: prints, as Markdown tables, the
// normal impacts against Hertz's and Hooke's closed forms, damped gross sliding (the tangential impulse against
// mu J_n, friction against the slip, the energy ledger against the energy lost), and the oblique impacts of
// alumina on a rigid plane as Chung and Ooi plot them (rebound angle, spin, Psi2 against Psi1) for the thesis's
// tangential stiffness (eq. 2.55) and Mindlin's. docs/contact_benchmarks.md holds its output.
//
//     ./build/examples/impact_benchmarks curves.csv > out.md
//     python3 scripts/plot_contact_benchmarks.py curves.csv docs/img
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "dem/binary_impact.hpp"
#include "dem/shapes.hpp"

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

/// One oblique impact of alumina on the rigid plane at `deg` from the normal (3.9 m/s); its row of the curves.
struct ObliqueRow {
  double deg, rebound_deg, spin, spin_sliding, psi1, psi2, ledger;
};

ObliqueRow oblique_impact(const char* law, const char* stiffness, double deg) {
  const double e = 0.98, mu = 0.092, nu = 0.23, rad = 0.0025;
  const double chi = 2.0 * (1.0 - nu) / (2.0 - nu);  // Mindlin's k_t/k_n, which the Psi scale uses
  BinaryImpact b = alumina(law, e, mu);
  b.tangential_stiffness = stiffness;
  const double th = deg * kPi / 180.0, vn = 3.9 * std::cos(th), vt = 3.9 * std::sin(th);
  b.velocity = Vec3(vt, 0.0, -vn);
  const BinaryImpactResult r = run_binary_impact(b);
  // the contact point's rebound tangential speed (a spin omega_y > 0 moves it back)
  const double vc = r.velocity.x() - rad * r.angular_velocity.y();
  const double lost = r.kinetic_before - r.kinetic_after;
  return {deg, std::atan2(r.velocity.x(), r.velocity.z()) * 180.0 / kPi, r.angular_velocity.y(), 2.5 * mu * (1.0 + e) * vn / rad,
          chi * vt / (mu * vn), chi * vc / (mu * vn), lost > 1e-12 * r.kinetic_before ? r.dissipated / lost : 1.0};
}

void oblique(const char* law, const char* stiffness, std::FILE* csv) {
  const double e = 0.98, nu = 0.23;
  const double chi = 2.0 * (1.0 - nu) / (2.0 - nu);
  std::printf("## Oblique impacts on a plane (tests 4 and 5), %s, tangential stiffness `%s`\n\n", law, stiffness);
  std::printf("Alumina, e 0.98, mu 0.092, 3.9 m/s. Psi1 = chi V_t / (mu V_n), Psi2 = chi V_c,r / (mu V_n) with chi = 2 (1 - nu) / (2 - nu) = %.4f; "
              "gross sliding: Psi2 = Psi1 - 3.5 chi (1 + e) = Psi1 - %.3f.\n\n", chi, 3.5 * chi * (1.0 + e));
  std::printf("| incidence [deg] | rebound angle [deg] | spin [rad/s] | spin, sliding solution | Psi1 | Psi2 | ledger / energy lost |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  // the curves at every half degree; the table at the benchmark's angles; the reversal's features
  double onset = -1.0, end = -1.0, deepest = 0.0, at = 0.0, worst_ledger = 0.0, last_psi2 = 0.0;
  for (int k = 2; k <= 178; ++k) {
    const double deg = 0.5 * k;
    const ObliqueRow r = oblique_impact(law, stiffness, deg);
    if (csv) std::fprintf(csv, "%s,%s,%.1f,%.5f,%.4f,%.4f,%.5f,%.5f,%.6f\n", law, stiffness, r.deg, r.rebound_deg, r.spin, r.spin_sliding, r.psi1,
                          r.psi2, r.ledger);
    if (r.psi2 < 0.0 && last_psi2 >= 0.0 && onset < 0.0) onset = r.psi1;
    if (r.psi2 >= 0.0 && last_psi2 < 0.0 && onset >= 0.0) end = r.psi1;
    if (r.psi2 < deepest) deepest = r.psi2, at = r.psi1;
    last_psi2 = r.psi2;
    worst_ledger = std::max(worst_ledger, std::abs(r.ledger - 1.0));
    for (double shown : {2.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0})
      if (deg == shown)
        std::printf("| %.0f | %.2f | %.1f | %.1f | %.3f | %.3f | %.4f |\n", r.deg, r.rebound_deg, r.spin, r.spin_sliding, r.psi1, r.psi2, r.ledger);
  }
  std::printf("\nReversal of the contact point (Psi2 < 0) for Psi1 from %.2f to %.2f, deepest Psi2 %.3f at Psi1 %.2f; "
              "the ledger within %.2f %% of the energy lost at every angle.\n\n", onset, end, deepest, at, 100.0 * worst_ledger);
}

/// Polyhedral cases: a UV sphere (the thesis's 40 mm body, sinter C, Hooke, frictionless, e = 1) on the plane in
/// three orientations against the sphere's closed form, and two of them head on, pole to pole.
void polyhedra() {
  std::printf("## Polyhedral spheres (sinter C, Hooke, e 1, mu 0, 1 m/s)\n\n");
  std::printf("| case | mesh | steps per contact | contact time / sphere's | largest force / sphere's | rebound | deflection [deg] | "
              "spin / (v/R) | energy error |\n|---|---|---|---|---|---|---|---|---|\n");
  auto base = [](int n) { return BinaryImpact::uv_sinter(n); };
  const double v_over_r = 1.0 / 0.02;
  for (int n : {18, 36}) {
    const Quat poses[] = {Quat::Identity(), Quat(Eigen::AngleAxisd(0.5 * kPi, Vec3::UnitX())),
                          Quat(Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized()))};
    const char* names[] = {"on a plane, pole down", "on a plane, equator down", "on a plane, tilted 0.3 rad"};
    for (int k = 0; k < 3; ++k) {
      BinaryImpact b = base(n);
      b.orientation = poses[k];
      const BinaryImpactResult r = run_binary_impact(b);
      std::printf("| %s | %d x %d | 200 | %.4f | %.4f | %.4f | %.2f | %.4f | %.1e |\n", names[k], n, n, r.contact_time / r.analytic_contact_time,
                  r.max_force / r.analytic_force, r.velocity.norm(), std::atan2(std::hypot(r.velocity.x(), r.velocity.y()), r.velocity.z()) * 180.0 / kPi,
                  r.angular_velocity.norm() / v_over_r, r.energy_error);
    }
    for (double spc : {50.0, 400.0}) {
      BinaryImpact b = base(n);
      b.plane = false;
      b.velocity = Vec3(0, 0, -0.5);
      b.velocity2 = Vec3(0, 0, 0.5);
      b.steps_per_contact = spc;
      const BinaryImpactResult r = run_binary_impact(b);
      const Vec3 dv = r.velocity - r.velocity2;
      std::printf("| head on, same pose | %d x %d | %.0f | %.4f | %.4f | %.4f | %.2f | %.4f | %.1e |\n", n, n, spc,
                  r.contact_time / r.analytic_contact_time, r.max_force / r.analytic_force, dv.z(),
                  std::atan2(std::hypot(dv.x(), dv.y()), dv.z()) * 180.0 / kPi, r.angular_velocity.norm() / (0.5 * v_over_r),
                  1.0 - r.kinetic_after / r.kinetic_before);
    }
  }
  std::printf("\nOn the plane the energy error is the largest |total - start| / start over the impact; head on it is the "
              "kinetic energy lost (e = 1; negative: gained). Spin head on against v/R of each body's 0.5 m/s.\n\n");
}

}  // namespace

int main(int argc, char** argv) {
  // argument: a CSV file for the oblique curves (scripts/plot_contact_benchmarks.py draws them)
  std::FILE* csv = argc > 1 ? std::fopen(argv[1], "w") : nullptr;
  if (argc > 1 && !csv) {
    std::fprintf(stderr, "impact_benchmarks: cannot write %s\n", argv[1]);
    return 1;
  }
  if (csv) std::fprintf(csv, "law,tangential_stiffness,incidence_deg,rebound_deg,spin_rad_s,spin_sliding_rad_s,psi1,psi2,ledger_over_loss\n");
  normal_impacts();
  damped_sliding("applied");
  damped_sliding("elastic");
  for (const char* law : {"hertz_mindlin", "hooke"})
    for (const char* stiffness : {"thesis", "mindlin"}) oblique(law, stiffness, csv);
  polyhedra();
  if (csv && std::fclose(csv) != 0) {
    std::fprintf(stderr, "impact_benchmarks: writing %s failed\n", argv[1]);
    return 1;
  }
  return 0;
}
