#pragma once
/// Voronoi tessellation of a convex polyhedron into convex fragments (section 2.12, chapter 10): the
/// breakage patterns of the particle-replacement model.
///
/// Each fragment is the Voronoi cell of one seed clipped to the parent: the parent polytope cut by the
/// bisector plane of the seed and every other seed (nearest first, stopping once no farther seed can
/// reach the cell). A cut is exact polygon clipping of the cell's faces plus the cap polygon on the
/// plane; a point created on an edge is interpolated from the edge's end points in a fixed order, so
/// the faces that share the edge get bit-identical vertices and every cell is a closed mesh. The cells
/// tile the parent: their volumes sum to the parent's to round-off (tested to 1e-9 relative over many
/// seeds and shapes).
///
/// Slivers: a cell below `min_volume_fraction` of the mean cell volume is merged by removing its seed
/// and tessellating again (the union of two Voronoi cells is not convex in general; dropping the seed
/// hands its volume to its neighbours and keeps every fragment a convex Voronoi cell).
#include <cstdint>
#include <random>
#include <vector>

#include "dem/geometry.hpp"

namespace st::dem {

/// A convex polytope as a list of planar faces (vertex loops, counter-clockwise seen from outside).
class ConvexCell {
 public:
  /// From a closed convex triangle mesh (coplanar triangles stay separate faces; that is harmless).
  static ConvexCell from_mesh(const TriMesh& mesh);
  /// Keeps the part with n.x <= d (n need not be unit). Returns false if nothing is cut away.
  bool clip(const Vec3& n, double d);
  bool empty() const { return m_faces.empty(); }
  /// Largest distance of a vertex from `p` [m].
  double max_distance(const Vec3& p) const;
  /// A closed triangle mesh (vertices merged, faces fanned).
  TriMesh mesh() const;

 private:
  std::vector<std::vector<Vec3>> m_faces;
  double m_scale = 1.0;  ///< size of the parent, for tolerances [m]
};

/// Seeds uniformly distributed inside a convex mesh (rejection sampling in its bounding box).
std::vector<Vec3> random_seeds_inside(const TriMesh& convex, int count, std::mt19937& rng);

/// The Voronoi cells of `seeds` inside the convex mesh `parent`, one per seed, in seed order (a seed
/// whose cell is empty, e.g. a duplicate, gives an empty mesh).
std::vector<TriMesh> voronoi_cells(const TriMesh& parent, const std::vector<Vec3>& seeds);

/// Options of a breakage pattern.
struct TessellationOptions {
  int seeds = 2;                      ///< number of seeds s (eq. 10.1) [-]
  std::uint32_t seed = 1;             ///< mt19937 seed of the seed points [-]
  double min_volume_fraction = 0.1;   ///< cells below this fraction of the mean cell volume merge [-]
};

/// One fragment of a pattern: its cell mesh in the parent's body frame.
struct Fragment {
  TriMesh mesh;          ///< in the parent's body frame [m]
  double volume = 0.0;   ///< [m3]
  Vec3 centroid = Vec3::Zero();  ///< in the parent's body frame [m]
};

/// Tessellates a convex parent (body frame) into about `options.seeds` fragments; fewer when slivers
/// merged. The same options give the same fragments.
std::vector<Fragment> tessellate(const TriMesh& parent, const TessellationOptions& options);

/// Eq. 10.1: the number of seeds that makes the mean fragment mass the mean particle mass of the
/// target size class, s = round(m_parent / m_fraction), at least 1.
int seeds_for_fraction(double parent_mass, double fraction_mean_mass);

}  // namespace st::dem
