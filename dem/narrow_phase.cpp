#include "dem/narrow_phase.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace st::dem {

bool sphere_sphere(const Vec3& xi, double ri, const Vec3& xj, double rj, ContactPoint& c) {
  const Vec3 d = xi - xj;
  const double dist = d.norm();
  const double overlap = ri + rj - dist;
  if (overlap <= 0.0) return false;
  c.overlap = overlap;
  c.normal = dist > 0.0 ? Vec3(d / dist) : Vec3::UnitZ();
  c.point = xj + (rj - 0.5 * overlap) * c.normal;
  c.feature = 0;
  return true;
}

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int& feature) {
  // Ericson, Real-Time Collision Detection, 5.1.5 (Voronoi regions of the triangle)
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    feature = 4;
    return a;
  }
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) {
    feature = 5;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    feature = 1;
    return a + d1 / (d1 - d3) * ab;
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) {
    feature = 6;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    feature = 3;
    return a + d2 / (d2 - d6) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    feature = 2;
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  feature = 0;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

void sphere_mesh(const Vec3& x, double r, const TriMesh& mesh, const std::vector<Vec3>& normals, std::vector<ContactPoint>& out) {
  const std::size_t first = out.size();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 &a = mesh.vertices[static_cast<std::size_t>(tri[0])], &b = mesh.vertices[static_cast<std::size_t>(tri[1])],
               &c = mesh.vertices[static_cast<std::size_t>(tri[2])];
    // the sphere's centre must be on the outer side of the triangle (one-sided walls)
    if (normals[t].dot(x - a) < 0.0) continue;
    int feature = 0;
    const Vec3 q = closest_point_on_triangle(x, a, b, c, feature);
    const Vec3 d = x - q;
    const double dist = d.norm();
    if (dist >= r || dist <= 0.0) continue;
    ContactPoint cp;
    cp.overlap = r - dist;
    cp.normal = d / dist;
    cp.point = q;
    cp.feature = static_cast<int>(t);
    out.push_back(cp);
  }
  // one contact per touched point: triangles sharing the closest point (edges, vertices) count once
  std::sort(out.begin() + static_cast<long>(first), out.end(),
            [](const ContactPoint& p, const ContactPoint& q) { return p.overlap > q.overlap; });
  // and coplanar triangles are one plane (a flat plate of two triangles): the deepest of their contacts
  // stands for all, an edge between them is an edge of the mesh, not of the wall
  const auto coplanar = [&](int s, int t) {
    const Vec3 &ns = normals[static_cast<std::size_t>(s)], &nt = normals[static_cast<std::size_t>(t)];
    const Vec3& as = mesh.vertices[static_cast<std::size_t>(mesh.triangles[static_cast<std::size_t>(s)][0])];
    const Vec3& at = mesh.vertices[static_cast<std::size_t>(mesh.triangles[static_cast<std::size_t>(t)][0])];
    return ns.dot(nt) > 1.0 - 1e-9 && std::abs(ns.dot(as) - nt.dot(at)) <= 1e-9 * r;
  };
  std::vector<ContactPoint> kept;
  for (std::size_t k = first; k < out.size(); ++k) {
    bool dup = false;
    for (const auto& c : kept)
      if ((c.point - out[k].point).norm() <= 1e-9 * r + 1e-12 || (c.normal - out[k].normal).norm() < 1e-9 ||
          coplanar(c.feature, out[k].feature))
        dup = true;
    if (!dup) kept.push_back(out[k]);
  }
  out.resize(first);
  out.insert(out.end(), kept.begin(), kept.end());
}

double SmoothMaxDepth::of(const std::vector<double>& d, std::vector<double>& w) {
  static_assert(p == 2.0, "x^p is computed as x * x");
  w.assign(d.size(), 0.0);
  double deepest = 0.0;
  for (double x : d) deepest = std::max(deepest, x);
  if (!(deepest > 0.0)) return 0.0;
  // with r = d / d_max (no overflow): A = sum r^(p+q), B = sum r^q, D = d_max (A / B)^(1/p),
  // dD/dd_v = D / (p d_max) ((p + q) r_v^(p+q-1) / A - q r_v^(q-1) / B); one pow per vertex (r^(q-1),
  // kept in w until the weights are known), the rest by products
  double A = 0.0, B = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k)
    if (d[k] > 0.0) {
      const double r = d[k] / deepest, rq1 = std::pow(r, q - 1.0), rq = rq1 * r;
      w[k] = rq1;
      A += rq * r * r;
      B += rq;
    }
  const double D = deepest * std::sqrt(A / B);
  const double scale = D / (p * deepest);
  for (std::size_t k = 0; k < d.size(); ++k)
    if (d[k] > 0.0) {
      const double r = d[k] / deepest, rq1 = w[k];
      w[k] = scale * ((p + q) * rq1 * r * r / A - q * rq1 / B);
    }
  return D;
}

bool combine_vertex_depths(const std::vector<std::pair<Vec3, double>>& hits, const Vec3& n, ContactPoint& c) {
  thread_local std::vector<double> d, w;  // the contact kernel: no allocation per contact and step
  d.clear();
  for (const auto& h : hits) d.push_back(h.second);
  const double depth = SmoothMaxDepth::of(d, w);
  if (!(depth > 0.0)) return false;
  double lambda = 0.0;
  Vec3 point = Vec3::Zero();
  for (std::size_t k = 0; k < hits.size(); ++k) {
    lambda += w[k];
    point += w[k] * hits[k].first;
  }
  c.overlap = depth;
  c.normal = n;
  c.point = point / lambda;
  c.stiffness_scale = lambda;
  c.feature = 0;
  return true;
}

bool polyhedron_plane(const std::vector<Vec3>& v, const Vec3& n, double d, ContactPoint& c) {
  std::vector<std::pair<Vec3, double>> hits;
  for (const Vec3& p : v) {
    const double depth = d - n.dot(p);
    if (depth > 0.0) hits.emplace_back(p + depth * n, depth);  // projected onto the plane
  }
  return combine_vertex_depths(hits, n, c);
}

