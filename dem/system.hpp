#pragma once
/// The DEM system: materials and pairs, particle templates, particles (stable ids), walls, the contact
/// loop and the integrator.
///
/// Integration: velocity Verlet for translation; for rotation the angular momentum is kicked by the
/// torque and the free rotor is advanced by the symmetric splitting of rotations about the principal
/// axes (x: h/2, y: h/2, z: h, y: h/2, x: h/2; Dullweber, Leimkuhler and McLachlan 1997), with the full
/// inertia tensor and a unit quaternion: explicit, time reversible, energy-conserving for a free body.
///
/// Energy bookkeeping: kinetic (translation and rotation), gravitational, elastic (normal and tangential
/// springs of the current contacts), dissipated (damping, sliding, rolling friction), the work done by
/// moving walls and the energy of inserted and removed particles. Without damping and friction the
/// total is conserved to the integrator's accuracy (tested to 1e-4); with them the dissipation ledger
/// sums each contact's damping and friction power at the half-step velocities, which is exact only to
/// O(dt): with few steps per contact (stiff polyhedra at the largest allowed step) it overstates the
/// dissipation by tens of percent. The mechanical energy (kinetic + potential + elastic - wall work)
/// itself never grows in a passive system, and that is what the energy guard checks.
#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/hdf5.hpp"
#include "dem/contact_law.hpp"
#include "dem/geometry.hpp"
#include "dem/narrow_phase.hpp"
#include "dem/owner_split.hpp"
#include "dem/thread_team.hpp"

namespace st::dem {

/// A bulk or wall material (Table 10.1).
struct Material {
  std::string name;
  double density = 0.0;   ///< [kg/m3] (walls: unused)
  double youngs = 0.0;    ///< E [Pa]; infinite for a rigid wall
  double poisson = 0.25;  ///< nu [-]
  double shear = 0.0;     ///< G [Pa]; infinite for a rigid wall
  bool rigid() const { return std::isinf(shear); }
};

/// Materials and the interaction parameters of every pair (Table 10.2).
class MaterialTable {
 public:
  /// Adds a material from shear modulus and Poisson's ratio (E = 2 G (1 + nu)); returns its index.
  int add(const std::string& name, double density, double shear_modulus, double poisson);
  /// Interaction of two materials: restitution, static and rolling friction (symmetric).
  void set_pair(int a, int b, double restitution, double static_friction, double rolling_friction);
  const Material& material(int i) const { return m_materials.at(static_cast<std::size_t>(i)); }
  int find(const std::string& name) const;  ///< -1 if unknown
  std::size_t size() const { return m_materials.size(); }
  /// Throws std::out_of_range naming both materials if the pair was not set.
  const PairParameters& pair(int a, int b) const;

