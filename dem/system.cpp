#include "dem/system.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <type_traits>

#include "dem/spatial_order.hpp"

namespace st::dem {

namespace {
/// body(i) for i in [0, n): on the team's threads when `parallel` (chunks of `chunk` indices handed out in
/// turn, so a thread that finishes early takes more), else in a plain loop.
template <class F>
void parallel_for(std::size_t n, TeamSlot& team, int threads, bool parallel, std::size_t chunk, F&& body) {
  if (!parallel || threads < 2) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  chunk = std::max<std::size_t>(1, chunk);
  std::atomic<std::size_t> next{0};
  team.get(threads).run([&](int) {
    for (std::size_t lo; (lo = next.fetch_add(chunk, std::memory_order_relaxed)) < n;)
      for (std::size_t i = lo; i < std::min(n, lo + chunk); ++i) body(i);
  });
}

/// body(t, lo, hi) for each share t of `cut` (particles cut[t] .. cut[t + 1]): thread t of the team takes
/// share t when `parallel`, else the shares run one after the other in their order (the same numbers
/// either way).
template <class F>
void for_shares(const std::vector<std::size_t>& cut, TeamSlot& team, bool parallel, F&& body) {
  const std::size_t shares = cut.size() - 1;
  if (!parallel || shares < 2) {
    for (std::size_t t = 0; t < shares; ++t) body(t, cut[t], cut[t + 1]);
    return;
  }
  ThreadTeam& crew = team.get(static_cast<int>(shares));
  const auto size = static_cast<std::size_t>(crew.size());
  crew.run([&](int thread) {
    for (auto t = static_cast<std::size_t>(thread); t < shares; t += size) body(t, cut[t], cut[t + 1]);
  });
}

/// `shares` shares of n particles of (nearly) equal count, as contiguous ranges.
void even_cuts(std::size_t n, std::size_t shares, std::vector<std::size_t>& cut) {
  cut.resize(shares + 1);
  for (std::size_t t = 0; t <= shares; ++t) cut[t] = n * t / shares;
}

/// The pair list's cell: as wide as the largest bounding diameter inflated by the skin [m].
double list_cell(double rmax, double skin) { return 2.0 * (rmax + 0.5 * skin); }

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace

// ------------------------------------------------------------------------------------------ materials

int MaterialTable::add(const std::string& name, double density, double shear, double nu) {
  if (find(name) >= 0) throw std::invalid_argument("material '" + name + "' defined twice");
  // (a rigid material: G = E = infinity)
  if (!(shear > 0.0) || !(nu > -1.0 && nu <= 0.5)) throw std::invalid_argument("material '" + name + "': G > 0 and -1 < nu <= 0.5");
  Material m;
  m.name = name;
  m.density = density;
  m.shear = shear;
  m.poisson = nu;
  m.youngs = youngs_from_shear(shear, nu);
  m_materials.push_back(m);
  return static_cast<int>(m_materials.size()) - 1;
}

int MaterialTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < m_materials.size(); ++i)
    if (m_materials[i].name == name) return static_cast<int>(i);
  return -1;
}

void MaterialTable::set_pair(int a, int b, double e, double mu_s, double mu_r) {
  const Material &ma = material(a), &mb = material(b);
  if (ma.rigid() && mb.rigid())
    throw std::invalid_argument("materials '" + ma.name + "' and '" + mb.name + "' are both rigid: they cannot touch");
  const double es = effective_youngs(ma.youngs, ma.poisson, mb.youngs, mb.poisson);
  // eq. 2.55 with the mean Poisson's ratio of the pair (a rigid wall's nu does not enter E*: the particle's)
  const double nu = ma.rigid() ? mb.poisson : mb.rigid() ? ma.poisson : 0.5 * (ma.poisson + mb.poisson);
  const double gs = es / (2.0 * (1.0 + nu));
  const double gm = effective_shear_mindlin(ma.shear, ma.poisson, mb.shear, mb.poisson);
  const PairParameters p = PairParameters::from_targets(es, gs, e, mu_s, mu_r, gm);
  m_pairs[{std::min(a, b), std::max(a, b)}] = p;
}

const PairParameters& MaterialTable::pair(int a, int b) const {
  const auto it = m_pairs.find({std::min(a, b), std::max(a, b)});
  if (it == m_pairs.end())
    throw std::out_of_range("no interaction parameters for the pair " + material(a).name + " - " + material(b).name);
  return it->second;
}

// ------------------------------------------------------------------------------------------ templates

ParticleTemplate ParticleTemplate::make(std::string name, int material, Shape shape, double density, const MaterialTable& mats) {
  ParticleTemplate t;
  t.name = std::move(name);
  t.material = material;
  t.shape = std::move(shape);
  t.size_class = named_size(t.name);
  t.density = density > 0.0 ? density : mats.material(material).density;
  if (!(t.density > 0.0)) throw std::invalid_argument("template '" + t.name + "': no density");
  if (t.shape.is_sphere()) {
    if (!(t.shape.sphere_radius > 0.0)) throw std::invalid_argument("template '" + t.name + "': sphere radius must be positive");
    t.mass = t.density * t.shape.volume();
    const double i = 0.4 * t.mass * t.shape.sphere_radius * t.shape.sphere_radius;
    t.inertia = Vec3(i, i, i);
  } else {
    t.mass = t.density * t.shape.polyhedron->volume();
    t.inertia = t.density * t.shape.polyhedron->principal_inertia();
  }
  return t;
}

double ParticleTemplate::density_for_mass(const Shape& shape, double mass) { return mass / shape.volume(); }

double ParticleTemplate::named_size(const std::string& name) {
  try {
    std::size_t used = 0;
    const double mm = std::stod(name, &used);
    return used > 0 && mm > 0.0 ? mm * 1e-3 : 0.0;
  } catch (const std::exception&) {
    return 0.0;
  }
}

// ------------------------------------------------------------------------------------------ walls

Vec3 WallMotion::offset_at(double t) const {
  if (kind == Kind::oscillation) return amplitude * std::sin(omega * t);
  if (kind == Kind::path && waypoints.size() >= 2 && speed != 0.0) {
    double length = 0.0;
    for (std::size_t k = 0; k < waypoints.size(); ++k) length += (waypoints[(k + 1) % waypoints.size()] - waypoints[k]).norm();
    double s = std::fmod(speed * t, length);
    if (s < 0.0) s += length;
    for (std::size_t k = 0; k < waypoints.size(); ++k) {
      const Vec3 a = waypoints[k], b = waypoints[(k + 1) % waypoints.size()];
      const double l = (b - a).norm();
      if (s <= l) return l > 0.0 ? Vec3(a + (s / l) * (b - a)) : a;
      s -= l;
    }
    return waypoints.front();
  }
  if (kind == Kind::translation) return velocity * t;
  return Vec3::Zero();
}

Vec3 WallMotion::velocity_at_time(double t) const {
  if (kind == Kind::translation) return velocity;
  if (kind == Kind::oscillation) return amplitude * omega * std::cos(omega * t);
  if (kind == Kind::path) {
    const double h = 1e-7;
    return (offset_at(t + h) - offset_at(t - h)) / (2.0 * h);
  }
  return Vec3::Zero();
}

Vec3 Wall::velocity_at(const Vec3& p) const {
  switch (motion.kind) {
    case WallMotion::Kind::fixed: return Vec3::Zero();
    case WallMotion::Kind::conveyor: return motion.velocity;
    case WallMotion::Kind::translation:
    case WallMotion::Kind::oscillation:
    case WallMotion::Kind::path: return current_velocity;
    case WallMotion::Kind::rotation: return motion.omega * motion.axis.cross(p - motion.axis_point);
  }
  return Vec3::Zero();
}

Wall System::plane(std::string name, int material, const Vec3& point, const Vec3& n) {
  Wall w;
  w.name = std::move(name);
  w.material = material;
  w.is_plane = true;
  w.plane_normal = n.normalized();
  w.plane_offset = w.plane_normal.dot(point);
  return w;
}

Wall System::mesh_wall(std::string name, int material, TriMesh mesh) {
  Wall w;
  w.name = std::move(name);
  w.material = material;
  w.mesh = std::move(mesh);
  for (const auto& t : w.mesh.triangles) {
    const Vec3 &a = w.mesh.vertices[static_cast<std::size_t>(t[0])], &b = w.mesh.vertices[static_cast<std::size_t>(t[1])],
               &c = w.mesh.vertices[static_cast<std::size_t>(t[2])];
    w.normals.push_back((b - a).cross(c - a).normalized());
  }
  return w;
}

Wall System::solid_wall(std::string name, int material, const std::vector<TriMesh>& solids) {
  TriMesh all;
  std::vector<WallPiece> pieces;
  for (std::size_t k = 0; k < solids.size(); ++k) {
    const TriMesh& m = solids[k];
    auto fail = [&](const std::string& why) { throw std::invalid_argument(fmt::format("solid {} of the wall: {}", k, why)); };
    if (m.vertices.size() < 4 || m.triangles.size() < 4) fail("fewer than 4 vertices or triangles");
    // closed: every directed edge has its reverse exactly once
    std::map<std::pair<int, int>, int> edges;
    for (const auto& t : m.triangles)
      for (int e = 0; e < 3; ++e) ++edges[{t[static_cast<std::size_t>(e)], t[static_cast<std::size_t>((e + 1) % 3)]}];
    for (const auto& [e, count] : edges)
      if (count != 1 || edges.count({e.second, e.first}) == 0 || edges.at({e.second, e.first}) != 1)
        fail(fmt::format("not closed (edge {}-{})", e.first, e.second));
    Vec3 mean = Vec3::Zero();
    for (const Vec3& v : m.vertices) mean += v;
    mean /= static_cast<double>(m.vertices.size());
    double radius = 0.0;
    for (const Vec3& v : m.vertices) radius = std::max(radius, (v - mean).norm());
    // convex with outward triangles: every vertex on or behind every face's plane, the mean strictly behind
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const auto& tri = m.triangles[t];
      const Vec3 &a = m.vertices[static_cast<std::size_t>(tri[0])], &b = m.vertices[static_cast<std::size_t>(tri[1])],
                 &c = m.vertices[static_cast<std::size_t>(tri[2])];
      const Vec3 cr = (b - a).cross(c - a);
      if (!(cr.norm() > 1e-12 * radius * radius)) fail(fmt::format("triangle {} is degenerate", t));
      const Vec3 n = cr.normalized();
      if (!(n.dot(mean - a) < -1e-9 * radius)) fail(fmt::format("triangle {} does not face outward (or the solid is flat)", t));
      for (const Vec3& v : m.vertices)
        if (n.dot(v - a) > 1e-9 * radius) fail(fmt::format("not convex (a vertex in front of triangle {})", t));
    }
    WallPiece p;
    const int v0 = static_cast<int>(all.vertices.size()), t0 = static_cast<int>(all.triangles.size());
    for (std::size_t v = 0; v < m.vertices.size(); ++v) p.vertices.push_back(v0 + static_cast<int>(v));
    p.faces.triangles = m.triangles;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) p.triangles.push_back(t0 + static_cast<int>(t));
    for (const auto& t : m.triangles) all.triangles.push_back({t[0] + v0, t[1] + v0, t[2] + v0});
    all.vertices.insert(all.vertices.end(), m.vertices.begin(), m.vertices.end());
    pieces.push_back(std::move(p));
  }
  Wall w = mesh_wall(std::move(name), material, std::move(all));
  w.pieces = std::move(pieces);
  return w;
}

// ------------------------------------------------------------------------------------------ system

System::System(MaterialTable materials, ContactModel model) : m_materials(std::move(materials)), m_model(std::move(model)) {
  if (!m_model.elastic || !m_model.damping || !m_model.tangential || !m_model.rolling)
    throw std::invalid_argument("contact model: every part (elastic, damping, tangential, rolling) is required");
  m_rolling_inertia = m_model.rolling->uses_inertia();
}

int System::add_template(ParticleTemplate t) {
  m_inv_mass.push_back(1.0 / t.mass);
  m_inv_inertia.push_back(t.rotates ? Vec3(t.inertia.cwiseInverse()) : Vec3::Zero());
  const double imax = t.inertia.maxCoeff();
  m_isotropic.push_back(!t.rotates || (imax > 0.0 && imax - t.inertia.minCoeff() <= 1e-12 * imax) ? 1 : 0);
  m_templates.push_back(std::move(t));
  return static_cast<int>(m_templates.size()) - 1;
}