bool polyhedron_plane(const ConvexPolyhedron& p, const Mat3& r, const Vec3& x, const Vec3& n, double d, ContactPoint& c) {
  // depth of vertex v: d - n . (x + r v) = (d - n . x) - (r^T n) . v; the cap beyond the plane in -r^T n
  const Vec3 down = -(r.transpose() * n);
  const double above = n.dot(x) - d;  // the centre's height over the plane [m]
  thread_local std::vector<int> below;
  thread_local std::vector<std::pair<Vec3, double>> hits;
  hits.clear();
  const std::vector<Vec3>& v = p.vertices();
  p.cap(v, down, above, p.support_in(v, down), below);
  std::sort(below.begin(), below.end());  // the sums in vertex order, as the world-vertex overload makes them
  for (int k : below) {
    const double depth = down.dot(v[static_cast<std::size_t>(k)]) - above;
    if (depth > 0.0) hits.emplace_back(Vec3(x + r * v[static_cast<std::size_t>(k)]) + depth * n, depth);  // projected onto the plane
  }
  return combine_vertex_depths(hits, n, c);
}

namespace {

/// The contacts of a polyhedron with the triangles of a mesh, given how to reach its vertices:
/// `pierce(n, a, visit)` calls visit(p) for every world vertex p with -n . (p - a) > 0 (below triangle
/// (n, a)'s plane) in vertex order (it may offer more: each is tested), and `gjk(tri, cp)` is the
/// polyhedron against the triangle's three world points (GJK + EPA).
template <class Pierce, class Gjk>
void mesh_contacts(const Vec3& centre, double radius, const TriMesh& mesh, const std::vector<Vec3>& normals, Pierce&& pierce, Gjk&& gjk_triangle,
                   std::vector<ContactPoint>& out) {
  struct Group {
    Vec3 n;
    double d;
    double deepest = 0.0;
    int feature = 0;
    std::vector<std::pair<Vec3, double>> hits;  // projected point, depth
  };
  std::vector<Group> groups;
  std::vector<std::size_t> no_vertex;  // triangles within reach that no vertex of the polyhedron pierces
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 &a = mesh.vertices[static_cast<std::size_t>(tri[0])], &b = mesh.vertices[static_cast<std::size_t>(tri[1])],
               &c = mesh.vertices[static_cast<std::size_t>(tri[2])];
    const Vec3& n = normals[t];
    const double dist_centre = n.dot(centre - a);
    if (dist_centre < 0.0 || dist_centre > radius) continue;  // behind the wall or out of reach
    const std::size_t hits_before = [&] {
      std::size_t h = 0;
      for (const auto& g : groups) h += g.hits.size();
      return h;
    }();
    pierce(n, a, [&](const Vec3& p) {
      const double depth = -n.dot(p - a);
      if (depth <= 0.0 || depth > radius) return;
      const Vec3 q = p + depth * n;
      // inside the triangle (barycentric, small tolerance)
      const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
      const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
      const double den = d00 * d11 - d01 * d01;
      const double bv = (d11 * d20 - d01 * d21) / den, bw = (d00 * d21 - d01 * d20) / den, bu = 1.0 - bv - bw;
      const double eps = -1e-9;
      if (bu < eps || bv < eps || bw < eps) return;
      const double plane_d = n.dot(a);
      Group* g = nullptr;
      for (auto& gr : groups)
        if (gr.n.dot(n) > 1.0 - 1e-9 && std::abs(gr.d - plane_d) <= 1e-9 * radius) g = &gr;
      if (!g) {
        groups.push_back(Group{n, plane_d, 0.0, static_cast<int>(t), {}});
        g = &groups.back();
      }
      bool seen = false;
      for (const auto& h : g->hits)
        if ((h.first - q).norm() <= 1e-12 * radius) seen = true;  // a vertex on a shared edge counts once
      if (!seen) g->hits.emplace_back(q, depth);
      g->deepest = std::max(g->deepest, depth);
    });
    std::size_t hits_after = 0;
    for (const auto& g : groups) hits_after += g.hits.size();
    if (hits_after == hits_before) {
      int feature = 0;
      if ((closest_point_on_triangle(centre, a, b, c, feature) - centre).norm() < radius) no_vertex.push_back(t);
    }
  }
  const std::size_t first = out.size();
  for (const auto& g : groups) {
    ContactPoint cp;
    if (combine_vertex_depths(g.hits, g.n, cp)) {
      cp.feature = g.feature;
      out.push_back(cp);
    }
  }
  // an edge or a corner of the mesh pressing into a face or an edge of the polyhedron: GJK + EPA against
  // the triangle, once per distinct normal
  for (std::size_t t : no_vertex) {
    const auto& tri = mesh.triangles[t];
    // a triangle coplanar with a plane that already carries vertex hits: its edges inside that plane are
    // edges of the mesh, not of the wall (a flat plate of two triangles), and the plane's contact holds the
    // whole patch; an EPA contact against the triangle alone would add a second, slanted one (measured: a
    // 36 x 36 body over the diagonal of a plate 68 % stiffer, or softer where it replaced the patch)
    bool coplanar = false;
    for (const auto& g : groups)
      coplanar |= g.n.dot(normals[t]) > 1.0 - 1e-9 &&
                  std::abs(g.d - normals[t].dot(mesh.vertices[static_cast<std::size_t>(tri[0])])) <= 1e-9 * radius;
    if (coplanar) continue;
    const std::vector<Vec3> tv = {mesh.vertices[static_cast<std::size_t>(tri[0])], mesh.vertices[static_cast<std::size_t>(tri[1])],
                                  mesh.vertices[static_cast<std::size_t>(tri[2])]};
    ContactPoint cp;
    if (!gjk_triangle(tv, cp)) continue;
    bool dup = false;
    // triangles sharing the pressing edge give the same normal: one contact (the deepest)
    for (std::size_t k = first; k < out.size(); ++k)
      if (out[k].normal.dot(cp.normal) > 1.0 - 1e-6) {
        dup = true;
        if (cp.overlap > out[k].overlap) out[k] = cp;
      }
    for (const auto& g : groups)
      if (g.n.dot(cp.normal) > 1.0 - 1e-6) dup = true;  // a face contact on that plane already carries it
    if (dup) continue;
    cp.feature = static_cast<int>(t);
    out.push_back(cp);
  }
}

}  // namespace

void polyhedron_mesh(const std::vector<Vec3>& v, double radius, const TriMesh& mesh, const std::vector<Vec3>& normals,
                     std::vector<ContactPoint>& out) {
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : v) centre += p;
  centre /= static_cast<double>(v.size());
  mesh_contacts(
      centre, radius, mesh, normals,
      [&](const Vec3&, const Vec3&, auto&& visit) {
        for (const Vec3& p : v) visit(p);
      },
      [&](const std::vector<Vec3>& tv, ContactPoint& cp) { return polyhedron_polyhedron(v, TriMesh{}, {}, tv, TriMesh{}, {}, cp); }, out);
}

