#pragma once
/// Shapes of the DEM: closed triangle meshes, their mass properties from the surface (divergence
/// theorem over signed tetrahedra), convex polyhedra in their principal frame, and the generators the
/// thesis uses: the UV sphere (section 10.1, phi = theta = 18), ellipsoid-like polyhedra from
/// d_min / d_med / d_max (Table 5.1), boxes, the convex hull of a point set, and STL files.
#include <Eigen/Dense>
#include <iosfwd>
#include <random>
#include <string>
#include <vector>

namespace st::dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

/// A uniformly distributed orientation from three raw draws of `rng` (Shoemake's method; portable: no
/// library distribution is involved, so a seed gives the same orientations with any standard library).
Quat random_orientation(std::mt19937& rng);

/// A closed, outward-oriented triangle mesh.
struct TriMesh {
  std::vector<Vec3> vertices;                 ///< [m]
  std::vector<std::array<int, 3>> triangles;  ///< vertex indices, counter-clockwise seen from outside
};

/// Volume, centre of mass and inertia of a solid of unit density enclosed by a mesh.
struct MassProperties {
  double volume = 0.0;              ///< [m3]
  Vec3 centroid = Vec3::Zero();     ///< [m]
  Mat3 inertia = Mat3::Zero();      ///< about the centroid, for density 1 [m5]; times density -> [kg m2]
};

/// Exact for any closed mesh (signed tetrahedra from the origin); throws if the volume is not positive
/// (open or inward-oriented mesh).
MassProperties mass_properties(const TriMesh& mesh);
/// Surface area of a mesh [m2] (the new surface of a breakage pattern, Griffith's energy).
double surface_area(const TriMesh& mesh);

/// A rigid convex polyhedron in its body frame: centroid at the origin, axes along the principal axes
/// of inertia (so the inertia tensor is diagonal).
class ConvexPolyhedron {
 public:
  /// From a closed convex mesh in any frame; `placement` receives the rotation R and translation c with
  /// x_input = R x_body + c, so that a caller can put the body where the input mesh was.
  static ConvexPolyhedron from_mesh(const TriMesh& mesh, Quat* placement_rotation = nullptr, Vec3* placement_offset = nullptr);

  const std::vector<Vec3>& vertices() const { return m_mesh.vertices; }  ///< body frame [m]
  const TriMesh& mesh() const { return m_mesh; }
  const std::vector<Vec3>& face_normals() const { return m_normals; }  ///< one per triangle, outward
  double volume() const { return m_volume; }                            ///< [m3]
  /// Principal moments of inertia for density 1 [m5].
  const Vec3& principal_inertia() const { return m_inertia; }
  double bounding_radius() const { return m_radius; }                   ///< max |vertex| [m]
  /// The mean of the vertices (body frame; not the centroid, which is the origin) [m].
  const Vec3& vertex_mean() const { return m_vertex_mean; }
  /// Radius of the sphere of the same volume [m]: the R of the contact laws for a polyhedron (R*).
  double equivalent_radius() const;
  /// The vertex farthest along `direction` (body frame) and its index.
  int support(const Vec3& direction) const;
  /// Edges as vertex index pairs (each once).
  const std::vector<std::array<int, 2>>& edges() const { return m_edges; }
  /// The vertex of `v` farthest along `d`, where `v` holds this body's vertices in any pose (same order):
  /// for more than 32 vertices a hill climb over the mesh edges from the best of 14 fixed start vertices
  /// (the body's extremes along the axes and the diagonals), else a scan. A vertex no neighbour improves
  /// on is the maximum of a convex body, so this is the scan's answer (up to the choice among vertices
  /// tied to round-off) at a fraction of its cost, and it depends on nothing but `v` and `d`.
  int support_in(const std::vector<Vec3>& v, const Vec3& d) const;
  /// The same climb from vertex `start` (a previous support point of a sequence of queries, as GJK and
  /// EPA make); a negative `start` climbs from the fixed starts.
  int support_in(const std::vector<Vec3>& v, const Vec3& d, int start) const;
  /// The cap of `v` (this body's vertices in any frame, as for support_in) in direction `d`: every vertex
  /// k with d . v[k] >= limit, into `out` (cleared). It is connected on the mesh's edges (a half-space
  /// cuts a convex body's vertex graph into two connected parts), so a walk from `start`, a vertex of the
  /// cap such as the support along d, visits only the cap and its rim: the vertices of a shallow contact
  /// without a scan of all of them.
  void cap(const std::vector<Vec3>& v, const Vec3& d, double limit, int start, std::vector<int>& out) const;
  /// The body's distinct face planes n . x = offset (body frame; coplanar triangles, as the two halves of
  /// a UV sphere's quad, give one plane), as structure of arrays for the narrow phase's depth loops.
  struct Planes {
    std::vector<double> nx, ny, nz;  ///< outward unit normals [-]
    std::vector<double> offset;      ///< n . x of the plane's points [m]
    /// The polar dual's vertices u = n / offset [1/m] (offset > 0: the centroid is inside): a point p is
    /// outside plane k exactly when u_k . p > 1, so the plane p lies farthest beyond maximises a linear
    /// function over the dual polytope, whose edges are the planes that share a mesh edge.
    std::vector<double> ux, uy, uz;
    std::vector<int> adj_start, adj;  ///< planes sharing an edge (CSR): of k, adj[adj_start[k] .. adj_start[k + 1]) [-]
    std::vector<int> of_vertex;       ///< a plane through each vertex [-]
    std::vector<int> vertex_start, vertex_planes;  ///< every plane through each vertex (CSR), ascending [-]
    std::vector<int> plane_triangle;  ///< a mesh triangle of each plane [-]
    std::size_t size() const { return offset.size(); }
    /// A plane k with offset[k] - n_k . p <= 0 (p, body frame, is on or outside it), found by a hill climb
    /// of u . p over the dual's edges from plane `start`; -1 when the climb ends at a maximum without one
    /// (p inside, up to a tie at round-off, which a caller settles by a scan). The distances are computed
    /// as a scan computes them, so the climb changes which plane proves p outside, never the verdict.
    int violated(const Vec3& p, int start) const;
  };
  const Planes& planes() const { return m_planes; }

