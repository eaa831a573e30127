#include "dem/shape_prep.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/IO/read_points.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/convex_hull_3.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace st::dem {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

Point to_cgal(const Vec3& v) { return Point(v.x(), v.y(), v.z()); }
Vec3 from_cgal(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e.empty() ? e : e.substr(1);
}

/// A CGAL call whose failure (false, or one of CGAL's precondition exceptions) becomes an exception naming it.
template <class F>
auto checked(const char* call, F&& f) {
  try {
    return f();
  } catch (const CGAL::Failure_exception& e) {
    throw std::invalid_argument(fmt::format("{} failed: {}", call, e.what()));
  }
}

/// A closed triangulated Surface_mesh as a TriMesh (vertex indices compacted, orientation kept).
TriMesh to_trimesh(const Mesh& m) {
  TriMesh t;
  std::map<Mesh::Vertex_index, int> index;
  for (Mesh::Vertex_index v : m.vertices()) {
    index[v] = static_cast<int>(t.vertices.size());
    t.vertices.push_back(from_cgal(m.point(v)));
  }
  for (Mesh::Face_index f : m.faces()) {
    std::array<int, 3> tri{};
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (k == 3) throw std::invalid_argument("convex hull: a face with more than three vertices");
      tri[static_cast<std::size_t>(k++)] = index.at(v);
    }
    if (k != 3) throw std::invalid_argument("convex hull: a face with fewer than three vertices");
    t.triangles.push_back(tri);
  }
  return t;
}

/// Exact degeneracy tests of the point set, before the hull (CGAL's hull of a coplanar set is a polygon).
void require_solid(const std::vector<Point>& p) {
  if (p.empty()) throw std::invalid_argument("no points");
  std::size_t i1 = 0;
  while (i1 < p.size() && p[i1] == p[0]) ++i1;
  if (i1 == p.size()) throw std::invalid_argument(fmt::format("too few points: all {} points coincide (4 not coplanar needed)", p.size()));
  std::size_t i2 = 0;
  while (i2 < p.size() && CGAL::collinear(p[0], p[i1], p[i2])) ++i2;
  if (i2 == p.size()) throw std::invalid_argument(fmt::format("the {} points are collinear (a solid needs 4 not coplanar)", p.size()));
  std::size_t i3 = 0;
  while (i3 < p.size() && CGAL::coplanar(p[0], p[i1], p[i2], p[i3])) ++i3;
  if (i3 == p.size())
    throw std::invalid_argument(fmt::format("the {} points are coplanar (a flat scan; a solid needs 4 not coplanar)", p.size()));
}

