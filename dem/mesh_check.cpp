#include "dem/mesh_check.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace st::dem {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

/// One use of an undirected edge (lo, hi) by a triangle: whether the triangle runs lo -> hi.
struct EdgeUse {
  std::size_t triangle;
  bool forward;
};

/// Undirected edges of the triangles in `use` (indices into soup.triangles) and who uses them.
std::map<std::pair<int, int>, std::vector<EdgeUse>> edge_uses(const TriMesh& soup, const std::vector<std::size_t>& use) {
  std::map<std::pair<int, int>, std::vector<EdgeUse>> edges;
  for (std::size_t t : use)
    for (int k = 0; k < 3; ++k) {
      const int a = soup.triangles[t][static_cast<std::size_t>(k)], b = soup.triangles[t][static_cast<std::size_t>((k + 1) % 3)];
      edges[{std::min(a, b), std::max(a, b)}].push_back({t, a < b});
    }
  return edges;
}

/// Triangles that are neither degenerate nor a repeat of an earlier one, in file order.
std::vector<std::size_t> valid_triangles(const TriMesh& soup, const MeshCheck& c) {
  std::vector<bool> bad(soup.triangles.size(), false);
  for (std::size_t t : c.degenerate) bad[t] = true;
  for (const auto& d : c.duplicates) bad[d.second] = true;
  std::vector<std::size_t> v;
  for (std::size_t t = 0; t < soup.triangles.size(); ++t)
    if (!bad[t]) v.push_back(t);
  return v;
}

std::size_t find_root(std::vector<std::size_t>& parent, std::size_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

std::string list_items(const std::vector<std::string>& items, std::size_t max_items) {
  std::string s;
  for (std::size_t i = 0; i < items.size() && i < max_items; ++i) s += (i ? ", " : "") + items[i];
  if (items.size() > max_items) s += fmt::format(" and {} more", items.size() - max_items);
  return s;
}

}  // namespace