namespace {

/// A convex point set for GJK and EPA: world vertices, and the shape they belong to when there is one
/// (its hill-climbing support, ConvexPolyhedron::support_in), else a scan.
/// `last` is the support vertex of the previous query of the same GJK/EPA call, where the next climb
/// starts (directions of successive queries are close): the result depends on nothing but the call.
struct Body {
  const std::vector<Vec3>& v;
  const ConvexPolyhedron* shape = nullptr;
  /// A particle's pose (world = r v + x): `v` are then its body-frame vertices, shared by every particle
  /// of the shape (a few kB that stay in cache), and the queries turn into the body frame; null: `v` are
  /// world points.
  const Mat3* r = nullptr;
  const Vec3* x = nullptr;
  mutable int last = -1;
  /// Vertex k in the world frame (for a particle exactly as System computes its world vertices).
  Vec3 point(std::size_t k) const { return r ? Vec3(*x + *r * v[k]) : v[k]; }
};

std::size_t support_index(const Body& body, const Vec3& d) {
  if (body.shape) {
    body.last = body.shape->support_in(body.v, body.r ? Vec3(body.r->transpose() * d) : d, body.last);
    return static_cast<std::size_t>(body.last);
  }
  return static_cast<std::size_t>(farthest_along(body.v, d));
}

/// A vertex of the Minkowski difference A - B with the support points it came from.
struct MVertex {
  Vec3 p, a, b;
  int ia = -1, ib = -1;  // the support vertices' indices
};

/// The vertex of A - B made of vertex ia of A and ib of B in their current poses.
MVertex minkowski_vertex(const Body& a, const Body& b, std::size_t ia, std::size_t ib) {
  const Vec3 pa = a.point(ia), pb = b.point(ib);
  return MVertex{pa - pb, pa, pb, static_cast<int>(ia), static_cast<int>(ib)};
}

MVertex support(const Body& a, const Body& b, const Vec3& d) { return minkowski_vertex(a, b, support_index(a, d), support_index(b, -d)); }

/// True if the tetrahedron s[0..3] strictly encloses the origin (each face has the origin on the side of
/// the opposite vertex, none degenerate).
bool encloses_origin(const std::vector<MVertex>& s) {
  static const int faces[4][4] = {{0, 1, 2, 3}, {0, 3, 1, 2}, {0, 2, 3, 1}, {1, 3, 2, 0}};
  for (const auto& f : faces) {
    const Vec3& p0 = s[static_cast<std::size_t>(f[0])].p;
    const Vec3 n = (s[static_cast<std::size_t>(f[1])].p - p0).cross(s[static_cast<std::size_t>(f[2])].p - p0);
    const double opposite = n.dot(s[static_cast<std::size_t>(f[3])].p - p0), origin = -n.dot(p0);
    if (!(opposite * origin > 0.0)) return false;
  }
  return true;
}

/// Reduces the simplex (newest last) to the feature nearest the origin, sets the new search direction;
/// true if the tetrahedron encloses the origin.
bool do_simplex(std::vector<MVertex>& s, Vec3& d) {
  const Vec3 a = s.back().p;
  const Vec3 ao = -a;
  if (s.size() == 2) {
    const Vec3 ab = s[0].p - a;
    if (ab.dot(ao) > 0.0) {
      d = ab.cross(ao).cross(ab);
      if (d.squaredNorm() < 1e-300) d = ab.unitOrthogonal();
    } else {
      s = {s.back()};
      d = ao;
    }
    return false;
  }
  if (s.size() == 3) {
    const MVertex va = s[2], vb = s[1], vc = s[0];
    const Vec3 ab = vb.p - a, ac = vc.p - a, abc = ab.cross(ac);
    if (abc.cross(ac).dot(ao) > 0.0) {
      if (ac.dot(ao) > 0.0) {
        s = {vc, va};
        d = ac.cross(ao).cross(ac);
      } else {
        s = {vb, va};
        return do_simplex(s, d);
      }
    } else if (ab.cross(abc).dot(ao) > 0.0) {
      s = {vb, va};
      return do_simplex(s, d);
    } else if (abc.dot(ao) > 0.0) {
      d = abc;
    } else {
      s = {vb, vc, va};
      d = -abc;
    }
    return false;
  }
  const MVertex va = s[3], vb = s[2], vc = s[1], vd = s[0];
  const Vec3 ab = vb.p - a, ac = vc.p - a, ad = vd.p - a;
  auto out = [&](Vec3 n, const Vec3& opposite) { return n.dot(opposite - a) > 0.0 ? Vec3(-n) : n; };
  const Vec3 n_abc = out(ab.cross(ac), vd.p), n_acd = out(ac.cross(ad), vb.p), n_adb = out(ad.cross(ab), vc.p);
  if (n_abc.dot(ao) > 0.0) {
    s = {vc, vb, va};
    return do_simplex(s, d);
  }
  if (n_acd.dot(ao) > 0.0) {
    s = {vd, vc, va};
    return do_simplex(s, d);
  }
  if (n_adb.dot(ao) > 0.0) {
    s = {vb, vd, va};
    return do_simplex(s, d);
  }
  return true;
}

/// GJK; on intersection `simplex` holds the enclosing tetrahedron (or fewer points when touching); when
/// the bodies are apart, `separating` (if given) receives the direction that proved it.
bool gjk(const Body& a, const Body& b, std::vector<MVertex>& s, Vec3* separating = nullptr) {
  Vec3 d = a.point(0) - b.point(0);
  if (d.squaredNorm() < 1e-300) d = Vec3::UnitX();
  s = {support(a, b, d)};
  d = -s[0].p;
  for (int it = 0; it < 100; ++it) {
    if (d.squaredNorm() < 1e-300) return true;
    const MVertex p = support(a, b, d);
    if (p.p.dot(d) < 0.0) {
      if (separating) *separating = d;
      return false;
    }
    s.push_back(p);
    if (do_simplex(s, d)) return true;
  }
  return true;
}

/// EPA: penetration depth, the normal n (the direction to move A by depth to separate: A - B's nearest
/// face normal, negated) and the witness points on A and B.
bool epa(const Body& a, const Body& b, const std::vector<MVertex>& s, double& depth, Vec3& normal,
         Vec3& wa, Vec3& wb) {
  // the polytope's vertices, faces and each expansion's horizon: reused by the thread's calls (the
  // contact kernel allocates nothing per contact and step)
  struct Face {
    int i, j, k;
    Vec3 n;
    double d;
  };
  thread_local std::vector<MVertex> v;
  thread_local std::vector<Face> faces;
  thread_local std::vector<std::pair<int, int>> edges;
  v.assign(s.begin(), s.end());
  faces.clear();
  // make a full tetrahedron around (or at least touching) the origin
  const Vec3 dirs[6] = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
  for (int k = 0; v.size() < 4 && k < 6; ++k) {
    const MVertex p = support(a, b, dirs[k]);
    bool dup = false;
    for (const auto& q : v) dup |= (q.p - p.p).squaredNorm() < 1e-24;
    if (!dup) v.push_back(p);
  }
  if (v.size() < 4) return false;
  auto add = [&](int i, int j, int k) -> bool {
    Vec3 n = (v[static_cast<std::size_t>(j)].p - v[static_cast<std::size_t>(i)].p)
                 .cross(v[static_cast<std::size_t>(k)].p - v[static_cast<std::size_t>(i)].p);
    const double len = n.norm();
    if (len < 1e-300) return false;
    n /= len;
    // the winding (a horizon edge of a visible face, then the new point) orients the face outward;
    // flipping it by the origin's side would break that near a touching contact, where d ~ 0
    faces.push_back(Face{i, j, k, n, n.dot(v[static_cast<std::size_t>(i)].p)});
    return true;
  };
  // the tetrahedron's faces, oriented outward from its centroid
  const Vec3 c = 0.25 * (v[0].p + v[1].p + v[2].p + v[3].p);
  const int tf[4][3] = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  for (const auto& f : tf) {
    Vec3 n = (v[static_cast<std::size_t>(f[1])].p - v[static_cast<std::size_t>(f[0])].p)
                 .cross(v[static_cast<std::size_t>(f[2])].p - v[static_cast<std::size_t>(f[0])].p);
    const bool flip = n.dot(v[static_cast<std::size_t>(f[0])].p - c) < 0.0;
    if (n.norm() < 1e-300) return false;
    n.normalize();
    if (flip) n = -n;
    faces.push_back(Face{f[0], flip ? f[2] : f[1], flip ? f[1] : f[2], n, n.dot(v[static_cast<std::size_t>(f[0])].p)});
  }
  // convergence: the support gain below 1e-6 of the depth or 1e-10 of the bodies' size (a tolerance in
  // metres would never be met at first touch, where the depth is round-off)
  double scale = 0.0;
  for (const auto& q : v) scale = std::max(scale, q.p.norm());
  for (int it = 0; it < 64; ++it) {
    std::size_t best = 0;
    for (std::size_t f = 1; f < faces.size(); ++f)
      if (faces[f].d < faces[best].d) best = f;
    const Face fb = faces[best];
    const MVertex p = support(a, b, fb.n);
    const double gain = p.p.dot(fb.n) - fb.d;
    bool known = false;
    for (const auto& q : v) known |= (q.p - p.p).squaredNorm() <= 1e-24 * (1.0 + scale * scale);
    if (gain < 1e-6 * fb.d + 1e-10 * scale || it == 63 || known || faces.size() > 2000) {
      depth = fb.d;
      normal = fb.n;
      // barycentric coordinates of the origin's projection on the face give the witness points
      const Vec3 q = fb.d * fb.n;
      const Vec3 &p0 = v[static_cast<std::size_t>(fb.i)].p, &p1 = v[static_cast<std::size_t>(fb.j)].p,
                 &p2 = v[static_cast<std::size_t>(fb.k)].p;
      const Vec3 e0 = p1 - p0, e1 = p2 - p0, e2 = q - p0;
      const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = e2.dot(e0), d21 = e2.dot(e1);
      const double den = d00 * d11 - d01 * d01;
      const double l1 = den != 0.0 ? (d11 * d20 - d01 * d21) / den : 1.0 / 3.0;
      const double l2 = den != 0.0 ? (d00 * d21 - d01 * d20) / den : 1.0 / 3.0;
      const double l0 = 1.0 - l1 - l2;
      wa = l0 * v[static_cast<std::size_t>(fb.i)].a + l1 * v[static_cast<std::size_t>(fb.j)].a + l2 * v[static_cast<std::size_t>(fb.k)].a;
      wb = l0 * v[static_cast<std::size_t>(fb.i)].b + l1 * v[static_cast<std::size_t>(fb.j)].b + l2 * v[static_cast<std::size_t>(fb.k)].b;
      return true;
    }
    v.push_back(p);
    const int pi = static_cast<int>(v.size()) - 1;
    // remove faces that see p (the others kept in their order, in place), keep their horizon
    edges.clear();
    std::size_t kept = 0;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      const Face& fc = faces[f];
      if (fc.n.dot(p.p - v[static_cast<std::size_t>(fc.i)].p) > 0.0) {
        const std::pair<int, int> es[3] = {{fc.i, fc.j}, {fc.j, fc.k}, {fc.k, fc.i}};
        for (const auto& e : es) {
          auto rev = std::find(edges.begin(), edges.end(), std::make_pair(e.second, e.first));
          if (rev != edges.end()) edges.erase(rev);
          else edges.push_back(e);
        }
      } else {
        if (kept != f) faces[kept] = fc;
        ++kept;
      }
    }
    faces.resize(kept);
    for (const auto& [i, j] : edges) add(i, j, pi);
    if (faces.empty()) return false;
  }
  return false;
}

}  // namespace