/// The exact hull of points as a closed, outward, triangulated mesh.
Mesh hull_of(const std::vector<Point>& pts) {
  require_solid(pts);
  Mesh m;
  checked("CGAL::convex_hull_3", [&] {
    CGAL::convex_hull_3(pts.begin(), pts.end(), m);
    return 0;
  });
  if (!CGAL::is_closed(m) || !CGAL::is_triangle_mesh(m))
    throw std::invalid_argument("CGAL::convex_hull_3 returned an open or non-triangular mesh");
  // CGAL orders the hull's vertices and faces by heap addresses (a std::map of handles), so the same points
  // give differently numbered meshes from call to call, and the edge collapse, which breaks ties by index,
  // different simplifications. Renumbered canonically (vertices in lexicographic order, each triangle from
  // its smallest vertex, triangles sorted), the same points give the same mesh and the same simplification.
  const TriMesh t = to_trimesh(m);
  std::vector<int> order(t.vertices.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  auto less = [&](int a, int b) {
    const Vec3 &p = t.vertices[static_cast<std::size_t>(a)], &q = t.vertices[static_cast<std::size_t>(b)];
    return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<int> rank(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) rank[static_cast<std::size_t>(order[i])] = static_cast<int>(i);
  std::vector<std::array<int, 3>> tris;
  for (const auto& tri : t.triangles) {
    std::array<int, 3> r{rank[static_cast<std::size_t>(tri[0])], rank[static_cast<std::size_t>(tri[1])], rank[static_cast<std::size_t>(tri[2])]};
    std::rotate(r.begin(), std::min_element(r.begin(), r.end()), r.end());  // a rotation keeps the orientation
    tris.push_back(r);
  }
  std::sort(tris.begin(), tris.end());
  Mesh c;
  std::vector<Mesh::Vertex_index> vs;
  for (int i : order) vs.push_back(c.add_vertex(to_cgal(t.vertices[static_cast<std::size_t>(i)])));
  for (const auto& r : tris)
    if (c.add_face(vs[static_cast<std::size_t>(r[0])], vs[static_cast<std::size_t>(r[1])], vs[static_cast<std::size_t>(r[2])]) ==
        Mesh::null_face())
      throw std::invalid_argument("CGAL::Surface_mesh::add_face refused a triangle of the hull");
  return c;
}

/// The worst face of a hull in double precision: a degenerate triangle, one with a height below
/// `min_height` radii (a sliver of three nearly collinear points, or a speck: its normal is ill-defined by
/// round-off), or one with a vertex in front of its plane by more than `margin` radii. Returns the
/// triangle's index (the lowest such triangle first), or -1 if there is none.
int worst_face(const TriMesh& m, double min_height, double margin) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : m.vertices) c += v;
  c /= static_cast<double>(m.vertices.size());
  double radius = 0.0;
  for (const Vec3& v : m.vertices) radius = std::max(radius, (v - c).norm());
  int worst = -1;
  double lowest = min_height * radius;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    const Vec3 &a = m.vertices[static_cast<std::size_t>(t[0])], &b = m.vertices[static_cast<std::size_t>(t[1])],
               &d = m.vertices[static_cast<std::size_t>(t[2])];
    const double twice_area = (b - a).cross(d - a).norm();
    const double longest = std::max({(b - a).norm(), (d - b).norm(), (a - d).norm()});
    const double height = longest > 0.0 ? twice_area / longest : 0.0;
    if (height < lowest || !(twice_area > 0.0)) {
      lowest = height;
      worst = static_cast<int>(f);
    }
  }
  if (worst >= 0) return worst;
  // the farthest vertex along each face's normal by hill climbing over the edges from the face's own
  // vertex (on a convex mesh the local maximum is the global one): O(F) instead of O(F V)
  std::vector<std::vector<int>> neighbours(m.vertices.size());
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) neighbours[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])].push_back(t[static_cast<std::size_t>((k + 1) % 3)]);
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    const Vec3 &a = m.vertices[static_cast<std::size_t>(t[0])], &b = m.vertices[static_cast<std::size_t>(t[1])],
               &d = m.vertices[static_cast<std::size_t>(t[2])];
    const Vec3 u = (b - a).cross(d - a).normalized();
    int at = t[0];
    double best = 0.0;
    for (bool moved = true; moved;) {
      moved = false;
      for (int n : neighbours[static_cast<std::size_t>(at)]) {
        const double h = u.dot(m.vertices[static_cast<std::size_t>(n)] - a);
        if (h > best) {
          best = h;
          at = n;
          moved = true;
        }
      }
    }
    if (best > margin * radius) return static_cast<int>(f);
  }
  return -1;
}

/// The hull as the engine needs it: exact (CGAL) and then sound in double precision. A vertex of the exact
/// hull that makes a sliver (within 1e-6 radii of an edge of the others: points projected onto fracture
/// planes, rounded scans) is dropped, the middle vertex of the lowest sliver first (the one with the largest
/// angle, the nearest to the opposite edge), and the rest hulled again, until every triangle is at least
/// 1e-6 radii high and no vertex lies in front of a face plane by more than 1e-10 radii (ConvexPolyhedron
/// accepts 1e-9; a normal's round-off is then about 1e-10, so rotations and scalings keep it sound). The
/// shape changes by less than 1e-6 radii.
TriMesh sound_hull(std::vector<Point> pts) {
  for (int dropped = 0;; ++dropped) {
    TriMesh m = to_trimesh(hull_of(pts));
    const int f = worst_face(m, 1e-6, 1e-10);
    if (f < 0) return m;
    if (dropped > 10000) throw std::invalid_argument("convex hull: no sound hull in double precision (slivers remain)");
    const auto& t = m.triangles[static_cast<std::size_t>(f)];
    int middle = 0;
    double largest = -2.0;  // the largest angle has the smallest cosine
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
      const Vec3 e1 = m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])] - p;
      const Vec3 e2 = m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 2) % 3)])] - p;
      const double l = e1.norm() * e2.norm();
      const double cosine = l > 0.0 ? e1.dot(e2) / l : -1.0;
      if (-cosine > largest) {
        largest = -cosine;
        middle = t[static_cast<std::size_t>(k)];
      }
    }
    const Point drop = to_cgal(m.vertices[static_cast<std::size_t>(middle)]);
    pts.erase(std::remove(pts.begin(), pts.end(), drop), pts.end());
  }
}

