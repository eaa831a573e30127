// # Does the polyhedral contact converge with the mesh? (issue 12, section 10.3 and eq. 10.3)
//
// A 40 mm, 47 g sinter C body (Tables 10.1-10.2: G = 10 MPa, nu = 0.25; sinter-steel e = 0.43, Hooke,
// the exact restitution calibration, dt = 5e-6 s) is dropped onto a steel plane at 3, 5, 10, 15 and 24 m/s,
// 25 seeded random orientations per speed. The breakage model reads a particle's impact energy from its
// peak compressive force through one slope a = F / v (eq. 10.3), so that slope must be a property of the
// body, not of how finely it is meshed, and it must not drift with speed (the thesis found its 18 x 18
// slope, 367.29 N s/m, linear from 3 to 24 m/s, Figure 10.8).
//
// The program prints the median peak force over speed, a = F / v, for the exact sphere and for UV-sphere
// polyhedra of 8 x 8 to 36 x 36 facets, then each body's slope relative to the sphere's, and the spread of
// the slope over speed. `--faces` adds a face-on and an edge-on impact of a cube of the same mass.
//
// Run:  ./build/examples/contact_convergence
#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <iostream>
#include <random>
#include <vector>

#include "dem/system.hpp"

using namespace st::dem;

namespace {

/// What the body hits: the steel plane, a steel plate as a mesh wall, or a polyhedral steel block (a free
/// particle of 212 kg, so the reduced mass is the body's to 2e-4).
enum class Target { plane, mesh, block };

/// Median over 25 orientations of the peak compressive force [N] of one body dropped at `speed` [m/s].
double median_peak(const Shape& shape, double speed, const Quat* fixed = nullptr, Target target = Target::plane) {
  MaterialTable mats;
  const int sinter = mats.add("sinter_C", 1455.0, 10e6, 0.25);
  const int steel = mats.add("steel", 7850.0, 210e9, 0.25);
  mats.set_pair(sinter, sinter, 0.75, 0.62, 0.5);
  mats.set_pair(sinter, steel, 0.43, 0.839, 0.5);
  std::vector<double> peaks;
  std::mt19937 rng(20261215);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = fixed ? 1 : 25;
  for (int k = 0; k < n; ++k) {
    System sys(mats, make_contact_model("hooke", "exact", "cdt"));
    const double density = ParticleTemplate::density_for_mass(shape, 0.047);
    const int t = sys.add_template(ParticleTemplate::make("body", sinter, shape, density, sys.materials()));
    if (target == Target::plane) {
      sys.add_wall(System::plane("plate", steel, Vec3::Zero(), Vec3::UnitZ()));
    } else if (target == Target::mesh) {
      TriMesh plate;
      plate.vertices = {Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)};  // its diagonal under the body
      plate.triangles = {{0, 1, 2}, {0, 2, 3}};
      sys.add_wall(System::mesh_wall("plate", steel, plate));
    } else {
      Shape block;
      block.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(box(0.3, 0.3, 0.3)));
      const int b = sys.add_template(ParticleTemplate::make("block", steel, block, 7850.0, sys.materials()));
      sys.add_particle(b, Vec3(0, 0, -0.15), Vec3::Zero());
    }
    sys.set_gravity(Vec3::Zero());
    sys.set_time_step(5e-6, 24.0);
    const Quat q = fixed ? *fixed : Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
    sys.add_particle(t, Vec3(0, 0, shape.bounding_radius() + 1e-4), Vec3(0, 0, -speed), q);
    double peak = 0.0;
    const std::size_t body = target == Target::block ? 1 : 0;
    for (int step = 0; step < 4000; ++step) {
      sys.step();
      peak = std::max(peak, sys.compressive_force(body));
      if (sys.velocity(body).z() > 0.0 && sys.contact_count() == 0 && peak > 0.0) break;
    }
    peaks.push_back(peak);
  }
  std::nth_element(peaks.begin(), peaks.begin() + n / 2, peaks.end());
  return peaks[static_cast<std::size_t>(n / 2)];
}

Shape polyhedron(const TriMesh& m) {
  Shape s;
  s.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(m));
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<double> speeds = {3.0, 5.0, 10.0, 15.0, 24.0};
  std::vector<std::pair<std::string, Shape>> bodies;
  Shape sphere;
  sphere.sphere_radius = 0.020;
  bodies.emplace_back("sphere", sphere);
  for (int n : {8, 12, 18, 36}) bodies.emplace_back(fmt::format("UV {} x {}", n, n), polyhedron(uv_sphere(0.040, n, n)));
  for (const auto& [target, label] : {std::pair{Target::plane, "a steel plane"}, std::pair{Target::mesh, "a steel mesh wall"},
                                      std::pair{Target::block, "a polyhedral steel block"}}) {
    std::cout << "slope a = median peak force / impact speed [N s/m], 40 mm 47 g sinter C onto " << label << ", Hooke, e = 0.43\n\n";
    std::cout << fmt::format("{:<12}", "body");
    for (double v : speeds) std::cout << fmt::format("{:>9.0f} m/s", v);
    std::cout << "   vs sphere (worst)   spread over speed\n";
    std::vector<double> ref;
    for (const auto& [name, shape] : bodies) {
      std::vector<double> a;
      for (double v : speeds) a.push_back(median_peak(shape, v, nullptr, target) / v);
      if (ref.empty()) ref = a;
      std::cout << fmt::format("{:<12}", name);
      double worst = 0.0;
      for (std::size_t k = 0; k < a.size(); ++k) {
        std::cout << fmt::format("{:13.1f}", a[k]);
        worst = std::max(worst, std::abs(a[k] / ref[k] - 1.0));
      }
      const auto [lo, hi] = std::minmax_element(a.begin(), a.end());
      std::cout << fmt::format("   {:8.1f} %         {:8.1f} %\n", 100.0 * worst, 100.0 * (*hi / *lo - 1.0));
    }
    std::cout << "\n";
  }
  std::cout << "the thesis's 18 x 18 body: 367.29 N s/m (Figure 10.8)\n";
  if (argc > 1 && std::strcmp(argv[1], "--faces") == 0) {
    // a cube of the same mass, face-on and edge-on (45 degrees about x)
    const double side = 0.0323;
    const TriMesh cube = box(side, side, side);
    const Shape c = polyhedron(cube);
    const Quat face = Quat::Identity(), edge(Eigen::AngleAxisd(M_PI / 4, Vec3::UnitX()));
    std::cout << "\ncube 32.3 mm:    speed   face-on a    edge-on a\n";
    for (double v : speeds)
      std::cout << fmt::format("              {:6.0f} {:12.1f} {:12.1f}\n", v, median_peak(c, v, &face) / v, median_peak(c, v, &edge) / v);
  }
  return 0;
}
