#pragma once
/// Walls built from code, and the registry that reads them from a scenario's YAML (`walls: [...]`).
/// Every builder returns the triangle mesh in the world frame, its triangles facing the particles;
/// `System::mesh_wall` or `System::plane` makes the wall, a motion builder sets how it moves:
///
///     dem::Wall chute = dem::System::mesh_wall("chute", steel, dem::chute_baffle_mesh({.baffle_bottom = {0.3, 0, 0.2},
///                                                                                     .width = 0.6}));
///     dem::Wall belt = dem::System::plane("belt", rubber, dem::Vec3::Zero(), dem::Vec3::UnitZ());
///     belt.motion = dem::conveyor_motion({-1.5, 0, 0});
#include <string>
#include <vector>

#include "core/registry.hpp"
#include "dem/system.hpp"

namespace st::dem {

/// Two triangles a-b-c and a-c-d; the corners counter-clockwise seen from the particles [m].
TriMesh quad_mesh(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
/// Appends `mesh` to `to` (vertex indices shifted).
void append_mesh(TriMesh& to, const TriMesh& mesh);
/// A finite horizontal rectangle facing up, centred at `centre` [m], `length_x` by `length_y` [m].
TriMesh plate_mesh(const Vec3& centre, double length_x, double length_y);
/// The inside of an axis-aligned box (a container) from `lo` to `hi` [m], with or without a lid.
TriMesh container_mesh(const Vec3& lo, const Vec3& hi, bool open_top = true);
/// The inside of a vertical cylinder (the angle-of-repose tube, section 7.3): bottom centre [m],
/// inner diameter and height [m], facets around.
TriMesh cylinder_mesh(const Vec3& centre, double diameter, double height, int segments = 48);

/// A three-roll troughed belt along +x: flat middle and two inclined wings, facing up.
struct TroughBelt {
  Vec3 start = Vec3::Zero();   ///< centre of the belt's tail end [m]
  double length = 1.0;         ///< along +x [m]
  double width = 0.4;          ///< belt width laid flat [m]
  double trough_angle = 0.5235987755982988;  ///< wing inclination [rad] (30 deg)
  double middle_share = 0.38;  ///< share of the width lying flat [-]
};
TriMesh trough_belt_mesh(const TroughBelt& belt);

/// A transfer chute (Figure 7.3b): a vertical baffle plate facing -x and a chute plate below it sloping
/// down towards -x.
struct ChuteBaffle {
  Vec3 baffle_bottom = Vec3::Zero();  ///< centre of the baffle's lower edge [m]
  double width = 0.6;                 ///< along y [m]
  double baffle_height = 0.4;         ///< [m]
  double chute_length = 0.6;          ///< chute plate length [m]
  double chute_angle = 0.7853981633974483;  ///< chute inclination below horizontal [rad] (45 deg)
};
TriMesh chute_baffle_mesh(const ChuteBaffle& chute);

/// A cross-flow turbine rotor about the y axis: curved blades between two radii (chapter 12), both faces
/// of every blade.
struct Blades {
  Vec3 centre = Vec3::Zero();   ///< centre of the rotor axis [m]
  int count = 8;                ///< blades [-]
  double inner_diameter = 0.2;  ///< [m]
  double outer_diameter = 0.6;  ///< [m]
  double width = 0.6;           ///< rotor width along y [m]
  double curvature = 0.5235987755982988;  ///< angle a blade turns from inner to outer edge [rad] (30 deg)
  int segments = 4;             ///< flat segments per blade [-]
  double thickness = 0.0;       ///< blade thickness [m]; 0: both faces of a surface at the blade's middle
};
TriMesh blades_mesh(const Blades& blades);
/// The blades as convex solids, one per segment, `thickness` about the blade's middle surface (> 0).
std::vector<TriMesh> blades_solids(const Blades& blades);
/// The convex solid between a planar quadrilateral a-b-c-d (counter-clockwise seen from the front) moved
/// `front` along its normal and `back` against it [m]; outward triangles. Throws std::invalid_argument for a
/// quadrilateral that is not planar and convex.
TriMesh slab_mesh(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double front, double back);

/// Motions (WallMotion::offset_at and velocity_at_time define them).
WallMotion conveyor_motion(const Vec3& surface_velocity);            ///< [m/s]; the mesh stays (section 10.5)
WallMotion translation_motion(const Vec3& velocity);                 ///< [m/s]
WallMotion rotation_motion(const Vec3& axis_point, const Vec3& axis, double omega);  ///< [m], unit, [rad/s]
WallMotion oscillation_motion(const Vec3& amplitude, double omega);  ///< a sin(omega t): [m], [rad/s]
WallMotion path_motion(std::vector<Vec3> waypoints, double speed);  ///< closed loop of offsets [m], [m/s]

/// A wall read from YAML (the registry's product; name, material and motion are set by the scenario).
class WallBuilder {
 public:
  virtual ~WallBuilder() = default;
  virtual Wall wall() const = 0;
};
/// The registered wall types; the extra argument is the scenario file (relative paths).
using WallRegistry = core::Registry<WallBuilder, const std::string&>;
const WallRegistry& wall_types();
/// The `motion:` map of a wall.
const core::Schema& motion_schema();
/// Reads a wall's `motion:` map (absent: fixed), errors located at its keys.
WallMotion read_motion(const core::ConfigNode& motion);

}  // namespace st::dem