bool gjk_intersect(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  std::vector<MVertex> s;
  return gjk(Body{a}, Body{b}, s);
}

namespace {

/// A body's faces as depth_along reads them: vertices and face normals in a frame of its own, and that
/// frame (world = r local + x). The world frame (r = 1, x = 0) for meshes given in world coordinates; the
/// body frame for a particle, whose normals then need no transformation each step.
struct FaceFrame {
  const std::vector<Vec3>& v;
  const TriMesh& m;
  const std::vector<Vec3>& n;
  Mat3 r = Mat3::Identity();
  Vec3 x = Vec3::Zero();
  const ConvexPolyhedron::Planes* planes = nullptr;  // a particle's distinct planes (body frame), else the triangles
};

/// Depth of the world point `pw` inside the convex polyhedron `f` measured along the world direction
/// `outw` in which it would leave it: the least over the faces of (plane distance) / max(n_f . out, c),
/// c = 0.2. For the faces that face `out` this is the distance to the surface along `out` (its gradient
/// is the contact normal: the force is the gradient of the law's energy); a side face only limits it
/// within a band of c times the depth, which keeps the depth continuous (zero wherever p leaves the
/// body). <= 0 outside. `hint` (a particle's plane, -1: none) starts a climb to a plane p lies beyond
/// (Planes::violated) and receives the one found: nine in ten of the points a contact's patch tests lie
/// outside, beside the overlap, and a scan of the planes in their order took about 50 of a UV sphere's 110
/// to find one (window C, N = 1000, 2026-12-23). Only the proof of "outside" changes, never the value.
double depth_along(const Vec3& pw, const Vec3& outw, const FaceFrame& f, int& hint) {
  constexpr double c = 0.2;
  const Vec3 p = f.r.transpose() * (pw - f.x), out = f.r.transpose() * outw;
  double least = std::numeric_limits<double>::infinity();
  if (f.planes) {
    // a particle: its distinct planes as arrays (half the triangles of a UV sphere), and a division only
    // where the face may lower the least
    const ConvexPolyhedron::Planes& pl = *f.planes;
    const double *nx = pl.nx.data(), *ny = pl.ny.data(), *nz = pl.nz.data(), *off = pl.offset.data();
    if (hint >= 0) {
      const int k = pl.violated(p, hint);
      if (k >= 0) {
        hint = k;
        const auto q = static_cast<std::size_t>(k);
        return off[q] - (nx[q] * p.x() + ny[q] * p.y() + nz[q] * p.z());
      }
    }
    for (std::size_t k = 0; k < pl.size(); ++k) {
      const double dist = off[k] - (nx[k] * p.x() + ny[k] * p.y() + nz[k] * p.z());
      if (dist <= 0.0) return dist;
      const double den = std::max(nx[k] * out.x() + ny[k] * out.y() + nz[k] * out.z(), c);
      if (dist < least * den) least = dist / den;
    }
    return least;
  }
  for (std::size_t k = 0; k < f.n.size(); ++k) {
    const double dist = f.n[k].dot(f.v[static_cast<std::size_t>(f.m.triangles[k][0])] - p);
    if (dist <= 0.0) return dist;
    least = std::min(least, dist / std::max(f.n[k].dot(out), c));
  }
  return least;
}

/// The contact's axis without a preferred side. EPA's normal is that of the Minkowski difference's nearest
/// face: at a vertex-vertex or parallel edge-edge contact many faces of both bodies are as near (a UV
/// sphere's pole fan), and EPA's pick leans to one facet of one body (two UV spheres pole to pole deflected
/// by 5 degrees each and spun). The candidates are the face planes of both bodies through their vertices
/// within the overlap of their deepest (each a face normal of the Minkowski difference, so its overlap
/// h_j(u) + h_i(-u) is at least EPA's depth D), and EPA's own axis; their smooth minimum, the Gini mean
/// G = (sum o^-34 / sum o^-32)^(-1/2) of the overlaps o_k (o itself at a tie, the least as the others
/// grow), is the depth, and its translational gradient m = sum w_k u_k (w_k = dG/do_k, sum w_k o_k = G) the
/// force's direction and scale: the force stays the exact gradient of the law's energy for translations,
/// and symmetric features give a symmetric axis. It applies where one body has two or more faces within 1.5
/// times the depth (a vertex's fan, an edge's two sides); a face on a face or a vertex on a face keeps EPA's
/// axis (smoothing the two faces of a tilted face-face contact triples an elastic stack's energy drift).
/// `up` and `depth` in: EPA's; out: the smoothed axis and depth, `scale` = |m| (<= 1). False (nothing
/// changed) without the bodies' planes.
bool smoothed_axis(const Body& bi, const FaceFrame& fi, const Body& bj, const FaceFrame& fj, std::size_t low_i, std::size_t high_j,
                   Vec3& up, double& depth, double& scale) {
  if (!bi.shape || !bj.shape) return false;
  const ConvexPolyhedron::Planes &pi = bi.shape->planes(), &pj = bj.shape->planes();
  if (pi.vertex_start.size() != bi.v.size() + 1 || pj.vertex_start.size() != bj.v.size() + 1 ||
      pi.plane_triangle.size() != pi.size() || pj.plane_triangle.size() != pj.size() || fi.n.size() != fi.m.triangles.size() ||
      fj.n.size() != fj.m.triangles.size() || fi.n.empty() || fj.n.empty())
    return false;
  thread_local std::vector<int> seen_i, seen_j;
  thread_local std::vector<std::pair<Vec3, double>> axes;  // (u from j to i, overlap along u)
  axes.clear();
  const Vec3 pi_low = bi.point(low_i), pj_high = bj.point(high_j);
  // one body's planes through its vertices within `depth` of its deepest, as candidate axes
  auto normal_of = [](const FaceFrame& f, const ConvexPolyhedron::Planes& pl, int q) {
    const auto t = static_cast<std::size_t>(pl.plane_triangle[static_cast<std::size_t>(q)]);
    const Vec3 n = f.r * f.n[t];
    return std::pair<Vec3, double>{n, n.dot(f.r * f.v[static_cast<std::size_t>(f.m.triangles[t][0])] + f.x)};
  };
  thread_local std::vector<int> cap;
  auto gather = [&](const Body& own, const FaceFrame& f, const ConvexPolyhedron::Planes& pl, std::size_t extreme, bool lower,
                    std::vector<int>& seen) {
    // lower (j): its top towards i, heights along up; upper (i): along -up (in own's frame)
    const Vec3 d_world = lower ? up : Vec3(-up);
    const Vec3 d_body = own.r ? Vec3(own.r->transpose() * d_world) : d_world;
    const double top = d_body.dot(own.v[extreme]);
    own.shape->cap(own.v, d_body, top - depth * (1.0 + 1e-9) - 1e-15, static_cast<int>(extreme), cap);
    seen.clear();
    for (int k : cap)
      for (int e = pl.vertex_start[static_cast<std::size_t>(k)]; e < pl.vertex_start[static_cast<std::size_t>(k) + 1]; ++e) {
        const int q = pl.vertex_planes[static_cast<std::size_t>(e)];
        if (std::find(seen.begin(), seen.end(), q) == seen.end()) seen.push_back(q);
      }
    // the bound below of each plane's overlap by dot products in own's frame: u . up = n . d_body for either
    // body, and own's reach plus the other's support along up is offset + n . R^T (x_own - p_other), so most
    // planes are left out before any rotation or climb
    const Vec3& p_other = lower ? pi_low : pj_high;
    const Vec3 q_body = own.r ? Vec3(own.r->transpose() * (*own.x - p_other)) : Vec3(-p_other);
    for (int q : seen) {
      const auto k = static_cast<std::size_t>(q);
      const Vec3 n_body(pl.nx[k], pl.ny[k], pl.nz[k]);
      if (own.r) {
        if (n_body.dot(d_body) <= 0.5) continue;  // a side or back face: never near the least overlap
        if (pl.offset[k] + n_body.dot(q_body) > 1.5 * depth) continue;
      }
      // the plane's triangle in the face frame: its normal (outward of `own`) and a vertex give own's reach
      const auto [n_world, own_reach] = normal_of(f, pl, q);
      // u from j to i: j's outward normal, or minus i's
      const Vec3 u = lower ? n_world : Vec3(-n_world);
      if (u.dot(up) <= 0.5) continue;
      // the other body's reach: first bounded below by its support vertex along up, which leaves most axes
      // out without a climb, then by a climb from there; an axis whose overlap exceeds 1.5 times the depth is
      // left out (its weight would be below (1/1.5)^32 = 2e-6 of the least's). The bound only spares climbs:
      // the verdict is the climbed overlap's, whichever of tied support vertices the bound used
      const Body& other = lower ? bi : bj;
      const Vec3 toward = lower ? Vec3(-u) : u;  // the other body's side facing `own`
      if (own_reach + toward.dot(p_other) > 1.5 * depth) continue;
      const Body probe = other;  // (keeps the other's `last`)
      probe.last = static_cast<int>(lower ? low_i : high_j);
      const double other_reach = toward.dot(other.point(support_index(probe, toward)));
      if (own_reach + other_reach > 1.5 * depth) continue;
      axes.emplace_back(u, own_reach + other_reach);
    }
  };
  gather(bi, fi, pi, low_i, false, seen_i);
  const std::size_t from_i = axes.size();
  gather(bj, fj, pj, high_j, true, seen_j);
  // a tie needs two faces of one body within reach (a vertex's fan, an edge's two sides): a face on a face
  // or a vertex on a face keeps EPA's axis (its face is the nearest alone)
  if (from_i < 2 && axes.size() - from_i < 2) return false;
  // EPA's axis unless it is one of the faces' (it would count that face twice): an edge-edge axis, with
  // its overlap from the supports along it (EPA's depth is converged to a tolerance only). Its symmetric
  // siblings are not searched: two cube corners meeting with their triads turned, whose least overlap is an
  // edge-edge axis, keep EPA's pick.
  bool face_axis = false;
  for (const auto& [u, o] : axes) face_axis = face_axis || u.dot(up) > 1.0 - 1e-8;
  if (!face_axis) axes.emplace_back(up, up.dot(pj_high - pi_low));
  if (axes.empty()) return false;
  // Gini mean G = (A / B)^(-1/2), A = sum o^-34, B = sum o^-32, scaled by EPA's depth against overflow
  thread_local std::vector<double> x32;  // (depth / o_k)^32
  x32.clear();
  double a = 0.0, b = 0.0;
  for (const auto& [u, o] : axes) {
    if (!(o > 0.0)) return false;
    const double x = depth / o;
    x32.push_back(std::pow(x, 32.0));
    b += x32.back();
    a += x32.back() * x * x;
  }
  const double g = depth * std::sqrt(b / a);
  // w_k = dG/do_k = G (17 x_k^34 / A - 16 x_k^32 / B) / o_k, with x_k = depth / o_k, A = sum x^34, B = sum x^32
  Vec3 m = Vec3::Zero();
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const auto& [u, o] = axes[k];
    const double x = depth / o;
    m += g * (17.0 * x32[k] * x * x / a - 16.0 * x32[k] / b) / o * u;
  }
  const double len = m.norm();
  if (!(len > 0.5)) return false;  // (the candidates disagree wildly: keep EPA's)
  up = m / len;
  depth = g;
  scale = len;
  return true;
}

