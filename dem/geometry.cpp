#include "dem/geometry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.hpp"

namespace st::dem {

namespace {
/// The dual's vertices and edges and the vertices' planes of `pl` (ConvexPolyhedron::Planes::violated),
/// from the mesh and each triangle's plane.
void build_plane_climb(ConvexPolyhedron::Planes& pl, const TriMesh& mesh, const std::vector<int>& plane_of);
}  // namespace

Quat random_orientation(std::mt19937& rng) {
  auto u = [&] { return static_cast<double>(rng()) / 4294967296.0; };
  const double u1 = u(), u2 = 2.0 * M_PI * u(), u3 = 2.0 * M_PI * u();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)).normalized();
}

double surface_area(const TriMesh& m) {
  double a = 0.0;
  for (const auto& t : m.triangles)
    a += 0.5 * (m.vertices[static_cast<std::size_t>(t[1])] - m.vertices[static_cast<std::size_t>(t[0])])
                   .cross(m.vertices[static_cast<std::size_t>(t[2])] - m.vertices[static_cast<std::size_t>(t[0])])
                   .norm();
  return a;
}

MassProperties mass_properties(const TriMesh& mesh) {
  // Integrals of 1, x, x x^T over the solid as sums over signed tetrahedra (0, a, b, c).
  double vol = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[static_cast<std::size_t>(t[0])], &b = mesh.vertices[static_cast<std::size_t>(t[1])],
               &c = mesh.vertices[static_cast<std::size_t>(t[2])];
    const double v6 = a.dot(b.cross(c));  // 6 x signed volume
    vol += v6 / 6.0;
    first += v6 / 24.0 * (a + b + c);
    // integral of x x^T over the tetrahedron: V/20 (sum_i x_i x_i^T + (sum x_i)(sum x_i)^T), with x_0 = 0
    const Vec3 s = a + b + c;
    second += v6 / 120.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(vol > 0.0)) throw std::invalid_argument(fmt::format("mesh encloses a non-positive volume ({:.3g} m3): open or inward-oriented", vol));
  MassProperties mp;
  mp.volume = vol;
  mp.centroid = first / vol;
  const Mat3 cov = second - vol * mp.centroid * mp.centroid.transpose();  // about the centroid
  mp.inertia = cov.trace() * Mat3::Identity() - cov;
  return mp;
}

