/// sintertwin: the command-line program.
///   sintertwin run FILE [--out DIR] [--hours H] [--set unit.key=value ...]
///   sintertwin validate FILE...
///   sintertwin schema [NAME]
///   sintertwin compare FILE [FILE...] [--variant "label:unit.key=value[,unit.key=value]" ...]
///   sintertwin compare FILE --node N --device D[:key=value,...] --device ... [--out DIR]
///   sintertwin fit-material TESTS.csv --out MATERIAL.yaml [options]
///   sintertwin generate-impact-tests SPEC.yaml --out TESTS.csv
///   sintertwin dem SCENARIO.yaml [--out DIR] [--restart results.h5]
///   sintertwin matrices FLOWSHEET.yaml [--cache DIR]
///   sintertwin shape SCAN --out SHAPE.stl [--faces N]
///   sintertwin check-mesh WALL.stl [--closed] [--repair OUT.stl]
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <H5public.h>
#include <fmt/format.h>
#include <sundials/sundials_config.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>
#include <regex>
#include <sstream>

#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "app/mpi_farm.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "sintertwin_version.hpp"
#include "coupling/dem_source.hpp"
#include "plant/segregation.hpp"
#include "calibration/generator.hpp"
#include "core/hdf5.hpp"
#include "calibration/impact_tests.hpp"
#include "dem/scenario.hpp"
#include "pbm/breakage_function.hpp"
#include "pbm/material.hpp"
#include "pbm/probability.hpp"
#include "plant/dynamic.hpp"
#include "plant/forecast.hpp"
#include "plant/partition.hpp"
#include "plant/transfer.hpp"
#include "study/study.hpp"

namespace st::plant {
void print_device_schemas(std::ostream& out);
}