/// `body_i` and `body_j` are the point sets GJK and EPA read (a particle's in its body frame with its
/// pose), `fi` and `fj` the faces the patch's depths read.
bool polyhedron_pair(const Body& body_i, const FaceFrame& fi, const Body& body_j, const FaceFrame& fj, ContactPoint& c, PairWarmStart* warm);

}  // namespace

bool polyhedron_polyhedron(const std::vector<Vec3>& vi, const TriMesh& mi, const std::vector<Vec3>& ni,
                           const std::vector<Vec3>& vj, const TriMesh& mj, const std::vector<Vec3>& nj, ContactPoint& c,
                           const ConvexPolyhedron* shape_i, const ConvexPolyhedron* shape_j) {
  return polyhedron_pair(Body{vi, shape_i}, FaceFrame{vi, mi, ni}, Body{vj, shape_j}, FaceFrame{vj, mj, nj}, c, nullptr);
}

bool polyhedron_polyhedron(const ConvexPolyhedron& pi, const Mat3& ri, const Vec3& xi, const ConvexPolyhedron& pj, const Mat3& rj,
                           const Vec3& xj, ContactPoint& c, PairWarmStart* warm) {
  return polyhedron_pair(Body{pi.vertices(), &pi, &ri, &xi}, FaceFrame{pi.vertices(), pi.mesh(), pi.face_normals(), ri, xi, &pi.planes()},
                         Body{pj.vertices(), &pj, &rj, &xj}, FaceFrame{pj.vertices(), pj.mesh(), pj.face_normals(), rj, xj, &pj.planes()}, c,
                         warm);
}

