#pragma once
/// The `dem` matrix source: each transfer point whose `matrix` is `dem` is resolved by short polyhedral-
/// breakage DEM runs of its device (coupling/transfer_scenario), one per replicate seed, yielding its
/// breakage matrix with a standard error per entry; matrices are cached in HDF5 under a content hash of
/// everything they depend on.
///
///   B_ij = mass collected in class i from feed class j / mass fed in class j
///
/// Fragments count in the class the breakage model made them for (section 10.6: the class of the pattern,
/// which is the class of the replacement probabilities, so of the flowsheet's sieve classes; not their
/// own dimensions). Every particle carries its feed class and its serial number as its tag, fragments
/// inherit it, so each fed particle's outcome is known: the standard error of an entry is that of the mean
/// over the fed particles of the class (particles of a dilute stream are independent samples).
///
/// The matrix is built the first time the flowsheet asks for it, for the inflow of that moment (the design
/// inflow: in a sweep in flowsheet order, so upstream DEM nodes are already built), and kept.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "coupling/transfer_scenario.hpp"
#include "pbm/particle_outcomes.hpp"
#include "plant/transfer.hpp"

namespace st::coupling {

/// Progress of one node's build, reported about twice a second.
struct BuildProgress {
  std::string node;
  int replicate = 0;                   ///< the replicate reporting (0-based) [-]
  int replicates = 0;                  ///< in all [-]
  int replicates_done = 0;             ///< finished [-]
  int replicates_running = 0;          ///< running now, side by side [-]
  std::size_t fed = 0, to_feed = 0;    ///< particles fed so far in this replicate, and in all [-]
  std::size_t collected = 0;           ///< fed particles whose mass is all collected [-]
  std::size_t in_scene = 0;            ///< particles (and fragments) in the running replicates' scenes now [-]
  std::size_t breakages = 0;           ///< in all replicates so far [-]
  double simulated = 0.0;              ///< simulated time of the furthest running replicate [s]
  double wall = 0.0;                   ///< wall time of the node so far [s]
  double particle_steps_per_second = 0.0;
  std::string phase;                   ///< what the running replicate does now (empty: feeding and collecting)
  double eta = -1.0;                   ///< the builder's own estimate of the wall time left [s]; negative: none (the printer's, by the feed)
};

/// A feed class's fines fraction and its interval (the stop rule's measure).
struct FinesShare {
  std::string label;                   ///< feed class
  double fraction = 0.0;               ///< mass fraction made into fines [-]
  double half_width = 0.0;             ///< of the 95 % interval [-]
  std::size_t particles = 0;           ///< fed [-]
};

/// What a node's matrix came from (the `matrices` command's summary table).
struct NodeReport {
  std::string node, device, cache_file;
  bool from_cache = false;
  std::size_t particles = 0;           ///< breakable particles fed, all replicates [-]
  std::size_t breakages = 0;           ///< [-]
  int replicates = 0;
  double wall_seconds = 0.0;           ///< building (0 when read) [s]
  double setup_seconds = 0.0;          ///< of which choosing the time step and calibrating the bodies [s]
  double time_step = 0.0;              ///< [s]
  double particle_steps = 0.0;         ///< [-]
  std::size_t retained_particles = 0;  ///< held in the device at the end, collected as they were [-]
  double retained_mass = 0.0;          ///< their mass [kg]
  std::vector<FinesShare> fines_per_class;  ///< per fed breakable class
  int rounds = 1;                      ///< rounds of replicates the stop rule ran [-]
  double precision = 0.0;              ///< the stop rule's relative target (0: one round) [-]
  bool precise = true;                 ///< every fed class's interval within the target; false: the particle cap stopped it
  double impacts_per_particle = 0.0;   ///< judged impacts per fed breakable particle [-]
  std::vector<std::pair<std::string, double>> impacts_by_part;  ///< share of the judged impacts by what gave the peak [-]
  double rebuilt_for_drift = 0.0;      ///< a rebuild of the two-way coupling: the inflow drift that made it (0: the first matrix) [-]
  /// Read from a cached matrix built for another inflow within `rebuild_drift` of this one: that inflow's
  /// largest class difference (mass flow: relative) [-]; -1: built or read for exactly this inflow.
  double reused_within = -1.0;
};

struct DemMatrix;

/// The ranks of a distributed job (an MPI farm; the program implements it, the coupling knows only this):
/// replicate r of a round runs on rank r % size, every rank gets every replicate's books and assembles
/// the same matrix, rank 0 alone writes files. Results equal a serial run's for the same seeds.
class ReplicateFarm {
 public:
  virtual ~ReplicateFarm() = default;
  virtual int rank() const = 0;  ///< this process, 0-based [-]
  virtual int size() const = 0;  ///< ranks [-]
  /// Collective: every rank's `mine`, in rank order, on every rank.
  virtual std::vector<std::string> all_gather(const std::string& mine) = 0;
};

/// Settings of the program that registers the source: where the cache lives, who sees progress.
struct DemContext {
  std::string cache_dir;                 ///< empty: `<flowsheet stem>.dem-cache/` beside the flowsheet
  bool read_only = false;                ///< never build: a missing matrix is an error (tests, `run --no-build`)
  std::string scenario_dir;              ///< when set, every replicate's scenario file is written there (`sintertwin dem` runs it)
  std::function<void(const BuildProgress&)> progress;
  std::vector<NodeReport> reports;       ///< one per node resolved, in order
  std::shared_ptr<ReplicateFarm> farm;   ///< set under MPI: replicates spread over the ranks
  /// Wall time between the checkpoints of a running replicate (beside its matrix file in the cache; a
  /// build that stopped resumes from them) [s]; 0: only when interrupted.
  double checkpoint_interval = 300.0;
  /// Polled during builds: true checkpoints the running replicates and stops with BuildInterrupted (not
  /// under a farm). Empty: never.
  std::function<bool()> interrupt;
  /// Called with every matrix the source resolves (built or read), after its report is complete: a study
  /// keeps the matrices of the nodes it looks at (their replicates' outcomes).
  std::function<void(const plant::TransferSpec&, const DemMatrix&)> on_matrix;
};

/// The cache directory of a flowsheet's DEM results: the context's, or `<flowsheet stem>.dem-cache/` beside
/// the flowsheet (absolute, normalised).
std::string cache_directory(const DemContext& context, const std::string& flowsheet);

/// Registers `dem` in the plant's matrix sources (once; later calls only replace the context).
void register_dem_source(plant::MatrixSourceRegistry& registry, std::shared_ptr<DemContext> context);

/// Reads the source's keys (the schema `sintertwin schema units` prints).
const core::Schema& dem_source_schema();

/// The engine's physics version: part of every cache key; changed with every change that alters
/// trajectories or decisions, so old matrices are rebuilt rather than read.
extern const char* const kDemEngineVersion;

/// A rotating wall of one replicate (a turbine's blades): the torque the particles exert on it about its
/// axis, binned in time from the start of the run, and the work they do on it.
struct RotorRecord {
  std::string wall;                ///< the wall's name
  double omega = 0.0;              ///< its rotation speed about its axis [rad/s]
  double bin = 0.0;                ///< width of a torque bin [s]
  std::vector<double> torque;      ///< mean torque of the particles on it about its axis, per bin [N m]
  double work = 0.0;               ///< work of the particles on it over the run (minus the work it did on them) [J]
  double duration = 0.0;           ///< simulated time of the run [s]
};

/// A built matrix with what it came from.
struct DemMatrix {
  pbm::BreakageMatrix matrix;              ///< with standard errors
  pbm::ParticleOutcomes outcomes;          ///< every fed particle's outcome (bootstrap draws resample them)
  plant::ImpactSpectrum spectrum;          ///< the judged impacts on the feed bodies by part, class and E_cs
  Eigen::VectorXd fed;                     ///< mass fed per class (0: not fed, identity column) [kg]
  Eigen::MatrixXd collected;               ///< mass collected per (class, feed class) [kg]
  std::vector<std::size_t> particles;      ///< fed particles per class [-]
  /// Fed particles of each replicate, in replicate order: `outcomes` holds replicate 0's particles first,
  /// then replicate 1's, ... (a study's spread over replicates); empty in files of earlier versions [-]
  std::vector<std::size_t> replicate_particles;
  /// Per replicate, its rotating walls (empty for devices without one) [-]
  std::vector<std::vector<RotorRecord>> rotors;
  /// The breakage model's decisions on the feed bodies, summed over the replicates: per (class, feed class)
  /// the mass that the replacement probabilities at each judged E_cs put into a finer class on average
  /// (E[sum of indicators] = sum of probabilities, however many decisions a body gets), its own class the
  /// rest of the fed mass [kg]; with one breakage level this is the expectation of `collected` given the
  /// judged energies, and `decided_variance` the variance of `collected` about it [kg2]. Built runs only (a
  /// matrix read from the cache has them empty).
  Eigen::MatrixXd decided_expectation, decided_variance;
  std::vector<std::size_t> decisions;      ///< per feed class: decisions on its feed bodies [-]
  std::vector<double> mean_decided_energy; ///< per feed class: mean judged E_cs of those decisions [J/kg]
  std::vector<double> mean_first_energy;   ///< per feed class: mean judged E_cs of each body's first decision [J/kg]
  /// What the matrix was built for, beyond its key: the hash of the key with the inflow left out (matrices
  /// of one family differ only in their inflow), the inflow's PSD and mass flow [-], [kg/s]. Empty family:
  /// unknown (a file of an earlier version), never reused for another inflow.
  std::string family;
  Eigen::VectorXd design_psd;
  double design_mass_flow = 0.0;
  NodeReport report;
};

/// The hash of a node's cache key with the inflow left out (its PSD and mass flow replaced by fixed ones):
/// equal for two inflows of the same node, device and options.
std::string cache_family(const plant::TransferSpec& spec, const DemOptions& options, double time_step);
/// Among the matrix files of `node` in `dir`, the one of `family` whose inflow is nearest `spec`'s, if
/// within `tolerance` (PSD: largest class difference; mass flow: relative difference); empty otherwise.
/// `within` receives that inflow's difference.
std::string find_reusable_matrix(const std::string& dir, const std::string& node, const std::string& family,
                                 const plant::TransferSpec& spec, double tolerance, double* within);

/// The cache key of a node: the text every matrix input is written into (scenario files of all replicates
/// with the file contents they name, the options, the engine version).
std::string cache_key(const plant::TransferSpec& spec, const DemOptions& options, double time_step);
/// 64-bit FNV-1a of a text, as 16 hex digits.
std::string content_hash(const std::string& text);

/// Writes a matrix file (temporary name, renamed) / reads one; a file that is not an HDF5 file, not a
/// matrix file of this program, made for another key, or holding an invalid matrix is rejected with a
/// std::runtime_error naming the file and what is wrong.
void write_matrix_file(const std::string& path, const std::string& key, const DemMatrix& m);
DemMatrix read_matrix_file(const std::string& path, const std::string& key, std::size_t classes);

/// Where a build keeps the checkpoints of its replicates, how often, and when it stops for a resume.
struct ReplicateCheckpoints {
  /// The files' common start: `<stem>.r<R>.part.h5` the checkpoint of running replicate R (the simulation's
  /// and the transfer run's books), `<stem>.r<R>.done` a finished replicate's books. A build finds them and
  /// resumes: a running replicate from its checkpoint (bit for bit the uninterrupted run), a finished one is
  /// not run again. Empty: no checkpoints, no resume.
  std::string stem;
  double interval = 300.0;  ///< wall time between a running replicate's checkpoints [s]; 0: only when interrupted
  /// Polled after every step of every running replicate: true checkpoints them all and stops them; the
  /// build then throws BuildInterrupted (Ctrl-C in `sintertwin matrices`).
  std::function<bool()> interrupt;
};

/// A build stopped by ReplicateCheckpoints::interrupt, its replicates checkpointed for a resume.
class BuildInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Builds a node's matrix by DEM (no cache): the replicates, the force calibration of its bodies (cached
/// in `work_dir`), the pattern library (cached there too). With `checkpoints.stem` set, the replicates
/// checkpoint and resume (see ReplicateCheckpoints); their files are removed once the matrix is built.
/// With a farm of more than one rank the call is collective: every rank calls it for the same node.
DemMatrix build_dem_matrix(const plant::TransferSpec& spec, const DemOptions& options, const std::string& work_dir,
                           const std::function<void(const BuildProgress&)>& progress = {}, const std::string& scenario_dir = "",
                           ReplicateFarm* farm = nullptr, const ReplicateCheckpoints& checkpoints = {});

}  // namespace st::coupling
