// # The angle-of-repose test of section 7.3
//
// A steel cylinder of 212 mm inner diameter stands on a steel plate, filled with sinter; it is lifted
// at 67 mm/s until the bulk has slid out and formed a cone, whose angle calibrates the sinter-sinter
// friction (the thesis measured 24 degrees for sinter B 31.5-50 mm and matched it with polyhedra,
// mu_s = 0.62, mu_r = 0.5, Hooke contacts, section 10.3).
//
// Here: coarse sinter polyhedra (ellipsoid-like, d_min / d_med / d_max = 26 / 32 / 40 mm after
// Table 5.1's shape ratios, 8 x 6 facets), seeded random orientations, poured into the cylinder,
// settled, then the cylinder is lifted. The cone angle is the slope of the pile's surface height over
// the radius between 20 % and 80 % of the pile's radius. A small bulk for a quick run: scale `count` up.
//
// Run:  ./build/examples/angle_of_repose [count] [rolling_friction] [seed]
//       (a few minutes for the default 130 particles; rolling_friction is the sinter-sinter and sinter-steel
//       mu_r of the cdt rolling law, default 0.5 as Table 10.2; seed: the orientations and jitter of the pour,
//       default 7: a small bulk's angle scatters by several degrees from seed to seed, so average seeds)
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cmath>
#include <iostream>
#include <random>

#include "dem/system.hpp"
#include "examples/progress.hpp"

using namespace st::dem;

namespace {
TriMesh cylinder(double r, double h, int n) {
  TriMesh m;
  for (int k = 0; k < n; ++k) {
    const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
    const Vec3 p0(r * std::cos(a0), r * std::sin(a0), 0), p1(r * std::cos(a1), r * std::sin(a1), 0);
    const int o = static_cast<int>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {p0, p0 + Vec3(0, 0, h), p1 + Vec3(0, 0, h), p1});
    m.triangles.push_back({o, o + 1, o + 2});  // facing inwards
    m.triangles.push_back({o, o + 2, o + 3});
  }
  return m;
}
}  // namespace

int main(int argc, char** argv) {
  const int count = argc > 1 ? std::max(10, std::atoi(argv[1])) : 130;
  const double mu_r = argc > 2 ? std::max(0.0, std::atof(argv[2])) : 0.5;
  const auto seed = static_cast<std::uint32_t>(argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 7);
  MaterialTable mats;
  const int sinter = mats.add("sinter_B", 1990.0, 10e6, 0.25);  // particle density 50-150 mm (section 5.2)
  const int steel = mats.add("steel", 7850.0, 210e9, 0.25);
  mats.set_pair(sinter, sinter, 0.75, 0.62, mu_r);
  mats.set_pair(sinter, steel, 0.43, 0.839, mu_r);
  System sys(mats, make_contact_model("hooke", "exact", "cdt"));
  sys.set_threads(1);  // a small bed: threads would only wait for each other
  Shape shape;
  shape.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(ellipsoid(0.026, 0.032, 0.040, 8, 6)));
  const int t = sys.add_template(ParticleTemplate::make("40_sinterB", sinter, shape, 0.0, sys.materials()));
  sys.add_wall(System::plane("plate", steel, Vec3::Zero(), Vec3::UnitZ()));
  Wall tube = System::mesh_wall("cylinder", steel, cylinder(0.106, 1.0, 48));
  const int tube_index = sys.add_wall(tube);
  sys.set_time_step(2e-5, 3.0);
  // pour: a loose column of layers inside the cylinder
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // 13 places per layer on a 42 mm grid inside the tube (the particles' largest dimension is 40 mm)
  std::vector<Vec3> slots;
  for (int ix = -2; ix <= 2; ++ix)
    for (int iy = -2; iy <= 2; ++iy)
      if (std::hypot(ix * 0.042, iy * 0.042) < 0.085) slots.emplace_back(ix * 0.042, iy * 0.042, 0.0);
  for (int k = 0; k < count; ++k) {
    const std::size_t slot = static_cast<std::size_t>(k) % slots.size();
    const double z = 0.025 + 0.042 * static_cast<double>(static_cast<std::size_t>(k) / slots.size());
    sys.add_particle(t, slots[slot] + Vec3(0.001 * u(rng), 0.001 * u(rng), z), Vec3::Zero(),
                     Quat(g(rng), g(rng), g(rng), g(rng)).normalized());
  }
  const auto w0 = std::chrono::steady_clock::now();
  auto phase = [&](const char* name, double seconds) {
    const auto steps = static_cast<long>(seconds / sys.time_step());
    st::examples::StepProgress progress(name, steps);
    for (long k = 0; k < steps; ++k) {
      sys.step();
      progress(k + 1, sys);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    std::cout << fmt::format("{:8s} t = {:5.2f} s   kinetic {:.3g} J   contacts {}   ({:.0f} s wall)\n", name, sys.time(),
                             sys.energies().kinetic, sys.contact_count(), wall);
  };
  phase("settle", 1.0);
  // lift the cylinder at 67 mm/s (section 7.3): its motion becomes a translation
  double top = 0.0;
  for (std::size_t i = 0; i < sys.size(); ++i) top = std::max(top, sys.position(i).z());
  WallMotion lift;
  lift.kind = WallMotion::Kind::translation;
  lift.velocity = Vec3(0, 0, 0.067);
  sys.set_wall_motion(tube_index, lift);
  phase("lift", (top + 0.05) / 0.067);
  phase("rest", 1.0);
  // cone angle from the surface profile
  double rmax = 0.0;
  for (std::size_t i = 0; i < sys.size(); ++i) rmax = std::max(rmax, std::hypot(sys.position(i).x(), sys.position(i).y()));
  const int bins = 8;
  std::vector<double> hmax(bins, 0.0), rmid(bins, 0.0);
  for (std::size_t i = 0; i < sys.size(); ++i) {
    const double r = std::hypot(sys.position(i).x(), sys.position(i).y());
    const int b = static_cast<int>((r / rmax - 0.2) / 0.6 * bins);
    if (b < 0 || b >= bins) continue;
    hmax[static_cast<std::size_t>(b)] = std::max(hmax[static_cast<std::size_t>(b)], sys.position(i).z());
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (int b = 0; b < bins; ++b) {
    if (hmax[static_cast<std::size_t>(b)] <= 0.0) continue;
    const double r = rmax * (0.2 + 0.6 * (b + 0.5) / bins);
    sx += r;
    sy += hmax[static_cast<std::size_t>(b)];
    sxx += r * r;
    sxy += r * hmax[static_cast<std::size_t>(b)];
    ++n;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  std::cout << fmt::format("\n{} particles, rolling friction {:g}, seed {}, pile radius {:.0f} mm: cone angle {:.1f} deg (thesis test, sinter B "
                           "31.5-50 mm: 24 deg)\n",
                           sys.size(), mu_r, seed, rmax * 1e3, std::atan(-slope) * 180 / M_PI);
  return 0;
}
