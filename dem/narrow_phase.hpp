#pragma once
/// Narrow phase: from two shapes in their world poses to a contact (overlap, normal, contact point).
///   sphere-sphere      exact;
///   sphere-triangle    closest point on the triangle; a particle touching several triangles of one mesh
///                      keeps one contact per touched point (an edge or vertex shared by triangles that
///                      all reach it counts once, the deepest), so flat and convex meshes never count twice;
///   polyhedron-plane   a smooth maximum depth (SmoothMaxDepth): with the depths d_v of the penetrating
///                      vertices, the overlap is their Gini mean D = (sum d^(p+q) / sum d^q)^(1/p)
///                      (p = 2, q = 32), the law's elastic energy U(D) is the contact potential, so the
///                      normal force is exactly -grad U: F(D) times lambda = sum w_v, w_v = dD/dd_v,
///                      applied at sum w_v x_v / lambda. One vertex gives the law itself; a face of any
///                      number of vertices lying flat gives its depth (lambda = 1) and its centroid, so the
///                      stiffness is the law's, whatever the mesh. Every vertex force starts from zero (no
///                      jumps when vertices enter or leave), a tilted face feels a restoring torque (no
///                      rocking), an elastic impact conserves energy. Rejected on measurement: the
///                      depth-max (the point jumps between the corners of a resting face and pumps energy
///                      into it) and the p-norm (sum d^4)^(1/4) (n vertices at depth d gave n^(1/4) d: a
///                      36 x 36 UV sphere 76 % stiffer than the sphere and 51 % drift of eq. 10.3's slope
///                      over 3-24 m/s; now 2 % and 3 %, examples/contact_convergence).
///   polyhedron-polyhedron  GJK decides exactly whether the two convex bodies overlap; EPA gives the
///                      exact penetration depth D and normal (all face-vertex, vertex-face and edge-edge
///                      axes). A first version used the separating-axis test over face normals only: at
///                      the first touch of two edges it reported the much larger face-axis depth and
///                      injected energy; measured and rejected. A second took EPA's witness point as the
///                      contact point: it jumps between the corners of a face-face contact, and a box
///                      resting on a box rocked for ever (1.9e-2 rad/s); rejected. The contact is now the
///                      smooth maximum depth of EPA's depth and the vertices inside the other body (see
///                      polyhedron_polyhedron): exact translational gradient, a continuous point, no
///                      rocking (1.0e-6 rad/s), and an elastic stack of three boxes keeps its energy to
///                      3.8e-4 over 0.5 s (EPA's point: 1.3e-2).
///   sphere-polyhedron  closest point of the polyhedron's surface to the sphere's centre (or, for a
///                      centre inside, the face of least depth).
///   polyhedron-triangle the same per triangle for the vertices whose projection falls inside it, with
///                      coplanar triangles of one mesh merged into one plane contact. At an open edge of
///                      a surface (a plate's rim, a blade's tip) that test jumps: a vertex behind the
///                      plane counts with its whole depth once its projection enters the triangle
///                      (measured: a turbine blade's tip sweeping into a 50-100 mm body put 95 J into one
///                      contact within 1000 steps and stopped the run). Walls whose thin parts matter
///                      are therefore made of convex solids (Wall::pieces: `thickness` of the blades and
///                      quads walls), each met like a particle (polyhedron_convex_solid).
#include <array>
#include <vector>

#include "dem/geometry.hpp"