namespace {

using namespace st;

void print_schemas(std::ostream& out, const std::string& only) {
  auto want = [&](const std::string& n) { return only.empty() || only == n; };
  auto section = [&](const std::string& title) { out << "\n== " << title << " ==\n"; };
  if (want("flowsheet")) {
    section("flowsheet file");
    plant::Flowsheet::schema().print(out);
    plant::Flowsheet::size_classes_schema().print(out);
    plant::Flowsheet::economics_schema().print(out);
    plant::Flowsheet::steady_schema().print(out);
    plant::Flowsheet::dynamic_schema().print(out);
    plant::Flowsheet::intervals_schema().print(out);
    section("tear-stream methods (key 'method' of the steady section)");
    for (const auto& e : plant::tear_methods().entries()) e.schema.print(out);
  }
  if (want("units")) {
    section("unit types (every unit also takes: name, type, feed, material, doc)");
    for (const auto& e : plant::unit_types().entries()) e.schema.print(out);
    section("transfer devices (key 'device' of a transfer unit)");
    plant::print_device_schemas(out);
    section("matrix sources (key 'matrix' of a transfer unit: a name, or a map with 'source' and its keys)");
    for (const auto& e : plant::matrix_sources().entries()) e.schema.print(out);
    section("segregation sources (key 'segregation' of a bunker: a name, or a map with 'source' and its keys)");
    for (const auto& e : plant::segregation_sources().entries()) e.schema.print(out);
    section("screen partition curves (key 'partition' of screens and blast furnaces)");
    for (const auto& e : plant::partition_curves().entries()) e.schema.print(out);
  }
  if (want("material")) {
    section("material file");
    pbm::Material::schema().print(out);
    pbm::Material::threshold_schema().print(out);
    pbm::Material::continuous_schema().print(out);
    pbm::Material::temperature_schema().print(out);
    section("breakage functions (key 'breakage_function', selector 'model')");
    for (const auto& e : pbm::breakage_functions().entries()) e.schema.print(out);
    section("breakage probability models (key 'probability', selector 'model')");
    for (const auto& e : pbm::probability_models().entries()) e.schema.print(out);
  }
  if (want("dem")) {
    section("DEM scenario file (sintertwin dem)");
    dem::Scenario::print_schemas(out);
  }
  if (want("study")) {
    section("study file (sintertwin study)");
    study::StudyDefinition::schema().print(out);
    study::StudyDefinition::option_schema().print(out);
    section("reference file of a study (its entry: source, compared, checks)");
    study::StudyDefinition::check_schema().print(out);
    section("check kinds (key 'kind' of a reference check)");
    for (const auto& k : study::check_kinds()) out << "  " << k.name << ": " << k.doc << "\n";
  }
  if (want("impact-tests")) {
    section("impact-test generator file (sintertwin generate-impact-tests)");
    calibration::GeneratorSpec::schema().print(out);
    calibration::GeneratorSpec::fraction_schema().print(out);
    calibration::GeneratorSpec::scatter_schema().print(out);
  }
}

std::string default_out_dir(const std::string& file) {
  return (std::filesystem::path("results") / std::filesystem::path(file).stem()).string();
}

int cmd_run(const std::string& file, std::string out_dir, double hours, const std::vector<std::string>& sets, bool quiet,
            const coupling::DemContext& dem) {
  plant::Flowsheet fs = plant::Flowsheet::load(file, sets);
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<plant::SteadyState> steady;
  {
    // DEM matrices and bunker fillings missing from the cache are built first. Ctrl-C meanwhile checkpoints
    // the running builds (beside the cache) and stops; the same command resumes them
    const app::InterruptGuard guard;
    try {
      steady.emplace(fs.solve_steady());
    } catch (const coupling::BuildInterrupted& e) {
      std::cerr << "\n";
      std::cout << e.what() << "\nContinue with the same command (the same flowsheet, --set and --cache).\n";
      return 1;
    }
    if (app::InterruptGuard::requested()) {  // (between builds: nothing to checkpoint)
      std::cerr << "\ninterrupted\n";
      return 1;
    }
  }
  const plant::SteadyState& s = *steady;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  plant::Forecast f = plant::make_forecast(fs, s);
  const auto i0 = std::chrono::steady_clock::now();
  plant::add_intervals(fs, f, fs.interval_options());
  const double interval_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - i0).count();
  if (out_dir.empty()) out_dir = default_out_dir(file);
  if (!quiet) {
    if (!dem.reports.empty()) {
      std::cerr << "\n";
      std::cout << "DEM matrices of the transfer points:";
      app::print_matrix_reports(std::cout, dem.reports);
      std::cout << "\n";
    }
    plant::print_forecast(std::cout, f);
    std::cout << fmt::format("  steady state solved in     {:10.1f} ms{}\n", ms, dem.reports.empty() ? "" : " (DEM matrices included)");
    if (f.intervals) std::cout << fmt::format("  intervals computed in      {:10.1f} ms ({} steady solves)\n", interval_ms, f.intervals->samples);
  }
  // the forecast's files and the dynamic run's as one output: a failure anywhere leaves none of them behind
  core::StagedOutput staged(out_dir);
  plant::write_forecast_csv(staged.path("forecast.csv"), f);
  plant::write_streams_csv(staged.path("streams.csv"), fs, s);
  plant::write_forecast_json(staged.path("forecast.json"), f);
  plant::write_forecast_html(staged.path("report.html"), f);
  if (hours > 0.0) {
    const auto w0 = std::chrono::steady_clock::now();
    auto last = w0;
    auto progress = [&](double t, double end, long steps) {
      const auto now = std::chrono::steady_clock::now();
      if (quiet || std::chrono::duration<double>(now - last).count() < 0.5) return;
      last = now;
      const double wall = std::chrono::duration<double>(now - w0).count();
      const double eta = t > 0 ? wall * (end - t) / t : 0.0;
      std::cerr << fmt::format("\r  dynamic: {:.1f} h of {:.1f} h, {} steps, {:.0f} steps/s, ETA {:.1f} s   ", t / 3600,
                               end / 3600, steps, steps / std::max(wall, 1e-9), eta)
                << std::flush;
    };
    const plant::DynamicResult r = plant::run_dynamic(fs, hours * 3600.0, progress);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    plant::write_dynamic_csv(staged.path("timeseries.csv"), r);
    plant::write_dynamic_hdf5(staged.path("timeseries.h5"), r, fs.name());
    if (!quiet) {
      std::cerr << "\n";
      std::cout << fmt::format("\nDynamic run: {:.1f} h simulated in {:.2f} s ({} states, {} CVODE steps, {} RHS evaluations)\n",
                               hours, wall, r.state_size, r.steps, r.rhs_evaluations);
      const auto& rf = r.series("return_fines_t_per_h");
      double mean = 0.0;
      for (std::size_t k = 1; k < r.time.size(); ++k) mean += 0.5 * (rf[k] + rf[k - 1]) * (r.time[k] - r.time[k - 1]);
      mean /= r.time.back();
      std::cout << fmt::format("  mean return fines {:.2f} t/h, {} events\n", mean, r.events.size());
      const auto& held = r.series("holdup_change_t");
      std::cout << fmt::format("  mass balance error {:.2e} (relative, largest at an output time; holdup change {:.3f} t, "
                               "steady {:.2e})\n", r.max_mass_balance_error, held.back(), f.mass_balance_error);
      for (const auto& e : r.events) std::cout << fmt::format("  {:8.2f} h  {}\n", e.time / 3600.0, e.text);
    }
  }
  staged.commit();
  if (!quiet) std::cout << "\nResults written to " << out_dir << "/\n";
  return 0;
}

