/// `sintertwin fit-material` and `sintertwin generate-impact-tests`: the material calibration from the
/// automated impact tester's CSV (thesis chapter 6, section 10.1), and synthetic test series.
#include "app/commands.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "calibration/calibrate.hpp"
#include "calibration/generator.hpp"
#include "core/units.hpp"

namespace st::app {

namespace {

std::vector<double> parse_list(const std::string& text, const std::string& dimension, const std::string& unit,
                               const std::string& option) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      out.push_back(core::parse_quantity(item, dimension, unit));
    } catch (const std::exception& e) {
      throw std::invalid_argument(fmt::format("{}: '{}' is not a {} ({})", option, item, dimension, e.what()));
    }
  }
  if (out.empty()) throw std::invalid_argument(option + ": an empty list");
  return out;
}

calibration::SorterConversion parse_shares(const std::string& text, const calibration::SorterBoxes& boxes) {
  if (text.empty()) return calibration::SorterConversion::table_6_6(boxes);
  std::vector<double> share(boxes.size(), 1.0);
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("--sorter-shares: items 'UPPER_EDGE=SHARE', e.g. '16=0.369'");
    const double edge = core::parse_quantity(item.substr(0, eq), "length", "mm");
    const double s = core::parse_quantity(item.substr(eq + 1), "fraction", "");
    bool found = false;
    for (std::size_t b = 1; b < boxes.size(); ++b)
      if (std::abs(boxes.upper(b) - edge) <= 1e-9) {
        share[b] = s;
        found = true;
      }
    if (!found) throw std::invalid_argument(fmt::format("--sorter-shares: {:g} mm is not an upper box edge", edge * 1e3));
  }
  return calibration::SorterConversion(share);
}

std::string sibling(const std::string& path, const std::string& suffix) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

void print_fit(std::ostream& out, const std::string& what, const calibration::CurveFit& f) {
  out << fmt::format("  {:<34} ", what);
  if (!f.valid) {
    out << "not fitted (" << f.note << ")\n";
    return;
  }
  for (std::size_t k = 0; k < f.names.size(); ++k)
    out << fmt::format("{} = {:.4g}{}{}{}  ", f.names[k], f.values[k],
                       k < f.errors.size() && std::isfinite(f.errors[k]) ? fmt::format(" +- {:.2g}", f.errors[k]) : "",
                       f.units[k] == "-" ? "" : " ", f.units[k] == "-" ? "" : f.units[k]);
  out << fmt::format("R^2 = {:.4f}{}\n", f.r2, f.note.empty() ? "" : "  (" + f.note + ")");
}

}  // namespace