namespace st::dem {

/// One contact found by the narrow phase. `normal` points from body j (or the wall) to body i.
struct ContactPoint {
  double overlap = 0.0;        ///< [m]
  Vec3 normal = Vec3::UnitZ(); ///< unit
  Vec3 point = Vec3::Zero();   ///< world contact point [m]
  int feature = 0;             ///< which sub-contact (for history keys): triangle or plane group index
  double stiffness_scale = 1.0;  ///< lambda: the normal force is lambda F(overlap) (polyhedra; 1 otherwise)
};

/// The depth of a polyhedron contact: a smooth maximum of the depths d_v of its penetrating vertices, the
/// Gini mean D = (sum d^(p+q) / sum d^q)^(1/p). It is the depth itself when the vertices tie (a face on a
/// face gives the face's depth, however many vertices it has), tends to the deepest vertex as q grows, and
/// is continuous with a continuous gradient as vertices enter (q > 1). Its weights w_v = dD/dd_v (sum 1 at
/// a tie) distribute the force over the vertices: the force is the exact gradient of the law's energy.
/// Over a fine mesh of a sphere of overlap delta, D tends to ((q + 1) / (p + q + 1))^(1/p) delta.
struct SmoothMaxDepth {
  static constexpr double p = 2.0;   ///< [-]
  static constexpr double q = 32.0;  ///< [-]
  /// D for the depths `d` (those <= 0 ignored), and each one's weight dD/dd_v in `w`; 0 if none is positive.
  static double of(const std::vector<double>& d, std::vector<double>& w);
};

/// Combines penetration depths at projected points (all along one normal) into one contact by the smooth
/// maximum depth; false if none penetrates.
bool combine_vertex_depths(const std::vector<std::pair<Vec3, double>>& hits, const Vec3& normal, ContactPoint& c);

/// Sphere i at `xi`, radius `ri` against sphere j; false if apart.
bool sphere_sphere(const Vec3& xi, double ri, const Vec3& xj, double rj, ContactPoint& c);

/// Closest point on triangle abc to p; `feature` receives 0 (face), 1-3 (edges ab, bc, ca), 4-6 (vertices a, b, c).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int& feature);

/// A sphere against the triangles of a mesh (world vertices); appends contacts.
void sphere_mesh(const Vec3& x, double r, const TriMesh& mesh, const std::vector<Vec3>& normals, std::vector<ContactPoint>& out);

/// Vertices (world) of a polyhedron against the plane n.x = d (n outward from the wall). False if no
/// vertex is below the plane.
bool polyhedron_plane(const std::vector<Vec3>& vertices, const Vec3& n, double d, ContactPoint& c);
/// The same for a particle: the shape `p` in the pose (rotation r, position x); the vertices below the
/// plane are found by a walk over the shape's cap from its lowest vertex, in the body frame.
bool polyhedron_plane(const ConvexPolyhedron& p, const Mat3& r, const Vec3& x, const Vec3& n, double d, ContactPoint& c);

/// A polyhedron (world vertices, bounding radius) against the triangles of a mesh; appends contacts.
void polyhedron_mesh(const std::vector<Vec3>& vertices, double radius, const TriMesh& mesh, const std::vector<Vec3>& normals,
                     std::vector<ContactPoint>& out);
/// The same for a particle: the shape `p` in the pose (rotation r, position x; its bounding radius as the
/// reach). The vertices below each triangle's plane are found by a walk over the shape's cap from its
/// deepest vertex, in the body frame, and only those are moved into the world: a body resting on a belt
/// moves a few of its vertices per step instead of all of them. The contacts are the other overload's for
/// the world vertices x + r v (to round-off: a tie between two deepest vertices may start the walk elsewhere).
void polyhedron_mesh(const ConvexPolyhedron& p, const Mat3& r, const Vec3& x, const TriMesh& mesh, const std::vector<Vec3>& normals,
                     std::vector<ContactPoint>& out);

/// True if the convex hulls of two point sets intersect (GJK on the Minkowski difference).
bool gjk_intersect(const std::vector<Vec3>& a, const std::vector<Vec3>& b);

/// Polyhedron i (world vertices and face normals, triangles) against polyhedron j. The normal of the
/// contact points from j to i. With the shapes the vertices belong to, GJK and EPA find support points by
/// hill climbing (ConvexPolyhedron::support_in) instead of scanning every vertex.
bool polyhedron_polyhedron(const std::vector<Vec3>& vi, const TriMesh& mi, const std::vector<Vec3>& ni,
                           const std::vector<Vec3>& vj, const TriMesh& mj, const std::vector<Vec3>& nj, ContactPoint& c,
                           const ConvexPolyhedron* shape_i = nullptr, const ConvexPolyhedron* shape_j = nullptr);
/// What a pair of particles carries from one step to the next (System keeps one per pair, across pair-list
/// rebuilds, and checkpoints it).
struct PairWarmStart {
  /// The direction that last proved the pair apart (zero: none) [-].
  Vec3 separating = Vec3::Zero();
  /// The vertex (body-frame index) where each body's first support climb starts: the last support point
  /// of the previous step (-1: the shape's own starts) [-]. A climb on a convex body ends at the farthest
  /// vertex wherever it starts, so the start saves the walk across the body without changing the vertex
  /// (up to a tie of two vertices whose heights are equal to round-off).
  int support_i = -1, support_j = -1;
  /// The tetrahedron of the Minkowski difference that last enclosed the origin, as its four pairs of
  /// support vertices (i's, j's; -1: none) [-]. While it still encloses the origin in the new poses, the
  /// bodies intersect and EPA starts from it: GJK (about ten support pairs per resting contact, most of a
  /// dense bed's time) is skipped.
  std::array<int, 8> tetrahedron{-1, -1, -1, -1, -1, -1, -1, -1};
};

/// The same for two particles: the shapes `pi`, `pj` in the poses (rotation, position) ri, xi and rj, xj.
/// Vertices and faces are read in the body frames (support queries turn into them), so a particle's
/// vertices and normals need no transformation each step and the shape's few kB serve every particle.
/// `warm` (optional, kept per pair from step to step): if its separating direction still separates the
/// bodies, there is no contact, found with one support point per body instead of a GJK run; otherwise GJK
/// runs from its fixed start direction. Support climbs start at its vertices. On return it holds the new
/// separating direction (zero when the bodies touch) and the last support vertices.
bool polyhedron_polyhedron(const ConvexPolyhedron& pi, const Mat3& ri, const Vec3& xi, const ConvexPolyhedron& pj, const Mat3& rj,
                           const Vec3& xj, ContactPoint& c, PairWarmStart* warm = nullptr);

/// A particle (as in the overload above) against a convex solid given in the world frame: its vertices,
/// outward triangles and their normals (a convex piece of a wall, Wall::pieces). The normal points from
/// the solid to the particle. The same contact as between two particles (EPA's depth and the smooth
/// maximum over the vertices inside the other body): an edge of the solid pressing into the particle
/// starts from zero depth, where a surface mesh's vertex test would jump to the depth behind its plane.
bool polyhedron_convex_solid(const ConvexPolyhedron& pi, const Mat3& ri, const Vec3& xi, const std::vector<Vec3>& vj, const TriMesh& mj,
                             const std::vector<Vec3>& nj, ContactPoint& c);

/// Sphere (centre, radius) against a polyhedron (world vertices, triangles, face normals); the normal
/// points from the polyhedron to the sphere.
bool sphere_polyhedron(const Vec3& x, double r, const std::vector<Vec3>& v, const TriMesh& m, const std::vector<Vec3>& n,
                       ContactPoint& c);

}  // namespace st::dem
