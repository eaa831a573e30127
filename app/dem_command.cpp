/// `sintertwin dem SCENARIO.yaml`: runs a DEM scenario with a progress line and writes its results.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "dem/peer_drop.hpp"
#include "dem/scenario.hpp"

namespace st::app {


void add_dem(CLI::App& app, std::function<int()>& action) {
  struct Options {
    std::string file, out, restart;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  auto* c = app.add_subcommand("dem", "run a DEM scenario (particles, walls, contact laws; HDF5 and ParaView output)");
  c->add_option("scenario", o->file, "scenario YAML (see examples/ and 'sintertwin schema dem')")->required();
  c->add_option("--out", o->out, "output directory (default results/<scenario stem>)");
  c->add_option("--restart", o->restart,
                "continue from the checkpoint in an earlier results.h5 (its history is carried into --out, which may be its own)");
  c->add_flag("--quiet", o->quiet, "print nothing on success");
  c->callback([&action, o]() {
    action = [o]() {
      const dem::Scenario s = dem::Scenario::load(o->file);
      const std::string out = o->out.empty() ? (std::filesystem::path("results") / std::filesystem::path(o->file).stem()).string() : o->out;
      const auto t0 = std::chrono::steady_clock::now();
      auto progress = [&](double t, double end, std::uint64_t steps, std::size_t n, std::size_t contacts) {
        if (o->quiet) return;
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = steps / std::max(wall, 1e-9);
        const double eta = rate > 0 ? (end - t) / s.time_step / rate : 0.0;
        std::cerr << fmt::format("\r  dem: t = {:.4f} of {:.4f} s, {} particles, {} contacts, {:.3g} steps/s, ETA {:.1f} s   ", t, end,
                                 n, contacts, rate, eta)
                  << std::flush;
      };
      // Ctrl-C or a TERM (a batch system's time limit) finishes the step, writes the checkpoint and closes the
      // files; a second one kills at once (the handler resets itself)
      if (!o->quiet) std::cerr << "  estimate: " << s.estimate().str() << "\n";
      const InterruptGuard guard;
      auto last_placing = std::chrono::steady_clock::now();
      const auto placing = [&](long placed, long total) {
        const auto now = std::chrono::steady_clock::now();
        if (o->quiet || (placed < total && now - last_placing < std::chrono::milliseconds(500))) return;
        last_placing = now;
        std::cerr << fmt::format("\r  placing particles: {} of {} ({:.1f} s)   ", placed, total,
                                 std::chrono::duration<double>(now - t0).count())
                  << (placed == total ? "\n" : "") << std::flush;
      };
      const dem::DemRunSummary r =
          dem::run_scenario(s, out, progress, o->restart, [] { return InterruptGuard::requested(); }, placing);
      if (r.interrupted) {
        std::cerr << "\n";
        std::cout << fmt::format("{}: interrupted at t = {:.6g} s after {} steps; the checkpoint is in {}/results.h5.\n"
                                 "Continue with: sintertwin dem {} --restart {}/results.h5 --out {}\n",
                                 s.name, r.end_time, r.steps, out, o->file, out, out);
        return 1;
      }
      if (!o->quiet) {
        std::cerr << "\n";
        for (const auto& w : r.notes) std::cout << w << "\n";
        for (const auto& w : r.warnings) std::cout << "warning: " << w << "\n";
        std::cout << fmt::format("{}: {} steps in {:.2f} s ({:.3g} particle-steps/s), {} particles, {} snapshots\n", s.name, r.steps,
                                 r.wall_seconds, r.steps * static_cast<double>(r.particles) / std::max(r.wall_seconds, 1e-9),
                                 r.particles, r.snapshots);
        const auto& e = r.energies;
        std::cout << fmt::format("  energy [J]: kinetic {:.4g}, rotational {:.4g}, potential {:.4g}, elastic {:.4g}, dissipated "
                                 "{:.4g}, wall work {:.4g}\n",
                                 e.kinetic, e.rotational, e.potential, e.elastic, e.dissipated, e.wall_work);
        std::cout << fmt::format("  largest compressive force on a particle: {:.4g} N\n", r.max_compressive_force);
        if (s.breakage)
          std::cout << fmt::format("  breakage: {} decisions, {} broke; fracture energy {:.4g} J; worst relative error at an "
                                   "event: mass {:.2g}, momentum {:.2g}\n",
                                   r.breakage_events, r.breakages, e.fracture, r.worst_mass_error, r.worst_momentum_error);
        double fed = 0.0, out_mass = 0.0;
        for (double m : r.fed_mass) fed += m;
        for (double m : r.outflow_mass) out_mass += m;
        if (fed > 0.0 || out_mass > 0.0)
          std::cout << fmt::format("  fed {:.4g} kg during the run, {:.4g} kg left the domain\n", fed, out_mass);
        for (const auto& [name, p] : r.psd) {
          std::cout << fmt::format("  psd '{}': {} particles, {:.4g} kg; mass % by name / 1D / 2D passing per class:\n", name, p.count,
                                   p.mass);
          for (std::size_t k = 0; k < p.by_name.size(); ++k)
            if (p.mass > 0)
              std::cout << fmt::format("    class {}: {:6.2f} {:6.2f} {:6.2f}\n", k, 100 * p.by_name[k] / p.mass, 100 * p.by_1d[k] / p.mass,
                                       100 * p.by_2d[k] / p.mass);
        }
        std::cout << "Results written to " << out << "/ (results.h5" << (s.vtk ? ", run.pvd for ParaView" : "") << ")\n";
      }
      return 0;
    };
  });
}

void add_bench_drop(CLI::App& app, std::function<int()>& action) {
  auto o = std::make_shared<dem::PeerDropOptions>();
  auto* c = app.add_subcommand("bench-drop", "time the drop scenario of ../shared/peers; prints the peers' summary line");
  c->add_option("-N,--particles", o->particles, "number of particles")->capture_default_str();
  auto* steps = c->add_option("--steps", o->steps, "steps (default 6000, window A)")->capture_default_str();
  auto window = std::make_shared<std::string>();
  c->add_option("--window", *window,
                "the peers' windows: A 6000 steps (free fall, first impact), B 20000 (layers landing), C 300000 (1.5 s: a settled "
                "pile, about 1.1 contacts per particle)")
      ->check(CLI::IsMember({"A", "B", "C"}))
      ->excludes(steps);
  c->add_option("--shape", o->shape, "sphere, poly200 or uv18")->check(CLI::IsMember({"sphere", "poly200", "uv18"}))->capture_default_str();
  c->add_option("--model", o->model, "hooke or hertz_mindlin (default: hertz for spheres, hooke for polyhedra)")
      ->check(CLI::IsMember({"hooke", "hertz_mindlin"}));
  c->add_option("-j,--threads", o->threads, "threads")->capture_default_str();
  c->add_option("--sort-interval", o->sort_interval, "steps between spatial sorts of the particles (0: never)")->capture_default_str();
  c->add_flag("--timing", o->timing, "print the steps' wall time by phase after the summary line (which phases run on one thread)");
  c->callback([&action, o, window]() {
    if (*window == "A") o->steps = 6000;
    if (*window == "B") o->steps = 20000;
    if (*window == "C") o->steps = 300000;
    action = [o]() {
      const dem::PeerDropResult r = dem::run_peer_drop(*o);
      std::cout << r.line << "\n" << r.table;
      return 0;
    };
  });
}

}  // namespace st::app
