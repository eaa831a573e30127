#pragma once
/// Subcommands defined outside main.cpp register themselves on the CLI11 app and set `action`.
#include <CLI/CLI.hpp>

#include <functional>

namespace st::app {

/// fit-material and generate-impact-tests.
void add_fit_material(CLI::App& app, std::function<int()>& action);
/// dem.
void add_dem(CLI::App& app, std::function<int()>& action);
/// calibrate-force and calibrate-restitution.
void add_calibrate(CLI::App& app, std::function<int()>& action);
/// bench-drop (the peers' drop scenario).
void add_bench_drop(CLI::App& app, std::function<int()>& action);

}  // namespace st::app
