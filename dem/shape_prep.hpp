#pragma once
/// Particle shapes from scans, prepared with CGAL (exact predicates): the convex hull of a point cloud
/// with coplanar and collinear points dropped, simplified to a triangle budget, checked for degeneracy.
/// This is geometry preparation, done once per template; the DEM's hot loop never calls CGAL.
///
///     auto pts = dem::read_scan_points("scan_07.ply", 1e-3);          // file in mm
///     dem::ConvexShape s = dem::make_convex_shape(pts, {.max_faces = 200});
///     dem::write_stl("shape_07.stl", s.mesh);
#include <cstddef>
#include <string>
#include <vector>

#include "dem/geometry.hpp"

namespace st::dem {

/// The points of a scan file, times `scale` (the file unit in m): STL (ASCII or binary), PLY, OFF and OBJ
/// (their vertices; faces are not needed for a hull) or XYZ (one "x y z" per line, '#' comments).
/// Throws std::invalid_argument naming the file and the reader that failed.
std::vector<Vec3> read_scan_points(const std::string& path, double scale = 1.0);

/// What `make_convex_shape` may do.
struct ConvexShapeOptions {
  int max_faces = 0;                  ///< triangle budget of the result; 0 keeps the hull as it is [-]
  double volume_tolerance = 0.03;     ///< largest |V_result / V_hull - 1| the simplification may cause [-]
  double min_thickness_ratio = 1e-4;  ///< thinnest (middle) / longest principal extent of the points below which they count as flat (collinear) [-]
};

/// What happened on the way from the points to the shape.
struct ConvexShapeReport {
  std::size_t input_points = 0;   ///< points read [-]
  std::size_t hull_vertices = 0;  ///< extreme points of the exact hull [-]
  std::size_t hull_faces = 0;     ///< its triangles (coplanar facets triangulated without interior points) [-]
  double hull_volume = 0.0;       ///< [m3]
  double volume = 0.0;            ///< of the result [m3]
  double volume_change = 0.0;     ///< V_result / V_hull - 1 [-]
  double max_deviation = 0.0;     ///< largest distance of a hull vertex from the result's surface [m]
  bool simplified = false;        ///< the face budget was below the hull's faces [-]
};

struct ConvexShape {
  TriMesh mesh;  ///< closed, convex, outward, at the input's position [m]
  ConvexShapeReport report;
};

/// Convex hull of `points` (CGAL convex_hull_3, exact predicates), then, if it has more than
/// `max_faces` triangles, an edge-collapse simplification (CGAL Surface_mesh_simplification, Lindstrom-Turk
/// cost and placement, which preserve volume) followed by the hull of the simplified vertices, so the
/// result is convex and has at most `max_faces` triangles. Throws std::invalid_argument for too few
/// distinct points, collinear, coplanar or flat (see min_thickness_ratio) point sets, non-finite
/// coordinates, and a simplification that changes the volume beyond `volume_tolerance`.
ConvexShape make_convex_shape(const std::vector<Vec3>& points, const ConvexShapeOptions& options = {});

/// Extents and frame of a shape as Table 5.1 measures particles: d_min <= d_med <= d_max along the
/// principal axes of inertia.
struct PrincipalFrame {
  double volume = 0.0;                      ///< [m3]
  double equivalent_diameter = 0.0;         ///< of the sphere of equal volume [m]
  Vec3 centroid = Vec3::Zero();             ///< in the input frame [m]
  Mat3 axes = Mat3::Identity();             ///< columns: principal axes in the input frame (smallest moment first) [-]
  Vec3 moments = Vec3::Zero();              ///< principal moments for density 1 [m5]
  Vec3 extents = Vec3::Zero();              ///< along the axes (the first, of the smallest moment, is the longest) [m]
  Vec3 sorted_extents = Vec3::Zero();       ///< d_min, d_med, d_max [m]
  double surface_area = 0.0;                ///< [m2]
  double sphericity = 0.0;                  ///< pi^(1/3) (6 V)^(2/3) / A (1 for a sphere) [-]
};
PrincipalFrame principal_frame(const TriMesh& convex_mesh);

}  // namespace st::dem
