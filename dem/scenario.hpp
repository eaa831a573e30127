#pragma once
/// DEM scenario files (`sintertwin dem SCENARIO.yaml`): materials and their pairs, the contact model,
/// particle templates with registered shape generators (dem/shapes.hpp), walls with registered builders
/// and motions (dem/walls.hpp), registered particle factories (dem/factories.hpp), sensors, duration,
/// time step and output. A Scenario is a plain struct: code fills it with the same builders the YAML
/// readers use, and `dem::Simulation` runs it in memory. Errors name
/// file:line:column, the key path, what was expected and what was found (the flowsheet's readers).
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/registry.hpp"
#include "dem/breakage_setup.hpp"
#include "dem/factories.hpp"
#include "dem/system.hpp"

namespace st::dem {

/// A PSD sensor: the particles inside a box sorted into size classes by template name (the leading
/// number, section 10.6), by 1D passing (the smallest dimension, as the vibrating sorter) and by 2D
/// passing (the middle dimension, as a square-mesh sieve).
struct PsdBox {
  std::string name;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< [m]
  std::vector<double> edges;                  ///< class upper edges, ascending [m]
};

/// PSD of the particles in a box: mass per class (same edges as the sensor, plus one class above the last).
struct PsdResult {
  std::vector<double> by_name, by_1d, by_2d;  ///< [kg]
  double mass = 0.0;                          ///< [kg]
  std::size_t count = 0;
};
PsdResult measure_psd(const System& system, const PsdBox& box);
/// Dimensions of particle i along its principal axes, ascending [m].
Vec3 principal_dimensions(const System& system, std::size_t i);

struct Scenario {
  std::string file;
  std::string name;
  double duration = 0.0;          ///< [s]
  double time_step = 0.0;         ///< [s]
  double max_speed = 10.0;        ///< impact speed for the time-step check [m/s]
  Vec3 gravity = Vec3(0, 0, -9.81);
  std::uint32_t seed = 1;
  double output_interval = 0.0;   ///< [s]
  double checkpoint_interval = 300.0;  ///< wall-clock time between checkpoints of `sintertwin dem` (0: at the end only) [s]
  bool vtk = true;
  double max_overlap_fraction = 0.5;
  int threads = 0;                ///< threads of the steps (0: all cores)
  std::uint64_t sort_interval = 1000;  ///< steps between spatial sorts of the particles (System::set_sort_interval; 0: never) [-]
  MaterialTable materials;
  ContactModel model;
  std::vector<ParticleTemplate> templates;
  std::vector<Wall> walls;
  std::vector<std::shared_ptr<const Factory>> factories;
  /// Where each factory was read (set-up errors such as overlapping particles are located there); shorter
  /// than `factories` or without a value for factories built in code.
  std::vector<std::optional<core::ConfigNode>> factory_nodes;
  /// Particles placed deeper into each other or a wall than this fraction of the smaller contact radius stop
  /// the set-up (build) with the pair named [-].
  double max_initial_overlap = 0.02;
  std::vector<PsdBox> psd_boxes;
  std::shared_ptr<const BreakageSetup> breakage;  ///< the `breakage:` section (null: nothing breaks)
  bool has_domain = false;        ///< particles leaving the domain box are deleted (and counted)
  Vec3 domain_lo = Vec3::Zero(), domain_hi = Vec3::Zero();  ///< [m]

  /// What a run of this scenario will need at most, estimated before anything is placed (fed particles
  /// counted as if none left the domain, fragments not counted).
  struct SizeEstimate {
    double particles = 0.0;  ///< at t = 0 plus all fed during the run [-]
    double memory = 0.0;     ///< peak memory of the particles, their contacts and cached geometry [bytes]
    double snapshots = 0.0;  ///< [-]
    double output = 0.0;     ///< results.h5 and the ParaView files [bytes]
    std::size_t largest_factory = 0;  ///< the factory that contributes most particles [-]
    std::string str() const;          ///< "up to N particles, X MB of memory, Y MB of output in Z snapshots"
  };
  SizeEstimate estimate() const;
  /// Memory a run may use: this fraction of the machine's physical memory [-].
  static constexpr double kMemoryShare = 0.8;

  /// Reads and checks a scenario: every key, the size estimate and the time step. Placement errors
  /// (overlaps, a box too small) are found by build(), which `sintertwin validate` and every run call.
  static Scenario load(const std::string& path);
  static Scenario from_node(const core::ConfigNode& root);
  /// The system at t = 0: walls, templates, and the factories' particles (seeded). Throws (a ConfigError at
  /// the factory's YAML when known) if particles are placed overlapping each other or a wall.
  /// `placing`: told of the particles placed so far (all factories together) and in all.
  System build(const PlacingProgress& placing = {}) const;
  /// The system without particles: walls, templates, gravity and the checked time step.
  System build_empty() const;
  int template_index(const std::string& name) const;  ///< -1 if unknown

  static const core::Schema& schema();
  /// Every sub-schema (for `sintertwin schema dem`).
  static void print_schemas(std::ostream& out);
};

/// Progress of a run: simulated time, end, steps, particles, contacts.
using DemProgress = std::function<void(double t, double end, std::uint64_t steps, std::size_t particles, std::size_t contacts)>;

struct DemRunSummary {
  std::uint64_t steps = 0;
  double wall_seconds = 0.0;
  std::size_t particles = 0, snapshots = 0;
  Energies energies;
  double max_compressive_force = 0.0;  ///< over the run [N]
  std::vector<std::string> warnings;
  std::vector<std::string> notes;   ///< set-up facts (the breakage library's size and source)
  std::vector<std::pair<std::string, PsdResult>> psd;
  std::vector<double> fed_mass;     ///< per template, inserted after t = 0 [kg]
  std::vector<double> outflow_mass; ///< per template, deleted outside the domain [kg]
  std::size_t breakage_events = 0;  ///< decisions of the breakage model [-]
  std::size_t breakages = 0;        ///< of which replaced or relabelled [-]
  double worst_mass_error = 0.0;    ///< over the events, relative [-]
  double worst_momentum_error = 0.0;///< linear and angular, over the events, relative [-]
  double end_time = 0.0;            ///< simulated time when the run stopped [s]
  bool interrupted = false;         ///< stopped by a request (SIGINT/SIGTERM) before the end; the checkpoint resumes it
  std::size_t checkpoints = 0;      ///< periodic checkpoints written during the run [-]
};

/// Runs a scenario and writes `out_dir`/results.h5 (series, wall forces, snapshots, PSDs, breakage events,
/// checkpoint), and for ParaView particles_NNNN.vtp, shapes_NNNN.vtp, walls_NNNN.vtp (VTK XML) and run.pvd.
///
/// results.h5 is rewritten atomically every `checkpoint_interval` of wall time: a run killed at any moment
/// leaves the last checkpoint and everything up to it readable (root attribute `status`: "checkpoint",
/// "interrupted" or "complete"). `interrupted` is polled after every step; when it returns true the run
/// stops after that step and writes its checkpoint (status "interrupted").
///
/// `restart`: an earlier results.h5 (possibly `out_dir`'s own) whose checkpoint the run continues from. Its
/// history (series, snapshots, PSDs, ParaView files) is carried into the new results, so they hold the whole
/// run. A checkpoint of an unfinished run is continued to the end that run aimed at, bit for bit as if it had
/// not stopped; a finished run is extended by the scenario's duration.
DemRunSummary run_scenario(const Scenario& s, const std::string& out_dir, const DemProgress& progress,
                           const std::string& restart = "", const std::function<bool()>& interrupted = {},
                           const PlacingProgress& placing = {});

}  // namespace st::dem