/// `sintertwin validate FILE...`: recognises every file type the program reads by its extension and its
/// top-level keys, checks it as the command that reads it would, or says which command checks it.
void validate_file(const std::string& f) {
  namespace fs = std::filesystem;
  if (!fs::is_regular_file(f)) throw st::core::ConfigError(st::core::Location{f, 0, 0}, "", "a readable file", "none at this path");
  const std::string ext = fs::path(f).extension().string();
  if (ext == ".csv") {
    const calibration::ImpactSeries series =
        calibration::read_impact_csv(f, calibration::SorterBoxes({6.3e-3, 10e-3, 16e-3, 25e-3, 40e-3, 50e-3, 100e-3}));
    std::cout << fmt::format("{}: ok (impact-test CSV, {} shots, read with the default sorter boxes 6.3-100 mm; "
                             "fit-material --classes reads other boxes)\n", f, series.shots.size());
    return;
  }
  if (ext == ".h5") {
    st::core::Hdf5Reader h(f);
    const std::string kind = h.exists("/format") ? h.strings("/format").at(0)
                             : h.exists("/checkpoint") ? std::string("DEM results (sintertwin dem)")
                                                       : std::string("an HDF5 file");
    std::cout << fmt::format("{}: an HDF5 file ({}): a DEM matrix is checked against its key when `sintertwin run` or "
                             "`matrices` reads it, DEM results by `sintertwin dem --restart`\n", f, kind);
    return;
  }
  const st::core::ConfigNode root = st::core::load_yaml_file(f);
  root.require_map("a YAML file of this program (a map of keys)");
  auto has = [&](const char* k) { return root.child(k).defined(); };
  if (has("units")) {
    plant::Flowsheet fs = plant::Flowsheet::load(f);
    std::cout << fmt::format("{}: ok (flowsheet: {} units, {} connections, {} size classes, {} material(s))\n", f, fs.units().size(),
                             fs.edges().size(), fs.classes().size(), fs.materials().size());
  } else if (has("templates")) {
    const dem::Scenario sc = dem::Scenario::load(f);
    const std::size_t placed = sc.build().size();  // placement errors too (overlaps, a box too small)
    std::cout << fmt::format("{}: ok (DEM scenario '{}': {} templates, {} walls, {} factories placing {} particles, {:g} s)\n", f,
                             sc.name, sc.templates.size(), sc.walls.size(), sc.factories.size(), placed, sc.duration);
  } else if (has("breakage_function") || has("breakage_threshold")) {
    const pbm::Material m = pbm::Material::load(f);
    std::cout << fmt::format("{}: ok (material '{}')\n", f, m.name());
  } else if (has("shots_per_level") || (has("seed") && has("fractions"))) {
    calibration::GeneratorSpec::load(f);
    std::cout << fmt::format("{}: ok (impact-test generator spec for sintertwin generate-impact-tests)\n", f);
  } else if (has("materials") && has("interactions")) {
    std::cout << fmt::format("{}: a DEM parameter file (materials and pairs): checked with the scenario that names it "
                             "('parameters: FILE'), by sintertwin validate SCENARIO.yaml or sintertwin dem\n", f);
  } else if (has("options") && has("flowsheet")) {
    const study::StudyDefinition s = study::StudyDefinition::load(f);  // the flowsheet of every option and the reference too
    std::cout << fmt::format("{}: ok (study '{}': {} options at '{}', {} replicates, {} checks of the thesis)\n", f, s.title, s.options.size(),
                             s.node, s.replicates, s.checks.size());
  } else if (!root.entries().empty() && std::all_of(root.entries().begin(), root.entries().end(), [](const auto& kv) {
               return kv.second.is_map() && kv.second.child("checks").defined();
             })) {
    std::cout << fmt::format("{}: a reference file of studies (the thesis's statements per study): each entry is checked with the "
                             "study that names it, by sintertwin validate STUDY.yaml or sintertwin study\n", f);
  } else if (has("coefficient") && has("exponent")) {
    std::cout << fmt::format("{}: a force calibration (sintertwin calibrate-force): checked with the scenario whose breakage "
                             "section names it ('calibration: FILE')\n", f);
  } else {
    root.fail("a file type of this program: a flowsheet ('units'), a study ('options', 'flowsheet'), a DEM scenario ('templates'), a material "
              "('breakage_function'), an impact-test spec ('shots_per_level'), a DEM parameter file ('materials' and "
              "'interactions') or a force calibration ('coefficient')",
              "none of their keys");
  }
}