std::uint64_t System::add_particle(int tmpl, const Vec3& x, const Vec3& v, const Quat& q, const Vec3& omega, std::int64_t tag) {
  const ParticleTemplate& t = m_templates.at(static_cast<std::size_t>(tmpl));
  const std::uint64_t id = m_next_id++;
  m_index[id] = m_id.size();
  m_id.push_back(id);
  m_tmpl.push_back(tmpl);
  m_rb.push_back(t.shape.bounding_radius());
  m_x.push_back(x);
  m_v.push_back(v);
  m_q.push_back(q.normalized());
  const Mat3 r = q.normalized().toRotationMatrix();
  m_l.push_back(r * t.inertia.asDiagonal() * r.transpose() * omega);
  m_f.push_back(Vec3::Zero());
  m_t.push_back(Vec3::Zero());
  m_cf.push_back(0.0);
  m_cf_peak.push_back(0.0);
  m_cf_partner.push_back(kNoContact);
  m_slot.push_back(-1);
  m_tag.push_back(tag);
  m_x_at_build.push_back(x);
  m_pairs_valid = false;
  if (m_step > 0) m_inserted += particle_energy(m_id.size() - 1);
  return id;
}

bool System::remove_particle(std::uint64_t id, bool replaced) {
  const auto it = m_index.find(id);
  if (it == m_index.end()) return false;
  ++m_edits;
  const std::size_t i = it->second, last = m_id.size() - 1;
  m_inserted -= particle_energy(i);
  if (!replaced)
    for (const auto& [k, c] : m_contacts)
      if (k.a == id || k.b == id) m_inserted -= c.elastic;
  auto move = [&](auto& vec) {
    vec[i] = vec[last];
    vec.pop_back();
  };
  move(m_id);
  move(m_tmpl);
  move(m_rb);
  move(m_x);
  move(m_v);
  move(m_q);
  move(m_l);
  move(m_f);
  move(m_t);
  move(m_cf);
  move(m_cf_peak);
  move(m_cf_partner);
  move(m_slot);
  move(m_tag);
  move(m_x_at_build);
  m_index.erase(it);
  if (i < m_id.size()) m_index[m_id[i]] = i;
  // the pair list keeps its separation cache: drop the removed particle's pairs, re-index the moved one's
  for (std::size_t k = 0; k < m_pairs.size() && k < m_pair_warm.size(); ++k) {
    auto& [a, b] = m_pairs[k];
    if (a == i || b == i) {
      m_pair_warm[k] = PairWarmStart{};
      continue;
    }
    if (a == last) a = i;
    if (b == last) b = i;
  }
  for (auto c = m_contacts.begin(); c != m_contacts.end();)
    c = (c->first.a == id || c->first.b == id) ? m_contacts.erase(c) : std::next(c);
  m_pairs_valid = false;
  m_pair_contact_owner = nullptr;
  return true;
}

int System::add_wall(Wall w) {
  if (w.material < 0 || static_cast<std::size_t>(w.material) >= m_materials.size())
    throw std::invalid_argument("wall '" + w.name + "': unknown material");
  if (w.is_plane && w.motion.kind == WallMotion::Kind::rotation)
    throw std::invalid_argument("wall '" + w.name + "': an infinite plane cannot rotate (use a mesh)");
  m_walls.push_back(std::move(w));
  return static_cast<int>(m_walls.size()) - 1;
}

void System::set_wall_motion(int w, const WallMotion& motion) {
  Wall& wall = m_walls.at(static_cast<std::size_t>(w));
  if (wall.is_plane && motion.kind == WallMotion::Kind::rotation)
    throw std::invalid_argument("wall '" + wall.name + "': an infinite plane cannot rotate (use a mesh)");
  const Vec3 axis_point = wall.motion.axis_point;
  wall.motion = motion;
  if (motion.kind != WallMotion::Kind::rotation) wall.motion.axis_point = axis_point;
}

int System::find_template(const std::string& name) const {
  for (std::size_t k = 0; k < m_templates.size(); ++k)
    if (m_templates[k].name == name) return static_cast<int>(k);
  return -1;
}

void System::set_template(std::size_t i, int tmpl) {
  const ParticleTemplate& from = m_templates[static_cast<std::size_t>(m_tmpl[i])];
  const ParticleTemplate& to = m_templates.at(static_cast<std::size_t>(tmpl));
  if (from.mass != to.mass || from.inertia != to.inertia || from.shape.polyhedron != to.shape.polyhedron ||
      from.shape.sphere_radius != to.shape.sphere_radius || from.material != to.material)
    throw std::invalid_argument("set_template: '" + to.name + "' differs from '" + from.name + "' in shape, mass or material");
  m_tmpl[i] = tmpl;
  ++m_edits;
}

void System::set_load(std::size_t i, const Vec3& force, const Vec3& torque) {
  m_f[i] = force;
  m_t[i] = torque;
}

void System::move_free_particle(std::size_t i, const Vec3& x, const Vec3& v) {
  const std::uint64_t id = m_id.at(i);
  for (const auto& [k, c] : m_contacts)
    if ((k.a == id || k.b == id) && c.stamp == m_stamp) throw std::logic_error("move_free_particle: the particle has contacts");
  m_x[i] = x;
  m_v[i] = v;
  m_pairs_valid = false;
  ++m_edits;
}

void System::scale_motion(std::size_t i, double factor) {
  const double before = particle_energy(i);
  ++m_edits;
  m_v[i] *= factor;
  m_l[i] *= factor;
  m_fracture += before - particle_energy(i);
}

std::size_t System::add_watch(const std::shared_ptr<const ParticleWatch>& watch) {
  if (!watch) throw std::invalid_argument("add_watch: no watch");
  m_watches.push_back(watch);
  m_watch_hits.emplace_back();
  return m_watches.size() - 1;
}

const std::vector<std::size_t>* System::watched(std::size_t k) const {
  if (k >= m_watches.size() || m_watch_step != m_step || m_watch_edits != m_edits) return nullptr;
  // a watch added after the step began was not among those it tested
  if (std::find(m_live_number.begin(), m_live_number.end(), k) == m_live_number.end()) return nullptr;
  return &m_watch_hits[k];
}

std::size_t System::index_of(std::uint64_t id) const {
  const auto it = m_index.find(id);
  if (it == m_index.end()) throw std::out_of_range(fmt::format("no particle with id {}", id));
  return it->second;
}

void System::set_motion(std::size_t i, const Vec3& v, const Vec3& omega) {
  const ParticleTemplate& t = m_templates[static_cast<std::size_t>(m_tmpl[i])];
  const double before = particle_energy(i);
  ++m_edits;
  const Mat3 r = m_q[i].toRotationMatrix();
  m_v[i] = v;
  m_l[i] = r * t.inertia.asDiagonal() * r.transpose() * omega;
  m_inserted += particle_energy(i) - before;
}

Vec3 System::angular_velocity(std::size_t i) const {
  const auto t = static_cast<std::size_t>(m_tmpl[i]);
  if (m_isotropic[t]) return m_l[i].cwiseProduct(m_inv_inertia[t]);  // any frame: I is a multiple of 1
  return angular_velocity(i, m_q[i].toRotationMatrix());
}

Vec3 System::angular_velocity(std::size_t i, const Mat3& r) const {
  const auto t = static_cast<std::size_t>(m_tmpl[i]);
  if (m_isotropic[t]) return m_l[i].cwiseProduct(m_inv_inertia[t]);
  const Vec3& in = m_templates[t].inertia;
  return r * (r.transpose() * m_l[i]).cwiseQuotient(in);
}

std::vector<Vec3> System::world_vertices(std::size_t i) const {
  const auto& t = m_templates[static_cast<std::size_t>(m_tmpl[i])];
  std::vector<Vec3> out;
  if (!t.shape.polyhedron) return out;
  const Mat3 r = m_q[i].toRotationMatrix();
  for (const Vec3& v : t.shape.polyhedron->vertices()) out.push_back(m_x[i] + r * v);
  return out;
}

TimeStepLimits System::time_step_limits(double max_speed) const {
  TimeStepLimits lim;
  lim.contact_time = lim.rayleigh = std::numeric_limits<double>::infinity();
  // names are built only for a new minimum: breakage libraries add thousands of fragment templates
  auto consider = [&](double r, double m, int ma, int mb, std::size_t a, long b) {
    const PairParameters* p = nullptr;
    try {
      p = &m_materials.pair(ma, mb);
    } catch (const std::out_of_range&) {
      return;
    }
    const double tc = m_model.elastic->contact_time(r, m, *p, max_speed);
    if (tc < lim.contact_time) {
      lim.contact_time = tc;
      lim.stiffest = b >= 0 ? m_templates[a].name + " - " + m_templates[static_cast<std::size_t>(b)].name
                            : m_templates[a].name + " - wall " + m_walls[static_cast<std::size_t>(-b - 1)].name;
    }
  };
  for (std::size_t a = 0; a < m_templates.size(); ++a) {
    const auto& ta = m_templates[a];
    const Material& mat = m_materials.material(ta.material);
    lim.rayleigh = std::min(lim.rayleigh, rayleigh_time_step(ta.shape.contact_radius(), ta.density, mat.shear, mat.poisson));
    for (std::size_t b = a; b < m_templates.size(); ++b) {
      const auto& tb = m_templates[b];
      const double r = 1.0 / (1.0 / ta.shape.contact_radius() + 1.0 / tb.shape.contact_radius());
      const double m = 1.0 / (1.0 / ta.mass + 1.0 / tb.mass);
      consider(r, m, ta.material, tb.material, a, static_cast<long>(b));
    }
    for (std::size_t w = 0; w < m_walls.size(); ++w)
      consider(ta.shape.contact_radius(), ta.mass, ta.material, m_walls[w].material, a, -static_cast<long>(w) - 1);
  }
  return lim;
}

std::vector<std::string> System::set_time_step(double dt, double max_speed) {
  if (!(dt > 0.0)) throw std::invalid_argument("time step must be positive");
  std::vector<std::string> warnings;
  const TimeStepLimits lim = time_step_limits(max_speed);
  if (std::isfinite(lim.contact_time)) {
    if (dt > lim.contact_time / kMinStepsPerContact)
      throw std::invalid_argument(fmt::format("time step {:.3g} s cannot resolve the stiffest contact ({}: contact time "
                                              "{:.3g} s at {:.3g} m/s); use at most {:.3g} s",
                                              dt, lim.stiffest, lim.contact_time, max_speed, lim.contact_time / kMinStepsPerContact));
    if (dt > lim.contact_time / 30.0)
      warnings.push_back(fmt::format("time step {:.3g} s resolves the stiffest contact ({}, {:.3g} s) with only {:.0f} steps",
                                     dt, lim.stiffest, lim.contact_time, lim.contact_time / dt));
  }
  if (std::isfinite(lim.rayleigh) && dt > 0.4 * lim.rayleigh)
    warnings.push_back(fmt::format("time step {:.3g} s is above 40 % of the Rayleigh step {:.3g} s (eq. 2.52)", dt, lim.rayleigh));
  m_dt = dt;
  return warnings;
}

