#pragma once
/// The DEM of a bunker's filling and the segregation profile it gives (section 12.1): the plant's `dem`
/// segregation source. A belt's stream falls into a model of the bunker (a square steel bin over a pyramidal
/// hopper whose central outlet is closed by a gate), directly or through a cross-flow turbine, and forms a
/// heap; once it has settled, the pile is discharged in a registered order and the discharge PSD is binned
/// against the discharged fraction. The default order is simulated: the gate opens and the DEM runs on until
/// the bunker is empty, the particles taken in the order they leave the outlet (as the thesis discharged its
/// EDEM bunker, section 12.2); the others are kinematic keys of the settled positions (core flow: the
/// expanding crater over the outlet; mass flow: layer by layer from the bottom).
///
/// Scale (stated, as the thesis's EDEM runs upscaled their particles by 3): the bunker is modelled at the
/// size the particle budget allows, its width W set by the charge's volume and `fill_aspect`, with the
/// particles at their own sizes. Lengths of the plant (drop above the rim, the turbine's entry drop) are
/// scaled by lambda = W / sqrt(cross_section) and speeds by sqrt(lambda) (Froude similarity: the stream's
/// trajectories and the heap's shape are similar). The classes of `finest` and finer are fed as one class
/// of spheres of that diameter (the thesis combined 6, 10 and 16 mm, section 12.2); classes coarser than
/// `largest_diameter` as spheres of that diameter (the thesis's 100 mm particles were 50 mm ones with the
/// turbine, section 12.3). Particles are spheres with capped angular velocity and the contact parameters
/// of Tables 6.2/6.3 (configs/dem/thesis_ch6.yaml), Hertz-Mindlin, no breakage: the filling sorts, it does
/// not break (the inlet's breakage is the bunker's `inlet_matrix`).
#include <Eigen/Dense>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "coupling/dem_source.hpp"
#include "dem/geometry.hpp"
#include "plant/segregation.hpp"

