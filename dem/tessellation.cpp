#include "dem/tessellation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace st::dem {

namespace {

bool lexicographic_less(const Vec3& a, const Vec3& b) {
  if (a.x() != b.x()) return a.x() < b.x();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.z() < b.z();
}

/// The point of edge ab on the plane n.x = d, computed from the end points in a fixed order so that
/// the two faces sharing the edge get the same bits.
Vec3 edge_point(const Vec3& a, const Vec3& b, const Vec3& n, double d) {
  const bool swap = lexicographic_less(b, a);
  const Vec3& p = swap ? b : a;
  const Vec3& q = swap ? a : b;
  const double dp = n.dot(p) - d, dq = n.dot(q) - d;
  return p + (dp / (dp - dq)) * (q - p);
}

}  // namespace

ConvexCell ConvexCell::from_mesh(const TriMesh& mesh) {
  ConvexCell c;
  double r = 0.0;
  for (const Vec3& v : mesh.vertices) r = std::max(r, v.norm());
  c.m_scale = r > 0.0 ? r : 1.0;
  for (const auto& t : mesh.triangles)
    c.m_faces.push_back({mesh.vertices[static_cast<std::size_t>(t[0])], mesh.vertices[static_cast<std::size_t>(t[1])],
                         mesh.vertices[static_cast<std::size_t>(t[2])]});
  return c;
}

bool ConvexCell::clip(const Vec3& normal, double offset) {
  const double len = normal.norm();
  if (!(len > 0.0)) throw std::invalid_argument("ConvexCell::clip: zero plane normal");
  const Vec3 n = normal / len;
  const double d = offset / len;
  const double eps = 1e-12 * m_scale;
  bool any_out = false, any_in = false;
  for (const auto& f : m_faces)
    for (const Vec3& v : f) {
      const double s = n.dot(v) - d;
      any_out |= s > eps;
      any_in |= s < -eps;
    }
  if (!any_out) return false;
  if (!any_in) {
    m_faces.clear();
    return true;
  }
  std::vector<std::vector<Vec3>> kept;
  std::vector<Vec3> cap;
  for (const auto& f : m_faces) {
    std::vector<Vec3> out;
    const std::size_t m = f.size();
    for (std::size_t k = 0; k < m; ++k) {
      const Vec3& p = f[k];
      const Vec3& q = f[(k + 1) % m];
      const double sp = n.dot(p) - d, sq = n.dot(q) - d;
      if (sp <= eps) out.push_back(p);
      if (std::abs(sp) <= eps) cap.push_back(p);
      // a crossing only between a vertex strictly inside and one strictly outside; a vertex on the
      // plane is its own crossing point
      if ((sp < -eps && sq > eps) || (sp > eps && sq < -eps)) {
        const Vec3 x = edge_point(p, q, n, d);
        out.push_back(x);
        cap.push_back(x);
      }
    }
    if (out.size() >= 3) kept.push_back(std::move(out));
  }
  m_faces = std::move(kept);
  // the cap: the crossing points, without duplicates, ordered counter-clockwise seen from +n
  std::vector<Vec3> pts;
  for (const Vec3& p : cap) {
    bool dup = false;
    for (const Vec3& q : pts) dup |= (p - q).norm() <= 1e-10 * m_scale;
    if (!dup) pts.push_back(p);
  }
  if (pts.size() >= 3) {
    Vec3 centre = Vec3::Zero();
    for (const Vec3& p : pts) centre += p;
    centre /= static_cast<double>(pts.size());
    const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
    std::sort(pts.begin(), pts.end(), [&](const Vec3& a, const Vec3& b) {
      return std::atan2((a - centre).dot(w), (a - centre).dot(u)) < std::atan2((b - centre).dot(w), (b - centre).dot(u));
    });
    m_faces.push_back(std::move(pts));
  }
  return true;
}

double ConvexCell::max_distance(const Vec3& p) const {
  double r = 0.0;
  for (const auto& f : m_faces)
    for (const Vec3& v : f) r = std::max(r, (v - p).norm());
  return r;
}

TriMesh ConvexCell::mesh() const {
  TriMesh m;
  const double tol = 1e-10 * m_scale;
  auto index = [&](const Vec3& p) {
    for (std::size_t k = 0; k < m.vertices.size(); ++k)
      if ((m.vertices[k] - p).norm() <= tol) return static_cast<int>(k);
    m.vertices.push_back(p);
    return static_cast<int>(m.vertices.size()) - 1;
  };
  for (const auto& f : m_faces) {
    std::vector<int> loop;
    for (const Vec3& p : f) {
      const int i = index(p);
      if (loop.empty() || (loop.back() != i && loop.front() != i)) loop.push_back(i);
    }
    // drop vertices on the straight line through their neighbours: a cut through two coplanar
    // triangles of the parent (a UV-sphere quad) crosses their diagonal there; the point stays a
    // vertex of the faces beside it, so the surface stays closed (a T-junction, no area lost)
    for (bool changed = true; changed && loop.size() > 3;) {
      changed = false;
      for (std::size_t k = 0; k < loop.size() && loop.size() > 3; ++k) {
        const Vec3& a = m.vertices[static_cast<std::size_t>(loop[(k + loop.size() - 1) % loop.size()])];
        const Vec3& b = m.vertices[static_cast<std::size_t>(loop[k])];
        const Vec3& c = m.vertices[static_cast<std::size_t>(loop[(k + 1) % loop.size()])];
        const double len = (c - a).norm();
        if (len > 0.0 && (b - a).cross(c - a).norm() / len <= 1e-11 * m_scale) {
          loop.erase(loop.begin() + static_cast<long>(k));
          changed = true;
        }
      }
    }
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
      const Vec3& a = m.vertices[static_cast<std::size_t>(loop[0])];
      const Vec3& b = m.vertices[static_cast<std::size_t>(loop[k])];
      const Vec3& c = m.vertices[static_cast<std::size_t>(loop[k + 1])];
      if ((b - a).cross(c - a).norm() <= 1e-20 * m_scale * m_scale) continue;  // collinear: no area
      m.triangles.push_back({loop[0], loop[k], loop[k + 1]});
    }
  }
  return m;
}

