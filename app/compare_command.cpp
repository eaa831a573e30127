/// `sintertwin compare`: forecasts side by side, of several flowsheets or of what-if variants of one
/// (--variant), or the device comparison at one transfer point (--node N --device D ...): the same feed
/// through each device, fines at the node and plant return fines with their intervals, verdicts only
/// where the intervals separate, as a table and as compare.csv / compare.html.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <regex>

#include "app/commands.hpp"
#include "core/atomic_file.hpp"
#include "coupling/dem_source.hpp"
#include "plant/compare.hpp"
#include "plant/flowsheet.hpp"

namespace st::app {

namespace {
plant::Forecast forecast_of(plant::Flowsheet fs) {
  plant::Forecast f = plant::make_forecast(fs, fs.solve_steady());
  plant::add_intervals(fs, f, fs.interval_options());
  return f;
}

/// Splits at commas that start the next "key=" (values may hold commas: "[1 m, 2 m]"); `dotted`: keys are
/// unit.key paths.
std::vector<std::string> split_assignments(const std::string& rest, bool dotted) {
  const std::regex next_key(dotted ? ",(?=\\s*[A-Za-z_][A-Za-z0-9_]*\\.[A-Za-z0-9_.]+=)" : ",(?=\\s*[A-Za-z_][A-Za-z0-9_]*=)");
  std::vector<std::string> out;
  for (std::sregex_token_iterator it(rest.begin(), rest.end(), next_key, -1), end; it != end; ++it) out.push_back(*it);
  return out;
}

/// "NAME[:key=value[,key=value]]" as the YAML map of a transfer unit's `device`.
std::string device_yaml(const std::string& option) {
  const auto colon = option.find(':');
  std::string y = "{model: " + option.substr(0, colon);
  if (colon != std::string::npos)
    for (const std::string& kv : split_assignments(option.substr(colon + 1), false)) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw CLI::ValidationError("--device", "'" + kv + "' is not key=value (in '" + option + "')");
      y += ", " + kv.substr(0, eq) + ": " + kv.substr(eq + 1);
    }
  return y + "}";
}

int compare_devices(const std::string& file, const std::string& node, const std::vector<std::string>& devices, const std::vector<std::string>& sets,
                    std::string out_dir, const coupling::DemContext& dem) {
  {
    // the node must be a transfer point of the flowsheet (a usage error otherwise, before any DEM run)
    const plant::Flowsheet base = plant::Flowsheet::load(file, sets);
    std::string transfers;
    bool found = false;
    for (const auto& u : base.units())
      if (u->type() == "transfer") {
        transfers += (transfers.empty() ? "" : ", ") + u->name();
        found = found || u->name() == node;
      }
    if (!found) {
      std::cerr << fmt::format("error: --node '{}' is not a transfer point of {} (its transfer points: {})\n", node, file, transfers);
      return 2;
    }
  }
  std::vector<std::string> labels;
  std::vector<plant::Forecast> forecasts;
  for (const std::string& d : devices) {
    std::vector<std::string> s = sets;
    s.push_back(node + ".device=" + device_yaml(d));
    std::cerr << fmt::format("option {}: {}\n", labels.size() + 1, d);
    forecasts.push_back(forecast_of(plant::Flowsheet::load(file, s, "--device " + d + ":")));
    labels.push_back(d);
  }
  const plant::DeviceComparison c = plant::compare_devices(node, labels, forecasts);
  if (!dem.reports.empty()) {
    std::cout << "DEM matrices:";
    print_matrix_reports(std::cout, dem.reports);
    std::cout << "\n";
  }
  plant::print_device_comparison(std::cout, c);
  if (out_dir.empty()) out_dir = (std::filesystem::path("results") / (std::filesystem::path(file).stem().string() + "-compare-" + node)).string();
  core::StagedOutput staged(out_dir);
  plant::write_device_comparison_csv(staged.path("compare.csv"), c);
  plant::write_device_comparison_html(staged.path("compare.html"), c);
  staged.commit();
  std::cout << "\nResults written to " << out_dir << "/\n";
  return 0;
}

int compare_forecasts(const std::vector<std::string>& files, const std::vector<std::string>& variants) {
  std::vector<std::string> labels;
  std::vector<plant::Forecast> fcs;
  for (const auto& f : files) {
    fcs.push_back(forecast_of(plant::Flowsheet::load(f)));
    labels.push_back(std::filesystem::path(f).stem().string());
  }
  for (const auto& v : variants) {
    const auto colon = v.find(':');
    if (colon == std::string::npos) throw std::invalid_argument("--variant takes LABEL:unit.key=value[,unit.key=value]");
    const std::vector<std::string> sets = split_assignments(v.substr(colon + 1), true);
    fcs.push_back(forecast_of(plant::Flowsheet::load(files.front(), sets, "--variant " + v.substr(0, colon) + ":")));
    labels.push_back(v.substr(0, colon));
  }
  plant::print_comparison(std::cout, labels, fcs);
  return 0;
}
}  // namespace

void add_compare(CLI::App& app, std::function<int()>& action, std::shared_ptr<coupling::DemContext> dem) {
  struct Options {
    std::vector<std::string> files, variants, devices, sets;
    std::string node, out;
  };
  auto o = std::make_shared<Options>();
  auto* c = app.add_subcommand("compare", "compare the forecasts of flowsheets or what-if variants side by side, or transfer devices at a node");
  c->add_option("files", o->files, "flowsheet YAML files")->required();
  c->add_option("--variant", o->variants, "LABEL:unit.key=value[,...] applied to the first file (repeatable)");
  auto* node = c->add_option("--node", o->node, "the transfer point whose device is compared (with --device)");
  c->add_option("--device", o->devices, "DEVICE[:key=value[,...]] at --node, e.g. cross_flow_turbine:rotational_speed=30 rpm (repeatable)")
      ->needs(node);
  c->add_option("--set", o->sets, "with --node: override a key of the flowsheet, unit.key=value (repeatable)")->needs(node);
  c->add_option("--out", o->out, "with --node: output directory for compare.csv and compare.html (default results/<stem>-compare-<node>)")
      ->needs(node);
  c->add_option("--cache", dem->cache_dir, "DEM matrix cache directory (default: beside each flowsheet)");
  c->callback([&action, o, dem]() {
    if (!o->node.empty()) {
      if (o->devices.size() < 2) throw CLI::ValidationError("--device", "--node compares at least two devices (give --device twice or more)");
      if (o->files.size() != 1) throw CLI::ValidationError("files", "--node compares devices in one flowsheet");
      if (!o->variants.empty()) throw CLI::ValidationError("--variant", "--variant and --node do not combine");
      for (const auto& d : o->devices) device_yaml(d);  // malformed key=value lists are usage errors
    }
    action = [o, dem]() {
      return o->node.empty() ? compare_forecasts(o->files, o->variants) : compare_devices(o->files.front(), o->node, o->devices, o->sets, o->out, *dem);
    };
  });
}

}  // namespace st::app