void System::rebuild_pairs() {
  // a cell list over the bounding spheres inflated by half the skin: a cell is as wide as the largest
  // inflated diameter, so every pair that can meet lies in the same or a neighbouring cell; O(N) for any
  // packing (a sweep along one axis costs O(N^2 / slabs) in a wide 3D domain)
  double rmin = std::numeric_limits<double>::infinity(), rmax = 0.0;
  for (double r : m_rb) {
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  m_skin = std::isfinite(rmin) ? 0.4 * rmin : 0.0;
  const std::size_t n = m_id.size();
  // the warm starts of the pairs that stay, by their particles' ids (indices move on removal)
  std::unordered_map<Key, PairWarmStart, KeyHash> kept;
  for (std::size_t k = 0; k < m_pairs.size() && k < m_pair_warm.size(); ++k) {
    const PairWarmStart& w = m_pair_warm[k];
    if ((!w.separating.isZero() || w.support_i >= 0 || w.support_j >= 0 || w.tetrahedron[0] >= 0) && m_pairs[k].first < n &&
        m_pairs[k].second < n)
      kept.emplace(pair_key(m_pairs[k].first, m_pairs[k].second), w);
  }
  m_pairs.clear();
  if (n > 1) {
    const double cell = list_cell(rmax, m_skin);
    struct Cell {
      std::int64_t x, y, z;
      std::size_t i;
    };
    std::vector<Cell> cells(n);
    for (std::size_t i = 0; i < n; ++i)
      cells[i] = {static_cast<std::int64_t>(std::floor(m_x[i].x() / cell)), static_cast<std::int64_t>(std::floor(m_x[i].y() / cell)),
                  static_cast<std::int64_t>(std::floor(m_x[i].z() / cell)), i};
    const auto key_less = [](const Cell& a, const Cell& b) {
      return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z != b.z ? a.z < b.z : a.i < b.i;
    };
    std::sort(cells.begin(), cells.end(), key_less);
    // the 13 neighbour cells "after" a cell, and the cell itself from the next entry on (each pair once), as
    // five columns of cells along z: (0, 0) from z + 1, (0, 1), (1, -1), (1, 0) and (1, 1) from z - 1 to
    // z + 1. A column's first cell grows with the cell in the sorted order, so each column keeps a cursor
    // that only moves forward: no search per cell (the 13 binary searches per particle had cost most of a
    // rebuild, a few per cent of a dilute stream's time on one thread)
    constexpr int columns[5][3] = {{0, 0, 1}, {0, 1, -1}, {1, -1, -1}, {1, 0, -1}, {1, 1, -1}};  // dx, dy, first dz
    std::size_t cursor[5] = {0, 0, 0, 0, 0};
    const auto before = [](const Cell& c, std::int64_t x, std::int64_t y, std::int64_t z) {
      return c.x != x ? c.x < x : c.y != y ? c.y < y : c.z < z;
    };
    const auto try_pair = [&](std::size_t i, double ri, std::size_t j) {
      const double rj = m_rb[j] + 0.5 * m_skin;
      if ((m_x[i] - m_x[j]).squaredNorm() <= (ri + rj) * (ri + rj)) m_pairs.emplace_back(std::min(i, j), std::max(i, j));
    };
    for (std::size_t a = 0; a < n; ++a) {
      const Cell& c = cells[a];
      const std::size_t i = c.i;
      const double ri = m_rb[i] + 0.5 * m_skin;
      for (std::size_t b = a + 1; b < n && cells[b].x == c.x && cells[b].y == c.y && cells[b].z == c.z; ++b) try_pair(i, ri, cells[b].i);
      for (int k = 0; k < 5; ++k) {
        const std::int64_t x = c.x + columns[k][0], y = c.y + columns[k][1], z0 = c.z + columns[k][2];
        std::size_t& at = cursor[k];
        while (at < n && before(cells[at], x, y, z0)) ++at;
        for (std::size_t b = at; b < n && cells[b].x == x && cells[b].y == y && cells[b].z <= c.z + 1; ++b) try_pair(i, ri, cells[b].i);
      }
    }
  }
  std::sort(m_pairs.begin(), m_pairs.end());  // a fixed order: repeatable sums
  m_pair_warm.assign(m_pairs.size(), PairWarmStart{});
  for (std::size_t k = 0; k < m_pairs.size() && !kept.empty(); ++k) {
    const auto it = kept.find(pair_key(m_pairs[k].first, m_pairs[k].second));
    if (it != kept.end()) m_pair_warm[k] = it->second;
  }
  m_x_at_build = m_x;
  m_pairs_valid = true;
  link_pair_contacts();
}

void System::own_contact_links() {
  if (m_pair_contact_owner == this) return;
  m_wall_link.assign(m_id.size() * m_walls.size(), ContactLink{});  // a contact found again by its key when it goes on
  link_pair_contacts();
}

void System::sort_particles() {
  ++m_edits;
  own_contact_links();  // a copy's links are not permuted: they point into the map it was copied from
  const std::size_t n = m_id.size(), nw = m_walls.size();
  double rmax = 0.0;
  for (double r : m_rb) rmax = std::max(rmax, r);
  // cells as wide as the pair list's (the bins a sort needs are no finer than its neighbourhoods)
  const std::vector<std::size_t> order = spatial_order(m_x, m_gravity, list_cell(rmax, m_skin));
  bool moved = false;
  for (std::size_t k = 0; k < n && !moved; ++k) moved = order[k] != k;
  if (!moved) return;
  std::vector<std::size_t> to(n);  // to[old index] = new index
  for (std::size_t k = 0; k < n; ++k) to[order[k]] = k;
  auto permute = [&](auto& v) {
    if (v.size() != n) return false;  // a cache not sized for today's particles: rebuilt where it is used
    std::remove_reference_t<decltype(v)> out;
    out.reserve(n);
    for (std::size_t k = 0; k < n; ++k) out.push_back(std::move(v[order[k]]));
    v.swap(out);
    return true;
  };
  permute(m_id);
  permute(m_tmpl);
  permute(m_rb);
  permute(m_x);
  permute(m_v);
  permute(m_l);
  permute(m_f);
  permute(m_t);
  permute(m_x_at_build);
  permute(m_q);
  permute(m_cf);
  permute(m_cf_peak);
  permute(m_cf_partner);
  permute(m_slot);
  permute(m_tag);
  if (!permute(m_w)) m_w.clear();
  if (!permute(m_world_r)) m_world_r.clear();
  for (std::size_t i = 0; i < n; ++i) m_index[m_id[i]] = i;
  if (m_wall_link.size() == n * nw) {
    std::vector<ContactLink> links(n * nw);
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t w = 0; w < nw; ++w) links[k * nw + w] = m_wall_link[order[k] * nw + w];
    m_wall_link.swap(links);
  }
  // the pair list stays the list it was (the same pairs, valid as long as it was), in the new indices and
  // sorted again with its warm starts (which are kept in id order of the pair, not index order)
  std::vector<std::pair<std::size_t, std::size_t>> pairs(m_pairs.size());
  for (std::size_t k = 0; k < m_pairs.size(); ++k) {
    const std::size_t a = to[m_pairs[k].first], b = to[m_pairs[k].second];
    pairs[k] = {std::min(a, b), std::max(a, b)};
  }
  std::vector<std::size_t> by(pairs.size());
  std::iota(by.begin(), by.end(), std::size_t{0});
  std::sort(by.begin(), by.end(), [&](std::size_t a, std::size_t b) { return pairs[a] < pairs[b]; });
  std::vector<PairWarmStart> warm(m_pairs.size());
  for (std::size_t k = 0; k < by.size(); ++k) {
    m_pairs[k] = pairs[by[k]];
    if (by[k] < m_pair_warm.size()) warm[k] = m_pair_warm[by[k]];
  }
  m_pair_warm.swap(warm);
  // per-pair results of the last evaluation are rewritten by the next one before they are read
  m_pair_hit.assign(m_pairs.size(), 0);
  m_hit_pairs.clear();
  m_fresh_pairs.clear();
  link_pair_contacts();
}

System::ContactJob System::make_job(std::size_t i, long j, int w, const ContactPoint& cp, Contact* c) const {
  const ParticleTemplate& ti = m_templates[static_cast<std::size_t>(m_tmpl[i])];
  ContactJob job;
  job.i = i;
  job.j = j;
  job.w = w;
  job.cp = &cp;
  job.c = c;
  if (j >= 0) {
    const ParticleTemplate& tj = m_templates[static_cast<std::size_t>(m_tmpl[static_cast<std::size_t>(j)])];
    job.radius = 1.0 / (1.0 / ti.shape.contact_radius() + 1.0 / tj.shape.contact_radius());
  } else {
    job.radius = ti.shape.contact_radius();
  }
  return job;
}

bool System::overlap_allowed(const ContactJob& job) const {
  return job.cp->overlap <= m_max_overlap * job.radius * (job.j >= 0 ? 2.0 : 1.0);
}

void System::check_overlap(const ContactJob& job) const {
  const ContactPoint& cp = *job.cp;
  if (overlap_allowed(job)) return;
  throw SimulationError(fmt::format("step {}: overlap {:.3g} m of particle {} ({}) with {} exceeds {:.0f} % of its contact radius "
                                    "{:.3g} m at [{:.4g}, {:.4g}, {:.4g}] m, moving at {:.3g} m/s: time step too large or velocities too high",
                                    m_step, cp.overlap, m_id[job.i], m_templates[static_cast<std::size_t>(m_tmpl[job.i])].name,
                                    job.j >= 0 ? fmt::format("particle {}", m_id[static_cast<std::size_t>(job.j)])
                                               : "wall " + m_walls[static_cast<std::size_t>(job.w)].name,
                                    100 * m_max_overlap, job.radius, m_x[job.i].x(), m_x[job.i].y(), m_x[job.i].z(), m_v[job.i].norm()));
}

System::ContactJob System::open_contact(std::size_t i, long j, int w, const ContactPoint& cp, std::uint32_t sub, ContactLink* link) {
  ContactJob job = make_job(i, j, w, cp, nullptr);
  check_overlap(job);
  if (link && link->c && link->stamp + 1 == m_stamp) {
    job.c = link->c;  // touched in the last evaluation, so not erased since: no lookup
  } else {
    const Key key =
        j >= 0 ? Key{m_id[i], m_id[static_cast<std::size_t>(j)], sub} : Key{m_id[i], wall_bit | static_cast<std::uint64_t>(w), sub};
    job.c = &m_contacts[key];  // references into the map stay valid when later insertions rehash it
  }
  if (link) *link = ContactLink{job.c, m_stamp};
  if (job.c->stamp == m_stamp) {
    m_jobs_shared = true;
  } else {
    job.c->stamp = m_stamp;
    ++m_touched;
  }
  return job;
}

void System::link_pair_contacts() {
  ++m_links_version;  // (m_in_pair may change: poses made before are stale)
  m_pair_contact.assign(m_pairs.size(), nullptr);
  m_pair_ended.assign(m_pairs.size(), 0);
  m_in_pair.assign(m_id.size(), 0);
  m_poly_pairs = 0;
  for (const auto& [a, b] : m_pairs) {
    m_in_pair[a] = m_in_pair[b] = 1;
    if (!m_templates[static_cast<std::size_t>(m_tmpl[a])].shape.is_sphere() || !m_templates[static_cast<std::size_t>(m_tmpl[b])].shape.is_sphere())
      ++m_poly_pairs;
  }
  for (std::size_t k = 0; k < m_pairs.size() && !m_contacts.empty(); ++k) {
    const auto it = m_contacts.find(pair_key(m_pairs[k].first, m_pairs[k].second));
    if (it != m_contacts.end()) m_pair_contact[k] = &it->second;
  }
  m_pair_contact_owner = this;
}

void System::evaluate_contact(ContactJob& job) const {
  const std::size_t i = job.i;
  const long j = job.j;
  const ContactPoint& cp = *job.cp;
  Contact& c = *job.c;
  const ParticleTemplate& ti = m_templates[static_cast<std::size_t>(m_tmpl[i])];
  const Vec3 ri = cp.point - m_x[i];
  const Vec3& wi = m_w[i];
  Vec3 vj = Vec3::Zero(), wj = Vec3::Zero();
  ContactGeometry g;
  g.overlap = cp.overlap;
  g.normal = cp.normal;
  int mat_j;
  if (j >= 0) {
    const auto ju = static_cast<std::size_t>(j);
    const ParticleTemplate& tj = m_templates[static_cast<std::size_t>(m_tmpl[ju])];
    const Vec3 rj = cp.point - m_x[ju];
    wj = m_w[ju];
    vj = m_v[ju] + wj.cross(rj);
    g.mass = 1.0 / (1.0 / ti.mass + 1.0 / tj.mass);
    mat_j = tj.material;
  } else {
    const Wall& wall = m_walls[static_cast<std::size_t>(job.w)];
    vj = wall.velocity_at(cp.point);
    if (wall.motion.kind == WallMotion::Kind::rotation) wj = wall.motion.omega * wall.motion.axis;
    g.mass = ti.mass;
    mat_j = wall.material;
  }
  g.radius = job.radius;  // found by open_contact for the overlap guard
  g.velocity = m_v[i] + wi.cross(ri) - vj;
  const PairParameters& p = m_materials.pair(ti.material, mat_j);
  c.history.max_overlap = std::max(c.history.max_overlap, g.overlap);
  Stiffness s = m_model.elastic->stiffness(g, p);
  if (cp.stiffness_scale != 1.0) {
    // smooth maximum depth of a polyhedron: the force is lambda F(D), the potential stays U(D)
    s.normal_force *= cp.stiffness_scale;
    s.k_n *= cp.stiffness_scale;
    s.k_t *= cp.stiffness_scale;
    s.s_n *= cp.stiffness_scale;
    s.s_t *= cp.stiffness_scale;
  }
  const Damping d = m_model.damping->damping(g, p, s);
  const double vn = g.velocity.dot(g.normal);
  const double fn = std::max(0.0, s.normal_force - d.gamma_n * vn);  // a contact never pulls
  const double h = m_dt;
  job.dissipated_normal = (s.normal_force - fn) * vn * h;
  const double limit_force = m_model.tangential->friction_normal_force(s.normal_force, fn);
  const TangentialResult tr = m_model.tangential->force(g, p, s, d, limit_force, h, c.history);
  job.dissipated_tangential = tr.dissipated;
  job.force = fn * g.normal + tr.force;
  RollingGeometry rg;
  rg.normal_force = limit_force;
  rg.k_n = s.k_n;
  rg.normal = g.normal;
  rg.lever = ri;
  rg.omega = wi - wj;
  if (m_rolling_inertia) {
    // the rolling inertia of each body about the contact point (its mean principal moment plus m r^2)
    const double inv_i = 1.0 / (ti.inertia.sum() / 3.0 + ti.mass * ri.squaredNorm());
    double inv_j = 0.0;
    if (j >= 0) {
      const ParticleTemplate& tj = m_templates[static_cast<std::size_t>(m_tmpl[static_cast<std::size_t>(j)])];
      inv_j = 1.0 / (tj.inertia.sum() / 3.0 + tj.mass * (cp.point - m_x[static_cast<std::size_t>(j)]).squaredNorm());
    }
    rg.inertia = 1.0 / (inv_i + inv_j);
  }
  const RollingResult rr = m_model.rolling->torque(rg, p, h, c.history);
  job.roll = rr.torque;
  job.dissipated_rolling = rr.dissipated;
  c.spring = tr.elastic + rr.elastic;
  c.elastic = s.energy + c.spring;
  job.fn = fn;
  job.vj = vj;
  job.wj = wj;
}

