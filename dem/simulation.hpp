#pragma once
/// A DEM run that lives in memory: a scenario in; the system, the breakage model's events, the sensors and
/// the fed and outflowing masses out. One loop for every driver: `sintertwin dem` (whose HDF5 and ParaView
/// files are written by an observer, dem/run.cpp), the coupling's transfer-point runs, examples and
/// calibrations. Each step: the continuous factories feed, the system steps, the breakage model judges
/// and replaces (section 10.8), particles outside the domain are deleted and counted, then the observers.
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/hdf5.hpp"
#include "dem/scenario.hpp"

namespace st::dem {

class Simulation;

/// Watches a run after every step; may remove particles (a collector).
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void after_step(Simulation& run) = 0;
};

class Simulation {
 public:
  /// Builds the system at t = 0, the breakage library and model, and checks the time step (with the
  /// fragments); throws std::invalid_argument with the numbers when the step cannot resolve a contact.
  explicit Simulation(const Scenario& scenario, const PlacingProgress& placing = {});
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Continues from the checkpoint of an earlier results file (system, breakage model, feed streams, fed and
  /// outflowing masses). An unfinished run's checkpoint (end_step beyond its step) runs on to that end; a
  /// finished run's is extended by the scenario's duration.
  void restart(const std::string& results_h5);
  /// Watches every step (not owned; must outlive the run).
  void add_observer(StepObserver& observer) { m_observers.push_back(&observer); }
  /// Steps until the scenario's duration has been simulated, or `stop` returns true after a step. Progress
  /// is reported about twice a second.
  void run(const DemProgress& progress = {}, const std::function<bool(const Simulation&)>& stop = {});

  const Scenario& scenario() const { return m_scenario; }
  System& system() { return m_system; }
  const System& system() const { return m_system; }
  /// The breakage model (null without a breakage section).
  BreakageModel* breakage() { return m_breakage ? &*m_breakage : nullptr; }
  const BreakageModel* breakage() const { return m_breakage ? &*m_breakage : nullptr; }
  /// Fed and outflowing masses, breakage statistics, energies and wall time so far.
  const DemRunSummary& summary() const { return m_summary; }
  std::uint64_t first_step() const { return m_first; }  ///< step count at the start (a restart's) [-]
  std::uint64_t last_step() const { return m_last; }    ///< step count the duration ends at [-]
  /// True after a restart from the checkpoint of an unfinished run (which continues to that run's end).
  bool resumed_unfinished() const { return m_resumed_unfinished; }

  /// Writes the checkpoint (system, breakage model, feed streams) under /checkpoint, the outflow under
  /// /outflow and, with a breakage model, its events under /breakage.
  void save(core::Hdf5Writer& out) const;

 private:
  void finish_summary();

  Scenario m_scenario;
  System m_system;
  std::optional<BreakageModel> m_breakage;
  DemRunSummary m_summary;
  std::mt19937 m_feed_rng;
  std::vector<double> m_owed;
  std::uint64_t m_first = 0, m_last = 0;
  bool m_resumed_unfinished = false;
  std::vector<StepObserver*> m_observers;
};

}  // namespace st::dem
