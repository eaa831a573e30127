#pragma once
/// The replacement algorithm of section 10.8 (Figure 10.14) run between DEM steps, with what the
/// thesis's outlook asks for: an energy balance at breakage, damage accumulation over sub-critical
/// impacts, and a label-only mode.
///
/// Every step, for each particle whose template is a breakable body of the pattern library (others
/// are skipped by one table look-up): the compressive force of the step enters the history of eq.
/// 10.7 (`advance`: peak detection, maxCF, breakage timer). A particle gets a history record only
/// while its force reaches the minimum breakage force (or while it carries damage), so resting and
/// free-flying particles cost nothing. When the timer is due: v = maxCF / a (eq. 10.3, a of the
/// particle's template), E_cs = v^2 / 2 (eq. 2.13), the replacement probabilities of its class at E_cs
/// (the body's piecewise-linear table, Figure 10.3), one draw u = mt19937() / 2^32 in [0, 1); the
/// particle is replaced by the pattern of the drawn class, or stays when the draw picks its own class.
/// Each decision is an event (time, parent, pattern, E_cs, fragments, conservation errors).
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/hdf5.hpp"
#include "core/registry.hpp"
#include "dem/pattern_library.hpp"
#include "pbm/replacement.hpp"

namespace st::dem {

/// Energy taken from the fragments at breakage (the thesis's model takes none).
class FractureEnergy {
 public:
  virtual ~FractureEnergy() = default;
  /// [J] for a parent of `mass` [kg] broken at `e_cs` [J/kg] into fragments with `new_surface` [m2].
  virtual double energy(double mass, double e_cs, double new_surface) const = 0;
};
using FractureEnergyRegistry = core::Registry<FractureEnergy>;
/// none, griffith (surface energy x new surface), fraction (of the impact energy m E_cs).
const FractureEnergyRegistry& fracture_energies();

/// Damage over repeated sub-critical impacts (continuum damage, Tavares and King, eqs. 2.43/2.44).
class DamageModel {
 public:
  virtual ~DamageModel() = default;
  /// The energy a fresh particle would need for the same outcome: what the probabilities are read at.
  virtual double effective_energy(double e_cs, double damage) const = 0;
  /// Damage after surviving an impact of `e_cs` when a fresh particle's fracture energy is `e_ref`.
  virtual double after_survival(double damage, double e_cs, double e_ref) const = 0;
};
using DamageRegistry = core::Registry<DamageModel>;
/// none, tavares.
const DamageRegistry& damage_models();

/// Eq. 2.44 solved for D_n (fixed point): the damage increment of one impact of relative energy
/// x = E_k / E_{n-1} <= 1 with damage parameter gamma.
double tavares_damage(double x, double gamma);

/// Per breakable body: eq. 10.3 and the replacement probabilities.
struct BodyLaw {
  double a = 0.0;                    ///< maxCF = a v [N s/m]
  double min_force = 0.0;            ///< a sqrt(2 E_min) [N]
  pbm::ReplacementTable table;       ///< probabilities of the body's class and the finer ones
  std::vector<std::size_t> table_class;  ///< library class of each table column
  double reference_energy = 0.0;     ///< E where the own-class probability falls to 1/2 (damage) [J/kg]
};

struct BreakageSettings {
  int delay = 50;                    ///< breakage delay [steps]
  bool label_only = false;           ///< keep the shape, take the fragment class's name
  std::uint32_t seed = 1;            ///< the decision stream's seed
  std::shared_ptr<const FractureEnergy> energy;  ///< null: none
  std::shared_ptr<const DamageModel> damage;     ///< null: none
};

/// One decision of the algorithm.
struct BreakageEvent {
  double time = 0.0;               ///< [s]
  std::uint64_t step = 0;
  std::uint64_t parent = 0;        ///< particle id
  int parent_template = -1;
  int pattern = -1;                ///< library pattern, -1: survived (own class drawn)
  double max_cf = 0.0;             ///< [N]
  double e_cs = 0.0;               ///< [J/kg]
  double u = 0.0;                  ///< the draw [-]
  std::uint64_t first_fragment = 0;  ///< ids first_fragment ... + fragments - 1
  std::uint32_t fragments = 0;
  double mass_error = 0.0, momentum_error = 0.0, angular_momentum_error = 0.0;  ///< relative [-]
  double energy_requested = 0.0;   ///< the fracture energy model's [J]
  double energy_removed = 0.0;     ///< taken from the fragments' kinetic energy [J]
  double damage = 0.0;             ///< the parent's damage before the decision [-]
  /// What exerted the strongest normal force at the peak: a wall index (the scenario's walls in order),
  /// -1 another particle, -2 unknown (an event of an older results file) [-]
  int partner = -2;
};

class BreakageModel {
 public:
  /// `laws`: one per library body. In label-only mode a label template (the body's shape, named
  /// `<class>_ptc_<n>_label`) is registered per pattern of a root.
  BreakageModel(System& system, PatternLibrary library, std::vector<BodyLaw> laws, BreakageSettings settings);

  /// The algorithm after one DEM step.
  void after_step(System& system);

  const PatternLibrary& library() const { return m_library; }
  const std::vector<BodyLaw>& laws() const { return m_laws; }
  const BreakageSettings& settings() const { return m_settings; }
  const std::vector<BreakageEvent>& events() const { return m_events; }
  std::size_t breakages() const;        ///< events that replaced or relabelled [-]
  std::size_t active_records() const;   ///< particles with a history record now [-]

  /// Events as datasets under `group` (time, parent, pattern names, E_cs, fragments, errors).
  void write_events(core::Hdf5Writer& out, const std::string& group) const;
  /// Records, free slots and the draw stream, for a bit-identical restart (the events: write_events).
  void save_state(core::Hdf5Writer& out, const std::string& group) const;
  void load_state(const core::Hdf5Reader& in, const std::string& group);
  /// The decisions of an earlier part of the run (written by write_events under `group`), so a restarted
  /// run's events hold the whole run.
  void load_events(const core::Hdf5Reader& in, const std::string& group);

 private:
  struct Record {
    BreakageState state;
    double damage = 0.0;
    std::uint64_t id = 0;
    bool used = false;
  };
  std::int64_t new_record(std::uint64_t id);
  void free_record(System& system, std::size_t i);
  void decide(System& system, std::uint64_t id, double max_cf, int partner);
  void collect(System& system);

  PatternLibrary m_library;
  std::vector<BodyLaw> m_laws;
  BreakageSettings m_settings;
  std::vector<int> m_label_template;  ///< per pattern (label-only mode), else empty
  std::vector<Record> m_records;
  std::vector<std::int64_t> m_free;
  std::mt19937 m_rng;
  std::vector<BreakageEvent> m_events;
  struct Due {
    std::uint64_t id;
    double max_cf;  // [N]
    int partner;    // BreakageEvent::partner
  };
  std::vector<Due> m_due;  ///< this step's decisions
  /// The particles after_step looks at, flagged by the step's threads: a breakable body with a record, or one
  /// loaded to its law's minimum force.
  struct Watch final : ParticleWatch {
    std::vector<char> breakable;    // per template: a library body [-]
    std::vector<double> min_force;  // per template: its law's minimum force [N]
    void flag(const System& system, std::size_t lo, std::size_t hi, std::vector<std::size_t>& flagged) const override;
  };
  std::shared_ptr<Watch> m_watch;       ///< registered with m_watched (after_step)
  const System* m_watched = nullptr;    ///< the system m_watch is registered with
  std::size_t m_watch_number = 0;       ///< its number there (System::watched)
};

}  // namespace st::dem