bool polyhedron_convex_solid(const ConvexPolyhedron& pi, const Mat3& ri, const Vec3& xi, const std::vector<Vec3>& vj, const TriMesh& mj,
                             const std::vector<Vec3>& nj, ContactPoint& c) {
  return polyhedron_pair(Body{pi.vertices(), &pi, &ri, &xi}, FaceFrame{pi.vertices(), pi.mesh(), pi.face_normals(), ri, xi, &pi.planes()},
                         Body{vj}, FaceFrame{vj, mj, nj}, c, nullptr);
}

void polyhedron_mesh(const ConvexPolyhedron& p, const Mat3& r, const Vec3& x, const TriMesh& mesh, const std::vector<Vec3>& normals,
                     std::vector<ContactPoint>& out) {
  const std::vector<Vec3>& v = p.vertices();
  // the centre as the world-vertex overload takes it: the mean of the vertices (the shape's, moved)
  const Vec3 centre = x + r * p.vertex_mean();
  const double radius = p.bounding_radius();
  thread_local std::vector<int> below;
  int start = -1;  // the last triangle's deepest vertex: the next climb starts there
  mesh_contacts(
      centre, radius, mesh, normals,
      [&](const Vec3& n, const Vec3& a, auto&& visit) {
        // depth of vertex k: -n . (x + r v_k - a) = down . v_k - h; the vertices below the plane are the
        // cap of the body in `down`, found by a walk from the deepest one (a margin of round-off below the
        // plane: visit tests each vertex's depth from its world position, as the other overload does)
        const Vec3 down = -(r.transpose() * n);
        const double h = n.dot(x - a);
        start = p.support_in(v, down, start);
        const double limit = h - 1e-12 * radius;
        if (down.dot(v[static_cast<std::size_t>(start)]) < limit) return;  // no vertex below
        p.cap(v, down, limit, start, below);
        std::sort(below.begin(), below.end());  // in vertex order, as the world-vertex overload visits them
        for (int k : below) visit(Vec3(x + r * v[static_cast<std::size_t>(k)]));
      },
      [&](const std::vector<Vec3>& tv, ContactPoint& cp) {
        static const TriMesh none;
        static const std::vector<Vec3> no_normals;
        return polyhedron_pair(Body{v, &p, &r, &x}, FaceFrame{v, none, no_normals}, Body{tv}, FaceFrame{tv, none, no_normals}, cp, nullptr);
      },
      out);
}