ConvexPolyhedron ConvexPolyhedron::from_mesh(const TriMesh& mesh, Quat* rot_out, Vec3* off_out) {
  const MassProperties mp = mass_properties(mesh);
  Eigen::SelfAdjointEigenSolver<Mat3> es(mp.inertia);
  Mat3 r = es.eigenvectors();
  if (r.determinant() < 0.0) r.col(2) *= -1.0;
  ConvexPolyhedron p;
  p.m_mesh.triangles = mesh.triangles;
  for (const Vec3& v : mesh.vertices) p.m_mesh.vertices.push_back(r.transpose() * (v - mp.centroid));
  p.m_volume = mp.volume;
  p.m_inertia = es.eigenvalues();
  for (const Vec3& v : p.m_mesh.vertices) p.m_radius = std::max(p.m_radius, v.norm());
  for (const Vec3& v : p.m_mesh.vertices) p.m_vertex_mean += v;
  p.m_vertex_mean /= static_cast<double>(p.m_mesh.vertices.size());
  std::set<std::pair<int, int>> edges;
  for (const auto& t : p.m_mesh.triangles) {
    const Vec3 &a = p.m_mesh.vertices[static_cast<std::size_t>(t[0])], &b = p.m_mesh.vertices[static_cast<std::size_t>(t[1])],
               &c = p.m_mesh.vertices[static_cast<std::size_t>(t[2])];
    const Vec3 n = (b - a).cross(c - a);
    if (!(n.norm() > 0.0)) throw std::invalid_argument("polyhedron mesh has a degenerate triangle");
    p.m_normals.push_back(n.normalized());
    for (int k = 0; k < 3; ++k) {
      const int i = t[static_cast<std::size_t>(k)], j = t[static_cast<std::size_t>((k + 1) % 3)];
      edges.insert({std::min(i, j), std::max(i, j)});
    }
    // convexity: every vertex on the inner side of every face plane
  }
  const double tol = 1e-9 * p.m_radius;
  for (std::size_t f = 0; f < p.m_normals.size(); ++f) {
    const double d = p.m_normals[f].dot(p.m_mesh.vertices[static_cast<std::size_t>(p.m_mesh.triangles[f][0])]);
    for (const Vec3& v : p.m_mesh.vertices)
      if (p.m_normals[f].dot(v) > d + tol) throw std::invalid_argument("polyhedron mesh is not convex");
  }
  for (const auto& e : edges) p.m_edges.push_back({e.first, e.second});
  // the distinct planes: a triangle whose plane is already there (normals within 1e-12, offsets within
  // 1e-12 of the radius) adds nothing to the half-space intersection the body is
  std::vector<int> plane_of(p.m_normals.size(), -1);  // each triangle's distinct plane
  for (std::size_t f = 0; f < p.m_normals.size(); ++f) {
    const Vec3& n = p.m_normals[f];
    const double d = n.dot(p.m_mesh.vertices[static_cast<std::size_t>(p.m_mesh.triangles[f][0])]);
    for (std::size_t k = 0; k < p.m_planes.size() && plane_of[f] < 0; ++k)
      if (std::abs(p.m_planes.nx[k] - n.x()) < 1e-12 && std::abs(p.m_planes.ny[k] - n.y()) < 1e-12 &&
          std::abs(p.m_planes.nz[k] - n.z()) < 1e-12 && std::abs(p.m_planes.offset[k] - d) < 1e-12 * p.m_radius)
        plane_of[f] = static_cast<int>(k);
    if (plane_of[f] >= 0) continue;
    plane_of[f] = static_cast<int>(p.m_planes.size());
    p.m_planes.nx.push_back(n.x());
    p.m_planes.ny.push_back(n.y());
    p.m_planes.nz.push_back(n.z());
    p.m_planes.offset.push_back(d);
  }
  build_plane_climb(p.m_planes, p.m_mesh, plane_of);
  // neighbours for the hill-climbing support, and its start vertices
  const std::size_t nv = p.m_mesh.vertices.size();
  std::vector<std::vector<int>> nb(nv);
  for (const auto& e : p.m_edges) {
    nb[static_cast<std::size_t>(e[0])].push_back(e[1]);
    nb[static_cast<std::size_t>(e[1])].push_back(e[0]);
  }
  p.m_adj_start.assign(1, 0);
  for (const auto& list : nb) {
    p.m_adj.insert(p.m_adj.end(), list.begin(), list.end());
    p.m_adj_start.push_back(static_cast<int>(p.m_adj.size()));
  }
  for (int k = 0; k < 14; ++k) {
    Vec3 d = k < 6 ? Vec3::Unit(k / 2) * (k % 2 ? -1.0 : 1.0)
                   : Vec3((k - 6) & 1 ? -1.0 : 1.0, (k - 6) & 2 ? -1.0 : 1.0, (k - 6) & 4 ? -1.0 : 1.0);
    p.m_climb_starts.push_back(p.support(d));
  }
  if (rot_out) *rot_out = Quat(r);
  if (off_out) *off_out = mp.centroid;
  return p;
}

double ConvexPolyhedron::equivalent_radius() const { return std::cbrt(3.0 * m_volume / (4.0 * M_PI)); }

