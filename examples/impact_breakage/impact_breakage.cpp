// # The impact test with breakage on (Figure 10.4, section 10.8)
//
// Twenty-five (with --large: a thousand) 40 mm sinter C particles hit a steel plate at 5, 10 and
// 15 m/s, each in a seeded random orientation (section 10.4). Every particle watches its compressive
// force; 50 steps after its peak it is judged: the peak force becomes an impact speed through the
// calibrated eq. 10.3 (v = maxCF / a), then a specific energy E_cs = v^2 / 2, and one uniform draw
// against the replacement probabilities at that energy picks the particle's fate: it stays, or it is
// replaced by the Voronoi pattern of the drawn size class, the fragments taking its pose and its
// rigid-body velocity field. Fragments of the 25 mm class are breakable again (levels: 2).
//
// Why: the mass fractions after one impact must reproduce the probability table the model was given;
// the program checks that with the decisions' own energies (the "expected" column: the mean of the
// table at every judged E_cs) and shows the table at the nominal E_cs = v^2 / 2 beside it. With 25
// particles the draws scatter (the thesis ran its shatter test 25 times for that reason); with 1000
// the PSD by name follows the expectation closely. It also prints each event's worst conservation
// error and the geometric size analysis beside the names: 1D passing (the smallest dimension, as the
// vibrating sorter), 2D passing (the middle one, as a square-mesh sieve), and the sorter's classes
// converted to sieve classes by Table 6.6.
//
// Run from the repository root:  ./build/examples/impact_breakage [--large]
#include <fmt/format.h>

#include <cstring>
#include <iostream>
#include <random>

#include "calibration/evaluation.hpp"
#include "calibration/impact_tests.hpp"
#include "dem/force_calibration.hpp"
#include "dem/scenario.hpp"
#include "examples/progress.hpp"

using namespace st::dem;

int run(int argc, char** argv) {
  const bool large = argc > 1 && std::strcmp(argv[1], "--large") == 0;
  const int count = large ? 1000 : 25;
  const Scenario sc = Scenario::load("examples/impact_breakage/impact_breakage.yaml");
  const auto& classes = sc.breakage->library.classes.uppers();
  std::cout << fmt::format("{} particles of 40 mm sinter C per speed; classes (upper edges, mm):", count);
  for (double c : classes) std::cout << fmt::format(" {:g}", c * 1e3);
  std::cout << "\n";
  for (double speed : {5.0, 10.0, 15.0}) {
    System sys = sc.build();
    BreakageModel model = sc.breakage->build(sys);
    sys.set_time_step(sc.time_step, sc.max_speed);
    const int t = sys.find_template("40_sinterC");
    const double r = sys.particle_template(t).shape.bounding_radius();
    std::mt19937 rng(20261213);
    const int per_row = static_cast<int>(std::ceil(std::sqrt(count)));
    for (int k = 0; k < count; ++k)
      sys.add_particle(t, Vec3(3.0 * r * (k % per_row), 3.0 * r * (k / per_row), 1.02 * r), Vec3(0, 0, -speed), random_orientation(rng));
    const auto steps = static_cast<int>(std::llround(sc.duration / sc.time_step));
    st::examples::StepProgress progress(fmt::format("{:.0f} m/s", speed), steps);
    for (int k = 0; k < steps; ++k) {
      sys.step();
      model.after_step(sys);
      progress(k + 1, sys);
    }
    // what the decisions expect: the table at each judged energy, averaged
    const BodyLaw& law = model.laws()[0];
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(classes.size()));
    double worst = 0.0, e_mean = 0.0;
    int judged = 0;
    for (const auto& e : model.events()) {
      worst = std::max({worst, e.mass_error, e.momentum_error, e.angular_momentum_error});
      if (e.parent > static_cast<std::uint64_t>(count)) continue;  // the parents' first impact only
      expected += law.table.at(e.e_cs);
      e_mean += e.e_cs;
      ++judged;
    }
    if (judged > 0) {
      expected /= judged;
      e_mean /= judged;
    }
    PsdBox all{"all", Vec3::Constant(-10), Vec3::Constant(10), {}};
    for (auto c = classes.rbegin(); c != classes.rend(); ++c) all.edges.push_back(*c);
    const PsdResult psd = measure_psd(sys, all);
    const Eigen::VectorXd nominal = law.table.at(0.5 * speed * speed);
    // the vibrating sorter's 1D classes converted to the sieve's 2D ones by Table 6.6 (boxes fine to coarse)
    const st::calibration::SorterBoxes boxes(all.edges);
    Eigen::VectorXd sorter(static_cast<Eigen::Index>(boxes.size()));
    for (std::size_t b = 0; b < boxes.size(); ++b) sorter(static_cast<Eigen::Index>(b)) = psd.by_1d[b];
    // one PSD on its own: the nonnegative, mass-conserving inverse (the exact one gave -6.15 % at 5 m/s)
    const Eigen::VectorXd sieve = st::calibration::SorterConversion::table_6_6(boxes).to_sieve_nonnegative(sorter);
    std::cout << fmt::format("\n{:.0f} m/s: nominal E_cs {:.1f} J/kg, judged {} parents at mean E_cs {:.1f} J/kg; {} decisions, "
                             "{} broke, {} particles now; worst conservation error at an event {:.1e}\n",
                             speed, 0.5 * speed * speed, judged, e_mean, model.events().size(), model.breakages(), sys.size(), worst);
    std::cout << "  class        by name    expected   table at nominal   by 1D passing   by 2D passing   1D to 2D by Table 6.6   [mass %]\n";
    for (std::size_t k = 0; k < classes.size(); ++k) {
      const std::size_t j = classes.size() - 1 - k;  // the sensor's classes are ascending
      const std::string label = k + 1 < classes.size() ? fmt::format("{:g}-{:g} mm", classes[k + 1] * 1e3, classes[k] * 1e3)
                                                       : fmt::format("<{:g} mm", classes[k] * 1e3);
      std::cout << fmt::format("  {:<10} {:9.2f} {:11.2f} {:14.2f} {:15.2f} {:15.2f} {:17.2f}\n", label, 100 * psd.by_name[j] / psd.mass,
                               100 * expected(static_cast<Eigen::Index>(k)), 100 * nominal(static_cast<Eigen::Index>(k)),
                               100 * psd.by_1d[j] / psd.mass, 100 * psd.by_2d[j] / psd.mass,
                               100 * sieve(static_cast<Eigen::Index>(j)) / psd.mass);
    }
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