void System::accumulate_contact(const ContactJob& job, std::size_t lo, std::size_t hi, std::size_t block) {
  const std::size_t i = job.i;
  const long j = job.j;
  const ContactPoint& cp = *job.cp;
  const Vec3& f = job.force;
  const Vec3& roll = job.roll;
  const double fn = job.fn;
  if (i >= lo && i < hi) {
    const Vec3 ri = cp.point - m_x[i];
    m_f[i] += f;
    m_t[i] += ri.cross(f) + roll;
    m_cf[i] += fn;
    // the partner of the strongest single normal force (what an impact's E_cs is attributed to)
    if (fn > m_cf_peak[i]) {
      m_cf_peak[i] = fn;
      m_cf_partner[i] = j >= 0 ? kParticleContact : job.w;
    }
  }
  if (j >= 0) {
    const auto ju = static_cast<std::size_t>(j);
    if (ju >= lo && ju < hi) {
      if (fn > m_cf_peak[ju]) {
        m_cf_peak[ju] = fn;
        m_cf_partner[ju] = kParticleContact;
      }
      const Vec3 rj = cp.point - m_x[ju];
      m_f[ju] -= f;
      m_t[ju] -= rj.cross(f) + roll;
      m_cf[ju] += fn;
    }
  }
  if (block == kNoBlock) return;
  BlockLedger& ledger = m_block_ledger[block];
  ledger.dissipated += job.dissipated_normal;
  ledger.dissipated += job.dissipated_tangential;
  ledger.dissipated += job.dissipated_rolling;
  if (j < 0) {
    const Wall& wall = m_walls[static_cast<std::size_t>(job.w)];
    WallLedger& wl = m_wall_ledger[block * m_walls.size() + static_cast<std::size_t>(job.w)];
    if (!wl.used) {
      wl = WallLedger{Vec3::Zero(), Vec3::Zero(), 0.0, true};
      ledger.walls |= std::uint64_t{1} << std::min<std::size_t>(static_cast<std::size_t>(job.w), 63);
    }
    wl.force -= f;
    wl.torque -= (cp.point - wall.motion.axis_point).cross(f) + roll;
    const double power = f.dot(job.vj) + roll.dot(job.wj);  // the wall's surface moves: it works on the particle
    wl.power += power;
    ledger.wall_work += power * m_dt;
  }
}

void System::accumulate_contacts() {
  // each thread sums onto the particles it owns (m_cut), walking their jobs in the fixed order: the pairs
  // in pair order (those whose lower index it owns form one range of the list; a pair whose upper index
  // only is its own comes from the range before), then each particle's wall contacts by wall. A particle's
  // sum has the same terms in the same order on any threads, and its lines stay on the core that reads them
  // next. The dissipation and the walls' loads go to the ledger of the block of the pair's lower index or
  // of the particle: a block lies in one share, and its terms come in the same order on any split.
  const std::size_t n = m_id.size(), nw = m_walls.size();
  const std::size_t bsize = OwnerSplit::block_size(n), blocks = (n + bsize - 1) / bsize;
  if (m_block_ledger.size() != blocks) m_block_ledger.assign(blocks, BlockLedger{});
  if (m_wall_ledger.size() != blocks * nw) m_wall_ledger.assign(blocks * nw, WallLedger{});
  // a step's closing half kick rides along (m_kick_h): the sums of a share are its particles' whole forces,
  // so the kick follows them on the same thread, one hand-off for both; the loop then runs on the threads
  // whenever the kick would have
  const double kick = m_kick_h;
  const bool parallel = m_threads_pay && (m_touched > m_parallel_min || kick > 0.0);
  m_share_bad.assign(m_cut.size() - 1, 0);
  m_share_cf_max.assign(m_cut.size() - 1, 0.0);
  if (kick > 0.0)
    for (auto& hits : m_live_hits) hits.resize(m_cut.size() - 1);
  for_shares(m_cut, m_team, parallel, [&](std::size_t t, std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
      m_f[i] = m_templates[static_cast<std::size_t>(m_tmpl[i])].mass * m_gravity;
      m_t[i].setZero();
      m_cf[i] = 0.0;
      m_cf_peak[i] = 0.0;
      m_cf_partner[i] = kNoContact;
    }
    const std::size_t k_lo = m_pair_cut[t], k_hi = m_pair_cut[t + 1];
    if (!parallel) {
      // one thread: the touching pairs' list (the same pairs in the same order as the scan below, which on
      // the threads reads only lines that seldom change instead of the list another core wrote)
      for (const std::size_t k : m_hit_pairs) {
        if (k >= k_hi) break;
        if (k >= k_lo)
          accumulate_contact(m_pair_job[k], lo, hi, m_pairs[k].first / bsize);
        else if (m_pairs[k].second >= lo && m_pairs[k].second < hi)
          accumulate_contact(m_pair_job[k], lo, hi, kNoBlock);
      }
    } else {
      for (std::size_t k = 0; k < k_lo; ++k)
        if (m_pair_hit[k] && m_pairs[k].second >= lo && m_pairs[k].second < hi) accumulate_contact(m_pair_job[k], lo, hi, kNoBlock);
      for (std::size_t k = k_lo; k < k_hi; ++k)
        if (m_pair_hit[k]) accumulate_contact(m_pair_job[k], lo, hi, m_pairs[k].first / bsize);
    }
    // the share's wall contacts, particle by particle and wall by wall (listed so in the narrow phase)
    for (const ContactJob& job : m_wall_jobs[t]) accumulate_contact(job, lo, hi, job.i / bsize);
    double cf_max = 0.0;  // (the share's largest compressive force, read where it was summed)
    if (kick > 0.0) {
      std::size_t bad = 0;
      for (std::size_t i = lo; i < hi; ++i) {
        m_v[i] += (0.5 * kick * m_inv_mass[static_cast<std::size_t>(m_tmpl[i])]) * m_f[i];
        m_l[i] += 0.5 * kick * m_t[i];
        if (!finite_state(i)) ++bad;
        cf_max = std::max(cf_max, m_cf[i]);
      }
      m_share_bad[t] = bad;
      // the watches' tests of the share's particles, now final (ParticleWatch)
      for (std::size_t w = 0; w < m_live.size(); ++w) {
        std::vector<std::size_t>& hits = m_live_hits[w][t];
        hits.clear();
        m_live[w]->flag(*this, lo, hi, hits);
      }
    } else {
      for (std::size_t i = lo; i < hi; ++i) cf_max = std::max(cf_max, m_cf[i]);
    }
    m_share_cf_max[t] = cf_max;
  });
  if (kick > 0.0) m_watches_ran = true;
  m_cf_max = 0.0;
  for (double c : m_share_cf_max) m_cf_max = std::max(m_cf_max, c);
  // the blocks' ledgers in block order (serial: a few dozen numbers; of the walls' ledgers, one cache line
  // each, only those in use are read)
  double dissipated = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) {
    BlockLedger& ledger = m_block_ledger[b];
    dissipated += ledger.dissipated;
    m_wall_work += ledger.wall_work;
    const std::uint64_t used = ledger.walls;
    ledger = BlockLedger{};
    for (std::size_t w = 0; w < nw && used != 0; ++w) {
      if (w < 63 && !(used >> w & 1)) continue;
      if (w >= 63 && !(used >> 63 & 1)) break;
      WallLedger& wl = m_wall_ledger[b * nw + w];
      if (!wl.used) continue;
      Wall& wall = m_walls[w];
      wall.force += wl.force;
      wall.torque += wl.torque;
      wall.power += wl.power;
      wl.used = false;
    }
  }
  // guard: every part of the contact laws is passive, so a step's dissipation is never negative beyond
  // round-off; a law that creates energy stops the run
  if (dissipated < -(1e-12 + 1e-9 * std::abs(m_dissipated)))
    throw SimulationError(fmt::format("step {}: the contacts' dissipation is negative ({:.3g} J of {:.3g} J dissipated so far): "
                                      "a contact law created energy",
                                      m_step, dissipated, m_dissipated));
  m_dissipated += dissipated;
}

void System::lap_split(double PhaseTimes::*a, double PhaseTimes::*b, double fraction_a) {
  if (!m_timing) return;
  const double now = now_s();
  m_phase.*a += fraction_a * (now - m_lap);
  m_phase.*b += (1.0 - fraction_a) * (now - m_lap);
  m_lap = now;
}

void System::lap(double PhaseTimes::*phase) {
  if (!m_timing) return;
  const double now = now_s();
  if (phase) m_phase.*phase += now - m_lap;
  m_lap = now;
}

void System::place_walls() {
  const std::size_t nw = m_walls.size();
  // the bounding box of every mesh wall this step: a particle whose bounding sphere misses it cannot touch
  // the wall (polyhedron_mesh would find nothing), so it is neither transformed nor tested against it
  m_wall_lo.assign(nw, Vec3::Constant(std::numeric_limits<double>::infinity()));
  m_wall_hi.assign(nw, Vec3::Constant(-std::numeric_limits<double>::infinity()));
  for (std::size_t w = 0; w < nw; ++w)
    for (const Vec3& v : m_walls[w].mesh.vertices) {
      m_wall_lo[w] = m_wall_lo[w].cwiseMin(v);
      m_wall_hi[w] = m_wall_hi[w].cwiseMax(v);
    }
  m_piece_pose.resize(nw);
  for (std::size_t w = 0; w < nw; ++w) {
    const Wall& wall = m_walls[w];
    m_piece_pose[w].resize(wall.pieces.size());
    for (std::size_t k = 0; k < wall.pieces.size(); ++k) {
      const WallPiece& piece = wall.pieces[k];
      PiecePose& pose = m_piece_pose[w][k];
      pose.v.clear();
      pose.n.clear();
      pose.d.clear();
      pose.lo = pose.hi = wall.mesh.vertices[static_cast<std::size_t>(piece.vertices[0])];
      for (int v : piece.vertices) {
        pose.v.push_back(wall.mesh.vertices[static_cast<std::size_t>(v)]);
        pose.lo = pose.lo.cwiseMin(pose.v.back());
        pose.hi = pose.hi.cwiseMax(pose.v.back());
      }
      for (std::size_t f = 0; f < piece.triangles.size(); ++f) {
        pose.n.push_back(wall.normals[static_cast<std::size_t>(piece.triangles[f])]);
        pose.d.push_back(pose.n.back().dot(pose.v[static_cast<std::size_t>(piece.faces.triangles[f][0])]));
      }
    }
  }
}

bool System::near_wall(std::size_t i, std::size_t w, double r) const {
  const Wall& wall = m_walls[w];
  if (wall.is_plane) return wall.plane_normal.dot(m_x[i]) - wall.plane_offset < r;
  if (!((m_x[i] - m_wall_lo[w]).minCoeff() > -r && (m_wall_hi[w] - m_x[i]).minCoeff() > -r)) return false;
  if (wall.pieces.empty()) return true;
  for (const PiecePose& pose : m_piece_pose[w])
    if (pose.within(m_x[i], r)) return true;
  return false;
}

void System::pose_particle(std::size_t i, std::size_t& near_count, std::size_t& polyhedra) {
  // whether it is near a wall, its angular velocity (the contacts read it) and, for a polyhedron that may
  // touch something, its rotation (every contact reads a polyhedron in its body frame: no world vertices)
  const std::size_t nw = m_walls.size();
  bool near = false;
  for (std::size_t w = 0; w < nw && !near; ++w) near = near_wall(i, w, m_rb[i]);
  if (near) ++near_count;
  const auto tp = static_cast<std::size_t>(m_tmpl[i]);
  const bool is_poly = m_templates[tp].shape.polyhedron != nullptr;
  polyhedra += is_poly;
  const bool posed = is_poly && (m_in_pair[i] || near);
  if (!posed && m_isotropic[tp]) {
    m_w[i] = angular_velocity(i);
    return;
  }
  const Mat3 r = m_q[i].toRotationMatrix();
  m_w[i] = angular_velocity(i, r);
  if (posed) m_world_r[i] = r;
}