 private:
  std::vector<Material> m_materials;
  std::map<std::pair<int, int>, PairParameters> m_pairs;
};

/// Shape of a particle template: a sphere or a convex polyhedron (body frame, principal axes).
struct Shape {
  double sphere_radius = 0.0;                        ///< > 0 for a sphere [m]
  std::shared_ptr<const ConvexPolyhedron> polyhedron;  ///< non-null for a polyhedron
  bool is_sphere() const { return !polyhedron; }
  double bounding_radius() const { return polyhedron ? polyhedron->bounding_radius() : sphere_radius; }
  /// R used by the contact laws: the sphere radius, or the volume-equivalent radius of a polyhedron.
  double contact_radius() const { return polyhedron ? polyhedron->equivalent_radius() : sphere_radius; }
  double volume() const { return polyhedron ? polyhedron->volume() : 4.0 / 3.0 * M_PI * std::pow(sphere_radius, 3); }
};

/// A particle template: a name whose first characters give the size class (section 10.6), a material,
/// a shape and a density (eq. 10.2 adjusts the density to a measured mass).
struct ParticleTemplate {
  std::string name;
  int material = 0;
  Shape shape;
  double density = 0.0;            ///< [kg/m3]
  double mass = 0.0;               ///< [kg]
  Vec3 inertia = Vec3::Zero();     ///< principal moments [kg m2]
  /// Upper edge of the size class the particle counts in (section 10.6: a fragment counts in the class its
  /// pattern was made for, not by its own dimensions) [m]; 0: none (classed by its dimensions). make()
  /// sets it from the name's leading number ("40_sinterC" -> 40 mm).
  double size_class = 0.0;
  /// false: the body keeps its orientation (infinite inertia: torques change no angular velocity), the
  /// "capped angular velocity" of the thesis's EDEM calibrations with spheres (section 7.3) [-].
  bool rotates = true;
  /// Makes a template; `density` <= 0 takes the material's.
  static ParticleTemplate make(std::string name, int material, Shape shape, double density, const MaterialTable& mats);
  /// Density that gives `mass` for this shape (eq. 10.2 generalised to any volume) [kg/m3].
  static double density_for_mass(const Shape& shape, double mass);
  /// The size class a name gives: its leading number in mm, "40_sinterC" -> 0.040 [m]; 0 without one.
  static double named_size(const std::string& name);
};

/// How a wall moves.
struct WallMotion {
  enum class Kind { fixed, conveyor, translation, rotation, oscillation, path };
  Kind kind = Kind::fixed;
  Vec3 velocity = Vec3::Zero();    ///< conveyor surface velocity or translation velocity [m/s]
  Vec3 axis_point = Vec3::Zero();  ///< rotation axis point [m] (moves with translating walls)
  Vec3 axis = Vec3::UnitZ();       ///< rotation axis (unit)
  double omega = 0.0;              ///< rotation speed, or angular frequency of an oscillation [rad/s]
  Vec3 amplitude = Vec3::Zero();   ///< oscillation: displacement a sin(omega t) [m]
  std::vector<Vec3> waypoints;     ///< path: a closed loop of offsets from the start pose [m] (cleats of a chain)
  double speed = 0.0;              ///< path: speed along the loop [m/s]
  /// Offset from the start pose at time t [m] (oscillation and path).
  Vec3 offset_at(double t) const;
  /// Translation velocity at time t [m/s] (translation, oscillation, path).
  Vec3 velocity_at_time(double t) const;
};

/// A convex solid part of a mesh wall (a blade, a plate with its thickness): which of the wall's vertices
/// and triangles form it. A particle meets each piece as it meets another particle (GJK/EPA and the
/// smooth maximum depth), so the piece's edges and rims are exact contacts.
struct WallPiece {
  std::vector<int> vertices;   ///< indices into Wall::mesh.vertices
  TriMesh faces;               ///< the piece's outward triangles, indices into `vertices` (no vertex list of its own)
  std::vector<int> triangles;  ///< the same triangles' indices in Wall::mesh (their normals: Wall::normals)
};

/// A wall: an infinite plane or a triangle mesh, with a material and a motion. Forces and torques the
/// particles exert on it are recorded every step (turbine torque and power).
struct Wall {
  std::string name;
  int material = 0;
  bool is_plane = false;
  Vec3 plane_normal = Vec3::UnitZ();  ///< outward (towards the particles)
  double plane_offset = 0.0;          ///< n.x = d on the surface [m]
  TriMesh mesh;                       ///< world frame, current pose
  std::vector<Vec3> normals;          ///< per triangle
  std::vector<WallPiece> pieces;      ///< convex solids the mesh consists of; empty: a surface (one-sided triangles)
  WallMotion motion;
  Vec3 force = Vec3::Zero();          ///< force on the wall this step [N]
  Vec3 torque = Vec3::Zero();         ///< about motion.axis_point [N m]
  double power = 0.0;                 ///< power the wall delivers to particles [W]
  Vec3 impulse = Vec3::Zero();           ///< time integral of `force` since the start of the run [N s]
  Vec3 angular_impulse = Vec3::Zero();   ///< time integral of `torque` [N m s]
  double energy = 0.0;                   ///< time integral of `power`: work done on the particles [J]
  Vec3 current_velocity = Vec3::Zero();  ///< translation velocity of this step (moving walls) [m/s]
  /// Surface velocity at a world point [m/s].
  Vec3 velocity_at(const Vec3& p) const;
};

/// Energies of the system [J].
struct Energies {
  double kinetic = 0.0, rotational = 0.0, potential = 0.0, elastic = 0.0, dissipated = 0.0, wall_work = 0.0;
  double inserted = 0.0;  ///< energy brought in by particles added after the start, minus that of removed ones
  double fracture = 0.0;  ///< energy taken from fragments at breakage (the breakage model's energy option)
  double total() const { return kinetic + rotational + potential + elastic + dissipated + fracture - wall_work - inserted; }
};

/// What limits the time step: the shortest contact time over every pair of templates (and template -
/// wall) at the given impact speed, and the Rayleigh step (eq. 2.52).
struct TimeStepLimits {
  double contact_time = 0.0;   ///< shortest contact time; infinity when no pair is defined [s]
  std::string stiffest;        ///< the pair that has it
  double rayleigh = 0.0;       ///< smallest Rayleigh step; infinity without templates [s]
};

/// Thrown by the guards: names the particle, the contact and the step.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class System;

/// A per-particle test that the step runs on its threads, share by share, where the closing half kick leaves
/// each particle's state final: an observer that acts on a few particles after a step reads the flagged
/// indices (System::watched) instead of passing over all of them on one thread. The flags must include
/// every particle the observer would act on (a superset: it checks each again). Reads only, from any thread.
class ParticleWatch {
 public:
  virtual ~ParticleWatch() = default;
  /// Appends to `flagged`, ascending, the particles of [lo, hi) the observer must look at after this step
  /// (one call per share: the test itself is inlined in the watch's loop) [-].
  virtual void flag(const System& system, std::size_t lo, std::size_t hi, std::vector<std::size_t>& flagged) const = 0;
};

class System {
 public:
  System(MaterialTable materials, ContactModel model);

