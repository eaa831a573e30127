#pragma once
/// The device comparison (`sintertwin compare FLOWSHEET --node N --device D ...`): the same flowsheet with
/// each candidate device at one transfer point, its fines made at the node and the plant's return fines
/// with their intervals, and a verdict only where the intervals separate.
///
/// A difference between two options is judged by the interval of the difference over paired bootstrap
/// draws (draw k of one option against draw k of the other). Matrices the options share (the DEM nodes
/// upstream and downstream of the compared node are the same estimates) draw the same matrices for the
/// same k, so their uncertainty cancels in the difference as it should; the compared node's matrices are
/// independent estimates, so their draws are independent. Options without uncertain matrices (analytic
/// models) are exact: their difference is a number.
#include <ostream>
#include <string>
#include <vector>

#include "plant/forecast.hpp"

namespace st::plant {

/// The `level` interval of a figure's difference a - b: the return fines (unit = npos) or the fines made
/// at unit `unit` [kg/s]; exact when neither forecast carries draws.
Interval difference_interval(const Forecast& a, const Forecast& b, std::size_t unit, double level);

struct DeviceComparison {
  std::string node;                     ///< the compared transfer point
  std::size_t unit = 0;                 ///< its index in every forecast's units
  double level = 0.95;                  ///< of every interval [-]
  std::vector<std::string> labels;      ///< one per option ("rock_box", "cross_flow_turbine:rotational_speed=30 rpm")
  std::vector<Forecast> forecasts;      ///< one per option, with intervals where its matrices are estimates
  std::size_t best = 0;                 ///< the option with the lowest plant return fines (estimate)
  std::vector<Interval> node_difference;   ///< fines made at the node, option - best [kg/s]
  std::vector<Interval> plant_difference;  ///< plant return fines, option - best [kg/s]
  std::vector<std::string> verdicts;    ///< one line per option
};

/// Judges the options: the best by plant return fines, each other against it by the difference intervals
/// of the plant's return fines and of the node's fines. Throws std::invalid_argument when the node is
/// missing from a forecast.
DeviceComparison compare_devices(const std::string& node, std::vector<std::string> labels, std::vector<Forecast> forecasts);

void print_device_comparison(std::ostream& out, const DeviceComparison& c);
/// compare.csv: one row per option, every figure with its interval (empty when exact), full precision.
void write_device_comparison_csv(const std::string& path, const DeviceComparison& c);
/// compare.html: the table and a chart with error bars of the node's fines and the plant's return fines.
void write_device_comparison_html(const std::string& path, const DeviceComparison& c);

}  // namespace st::plant