namespace {

bool polyhedron_pair(const Body& body_i, const FaceFrame& fi, const Body& body_j, const FaceFrame& fj, ContactPoint& c, PairWarmStart* warm) {
  thread_local std::vector<MVertex> s;
  const Body bi = body_i, bj = body_j;
  if (warm) {
    // the climbs start where last step's ended (a step or two from this step's supports)
    bi.last = warm->support_i;
    bj.last = warm->support_j;
  }
  // the pair's new warm start on every way out
  auto keep = [&](const Vec3& separating) {
    if (!warm) return;
    warm->separating = separating;
    warm->support_i = bi.last;
    warm->support_j = bj.last;
  };
  if (warm && !warm->separating.isZero()) {
    // last step's separating direction still separates: no contact, proved by one support point per body
    const MVertex p = support(bi, bj, warm->separating);
    if (p.p.dot(warm->separating) < 0.0) {
      keep(warm->separating);
      return false;
    }
  }
  // last step's enclosing tetrahedron in the new poses: if it still encloses the origin the bodies
  // intersect, and EPA starts from it; else GJK from its fixed start direction
  bool enclosed = false;
  if (warm && warm->tetrahedron[0] >= 0 && bi.shape && bj.shape) {
    s.clear();
    for (std::size_t k = 0; k < 4; ++k) {
      const auto ia = static_cast<std::size_t>(warm->tetrahedron[2 * k]), ib = static_cast<std::size_t>(warm->tetrahedron[2 * k + 1]);
      if (ia >= bi.v.size() || ib >= bj.v.size()) break;
      s.push_back(minkowski_vertex(bi, bj, ia, ib));
    }
    enclosed = s.size() == 4 && encloses_origin(s);
  }
  if (!enclosed) {
    Vec3 separating = Vec3::Zero();
    if (!gjk(bi, bj, s, &separating)) {
      keep(separating);
      if (warm) warm->tetrahedron.fill(-1);
      return false;
    }
  }
  keep(Vec3::Zero());
  if (warm) {
    if (s.size() == 4 && (enclosed || encloses_origin(s))) {
      for (std::size_t k = 0; k < 4; ++k) {
        warm->tetrahedron[2 * k] = s[k].ia;
        warm->tetrahedron[2 * k + 1] = s[k].ib;
      }
    } else {
      warm->tetrahedron.fill(-1);
    }
  }
  double depth = 0.0;
  Vec3 n, wi, wj;
  if (!epa(bi, bj, s, depth, n, wi, wj) || !(depth > 0.0)) return false;
  // in A - B (A = i) the origin's nearest face has normal n: moving i by -depth n separates the bodies,
  // so the contact normal from j to i is -n
  c.overlap = depth;
  c.normal = -n;
  c.stiffness_scale = 1.0;
  c.feature = 0;
  c.point = 0.5 * (wi + wj);
  if (fi.n.empty() || fj.n.empty()) return true;  // bare point sets (a mesh triangle): EPA's point
  // The patch. EPA's witness points sit on one feature of a face-face contact and jump between its
  // corners as the bodies rock: the torque flips sign and a resting stack jitters (measured: a box on
  // a box kept 1.9e-2 rad/s of rocking that never decayed). Instead, as in the plane contact, the smooth
  // maximum depth (SmoothMaxDepth) over EPA's depth D and the depths d_v of the vertices of each body
  // inside the other (along the normal, see depth_along; the deepest vertex is carried by D):
  //   D_s = G(D, d_v for v != deepest), G the Gini mean, weights w = dG/d(each depth)
  // Each term's translational gradient is the normal, so the force lambda F(D_s) n with lambda = sum w
  // is the exact gradient of the law's energy U(D_s) for every translation (tested). Each vertex term acts at its vertex; D's term at EPA's point
  // when an edge crossing is the deepest feature, and at a soft maximum of the deepest vertices
  // (weights (d_v/d_max)^32) as d_max reaches D: at a vertex-face contact that is the vertex itself
  // (the exact torque), at a face-face contact a smooth average of the tied corners instead of EPA's
  // jumping pick. All terms start from zero, so force and point move continuously, and a tilted face
  // puts the point towards its deeper side (a restoring torque).
  Vec3 up = c.normal;  // from j to i
  double top_j = -std::numeric_limits<double>::infinity(), bottom_i = std::numeric_limits<double>::infinity();
  // the slab's bounds: the supports along the normal (a climb on a particle, a scan on a bare set)
  // climbs from EPA's last support points, which were taken along these very directions (its nearest
  // face's normal): the extremes are then a step or two away
  const Body ti = bi, tj = bj;  // copies keep `last`
  std::size_t low_i = support_index(ti, -up), high_j = support_index(tj, up);
  // the axis without a preferred side (smoothed_axis); the supports again along it
  double axis_scale = 1.0;
  if (smoothed_axis(ti, fi, tj, fj, low_i, high_j, up, depth, axis_scale)) {
    c.normal = up;
    c.overlap = depth;
    c.stiffness_scale = axis_scale;
    low_i = support_index(ti, -up);
    high_j = support_index(tj, up);
  }
  if (warm) {
    // next step's climbs start from the supports along the normal, where most of its queries point
    warm->support_i = static_cast<int>(low_i);
    warm->support_j = static_cast<int>(high_j);
  }
  top_j = up.dot(tj.point(high_j));
  bottom_i = up.dot(ti.point(low_i));
  thread_local std::vector<std::pair<Vec3, double>> hits;  // the contact kernel: no allocation per contact and step
  thread_local std::vector<int> slab;
  hits.clear();
  std::size_t deepest = 0;
  // the vertices of `own` inside the slab both bodies share along the normal (i: below j's top, j: above
  // i's bottom), tested for their depth in the other body; found by a walk over a particle's cap from its
  // support point (heights in its own frame), by a scan of a bare point set
  // (`other_extreme`: the other body's support vertex towards `own`, whose plane starts the climbs that
  // prove a vertex outside it)
  auto patch = [&](const Body& own, bool lower, std::size_t extreme, const FaceFrame& other, std::size_t other_extreme) {
    const Vec3 up_own = own.r ? Vec3(own.r->transpose() * up) : up;
    const double lift = own.r ? up.dot(*own.x) : 0.0;
    int hint = other.planes && other_extreme < other.planes->of_vertex.size() ? other.planes->of_vertex[other_extreme] : -1;
    slab.clear();
    if (own.shape) {
      // lower (j): up . v >= bottom_i - lift; upper (i): -up . v >= lift - top_j
      own.shape->cap(own.v, lower ? up_own : Vec3(-up_own), lower ? bottom_i - lift : lift - top_j, static_cast<int>(extreme), slab);
    } else {
      for (std::size_t k = 0; k < own.v.size(); ++k) {
        const double h = up_own.dot(own.v[k]) + lift;
        if (!(lower ? h < bottom_i : h > top_j)) slab.push_back(static_cast<int>(k));
      }
    }
    for (int k : slab) {
      const Vec3 p = own.point(static_cast<std::size_t>(k));
      const double d = depth_along(p, lower ? Vec3(-up) : up, other, hint);
      if (d <= 0.0) continue;
      if (hits.empty() || d > hits[deepest].second) deepest = hits.size();
      hits.emplace_back(p, d);
    }
  };
  patch(bi, false, low_i, fj, high_j);  // vertices of i below j's top
  patch(bj, true, high_j, fi, low_i);   // vertices of j above i's bottom
  if (hits.empty()) return true;  // edge on edge: EPA's depth and point
  const double d_max = hits[deepest].second;
  // no vertex of one convex body lies deeper in the other along n than the bodies' penetration along
  // n, which is D; a deeper vertex means EPA stopped short (its tolerance is absolute, so it happens
  // between bodies that barely touch, as the fragments of a breakage pattern): D is at least d_max,
  // which also keeps the point's blend below a convex combination (unclamped it threw the point
  // metres away: 8e11 rad/s on a fragment, measured)
  depth = std::max(depth, d_max);
  // the smooth maximum over D (first) and every vertex's depth: a vertex tied with D shares its term with
  // it, so the terms of a symmetric tie (a face on a face, two parallel edges) are symmetric (leaving the
  // deepest vertex to D alone would count a tie's vertices twice beside the others' and put the point of two
  // parallel edges a quarter of their length off centre, spinning the bodies)
  thread_local std::vector<double> d, w;  // the contact kernel: no allocation per contact and step
  d.assign(1, depth);
  for (std::size_t k = 0; k < hits.size(); ++k) d.push_back(hits[k].second);
  const double ds = SmoothMaxDepth::of(d, w);
  constexpr double sharp = 32.0;
  double lambda = 0.0, wc = 0.0;
  Vec3 point = Vec3::Zero(), centroid = Vec3::Zero();
  for (std::size_t k = 0; k < hits.size(); ++k) {
    const double ws = std::pow(hits[k].second / d_max, sharp);
    wc += ws;
    centroid += ws * hits[k].first;
    lambda += w[k + 1];
    point += w[k + 1] * hits[k].first;
  }
  centroid /= wc;
  const double beta = std::pow(d_max / depth, sharp);
  // the depth's own term: its gradient is the axis times axis_scale (smoothed_axis)
  lambda += w[0] * axis_scale;
  point += w[0] * axis_scale * (beta * centroid + (1.0 - beta) * c.point);
  c.overlap = ds;
  c.point = point / lambda;
  c.stiffness_scale = lambda;
  return true;
}

}  // namespace

