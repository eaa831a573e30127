#pragma once
/// Flowsheet units. Each unit type owns its YAML schema (registered in unit_types()), computes its
/// steady state from its inlet streams, and, when it holds material (belts, bunkers), its state
/// derivative for the dynamic CVODE run. Algebraic units (screens, transfer points) are evaluated
/// in topological order inside the dynamic right-hand side.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/schema.hpp"
#include "pbm/material.hpp"
#include "core/registry.hpp"
#include "pbm/degradation.hpp"
#include "pbm/stream.hpp"

namespace st::plant {

using pbm::Stream;

/// What units may use while they are built: the class grid, attribution size, resolved material.
struct BuildContext {
  const pbm::SizeClasses* classes = nullptr;
  std::size_t n_origins = 0;           ///< number of units (rows of Stream::fines_origin)
  const pbm::Material* material = nullptr;  ///< the unit's material (resolved along the graph)
  std::size_t index = 0;               ///< this unit's index (its attribution row)
  std::string name;                    ///< this unit's name
  core::ConfigNode transfer_matrix;    ///< the flowsheet's `transfer_matrix` (undefined: not given)
};

/// A piecewise-constant schedule of one quantity over time (SI values).
class Schedule {
 public:
  Schedule() = default;
  explicit Schedule(double constant) { m_times = {0.0}; m_values = {constant}; }
  /// Reads a list of {at: TIME, <value_key>: VALUE}; times strictly increasing from 0.
  static Schedule read(const core::ConfigNode& list, const std::string& value_key, const std::string& dimension,
                       const std::string& unit, double initial);
  double at(double t) const;
  const std::vector<double>& times() const { return m_times; }
  bool empty() const { return m_times.empty(); }

 private:
  std::vector<double> m_times, m_values;
};

/// Units that set a demand for the bunkers feeding them (the blast furnace).
class DemandSource {
 public:
  virtual ~DemandSource() = default;
  virtual double demand(double t) const = 0;  ///< [kg/s] at time t [s]
  virtual bool has_demand() const = 0;        ///< false: takes what comes
};

class MatrixSource;

class Unit {
 public:
  Unit(const BuildContext& ctx, std::string type) : m_name(ctx.name), m_type(std::move(type)), m_index(ctx.index),
                                                     m_classes(ctx.classes), m_n_origins(ctx.n_origins) {}
  virtual ~Unit() = default;
  const std::string& name() const { return m_name; }     ///< unique name in the flowsheet
  const std::string& type() const { return m_type; }     ///< registered type name
  std::size_t index() const { return m_index; }          ///< attribution row
  const pbm::SizeClasses& classes() const { return *m_classes; }

  /// Outlet port names; a feed that names only the unit takes the first.
  virtual std::vector<std::string> outlets() const = 0;
  virtual bool is_source() const { return false; }
  /// True for units whose outlets do not depend on their inlets at the same instant (they hold mass).
  virtual bool holds_material() const { return false; }

  /// Called once the graph is built: the units feeding this one and those fed by it (for defaults such
  /// as belt speeds at a transfer point, or the blast furnace whose demand a bunker follows).
  virtual void link(const std::vector<const Unit*>& /*feeds*/, const std::vector<const Unit*>& /*receivers*/) {}

  /// Steady state: one stream per outlet from the inlet streams. Records fines_made().
  virtual std::vector<Stream> steady(const std::vector<Stream>& inlets) = 0;
  /// Fines made by this unit in the last steady() call [kg/s].
  double fines_made() const { return m_fines_made; }
  /// Extra lines for the report (drop heights, impact energies, holdup) after steady().
  virtual std::vector<std::pair<std::string, std::string>> details() const { return {}; }

  // ----- roles that reports and neighbouring units ask for (defaults: the unit has no such role) -----
  /// Sinter charged by a blast furnace in the last evaluation [kg/s].
  virtual const Stream* charged() const { return nullptr; }
  /// Return fines received by a return-fines sink in the last evaluation [kg/s].
  virtual const Stream* received_return_fines() const { return nullptr; }
  /// Speed of a belt [m/s] (transfer points take their default belt speeds from it); 0: not a belt.
  virtual double belt_speed() const { return 0.0; }
  /// A belt's incline, rising in its running direction (0 for other units) [rad].
  virtual double belt_incline() const { return 0.0; }
  /// The demand this unit sets for the bunkers upstream of it.
  virtual const DemandSource* demand_source() const { return nullptr; }
  /// The unit's breakage-matrix sources (a transfer point's, a bunker's inlet matrices over its fill
  /// levels): the forecast's intervals draw from the uncertain ones, the two-way coupling rebuilds them.
  virtual std::vector<MatrixSource*> breakage_sources() const { return {}; }
  /// Bunkers: follow this demand unless a discharge rate is given.
  virtual void follow_demand(const DemandSource* /*demand*/) {}