MeshCheck check_mesh(const TriMesh& soup) {
  MeshCheck c;
  c.triangles = soup.triangles.size();
  std::vector<Point> pts;
  pts.reserve(soup.vertices.size());
  for (const Vec3& v : soup.vertices) pts.emplace_back(v.x(), v.y(), v.z());
  // degenerate (exact: CGAL::collinear) and duplicate triangles
  std::map<std::array<int, 3>, std::size_t> seen;
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    const auto& tri = soup.triangles[t];
    for (int v : tri)
      if (v < 0 || static_cast<std::size_t>(v) >= pts.size())
        throw std::invalid_argument(fmt::format("triangle {} names vertex {} of {}", t + 1, v, pts.size()));
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] ||
        CGAL::collinear(pts[static_cast<std::size_t>(tri[0])], pts[static_cast<std::size_t>(tri[1])], pts[static_cast<std::size_t>(tri[2])])) {
      c.degenerate.push_back(t);
      continue;
    }
    std::array<int, 3> key = tri;
    std::sort(key.begin(), key.end());
    const auto [it, fresh] = seen.emplace(key, t);
    if (!fresh) c.duplicates.emplace_back(it->second, t);
  }
  const std::vector<std::size_t> valid = valid_triangles(soup, c);
  // edges: border, non-manifold, orientation
  const auto edges = edge_uses(soup, valid);
  std::vector<std::size_t> parent(soup.vertices.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  std::map<std::size_t, std::size_t> border_face;  // a border vertex -> a triangle at that border
  for (const auto& [e, uses] : edges) {
    if (uses.size() == 1) {
      ++c.border_edges;
      const auto a = static_cast<std::size_t>(e.first), b = static_cast<std::size_t>(e.second);
      parent[find_root(parent, a)] = find_root(parent, b);
      border_face.emplace(a, uses[0].triangle);
    } else if (uses.size() > 2) {
      c.non_manifold.emplace_back(uses[0].triangle, uses[1].triangle);
    } else if (uses[0].forward == uses[1].forward) {
      c.misoriented.emplace_back(std::min(uses[0].triangle, uses[1].triangle), std::max(uses[0].triangle, uses[1].triangle));
    }
  }
  std::map<std::size_t, std::size_t> loops;  // root -> a triangle at the loop
  for (const auto& [v, t] : border_face) loops.emplace(find_root(parent, v), t);
  c.holes = loops.size();
  for (const auto& [root, t] : loops) c.hole_faces.push_back(t);
  std::sort(c.hole_faces.begin(), c.hole_faces.end());
  std::sort(c.misoriented.begin(), c.misoriented.end());
  // intersections: CGAL's self_intersections on a mesh made of the valid triangles (oriented consistently
  // first, which may split non-manifold vertices); not attempted with non-manifold edges, whose
  // triangles would all touch each other there
  if (c.non_manifold.empty() && !valid.empty()) {
    std::vector<Point> mp = pts;
    std::vector<std::vector<std::size_t>> polygons;
    for (std::size_t t : valid)
      polygons.push_back({static_cast<std::size_t>(soup.triangles[t][0]), static_cast<std::size_t>(soup.triangles[t][1]),
                          static_cast<std::size_t>(soup.triangles[t][2])});
    Mesh mesh;
    try {
      PMP::orient_polygon_soup(mp, polygons);
      PMP::polygon_soup_to_polygon_mesh(mp, polygons, mesh);
    } catch (const CGAL::Failure_exception& e) {
      throw std::invalid_argument(std::string("CGAL::Polygon_mesh_processing::orient_polygon_soup / polygon_soup_to_polygon_mesh failed: ") +
                                  e.what());
    }
    if (mesh.number_of_faces() == valid.size()) {
      std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
      try {
        PMP::self_intersections(mesh, std::back_inserter(pairs));
      } catch (const CGAL::Failure_exception& e) {
        throw std::invalid_argument(std::string("CGAL::Polygon_mesh_processing::self_intersections failed: ") + e.what());
      }
      for (const auto& [f, g] : pairs) {
        const std::size_t a = valid[static_cast<std::size_t>(f.idx())], b = valid[static_cast<std::size_t>(g.idx())];
        c.intersecting.emplace_back(std::min(a, b), std::max(a, b));
      }
      std::sort(c.intersecting.begin(), c.intersecting.end());
      c.intersections_checked = true;
    }
  }
  return c;
}

bool MeshCheck::ok(bool closed) const {
  return degenerate.empty() && duplicates.empty() && non_manifold.empty() && misoriented.empty() && intersecting.empty() &&
         (!closed || holes == 0);
}

std::string MeshCheck::describe(bool closed, std::size_t max_items) const {
  std::ostringstream o;
  auto plural = [](std::size_t n, const char* one, const char* many) { return fmt::format("{} {}", n, n == 1 ? one : many); };
  auto pairs = [&](const std::vector<std::pair<std::size_t, std::size_t>>& v, const char* sep) {
    std::vector<std::string> s;
    for (const auto& [a, b] : v) s.push_back(fmt::format("{}{}{}", a + 1, sep, b + 1));
    return list_items(s, max_items);
  };
  if (!degenerate.empty()) {
    std::vector<std::string> s;
    for (std::size_t t : degenerate) s.push_back(fmt::format("{}", t + 1));
    o << plural(degenerate.size(), "degenerate triangle", "degenerate triangles") << " (zero area): " << list_items(s, max_items) << "\n";
  }
  if (!duplicates.empty())
    o << plural(duplicates.size(), "duplicate triangle", "duplicate triangles") << " (earlier = later): " << pairs(duplicates, " = ") << "\n";
  if (!non_manifold.empty())
    o << plural(non_manifold.size(), "edge", "edges") << " shared by more than two triangles, at triangles " << pairs(non_manifold, " and ")
      << "\n";
  if (!misoriented.empty())
    o << plural(misoriented.size(), "pair", "pairs") << " of neighbours with opposite orientation (normals flipped): "
      << pairs(misoriented, " and ") << "\n";
  if (!intersecting.empty())
    o << plural(intersecting.size(), "pair", "pairs") << " of triangles that cut each other: " << pairs(intersecting, " and ") << "\n";
  if (closed && holes > 0) {
    std::vector<std::string> s;
    for (std::size_t t : hole_faces) s.push_back(fmt::format("{}", t + 1));
    o << plural(holes, "hole", "holes") << " (" << border_edges << " border edges) in a mesh that should be closed, at triangles "
      << list_items(s, max_items) << "\n";
  }
  if (!intersections_checked && !non_manifold.empty()) o << "intersections not tested (fix the edges of more than two triangles first)\n";
  return o.str();
}