 private:
  TriMesh m_mesh;
  std::vector<Vec3> m_normals;
  Planes m_planes;
  std::vector<std::array<int, 2>> m_edges;
  std::vector<int> m_adj_start, m_adj;  // vertex neighbours (CSR): of k, m_adj[m_adj_start[k] .. m_adj_start[k + 1])
  std::vector<int> m_climb_starts;      // the 14 start vertices of support_in
  double m_volume = 0.0;
  Vec3 m_inertia = Vec3::Zero();
  double m_radius = 0.0;
  Vec3 m_vertex_mean = Vec3::Zero();
};

/// Index of the point of `v` farthest along `d` (the first of ties); `v` must not be empty.
int farthest_along(const std::vector<Vec3>& v, const Vec3& d);

/// UV sphere of diameter `d` with `n_phi` segments around and `n_theta` rings from pole to pole
/// (ParaView's Sphere source; the thesis uses 18 x 18, section 10.1).
TriMesh uv_sphere(double d, int n_phi = 18, int n_theta = 18);
/// The same grid scaled to an ellipsoid with axes d_min, d_med, d_max (Table 5.1 shapes).
TriMesh ellipsoid(double d_min, double d_med, double d_max, int n_phi = 18, int n_theta = 18);
/// A box with edge lengths a, b, c centred at the origin.
TriMesh box(double a, double b, double c);
/// Exact convex hull of a point set (CGAL convex_hull_3, in dem/shape_prep.cpp): only extreme points are
/// vertices, coplanar facets are triangulated without interior points; a vertex that would make a sliver
/// in double precision (within round-off of an edge or face of the others) is dropped, so the mesh passes
/// ConvexPolyhedron's convexity check. Throws std::invalid_argument if fewer than 4 points are not coplanar.
TriMesh convex_hull(const std::vector<Vec3>& points);

/// Reads an ASCII or binary STL file; `scale` converts its unit to m (e.g. 1e-3 for mm). Vertices
/// shared by triangles are merged (relative tolerance 1e-9 of the bounding box).
TriMesh read_stl(const std::string& path, double scale = 1.0);
/// An STL file as it is: every triangle in file order, also those with a repeated vertex that read_stl
/// drops (dem/mesh_check.hpp tells what is wrong with them); vertices merged as read_stl merges them.
TriMesh read_stl_soup(const std::string& path, double scale = 1.0);
/// Writes a binary STL in m.
void write_stl(const std::string& path, const TriMesh& mesh);
/// The same binary STL into a stream (several files written atomically together).
void write_stl(std::ostream& out, const TriMesh& mesh);

}  // namespace st::dem