void System::compute_forces() {
  lap(nullptr);  // (also when called outside a step: a restore, a probe)
  const std::size_t n = m_id.size();
  // threads pay for enough polyhedral work: contacts (the pair list of the last rebuild) or polyhedra (the
  // last evaluation's count; a polyhedron's rotation, pose and wall contacts cost most of a dilute stream's
  // step), or very many particles. Spheres alone stay on one thread: their loops are memory-bound (window
  // C spheres, N = 1000, 2026-12-23: 30.8 s on one thread, 31.4 s on two with every loop on the team; with
  // an OpenMP region per loop it had been 80.4 s). A belt transfer of 100 to 400 polyhedra gains from
  // 64 polyhedra on: its stream's first and last tenths of a second, with fewer than 128 bodies, had run on
  // one thread (README, "A team instead of OpenMP regions")
  m_threads_pay = m_threads > 1 && n > m_parallel_min &&
                  (m_poly_pairs > m_parallel_min || m_polyhedra > m_parallel_min || n > 32 * m_parallel_min);
  const bool per_particle = m_threads_pay;  // (which implies more than the threshold of particles)
  // the particles' owners (owner_split.hpp): the narrow phases and the sums run share t of m_cut on thread t,
  // the cheap per-particle loops share t of the even split m_even_cut
  m_split.set_shares(m_threads_pay ? static_cast<std::size_t>(m_threads) : 1);
  m_split.cuts(n, m_cut);
  even_cuts(n, m_cut.size() - 1, m_even_cut);
  const std::size_t shares = m_cut.size() - 1;
  m_share_count.assign(shares, 0);
  m_share_poly.assign(shares, 0);
  // the skin test, per particle in the even shares (the loads are reset where they are summed):
  // neighbour list with a skin, rebuilt when a particle has moved more than half the skin
  // (a step counts them in its drift, with the same positions: no pass of its own then)
  std::size_t moved = 0;
  if (m_moved_ahead >= 0) {
    moved = static_cast<std::size_t>(m_moved_ahead);
  } else {
    const double skin2 = 0.25 * m_skin * m_skin;
    for_shares(m_even_cut, m_team, per_particle, [&](std::size_t t, std::size_t lo, std::size_t hi) {
      std::size_t count = 0;
      for (std::size_t i = lo; i < hi; ++i)
        if ((m_x[i] - m_x_at_build[i]).squaredNorm() > skin2) ++count;
      m_share_count[t] = count;
    });
    for (std::size_t c : m_share_count) moved += c;
  }
  m_moved_ahead = -1;
  for (auto& w : m_walls) {
    w.force.setZero();
    w.torque.setZero();
    w.power = 0.0;
  }
  ++m_stamp;  // every contact now untouched, without a pass over them
  m_touched = 0;
  own_contact_links();  // (before a rebuild, which links the pairs and would hide that the walls' links are a copy's)
  const bool rebuild = !m_pairs_valid || moved > 0;
  if (rebuild) rebuild_pairs();
  if (m_wall_link.size() != n * m_walls.size()) m_wall_link.assign(n * m_walls.size(), ContactLink{});
  if (m_pair_contact.size() != m_pairs.size() || m_in_pair.size() != n) link_pair_contacts();
  lap(&PhaseTimes::pair_list);
  // the poses of the polyhedra that may touch something this step (their bounding sphere reaches another
  // one or a wall): the rotation, as every contact reads a polyhedron in its body frame; flying particles
  // cost nothing here. A particle in a pair of the list (m_in_pair, noted with the list by
  // link_pair_contacts) needs its rotation: a superset of those whose bounding spheres meet one, known
  // without a pass over the pairs. Per particle on its owner thread (pose_particle); regions run on the
  // threads only when their work is worth it (per-particle loops: the threshold; the narrow phases: that
  // many pairs or particles near a wall). A step poses its particles in its drift, with the same pair list
  // and walls: no pass of its own then.
  m_world_r.resize(n);
  const std::size_t np = m_pairs.size();
  const std::size_t nw = m_walls.size();
  if (!m_poses_ahead) place_walls();
  const bool posed_ahead = m_poses_ahead && m_links_version == m_poses_links;
  m_poses_ahead = false;
  if (!posed_ahead) {
    m_w.resize(n);
    for_shares(m_even_cut, m_team, per_particle, [&](std::size_t t, std::size_t lo, std::size_t hi) {
      std::size_t near_count = 0, polyhedra = 0;
      for (std::size_t i = lo; i < hi; ++i) pose_particle(i, near_count, polyhedra);
      m_share_count[t] = near_count;
      m_share_poly[t] = polyhedra;
    });
    m_near_walls = 0;
    for (std::size_t c : m_share_count) m_near_walls += c;
    m_polyhedra = 0;
    for (std::size_t c : m_share_poly) m_polyhedra += c;
  }
  const std::size_t near_walls = m_near_walls;
  lap(&PhaseTimes::poses);
  // the narrow phases on the owner threads (pure functions of the poses): a share's pairs (those whose
  // lower index it owns: the list is sorted, so they are one range) and its particles' wall contacts; a
  // contact that goes on gets its laws there (its history is its own), a new one is opened below in the
  // fixed order. The forces are summed in the fixed order after: a run is repeatable on any threads.
  m_pair_cut.resize(shares + 1);
  for (std::size_t t = 0; t <= shares; ++t) {
    const std::size_t c = m_cut[t];
    m_pair_cut[t] = static_cast<std::size_t>(
        std::lower_bound(m_pairs.begin(), m_pairs.end(), c, [](const std::pair<std::size_t, std::size_t>& p, std::size_t v) { return p.first < v; }) -
        m_pairs.begin());
  }
  std::atomic<bool> too_deep{false};  // a continuing contact exceeds the overlap guard
  m_pair_hit.resize(np);
  m_pair_ended.resize(np, 0);
  m_pair_cp.resize(np);
  m_pair_job.resize(np);
  m_wall_cp.resize(n * nw);
  m_wall_jobs.resize(shares);
  m_wall_open.resize(shares);
  auto pair_narrow = [&](std::size_t k) {
    const auto [a, b] = m_pairs[k];
    const bool swap = m_id[b] < m_id[a];  // key order by id: the history's sign convention is fixed
    const std::size_t i = swap ? b : a, j = swap ? a : b;
    const Shape& si = m_templates[static_cast<std::size_t>(m_tmpl[i])].shape;
    const Shape& sj = m_templates[static_cast<std::size_t>(m_tmpl[j])].shape;
    ContactPoint cp;
    bool touch = false;
    const double reach = m_rb[i] + m_rb[j];
    if ((m_x[i] - m_x[j]).squaredNorm() >= reach * reach) {
      touch = false;  // bounding spheres apart (world vertices were not computed for such pairs)
    } else if (si.is_sphere() && sj.is_sphere()) {
      touch = sphere_sphere(m_x[i], si.sphere_radius, m_x[j], sj.sphere_radius, cp);
    } else if (si.is_sphere() || sj.is_sphere()) {
      // the sphere's centre in the polyhedron's body frame, where its faces are; the contact back in the world
      const std::size_t s = si.is_sphere() ? i : j, p = si.is_sphere() ? j : i;
      const Shape& ps = si.is_sphere() ? sj : si;
      const Mat3& r = m_world_r[p];
      const Vec3 local = r.transpose() * (m_x[s] - m_x[p]);
      touch = sphere_polyhedron(local, (si.is_sphere() ? si : sj).sphere_radius, ps.polyhedron->vertices(), ps.polyhedron->mesh(),
                                ps.polyhedron->face_normals(), cp);
      if (touch) {
        cp.point = m_x[p] + r * cp.point;
        cp.normal = r * cp.normal;  // from the polyhedron to the sphere
        if (sj.is_sphere()) cp.normal = -cp.normal;
      }
    } else {
      touch = polyhedron_polyhedron(*si.polyhedron, m_world_r[i], m_x[i], *sj.polyhedron, m_world_r[j], m_x[j], cp, &m_pair_warm[k]);
    }
    if (m_pair_hit[k] != char(touch)) m_pair_hit[k] = touch;  // unwritten while unchanged
    if (touch) m_pair_cp[k] = cp;  // read only where the pair touches
    Contact*& c = m_pair_contact[k];
    if (!touch) {
      if (c) c = nullptr, m_pair_ended[k] = 1;  // erased below without a search of the map
      return;
    }
    if (!c) return;
    c->stamp = m_stamp;
    ContactJob& job = m_pair_job[k];
    job = make_job(i, static_cast<long>(j), -1, m_pair_cp[k], c);
    if (!overlap_allowed(job)) too_deep.store(true, std::memory_order_relaxed);  // named below, in the fixed order
    evaluate_contact(job);
  };
  // returns the in-place contacts (continuing ones with a wall keyed 0: planes, one mesh point)
  auto wall_narrow = [&](std::size_t t, std::size_t i) -> std::size_t {
    const double rb = m_rb[i];
    const ParticleTemplate& tp = m_templates[static_cast<std::size_t>(m_tmpl[i])];
    std::size_t in_place = 0;
    for (std::size_t w = 0; w < nw; ++w) {
      const Wall& wall = m_walls[w];
      const std::size_t slot = i * nw + w;
      std::vector<ContactPoint>& cps = m_wall_cp[slot];
      if (!cps.empty()) cps.clear();  // unwritten while empty (as m_pair_hit)
      if (!wall.is_plane && !near_wall(i, w, rb)) continue;
      if (wall.is_plane) {
        const double dist = wall.plane_normal.dot(m_x[i]) - wall.plane_offset;
        if (dist >= rb) continue;
        ContactPoint cp;
        if (tp.shape.is_sphere()) {
          cp.overlap = rb - dist;
          cp.normal = wall.plane_normal;
          cp.point = m_x[i] - dist * wall.plane_normal;
          cps.push_back(cp);
        } else if (polyhedron_plane(*tp.shape.polyhedron, m_world_r[i], m_x[i], wall.plane_normal, wall.plane_offset, cp)) {
          cps.push_back(cp);
        }
      } else if (!wall.pieces.empty()) {
        // convex solids: each met as a particle would meet it (the piece index keys the history)
        for (std::size_t k = 0; k < wall.pieces.size(); ++k) {
          const PiecePose& pose = m_piece_pose[w][k];
          if (!pose.within(m_x[i], rb)) continue;
          ContactPoint cp;
          const TriMesh& faces = wall.pieces[k].faces;
          const bool touch = tp.shape.is_sphere()
                                 ? sphere_polyhedron(m_x[i], rb, pose.v, faces, pose.n, cp)
                                 : polyhedron_convex_solid(*tp.shape.polyhedron, m_world_r[i], m_x[i], pose.v, faces, pose.n, cp);
          if (!touch) continue;
          cp.feature = static_cast<int>(k);
          cps.push_back(cp);
        }
      } else if (tp.shape.is_sphere()) {
        sphere_mesh(m_x[i], rb, wall.mesh, wall.normals, cps);
      } else {
        polyhedron_mesh(*tp.shape.polyhedron, m_world_r[i], m_x[i], wall.mesh, wall.normals, cps);
      }
      if (cps.empty()) continue;
      std::vector<ContactJob>& jobs = m_wall_jobs[t];
      ContactLink& link = m_wall_link[slot];
      // the particle's one contact with the wall, touched in the last evaluation (so not erased since):
      // its history is its own, its laws run here; every other one is opened below in the fixed order
      if (cps.size() == 1 && wall.pieces.empty() && link.c && link.stamp + 1 == m_stamp) {
        ContactJob& job = jobs.emplace_back(make_job(i, -1, static_cast<int>(w), cps[0], link.c));
        if (!overlap_allowed(job)) too_deep.store(true, std::memory_order_relaxed);
        link.stamp = m_stamp;
        link.c->stamp = m_stamp;
        ++in_place;
        evaluate_contact(job);
      } else {
        m_wall_open[t].push_back(OpenSlot{slot, t, jobs.size()});  // its jobs: the next cps.size() of the list
        jobs.resize(jobs.size() + cps.size());
      }
    }
    return in_place;
  };
  double pair_time0 = 0.0, wall_time0 = 0.0;  // share 0's (the phase timer's split of the region)
  const bool narrow_parallel = m_threads_pay && (np > m_parallel_min || near_walls > m_parallel_min);
  for_shares(m_cut, m_team, narrow_parallel, [&](std::size_t t, std::size_t lo, std::size_t hi) {
    const double t0 = now_s();
    for (std::size_t k = m_pair_cut[t]; k < m_pair_cut[t + 1]; ++k) pair_narrow(k);
    const double t1 = now_s();
    m_wall_open[t].clear();
    m_wall_jobs[t].clear();
    std::size_t in_place = 0;
    for (std::size_t i = lo; i < hi && nw > 0; ++i) in_place += wall_narrow(t, i);
    const double t2 = now_s();
    m_share_count[t] = in_place;
    if (narrow_parallel) m_split.record(t, t2 - t0);
    if (t == 0) pair_time0 = t1 - t0, wall_time0 = t2 - t1;
  });
  std::size_t in_place = 0;
  for (std::size_t c : m_share_count) in_place += c;
  lap_split(&PhaseTimes::pair_contacts, &PhaseTimes::wall_contacts,
            pair_time0 + wall_time0 > 0.0 ? pair_time0 / (pair_time0 + wall_time0) : 1.0);
  // the touching pairs in pair order; each keeps its job in place (a continuing one evaluated above, a new
  // one opened here in the fixed order and evaluated with the new wall contacts below): no job is copied
  m_jobs_shared = false;
  m_hit_pairs.clear();
  m_fresh_pairs.clear();
  for (std::size_t k = 0; k < np; ++k) {
    if (m_pair_ended[k]) {
      m_pair_ended[k] = 0;
      const auto it = m_contacts.find(pair_key(m_pairs[k].first, m_pairs[k].second));
      if (it != m_contacts.end()) end_contact(it);
    }
    if (!m_pair_hit[k]) continue;
    m_hit_pairs.push_back(k);
    if (m_pair_contact[k]) {
      if (too_deep.load(std::memory_order_relaxed)) check_overlap(m_pair_job[k]);  // (its job is read only then)
      continue;
    }
    const auto [a, b] = m_pairs[k];
    const bool swap = m_id[b] < m_id[a];
    const std::size_t i = swap ? b : a, j = swap ? a : b;
    ContactJob& job = m_pair_job[k];
    job = make_job(i, static_cast<long>(j), -1, m_pair_cp[k], nullptr);
    check_overlap(job);
    job.c = &m_contacts[Key{m_id[i], m_id[j], 0}];  // a pair's key is its own: no other job shares it
    job.c->stamp = m_stamp;
    m_pair_contact[k] = job.c;
    m_fresh_pairs.push_back(k);
  }
  m_touched = m_hit_pairs.size() + in_place;
  lap(&PhaseTimes::open_pairs);
  // the wall contacts not evaluated in place, opened in the fixed order (wall, then particle), after the
  // overlap guard of those that were (when one of them is too deep, every wall contact in that order)
  if (too_deep.load(std::memory_order_relaxed))
    for (std::size_t w = 0; w < nw; ++w)
      for (std::size_t i = 0; i < n; ++i)
        for (const ContactPoint& cp : m_wall_cp[i * nw + w]) check_overlap(make_job(i, -1, static_cast<int>(w), cp, nullptr));
  m_open_slots.clear();
  for (const auto& list : m_wall_open) m_open_slots.insert(m_open_slots.end(), list.begin(), list.end());
  if (nw > 1)
    std::sort(m_open_slots.begin(), m_open_slots.end(), [nw](const OpenSlot& a, const OpenSlot& b) {
      return a.slot % nw != b.slot % nw ? a.slot % nw < b.slot % nw : a.slot < b.slot;
    });
  m_new_wall_jobs.clear();
  for (const auto& [slot, share, first] : m_open_slots) {
    const std::size_t i = slot / nw, w = slot % nw;
    const std::vector<ContactPoint>& cps = m_wall_cp[slot];
    ContactJob* jobs = m_wall_jobs[share].data() + first;
    const bool single = cps.size() == 1 && m_walls[w].pieces.empty();  // keyed 0: the particle's one contact with the wall
    for (std::size_t k = 0; k < cps.size(); ++k) {
      jobs[k] = open_contact(i, -1, static_cast<int>(w), cps[k], static_cast<std::uint32_t>(single ? 0 : cps[k].feature),
                             single ? &m_wall_link[slot] : nullptr);
      m_new_wall_jobs.push_back(&jobs[k]);
    }
  }
  lap(&PhaseTimes::open_walls);
  // the laws of the new contacts in parallel (each reads the poses and changes only its own history); two
  // contacts of one history (a mesh wall's features keyed alike) go one by one
  const std::size_t nf = m_fresh_pairs.size(), nj = m_new_wall_jobs.size();
  const std::size_t fresh = nf + nj;
  parallel_for(fresh, m_team, m_threads, m_threads_pay && !m_jobs_shared && fresh > 2 * m_parallel_min, 64, [&](std::size_t k) {
    evaluate_contact(k < nf ? m_pair_job[m_fresh_pairs[k]] : *m_new_wall_jobs[k - nf]);
  });
  lap(&PhaseTimes::laws);
  accumulate_contacts();
  lap(&PhaseTimes::sums);
  // the contacts that ended: the pairs' were erased above; a wall contact remembered from the last
  // evaluation and not touched in this one ends here; the whole map is swept only when some other contact
  // ended (each touched contact was counted once: the map holds more), e.g. a mesh wall's feature
  for (std::size_t i = 0; i < n && m_touched != m_contacts.size(); ++i)
    for (std::size_t w = 0; w < nw; ++w) {
      ContactLink& link = m_wall_link[i * nw + w];
      // remembered from the last evaluation (so not erased since) and not touched in this one, through the
      // link or as a mesh wall's feature 0 of the same key
      if (!link.c || link.stamp + 1 != m_stamp || link.c->stamp == m_stamp) continue;
      const auto it = m_contacts.find(Key{m_id[i], wall_bit | static_cast<std::uint64_t>(w), 0});
      if (it != m_contacts.end()) end_contact(it);
      link = ContactLink{};
    }
  if (m_touched != m_contacts.size())
    for (auto it = m_contacts.begin(); it != m_contacts.end();) {
      if (it->second.stamp == m_stamp) {
        ++it;
      } else {
        m_dissipated += it->second.spring;
        it = m_contacts.erase(it);
      }
    }
  lap(&PhaseTimes::end_contacts);
}