namespace st::coupling {

/// The source's keys (`segregation: {source: dem, ...}` of a bunker).
struct FillOptions {
  int particles = 4000;              ///< particles of one replicate's charge [-]
  int replicates = 2;                ///< independent fillings (seeds), averaged [-]
  std::uint32_t seed = 1;            ///< seed of the first replicate (replicate r: seed + r) [-]
  std::string parameters;            ///< DEM materials and pairs file (absolute)
  std::string bulk_material = "sinter_A";  ///< the particles' material in that file
  std::string wall_material = "steel";     ///< the bunker's and the turbine's material
  double finest = 0.016;             ///< classes with this upper edge and finer: one class of spheres of this diameter [m]
  double largest_diameter = 0.05;    ///< coarser classes: spheres of this diameter [m]
  std::string class_diameter = "geometric_mean";  ///< registered rule for a coarse class's sphere diameter
  /// 0: a square bunker; n > 0: a slice of it n of the largest spheres deep across the belt (plane flow:
  /// two sides and a wedge hopper to a slot outlet, flat end walls), a wider model for the same particles [-]
  double slice = 0.0;
  double fill_aspect = 0.25;         ///< mean height of the charge above the bin's floor (the hopper below full) over the model's width [-]
  double feed_speed = 2.0;           ///< speed of the filling belt at the plant [m/s]
  double fill_time = 6.0;            ///< simulated time over which the charge is fed [s]
  double settle_time = 2.0;          ///< longest simulated time after the feed before the pile is taken as it is [s]
  double settle_speed = 0.05;        ///< the pile has settled when no particle is faster [m/s]
  double stream_width = 0.3;         ///< the stream's width across the belt, a share of the model's width [-]
  std::string belt_layer = "mixed";  ///< registered rule for the classes' places in the belt's layer and their speeds off its head pulley
  double pulley_radius = 0.4;        ///< the filling belt's head pulley at the plant (stratified layer) [m]
  double layer_depth = 0.12;         ///< depth of the material's layer on the filling belt at the plant (stratified layer) [m]
  bool rotates = false;              ///< spheres turn freely (no rolling resistance) instead of the capped rotation of Tables 6.2/6.3
  bool turbine = false;              ///< fill through a cross-flow turbine
  double turbine_speed = 0.5235987755982988;  ///< the turbine's speed at the plant (5 rpm) [rad/s]
  double turbine_diameter = 1.2;     ///< the turbine's diameter at the plant (its Froude scale) [m]
  double turbine_share = 0.5;        ///< the model turbine's diameter, a share of the model's width [-]
  double entry_drop = 0.5;           ///< drop from the belt onto the turbine at the plant [m]
  double retained_limit = 0.15;      ///< share of the charge the turbine may still hold at the end (more: a blockage) [-]
  std::string discharge = "outlet";  ///< registered discharge order
  double crater_angle = 1.0471975511965976;  ///< core flow: slope of the crater over the outlet [rad]
  double hopper_angle = 1.0471975511965976;  ///< the hopper walls' slope from the horizontal (0: a flat floor) [rad]
  double outlet_share = 0.25;        ///< the square outlet's width, a share of the model's width [-]
  double outlet_diameters = 5.0;     ///< the outlet at least this many of the largest spheres wide (no arch) [-]
  double discharge_time = 30.0;      ///< longest simulated discharge through the outlet [s]
  double stall_time = 1.0;           ///< the outlet's flow has stopped when nothing left for this long [s]
  double residual_limit = 0.01;      ///< share of the pile that may stay when the flow stops (taken last, by core flow) [-]
  int bins = 10;                     ///< equal bins of the discharged fraction [-]
  double time_step = 0.0;            ///< [s]; 0: 1/16 of the shortest contact time
  int threads = 0;                   ///< threads of one run (0: all cores) [-]
};

/// The sphere diameter that stands for a coarse size class (lower and upper sieve edge) [m].
struct ClassDiameter {
  std::string name;
  std::string doc;
  std::function<double(double lower, double upper)> diameter;
};
const std::vector<ClassDiameter>& class_diameters();
/// The registered rule named `name`; throws std::invalid_argument naming the known ones.
const ClassDiameter& class_diameter(const std::string& name);

/// How the filling belt's layer holds the classes and how they leave its head pulley (section 12.1: the
/// belt's vibrations bring the coarse to the top of the layer, and the top, farther from the pulley's axis,
/// leaves faster and lands farther in the conveying direction).
struct BeltLayer {
  std::string name;
  std::string doc;
  /// A particle's height in the layer, a share of its depth (0: on the belt, 1: the top) [-], from a uniform
  /// draw `u` in [0, 1) and the band [lo, hi] its group fills in a layer sorted finest at the bottom.
  std::function<double(double lo, double hi, double u)> height;
  /// Each particle leaves the head pulley turning with it, at the belt's speed times (R + y) / R for its
  /// height y in the layer; false: every particle at the belt's speed.
  bool pulley = false;
};
const std::vector<BeltLayer>& belt_layers();
/// The registered rule named `name`; throws std::invalid_argument naming the known ones.
const BeltLayer& belt_layer(const std::string& name);

/// A discharge order: the key of a settled particle at `x` (the bin's floor at z = 0, the outlet on the z
/// axis); higher keys leave first. An order without a key is simulated: the DEM opens the outlet's gate.
struct DischargeOrder {
  std::string name;
  std::string doc;
  std::function<double(const dem::Vec3& x, const FillOptions&)> key;  ///< empty: simulated discharge
};
const std::vector<DischargeOrder>& discharge_orders();
/// The registered order named `name`; throws std::invalid_argument naming the known ones.
const DischargeOrder& discharge_order(const std::string& name);

/// One simulated particle of the settled pile.
struct PileParticle {
  dem::Vec3 position = dem::Vec3::Zero();  ///< [m]
  int group = 0;                           ///< fed class group (index into FillScenario::groups) [-]
  double mass = 0.0;                       ///< [kg]
};

/// A fed class of spheres: one or more flowsheet classes.
struct FillGroup {
  std::vector<std::size_t> classes;  ///< flowsheet classes it stands for
  std::string tmpl;                  ///< template name
  double diameter = 0.0;             ///< [m]
  double mass = 0.0;                 ///< of one sphere [kg]
  int count = 0;                     ///< spheres in one charge [-]
  /// The band the group fills in a belt layer sorted finest at the bottom: shares of its depth from the belt [-]
  double band_lo = 0.0, band_hi = 1.0;
};

/// A replicate's scenario and the scale it was made at.
struct FillScenario {
  std::string yaml;                  ///< the scenario file (sintertwin dem runs it; the feed is the builder's)
  std::vector<FillGroup> groups;     ///< coarsest first
  double width = 0.0;                ///< model width W, along the belt [m]
  double depth = 0.0;                ///< the model's extent across the belt (W for a square bunker, a slice's depth) [m]
  double scale = 0.0;                ///< lambda = W / sqrt(cross-section) [-]
  double feed_rate = 0.0;            ///< [kg/s]
  double belt_speed = 0.0;           ///< the stream's speed in the model [m/s]
  double turbine_rpm = 0.0;          ///< the model turbine's speed [rpm]
  dem::Vec3 release = dem::Vec3::Zero(), release_half = dem::Vec3::Zero();  ///< the release slab [m]
  dem::Vec3 velocity = dem::Vec3::Zero();  ///< release velocity at the belt's speed [m/s]
  std::string belt_layer = "mixed";  ///< the belt layer's registered rule
  /// A particle at the layer's top leaves the head pulley this share faster than the belt, depth over the
  /// pulley's radius (0: the layer's rule turns no pulley) [-]
  double top_speedup = 0.0;
  double duration = 0.0;             ///< longest simulated time (filling, settling and a simulated discharge) [s]
  double hopper_depth = 0.0;         ///< the hopper's depth below the bin's floor (0: flat floor) [m]
  double outlet = 0.0;               ///< the outlet's width (0: no outlet, a closed floor) [m]
  /// Particles above this height at the end are still in the turbine, not in the pile [m]
  double pile_top = 0.0;
  /// The worst blow of the filling: the heaviest sphere thrown off the layer's top, fallen from the slab to
  /// the floor (plus the turbine's blade tips) [m/s]
  double blow_speed = 0.0;
  /// The smallest sphere's overlap with the floor under that blow, a share of its radius (fill_blow_overlap;
  /// 0: the materials are unknown) [-]
  double blow_overlap = 0.0;
  /// The run's overlap guard (max_overlap_fraction): 1.2 blow_overlap, within [0.5, 0.95] [-]
  double overlap_guard = 0.5;
};

/// Hertz overlap of a small sphere (radius `small_radius` [m]) on the floor, struck by a sphere of `mass` [kg]
/// and `radius` [m] at `speed` [m/s], a share of its radius [-]: elastic, the small sphere massless between
/// its two contacts (effective Young's moduli `e_pair` of the two spheres, `e_wall` of the small one on the
/// floor [Pa]). The spheres of Tables 6.2/6.3 are soft (G = 9 MPa) and not scaled up as the thesis's EDEM
/// runs were: a 50 mm sphere at 6 m/s presses a 16 mm one into the floor by 0.85 of its radius.
double fill_blow_overlap(double mass, double radius, double small_radius, double e_pair, double e_wall, double speed);

/// The release velocity of a particle at `height` (a share of the belt layer's depth) [m/s]: the scenario's
/// velocity with its belt component times 1 + height * top_speedup.
dem::Vec3 release_velocity(const FillScenario& s, double height);

FillScenario make_fill_scenario(const plant::SegregationSpec& spec, const FillOptions& o, int replicate, double time_step);

/// The filling's time step [s]: `o.time_step`, or (0) 1/16 of the shortest contact time of its spheres and
/// walls at the scenario's largest speed, at most 1e-4 s.
double fill_time_step(const plant::SegregationSpec& spec, const FillOptions& o);

/// The pile's indices in the order of a keyed discharge order (highest key first; ties by index).
std::vector<std::size_t> key_order(const std::vector<PileParticle>& pile, const FillOptions& o);

/// Bins a settled pile discharged in `order` (every index once): equal bins of the discharged mass (a
/// particle on a bin edge split by mass); per bin, the mass fraction of each group [-] (rows sum to one).
Eigen::MatrixXd discharge_by_group(const std::vector<PileParticle>& pile, std::size_t groups, const std::vector<std::size_t>& order, int bins);
/// The same in the keyed order `o.discharge`.
Eigen::MatrixXd discharge_by_group(const std::vector<PileParticle>& pile, std::size_t groups, const FillOptions& o);

/// Writes a settled pile for ParaView (.vtp): centres with their diameter [m], group index and discharged
/// fraction at their turn in `order` [-].
void write_pile_vtp(const std::string& path, const std::vector<PileParticle>& pile, const std::vector<FillGroup>& groups,
                    const std::vector<std::size_t>& order);

/// From the groups' discharge to the flowsheet's classes: each class keeps the relative profile of its
/// group (discharge share over the pile's share), weighted by the inflow PSD, rows normalised.
Eigen::MatrixXd discharge_by_class(const Eigen::MatrixXd& by_group, const std::vector<FillGroup>& groups, const Eigen::VectorXd& inflow_psd);

/// A built profile and what it came from.
struct FillResult {
  plant::SegregationProfile profile;            ///< over the flowsheet's classes
  std::vector<Eigen::MatrixXd> replicates;      ///< each replicate's discharge by class
  FillScenario scenario;                        ///< replicate 0's
  std::vector<std::vector<PileParticle>> piles; ///< each replicate's settled pile
  std::vector<std::vector<std::size_t>> orders; ///< each replicate's discharge order (indices into its pile)
  double discharged_in = 0.0;                   ///< longest simulated discharge through the outlet (0: keyed order) [s]
  double residual = 0.0;                        ///< largest share of a pile still in the bunker when its outflow stopped [-]
  double wall = 0.0;                            ///< [s]
  double simulated = 0.0;                       ///< of the longest replicate [s]
  std::uint64_t steps = 0;                      ///< over the replicates [-]
  double time_step = 0.0;                       ///< [s]
  double held = 0.0;                            ///< largest share of a charge still in the turbine at the end (not in the pile) [-]
  bool from_cache = false;
  std::string cache_file;
};

/// Runs the replicates' fillings (no cache) and bins them; throws std::runtime_error naming the node when a
/// run fails (a guard, particles escaping the box). With `checkpoints.stem` set, a running replicate's
/// filling checkpoints into `<stem>.r<R>.part.h5` (every `checkpoints.interval`, when interrupted, and once
/// settled) and a finished one keeps its books in `<stem>.r<R>.done.h5`; a build that finds them resumes,
/// bit for bit the uninterrupted one (an interrupted discharge runs again from the settled pile), and
/// removes them when it is done. Throws BuildInterrupted once `checkpoints.interrupt` returns true.
FillResult build_fill_profile(const plant::SegregationSpec& spec, const FillOptions& o, const std::function<void(const BuildProgress&)>& progress = {},
                              const ReplicateCheckpoints& checkpoints = {});

/// Reads the source's keys.
FillOptions read_fill_options(const core::Params& p, const plant::SegregationSpec& spec);
const core::Schema& fill_source_schema();

/// Registers `dem` in the plant's segregation sources (the profile cached under the context's cache
/// directory by content hash, as the matrices are).
void register_dem_segregation_source(plant::SegregationSourceRegistry& registry, std::shared_ptr<DemContext> context);

}  // namespace st::coupling
