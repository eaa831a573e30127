// # The shatter test of section 11.1
//
// 7.5 kg of sinter C 25-40 mm (160 particles of 47 g, the 18 x 18 UV-sphere polyhedra of Figure 10.4)
// fall 3.8 m onto a steel plate; the fragment size distribution after the drop is analysed. The
// simulation runs 25 times with different seeds (the thesis did, because 160 particles scatter) and
// reports the mean and standard deviation of every size class, and how the cumulative mean settles
// as replicates add particles (Figure 11.4).
//
// Simplifications, stated: the 3.8 m fall itself is not stepped (0.88 s without air drag is
// analytic): the sample starts as a loose column just above the plate, every particle at the
// free-fall speed sqrt(2 g h) = 8.63 m/s, so the column still lands particle on particle (the heap's
// impacts break particles too). The tests' own results (Figure 11.3) and the deviations of Figure
// 11.4 are figures whose data are lost; the convergence is therefore shown against the mean of all
// replicates (its sum of squared deviations, eq. 11.1 with the final mean in place of T_i).
// Materials, contacts, breakage and a of eq. 10.3 are those of examples/impact_breakage.
//
// Run from the repository root:  ./build/examples/shatter_test [replicates (default 25)]
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <random>

#include "dem/force_calibration.hpp"
#include "dem/scenario.hpp"
#include "examples/progress.hpp"

using namespace st::dem;

namespace {

/// One drop: the mass per class (by name, coarsest first) [kg], and the number of breakages.
std::pair<std::vector<double>, std::size_t> drop(const Scenario& sc, std::uint32_t seed, int particles) {
  System sys = sc.build();
  BreakageModel model = sc.breakage->build(sys);
  sys.set_time_step(sc.time_step, 10.0);
  const int t = sys.find_template("40_sinterC");
  const double r = sys.particle_template(t).shape.bounding_radius();
  const double speed = std::sqrt(2.0 * 9.81 * 3.8);
  // a loose column over the flap's 0.25 m square: random positions, no two closer than 2.1 r
  std::mt19937 rng(seed);
  auto u = [&] { return static_cast<double>(rng()) / 4294967296.0; };
  std::vector<Vec3> placed;
  double top = 1.05 * r;
  while (static_cast<int>(placed.size()) < particles) {
    bool ok = false;
    Vec3 x;
    for (int attempt = 0; attempt < 200 && !ok; ++attempt) {
      x = Vec3(0.25 * u(), 0.25 * u(), top + 2.2 * r * u());
      ok = true;
      for (const Vec3& p : placed) ok = ok && (p - x).norm() > 2.1 * r;
    }
    if (!ok) {
      top += 2.2 * r;
      continue;
    }
    placed.push_back(x);
    sys.add_particle(t, x, Vec3(0, 0, -speed), random_orientation(rng));
  }
  // until the last layer has landed and every judgement is made
  const double duration = (top + 2.2 * r) / speed + 0.03;
  const auto steps = static_cast<int>(std::ceil(duration / sc.time_step));
  st::examples::StepProgress progress("drop", steps);
  for (int k = 0; k < steps; ++k) {
    sys.step();
    model.after_step(sys);
    progress(k + 1, sys);
  }
  const auto& classes = sc.breakage->library.classes.uppers();
  PsdBox all{"all", Vec3::Constant(-100), Vec3::Constant(100), {}};
  for (auto c = classes.rbegin(); c != classes.rend(); ++c) all.edges.push_back(*c);
  const PsdResult psd = measure_psd(sys, all);
  std::vector<double> mass;
  for (std::size_t k = 0; k < classes.size(); ++k) mass.push_back(psd.by_name[classes.size() - 1 - k]);
  return {mass, model.breakages()};
}

int run(int argc, char** argv) {
  const int replicates = argc > 1 ? std::max(1, std::atoi(argv[1])) : 25;
  const int particles = 160;
  const Scenario sc = Scenario::load("examples/impact_breakage/impact_breakage.yaml");
  const auto& classes = sc.breakage->library.classes.uppers();
  const std::size_t nc = classes.size();
  std::vector<std::vector<double>> fractions;  // per replicate, mass % per class
  std::cout << fmt::format("shatter test: {} replicates of {} particles (7.5 kg) from 3.8 m onto steel\n", replicates, particles);
  for (int rep = 0; rep < replicates; ++rep) {
    const auto [mass, broke] = drop(sc, 1000u + static_cast<std::uint32_t>(rep), particles);
    double total = 0.0;
    for (double m : mass) total += m;
    std::vector<double> f;
    for (double m : mass) f.push_back(100.0 * m / total);
    fractions.push_back(f);
    std::cout << fmt::format("  replicate {:2d}: {:4d} breakages, {:.4f} kg, 25-40 mm {:5.1f} %, <6.3 mm {:5.2f} %\n", rep + 1, broke,
                             total, f.front(), f.back());
  }
  std::cout << "\n  class        mean [%]   std [%]\n";
  std::vector<double> mean(nc, 0.0);
  for (std::size_t k = 0; k < nc; ++k) {
    double s = 0.0, s2 = 0.0;
    for (const auto& f : fractions) {
      s += f[k];
      s2 += f[k] * f[k];
    }
    mean[k] = s / replicates;
    const double var = replicates > 1 ? (s2 - s * s / replicates) / (replicates - 1) : 0.0;
    const std::string label = k + 1 < nc ? fmt::format("{:g}-{:g} mm", classes[k + 1] * 1e3, classes[k] * 1e3)
                                         : fmt::format("<{:g} mm", classes[k] * 1e3);
    std::cout << fmt::format("  {:<10} {:9.2f} {:9.2f}\n", label, mean[k], std::sqrt(std::max(0.0, var)));
  }
  std::cout << "\n  convergence (Figure 11.4): particles   sum of squared deviations of the cumulative mean from the final [%^2]\n";
  std::vector<double> cum(nc, 0.0);
  for (int n = 1; n <= replicates; ++n) {
    double dev = 0.0;
    for (std::size_t k = 0; k < nc; ++k) {
      cum[k] += fractions[static_cast<std::size_t>(n - 1)][k];
      dev += std::pow(cum[k] / n - mean[k], 2);
    }
    std::cout << fmt::format("  {:33d} {:12.3f}\n", n * particles, dev);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