bool System::PiecePose::within(const Vec3& x, double r) const {
  if ((x - lo).minCoeff() <= -r || (hi - x).minCoeff() <= -r) return false;
  for (std::size_t f = 0; f < n.size(); ++f)
    if (n[f].dot(x) - d[f] >= r) return false;  // in front of a face's plane by more than r: apart
  return true;
}

std::vector<System::Overlap> System::overlaps(double fraction) const {
  System probe(*this);  // the narrow phase of a force evaluation on a copy: nothing here moves or is booked
  probe.m_pairs_valid = false;
  probe.m_max_overlap = std::numeric_limits<double>::infinity();  // the guard would stop at the first one
  probe.compute_forces();
  std::vector<Overlap> out;
  const auto radius = [&](std::size_t i) { return m_templates[static_cast<std::size_t>(m_tmpl[i])].shape.contact_radius(); };
  for (std::size_t k = 0; k < probe.m_pairs.size(); ++k) {
    if (!probe.m_pair_hit[k]) continue;
    const auto [a, b] = probe.m_pairs[k];
    const double f = probe.m_pair_cp[k].overlap / std::min(radius(a), radius(b));
    if (f > fraction) out.push_back({a, static_cast<long>(b), -1, probe.m_pair_cp[k].overlap, f});
  }
  const std::size_t nw = m_walls.size();
  for (std::size_t i = 0; i < m_id.size() && nw > 0; ++i)
    for (std::size_t w = 0; w < nw; ++w)
      for (const ContactPoint& cp : probe.m_wall_cp[i * nw + w])
        if (cp.overlap / radius(i) > fraction) out.push_back({i, -1, static_cast<int>(w), cp.overlap, cp.overlap / radius(i)});
  std::stable_sort(out.begin(), out.end(), [](const Overlap& a, const Overlap& b) { return a.fraction > b.fraction; });
  return out;
}

namespace {
// the Taylor coefficients as products: a division by 6 is not a multiplication by a rounded 1/6 to the
// compiler, and four divisions on the dependency chain of each sub-rotation cost more than the rest of it
constexpr double kInv6 = 1.0 / 6.0, kInv12 = 1.0 / 12.0, kInv20 = 1.0 / 20.0, kInv30 = 1.0 / 30.0;

/// An isotropic body (equal principal moments) turns at constant angular velocity omega = L / I between
/// kicks: the exact rotation by |omega| h about omega, one quaternion product instead of five.
void rotate_isotropic(Quat& q, const Vec3& l_world, double inv_moment, double h) {
  const Vec3 half = (0.5 * h * inv_moment) * l_world;  // half the rotation vector
  const double x2 = half.squaredNorm();
  if (x2 == 0.0) return;
  double c, sx;  // cos |x| and sin |x| / |x|
  if (x2 < 2.5e-5) {  // |x| < 5e-3: Taylor series exact to round-off (see rotate)
    c = 1.0 - x2 * 0.5 * (1.0 - x2 * kInv12 * (1.0 - x2 * kInv30));
    sx = 1.0 - x2 * kInv6 * (1.0 - x2 * kInv20);
  } else {
    const double x = std::sqrt(x2);
    c = std::cos(x);
    sx = std::sin(x) / x;
  }
  const Quat dq(c, sx * half.x(), sx * half.y(), sx * half.z());
  q = dq * q;
  q.normalize();
}

/// Free-rotor splitting: rotations about the principal axes x (h/2), y (h/2), z (h), y (h/2), x (h/2).
/// Each sub-rotation by phi about body axis k turns the body-frame angular momentum by -phi and the
/// orientation by +phi; both come from one sincos of phi/2 (cos phi = c^2 - s^2, sin phi = 2 s c).
/// `Lanes` bodies at once, each exactly as alone: the five sub-rotations of one body are a chain of
/// dependent operations (about 300 cycles of latency, a quarter of a dense polyhedral bed's time, measured),
/// and two independent chains side by side let the processor overlap them.
template <int Lanes>
void rotate(Quat* const* q, const Vec3* const* l_world, const Vec3* const* inv_inertia, double h) {
  static const int axes[5] = {0, 1, 2, 1, 0};
  static const double parts[5] = {0.5, 0.5, 1.0, 0.5, 0.5};
  Vec3 lb[Lanes], qv[Lanes];
  double qw[Lanes];
  for (int j = 0; j < Lanes; ++j) {
    lb[j] = q[j]->conjugate() * *l_world[j];
    qw[j] = q[j]->w();
    qv[j] = q[j]->vec();
  }
  for (int st = 0; st < 5; ++st) {
    const int k = axes[st];
    const int a = k == 2 ? 0 : k + 1, b = k == 0 ? 2 : k - 1;
    for (int j = 0; j < Lanes; ++j) {
      const double phi = parts[st] * h * lb[j](k) * (*inv_inertia[j])(k);
      if (phi == 0.0) continue;
      // the half angle of one step is small: its Taylor series is exact to round-off below 5e-3 rad
      // (the first term dropped, x^7/5040, is below 2e-20), and costs no library call
      const double x = 0.5 * phi, x2 = x * x;
      double s, c;
      if (std::abs(x) < 5e-3) {
        s = x * (1.0 - x2 * kInv6 * (1.0 - x2 * kInv20));
        c = 1.0 - x2 * 0.5 * (1.0 - x2 * kInv12 * (1.0 - x2 * kInv30));
      } else {
        s = std::sin(x);
        c = std::cos(x);
      }
      const double cp = c * c - s * s, sp = 2.0 * s * c;
      // lb <- R_k(-phi) lb
      const double la = lb[j](a), lbb = lb[j](b);
      lb[j](a) = cp * la + sp * lbb;
      lb[j](b) = -sp * la + cp * lbb;
      // q <- q (c, s e_k): w' = w c - s v_k, v_k' = w s + c v_k, v_a' = c v_a + s v_b, v_b' = c v_b - s v_a
      Vec3& v = qv[j];
      const double w2 = qw[j] * c - s * v(k), vk = qw[j] * s + c * v(k), va = c * v(a) + s * v(b), vb = c * v(b) - s * v(a);
      qw[j] = w2;
      v(k) = vk;
      v(a) = va;
      v(b) = vb;
    }
  }
  for (int j = 0; j < Lanes; ++j) {
    *q[j] = Quat(qw[j], qv[j].x(), qv[j].y(), qv[j].z());
    q[j]->normalize();
  }
}
}  // namespace

