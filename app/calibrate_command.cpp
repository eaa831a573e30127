/// `sintertwin calibrate-force` and `sintertwin calibrate-restitution`: the breakage model's inputs from
/// simulated impact tests (sections 10.4 and 10.5).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "app/commands.hpp"
#include "dem/force_calibration.hpp"

namespace st::app {

void add_calibrate(CLI::App& app, std::function<int()>& action) {
  struct Options {
    std::string file, out, wall, tmpl;
    std::vector<double> velocities{6.0, 12.0, 18.0, 24.0};
    int impacts = 1000;
    unsigned seed = 1;
    int threads = 1;
    double target = 0.0, speed = 5.0;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  auto* f = app.add_subcommand("calibrate-force",
                               "eq. 10.3 a of every breakable body from random-orientation impacts, and the power law a(m)");
  f->add_option("scenario", o->file, "DEM scenario with a 'breakage' section (else its polyhedral templates)")->required();
  f->add_option("--out", o->out, "calibration YAML to write (reference it as breakage.calibration)")->required();
  f->add_option("--velocities", o->velocities, "impact speeds in m/s (default 6 12 18 24)")->delimiter(',');
  f->add_option("--impacts", o->impacts, "random orientations per speed (default 1000, section 10.4)")->check(CLI::PositiveNumber);
  f->add_option("--wall-material", o->wall, "material of the plate (default: the scenario's first wall)");
  f->add_option("--seed", o->seed, "seed of the orientations");
  f->add_option("-j,--threads", o->threads, "threads of each impact system (the same forces on any number; default 1)")
      ->check(CLI::PositiveNumber);
  f->add_flag("--quiet", o->quiet, "print nothing on success");
  f->callback([&action, o]() {
    action = [o]() {
      const dem::Scenario s = dem::Scenario::load(o->file);
      dem::ImpactOptions io;
      io.velocities = o->velocities;
      io.impacts = o->impacts;
      io.seed = o->seed;
      io.wall_material = o->wall;
      io.threads = o->threads;
      auto progress = [&](const std::string& what, std::size_t done, std::size_t total) {
        if (!o->quiet) std::cerr << fmt::format("\r  calibrate-force: {} ({} of {} impact series)   ", what, done, total) << std::flush;
      };
      const dem::ForceCalibrationResult r = dem::calibrate_force(s, io, progress);
      dem::write_force_calibration(o->out, r, o->file);
      if (!o->quiet) {
        std::cerr << "\n";
        for (const auto& t : r.templates) {
          std::string f;
          for (double x : t.median_force) f += fmt::format(" {:.4g}", x);
          std::cout << fmt::format("{:>16}: mass {:8.3f} g, a = {:8.2f} N s/m (R^2 {:.4f}); median peak force [N]:{}\n", t.name,
                                   t.mass * 1e3, t.a, t.r2, f);
        }
        std::cout << fmt::format("power law: a = {:.2f} N s/m (m / 1 kg)^{:.4f} (log-log R^2 {:.4f})\n", r.coefficient, r.exponent, r.r2);
        std::cout << "Written " << o->out << "\n";
      }
      return 0;
    };
  });
  auto* e = app.add_subcommand("calibrate-restitution",
                               "the contact law's restitution that makes polyhedra rebound with a measured coefficient (section 10.5)");
  e->add_option("scenario", o->file, "DEM scenario")->required();
  e->add_option("--template", o->tmpl, "particle template")->required();
  e->add_option("--target", o->target, "measured restitution (normal rebound speed / impact speed)")->required()->check(CLI::Range(0.0, 1.0));
  e->add_option("--speed", o->speed, "impact speed in m/s (default 5)")->check(CLI::PositiveNumber);
  e->add_option("--impacts", o->impacts, "random orientations (default 1000)")->check(CLI::PositiveNumber);
  e->add_option("--wall-material", o->wall, "material of the plate (default: the scenario's first wall)");
  e->add_option("--seed", o->seed, "seed of the orientations");
  e->add_flag("--quiet", o->quiet, "print nothing on success");
  e->callback([&action, o]() {
    action = [o]() {
      const dem::Scenario s = dem::Scenario::load(o->file);
      auto progress = [&](const std::string& what, std::size_t, std::size_t) {
        if (!o->quiet) std::cerr << "  " << what << "\n";
      };
      const dem::RestitutionResult r =
          dem::calibrate_restitution(s, o->tmpl, o->target, o->speed, o->impacts, o->wall, o->seed, progress);
      if (!o->quiet)
        std::cout << fmt::format("pair restitution {:.4f}: the polyhedra rebound with {:.4f} (target {:.4f}) after {} simulations\n",
                                 r.pair_restitution, r.measured, o->target, r.iterations.size());
      return 0;
    };
  });
}

}  // namespace st::app
