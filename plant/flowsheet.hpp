#pragma once
/// The flowsheet: units and their connections read from YAML, materials resolved along the graph,
/// the steady state solved sequential-modularly with recycle loops converged on tear streams.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/schema.hpp"
#include "pbm/material.hpp"
#include "plant/tear.hpp"
#include "plant/unit.hpp"

namespace st::plant {

/// One connection: outlet `port` of unit `from` feeds unit `to`.
struct Edge {
  std::size_t from = 0;  ///< unit index
  std::size_t port = 0;  ///< outlet index of `from`
  std::size_t to = 0;    ///< unit index
  bool tear = false;     ///< a recycle stream torn for the sequential-modular solution
};

struct Economics {
  double return_fines_cost = 0.02;        ///< [EUR/kg]
  double resintering_energy = 2.265e6;    ///< [J/kg]
  double operating_time = 8000.0 * 3600;  ///< per year [s]
};

struct SteadyOptions {
  double tolerance = 1e-10;  ///< convergence of tear streams, relative to the source flow [-]
  int max_iterations = 500;  ///< sweeps
  std::string method = "wegstein";        ///< name of the tear-stream method
  std::shared_ptr<TearMethod> tear;       ///< the tear-stream method (registered strategy)
  int coupling_iterations = 5;            ///< most solves of the two-way coupling [-]
};

/// Options of the intervals of the forecast (flowsheet key `intervals`).
struct IntervalOptions {
  int samples = 400;        ///< bootstrap draws; 0: no intervals [-]
  std::uint32_t seed = 1;   ///< seed of the draws [-]
  double level = 0.95;      ///< coverage [-]
};

struct DynamicOptions {
  double output_interval = 600.0;  ///< [s]
  double rtol = 1e-6;              ///< CVODE relative tolerance [-]
};

/// The steady solution: one stream per edge, plus the unconnected outlets (spills).
struct SteadyState {
  std::vector<Stream> edge;                      ///< per edge [kg/s]
  std::vector<std::vector<Stream>> outlets;      ///< per unit, per outlet
  int iterations = 0;                            ///< sweeps until the tear streams converged
  double residual = 0.0;                         ///< last relative change of the tear streams [-]
  std::string solver;                            ///< tear-stream method used
  /// Two-way coupling: solves of the flowsheet, each after the matrices whose inflow drifted beyond their
  /// tolerance were rebuilt for the last solve's inflow (1: none was due) [-]
  int coupling_iterations = 1;
  double coupling_drift = 0.0;                   ///< largest inflow drift of an inflow-dependent matrix at the end [-]
  std::string coupling_node;                     ///< where it is
  bool coupling_converged = true;                ///< every drift within its tolerance at the end
  bool inflow_dependent = false;                 ///< some matrix source depends on its inflow (a DEM matrix)
};

class Flowsheet {
 public:
  /// Loads a flowsheet file; `overrides` are "unit.key=value" or "section.key=value" (what-if runs): a
  /// documented top-level section absent from the file is created. An error in an overridden value is located
  /// at the option (`option` and the override's text, e.g. "--set tp_1.drop_height=abc"), not in the file.
  static Flowsheet load(const std::string& path, const std::vector<std::string>& overrides = {},
                        const std::string& option = "--set");
  static const core::Schema& schema();
  static const core::Schema& economics_schema();
  static const core::Schema& size_classes_schema();
  static const core::Schema& steady_schema();
  static const core::Schema& dynamic_schema();
  static const core::Schema& intervals_schema();

  Flowsheet(Flowsheet&&) = default;
  Flowsheet& operator=(Flowsheet&&) = default;

  const std::string& name() const { return m_name; }
  const std::string& path() const { return m_path; }
  const pbm::SizeClasses& classes() const { return *m_classes; }
  const std::vector<std::unique_ptr<Unit>>& units() const { return m_units; }
  const std::vector<Edge>& edges() const { return m_edges; }
  const std::vector<std::size_t>& order() const { return m_order; }
  /// Edges into / out of a unit.
  const std::vector<std::size_t>& inlet_edges(std::size_t unit) const { return m_in[unit]; }
  /// Edge index of an outlet, or -1 when the outlet is not connected.
  long outlet_edge(std::size_t unit, std::size_t port) const;
  std::size_t unit_index(const std::string& name) const;
  /// Units in an order where every edge for which `binds` holds runs forwards (Kahn); shorter than
  /// the unit count when those edges form a loop.
  std::vector<std::size_t> topological_order(const std::function<bool(const Edge&)>& binds) const;
  const Economics& economics() const { return m_economics; }
  const DynamicOptions& dynamic_options() const { return m_dynamic; }
  const IntervalOptions& interval_options() const { return m_intervals; }
  const std::map<std::string, std::shared_ptr<const pbm::Material>>& materials() const { return m_materials; }
  const pbm::Material& unit_material(std::size_t unit) const { return *m_unit_material[unit]; }

  /// Solves the steady state (units keep their steady results for reports and dynamic start).
  /// The steady state; with inflow-dependent matrices (two-way coupling) solved again after rebuilding every
  /// matrix whose inflow drifted beyond its tolerance, until none did or steady.coupling_iterations.
  SteadyState solve_steady();
  /// The steady state with the matrices as they are: no two-way rebuilds (the forecast's resampled solves).
  SteadyState solve_current() { return solve_once(); }
  const SteadyOptions& steady_options() const { return m_steady; }
  /// The recycle loop that torn edge `e` closes, as unit names from its consumer back to it
  /// ("a -> b -> c -> a").
  std::string loop_of(std::size_t e) const;

 private:
  Flowsheet() = default;
  SteadyState solve_once();  // the tear-stream iteration with the matrices as they are
  static Flowsheet from_root(const core::ConfigNode& root, const std::string& path);
  std::string m_name, m_path;
  std::unique_ptr<pbm::SizeClasses> m_classes;
  std::map<std::string, std::shared_ptr<const pbm::Material>> m_materials;
  std::vector<const pbm::Material*> m_unit_material;
  std::vector<std::unique_ptr<Unit>> m_units;
  std::vector<Edge> m_edges;
  std::vector<std::vector<std::size_t>> m_in;
  std::vector<std::vector<long>> m_out;
  std::vector<std::size_t> m_order;
  Economics m_economics;
  SteadyOptions m_steady;
  IntervalOptions m_intervals;
  DynamicOptions m_dynamic;
};

}  // namespace st::plant