/// Face planes (n, d) of a convex mesh: n . x <= d inside.
std::vector<std::pair<Vec3, double>> face_planes(const TriMesh& m) {
  std::vector<std::pair<Vec3, double>> planes;
  for (const auto& t : m.triangles) {
    const Vec3& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Vec3 n = (m.vertices[static_cast<std::size_t>(t[1])] - a).cross(m.vertices[static_cast<std::size_t>(t[2])] - a);
    if (n.norm() > 0.0) planes.emplace_back(n.normalized(), n.normalized().dot(a));
  }
  return planes;
}

/// Extents of a point cloud along the principal axes of its covariance, ascending [m].
Vec3 cloud_extents(const std::vector<Vec3>& pts) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : pts) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& p : pts) {
    const Vec3 b = eig.eigenvectors().transpose() * (p - mean);
    lo = lo.cwiseMin(b);
    hi = hi.cwiseMax(b);
  }
  Vec3 e = hi - lo;
  std::sort(e.data(), e.data() + 3);
  return e;
}

}  // namespace

std::vector<Vec3> read_scan_points(const std::string& path, double scale) {
  if (!std::filesystem::is_regular_file(path)) throw std::invalid_argument(fmt::format("'{}': no such file", path));
  const std::string ext = lower_extension(path);
  std::vector<Vec3> out;
  if (ext == "stl") {
    out = read_stl(path, scale).vertices;
  } else if (ext == "ply" || ext == "off" || ext == "xyz") {
    std::vector<Point> pts;
    const bool ok = checked("CGAL::IO::read_points", [&] { return CGAL::IO::read_points(path, std::back_inserter(pts)); });
    if (!ok) throw std::invalid_argument(fmt::format("'{}': CGAL::IO::read_points could not read it as .{}", path, ext));
    for (const Point& p : pts) out.push_back(scale * from_cgal(p));
  } else if (ext == "obj") {
    std::vector<Point> pts;
    std::vector<std::vector<std::size_t>> polygons;
    const bool ok = checked("CGAL::IO::read_polygon_soup", [&] { return CGAL::IO::read_polygon_soup(path, pts, polygons); });
    if (!ok) throw std::invalid_argument(fmt::format("'{}': CGAL::IO::read_polygon_soup could not read it as .obj", path));
    for (const Point& p : pts) out.push_back(scale * from_cgal(p));
  } else {
    throw std::invalid_argument(fmt::format("'{}': a scan as .stl, .ply, .off, .obj or .xyz (found '.{}')", path, ext));
  }
  if (out.empty()) throw std::invalid_argument(fmt::format("'{}': no points in the file", path));
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!out[i].allFinite()) throw std::invalid_argument(fmt::format("'{}': point {} is not finite", path, i + 1));
  return out;
}