int ConvexPolyhedron::Planes::violated(const Vec3& p, int start) const {
  if (adj_start.size() != size() + 1 || start < 0 || static_cast<std::size_t>(start) >= size()) return -1;
  auto beyond = [&](std::size_t k) { return offset[k] - (nx[k] * p.x() + ny[k] * p.y() + nz[k] * p.z()) <= 0.0; };
  auto height = [&](std::size_t k) { return ux[k] * p.x() + uy[k] * p.y() + uz[k] * p.z(); };
  auto at = static_cast<std::size_t>(start);
  if (beyond(at)) return start;
  double best = height(at);
  for (bool moved = true; moved;) {  // u . p rises with every move: it ends
    moved = false;
    std::size_t next = at;
    for (int e = adj_start[at]; e < adj_start[at + 1]; ++e) {
      const auto k = static_cast<std::size_t>(adj[static_cast<std::size_t>(e)]);
      const double h = height(k);
      if (!(h > best)) continue;
      if (beyond(k)) return static_cast<int>(k);
      best = h;
      next = k;
      moved = true;
    }
    at = next;
  }
  return -1;
}

namespace {
void build_plane_climb(ConvexPolyhedron::Planes& pl, const TriMesh& mesh, const std::vector<int>& plane_of) {
  const std::size_t n = pl.size();
  pl.ux.resize(n);
  pl.uy.resize(n);
  pl.uz.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (!(pl.offset[k] > 0.0)) {  // the centroid on a face plane: no dual, every query a scan
      pl.adj_start.clear();
      pl.adj.clear();
      pl.of_vertex.clear();
      pl.vertex_start.clear();
      pl.vertex_planes.clear();
      pl.plane_triangle.clear();
      return;
    }
    pl.ux[k] = pl.nx[k] / pl.offset[k];
    pl.uy[k] = pl.ny[k] / pl.offset[k];
    pl.uz[k] = pl.nz[k] / pl.offset[k];
  }
  // planes across each mesh edge (the triangles on its two sides), and a plane through each vertex
  std::map<std::pair<int, int>, std::vector<int>> sides;
  pl.of_vertex.assign(mesh.vertices.size(), -1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.triangles[t][static_cast<std::size_t>(c)], b = mesh.triangles[t][static_cast<std::size_t>((c + 1) % 3)];
      sides[{std::min(a, b), std::max(a, b)}].push_back(plane_of[t]);
      if (pl.of_vertex[static_cast<std::size_t>(a)] < 0) pl.of_vertex[static_cast<std::size_t>(a)] = plane_of[t];
    }
  pl.plane_triangle.assign(n, -1);
  for (std::size_t t = mesh.triangles.size(); t-- > 0;) pl.plane_triangle[static_cast<std::size_t>(plane_of[t])] = static_cast<int>(t);
  std::vector<std::set<int>> through(mesh.vertices.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int a : mesh.triangles[t]) through[static_cast<std::size_t>(a)].insert(plane_of[t]);
  pl.vertex_start.assign(1, 0);
  pl.vertex_planes.clear();
  for (const auto& list : through) {
    pl.vertex_planes.insert(pl.vertex_planes.end(), list.begin(), list.end());
    pl.vertex_start.push_back(static_cast<int>(pl.vertex_planes.size()));
  }
  std::vector<std::set<int>> nb(n);
  for (const auto& [edge, planes] : sides)
    for (int a : planes)
      for (int b : planes)
        if (a != b) nb[static_cast<std::size_t>(a)].insert(b);
  pl.adj_start.assign(1, 0);
  pl.adj.clear();
  for (const auto& list : nb) {
    pl.adj.insert(pl.adj.end(), list.begin(), list.end());
    pl.adj_start.push_back(static_cast<int>(pl.adj.size()));
  }
}
}  // namespace

int ConvexPolyhedron::support_in(const std::vector<Vec3>& v, const Vec3& d) const { return support_in(v, d, -1); }

int farthest_along(const std::vector<Vec3>& v, const Vec3& d) {
  int best = 0;
  double bd = v[0].dot(d);
  for (std::size_t k = 1; k < v.size(); ++k) {
    const double s = v[k].dot(d);
    if (s > bd) {
      bd = s;
      best = static_cast<int>(k);
    }
  }
  return best;
}