void System::step() {
  const double h = m_dt;
  const std::size_t n = m_id.size();
  if (m_step == 0 && !m_have_last) compute_forces();
  lap(nullptr);  // each phase's time runs from the end of the one before
  if (m_sort_interval > 0 && m_step > 0 && m_step % m_sort_interval == 0 && n >= m_sort_min) {
    sort_particles();
    lap(&PhaseTimes::pair_list);
  }
  // per particle in the even shares (as many as the last force evaluation's, for today's particles), so on
  // any threads the same numbers
  const bool parallel = m_threads_pay;  // (see compute_forces)
  even_cuts(n, m_split.shares(), m_even_cut);
  // in pairs of particles, whose rotations run side by side (see rotate); each particle's numbers are
  // those it has alone
  constexpr std::size_t group = 2;
  // the walls move first (their motion is prescribed), so the drift can also pose the particles for the
  // force evaluation
  for (auto& w : m_walls) {
    const auto kind = w.motion.kind;
    if (kind == WallMotion::Kind::translation || kind == WallMotion::Kind::oscillation || kind == WallMotion::Kind::path) {
      // move by the exact displacement of the prescribed motion over this step
      const Vec3 dx = w.motion.offset_at(m_time + h) - w.motion.offset_at(m_time);
      w.current_velocity = w.motion.velocity_at_time(m_time + h);
      if (w.is_plane) w.plane_offset += w.plane_normal.dot(dx);
      for (Vec3& v : w.mesh.vertices) v += dx;
      w.motion.axis_point += dx;
    } else if (w.motion.kind == WallMotion::Kind::rotation) {
      const Eigen::AngleAxisd r(w.motion.omega * h, w.motion.axis);
      for (Vec3& v : w.mesh.vertices) v = w.motion.axis_point + r * (v - w.motion.axis_point);
      for (Vec3& nn : w.normals) nn = r * nn;
    }
  }
  // the force evaluation's skin test and poses on the way, while the particle's lines are at hand: the
  // particles that moved beyond half the skin since the pair list was built, and each one's angular
  // velocity, rotation and nearness to a wall (pose_particle), when there is a list for today's
  // particles; a rebuild of the list makes the evaluation pose them again (m_links_version)
  const bool count_moved = m_pairs_valid && m_x_at_build.size() == n && m_in_pair.size() == n;
  const double skin2 = 0.25 * m_skin * m_skin;
  const std::size_t shares = m_even_cut.size() - 1;
  m_share_count.assign(shares, 0);
  m_share_near.assign(shares, 0);
  m_share_poly.assign(shares, 0);
  if (count_moved) {
    place_walls();
    m_w.resize(n);
    m_world_r.resize(n);
  }
  for_shares(m_even_cut, m_team, parallel, [&](std::size_t t, std::size_t lo, std::size_t hi) {
    std::size_t moved = 0, near_count = 0, polyhedra = 0;
    for (std::size_t g = lo; g < hi; g += group) {
      Quat* q[group];
      const Vec3* l[group];
      const Vec3* inv[group];
      int lanes = 0;
      for (std::size_t i = g; i < std::min(hi, g + group); ++i) {
        const auto t = static_cast<std::size_t>(m_tmpl[i]);
        m_v[i] += (0.5 * h * m_inv_mass[t]) * m_f[i];
        m_l[i] += 0.5 * h * m_t[i];
        m_x[i] += h * m_v[i];
        if (m_isotropic[t]) {
          rotate_isotropic(m_q[i], m_l[i], m_inv_inertia[t].x(), h);
        } else {
          q[lanes] = &m_q[i];
          l[lanes] = &m_l[i];
          inv[lanes] = &m_inv_inertia[t];
          ++lanes;
        }
      }
      if (lanes == 2) {
        rotate<2>(q, l, inv, h);
      } else {
        for (int j = 0; j < lanes; ++j) rotate<1>(q + j, l + j, inv + j, h);
      }
    }
    if (count_moved)
      for (std::size_t i = lo; i < hi; ++i) {
        if ((m_x[i] - m_x_at_build[i]).squaredNorm() > skin2) ++moved;
        pose_particle(i, near_count, polyhedra);
      }
    m_share_count[t] = moved;
    m_share_near[t] = near_count;
    m_share_poly[t] = polyhedra;
  });
  if (count_moved) {
    std::size_t moved = 0;
    for (std::size_t c : m_share_count) moved += c;
    m_moved_ahead = static_cast<long long>(moved);
    m_near_walls = m_polyhedra = 0;
    for (std::size_t c : m_share_near) m_near_walls += c;
    for (std::size_t c : m_share_poly) m_polyhedra += c;
    m_poses_ahead = true;
    m_poses_links = m_links_version;
  }
  lap(&PhaseTimes::integration);
  // the closing half kick, given by the force evaluation's sums to each particle once its force is whole
  // (accumulate_contacts); it and the drift's counts and poses are cleared however the evaluation ends
  struct AheadScope {
    System& s;
    ~AheadScope() {
      s.m_kick_h = 0.0;
      s.m_moved_ahead = -1;
      s.m_poses_ahead = false;
    }
  } ahead_scope{*this};
  m_kick_h = h;
  m_share_bad.clear();
  // the watches alive now, held for the step (their tests run in the sums, beside the kick)
  m_live.clear();
  m_live_number.clear();
  for (std::size_t k = 0; k < m_watches.size(); ++k)
    if (auto w = m_watches[k].lock()) {
      m_live.push_back(std::move(w));
      m_live_number.push_back(k);
    }
  m_live_hits.resize(m_live.size());
  m_watches_ran = false;
  m_watch_step = ~std::uint64_t{0};
  compute_forces();
  for (Wall& w : m_walls) {  // the means over any interval (a sensor's reading, a smoothed turbine torque)
    w.impulse += h * w.force;
    w.angular_impulse += h * w.torque;
    w.energy += h * w.power;
  }
  std::size_t nonfinite = 0;
  for (std::size_t c : m_share_bad) nonfinite += c;
  m_split.rebalance();
  m_time += h;
  ++m_step;
  m_have_last = true;
  if (m_watches_ran) {  // each watch's flags, the shares' in share order (ascending indices)
    for (std::size_t w = 0; w < m_live.size(); ++w) {
      std::vector<std::size_t>& all = m_watch_hits[m_live_number[w]];
      all.clear();
      for (const auto& share : m_live_hits[w]) all.insert(all.end(), share.begin(), share.end());
    }
    m_watch_step = m_step;
    m_watch_edits = m_edits;
    m_watched_size = n;
  }
  m_live.clear();  // (the system holds its watches weakly between steps)
  lap(&PhaseTimes::integration);
  check_guards(nonfinite);
  lap(&PhaseTimes::guards);
}

bool System::finite_state(std::size_t i) const { return m_x[i].allFinite() && m_v[i].allFinite() && m_l[i].allFinite(); }

void System::check_guards(std::size_t nonfinite) {
  // the count comes from the loop that integrated the particles (on their threads); the first one named here
  for (std::size_t i = 0; i < m_id.size() && nonfinite > 0; ++i)
    if (!finite_state(i))
      throw SimulationError(fmt::format("step {}: particle {} ({}) has a non-finite position, velocity or angular momentum",
                                        m_step, m_id[i], m_templates[static_cast<std::size_t>(m_tmpl[i])].name));
  if (m_step % 1000 != 0) return;
  const Energies e = energies();
  // mechanical energy: without damping and friction it is conserved, with them it falls; it must not
  // grow beyond the work the walls do (the dissipation ledger is not part of the check: its per-contact
  // estimate is exact only to O(dt))
  const double total = e.kinetic + e.rotational + e.potential + e.elastic - e.wall_work - e.inserted;
  if (!std::isfinite(total)) {
    // finite states whose energy overflows (a velocity near 1e154 m/s): name the particle that carries it
    std::size_t worst = 0;
    double kmax = -1.0;
    for (std::size_t i = 0; i < m_id.size(); ++i) {
      const double k = particle_energy(i);
      if (!std::isfinite(k) || std::abs(k) > kmax) {
        kmax = std::isfinite(k) ? std::abs(k) : std::numeric_limits<double>::infinity();
        worst = i;
        if (!std::isfinite(k)) break;
      }
    }
    throw SimulationError(fmt::format("step {}: the energy is not finite (kinetic {:g}, potential {:g}, elastic {:g} J); particle {} ({}) "
                                      "at speed {:g} m/s",
                                      m_step, e.kinetic, e.potential, e.elastic, m_id.empty() ? 0 : m_id[worst],
                                      m_id.empty() ? std::string("none") : m_templates[static_cast<std::size_t>(m_tmpl[worst])].name,
                                      m_id.empty() ? 0.0 : m_v[worst].norm()));
  }
  if (m_have_last && m_step > 1000) {
    // an explosion, not bookkeeping noise: the energy ledger is exact only to O(dt) within a contact
    // against the moving energy, or for a resting bed 5 % of lifting every particle by its own size
    double bed = 0.0;
    for (std::size_t i = 0; i < m_id.size(); ++i) {
      const ParticleTemplate& t = m_templates[static_cast<std::size_t>(m_tmpl[i])];
      bed += t.mass * m_gravity.norm() * 2.0 * t.shape.bounding_radius();
    }
    const double scale = std::max({1e-12, e.kinetic + e.rotational + e.elastic, 0.1 * bed});
    if (m_energy_guard > 0.0 && total - m_last_total > m_energy_guard * scale) {
      std::size_t worst = 0;
      double kmax = -1.0;
      for (std::size_t i = 0; i < m_id.size(); ++i) {
        const double k = 0.5 * m_templates[static_cast<std::size_t>(m_tmpl[i])].mass * m_v[i].squaredNorm();
        if (k > kmax) {
          kmax = k;
          worst = i;
        }
      }
      const Energies& l = m_last_parts;
      std::string parts =
          m_have_parts ? fmt::format("; since step {}: kinetic {:+.3g}, rotational {:+.3g}, potential {:+.3g}, elastic {:+.3g}, wall "
                                     "work {:+.3g}, inserted {:+.3g} J; {} particles",
                                     m_step - 1000, e.kinetic - l.kinetic, e.rotational - l.rotational, e.potential - l.potential,
                                     e.elastic - l.elastic, e.wall_work - l.wall_work, e.inserted - l.inserted, m_id.size())
                       : std::string();
      // the contact holding the most elastic energy (where an energy jump usually sits)
      const Contact* big = nullptr;
      Key big_key{0, 0, 0};
      for (const auto& [k, c] : m_contacts)
        if (c.stamp == m_stamp && (!big || c.elastic > big->elastic)) big = &c, big_key = k;
      std::string where;
      if (big) {
        const std::string other = (big_key.b & wall_bit) ? "wall " + m_walls.at(static_cast<std::size_t>(big_key.b & ~wall_bit)).name
                                                         : fmt::format("particle {}", big_key.b);
        where = fmt::format("; largest contact: particle {} with {} (feature {}), {:.3g} J", big_key.a, other, big_key.sub, big->elastic);
      }
      parts += where;
      throw SimulationError(fmt::format("step {}: the energy grew by {:.3g} J without work done on the system (fastest "
                                        "particle {}, {:.3g} m/s{}): time step too large for the contacts",
                                        m_step, total - m_last_total, m_id.empty() ? 0 : m_id[worst],
                                        m_id.empty() ? 0.0 : m_v[worst].norm(), parts));
    }
  }
  m_last_total = total;
  m_last_parts = e;
  m_have_parts = true;
}

double System::particle_energy(std::size_t i) const {
  const ParticleTemplate& t = m_templates[static_cast<std::size_t>(m_tmpl[i])];
  return 0.5 * t.mass * m_v[i].squaredNorm() + 0.5 * m_l[i].dot(angular_velocity(i)) - t.mass * m_gravity.dot(m_x[i]);
}

System::ContactCensus System::census() const {
  ContactCensus c;
  c.listed_pairs = m_pairs.size();
  for (const auto& [key, contact] : m_contacts) ++((key.b & wall_bit) ? c.wall_contacts : c.pair_contacts);
  return c;
}

Energies System::energies() const {
  Energies e;
  for (std::size_t i = 0; i < m_id.size(); ++i) {
    const ParticleTemplate& t = m_templates[static_cast<std::size_t>(m_tmpl[i])];
    e.kinetic += 0.5 * t.mass * m_v[i].squaredNorm();
    e.rotational += 0.5 * m_l[i].dot(angular_velocity(i));
    e.potential -= t.mass * m_gravity.dot(m_x[i]);
  }
  for (const auto& [k, c] : m_contacts) e.elastic += c.elastic;
  e.dissipated = m_dissipated;
  e.wall_work = m_wall_work;
  e.inserted = m_inserted;
  e.fracture = m_fracture;
  return e;
}