ConvexShape make_convex_shape(const std::vector<Vec3>& points, const ConvexShapeOptions& opt) {
  if (opt.max_faces != 0 && opt.max_faces < 4) throw std::invalid_argument(fmt::format("a face budget of at least 4 (found {})", opt.max_faces));
  std::vector<Point> pts;
  pts.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw std::invalid_argument(fmt::format("point {} is not finite", i + 1));
    pts.push_back(to_cgal(points[i]));
  }
  ConvexShape out;
  ConvexShapeReport& r = out.report;
  r.input_points = points.size();
  // degeneracy within a tolerance first (scans are rounded: exact collinearity is lost by a unit scale),
  // then CGAL's exact tests inside hull_of
  std::vector<Point> distinct = pts;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (distinct.size() < 4)
    throw std::invalid_argument(fmt::format("too few points: {} distinct of {} (a solid needs 4 not coplanar)", distinct.size(), points.size()));
  const Vec3 ext = cloud_extents(points);
  const double ratio = opt.min_thickness_ratio;
  if (!(ext(1) >= ratio * ext(2)))
    throw std::invalid_argument(fmt::format("the {} points are collinear: width {:.3g} m against a length {:.3g} m (ratio {:.2g} < {:.2g})",
                                            points.size(), ext(1), ext(2), ext(1) / ext(2), ratio));
  if (!(ext(0) >= ratio * ext(2)))
    throw std::invalid_argument(fmt::format("the {} points are flat: thickness {:.3g} m against a length {:.3g} m (ratio {:.2g} < {:.2g})",
                                            points.size(), ext(0), ext(2), ext(0) / ext(2), ratio));
  Mesh hull = hull_of(pts);
  TriMesh hull_mesh = to_trimesh(hull);
  r.hull_vertices = hull_mesh.vertices.size();
  r.hull_faces = hull_mesh.triangles.size();
  r.hull_volume = mass_properties(hull_mesh).volume;
  TriMesh result;
  if (opt.max_faces > 0 && static_cast<int>(r.hull_faces) > opt.max_faces) {
    r.simplified = true;
    // a closed triangle mesh has E = 3F/2 edges; collapse until fewer remain, hull the vertices, and tighten
    // the budget if the hull of the collapsed vertices still has too many faces
    std::size_t edges = static_cast<std::size_t>(opt.max_faces) * 3 / 2;
    for (int attempt = 0; attempt < 20; ++attempt) {
      Mesh m = hull;
      namespace SMS = CGAL::Surface_mesh_simplification;
      SMS::Count_stop_predicate<Mesh> stop(edges);
      checked("CGAL::Surface_mesh_simplification::edge_collapse", [&] {
        return SMS::edge_collapse(m, stop, CGAL::parameters::get_cost(SMS::LindstromTurk_cost<Mesh>())
                                               .get_placement(SMS::LindstromTurk_placement<Mesh>()));
      });
      std::vector<Point> kept;
      for (Mesh::Vertex_index v : m.vertices()) kept.push_back(m.point(v));
      result = sound_hull(kept);
      if (static_cast<int>(result.triangles.size()) <= opt.max_faces) break;
      edges = edges * 9 / 10;
    }
    if (static_cast<int>(result.triangles.size()) > opt.max_faces)
      throw std::invalid_argument(fmt::format("the simplification did not reach {} faces (left {})", opt.max_faces, result.triangles.size()));
  } else {
    // the hull's own vertices (its extreme points) suffice: not the whole scan hulled a second time
    std::vector<Point> extreme;
    for (Mesh::Vertex_index v : hull.vertices()) extreme.push_back(hull.point(v));
    result = sound_hull(extreme);
  }
  r.volume = mass_properties(result).volume;
  r.volume_change = r.volume / r.hull_volume - 1.0;
  const auto planes = face_planes(result);
  for (const Vec3& v : hull_mesh.vertices) {
    double s = -1e300;
    for (const auto& [n, d] : planes) s = std::max(s, n.dot(v) - d);
    r.max_deviation = std::max(r.max_deviation, std::abs(s));
  }
  if (std::abs(r.volume_change) > opt.volume_tolerance)
    throw std::invalid_argument(fmt::format("simplifying to {} faces changes the volume by {:+.2f} % (tolerance {:.2f} %): allow more faces",
                                            opt.max_faces, 100 * r.volume_change, 100 * opt.volume_tolerance));
  out.mesh = std::move(result);
  return out;
}

TriMesh convex_hull(const std::vector<Vec3>& points) {
  std::vector<Point> pts;
  pts.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw std::invalid_argument(fmt::format("convex hull: point {} is not finite", i + 1));
    pts.push_back(to_cgal(points[i]));
  }
  try {
    return sound_hull(pts);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("convex hull: ") + e.what());
  }
}

PrincipalFrame principal_frame(const TriMesh& mesh) {
  Quat rot;
  Vec3 offset;
  const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(mesh, &rot, &offset);
  PrincipalFrame f;
  f.volume = p.volume();
  f.equivalent_diameter = std::cbrt(6.0 * f.volume / M_PI);
  f.centroid = offset;
  f.axes = rot.toRotationMatrix();
  f.moments = p.principal_inertia();
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& v : p.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  f.extents = hi - lo;
  f.sorted_extents = f.extents;
  std::sort(f.sorted_extents.data(), f.sorted_extents.data() + 3);
  f.surface_area = surface_area(mesh);
  f.sphericity = std::cbrt(M_PI) * std::pow(6.0 * f.volume, 2.0 / 3.0) / f.surface_area;
  return f;
}

}  // namespace st::dem