MeshRepair repair_mesh(const TriMesh& soup) {
  const MeshCheck c = check_mesh(soup);
  MeshRepair r;
  if (!c.non_manifold.empty() || !c.intersecting.empty())
    throw std::invalid_argument("not repairable here (fix the CAD model): " + c.describe(false));
  const std::vector<std::size_t> valid = valid_triangles(soup, c);
  if (valid.empty()) throw std::invalid_argument("no triangle of positive area");
  if (!c.degenerate.empty()) r.actions.push_back(fmt::format("removed {} degenerate triangle(s)", c.degenerate.size()));
  if (!c.duplicates.empty()) r.actions.push_back(fmt::format("removed {} duplicate triangle(s)", c.duplicates.size()));
  // orientation: breadth-first over the edges of two triangles, flip[t] relative to the part's first triangle
  const auto edges = edge_uses(soup, valid);
  std::map<std::size_t, std::vector<std::pair<std::size_t, bool>>> next;  // triangle -> (neighbour, same direction)
  for (const auto& [e, uses] : edges)
    if (uses.size() == 2) {
      const bool same = uses[0].forward == uses[1].forward;
      next[uses[0].triangle].emplace_back(uses[1].triangle, same);
      next[uses[1].triangle].emplace_back(uses[0].triangle, same);
    }
  std::map<std::size_t, int> flip;  // -1 unvisited
  std::size_t turned = 0;
  for (std::size_t seed : valid) {
    if (flip.count(seed)) continue;
    std::vector<std::size_t> part{seed}, queue{seed};
    flip[seed] = 0;
    while (!queue.empty()) {
      const std::size_t t = queue.back();
      queue.pop_back();
      for (const auto& [u, same] : next[t]) {
        const int want = flip[t] ^ (same ? 1 : 0);
        const auto it = flip.find(u);
        if (it == flip.end()) {
          flip[u] = want;
          part.push_back(u);
          queue.push_back(u);
        } else if (it->second != want) {
          throw std::invalid_argument(fmt::format("the part of triangle {} cannot be oriented (a Moebius-like surface)", seed + 1));
        }
      }
    }
    std::size_t flipped = 0;
    for (std::size_t t : part) flipped += static_cast<std::size_t>(flip[t]);
    if (2 * flipped > part.size())
      for (std::size_t t : part) flip[t] ^= 1;
    for (std::size_t t : part) turned += static_cast<std::size_t>(flip[t]);
  }
  for (std::size_t t : valid) {
    std::array<int, 3> tri = soup.triangles[t];
    if (flip[t]) std::swap(tri[1], tri[2]);
    r.mesh.triangles.push_back(tri);
  }
  // only the vertices still used, in their first-use order
  std::map<int, int> remap;
  for (auto& tri : r.mesh.triangles)
    for (int& v : tri) {
      const auto [it, fresh] = remap.emplace(v, static_cast<int>(r.mesh.vertices.size()));
      if (fresh) r.mesh.vertices.push_back(soup.vertices[static_cast<std::size_t>(v)]);
      v = it->second;
    }
  if (turned > 0) r.actions.push_back(fmt::format("turned {} triangle(s) to the orientation of most of their connected part", turned));
  return r;
}

}  // namespace st::dem