void System::save_state(core::Hdf5Writer& out, const std::string& g) const {
  out.group(g);
  const auto n = static_cast<std::uint64_t>(m_id.size());
  auto vec3 = [&](const std::vector<Vec3>& v) {
    std::vector<double> d;
    for (const Vec3& x : v) d.insert(d.end(), {x.x(), x.y(), x.z()});
    return d;
  };
  std::vector<double> q;
  for (const Quat& x : m_q) q.insert(q.end(), {x.w(), x.x(), x.y(), x.z()});
  out.write(g + "/id", m_id, {n});
  out.write(g + "/template", std::vector<std::int64_t>(m_tmpl.begin(), m_tmpl.end()), {n});
  out.write(g + "/position", vec3(m_x), {n, 3}, "m");
  out.write(g + "/velocity", vec3(m_v), {n, 3}, "m/s");
  out.write(g + "/orientation", q, {n, 4}, "quaternion w x y z");
  out.write(g + "/angular_momentum", vec3(m_l), {n, 3}, "kg m2/s");
  out.write(g + "/force", vec3(m_f), {n, 3}, "N");
  out.write(g + "/torque", vec3(m_t), {n, 3}, "N m");
  out.write(g + "/compressive_force", m_cf, {n}, "N");
  out.write(g + "/state_slot", m_slot, {n});
  out.write(g + "/tag", m_tag, {n});
  out.write(g + "/position_at_build", vec3(m_x_at_build), {n, 3}, "m");
  std::vector<std::uint64_t> pairs;
  for (const auto& [a, b] : m_pairs) pairs.insert(pairs.end(), {m_id[a], m_id[b]});
  out.write(g + "/pairs", pairs, {pairs.size() / 2, 2});
  std::vector<double> sep;
  std::vector<std::int64_t> starts;
  for (std::size_t k = 0; k < m_pairs.size(); ++k) {
    const PairWarmStart w = k < m_pair_warm.size() ? m_pair_warm[k] : PairWarmStart{};
    sep.insert(sep.end(), {w.separating.x(), w.separating.y(), w.separating.z()});
    starts.insert(starts.end(), {w.support_i, w.support_j});
    starts.insert(starts.end(), w.tetrahedron.begin(), w.tetrahedron.end());
  }
  out.write(g + "/pair_separation", sep, {m_pairs.size(), 3}, "GJK's last separating direction per pair (zero: none)");
  // per pair: the vertex where each body's first climb starts, the enclosing tetrahedron's four pairs of
  // support vertices (-1: none)
  out.write(g + "/pair_warm_start", starts, {m_pairs.size(), 10});
  std::vector<std::uint64_t> keys;
  std::vector<double> hist, roll;
  for (const auto& [k, c] : m_contacts) {
    keys.insert(keys.end(), {k.a, k.b, k.sub});
    const Vec3& t = c.history.tangential_displacement;
    hist.insert(hist.end(), {t.x(), t.y(), t.z(), c.history.max_overlap, c.elastic});
    const Vec3& r = c.history.rolling_torque;
    roll.insert(roll.end(), {r.x(), r.y(), r.z(), c.history.tangential_stiffness, c.spring});
  }
  out.write(g + "/contact_keys", keys, {keys.size() / 3, 3});
  out.write(g + "/contact_history", hist, {hist.size() / 5, 5}, "tangential displacement m (3), max overlap m, elastic J");
  out.write(g + "/contact_spring", roll, {roll.size() / 5, 5},
            "rolling spring torque on the first body N m (3), tangential stiffness of the last step N/m, spring energy J");
  std::vector<double> walls;
  for (const Wall& w : m_walls) walls.insert(walls.end(), {w.plane_offset, w.motion.axis_point.x(), w.motion.axis_point.y(), w.motion.axis_point.z()});
  out.write(g + "/wall_pose", walls, {m_walls.size(), 4});
  std::vector<double> wi;
  for (const Wall& w : m_walls)
    wi.insert(wi.end(), {w.impulse.x(), w.impulse.y(), w.impulse.z(), w.angular_impulse.x(), w.angular_impulse.y(), w.angular_impulse.z(),
                         w.energy});
  out.write(g + "/wall_impulse", wi, {m_walls.size(), 7}, "impulse N s (3), angular impulse N m s (3), energy J");
  std::vector<double> wv;
  for (const Wall& w : m_walls)
    for (const Vec3& v : w.mesh.vertices) wv.insert(wv.end(), {v.x(), v.y(), v.z()});
  out.write(g + "/wall_vertices", wv, {wv.size() / 3, 3}, "m");
  std::vector<double> wn;
  for (const Wall& w : m_walls)
    for (const Vec3& v : w.normals) wn.insert(wn.end(), {v.x(), v.y(), v.z()});
  out.write(g + "/wall_normals", wn, {wn.size() / 3, 3});
  out.write(g + "/clock", {m_time, m_dt, m_skin, m_dissipated, m_wall_work, m_last_total, m_inserted, m_fracture}, {8},
            "time s, dt s, skin m, dissipated J, wall work J, last guard total J, inserted J, fracture J");
  out.write(g + "/counters", std::vector<std::uint64_t>{m_step, m_next_id, m_pairs_valid ? 1u : 0u, m_have_last ? 1u : 0u}, {4});
}

void System::load_state(const core::Hdf5Reader& in, const std::string& g) {
  ++m_edits;
  const std::vector<std::uint64_t> ids = in.u64(g + "/id");
  const std::vector<std::int64_t> tm = in.i64(g + "/template");
  const std::size_t n = ids.size();
  auto vec3 = [&](const std::string& name) {
    const std::vector<double> d = in.doubles(g + "/" + name);
    if (d.size() != 3 * n) throw std::runtime_error("checkpoint: '" + name + "' does not match the particle count");
    std::vector<Vec3> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = Vec3(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
    return v;
  };
  for (auto t : tm)
    if (t < 0 || static_cast<std::size_t>(t) >= m_templates.size())
      throw std::runtime_error("checkpoint: a particle template the scenario does not define");
  m_id = ids;
  m_tmpl.assign(tm.begin(), tm.end());
  m_rb.resize(n);
  for (std::size_t i = 0; i < n; ++i) m_rb[i] = m_templates[static_cast<std::size_t>(m_tmpl[i])].shape.bounding_radius();
  m_x = vec3("position");
  m_v = vec3("velocity");
  m_l = vec3("angular_momentum");
  m_f = vec3("force");
  m_t = vec3("torque");
  m_x_at_build = vec3("position_at_build");
  m_cf = in.doubles(g + "/compressive_force");
  // the strongest contact's force and partner are recomputed by every step before anything reads them
  m_cf_partner.assign(m_cf.size(), kNoContact);
  m_cf_peak.assign(m_cf.size(), 0.0);
  m_slot = in.i64(g + "/state_slot");
  m_tag = in.exists(g + "/tag") ? in.i64(g + "/tag") : std::vector<std::int64_t>(n, -1);
  if (m_cf.size() != n || m_slot.size() != n || m_tag.size() != n) throw std::runtime_error("checkpoint: per-particle data do not match the particle count");
  const std::vector<double> q = in.doubles(g + "/orientation");
  m_q.resize(n);
  for (std::size_t i = 0; i < n; ++i) m_q[i] = Quat(q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]);
  m_index.clear();
  for (std::size_t i = 0; i < n; ++i) m_index[m_id[i]] = i;
  const std::vector<std::uint64_t> pairs = in.u64(g + "/pairs");
  m_pairs.clear();
  for (std::size_t k = 0; k + 1 < pairs.size(); k += 2) m_pairs.emplace_back(index_of(pairs[k]), index_of(pairs[k + 1]));
  if (!in.exists(g + "/pair_separation")) throw std::runtime_error("checkpoint: no pair separation directions (written by an older version)");
  const std::vector<double> sep = in.doubles(g + "/pair_separation");
  if (sep.size() != 3 * m_pairs.size()) throw std::runtime_error("checkpoint: the pair separation directions do not match the pairs");
  m_pair_warm.assign(m_pairs.size(), PairWarmStart{});
  for (std::size_t k = 0; k < m_pairs.size(); ++k) m_pair_warm[k].separating = Vec3(sep[3 * k], sep[3 * k + 1], sep[3 * k + 2]);
  // a checkpoint of an older version has no warm starts: the climbs start from the shapes' own, GJK runs
  if (in.exists(g + "/pair_warm_start")) {
    const std::vector<std::int64_t> starts = in.i64(g + "/pair_warm_start");
    if (starts.size() != 10 * m_pairs.size()) throw std::runtime_error("checkpoint: the pair warm starts do not match the pairs");
    for (std::size_t k = 0; k < m_pairs.size(); ++k) {
      const std::int64_t* w = starts.data() + 10 * k;
      m_pair_warm[k].support_i = static_cast<int>(w[0]);
      m_pair_warm[k].support_j = static_cast<int>(w[1]);
      for (std::size_t t = 0; t < 8; ++t) m_pair_warm[k].tetrahedron[t] = static_cast<int>(w[2 + t]);
    }
  }
  const std::vector<std::uint64_t> keys = in.u64(g + "/contact_keys");
  const std::vector<double> hist = in.doubles(g + "/contact_history");
  if (hist.size() != 5 * (keys.size() / 3)) throw std::runtime_error("checkpoint: the contact histories do not match the contact keys");
  if (!in.exists(g + "/contact_spring")) throw std::runtime_error("checkpoint: no contact springs (written by an older version)");
  const std::vector<double> roll = in.doubles(g + "/contact_spring");
  if (roll.size() != 5 * (keys.size() / 3)) throw std::runtime_error("checkpoint: the contact springs do not match the contact keys");
  m_contacts.clear();
  m_pair_contact_owner = nullptr;
  for (std::size_t k = 0; 3 * k + 2 < keys.size(); ++k) {
    Contact c;
    c.history.rolling_torque = Vec3(roll[5 * k], roll[5 * k + 1], roll[5 * k + 2]);
    c.history.tangential_stiffness = roll[5 * k + 3];
    c.spring = roll[5 * k + 4];
    c.history.tangential_displacement = Vec3(hist[5 * k], hist[5 * k + 1], hist[5 * k + 2]);
    c.history.max_overlap = hist[5 * k + 3];
    c.elastic = hist[5 * k + 4];
    m_contacts[Key{keys[3 * k], keys[3 * k + 1], static_cast<std::uint32_t>(keys[3 * k + 2])}] = c;
  }
  const std::vector<double> wp = in.doubles(g + "/wall_pose");
  if (wp.size() != 4 * m_walls.size()) throw std::runtime_error("checkpoint: the scenario has a different number of walls");
  if (!in.exists(g + "/wall_impulse")) throw std::runtime_error("checkpoint: no wall impulses (written by an older version)");
  const std::vector<double> wi = in.doubles(g + "/wall_impulse");
  if (wi.size() != 7 * m_walls.size()) throw std::runtime_error("checkpoint: the wall impulses do not match the walls");
  for (std::size_t w = 0; w < m_walls.size(); ++w) {
    m_walls[w].impulse = Vec3(wi[7 * w], wi[7 * w + 1], wi[7 * w + 2]);
    m_walls[w].angular_impulse = Vec3(wi[7 * w + 3], wi[7 * w + 4], wi[7 * w + 5]);
    m_walls[w].energy = wi[7 * w + 6];
  }
  const std::vector<double> wv = in.doubles(g + "/wall_vertices"), wn = in.doubles(g + "/wall_normals");
  std::size_t kv = 0, kn = 0;
  for (std::size_t w = 0; w < m_walls.size(); ++w) {
    Wall& wall = m_walls[w];
    wall.plane_offset = wp[4 * w];
    wall.motion.axis_point = Vec3(wp[4 * w + 1], wp[4 * w + 2], wp[4 * w + 3]);
    for (Vec3& v : wall.mesh.vertices) {
      if (3 * kv + 2 >= wv.size()) throw std::runtime_error("checkpoint: wall meshes differ from the scenario");
      v = Vec3(wv[3 * kv], wv[3 * kv + 1], wv[3 * kv + 2]);
      ++kv;
    }
    for (Vec3& v : wall.normals) {
      v = Vec3(wn[3 * kn], wn[3 * kn + 1], wn[3 * kn + 2]);
      ++kn;
    }
  }
  const std::vector<double> clock = in.doubles(g + "/clock");
  m_time = clock.at(0);
  m_dt = clock.at(1);
  m_skin = clock.at(2);
  m_dissipated = clock.at(3);
  m_wall_work = clock.at(4);
  m_last_total = clock.at(5);
  m_inserted = clock.at(6);
  m_fracture = clock.at(7);
  const std::vector<std::uint64_t> cnt = in.u64(g + "/counters");
  m_step = cnt.at(0);
  m_next_id = cnt.at(1);
  m_pairs_valid = cnt.at(2) != 0;
  m_have_last = cnt.at(3) != 0;
}

}  // namespace st::dem
