#pragma once
/// Dynamic run of a flowsheet: bunker holdups and belt transport (cells in series) with degradation
/// integrated by CVODE, schedules of feed and blast-furnace demand, bunker full/empty events by
/// CVODE root finding. Starts from the steady state.
#include <functional>
#include <string>
#include <vector>

#include "plant/flowsheet.hpp"

namespace st::plant {

struct DynamicEvent {
  double time = 0.0;   ///< [s]
  std::string text;    ///< what happened
};

struct DynamicResult {
  std::vector<double> time;                      ///< output times [s]
  std::vector<std::string> names;                ///< series names, with unit in the name
  std::vector<std::vector<double>> values;       ///< values[series][time]
  std::vector<DynamicEvent> events;
  long steps = 0;                                ///< CVODE steps
  long rhs_evaluations = 0;
  std::size_t state_size = 0;
  double max_mass_balance_error = 0.0;           ///< |inventory change - (in - out)| / throughput, at output times
  const std::vector<double>& series(const std::string& name) const;
};

/// Progress callback: simulated time [s], end time [s], CVODE steps so far.
using Progress = std::function<void(double, double, long)>;

DynamicResult run_dynamic(Flowsheet& fs, double duration, const Progress& progress = {});

void write_dynamic_csv(const std::string& path, const DynamicResult& r);
void write_dynamic_hdf5(const std::string& path, const DynamicResult& r, const std::string& flowsheet_name);

}  // namespace st::plant
