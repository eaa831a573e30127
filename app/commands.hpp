#pragma once
/// Subcommands defined outside main.cpp register themselves on the CLI11 app and set `action`.
#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <ostream>
#include <vector>

namespace st::coupling {
struct DemContext;
struct NodeReport;
}  // namespace st::coupling

namespace st::app {

/// fit-material and generate-impact-tests.
void add_fit_material(CLI::App& app, std::function<int()>& action);
/// dem.
void add_dem(CLI::App& app, std::function<int()>& action);
/// calibrate-force and calibrate-restitution.
void add_calibrate(CLI::App& app, std::function<int()>& action);
/// shape and check-mesh (geometry preparation with CGAL).
void add_shape(CLI::App& app, std::function<int()>& action);
/// bench-drop (the peers' drop scenario).
void add_bench_drop(CLI::App& app, std::function<int()>& action);
/// Registers the coupling's `dem` matrix source with progress on stderr (silenced while *quiet).
std::shared_ptr<coupling::DemContext> register_dem(bool* quiet);
/// matrices: build the DEM matrices of a flowsheet.
void add_matrices(CLI::App& app, std::function<int()>& action, std::shared_ptr<coupling::DemContext> ctx, bool* quiet);
/// compare: forecasts side by side, what-if variants, transfer devices at a node with intervals.
void add_compare(CLI::App& app, std::function<int()>& action, std::shared_ptr<coupling::DemContext> dem);
/// study: a validation or application study of the thesis (configs/studies/*.yaml).
void add_study(CLI::App& app, std::function<int()>& action, std::shared_ptr<coupling::DemContext> dem, bool* quiet);
/// The summary table of the DEM matrices a command resolved.
void print_matrix_reports(std::ostream& out, const std::vector<coupling::NodeReport>& reports);

}  // namespace st::app