/// `sintertwin --version`.
std::string version_text() {
  return fmt::format("sintertwin {} (git {}, {} build)\n  Eigen {}.{}.{}, SUNDIALS {}, HDF5 {}.{}.{}, yaml-cpp {}, CLI11 {}, fmt {}.{}.{}, "
                     "compiler GCC {}",
                     SINTERTWIN_VERSION, SINTERTWIN_GIT_COMMIT, SINTERTWIN_BUILD_TYPE, EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
                     EIGEN_MINOR_VERSION, SUNDIALS_VERSION, H5_VERS_MAJOR, H5_VERS_MINOR, H5_VERS_RELEASE, SINTERTWIN_YAML_CPP_VERSION,
                     CLI11_VERSION, FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100, __VERSION__);
}

/// A usage error (README: exit code 2): one line saying what is wrong, then the usage of the (sub)command that
/// was being parsed and where its options are listed.
int usage_error(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  const CLI::App* sub = &app;
  for (const CLI::App* s : app.get_subcommands()) sub = s;
  std::string what = e.what();
  // an unknown first word is a mistyped command: name the closest
  if (argc > 1 && argv[1][0] != '-' && sub == &app) {
    std::vector<std::string> names;
    for (const CLI::App* s : app.get_subcommands({})) names.push_back(s->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end())
      what = fmt::format("unknown command '{}' (did you mean '{}'?)", argv[1], st::core::closest(argv[1], names));
  }
  // CLI11's range checks print the largest double in full: say what is meant
  what = std::regex_replace(what, std::regex("Value (.*) not in range ([-0-9.e+]+) to [0-9]{100,}\\.0+"), "'$1' is not a number >= $2");
  std::cerr << "error: " << what << "\n";
  std::string usage;
  std::istringstream help(sub->help());
  for (std::string line; std::getline(help, line);)
    if (line.rfind("Usage:", 0) == 0) usage = sub == &app ? "Usage: sintertwin" + line.substr(line.find(' ', 7)) : "Usage: sintertwin " + line.substr(7);
  const std::string path = sub == &app ? "sintertwin" : "sintertwin " + sub->get_name();
  if (!usage.empty()) std::cerr << usage << "\n";
  std::cerr << "Run '" << path << " --help' for the options.\n";
  return 2;
}

}  // namespace