  const MaterialTable& materials() const { return m_materials; }
  int add_template(ParticleTemplate t);
  const ParticleTemplate& particle_template(int i) const { return m_templates.at(static_cast<std::size_t>(i)); }
  std::size_t template_count() const { return m_templates.size(); }
  int find_template(const std::string& name) const;  ///< -1 if unknown (set-up time only, never in loops)
  /// Adds a particle; returns its stable id. Orientation `q` maps body to world. `tag` is the caller's label of
  /// the particle (the coupling's feed class), carried with it, inherited by its fragments, checkpointed.
  std::uint64_t add_particle(int tmpl, const Vec3& x, const Vec3& v = Vec3::Zero(), const Quat& q = Quat::Identity(),
                             const Vec3& omega = Vec3::Zero(), std::int64_t tag = -1);
  /// Removes a particle by id (its contacts end); false if unknown. The energy ledger counts its kinetic and
  /// potential energy and its contacts' elastic energy as taken out; `replaced`: fragments take its place, so
  /// its contacts' elastic energy is handed on to the contacts they form (counted as staying in the system).
  bool remove_particle(std::uint64_t id, bool replaced = false);
  int add_wall(Wall w);
  /// Changes a wall's motion during a run (e.g. lifting the angle-of-repose cylinder); prescribed offsets
  /// use the run's clock, the wall moves by their increments from now on.
  void set_wall_motion(int w, const WallMotion& motion);
  /// An infinite plane through `point` with outward normal `n`.
  static Wall plane(std::string name, int material, const Vec3& point, const Vec3& n);
  /// A mesh wall (normals computed).
  static Wall mesh_wall(std::string name, int material, TriMesh mesh);
  /// A wall of convex solids (each closed, outward triangles); throws std::invalid_argument naming the
  /// solid that is open, not convex or flat.
  static Wall solid_wall(std::string name, int material, const std::vector<TriMesh>& solids);

  void set_gravity(const Vec3& g) { m_gravity = g; }
  /// Time step [s]; checked against the stiffest contact and the Rayleigh step: returns warnings,
  /// throws std::invalid_argument (with the numbers) when it cannot resolve a contact.
  std::vector<std::string> set_time_step(double dt, double max_speed = 10.0);
  /// The contact time and Rayleigh step of the templates and walls now defined, at impact speed `max_speed` [m/s].
  TimeStepLimits time_step_limits(double max_speed = 10.0) const;
  /// The engine refuses a step above contact_time / kMinStepsPerContact [-].
  static constexpr double kMinStepsPerContact = 8.0;
  double time_step() const { return m_dt; }
  double time() const { return m_time; }
  std::uint64_t steps() const { return m_step; }
  /// Threads of the steps (a ThreadTeam; results do not depend on the number).
  void set_threads(int n) { m_threads = std::max(1, n); }
  /// Loops shorter than this run serially (threads would only wait for each other); default 64 [items].
  void set_parallel_threshold(std::size_t items) { m_parallel_min = items; }
  int threads() const { return m_threads; }
  /// Every `steps` steps (0: never) a system of at least `min_particles` particles is put in spatial order
  /// (spatial_order.hpp) before the step: the threads' shares become compact slabs, whose contacts lie
  /// mostly within one share and whose particles stay on one core. A deterministic function of the state
  /// and the step count, so the same on any threads and after a restart; the indices change (ids do not).
  /// Defaults: every 1000 steps from 512 particles.
  void set_sort_interval(std::uint64_t steps, std::size_t min_particles = 512) {
    m_sort_interval = steps;
    m_sort_min = min_particles;
  }
  /// Wall time of each phase of a step, summed over the steps since timing was switched on (LAMMPS's
  /// breakdown at the end of a run): where a step's time goes, and which phases run on one thread only.
  struct PhaseTimes {
    double pair_list = 0.0;      ///< the skin test (parallel), the pair-list rebuilds (serial) [s]
    double poses = 0.0;          ///< which bodies may touch, wall boxes, angular velocities and poses (partly parallel) [s]
    double pair_contacts = 0.0;  ///< pair narrow phase and the laws of continuing pair contacts (parallel, by owner; on
                                 ///< the threads, the region's time split as its first thread's) [s]
    double open_pairs = 0.0;     ///< new pair contacts' histories and the overlap guard (serial) [s]
    double wall_contacts = 0.0;  ///< wall narrow phase and the laws of continuing wall contacts keyed 0 (with the pairs') [s]
    double open_walls = 0.0;     ///< new (and multi-point) wall contacts' histories and the overlap guard (serial) [s]
    double laws = 0.0;           ///< laws of new pair and wall contacts (parallel when many) [s]
    double sums = 0.0;           ///< loads reset and summed in the fixed order, per particle on its owner thread, and the
                                 ///< blocks' ledgers (parallel, the ledgers serial) [s]
    double end_contacts = 0.0;   ///< erasing the contacts that ended (serial; a sweep of the map only when needed) [s]
    double integration = 0.0;    ///< the two half kicks, drift, rotation and wall motion (parallel) [s]
    double guards = 0.0;         ///< the finite-state (counted in the last half kick) and energy guards [s]
    /// The sum of the phases [s].
    double total() const {
      return pair_list + poses + pair_contacts + open_pairs + wall_contacts + open_walls + laws + sums + end_contacts + integration + guards;
    }
  };
  /// Switches the phase timer on (and resets it) or off; off by default (a clock read per phase).
  void set_timing(bool on) {
    m_timing = on;
    m_phase = PhaseTimes{};
  }
  const PhaseTimes& phase_times() const { return m_phase; }
  /// The threads' shares of the particles in the narrow phases now: cut t as a fraction of the index range,
  /// threads + 1 of them from 0 to 1 (owner_split.hpp) [-].
  const std::vector<double>& owner_fractions() const { return m_split.fractions(); }
  /// Guard: mechanical-energy growth over 1000 steps above this fraction of the kinetic + elastic energy
  /// (at least of 10 % of lifting every particle by its own size, for resting beds) stops the run (0: off) [-].
  void set_energy_guard(double fraction) { m_energy_guard = fraction; }
  /// Guard: overlap above this fraction of the smaller contact radius stops the run [-].
  void set_max_overlap_fraction(double f) { m_max_overlap = f; }

