#pragma once
/// Checks of wall meshes as they come from CAD (STL), with CGAL's polygon mesh processing where geometry
/// must be exact: degenerate and duplicate triangles, edges of more than two triangles, neighbours of
/// opposite orientation (a one-sided wall would push particles the wrong way there), holes, and
/// triangles that cut each other. Every defect names its triangles by their index in the file (from 1).
/// A repair removes degenerate and duplicate triangles and turns the triangles of each connected part to
/// the orientation most of them have; edges of more than two triangles and intersections are not repaired.
///
///     dem::TriMesh soup = dem::read_stl_soup("chute.stl", 1e-3);
///     dem::MeshCheck c = dem::check_mesh(soup);
///     if (!c.ok(false)) std::cerr << c.describe();
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "dem/geometry.hpp"

namespace st::dem {

/// The defects of a triangle soup; triangle indices count from 0 in file order.
struct MeshCheck {
  std::size_t triangles = 0;                                       ///< in the soup [-]
  std::vector<std::size_t> degenerate;                             ///< zero area: a repeated or three collinear vertices (exact) [-]
  std::vector<std::pair<std::size_t, std::size_t>> duplicates;     ///< (earlier, later): the same three vertices [-]
  std::vector<std::pair<std::size_t, std::size_t>> non_manifold;   ///< an edge's first two triangles, for edges of more than two [-]
  std::vector<std::pair<std::size_t, std::size_t>> misoriented;    ///< neighbours that run through their shared edge the same way [-]
  std::vector<std::pair<std::size_t, std::size_t>> intersecting;   ///< pairs that cut each other (CGAL self_intersections) [-]
  std::size_t border_edges = 0;                                    ///< edges of one triangle only [-]
  std::size_t holes = 0;                                           ///< closed loops of border edges [-]
  std::vector<std::size_t> hole_faces;                             ///< one triangle at each hole [-]
  bool intersections_checked = false;                              ///< false when the soup could not be made a mesh for the test

  /// No defect; with `closed`, no hole either (an open plate or chute has a border and is fine).
  bool ok(bool closed) const;
  /// One line per kind of defect, at most `max_items` triangles named per line.
  std::string describe(bool closed, std::size_t max_items = 8) const;
};

MeshCheck check_mesh(const TriMesh& soup);

/// A repaired soup and what was done, one sentence per action.
struct MeshRepair {
  TriMesh mesh;
  std::vector<std::string> actions;
};

/// Removes degenerate and duplicate triangles and orients each connected part (edge-adjacent triangles)
/// consistently, keeping the orientation of the majority of its triangles. Throws std::invalid_argument
/// if edges of more than two triangles or intersections remain (they need the CAD model fixed).
MeshRepair repair_mesh(const TriMesh& soup);

}  // namespace st::dem