  /// True for units that send coarse mass into an undersize (screens): the rows of Stream::misplaced they fill.
  virtual bool misplaces() const { return false; }
  /// The attribution rows that can hold misplaced coarse mass (the flowsheet's screens), set once the
  /// flowsheet is built; packed states carry only these rows.
  void set_marker_rows(std::vector<std::size_t> rows) { m_marker_rows = std::move(rows); }

  // ----- dynamic run -----
  /// Number of state variables (0 for algebraic units).
  virtual std::size_t state_size() const { return 0; }
  /// The state of the last steady() solution (initial condition of a dynamic run).
  virtual void init_state(double* /*y*/) {}
  /// Algebraic units: outlets at time t; defaults to steady().
  virtual std::vector<Stream> evaluate(double /*t*/, const std::vector<Stream>& inlets) { return steady(inlets); }
  /// Units that hold material: outlets from the state alone.
  virtual std::vector<Stream> outflow(double /*t*/, const double* /*y*/) const { return {}; }
  /// Units that hold material but, in their current mode, pass their inflow on (a full or empty bunker):
  /// their outlets also depend on the inlets at the same instant.
  virtual bool passes_through() const { return false; }
  /// Outlets of such a unit from state and inlets; the flowsheet calls it once the inlets are known.
  virtual std::vector<Stream> pass_through(double t, const double* y, const std::vector<Stream>& /*inlets*/) const {
    return outflow(t, y);
  }
  /// Units that hold material: dy/dt from state and inlets.
  virtual void derivative(double /*t*/, const double* /*y*/, const std::vector<Stream>& /*inlets*/, double* /*dydt*/) const {}
  /// Event functions (CVODE root finding), evaluated with the current inlets.
  virtual std::size_t n_roots() const { return 0; }
  virtual void roots(double /*t*/, const double* /*y*/, const std::vector<Stream>& /*inlets*/, double* /*g*/) const {}
  /// Called when root `which` was crossed; returns a description of the event (empty: none).
  virtual std::string on_root(std::size_t /*which*/, double /*t*/, const double* /*y*/,
                              const std::vector<Stream>& /*inlets*/) { return {}; }
  /// Times at which inputs jump (schedules), so the integrator restarts there.
  virtual std::vector<double> breakpoints() const { return {}; }
  /// Mass held in the unit at a state [kg] (0 for algebraic units).
  virtual double holdup(const double* /*y*/) const { return 0.0; }
  /// Named scalar outputs of the dynamic run (holdup, level, ...) at a state.
  virtual std::vector<std::pair<std::string, double>> monitors(const double* /*y*/) const { return {}; }

 protected:
  /// Sum of inlet streams (an empty stream if there are none).
  Stream mix(const std::vector<Stream>& inlets) const;
  Stream empty_stream() const { return Stream::empty(*m_classes, m_n_origins); }
  /// Size of one stream packed into a state vector: class masses, fines per origin, misplaced coarse per
  /// screen (only the rows of units that misplace can be non-zero).
  std::size_t packed_size() const {
    return m_classes->size() + m_n_origins * m_classes->n_fines() + m_marker_rows.size() * m_classes->n_coarse();
  }
  void pack(const Stream& s, double* y) const;
  Stream unpack(const double* y, double temperature) const;
  /// Adds the continuous degradation of the packed stream `y` of material aged `age` [s] to `dydt`: the class
  /// masses, the fines made (attributed to this unit) and the misplaced coarse mass carried along.
  void add_degradation(const pbm::DegradationKinetics& kinetics, const double* y, double age, double* dydt) const;

  std::string m_name;
  std::string m_type;
  std::size_t m_index;
  const pbm::SizeClasses* m_classes;
  std::size_t m_n_origins;
  std::vector<std::size_t> m_marker_rows;  ///< rows of Stream::misplaced that packed states carry
  double m_fines_made = 0.0;
};

/// The degradation factor of `surface` for `material`; fails at `where` naming the material's surfaces.
double surface_factor(const pbm::Material& material, const std::string& surface, const core::ConfigNode& where);

/// Unit factories are registered with their schemas; the selector key is `type`.
using UnitRegistry = core::Registry<Unit, const BuildContext&>;
/// Keys every unit has besides its type's own (read by the flowsheet).
const std::vector<std::string>& common_unit_keys();
/// The built-in unit types.
const UnitRegistry& unit_types();

}  // namespace st::plant
