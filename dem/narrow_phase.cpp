#include "dem/narrow_phase.hpp"

#include <algorithm>
#include <cmath>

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
  std::vector<ContactPoint> kept;
  for (std::size_t k = first; k < out.size(); ++k) {
    bool dup = false;
    for (const auto& c : kept)
      if ((c.point - out[k].point).norm() <= 1e-9 * r + 1e-12 || (c.normal - out[k].normal).norm() < 1e-9) dup = true;
    if (!dup) kept.push_back(out[k]);
  }
  out.resize(first);
  out.insert(out.end(), kept.begin(), kept.end());
}

bool combine_vertex_depths(const std::vector<std::pair<Vec3, double>>& hits, const Vec3& n, ContactPoint& c) {
  double deepest = 0.0;
  for (const auto& h : hits) deepest = std::max(deepest, h.second);
  if (deepest <= 0.0) return false;
  // p-norm with the deepest factored out (no overflow), weights w = (d / D)^(p-1)
  const double p = support_norm;
  double sum = 0.0;
  for (const auto& h : hits)
    if (h.second > 0.0) sum += std::pow(h.second / deepest, p);
  const double depth = deepest * std::pow(sum, 1.0 / p);
  double lambda = 0.0;
  Vec3 point = Vec3::Zero();
  for (const auto& h : hits)
    if (h.second > 0.0) {
      const double w = std::pow(h.second / depth, p - 1.0);
      lambda += w;
      point += w * h.first;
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

void polyhedron_mesh(const std::vector<Vec3>& v, double radius, const TriMesh& mesh, const std::vector<Vec3>& normals,
                     std::vector<ContactPoint>& out) {
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : v) centre += p;
  centre /= static_cast<double>(v.size());
  struct Group {
    Vec3 n;
    double d;
    double deepest = 0.0;
    int feature = 0;
    std::vector<std::pair<Vec3, double>> hits;  // projected point, depth
  };
  std::vector<Group> groups;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 &a = mesh.vertices[static_cast<std::size_t>(tri[0])], &b = mesh.vertices[static_cast<std::size_t>(tri[1])],
               &c = mesh.vertices[static_cast<std::size_t>(tri[2])];
    const Vec3& n = normals[t];
    const double dist_centre = n.dot(centre - a);
    if (dist_centre < 0.0 || dist_centre > radius) continue;  // behind the wall or out of reach
    for (const Vec3& p : v) {
      const double depth = -n.dot(p - a);
      if (depth <= 0.0 || depth > radius) continue;
      const Vec3 q = p + depth * n;
      // inside the triangle (barycentric, small tolerance)
      const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
      const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
      const double den = d00 * d11 - d01 * d01;
      const double bv = (d11 * d20 - d01 * d21) / den, bw = (d00 * d21 - d01 * d20) / den, bu = 1.0 - bv - bw;
      const double eps = -1e-9;
      if (bu < eps || bv < eps || bw < eps) continue;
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
    }
  }
  for (const auto& g : groups) {
    ContactPoint cp;
    if (combine_vertex_depths(g.hits, g.n, cp)) {
      cp.feature = g.feature;
      out.push_back(cp);
    }
  }
}

}  // namespace st::dem