/// The program on one rank; `farm` is set under MPI.
int run_program(int argc, char** argv, const std::shared_ptr<st::coupling::ReplicateFarm>& farm) {
  CLI::App app{"sintertwin: return-fines digital twin of the sinter path (sinter plant to blast furnace)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text());

  std::string run_file, run_out;
  double hours = 0.0;
  bool quiet = false;
  std::vector<std::string> sets;
  auto* run = app.add_subcommand("run", "steady-state forecast (and with --hours a dynamic run) of a flowsheet");
  run->add_option("file", run_file, "flowsheet YAML")->required();
  run->add_option("--out", run_out, "output directory (default results/<file stem>)");
  run->add_option("--hours", hours, "also run the dynamic model for this many hours")->check(CLI::NonNegativeNumber);
  run->add_option("--set", sets, "override a key: unit.key=value (repeatable)");
  run->add_flag("--quiet", quiet, "print nothing on success");
  const std::shared_ptr<coupling::DemContext> dem = app::register_dem(&quiet);
  run->add_option("--cache", dem->cache_dir, "DEM matrix cache directory (default: <flowsheet stem>.dem-cache beside the flowsheet)");
  run->add_option("--checkpoint-interval", dem->checkpoint_interval,
                  "wall seconds between the checkpoints of a running DEM build (0: only on Ctrl-C); an interrupted build resumes")
      ->check(CLI::NonNegativeNumber);

  std::vector<std::string> validate_files;
  auto* validate = app.add_subcommand("validate", "check files without running: flowsheets, DEM scenarios, materials, impact-test "
                                                  "CSVs and specs (others: which command checks them)");
  validate->add_option("files", validate_files, "files of any type the program reads")->required();

  std::string schema_name;
  auto* schema = app.add_subcommand("schema", "print every key of every file type, unit, device and model");
  schema->add_option("section", schema_name, "flowsheet, units, material, impact-tests, dem or study (default: all)")
      ->check(CLI::IsMember({"flowsheet", "units", "material", "impact-tests", "dem", "study"}));

  std::function<int()> action;
  app::add_fit_material(app, action);
  app::add_dem(app, action);
  app::add_calibrate(app, action);
  app::add_bench_drop(app, action);
  app::add_shape(app, action);
  app::add_matrices(app, action, dem, &quiet);
  app::add_compare(app, action, dem);
  app::add_study(app, action, dem, &quiet);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(app, e, argc, argv);
  }
  const bool ranks = farm && farm->size() > 1;
  const std::string who = ranks ? fmt::format("[rank {}] ", farm->rank()) : std::string();
  if (ranks && !app.got_subcommand("matrices")) {
    std::cerr << who << "error: only 'sintertwin matrices' runs on several MPI ranks (" << farm->size() << " here)\n";
    return 2;
  }
  dem->farm = farm;
  if (ranks && farm->rank() != 0) quiet = true;  // rank 0 reports
  try {
    if (action) return action();
    if (*run) return cmd_run(run_file, run_out, hours, sets, quiet, *dem);
    if (*validate) {
      for (const auto& f : validate_files) validate_file(f);
      return 0;
    }
    if (*schema) {
      print_schemas(std::cout, schema_name);
      return 0;
    }
  } catch (const st::core::ConfigError& e) {
    std::cerr << who + "error: " + e.what() + "\n";  // one write: ranks' lines do not interleave
    return 2;
  } catch (const std::exception& e) {
    std::cerr << who + "error: " + e.what() + "\n";
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  std::shared_ptr<st::coupling::ReplicateFarm> farm;
  try {
    farm = st::app::start_mpi_farm(&argc, &argv);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  const int rc = run_program(argc, argv, farm);
  // a failing rank stops the whole job (the others may wait in a collective): nothing more is written
  if (rc != 0) st::app::abort_mpi_farm(rc);
  st::app::finish_mpi_farm();
  return rc;
}