void add_fit_material(CLI::App& app, std::function<int()>& action) {
  struct Options {
    std::string csv, out, report, levels_csv, classes = "6.3,10,16,25,40,50,100", sorting = "1d", shares, breakpoints = "14,49",
                                                   level_gap = "0.5", probability = "auto", e_max = "2000", anchor = "auto",
                                                   base, name;
    bool to_sieve = false, quiet = false;
    std::size_t min_shots = 50;
  };
  auto o = std::make_shared<Options>();
  auto* c = app.add_subcommand("fit-material", "fit a material file to an impact-test series (the tester's CSV)");
  c->add_option("csv", o->csv, "impact-test CSV: fraction, m0, v, m1..mN (see README)")->required();
  c->add_option("--out", o->out, "material YAML to write")->required();
  c->add_option("--report", o->report, "HTML report (default: beside --out, <stem>.html)");
  c->add_option("--levels-csv", o->levels_csv, "per-level table (default: beside --out, <stem>_levels.csv)");
  c->add_option("--classes", o->classes, "upper edges of the sorter boxes, ascending, mm (m1 is the first box)")->capture_default_str();
  c->add_option("--sorting", o->sorting, "how the fragments were classified: 1d (vibrating sorter) or 2d (sieve)")->capture_default_str()
      ->check(CLI::IsMember({"1d", "2d"}));
  c->add_flag("--to-sieve", o->to_sieve, "convert 1D-sorted PSDs to 2D sieve classes (Table 6.6) for the fits");
  c->add_option("--sorter-shares", o->shares,
                "same-class shares of the 1D sorter per box upper edge, e.g. '16=0.369,25=0.548,40=0.89' (Table 6.6)");
  c->add_option("--breakpoints", o->breakpoints, "breakpoints of the replacement tables, J/kg")->capture_default_str();
  c->add_option("--min-shots", o->min_shots, "valid shots a level needs to enter the fits")->capture_default_str()->check(CLI::Range(1, 100000000));
  c->add_option("--level-gap", o->level_gap, "velocity gap between energy levels without pressure/level column, m/s")->capture_default_str();
  c->add_option("--probability", o->probability, "breakage probability model: auto, weibull or lognormal")->capture_default_str()
      ->check(CLI::IsMember({"auto", "weibull", "lognormal"}));
  c->add_option("--e-max", o->e_max, "E_max of the lognormal model (eq. 2.41), J/kg")->capture_default_str();
  c->add_option("--zero-anchor", o->anchor, "replacement row at E = 0: own (parent class), free, or auto")->capture_default_str()
      ->check(CLI::IsMember({"auto", "own", "free"}));
  c->add_option("--base", o->base, "material file for what impact tests do not measure (default: thesis values)");
  c->add_option("--name", o->name, "material name (default: the CSV file stem)");
  c->add_flag("--quiet", o->quiet, "print nothing on success");
  c->callback([&action, o, c]() {
    (void)c;
    action = [o]() {
      const calibration::SorterBoxes boxes(parse_list(o->classes, "length", "mm", "--classes"));
      calibration::CalibrationOptions opt;
      opt.evaluation.sorting = o->sorting == "1d" ? calibration::Sorting::one_d : calibration::Sorting::two_d;
      opt.evaluation.to_sieve = o->to_sieve;
      opt.evaluation.min_shots = o->min_shots;
      opt.evaluation.level_gap = core::parse_quantity(o->level_gap, "speed", "m/s");
      opt.breakpoints = parse_list(o->breakpoints, "specific_energy", "J/kg", "--breakpoints");
      opt.probability = o->probability;
      opt.lognormal_e_max = core::parse_quantity(o->e_max, "specific_energy", "J/kg");
      if (!(opt.lognormal_e_max > 0.0))
        throw core::ConfigError(core::Location{"--e-max " + o->e_max, 0, 0}, "", "a positive energy (E_max of eq. 2.41)", o->e_max);
      opt.zero_anchor = o->anchor;
      opt.name = o->name;
      if (o->to_sieve && o->sorting == "2d") throw std::invalid_argument("--to-sieve converts 1D data; the series is 2d already");
      const calibration::SorterConversion conv = parse_shares(o->shares, boxes);
      const core::ConfigNode base_root = o->base.empty()
                                             ? core::load_yaml_string(calibration::default_base_material_yaml(), "<built-in base>")
                                             : core::load_yaml_file(o->base);
      const pbm::Material base = pbm::Material::from_node(base_root);
      const calibration::ImpactSeries series = calibration::read_impact_csv(o->csv, boxes);
      const calibration::Calibration cal = calibration::calibrate(series, boxes, opt, conv, base);
      const std::string report = o->report.empty() ? sibling(o->out, ".html") : o->report;
      const std::string levels = o->levels_csv.empty() ? sibling(o->out, "_levels.csv") : o->levels_csv;
      calibration::write_calibration(cal, base_root, o->out, report, levels);
      if (!o->quiet) {
        const auto& ev = cal.evaluation;
        std::cout << fmt::format("{}: {} shots, {} valid, {} invalid; {} energy levels ({} used)\n", o->csv, ev.shots.size(),
                                 ev.n_valid, ev.n_invalid, ev.levels.size(),
                                 std::count_if(ev.levels.begin(), ev.levels.end(), [](const auto& l) { return l.used; }));
        print_fit(std::cout, "general fines curve", cal.general);
        print_fit(std::cout, "P broken, Weibull (all fractions)", cal.weibull);
        print_fit(std::cout, "P broken, lognormal (all fr.)", cal.lognormal);
        std::cout << fmt::format("  summed R^2 over fractions: Weibull {:.4f}, lognormal {:.4f} -> {}\n", cal.weibull_r2_sum,
                                 cal.lognormal_r2_sum, cal.probability);
        print_fit(std::cout, "progeny exponent", cal.progeny);
        for (const auto& f : cal.fractions) {
          const std::string fr = boxes.label(f.fraction);
          print_fit(std::cout, fr + " absolute fines", f.absolute_fines);
          print_fit(std::cout, fr + " relative fines", f.relative_fines);
          print_fit(std::cout, fr + " Weibull", f.weibull);
          print_fit(std::cout, fr + " lognormal", f.lognormal);
          print_fit(std::cout, fr + " STD of fines", f.fines_std);
        }
        for (const auto& t : cal.tn) print_fit(std::cout, fmt::format("t_n, n = {:.3g}", t.n), t.fit);
        for (const auto& n : cal.notes) std::cout << "  note: " << n << "\n";
        std::cout << "Written " << o->out << ", " << report << ", " << levels << "\n";
      }
      return 0;
    };
  });

  auto g = std::make_shared<std::pair<std::string, std::string>>();
  auto* gen = app.add_subcommand("generate-impact-tests", "simulate an impact-test series from a material (synthetic CSV)");
  gen->add_option("spec", g->first, "generator YAML (see configs/impact_tests/)")->required();
  gen->add_option("--out", g->second, "CSV to write")->required();
  gen->callback([&action, g]() {
    action = [g]() {
      const calibration::GeneratorSpec spec = calibration::GeneratorSpec::load(g->first);
      const pbm::Material truth = pbm::Material::load(spec.material_path);
      const calibration::GeneratedSeries s = calibration::generate_impact_tests(spec, truth);
      calibration::write_impact_csv(
          g->second, s.series, spec.boxes,
          fmt::format("synthetic impact-test series '{}' generated by sintertwin generate-impact-tests from {}\n"
                      "material {} (seed {}); {} shots, {} with a lost fragment; sorting {}",
                      spec.name, std::filesystem::path(g->first).filename().string(),
                      std::filesystem::path(spec.material_path).filename().string(), spec.seed, s.series.shots.size(), s.made_invalid,
                      spec.sorting == calibration::Sorting::one_d ? "1d (vibrating sorter)" : "2d (sieve)"));
      std::cout << fmt::format("{}: {} shots ({} with a lost fragment{}) written to {}\n", spec.name, s.series.shots.size(),
                               s.made_invalid,
                               s.clamped ? fmt::format(", {} where the material's fines and probability were "
                                                       "inconsistent with eq. 6.7 and were clamped", s.clamped)
                                         : std::string(),
                               g->second);
      return 0;
    };
  });
}

}  // namespace st::app