  /// Advances one step.
  void step();
  void run(std::uint64_t n) {
    for (std::uint64_t k = 0; k < n; ++k) step();
  }

  // ---- state (index = current slot; ids are stable) ----
  std::size_t size() const { return m_id.size(); }
  std::uint64_t id(std::size_t i) const { return m_id[i]; }
  int template_of(std::size_t i) const { return m_tmpl[i]; }
  const Vec3& position(std::size_t i) const { return m_x[i]; }
  const Vec3& velocity(std::size_t i) const { return m_v[i]; }
  const Quat& orientation(std::size_t i) const { return m_q[i]; }
  Vec3 angular_velocity(std::size_t i) const;
  const Vec3& angular_momentum(std::size_t i) const { return m_l[i]; }
  const Vec3& force(std::size_t i) const { return m_f[i]; }
  /// Torque of the last force evaluation about the particle's centre [N m].
  const Vec3& torque(std::size_t i) const { return m_t[i]; }
  bool contains(std::uint64_t id) const { return m_index.count(id) != 0; }
  /// The particle's tag (see add_particle; -1: none) [-].
  std::int64_t tag(std::size_t i) const { return m_tag[i]; }
  /// Compressive force of this step: the sum of the normal contact forces on the particle [N]
  /// (the quantity the breakage model watches, section 10.8).
  double compressive_force(std::size_t i) const { return m_cf[i]; }
  /// The largest compressive_force of any particle at the last force evaluation (0 with none) [N].
  double max_compressive_force() const { return m_cf_max; }
  /// What exerted the strongest single normal force on the particle this step: a wall index (>= 0),
  /// kParticleContact (another particle) or kNoContact [-]
  int compressive_partner(std::size_t i) const { return m_cf_partner[i]; }
  static constexpr int kParticleContact = -1;
  static constexpr int kNoContact = -2;
  std::size_t index_of(std::uint64_t id) const;  ///< throws if unknown

  // ---- watches (ParticleWatch): per-particle tests run by the step's threads ----
  /// Registers a watch for the steps from the next one on. The system holds it weakly: it ends with its
  /// owner's last shared pointer. Returns its number for watched() [-].
  std::size_t add_watch(const std::shared_ptr<const ParticleWatch>& watch);
  /// The indices (ascending) that watch `k` flagged at the end of the last step; null when they do not
  /// describe the particles now: no step since the watch was added, or since that step a particle was
  /// removed, given another template, moved or re-ordered (remove_particle, set_template, set_motion,
  /// move_free_particle, scale_motion, load_state). Particles added since (indices from watched_size()) were
  /// not tested.
  const std::vector<std::size_t>* watched(std::size_t k) const;
  /// The particle count the watches tested at the end of the last step [-].
  std::size_t watched_size() const { return m_watched_size; }