std::vector<Vec3> random_seeds_inside(const TriMesh& convex, int count, std::mt19937& rng) {
  if (convex.vertices.empty()) throw std::invalid_argument("random_seeds_inside: empty mesh");
  Vec3 lo = convex.vertices[0], hi = convex.vertices[0];
  for (const Vec3& v : convex.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  std::vector<std::pair<Vec3, double>> planes;
  for (const auto& t : convex.triangles) {
    const Vec3 &a = convex.vertices[static_cast<std::size_t>(t[0])], &b = convex.vertices[static_cast<std::size_t>(t[1])],
               &c = convex.vertices[static_cast<std::size_t>(t[2])];
    const Vec3 n = (b - a).cross(c - a).normalized();
    planes.emplace_back(n, n.dot(a));
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> seeds;
  for (long tries = 0; static_cast<int>(seeds.size()) < count; ++tries) {
    if (tries > 1000L * count + 1000) throw std::runtime_error("random_seeds_inside: the mesh encloses (almost) no volume");
    const Vec3 p(lo.x() + u(rng) * (hi.x() - lo.x()), lo.y() + u(rng) * (hi.y() - lo.y()), lo.z() + u(rng) * (hi.z() - lo.z()));
    bool inside = true;
    for (const auto& [n, d] : planes) inside &= n.dot(p) < d;
    if (inside) seeds.push_back(p);
  }
  return seeds;
}

std::vector<TriMesh> voronoi_cells(const TriMesh& parent, const std::vector<Vec3>& seeds) {
  std::vector<TriMesh> out;
  const ConvexCell whole = ConvexCell::from_mesh(parent);
  std::vector<std::size_t> order(seeds.size());
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    ConvexCell cell = whole;
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return (seeds[a] - seeds[i]).squaredNorm() < (seeds[b] - seeds[i]).squaredNorm();
    });
    for (std::size_t j : order) {
      if (j == i) continue;
      const Vec3 n = seeds[j] - seeds[i];
      if (0.5 * n.norm() > cell.max_distance(seeds[i])) break;  // no farther seed reaches the cell
      if (n.squaredNorm() == 0.0) {
        if (j < i) cell = ConvexCell();  // a duplicate seed: the first one keeps the cell
        continue;
      }
      cell.clip(n, n.dot(0.5 * (seeds[i] + seeds[j])));
      if (cell.empty()) break;
    }
    out.push_back(cell.empty() ? TriMesh{} : cell.mesh());
  }
  return out;
}

std::vector<Fragment> tessellate(const TriMesh& parent, const TessellationOptions& options) {
  if (options.seeds < 1) throw std::invalid_argument("tessellate: at least one seed");
  std::mt19937 rng(options.seed);
  std::vector<Vec3> seeds = random_seeds_inside(parent, options.seeds, rng);
  std::vector<Fragment> fragments;
  for (;;) {
    const std::vector<TriMesh> cells = voronoi_cells(parent, seeds);
    fragments.clear();
    double total = 0.0;
    for (const TriMesh& c : cells) {
      Fragment f;
      f.mesh = c;
      if (!c.triangles.empty()) {
        const MassProperties mp = mass_properties(c);
        f.volume = mp.volume;
        f.centroid = mp.centroid;
      }
      total += f.volume;
      fragments.push_back(std::move(f));
    }
    std::size_t smallest = 0;
    for (std::size_t k = 1; k < fragments.size(); ++k)
      if (fragments[k].volume < fragments[smallest].volume) smallest = k;
    const double mean = total / static_cast<double>(fragments.size());
    if (fragments.size() <= 1 || fragments[smallest].volume >= options.min_volume_fraction * mean) break;
    seeds.erase(seeds.begin() + static_cast<long>(smallest));  // merge the sliver into its neighbours
  }
  return fragments;
}

int seeds_for_fraction(double parent_mass, double fraction_mean_mass) {
  if (!(parent_mass > 0.0) || !(fraction_mean_mass > 0.0)) throw std::invalid_argument("seeds_for_fraction: masses must be positive");
  return std::max(1, static_cast<int>(std::lround(parent_mass / fraction_mean_mass)));
}

}  // namespace st::dem
