// # The impact test of the thesis's breakage model (Figure 10.4)
//
// Twenty-five identical 40 mm sinter C particles hit a steel plate at 5, 10 and 15 m/s. Each particle
// is the 18 x 18 UV-sphere polyhedron of section 10.1, its density adjusted to the measured 47 g by
// eq. 10.2 (1455 kg/m3), with a seeded random orientation (section 10.4). Contacts follow the Hooke
// law with the parameters of Tables 10.1 and 10.2 (G = 10 MPa, nu = 0.25; sinter-steel e = 0.43,
// mu_s = 0.839, mu_r = 0.5).
//
// Why: the breakage model (chapter 10) watches the peak compressive force of every particle and turns
// it back into an impact velocity with the linear correlation F = a v of eq. 10.3. This program
// measures that correlation: the median peak force of the 25 impacts at each speed, the slope a, and
// the rebound speed (restitution) the polyhedra show with the configured e = 0.43.
//
// Run:  ./build/examples/impact_test
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "dem/system.hpp"

using namespace st::dem;

int main() {
  MaterialTable mats;
  const int sinter = mats.add("sinter_C", 1455.0, 10e6, 0.25);
  const int steel = mats.add("steel", 7850.0, 210e9, 0.25);
  mats.set_pair(sinter, sinter, 0.75, 0.62, 0.5);
  mats.set_pair(sinter, steel, 0.43, 0.839, 0.5);
  Shape shape;
  shape.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(uv_sphere(0.040, 18, 18)));
  const double density = ParticleTemplate::density_for_mass(shape, 0.047);  // eq. 10.2 on the polyhedron's volume

  std::cout << fmt::format("40 mm UV-sphere polyhedron: {} vertices, {} faces, volume {:.4g} cm3, density {:.0f} kg/m3\n",
                           shape.polyhedron->vertices().size(), shape.polyhedron->mesh().triangles.size(),
                           shape.polyhedron->volume() * 1e6, density);
  std::cout << "\n speed   median peak force   a = F/v    mean rebound   rebound/impact\n";
  std::cout << "  m/s          N             N s/m        m/s            -\n";
  double sum_fv = 0.0, sum_vv = 0.0;
  for (double speed : {5.0, 10.0, 15.0}) {
    System sys(mats, make_contact_model("hooke", "exact", "cdt"));
    const int t = sys.add_template(ParticleTemplate::make("40_sinterC", sinter, shape, density, sys.materials()));
    sys.add_wall(System::plane("plate", steel, Vec3::Zero(), Vec3::UnitZ()));
    sys.set_time_step(5e-6, speed);  // the thesis's step (section 10.3)
    std::mt19937 rng(20261213);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int k = 0; k < 25; ++k)
      sys.add_particle(t, Vec3(0.06 * (k % 5), 0.06 * (k / 5), 0.0215), Vec3(0, 0, -speed),
                       Quat(g(rng), g(rng), g(rng), g(rng)).normalized());
    std::vector<double> peak(25, 0.0);
    for (int step = 0; step < 2000; ++step) {
      sys.step();
      for (std::size_t i = 0; i < sys.size(); ++i) peak[i] = std::max(peak[i], sys.compressive_force(i));
    }
    double rebound = 0.0;
    for (std::size_t i = 0; i < sys.size(); ++i) rebound += sys.velocity(i).norm() / 25.0;
    std::vector<double> sorted = peak;
    std::nth_element(sorted.begin(), sorted.begin() + 12, sorted.end());
    const double median = sorted[12];
    sum_fv += median * speed;
    sum_vv += speed * speed;
    std::cout << fmt::format("{:6.1f} {:16.0f} {:14.1f} {:12.2f} {:14.3f}\n", speed, median, median / speed, rebound, rebound / speed);
  }
  std::cout << fmt::format("\nleast-squares slope of eq. 10.3 through the origin: a = {:.1f} N s/m\n", sum_fv / sum_vv);
  return 0;
}