  // ---- hooks of the breakage model (section 10.8): between steps only ----
  /// Gives particle i another template of the same mass and inertia (label-only breakage: the particle
  /// keeps its shape and takes the name of its fictitious fragment size); throws if they differ.
  void set_template(std::size_t i, int tmpl);
  /// Sets the velocity `v` [m/s] and angular velocity `omega` [1/s] of particle i (initial conditions); the
  /// energy ledger books the change of its kinetic energy as inserted.
  void set_motion(std::size_t i, const Vec3& v, const Vec3& omega);
  /// The load of particle i for the next half kick: a replacement hands its fragments their share of
  /// the parent's force and torque, so the first half step after an event is the parent's [N, N m].
  void set_load(std::size_t i, const Vec3& force, const Vec3& torque);
  /// Moves particle i, which touches nothing, to another point `x` of its free flight with the velocity `v`
  /// it has there (a caller's exact fast-forward of a ballistic flight; orientation and spin are kept). The
  /// mechanical energy must be that of the flight; the neighbour list is rebuilt. Throws if i has contacts.
  void move_free_particle(std::size_t i, const Vec3& x, const Vec3& v);
  /// Scales velocity and angular momentum of particle i by `factor` and books the kinetic energy taken
  /// away as fracture energy (the breakage energy option) [-].
  void scale_motion(std::size_t i, double factor);
  /// Index of particle i's record in an attached model's pool (the breakage history), -1: none; moves
  /// with the particle and is part of the checkpoint.
  std::int64_t state_slot(std::size_t i) const { return m_slot[i]; }
  void set_state_slot(std::size_t i, std::int64_t slot) { m_slot[i] = slot; }
  const Wall& wall(int w) const { return m_walls.at(static_cast<std::size_t>(w)); }
  std::size_t wall_count() const { return m_walls.size(); }
  std::size_t contact_count() const { return m_contacts.size(); }
  /// What the narrow phases work on now: candidate pairs in the neighbour list, and the contacts with
  /// another particle and with a wall (a census for benchmarks; a pass over the contacts).
  struct ContactCensus {
    std::size_t listed_pairs = 0;   ///< pairs in the neighbour list (the pair narrow phase's items) [-]
    std::size_t pair_contacts = 0;  ///< particle-particle contacts [-]
    std::size_t wall_contacts = 0;  ///< particle-wall contacts [-]
  };
  ContactCensus census() const;
  Energies energies() const;
  /// World vertices of a polyhedral particle.
  std::vector<Vec3> world_vertices(std::size_t i) const;

  /// A contact present at the current poses, deeper than a given fraction of the smaller contact radius.
  struct Overlap {
    std::size_t i = 0;     ///< particle index [-]
    long j = -1;           ///< the other particle's index, -1 for a wall [-]
    int wall = -1;         ///< wall index when j = -1 [-]
    double depth = 0.0;    ///< overlap [m]
    double fraction = 0.0; ///< depth / the smaller contact radius [-]
  };
  /// The narrow phase at the current poses, without integrating (a set-up check: particles placed into each
  /// other or into a wall); contacts deeper than `fraction` of the smaller contact radius, deepest first.
  std::vector<Overlap> overlaps(double fraction) const;

  /// Checkpoint: the complete dynamic state (particles with their ids, forces of the last step,
  /// contact histories, neighbour list, walls' poses, clock and energy ledger) under `group`.
  void save_state(core::Hdf5Writer& out, const std::string& group) const;
  /// Restores a checkpoint written by save_state into a system built from the same scenario
  /// (same templates and walls); the run then continues exactly as the uninterrupted one.
  void load_state(const core::Hdf5Reader& in, const std::string& group);

 private:
  struct Key {
    std::uint64_t a, b;
    std::uint32_t sub;
    bool operator==(const Key& o) const { return a == o.a && b == o.b && sub == o.sub; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return std::hash<std::uint64_t>()(k.a * 0x9E3779B97F4A7C15ull ^ (k.b + 0x632BE59BD9B4E019ull * k.sub));
    }
  };
  struct Contact {
    ContactHistory history;
    double elastic = 0.0;
    double spring = 0.0;  ///< the part of `elastic` in the tangential and rolling springs: lost when the contact ends [J]
    std::uint64_t stamp = 0;  ///< the force evaluation that last touched it (m_stamp then)
  };
  static constexpr std::uint64_t wall_bit = 1ull << 63;