int ConvexPolyhedron::support_in(const std::vector<Vec3>& v, const Vec3& d, int start) const {
  if (v.size() <= 32 || m_climb_starts.empty()) return farthest_along(v, d);
  if (start >= static_cast<int>(v.size())) start = -1;  // not a vertex of this shape: its own starts
  int best = start >= 0 ? start : m_climb_starts[0];
  double bd = v[static_cast<std::size_t>(best)].dot(d);
  for (std::size_t k = 1; start < 0 && k < m_climb_starts.size(); ++k) {
    const double s = v[static_cast<std::size_t>(m_climb_starts[k])].dot(d);
    if (s > bd) {
      bd = s;
      best = m_climb_starts[k];
    }
  }
  for (bool moved = true; moved;) {
    moved = false;
    const auto b = static_cast<std::size_t>(best);
    for (int e = m_adj_start[b]; e < m_adj_start[b + 1]; ++e) {
      const int u = m_adj[static_cast<std::size_t>(e)];
      const double s = v[static_cast<std::size_t>(u)].dot(d);
      if (s > bd) {
        bd = s;
        best = u;
        moved = true;
      }
    }
  }
  return best;
}

void ConvexPolyhedron::cap(const std::vector<Vec3>& v, const Vec3& d, double limit, int start, std::vector<int>& out) const {
  out.clear();
  const auto s = static_cast<std::size_t>(start);
  if (m_adj_start.size() != v.size() + 1) {  // no mesh of this size: a scan
    for (std::size_t k = 0; k < v.size(); ++k)
      if (d.dot(v[k]) >= limit) out.push_back(static_cast<int>(k));
    return;
  }
  if (!(d.dot(v[s]) >= limit)) return;
  thread_local std::vector<std::uint32_t> mark;  // visit stamps: no clearing per call
  thread_local std::uint32_t stamp = 0;
  if (mark.size() < v.size()) mark.assign(v.size(), 0);
  if (++stamp == 0) {
    std::fill(mark.begin(), mark.end(), 0);
    stamp = 1;
  }
  out.push_back(start);
  mark[s] = stamp;
  for (std::size_t q = 0; q < out.size(); ++q) {
    const auto b = static_cast<std::size_t>(out[q]);
    for (int e = m_adj_start[b]; e < m_adj_start[b + 1]; ++e) {
      const auto u = static_cast<std::size_t>(m_adj[static_cast<std::size_t>(e)]);
      if (mark[u] == stamp) continue;
      mark[u] = stamp;
      if (d.dot(v[u]) >= limit) out.push_back(static_cast<int>(u));
    }
  }
}

int ConvexPolyhedron::support(const Vec3& d) const { return farthest_along(m_mesh.vertices, d); }

TriMesh ellipsoid(double a, double b, double c, int n_phi, int n_theta) {
  if (n_phi < 3 || n_theta < 2) throw std::invalid_argument("uv sphere: at least 3 segments and 2 rings");
  if (!(a > 0 && b > 0 && c > 0)) throw std::invalid_argument("ellipsoid: positive diameters");
  TriMesh m;
  m.vertices.push_back(Vec3(0, 0, 0.5 * c));  // north pole
  for (int i = 1; i < n_theta; ++i) {
    const double th = M_PI * i / n_theta;
    for (int j = 0; j < n_phi; ++j) {
      const double ph = 2.0 * M_PI * j / n_phi;
      m.vertices.push_back(Vec3(0.5 * a * std::sin(th) * std::cos(ph), 0.5 * b * std::sin(th) * std::sin(ph), 0.5 * c * std::cos(th)));
    }
  }
  m.vertices.push_back(Vec3(0, 0, -0.5 * c));  // south pole
  const int south = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * n_phi + (j % n_phi); };
  for (int j = 0; j < n_phi; ++j) m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < n_theta; ++i)
    for (int j = 0; j < n_phi; ++j) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (int j = 0; j < n_phi; ++j) m.triangles.push_back({south, ring(n_theta - 1, j + 1), ring(n_theta - 1, j)});
  return m;
}

