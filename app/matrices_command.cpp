/// `sintertwin matrices FLOWSHEET`: builds the DEM breakage matrix of every transfer point whose matrix
/// source is `dem` and that the cache does not hold yet, with progress per node, then prints a summary.
/// The DEM source itself is registered here for every command (run, compare, matrices).
#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <memory>

#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "coupling/bunker_fill.hpp"
#include "coupling/dem_source.hpp"
#include "plant/flowsheet.hpp"

namespace st::app {

std::shared_ptr<coupling::DemContext> register_dem(bool* quiet) {
  auto ctx = std::make_shared<coupling::DemContext>();
  auto last = std::make_shared<std::chrono::steady_clock::time_point>();
  ctx->progress = [quiet, last](const coupling::BuildProgress& p) {
    if (quiet && *quiet) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - *last < std::chrono::milliseconds(500)) return;
    *last = now;
    const double done = p.to_feed > 0 ? static_cast<double>(p.collected) / static_cast<double>(p.to_feed) : 0.0;
    const double eta = p.eta >= 0.0 ? p.eta : done > 0.0 ? p.wall * (1.0 - done) / done : 0.0;
    std::cerr << fmt::format("\r  {}: replicates {} done, {} running of {}{}, {}/{} particles fed, {} through, {} in the scene, {} breakages, "
                             "{:.2f} s simulated, {:.3g} particle-steps/s, ETA {:.0f} s   ",
                             p.node, p.replicates_done, p.replicates_running, p.replicates, p.phase.empty() ? "" : " (" + p.phase + ")", p.fed,
                             p.to_feed, p.collected, p.in_scene, p.breakages, p.simulated, p.particle_steps_per_second, eta)
              << std::flush;
  };
  ctx->interrupt = [] { return InterruptGuard::requested(); };  // (false unless a command installed the guard)
  coupling::register_dem_source(plant::matrix_sources(), ctx);
  coupling::register_dem_segregation_source(plant::segregation_sources(), ctx);
  return ctx;
}

void print_matrix_reports(std::ostream& out, const std::vector<coupling::NodeReport>& reports) {
  if (reports.empty()) {
    out << "No transfer point uses 'matrix: dem'.\n";
    return;
  }
  out << fmt::format("\n{:<16} {:<20} {:>10} {:>10} {:>10} {:>9} {:>10} {:>10}  {:<6} {}\n", "node", "device", "particles", "breakages",
                     "wall s", "set-up s", "dt s", "rounds", "source", "fines made per feed class (95 % interval)");
  for (const auto& r : reports) {
    std::string fines;
    for (const auto& f : r.fines_per_class)
      fines += fmt::format("{}{} {:.2f} +- {:.2f} %", fines.empty() ? "" : ", ", f.label, 100.0 * f.fraction, 100.0 * f.half_width);
    const std::string rounds = r.precise ? std::to_string(r.rounds) : std::to_string(r.rounds) + " (cap)";
    out << fmt::format("{:<16} {:<20} {:>10} {:>10} {:>10.1f} {:>9.1f} {:>10.3g} {:>10}  {:<6} {}\n", r.node, r.device, r.particles,
                       r.breakages, r.wall_seconds, r.setup_seconds, r.time_step, rounds, r.from_cache ? "cache" : "built", fines);
  }
  for (const auto& r : reports) {
    std::string parts;
    for (const auto& [part, share] : r.impacts_by_part) parts += fmt::format("{}{} {:.0f} %", parts.empty() ? "" : ", ", part, 100.0 * share);
    out << fmt::format("  {}: {:.2f} judged impacts per fed particle{}{}{}\n", r.node, r.impacts_per_particle, parts.empty() ? "" : ": ", parts,
                       r.retained_particles > 0 ? fmt::format("; {} particles ({:.3g} kg) retained in the device, collected as they were",
                                                              r.retained_particles, r.retained_mass)
                                                : std::string());
  }
  for (const auto& r : reports) out << fmt::format("  {}: {}\n", r.node, r.cache_file);
  for (const auto& r : reports)
    if (r.reused_within >= 0.0)
      out << fmt::format("  {}: not cached for this inflow; read the matrix of an inflow within {:.3g} % of it (rebuild_drift)\n", r.node,
                         100.0 * r.reused_within);
  for (const auto& r : reports)
    if (!r.precise)
      out << fmt::format("  {}: the particle cap (max_particles) stopped the stop rule before every interval was within +- {:.3g} %\n", r.node,
                         100.0 * r.precision);
}

void add_matrices(CLI::App& app, std::function<int()>& action, std::shared_ptr<coupling::DemContext> ctx, bool* quiet) {
  struct Options {
    std::string file;
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Options>();
  auto* m = app.add_subcommand("matrices", "build the DEM breakage matrices of the transfer points with 'matrix: dem' (cached)");
  m->add_option("file", o->file, "flowsheet YAML")->required();
  m->add_option("--cache", ctx->cache_dir, "matrix cache directory (default: <flowsheet stem>.dem-cache beside the flowsheet)");
  m->add_option("--set", o->sets, "override a key: unit.key=value (repeatable)");
  m->add_option("--write-scenarios", ctx->scenario_dir, "write every replicate's DEM scenario there (run one with 'sintertwin dem')");
  m->add_option("--checkpoint-interval", ctx->checkpoint_interval,
                 "wall seconds between the checkpoints of a running replicate (0: only on Ctrl-C); an interrupted build resumes")
      ->check(CLI::NonNegativeNumber);
  m->add_flag("--quiet", *quiet, "print nothing on success");
  m->callback([&action, o, ctx, quiet]() {
    action = [o, ctx, quiet]() {
      const auto t0 = std::chrono::steady_clock::now();
      plant::Flowsheet fs = plant::Flowsheet::load(o->file, o->sets);
      // Ctrl-C checkpoints the running replicates (beside the matrix files in the cache) and stops; the
      // same command resumes them
      const InterruptGuard guard;
      try {
        fs.solve_steady();  // asks every transfer point for its matrix in flowsheet order: missing ones are built
      } catch (const coupling::BuildInterrupted& e) {
        std::cerr << "\n";
        std::cout << e.what() << "\nContinue with the same command (the same flowsheet, --set and --cache).\n";
        return 1;
      }
      if (!*quiet) {
        std::cerr << "\n";
        print_matrix_reports(std::cout, ctx->reports);
        std::cout << fmt::format("\n{} matrices in {:.1f} s\n", ctx->reports.size(),
                                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      return 0;
    };
  });
}

}  // namespace st::app