  void compute_forces();
  void rebuild_pairs();
  /// Erases a contact that ended, booking its springs' energy as dissipated (the normal spring has none left).
  void end_contact(std::unordered_map<Key, Contact, KeyHash>::iterator it) {
    m_dissipated += it->second.spring;
    m_contacts.erase(it);
  }
  /// The ids of particles a and b (indices), lower first: a pair's identity across index changes.
  Key pair_key(std::size_t a, std::size_t b) const { return Key{std::min(m_id[a], m_id[b]), std::max(m_id[a], m_id[b]), 0}; }
  /// One touching contact of this step: particle i with particle j (j >= 0) or wall w, its point, its
  /// history, and what its law gives (filled by evaluate_contact, summed by accumulate_contact).
  struct ContactJob {
    std::size_t i = 0;
    long j = -1;
    int w = -1;
    const ContactPoint* cp = nullptr;
    Contact* c = nullptr;
    double radius = 0.0;  ///< the contact radius R* of the pair or the particle [m]
    Vec3 force = Vec3::Zero(), roll = Vec3::Zero(), vj = Vec3::Zero(), wj = Vec3::Zero();
    double fn = 0.0, dissipated_normal = 0.0, dissipated_tangential = 0.0, dissipated_rolling = 0.0;
  };
  /// The job of contact c between particle i and particle j (j >= 0) or wall w, not yet evaluated.
  ContactJob make_job(std::size_t i, long j, int wall, const ContactPoint& cp, Contact* c) const;
  /// The overlap guard: throws when the job's overlap exceeds the allowed share of its contact radius.
  void check_overlap(const ContactJob& job) const;
  /// Whether the job's overlap is within the guard (check_overlap without the throw).
  bool overlap_allowed(const ContactJob& job) const;
  /// Points each pair of the list at its contact in m_contacts (null: none) and notes the particles in a pair
  /// (m_in_pair, m_poly_pairs); called on rebuild and whenever
  /// the pointers may not be this object's (a copy, a restore, a removal).
  void link_pair_contacts();
  /// The mesh walls' bounding boxes and their solid pieces' planes at today's wall positions.
  void place_walls();
  /// Whether particle i's bounding sphere (radius r) may reach wall w (place_walls first) [m].
  bool near_wall(std::size_t i, std::size_t w, double r) const;
  /// Particle i's angular velocity, and for a polyhedron in a pair or near a wall its rotation, for the
  /// contacts; counts it among those near a wall and the polyhedra.
  void pose_particle(std::size_t i, std::size_t& near_count, std::size_t& polyhedra);
  /// A contact found in an earlier evaluation (stamp) and kept for the next without a lookup.
  struct ContactLink {
    Contact* c = nullptr;
    std::uint64_t stamp = 0;
  };
  /// The history of a contact (made at first touch) and the overlap guard; serial, in the fixed order.
  /// `link`, when given, remembers the contact: valid in the next evaluation if it was touched in this one.
  /// Returns the contact's job, not yet evaluated.
  ContactJob open_contact(std::size_t i, long j, int wall, const ContactPoint& cp, std::uint32_t sub, ContactLink* link = nullptr);
  /// The laws of one contact: a function of the poses and its own history, so contacts run in parallel.
  void evaluate_contact(ContactJob& job) const;
  /// Its forces onto the particles and walls in the fixed order (sums repeatable on any threads):
  /// onto the particles in [lo, hi) and, unless `block` is kNoBlock, onto that block's ledger of the
  /// dissipation and the walls' loads (see accumulate_contacts).
  void accumulate_contact(const ContactJob& job, std::size_t lo, std::size_t hi, std::size_t block);
  static constexpr std::size_t kNoBlock = static_cast<std::size_t>(-1);
  /// All jobs of this step summed, on the threads by particle owner (see accumulate_contacts in system.cpp).
  void accumulate_contacts();
  /// Whether particle i's position, velocity and angular momentum are finite.
  bool finite_state(std::size_t i) const;
  /// The guards after a step: `nonfinite` particles with a non-finite state (counted where they were
  /// integrated) stop the run naming the first; every 1000 steps the energy check.
  void check_guards(std::size_t nonfinite);