bool sphere_polyhedron(const Vec3& x, double r, const std::vector<Vec3>& v, const TriMesh& m, const std::vector<Vec3>& n,
                       ContactPoint& c) {
  // inside test and least face depth
  double least = std::numeric_limits<double>::infinity();
  std::size_t lf = 0;
  bool inside = true;
  for (std::size_t f = 0; f < n.size(); ++f) {
    const double s = n[f].dot(x - v[static_cast<std::size_t>(m.triangles[f][0])]);
    if (s > 0.0) inside = false;
    if (-s < least) {
      least = -s;
      lf = f;
    }
  }
  if (inside) {
    c.overlap = r + least;
    c.normal = n[lf];
    c.point = x - (r - 0.5 * c.overlap) * c.normal;
    c.feature = 0;
    return true;
  }
  double best = std::numeric_limits<double>::infinity();
  Vec3 q = Vec3::Zero();
  for (const auto& t : m.triangles) {
    int feature = 0;
    const Vec3 p = closest_point_on_triangle(x, v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])],
                                             v[static_cast<std::size_t>(t[2])], feature);
    const double d2 = (x - p).squaredNorm();
    if (d2 < best) {
      best = d2;
      q = p;
    }
  }
  const double dist = std::sqrt(best);
  if (dist >= r || dist <= 0.0) return false;
  c.overlap = r - dist;
  c.normal = (x - q) / dist;
  c.point = q - 0.5 * c.overlap * c.normal;
  c.feature = 0;
  return true;
}

}  // namespace st::dem
