#pragma once
/// Transfer-point DEM scenarios generated from a flowsheet node (plant::TransferSpec). One registered
/// scene builder per device turns the device's flowsheet keys into walls; the feed, the breakage section
/// and the collection are common. The result is an ordinary DEM scenario file's text, so a user can run
/// the very scenario of a matrix with `sintertwin dem` and look at it in ParaView.
///
/// The domain is short: the stream's free flight from the discharge to its first impact is ballistic (no
/// contacts), so particles are released just before that impact with the velocity the fall gives them;
/// they are collected once no impact can break them any more (a soft collector after the last impact,
/// section 12.4.1): no pending decision of the breakage model, and either not breakable (the last level's
/// fragments) or, below the device, too slow for an impact above the class's breakage threshold.
///
/// Frame: x along the discharging belt, z up; the receiving surface is the plane z = 0. An inclined
/// receiving belt (free_drop) is the plane z = 0 of its own frame (x along the belt, z normal to it), with
/// gravity tilted by the incline.
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "dem/geometry.hpp"
#include "plant/transfer.hpp"

namespace st::coupling {

/// The dem matrix source's own keys (`matrix: {source: dem, ...}` of a transfer unit).
struct DemOptions {
  int particles = 3000;            ///< breakable particles of the first round, over its replicates [-]
  int replicates = 4;              ///< independent runs (seeds) per round, side by side [-]
  /// Stop rule: rounds of `replicates` new replicates are added until the fines fraction of every fed
  /// breakable class has a 95 % interval within +- precision (relative), or within +- precision_floor
  /// (absolute), or the next round would pass max_particles; 0: one round [-]
  double precision = 0.10;
  double precision_floor = 0.002;  ///< absolute half width that suffices (classes that make almost no fines) [-]
  int max_particles = 0;           ///< cap of breakable particles over all rounds; 0: 4 x particles [-]
  /// Two-way coupling: rebuilt when the inflow PSD drifts from the design one by more than this in a class [-]
  double rebuild_drift = 0.02;
  /// Operating range: matrices at grid points of one parameter of the point ("feed_speed",
  /// "receiving_speed" or "mass_flow"; empty: none), from range_lo to range_hi, refined adaptively up to
  /// range_points, interpolated at the parameter's value [m/s or kg/s]
  std::string range_parameter;
  double range_lo = 0.0, range_hi = 0.0;
  int range_points = 5;              ///< most grid points [-]
  std::uint32_t seed = 1;          ///< seed of the first replicate (replicate r uses seed + r) [-]
  std::string parameters;          ///< DEM materials and pairs file (absolute)
  std::string bulk_material;       ///< the particles' material in that file
  int mesh = 8;                    ///< UV-sphere segments of a feed body (n_phi = n_theta) [-]
  double smallest_breakable = 0.016; ///< upper edge of the finest class fed as breakable bodies [m] (section 12.4.2: 16 mm)
  int levels = 1;                  ///< breakage levels L (section 10.7); 0: fragments of smallest_breakable or coarser break again [-]
  int max_seeds = 6;               ///< most seeds of a direct pattern [-]
  double min_volume_fraction = 0.3;///< tessellation slivers below this share of the mean fragment are merged [-]
  int delay = 50;                  ///< breakage delay [steps]
  double time_step = 0.0;          ///< [s]; 0: 1/16 of the shortest contact time of bodies, fragments and walls
  double stream_width = 0.6;       ///< width of the stream across the belt [m]
  double mass_flow = 0.0;          ///< simulated mass flow of the breakable classes [kg/s]; 0: the inflow's
  double hold_time = 3.0;          ///< simulated time after the last feed before held particles are a blockage [s]
  double retained_limit = 0.02;    ///< held mass up to this share of the fed mass is retained (collected as it is), above: blockage [-]
  int calibration_impacts = 200;   ///< impacts per speed of the force calibration of the bodies [-]
  int calibration_bodies = 1;      ///< fragment bodies per class and level impact-tested; the rest take the power law (0: all) [-]
  int threads = 0;                 ///< threads (0: all cores); replicates run side by side; results do not depend on it [-]
};

/// A device's walls and where its stream arrives.
struct Scene {
  std::string walls;               ///< YAML list entries of the walls ("  - {...}\n" each)
  dem::Vec3 release = dem::Vec3::Zero();       ///< centre of the release slab [m]
  dem::Vec3 release_half = dem::Vec3::Zero();  ///< half extents of the release slab [m]
  dem::Vec3 velocity = dem::Vec3::Zero();      ///< release velocity [m/s]
  dem::Vec3 receiving_velocity = dem::Vec3::Zero();  ///< surface velocity of the receiving plane z = 0 [m/s]
  /// Gravity in the scene's frame: an inclined receiving belt keeps the plane z = 0 and tilts gravity by
  /// its incline instead [m/s2].
  dem::Vec3 gravity = dem::Vec3(0, 0, -9.81);
  double max_speed = 10.0;         ///< highest impact speed expected [m/s]
  /// Below this height nothing of the device can add energy to a particle: there, a particle whose
  /// largest possible next impact (its speed relative to the receiving surface and its fall onto it) stays
  /// below its class's breakage threshold is collected [m].
  double collect_below = 1e9;
  /// Below this height a contact-free flight ends on the receiving plane z = 0 with nothing in between, so
  /// it is fast-forwarded there; NaN: collect_below. A scene with walls over the plane's whole landing
  /// region (a bunker's heap) sets 0: no fast-forward [m]
  double free_flight_below = std::numeric_limits<double>::quiet_NaN();
  double fast_forward_below() const { return std::isnan(free_flight_below) ? collect_below : free_flight_below; }
  /// What is still held hold_time after the last feed is retained (collected as it is) whatever its share:
  /// a bunker keeps what lands in it, nothing there is a blockage
  bool retains_all = false;
  std::string description;         ///< one line for the scenario file
};

/// The scene builders, one per transfer device (registered by name; the flowsheet's device names).
using SceneBuilder = std::function<Scene(const plant::TransferSpec&, const DemOptions&, double largest_body)>;
struct SceneEntry {
  std::string device;
  SceneBuilder build;
};
const std::vector<SceneEntry>& scene_builders();
const SceneEntry* find_scene_builder(const std::string& device);

/// One feed class of the scenario: a flowsheet class fed as breakable polyhedra.
struct FeedClass {
  std::size_t cls = 0;             ///< flowsheet class index (coarsest first)
  std::string tmpl;                ///< template name ("<upper mm>_feed")
  int count = 0;                   ///< particles of this class in one replicate [-]
  double body_mass = 0.0;          ///< [kg]
};

/// A replicate's scenario: the file text and what the run needs to feed and collect.
struct TransferScenario {
  std::string yaml;                ///< the scenario file (absolute paths inside)
  Scene scene;
  std::vector<FeedClass> feed;     ///< the fed classes, coarsest first
  double mass_flow = 0.0;          ///< simulated feed rate [kg/s]
};

/// The STL file of an `stl_geometry` device, resolved against the flowsheet.
std::string stl_path(const plant::TransferSpec& x);

/// The DEM material of a flowsheet surface name (steel, conveyor_belt, rubber, sinter_bed); throws
/// std::invalid_argument naming the known ones.
std::string dem_material_of_surface(const std::string& surface, const DemOptions& o);

/// Builds the scenario of replicate `replicate` (seed o.seed + replicate). `calibration` and `pattern_cache`
/// are files for the breakage section (empty: the default force-velocity law, no cache).
TransferScenario make_transfer_scenario(const plant::TransferSpec& spec, const DemOptions& o, int replicate,
                                        double time_step, const std::string& calibration, const std::string& pattern_cache);

}  // namespace st::coupling