  MaterialTable m_materials;
  ContactModel m_model;
  bool m_rolling_inertia = false;  // the rolling law reads the pair's rolling inertia
  std::vector<ParticleTemplate> m_templates;
  std::vector<double> m_inv_mass;       // per template [1/kg]
  std::vector<Vec3> m_inv_inertia;      // per template, principal [1/(kg m^2)]
  std::vector<char> m_isotropic;        // per template: the three principal moments equal (spheres, cubes)
  std::vector<Wall> m_walls;
  std::vector<std::uint64_t> m_id;
  std::vector<int> m_tmpl;
  std::vector<double> m_rb;  // bounding radius per particle (a copy of its template's, read in every loop) [m]
  std::vector<Vec3> m_x, m_v, m_l, m_f, m_t, m_x_at_build;
  std::vector<Quat> m_q;
  std::vector<Vec3> m_w;  // angular velocity of this step, for the contacts (compute_forces) [rad/s]
  std::vector<double> m_cf;
  std::vector<double> m_cf_peak;    // the strongest single normal force of this step [N]
  std::vector<int> m_cf_partner;    // its partner (compressive_partner)
  std::vector<std::int64_t> m_slot;
  std::vector<std::int64_t> m_tag;
  std::vector<Mat3> m_world_r;               // polyhedra: rotation of this step (faces are read in the body frame)
  std::vector<char> m_in_pair;                           // per particle: in a pair of the list (its rotation is needed; link_pair_contacts)
  std::size_t m_poly_pairs = 0;                          // pairs of the list with a polyhedron in them
  std::size_t m_polyhedra = 0;                           // polyhedral particles at the last force evaluation
  std::vector<std::size_t> m_share_poly;                 // per share: its polyhedra (the poses' loop)
  bool m_threads_pay = false;                            // this step's loops may go to the threads (compute_forces)
  std::vector<char> m_pair_hit;                          // narrow-phase results of this step, per candidate pair
  std::vector<ContactPoint> m_pair_cp;
  std::vector<std::vector<ContactPoint>> m_wall_cp;      // per particle and wall (slot i * walls + w)
  std::vector<std::vector<ContactJob>> m_wall_jobs;      // per share: its wall contacts' jobs this step, by particle, wall, point
  /// A slot whose contacts are opened serially: its jobs are share's list from `first` on, one per point.
  struct OpenSlot {
    std::size_t slot = 0, share = 0, first = 0;
  };
  std::vector<std::vector<OpenSlot>> m_wall_open;        // per share
  std::vector<OpenSlot> m_open_slots;                    // all of them, in the fixed order (wall, then particle)
  std::vector<ContactJob*> m_new_wall_jobs;              // the wall jobs opened serially this step (laws not run yet)
  OwnerSplit m_split;                                    // which thread owns which particles (owner_split.hpp)
  std::vector<std::size_t> m_cut;                        // this step's shares of the particles: cut[t] .. cut[t + 1]
  std::vector<std::size_t> m_even_cut;                   // the same number of shares of equal count (the cheap loops)
  std::vector<std::size_t> m_pair_cut;                   // the pairs whose lower index is in share t: pair_cut[t] ..
  std::vector<std::size_t> m_share_count;                // per share: a count of this step's loop
  std::vector<double> m_share_cf_max;                    // per share: its largest compressive force (the sums) [N]
  double m_cf_max = 0.0;                                 // max_compressive_force [N]
  std::vector<std::weak_ptr<const ParticleWatch>> m_watches;     // add_watch, by number
  std::vector<std::shared_ptr<const ParticleWatch>> m_live;      // the watches alive this step, held by it
  std::vector<std::size_t> m_live_number;                        // m_live[w]'s number in m_watches
  std::vector<std::vector<std::vector<std::size_t>>> m_live_hits;  // [w][share]: the flagged indices
  std::vector<std::vector<std::size_t>> m_watch_hits;            // [number]: watched(), the shares' in order
  bool m_watches_ran = false;                                    // the step's sums tested the live watches
  std::uint64_t m_edits = 0;                                     // edits of the particles between steps (watched)
  std::uint64_t m_watch_edits = 0, m_watch_step = ~std::uint64_t{0};  // m_edits and m_step when the watches ran
  std::size_t m_watched_size = 0;                                // watched_size()
  std::vector<std::size_t> m_share_bad;                  // per share: particles left non-finite by the closing kick
  double m_kick_h = 0.0;                                 // the step whose closing half kick the sums give (step) [s]; 0: none
  long long m_moved_ahead = -1;                          // particles beyond half the skin, counted by the step's drift; -1: not
  std::vector<std::size_t> m_share_near;                 // per share: its particles near a wall (the drift's poses)
  bool m_poses_ahead = false;                            // the step's drift posed the particles (pose_particle) for the evaluation
  std::uint64_t m_links_version = 0;                     // counts link_pair_contacts (which may change m_in_pair)
  std::uint64_t m_poses_links = 0;                       // m_links_version when the drift posed them
  std::size_t m_near_walls = 0;                          // particles near a wall at the last posing
  /// Per block of particles (OwnerSplit::block_size): the dissipation and wall work of its contacts [J].
  struct BlockLedger {
    double dissipated = 0.0, wall_work = 0.0;
    std::uint64_t walls = 0;  // bit w: wall w's ledger of the block is in use (bit 63: some wall from 63 on)
  };
  /// Per block and wall: the loads its contacts put on the wall (one cache line) [N, N m, W].
  struct alignas(64) WallLedger {
    Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
    double power = 0.0;
    bool used = false;
  };
  std::vector<BlockLedger> m_block_ledger;
  std::vector<WallLedger> m_wall_ledger;                 // [block * walls + w]
  std::uint64_t m_stamp = 0;    // the force evaluation now running: a contact with this stamp is touched
  std::size_t m_touched = 0;    // the contacts touched in it, each counted once
  bool m_jobs_shared = false;                            // two wall jobs of this step share a history: evaluated serially
  double m_narrow_pair_share = 1.0;                      // of the narrow phases' time: the pairs' share (phase timer)
  std::vector<std::size_t> m_hit_pairs;                  // the touching pairs of this step, in pair order
  std::vector<std::size_t> m_fresh_pairs;                // those of them whose contact began this step
  std::vector<Vec3> m_wall_lo, m_wall_hi;                // bounding boxes of the mesh walls this step
  /// A wall piece in its pose of this step: world vertices, their mean, face normals and offsets (n.x = d).
  struct PiecePose {
    std::vector<Vec3> v, n;
    std::vector<double> d;
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // bounding box [m]
    /// Whether a body of bounding radius r at x can touch it (bounding box, then every face plane).
    bool within(const Vec3& x, double r) const;
  };
  std::vector<std::vector<PiecePose>> m_piece_pose;       // [wall][piece], this step
  int m_threads = 1;
  std::size_t m_parallel_min = 64;
  TeamSlot m_team;  ///< the threads of the steps (made when a step first runs on more than one)
  std::uint64_t m_sort_interval = 1000;  // steps between spatial sorts (0: none)
  std::size_t m_sort_min = 512;          // the fewest particles sorted
  /// Puts the particles in spatial order (every per-particle array, the pair list with its warm starts,
  /// the wall links; the contacts are keyed by id and stay).
  void sort_particles();
  /// The angular velocity of particle i with its rotation matrix r already made [rad/s].
  Vec3 angular_velocity(std::size_t i, const Mat3& r) const;
  /// A copy of a system holds the original's contact links (pointers into the original's history map):
  /// the pairs relinked to its own map, the walls' links cleared (their contacts are found by key when they
  /// go on). Before anything follows a link: a copy that followed one advanced the original's springs.
  void own_contact_links();
  bool m_timing = false;
  PhaseTimes m_phase;
  double m_lap = 0.0;  // when the phase now running began (steady clock) [s]
  /// Books the time since the last lap to `phase` (when timing is on).
  void lap(double PhaseTimes::*phase);
  /// Books the time since the last lap to phases a (the share `fraction_a` of it) and b.
  void lap_split(double PhaseTimes::*a, double PhaseTimes::*b, double fraction_a);
  std::unordered_map<std::uint64_t, std::size_t> m_index;
  std::unordered_map<Key, Contact, KeyHash> m_contacts;
  std::vector<std::pair<std::size_t, std::size_t>> m_pairs;
  // per pair: its contact in m_contacts while it touches (null: none; pointers into the map's nodes stay
  // valid over insertions, and every erasure either clears them or relinks), valid when the owner is this
  std::vector<Contact*> m_pair_contact;
  const System* m_pair_contact_owner = nullptr;
  std::vector<char> m_pair_ended;  // per pair: its contact ended in this evaluation's narrow phase (erased in the opening loop)
  std::vector<ContactLink> m_wall_link;  // per particle and wall: its one contact keyed 0 (planes, one mesh point); same owner
  std::vector<ContactJob> m_pair_job;  // per pair: its job while it touches (a continuing one evaluated in the narrow phase)
  std::vector<PairWarmStart> m_pair_warm;  // per pair: GJK's last separating direction and climb starts, carried over rebuilds, checkpointed
  bool m_pairs_valid = false;
  double m_skin = 0.0;
  Vec3 m_gravity = Vec3(0, 0, -9.81);
  double m_dt = 1e-5, m_time = 0.0;
  std::uint64_t m_step = 0, m_next_id = 1;
  double m_max_overlap = 0.5;
  double m_energy_guard = 0.5;
  double m_dissipated = 0.0, m_wall_work = 0.0, m_inserted = 0.0, m_fracture = 0.0;
  double particle_energy(std::size_t i) const;
  double m_last_total = 0.0;
  Energies m_last_parts;     // the energies of the last check (diagnostics of the guard; not checkpointed)
  bool m_have_parts = false;
  bool m_have_last = false;
};

}  // namespace st::dem