TriMesh uv_sphere(double d, int n_phi, int n_theta) { return ellipsoid(d, d, d, n_phi, n_theta); }

TriMesh box(double a, double b, double c) {
  TriMesh m;
  for (int k = 0; k < 8; ++k)
    m.vertices.push_back(Vec3((k & 1 ? 0.5 : -0.5) * a, (k & 2 ? 0.5 : -0.5) * b, (k & 4 ? 0.5 : -0.5) * c));
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

TriMesh read_stl(const std::string& path, double scale) {
  TriMesh m = read_stl_soup(path, scale);
  std::erase_if(m.triangles, [](const std::array<int, 3>& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; });
  return m;
}

TriMesh read_stl_soup(const std::string& path, double scale) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open STL file '" + path + "'");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<Vec3> soup;
  bool binary = true;
  if (data.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, data.data() + 80, 4);
    binary = data.size() == 84 + 50ull * count;
  } else {
    binary = false;
  }
  if (binary) {
    std::uint32_t count = 0;
    std::memcpy(&count, data.data() + 80, 4);
    for (std::uint32_t t = 0; t < count; ++t)
      for (int k = 0; k < 3; ++k) {
        float xyz[3];
        std::memcpy(xyz, data.data() + 84 + 50ull * t + 12 + 12ull * static_cast<unsigned>(k), 12);
        soup.push_back(scale * Vec3(xyz[0], xyz[1], xyz[2]));
      }
  } else {
    std::istringstream ss(data);
    std::string word;
    while (ss >> word)
      if (word == "vertex") {
        double x, y, z;
        if (!(ss >> x >> y >> z)) throw std::runtime_error("STL file '" + path + "': a vertex without three numbers");
        soup.push_back(scale * Vec3(x, y, z));
      }
    if (soup.empty() || soup.size() % 3) throw std::runtime_error("STL file '" + path + "': no triangles (ASCII or binary)");
  }
  Vec3 lo = soup.front(), hi = soup.front();
  for (const Vec3& v : soup) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double tol = 1e-9 * std::max((hi - lo).norm(), 1e-300);
  TriMesh m;
  std::map<std::array<long long, 3>, int> index;
  auto key = [&](const Vec3& v) {
    return std::array<long long, 3>{std::llround(v.x() / tol), std::llround(v.y() / tol), std::llround(v.z() / tol)};
  };
  for (std::size_t t = 0; t + 2 < soup.size(); t += 3) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const Vec3& v = soup[t + static_cast<std::size_t>(k)];
      auto [it, fresh] = index.emplace(key(v), static_cast<int>(m.vertices.size()));
      if (fresh) m.vertices.push_back(v);
      tri[static_cast<std::size_t>(k)] = it->second;
    }
    m.triangles.push_back(tri);
  }
  return m;
}

void write_stl(std::ostream& o, const TriMesh& mesh) {
  char header[80] = {};
  std::snprintf(header, sizeof header, "sintertwin dem mesh");
  o.write(header, 80);
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  o.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[static_cast<std::size_t>(t[0])], &b = mesh.vertices[static_cast<std::size_t>(t[1])],
               &c = mesh.vertices[static_cast<std::size_t>(t[2])];
    const Vec3 n = (b - a).cross(c - a).normalized();
    float buf[12] = {float(n.x()), float(n.y()), float(n.z()), float(a.x()), float(a.y()), float(a.z()),
                     float(b.x()), float(b.y()), float(b.z()), float(c.x()), float(c.y()), float(c.z())};
    o.write(reinterpret_cast<const char*>(buf), 48);
    const std::uint16_t attr = 0;
    o.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

void write_stl(const std::string& path, const TriMesh& mesh) {
  core::write_file_atomically(path, [&](std::ostream& o) { write_stl(o, mesh); });
}

}  // namespace st::dem
