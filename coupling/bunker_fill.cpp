/// The DEM of a bunker's filling, its discharge by position and the plant's `dem` segregation source
/// (see bunker_fill.hpp).
#include "coupling/bunker_fill.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <unordered_map>

#include "core/atomic_file.hpp"
#include "core/hdf5.hpp"
#include "coupling/replicate_checkpointer.hpp"
#include "dem/contact_law.hpp"
#include "dem/simulation.hpp"
#include "dem/vtk_xml.hpp"

namespace st::coupling {

namespace {
namespace fs = std::filesystem;
using dem::Vec3;
constexpr double g = 9.81;
constexpr double kPacking = 0.6;           // solid fraction of the settled pile of spheres, for the model's size [-]
constexpr double kHeapSlope = 0.6249;      // tan 32 deg: the cone angle of Table 6.4's sample (section 6.4)
constexpr double kStepsPerContact = 16.0;  // automatic step: 1/16 of the shortest contact time
// The overlap guard of the filling is the Hertz overlap of its worst blow with a margin (fill_blow_overlap),
// within these bounds: the engine's own guard, and short of a sphere's centre reaching the wall.
constexpr double kGuardMargin = 1.2, kGuardLeast = 0.5, kGuardMost = 0.95;

std::string v3(const Vec3& v) { return fmt::format("[{:.9g}, {:.9g}, {:.9g}]", v.x(), v.y(), v.z()); }

/// The feed of one replicate: the charge's spheres in a seeded random order, released in the slab at the
/// feed rate when their spot is free; the run stops once the pile has settled.
class FillRun final : public dem::StepObserver {
 public:
  FillRun(const FillScenario& s, std::uint32_t seed) : m_s(s), m_layer(&belt_layer(s.belt_layer)), m_rng(seed) {
    for (std::size_t k = 0; k < s.groups.size(); ++k)
      for (int n = 0; n < s.groups[k].count; ++n) m_order.push_back(static_cast<int>(k));
    std::shuffle(m_order.begin(), m_order.end(), m_rng);
  }
  void after_step(dem::Simulation& run) override {
    dem::System& sys = run.system();
    if (fed_all()) return;
    m_owed += m_s.feed_rate * sys.time_step();
    const Vec3 lo = m_s.release - m_s.release_half, hi = m_s.release + m_s.release_half;
    for (int guard = 0; guard < 64 && !fed_all(); ++guard) {
      const int k = m_order[m_next];
      const dem::ParticleTemplate& tp = sys.particle_template(k);
      if (m_owed < tp.mass) return;
      std::mt19937 probe = m_rng;  // draw only what is inserted
      std::uniform_real_distribution<double> u(0.0, 1.0);
      // the centre at least a radius inside the slab and the bin's sides (a sphere released through a wall
      // would be thrown out of the model)
      const double r = tp.shape.bounding_radius();
      auto within = [&](double l, double h, double a) {
        l = std::max(l + r, r - a);
        h = std::min(h - r, a - r);
        return h > l ? l + u(probe) * (h - l) : 0.5 * (l + h);
      };
      const double px = within(lo.x(), hi.x(), 0.5 * m_s.width), py = within(lo.y(), hi.y(), 0.5 * m_s.depth);
      // its height in the belt's layer: the slab's height stands for the layer's
      const FillGroup& gr = m_s.groups[static_cast<std::size_t>(k)];
      const double height = m_layer->height(gr.band_lo, gr.band_hi, u(probe));
      const Vec3 x(px, py, lo.z() + height * (hi.z() - lo.z()));
      for (std::size_t i = sys.size(); i-- > 0;)  // the latest are nearest the slab
        if ((sys.position(i) - x).norm() < r + sys.particle_template(sys.template_of(i)).shape.bounding_radius()) return;
      m_rng = probe;
      sys.add_particle(k, x, release_velocity(m_s, height), dem::Quat::Identity(), Vec3::Zero(), k);
      m_owed -= tp.mass;
      ++m_next;
      m_last_feed = sys.time();
    }
  }
  bool fed_all() const { return m_next >= m_order.size(); }
  std::size_t fed() const { return m_next; }
  /// The feed's state for a checkpoint (the order is the seed's: rebuilt by the constructor).
  void save(core::Hdf5Writer& h5, const std::string& g) const {
    h5.group(g);
    std::ostringstream rng;
    rng << m_rng;
    h5.write_strings(g + "/rng", {rng.str()});
    h5.write(g + "/counters", std::vector<std::uint64_t>{m_next, m_order.size()}, {2});
    h5.write(g + "/sums", std::vector<double>{m_owed, m_last_feed}, {2}, "kg, s");
  }
  void load(const core::Hdf5Reader& in, const std::string& g) {
    const std::vector<std::uint64_t> counters = in.u64(g + "/counters");
    const std::vector<double> sums = in.doubles(g + "/sums");
    if (counters.size() != 2 || sums.size() != 2 || counters[1] != m_order.size() || counters[0] > m_order.size())
      throw std::runtime_error("a checkpoint of another filling (" + g + ")");
    std::istringstream rng(in.strings(g + "/rng").at(0));
    rng >> m_rng;
    if (!rng) throw std::runtime_error("the feed's random stream cannot be read (" + g + "/rng)");
    m_next = static_cast<std::size_t>(counters[0]);
    m_owed = sums[0];
    m_last_feed = sums[1];
  }
  std::size_t to_feed() const { return m_order.size(); }
  double last_feed() const { return m_last_feed; }

 private:
  const FillScenario& m_s;
  const BeltLayer* m_layer;
  std::mt19937 m_rng;
  std::vector<int> m_order;
  std::size_t m_next = 0;
  double m_owed = 0.0, m_last_feed = 0.0;
};

/// The fastest particle of the pile (below `top`: what the turbine still carries is not part of it) [m/s].
double largest_speed(const dem::System& sys, double top) {
  double v = 0.0;
  for (std::size_t i = 0; i < sys.size(); ++i)
    if (sys.position(i).z() < top) v = std::max(v, sys.velocity(i).norm());
  return v;
}

/// The discharge through the outlet: every particle that has fallen below the exit height is taken out
/// and noted in the order it left (its index in the settled pile).
class OutletRun final : public dem::StepObserver {
 public:
  OutletRun(double exit_height, std::unordered_map<std::uint64_t, std::size_t> index) : m_exit(exit_height), m_index(std::move(index)) {}
  void after_step(dem::Simulation& run) override {
    dem::System& sys = run.system();
    for (std::size_t i = sys.size(); i-- > 0;)
      if (sys.position(i).z() < m_exit) {
        const auto it = m_index.find(sys.id(i));
        if (it != m_index.end()) m_order.push_back(it->second);
        sys.remove_particle(sys.id(i));
        m_last = sys.time();
      }
  }
  const std::vector<std::size_t>& order() const { return m_order; }
  double last() const { return m_last; }
  void start(double t) { m_last = t; }

 private:
  double m_exit;
  std::unordered_map<std::uint64_t, std::size_t> m_index;
  std::vector<std::size_t> m_order;
  double m_last = 0.0;
};

/// Opens the gate of a settled fill (what the turbine still holds taken out, the turbine stopped) and runs
/// until the bunker is empty or its outflow has stopped; returns the pile's indices in discharge order
/// (a residual within `residual_limit` appended by the core-flow key), the residual share and the
/// simulated discharge time. Stops early, returning nothing, once `halt` returns true.
std::vector<std::size_t> discharge_through_outlet(dem::Simulation& sim, const FillScenario& s, const FillOptions& o, const std::vector<PileParticle>& pile,
                                                  const std::vector<std::uint64_t>& ids, const std::string& where, double& residual, double& took,
                                                  const dem::DemProgress& progress, const std::function<bool()>& halt) {
  dem::System& sys = sim.system();
  std::unordered_map<std::uint64_t, std::size_t> index;
  for (std::size_t k = 0; k < ids.size(); ++k) index.emplace(ids[k], k);
  for (std::size_t i = sys.size(); i-- > 0;)
    if (!index.count(sys.id(i))) sys.remove_particle(sys.id(i));  // still on the turbine: not part of the pile
  int gate = -1;
  for (int w = 0; w < static_cast<int>(sys.wall_count()); ++w) {
    if (sys.wall(w).name == "gate") gate = w;
    if (sys.wall(w).name == "turbine") sys.set_wall_motion(w, dem::WallMotion{});
  }
  if (gate < 0) throw std::logic_error(where + ": the filling's scenario has no gate");
  dem::WallMotion open;
  open.kind = dem::WallMotion::Kind::translation;
  open.velocity = Vec3(0.0, 0.0, -2.0);  // away faster than the pile can follow at first
  sys.set_wall_motion(gate, open);
  double d_max = 0.0;
  for (const auto& gr : s.groups) d_max = std::max(d_max, gr.diameter);
  OutletRun run(-s.hopper_depth - 2.0 * d_max, std::move(index));
  const double t_open = sys.time();
  run.start(t_open);
  sim.add_observer(run);
  sim.run(progress, [&](const dem::Simulation& m) {
    const double t = m.system().time();
    return run.order().size() == pile.size() || t > run.last() + o.stall_time || t > t_open + o.discharge_time || (halt && halt());
  });
  if (halt && halt()) return {};  // interrupted: the discharge runs again from the settled pile
  took = sys.time() - t_open;
  std::vector<std::size_t> order = run.order();
  double total = 0.0, left = 0.0;
  std::vector<char> out(pile.size(), 0);
  for (std::size_t i : order) out[i] = 1;
  for (std::size_t i = 0; i < pile.size(); ++i) {
    total += pile[i].mass;
    if (!out[i]) left += pile[i].mass;
  }
  residual = total > 0.0 ? left / total : 0.0;
  if (order.size() < pile.size() && sys.time() <= run.last() + o.stall_time)  // stopped by the run's length, still flowing
    throw std::runtime_error(fmt::format("{}: the discharge had not ended after {:.3g} s ({:.3g} % of the pile still in the bunker, discharge_time "
                                         "{:.3g} s); raise discharge_time",
                                         where, took, 100.0 * residual, o.discharge_time));
  if (residual > o.residual_limit)
    throw std::runtime_error(fmt::format("{}: {:.3g} % of the pile stays in the bunker after its outflow stopped (residual_limit {:.3g} %): an arch over "
                                         "the outlet or dead zones on a flat floor; widen the outlet (outlet_share, outlet_diameters) or "
                                         "steepen hopper_angle",
                                         where, 100.0 * residual, 100.0 * o.residual_limit));
  if (order.size() < pile.size()) {  // the residual last, by the core flow's key of its settled position
    FillOptions core = o;
    core.discharge = "core_flow";
    for (std::size_t i : key_order(pile, core))
      if (!out[i]) order.push_back(i);
  }
  return order;
}

}  // namespace

namespace {
/// The entry called `name` of a registered list; std::invalid_argument naming the known ones.
template <class Entry>
const Entry& named(const std::vector<Entry>& list, const std::string& name, const std::string& what) {
  std::string known;
  for (const auto& d : list) {
    if (d.name == name) return d;
    known += (known.empty() ? "" : ", ") + d.name;
  }
  throw std::invalid_argument("no " + what + " '" + name + "' (known: " + known + ")");
}

/// The names of a registered list (a schema's choices).
template <class Entry>
std::vector<std::string> names_of(const std::vector<Entry>& list) {
  std::vector<std::string> n;
  for (const auto& d : list) n.push_back(d.name);
  return n;
}
}  // namespace

const std::vector<ClassDiameter>& class_diameters() {
  static const std::vector<ClassDiameter> rules = {
      {"geometric_mean", "the geometric mean of the class's sieve edges (half the upper edge for a class from 0)",
       [](double lo, double hi) { return lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi; }},
      {"upper_edge",
       "the class's upper sieve edge, as the thesis's EDEM bunker named its particles by the PSD's 'passing' sizes "
       "(Table 6.4: 16, 25, 40, 50, 100 mm; a wider size ratio to the fines)",
       [](double, double hi) { return hi; }},
  };
  return rules;
}

const ClassDiameter& class_diameter(const std::string& name) { return named(class_diameters(), name, "class diameter rule"); }

const std::vector<DischargeOrder>& discharge_orders() {
  static const std::vector<DischargeOrder> orders = {
      {"outlet",
       "simulated: once the pile has settled the outlet's gate opens and the DEM runs on until the bunker is empty; the "
       "particles leave in the order the flow takes them (funnel or mass flow as the hopper, the walls' friction and "
       "the pile make it; section 12.2 discharged its EDEM bunker so)",
       {}},
      {"core_flow",
       "core (funnel) flow through a central outlet: the crater over the outlet widens as it deepens, so a particle leaves "
       "when the crater's surface z = z_c + r tan(crater_angle) passes below it: key z - r tan(crater_angle), r from the "
       "outlet's axis (the fine centre of the heap first, the coarse rim last, as Figure 12.2)",
       [](const Vec3& x, const FillOptions& o) {
         const double r = o.slice > 0.0 ? std::abs(x.x()) : std::hypot(x.x(), x.y());  // a slice's slot: the distance from its plane
         return x.z() - r * std::tan(o.crater_angle);
       }},
      {"mass_flow", "mass flow: the whole content moves down together, the lowest layer first (first in, first out): key -z",
       [](const Vec3& x, const FillOptions&) { return -x.z(); }},
  };
  return orders;
}

const DischargeOrder& discharge_order(const std::string& name) { return named(discharge_orders(), name, "discharge order"); }

const std::vector<BeltLayer>& belt_layers() {
  static const std::vector<BeltLayer> layers = {
      {"mixed", "the stream fed mixed: every particle at a random height in the release slab, all at the belt's speed", [](double, double, double u) { return u; },
       false},
      {"stratified",
       "the belt's layer sorted by size, the finest on the belt and the coarsest on top (the belt's vibrations, section 12.1), "
       "each class at a random height in its band; each particle leaves the head pulley turning with it, at the belt's "
       "speed times (R + y) / R for its height y (pulley_radius R, layer_depth), so the coarse land farther in the "
       "conveying direction (Figure 2.6b)",
       [](double lo, double hi, double u) { return lo + u * (hi - lo); }, true},
  };
  return layers;
}

const BeltLayer& belt_layer(const std::string& name) { return named(belt_layers(), name, "belt layer rule"); }

Vec3 release_velocity(const FillScenario& s, double height) {
  Vec3 v = s.velocity;
  if (s.top_speedup > 0.0) v.x() *= 1.0 + height * s.top_speedup;
  return v;
}

double fill_blow_overlap(double mass, double radius, double small_radius, double e_pair, double e_wall, double speed) {
  // the same force F through both contacts, each overlap (F / k)^(2/3) with k = 4/3 E* sqrt(R*); the blow's
  // kinetic energy stored in both: 1/2 m v^2 = 2/5 F^(5/3) (k_pair^(-2/3) + k_wall^(-2/3))
  const double k_wall = 4.0 / 3.0 * e_wall * std::sqrt(small_radius);
  const double k_pair = 4.0 / 3.0 * e_pair * std::sqrt(small_radius * radius / (small_radius + radius));
  const double f = std::pow(0.5 * mass * speed * speed / (0.4 * (std::pow(k_wall, -2.0 / 3.0) + std::pow(k_pair, -2.0 / 3.0))), 0.6);
  return std::pow(f / k_wall, 2.0 / 3.0) / small_radius;
}

double fill_time_step(const plant::SegregationSpec& x, const FillOptions& o) {
  if (o.time_step > 0.0) return o.time_step;
  const FillScenario s = make_fill_scenario(x, o, 0, 1e-9);
  const dem::Scenario sc = dem::Scenario::from_node(core::load_yaml_string(s.yaml, x.node + " (segregation, time-step probe)"));
  const dem::Simulation sim(sc);
  const dem::TimeStepLimits lim = sim.system().time_step_limits(sc.max_speed);
  if (!std::isfinite(lim.contact_time) || !(lim.contact_time > 0.0))
    throw std::runtime_error("bunker '" + x.node + "': the filling's contact " + lim.stiffest + " has no positive contact time");
  return std::min(1e-4, lim.contact_time / kStepsPerContact);
}

namespace {
/// A quadrilateral's corners in YAML, ordered counter-clockwise seen from `inside` (the wall faces it).
std::string quad_towards(std::array<Vec3, 4> c, const Vec3& inside) {
  const Vec3 n = (c[1] - c[0]).cross(c[2] - c[0]);
  if (n.dot(inside - c[0]) < 0.0) std::reverse(c.begin(), c.end());
  return fmt::format("[{}, {}, {}, {}]", v3(c[0]), v3(c[1]), v3(c[2]), v3(c[3]));
}
}  // namespace

FillScenario make_fill_scenario(const plant::SegregationSpec& x, const FillOptions& o, int replicate, double dt) {
  const pbm::SizeClasses& c = *x.classes;
  if (x.inflow_psd.size() != static_cast<Eigen::Index>(c.size())) throw std::invalid_argument("bunker '" + x.node + "': no inflow PSD");
  FillScenario s;
  // the fed groups, coarsest first
  int lumped = -1;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!(x.inflow_psd(static_cast<Eigen::Index>(i)) > 1e-12)) continue;
    if (c.upper(i) <= o.finest + 1e-12) {
      if (lumped < 0) {
        lumped = static_cast<int>(s.groups.size());
        s.groups.push_back(FillGroup{{}, fmt::format("{:g}_fill", o.finest * 1e3), o.finest, 0.0, 0, 0.0, 1.0});
      }
      s.groups[static_cast<std::size_t>(lumped)].classes.push_back(i);
      continue;
    }
    const double d = std::min(o.largest_diameter, class_diameter(o.class_diameter).diameter(c.lower(i), c.upper(i)));
    s.groups.push_back(FillGroup{{i}, fmt::format("{:g}_fill", c.upper(i) * 1e3), d, 0.0, 0, 0.0, 1.0});
  }
  if (s.groups.empty()) throw std::invalid_argument("bunker '" + x.node + "': the inflow carries no mass");
  std::string templates = "templates:\n";
  for (const auto& gr : s.groups)
    templates += fmt::format("  - {{name: {}, material: {}, shape: {{type: sphere, diameter: {:.9g} mm}}, rotates: {}}}\n", gr.tmpl,
                             o.bulk_material, gr.diameter * 1e3, o.rotates ? "true" : "false");
  const std::string head = fmt::format("parameters: {}\ncontact_model: {{elastic: hertz_mindlin, rolling: none}}\n", o.parameters);
  double e_pair = 0.0, e_wall = 0.0;  // effective Young's moduli of two spheres and of a sphere on the wall [Pa]
  {  // the spheres' masses from the parameter file's density
    const std::string probe = "name: probe\nduration: 1e-6 s\ntime_step: 1e-9 s\n" + head + templates;
    const dem::Scenario sc = dem::Scenario::from_node(core::load_yaml_string(probe, x.node + " (segregation templates)"));
    for (std::size_t k = 0; k < s.groups.size(); ++k) s.groups[k].mass = sc.templates[k].mass;
    const int bulk = sc.materials.find(o.bulk_material), wall = sc.materials.find(o.wall_material);
    if (bulk >= 0 && wall >= 0) {  // (an unknown wall material is reported when the scenario is loaded)
      const dem::Material &mb = sc.materials.material(bulk), &mw = sc.materials.material(wall);
      e_pair = dem::effective_youngs(mb.youngs, mb.poisson, mb.youngs, mb.poisson);
      e_wall = dem::effective_youngs(mb.youngs, mb.poisson, mw.youngs, mw.poisson);
    }
  }
  // counts by number, the charge's mass and the model's width
  std::vector<double> share(s.groups.size(), 0.0);
  double per_mass = 0.0, rho = 0.0;
  for (std::size_t k = 0; k < s.groups.size(); ++k) {
    for (std::size_t i : s.groups[k].classes) share[k] += x.inflow_psd(static_cast<Eigen::Index>(i));
    per_mass += share[k] / s.groups[k].mass;
  }
  rho = s.groups[0].mass / (M_PI / 6.0 * std::pow(s.groups[0].diameter, 3));  // the bulk material's density
  double charge = 0.0, d_max = 0.0;
  for (std::size_t k = 0; k < s.groups.size(); ++k) {
    s.groups[k].count = std::max(1, static_cast<int>(std::lround(o.particles * share[k] / s.groups[k].mass / per_mass)));
    charge += s.groups[k].count * s.groups[k].mass;
    d_max = std::max(d_max, s.groups[k].diameter);
  }
  {  // the groups' bands in a belt layer sorted finest at the bottom (groups coarsest first), by volume
    double below = 0.0;
    for (std::size_t k = s.groups.size(); k-- > 0;) {
      s.groups[k].band_lo = below / charge;
      below += s.groups[k].count * s.groups[k].mass;
      s.groups[k].band_hi = k == 0 ? 1.0 : below / charge;
    }
  }
  s.belt_layer = belt_layer(o.belt_layer).name;
  s.top_speedup = belt_layer(o.belt_layer).pulley ? o.layer_depth / o.pulley_radius : 0.0;
  // the hopper and its outlet (a keyed order on a flat floor needs no outlet: a closed box, as before)
  const bool simulated = !discharge_order(o.discharge).key, has_outlet = simulated || o.hopper_angle > 0.0;
  auto outlet_of = [&](double width) { return has_outlet ? std::min(0.9 * width, std::max(o.outlet_share * width, o.outlet_diameters * d_max)) : 0.0; };
  auto hopper_of = [&](double width) { return 0.5 * (width - outlet_of(width)) * std::tan(o.hopper_angle); };
  // the width: the charge fills the hopper and stands fill_aspect W deep above the bin's floor on average
  // (at least six of the largest spheres wide: a small charge then fills the model lower); a slice is
  // slice d_max deep across the belt, its hopper a wedge
  const double bulk = charge / (kPacking * rho), slice_depth = o.slice * d_max;
  auto depth_of = [&](double width) { return o.slice > 0.0 ? slice_depth : width; };
  auto volume = [&](double width) {  // increasing in the width
    const double dd = outlet_of(width), h = has_outlet && o.hopper_angle > 0.0 ? hopper_of(width) : 0.0;
    const double hopper = o.slice > 0.0 ? 0.5 * (width + dd) * h * slice_depth : h / 3.0 * (width * width + dd * dd + width * dd);
    return hopper + o.fill_aspect * width * width * depth_of(width);
  };
  double lo = 0.0, hi = o.slice > 0.0 ? std::sqrt(bulk / (o.fill_aspect * slice_depth)) : std::cbrt(bulk / o.fill_aspect);  // volume(hi) >= bulk
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) (volume(0.5 * (lo + hi)) < bulk ? lo : hi) = 0.5 * (lo + hi);
  const double w = std::max(6.0 * d_max, hi);
  s.width = w;
  s.depth = depth_of(w);
  s.scale = w / std::sqrt(x.cross_section);
  s.feed_rate = charge / o.fill_time;
  s.belt_speed = o.feed_speed * std::sqrt(s.scale);
  // heights: the charge's mean level, its heap, the turbine above the heap's peak, the release above that
  const double level = o.fill_aspect * w, peak = level + 0.5 * w * kHeapSlope;
  const double d_t = o.turbine_share * w, bottom = peak + d_max, top = bottom + d_t;
  // the belt's head pulley h_e above the turbine's top (or where it would be), the stream thrown off it at
  // the belt's speed; it is released a fall of 3 d_max below the pulley (free flight before: no contacts),
  // so that it leaves the release slab fast enough not to back up there
  const double h_e = std::max(s.scale * o.entry_drop, 6.0 * d_max), h_a = 3.0 * d_max;
  const double z_pulley = top + h_e;
  const double t1 = std::sqrt(2.0 * h_e / g), t_a = std::sqrt(2.0 * h_a / g);
  const double x_pulley = -s.belt_speed * t1;  // the stream crosses the outlet's axis at the turbine's top
  const double z_rel = z_pulley - h_a;
  s.release = Vec3(std::max(-0.5 * w + 1.5 * d_max, x_pulley + s.belt_speed * t_a), 0.0, z_rel);
  s.release_half = Vec3(1.5 * d_max, 0.5 * o.stream_width * s.depth, d_max);
  s.velocity = Vec3(s.belt_speed, 0.0, -g * t_a);
  s.pile_top = o.turbine ? bottom : std::numeric_limits<double>::infinity();
  s.turbine_rpm = o.turbine ? o.turbine_speed * 30.0 / M_PI * std::sqrt(o.turbine_diameter / d_t) : 0.0;
  const double omega = s.turbine_rpm * M_PI / 30.0;
  s.outlet = outlet_of(w);
  s.hopper_depth = has_outlet ? hopper_of(w) : 0.0;
  s.duration = o.fill_time + o.settle_time + 1.0 + (simulated ? o.discharge_time : 0.0);
  const double max_speed = std::sqrt(2.0 * g * (z_pulley + d_max)) + s.belt_speed * (1.0 + s.top_speedup) + 0.5 * d_t * omega + 1.0;
  const std::uint32_t seed = o.seed + static_cast<std::uint32_t>(replicate);
  {  // the worst blow: the heaviest sphere, thrown off the layer's top and fallen from the slab's bottom to the
     // floor (or struck by the turbine's blade tips), drives the lightest one into the floor
    const FillGroup *heavy = &s.groups[0], *light = &s.groups[0];
    for (const auto& gr : s.groups) {
      if (gr.mass > heavy->mass) heavy = &gr;
      if (gr.mass < light->mass) light = &gr;
    }
    const Vec3 v0 = release_velocity(s, 1.0);
    const double fall = s.release.z() - s.release_half.z() + s.hopper_depth;
    s.blow_speed = std::sqrt(v0.squaredNorm() + 2.0 * g * std::max(0.0, fall)) + 0.5 * d_t * omega;
    s.blow_overlap = e_pair > 0.0 && e_wall > 0.0 ? fill_blow_overlap(heavy->mass, 0.5 * heavy->diameter, 0.5 * light->diameter, e_pair, e_wall, s.blow_speed) : 0.0;
    s.overlap_guard = std::clamp(kGuardMargin * s.blow_overlap, kGuardLeast, kGuardMost);
  }

  std::string y;
  y += fmt::format("# The filling of bunker '{}' ({}), replicate {}, generated by sintertwin's dem segregation source.\n", x.node, x.flowsheet,
                   replicate);
  y += fmt::format("# Model bunker {:.4g} m wide{} (lambda = {:.4g} of the plant's {:.4g} m2), charge {:.6g} kg in {:.4g} s; stream at {:.4g} m/s "
                   "released in the slab centre {} half extents {}; per group:",
                   w, o.slice > 0.0 ? fmt::format(", a slice {:.4g} m deep", s.depth) : std::string(), s.scale, x.cross_section, charge, o.fill_time, s.belt_speed, v3(s.release), v3(s.release_half));
  for (const auto& gr : s.groups) y += fmt::format(" {} x {} ({:.6g} kg)", gr.count, gr.tmpl, gr.mass);
  y += "\n";
  if (s.belt_layer != "mixed") {  // (a mixed stream's file as before: its cache key unchanged)
    y += fmt::format("# Belt layer {}: per group its band of the layer's depth from the belt", s.belt_layer);
    for (const auto& gr : s.groups) y += fmt::format(" {} [{:.6g}, {:.6g}]", gr.tmpl, gr.band_lo, gr.band_hi);
    y += fmt::format("; the layer's top leaves the head pulley {:.6g} times the belt's speed (layer {:.6g} m over a pulley of {:.6g} m at the plant)\n",
                     1.0 + s.top_speedup, o.layer_depth, o.pulley_radius);
  }
  y += fmt::format("name: {}_fill_r{}\ndescription: \"filling of a {:.3g} m model of bunker {}{}\"\n", x.node, replicate, w, x.node,
                   o.turbine ? fmt::format(" through a cross-flow turbine at {:.3g} rpm", s.turbine_rpm) : std::string());
  y += fmt::format("duration: {:.9g} s\ntime_step: {:.9g} s\nmax_speed: {:.9g} m/s\nseed: {}\nthreads: {}\n", s.duration, dt, max_speed, seed, o.threads);
  y += fmt::format("# the overlap guard {:.3g} of the contact radius: the worst blow, at {:.3g} m/s, presses the smallest sphere into the floor by {:.3g} of "
                   "its radius (Hertz)\nmax_overlap_fraction: {:.9g}\n",
                   s.overlap_guard, s.blow_speed, s.blow_overlap, s.overlap_guard);
  y += head + templates;
  y += "walls:\n";
  const double z_top = z_pulley + 2.0 * d_max;
  if (!(s.outlet > 0.0)) {
    y += fmt::format("  - {{name: bunker, type: box, material: {}, min: {}, max: {}, open_top: true}}\n", o.wall_material,
                     v3(Vec3(-0.5 * w, -0.5 * s.depth, 0.0)), v3(Vec3(0.5 * w, 0.5 * s.depth, z_top)));
  } else {
    // the bin's four sides, the hopper's four walls down to the square outlet (on a flat floor: the floor
    // around it), facing the axis; the gate closes the outlet from below until the discharge
    const double a = 0.5 * w, b = 0.5 * s.outlet, h = s.hopper_depth;
    const Vec3 inside(0.0, 0.0, 0.5 * z_top);
    std::string quads;
    if (o.slice > 0.0) {
      // a slice: the two sides along x with the wedge's walls down to the slot, the end walls across y
      // flat from the slot's level to the top (a bin's rectangle over the wedge's trapezoid)
      const double e = 0.5 * s.depth;
      for (const double sx : {1.0, -1.0}) {
        quads += (quads.empty() ? "" : ", ") +
                 quad_towards({Vec3(sx * a, -e, 0.0), Vec3(sx * a, e, 0.0), Vec3(sx * a, e, z_top), Vec3(sx * a, -e, z_top)}, inside);
        quads += ", " + quad_towards({Vec3(sx * b, -e, -h), Vec3(sx * b, e, -h), Vec3(sx * a, e, 0.0), Vec3(sx * a, -e, 0.0)}, inside);
      }
      for (const double sy : {1.0, -1.0}) {
        quads += ", " + quad_towards({Vec3(-a, sy * e, 0.0), Vec3(a, sy * e, 0.0), Vec3(a, sy * e, z_top), Vec3(-a, sy * e, z_top)}, inside);
        if (h > 0.0)
          quads += ", " + quad_towards({Vec3(-b, sy * e, -h), Vec3(b, sy * e, -h), Vec3(a, sy * e, 0.0), Vec3(-a, sy * e, 0.0)}, inside);
      }
    } else {
      for (int side = 0; side < 4; ++side) {
        // corners of this side, turning the square's corners by quarter turns
        auto at = [&](double u, double v, double z) {
          const double c[4][2] = {{u, v}, {-v, u}, {-u, -v}, {v, -u}};
          return Vec3(c[side][0], c[side][1], z);
        };
        quads += (quads.empty() ? "" : ", ") + quad_towards({at(a, -a, 0.0), at(a, a, 0.0), at(a, a, z_top), at(a, -a, z_top)}, inside);
        quads += ", " + quad_towards({at(b, -b, -h), at(b, b, -h), at(a, a, 0.0), at(a, -a, 0.0)}, inside);
      }
    }
    y += fmt::format("  - {{name: bunker, type: quads, material: {}, quads: [{}]}}\n", o.wall_material, quads);
    double d_min = d_max;
    for (const auto& gr : s.groups) d_min = std::min(d_min, gr.diameter);
    const double z_gate = h > 0.0 ? -h : -0.1 * d_min;  // a flat floor's gate just below it
    y += fmt::format("  - {{name: gate, type: plate, material: {}, centre: {}, size: [{:.9g}, {:.9g}]}}\n", o.wall_material, v3(Vec3(0.0, 0.0, z_gate)),
                     s.outlet + d_max, (o.slice > 0.0 ? s.depth : s.outlet) + d_max);
  }
  if (o.turbine) {
    const Vec3 centre(0.0, 0.0, bottom + 0.5 * d_t);
    y += fmt::format("  - {{name: turbine, type: blades, material: {}, centre: {}, count: 10, inner_diameter: {:.9g} mm, outer_diameter: {:.9g} mm, "
                     "width: {:.9g} mm, curvature: 30 deg, segments: 3, thickness: {:.9g} mm, motion: {{type: rotation, axis_point: {}, axis: [0, 1, 0], "
                     "speed: {:.9g} rpm}}}}\n",
                     o.wall_material, v3(centre), 0.5 * d_t * 1e3, d_t * 1e3, (s.depth - 0.004) * 1e3, std::max(2.0, 0.025 * d_t * 1e3), v3(centre),
                     s.turbine_rpm);
  }
  y += "# for 'sintertwin dem' the same stream as a factory (the source feeds the charge's spheres itself):\n";
  std::string psd;
  for (std::size_t k = 0; k < s.groups.size(); ++k)
    psd += fmt::format("{}{}: {:.9g}", psd.empty() ? "" : ", ", s.groups[k].tmpl, s.groups[k].count * s.groups[k].mass / charge);
  y += fmt::format("# factories:\n#   - {{type: mass_flow, rate: {:.9g} t/h, psd: {{{}}}, min: {}, max: {}, velocity: {}}}\n", s.feed_rate * 3.6, psd,
                   v3(s.release - s.release_half), v3(s.release + s.release_half), v3(s.velocity));
  s.yaml = y;
  return s;
}

std::vector<std::size_t> key_order(const std::vector<PileParticle>& pile, const FillOptions& o) {
  const DischargeOrder& order = discharge_order(o.discharge);
  if (!order.key) throw std::invalid_argument("the discharge order '" + o.discharge + "' is simulated, not a key of the settled positions");
  std::vector<std::pair<double, std::size_t>> keyed;
  for (std::size_t i = 0; i < pile.size(); ++i) keyed.emplace_back(order.key(pile[i].position, o), i);
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
  std::vector<std::size_t> out;
  out.reserve(keyed.size());
  for (const auto& k : keyed) out.push_back(k.second);
  return out;
}

void write_pile_vtp(const std::string& path, const std::vector<PileParticle>& pile, const std::vector<FillGroup>& groups,
                    const std::vector<std::size_t>& order) {
  dem::VtpPiece v;
  std::vector<double> diameter, cls, discharged(pile.size(), 0.0);
  double total = 0.0, at = 0.0;
  for (const auto& q : pile) total += q.mass;
  for (std::size_t i : order) {
    discharged[i] = total > 0.0 ? (at + 0.5 * pile[i].mass) / total : 0.0;
    at += pile[i].mass;
  }
  for (const auto& q : pile) {
    v.points.push_back(q.position);
    diameter.push_back(groups[static_cast<std::size_t>(q.group)].diameter);
    cls.push_back(static_cast<double>(q.group));
  }
  v.add_point_array("diameter", 1, diameter);
  v.add_point_array("group", 1, cls);
  v.add_point_array("discharged_fraction", 1, discharged);
  v.write(path);
}

Eigen::MatrixXd discharge_by_group(const std::vector<PileParticle>& pile, std::size_t groups, const std::vector<std::size_t>& order, int bins) {
  double total = 0.0;
  for (const auto& q : pile) total += q.mass;
  if (!(total > 0.0)) throw std::invalid_argument("an empty pile");
  if (order.size() != pile.size()) throw std::invalid_argument(fmt::format("a discharge order of {} particles for a pile of {}", order.size(), pile.size()));
  std::vector<char> seen(pile.size(), 0);
  for (std::size_t i : order) {
    if (i >= pile.size() || seen[i]) throw std::invalid_argument(fmt::format("a discharge order that names particle {} twice or out of range", i));
    seen[i] = 1;
  }
  const auto k = static_cast<Eigen::Index>(bins);
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(k, static_cast<Eigen::Index>(groups));
  const double bin = total / static_cast<double>(k);
  double at = 0.0;
  for (std::size_t i : order) {
    double left = pile[i].mass, from = at;
    while (left > 0.0) {
      auto b = static_cast<Eigen::Index>(std::floor(from / bin));
      if (b >= k) b = k - 1;
      const double room = b == k - 1 ? left : std::max(0.0, (static_cast<double>(b) + 1.0) * bin - from);
      const double put = std::min(left, room > 0.0 ? room : left);
      m(b, pile[i].group) += put;
      left -= put;
      from += put;
    }
    at += pile[i].mass;
  }
  for (Eigen::Index b = 0; b < k; ++b) m.row(b) /= m.row(b).sum();
  return m;
}

Eigen::MatrixXd discharge_by_group(const std::vector<PileParticle>& pile, std::size_t groups, const FillOptions& o) {
  return discharge_by_group(pile, groups, key_order(pile, o), o.bins);
}

Eigen::MatrixXd discharge_by_class(const Eigen::MatrixXd& by_group, const std::vector<FillGroup>& groups, const Eigen::VectorXd& psd) {
  const Eigen::Index k = by_group.rows();
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(k, psd.size());
  const Eigen::VectorXd pile = by_group.colwise().mean().transpose();  // the pile's share of each group
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    if (!(pile(static_cast<Eigen::Index>(gi)) > 0.0)) continue;
    for (std::size_t i : groups[gi].classes)
      for (Eigen::Index b = 0; b < k; ++b)
        d(b, static_cast<Eigen::Index>(i)) = psd(static_cast<Eigen::Index>(i)) * by_group(b, static_cast<Eigen::Index>(gi)) / pile(static_cast<Eigen::Index>(gi));
  }
  for (Eigen::Index b = 0; b < k; ++b) {
    const double s = d.row(b).sum();
    if (s > 0.0) d.row(b) /= s;
  }
  return d;
}

namespace {
/// What a finished replicate contributes; a resumed build reads it back from its books.
struct FillReplicate {
  Eigen::MatrixXd by_class;
  std::vector<PileParticle> pile;
  std::vector<std::size_t> order;
  double simulated = 0.0, held = 0.0, residual = 0.0, discharged_in = 0.0;  ///< [s], [-], [-], [s]
  std::uint64_t steps = 0;
};

void write_replicate_books(const std::string& path, const FillReplicate& f) {
  core::Hdf5Writer h5(path);
  const auto rows = static_cast<std::uint64_t>(f.by_class.rows()), cols = static_cast<std::uint64_t>(f.by_class.cols());
  std::vector<double> m;
  for (Eigen::Index b = 0; b < f.by_class.rows(); ++b)
    for (Eigen::Index c = 0; c < f.by_class.cols(); ++c) m.push_back(f.by_class(b, c));
  h5.write("/by_class", m, {rows, cols}, "mass fraction per bin and class");
  h5.write("/by_class_shape", std::vector<std::uint64_t>{rows, cols}, {2});
  std::vector<double> x, mass;
  std::vector<std::int64_t> group;
  for (const PileParticle& q : f.pile) {
    x.insert(x.end(), {q.position.x(), q.position.y(), q.position.z()});
    group.push_back(q.group);
    mass.push_back(q.mass);
  }
  h5.group("/pile");
  h5.write("/pile/position", x, {f.pile.size(), 3}, "m");
  h5.write("/pile/group", group, {f.pile.size()});
  h5.write("/pile/mass", mass, {f.pile.size()}, "kg");
  h5.write("/order", std::vector<std::uint64_t>(f.order.begin(), f.order.end()), {f.order.size()});
  h5.write("/run", std::vector<double>{f.simulated, f.held, f.residual, f.discharged_in}, {4}, "simulated s, held, residual, discharge s");
  h5.write("/steps", std::vector<std::uint64_t>{f.steps}, {1});
  h5.commit();
}

FillReplicate read_replicate_books(const std::string& path, std::size_t groups) {
  const core::Hdf5Reader in(path);
  FillReplicate f;
  const std::vector<double> m = in.doubles("/by_class"), x = in.doubles("/pile/position"), mass = in.doubles("/pile/mass"), run = in.doubles("/run");
  const std::vector<std::int64_t> group = in.i64("/pile/group");
  const std::vector<std::uint64_t> order = in.u64("/order"), steps = in.u64("/steps");
  const std::vector<std::uint64_t> dims = in.u64("/by_class_shape");
  const std::size_t n = mass.size();
  if (dims.size() != 2 || m.size() != dims[0] * dims[1] || x.size() != 3 * n || group.size() != n || order.size() != n || run.size() != 4 ||
      steps.size() != 1)
    throw std::runtime_error("the books do not fit together");
  f.by_class.resize(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  for (std::size_t b = 0; b < dims[0]; ++b)
    for (std::size_t c = 0; c < dims[1]; ++c) f.by_class(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(c)) = m[b * dims[1] + c];
  for (std::size_t k = 0; k < n; ++k) {
    if (group[k] < 0 || static_cast<std::size_t>(group[k]) >= groups || order[k] >= n) throw std::runtime_error("a pile of another filling");
    f.pile.push_back(PileParticle{Vec3(x[3 * k], x[3 * k + 1], x[3 * k + 2]), static_cast<int>(group[k]), mass[k]});
  }
  f.order.assign(order.begin(), order.end());
  f.simulated = run[0];
  f.held = run[1];
  f.residual = run[2];
  f.discharged_in = run[3];
  f.steps = steps[0];
  return f;
}
}  // namespace

namespace {
/// One replicate: the filling and settling (checkpointed into `part` every `checkpoints.interval` and when
/// interrupted, once more when settled), then the discharge; a checkpoint found in `part` is resumed,
/// bit for bit the uninterrupted run. Throws BuildInterrupted once interrupted. `discharge_guess`: the
/// discharge time for the ETA (a replicate's before; 0: none yet) [s].
FillReplicate run_fill_replicate(const plant::SegregationSpec& x, const FillOptions& o, const FillScenario& s, int r,
                                 std::chrono::steady_clock::time_point start, const std::function<void(const BuildProgress&)>& progress,
                                 const ReplicateCheckpoints& checkpoints, const std::string& part, double discharge_guess) {
  const dem::Scenario sc = dem::Scenario::from_node(core::load_yaml_string(s.yaml, fmt::format("{} (segregation, replicate {})", x.node, r)));
  dem::Simulation sim(sc);
  FillRun run(s, sc.seed * 2654435761u + 11u);
  sim.add_observer(run);
  FillReplicate rep;
  double settled_at = -1.0;
  // a checkpoint of this replicate from an interrupted build: filling (resumed) or settled (discharged)
  bool resumed = false, settled = false;
  if (!part.empty() && fs::is_regular_file(part)) {
    try {
      sim.restart(part);
      const core::Hdf5Reader in(part);
      run.load(in, "/fill");
      settled = in.strings("/fill/phase").at(0) == "settled";
      settled_at = in.doubles("/fill/settled_at").at(0);
    } catch (const std::exception& e) {
      throw std::runtime_error(
          fmt::format("{}: the checkpoint of replicate {} cannot be resumed ({}); delete it to start the replicate afresh", part, r, e.what()));
    }
    resumed = true;
  }
  bool filling = !settled;
  auto checkpoint = [&](const char* phase) {
    core::Hdf5Writer h5(part);
    sim.save(h5);
    run.save(h5, "/fill");
    h5.write_strings("/fill/phase", {phase});
    h5.write("/fill/settled_at", std::vector<double>{settled_at}, {1}, "s (negative: the settling time ran out)");
    h5.commit();
  };
  ReplicateCheckpointer keeper(checkpoints.interval, checkpoints.interrupt, [&] {
    if (!part.empty() && filling) checkpoint("filling");  // (the discharge runs again from the settled pile)
  });
  sim.add_observer(keeper);
  auto interrupted = [&] {
    return BuildInterrupted(fmt::format("bunker '{}': interrupted; {} of replicate {} was checkpointed ({}) and the finished replicates' "
                                        "books kept ({}.r*.done.h5); the same command resumes{}",
                                        x.node, filling ? "the filling" : "the settled pile", r, part.empty() ? std::string("no checkpoint: no cache") : part,
                                        checkpoints.stem, filling ? "" : " (the discharge runs again)"));
  };
  const auto run_start = std::chrono::steady_clock::now();
  double particle_steps = 0.0;
  double t_open = -1.0, n_pile = 0.0;  // the discharge's start [s] and the pile's particles [-], once discharging
  auto report = [&](std::size_t particles) {
    if (!progress) return;
    BuildProgress p;
    p.node = x.node + " (segregation)";
    p.replicate = r;
    p.replicates = o.replicates;
    p.replicates_done = r;
    p.replicates_running = 1;
    p.fed = static_cast<std::size_t>(r) * run.to_feed() + run.fed();
    p.to_feed = static_cast<std::size_t>(o.replicates) * run.to_feed();
    p.in_scene = particles;
    p.collected = p.fed;
    const double t = sim.system().time();
    p.simulated = t;
    p.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
    p.particle_steps_per_second = wall > 0.0 ? particle_steps / wall : 0.0;
    // the ETA by the particle-steps left at this run's rate: the feed's (the scene grows linearly), half
    // the settling's bound, the discharge's (the outflow so far; before it, as long as the last replicate's
    // or 0.15 fill times, a guess), and the replicates still to run
    const double n = static_cast<double>(run.to_feed()), dt = sim.system().time_step();
    const bool outlet = !discharge_order(o.discharge).key;
    const double dis = discharge_guess > 0.0 ? discharge_guess : 0.15 * o.fill_time;
    const double settle_work = 0.5 * o.settle_time / dt * n, discharge_work = outlet ? 0.5 * dis / dt * n : 0.0;
    double left = 0.0;
    if (t_open >= 0.0) {
      p.phase = "discharging";
      const double out = std::max(1.0, n_pile - static_cast<double>(particles)), rate = out / std::max(t - t_open, dt);  // [1/s]
      left = 0.5 * static_cast<double>(particles) * static_cast<double>(particles) / rate / dt;
    } else if (!run.fed_all()) {
      p.phase = "filling";
      left = std::max(0.0, o.fill_time - t) / dt * 0.5 * (static_cast<double>(particles) + n) + settle_work + discharge_work;
    } else {
      p.phase = "settling";
      left = std::max(0.0, run.last_feed() + 0.5 * o.settle_time - t) / dt * n + discharge_work;
    }
    left += static_cast<double>(o.replicates - r - 1) * (0.5 * o.fill_time / dt * n + settle_work + discharge_work);
    p.eta = p.particle_steps_per_second > 0.0 ? left / p.particle_steps_per_second : -1.0;
    progress(p);
  };
  auto done = [&](const dem::Simulation& m) {
    const dem::System& sys = m.system();
    particle_steps += static_cast<double>(sys.size());
    if (!run.fed_all() || sys.steps() % 100 != 0 || sys.time() < run.last_feed() + 0.2) return false;
    if (largest_speed(sys, s.pile_top) < o.settle_speed) {
      settled_at = sys.time();
      return true;
    }
    return sys.time() > run.last_feed() + o.settle_time;
  };
  if (!settled) {
    try {
      // (a checkpoint taken at the filling's last step, by an interrupt, ends it here as the run would have)
      if (!(resumed && done(sim)))
        sim.run([&](double, double, std::uint64_t, std::size_t particles, std::size_t) { report(particles); },
                [&](const dem::Simulation& m) { return keeper.interrupted() || done(m); });
    } catch (const dem::SimulationError& e) {
      throw std::runtime_error(fmt::format("bunker '{}': the DEM of the filling (replicate {}) stopped: {}", x.node, r, e.what()));
    }
    if (keeper.interrupted()) throw interrupted();
    filling = false;
    if (!part.empty() && run.fed_all()) checkpoint("settled");
  }
  const dem::System& sys = sim.system();
  if (!run.fed_all())
    throw std::runtime_error(fmt::format("bunker '{}': the DEM of the filling (replicate {}) fed {} of {} particles in {:.3g} s: the stream "
                                         "backs up at its release (a blocked turbine or a full model)",
                                         x.node, r, run.fed(), run.to_feed(), sys.time()));
  std::vector<PileParticle> pile;
  std::vector<std::uint64_t> pile_ids;
  double out = 0.0, in = 0.0, held = 0.0;
  Vec3 first_out = Vec3::Zero();
  for (std::size_t i = 0; i < sys.size(); ++i) {
    const Vec3& p = sys.position(i);
    const double m = sys.particle_template(sys.template_of(i)).mass;
    const bool inside =
        std::abs(p.x()) <= 0.5 * s.width + 1e-6 && std::abs(p.y()) <= 0.5 * s.depth + 1e-6 && p.z() >= -s.hopper_depth - 1e-3;
    if (!inside && !(out > 0.0)) first_out = p;
    if (!inside) out += m;
    else if (p.z() >= s.pile_top) held += m;  // still in the turbine: not part of the pile
    else in += m;
    if (inside && p.z() < s.pile_top) {
      pile.push_back(PileParticle{p, sys.template_of(i), m});
      pile_ids.push_back(sys.id(i));
    }
  }
  const double fed_mass = in + out + held;
  if (out > 1e-3 * fed_mass)
    throw std::runtime_error(fmt::format("bunker '{}': {:.3g} % of the charge left the model bunker (replicate {}; one at {} m, the model {:.4g} m "
                                         "wide, its floor at z = 0)",
                                         x.node, 100.0 * out / fed_mass, r, v3(first_out), s.width));
  if (held > o.retained_limit * fed_mass)
    throw std::runtime_error(fmt::format("bunker '{}': {:.3g} % of the charge is still held in the turbine at the end (replicate {}; "
                                         "retained_limit {:.3g} %): a blockage",
                                         x.node, 100.0 * held / fed_mass, r, 100.0 * o.retained_limit));
  rep.held = held / fed_mass;
  // what still moves at the end: a turbine keeps dropping what its blades hold, so up to 5 % of the charge
  // may still be on its way down (taken where it is)
  double moving = 0.0;
  for (std::size_t i = 0; i < sys.size(); ++i)
    if (sys.position(i).z() < s.pile_top && sys.velocity(i).norm() > o.settle_speed) moving += sys.particle_template(sys.template_of(i)).mass;
  if (settled_at < 0.0 && moving > 0.05 * fed_mass)
    throw std::runtime_error(fmt::format("bunker '{}': the pile had not settled {:.3g} s after the feed (a particle at {:.3g} m/s, replicate {}): "
                                         "{:.3g} % of the pile still moving; raise settle_time",
                                         x.node, o.settle_time, largest_speed(sys, s.pile_top), r, 100.0 * moving / fed_mass));
  std::vector<std::size_t> order;
  if (discharge_order(o.discharge).key) {
    order = key_order(pile, o);
  } else {
    double residual = 0.0, took = 0.0;
    t_open = sys.time();
    n_pile = static_cast<double>(pile.size());
    try {
      order = discharge_through_outlet(sim, s, o, pile, pile_ids, fmt::format("bunker '{}' (replicate {})", x.node, r), residual, took,
                                       [&](double, double, std::uint64_t, std::size_t particles, std::size_t) { report(particles); },
                                       [&] {
                                         particle_steps += static_cast<double>(sim.system().size());
                                         return keeper.interrupted();
                                       });
    } catch (const dem::SimulationError& e) {
      throw std::runtime_error(fmt::format("bunker '{}': the DEM of the discharge (replicate {}) stopped: {}", x.node, r, e.what()));
    }
    if (keeper.interrupted()) throw interrupted();
    rep.residual = residual;
    rep.discharged_in = took;
  }
  rep.by_class = discharge_by_class(discharge_by_group(pile, s.groups.size(), order, o.bins), s.groups, x.inflow_psd);
  rep.pile = std::move(pile);
  rep.order = std::move(order);
  rep.simulated = sys.time();
  rep.steps = sys.steps();
  return rep;
}
}  // namespace

FillResult build_fill_profile(const plant::SegregationSpec& x, const FillOptions& o, const std::function<void(const BuildProgress&)>& progress,
                              const ReplicateCheckpoints& checkpoints) {
  const auto start = std::chrono::steady_clock::now();
  FillResult res;
  res.time_step = fill_time_step(x, o);
  Eigen::MatrixXd mean;
  for (int r = 0; r < o.replicates; ++r) {
    const FillScenario s = make_fill_scenario(x, o, r, res.time_step);
    if (r == 0) res.scenario = s;
    const std::string part = checkpoints.stem.empty() ? std::string() : fmt::format("{}.r{}.part.h5", checkpoints.stem, r);
    const std::string books = checkpoints.stem.empty() ? std::string() : fmt::format("{}.r{}.done.h5", checkpoints.stem, r);
    FillReplicate rep;
    if (!books.empty() && fs::is_regular_file(books)) {  // finished before the build stopped
      try {
        rep = read_replicate_books(books, s.groups.size());
      } catch (const std::exception& e) {
        throw std::runtime_error(fmt::format("{}: the books of finished replicate {} cannot be read ({}); delete the file to run it again", books, r, e.what()));
      }
    } else {
      rep = run_fill_replicate(x, o, s, r, start, progress, checkpoints, part, res.discharged_in);
      if (!books.empty()) {
        write_replicate_books(books, rep);
        std::error_code ec;
        fs::remove(part, ec);
      }
    }
    res.replicates.push_back(rep.by_class);
    mean = r == 0 ? rep.by_class : Eigen::MatrixXd(mean + rep.by_class);
    res.piles.push_back(std::move(rep.pile));
    res.orders.push_back(std::move(rep.order));
    res.simulated = std::max(res.simulated, rep.simulated);
    res.steps += rep.steps;
    res.held = std::max(res.held, rep.held);
    res.residual = std::max(res.residual, rep.residual);
    res.discharged_in = std::max(res.discharged_in, rep.discharged_in);
  }
  mean /= static_cast<double>(o.replicates);
  for (Eigen::Index b = 0; b < mean.rows(); ++b) mean.row(b) /= mean.row(b).sum();
  res.profile = plant::SegregationProfile(mean);
  res.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!checkpoints.stem.empty())
    for (int r = 0; r < o.replicates; ++r) {  // the replicates' checkpoints and books have served
      std::error_code ec;
      fs::remove(fmt::format("{}.r{}.part.h5", checkpoints.stem, r), ec);
      fs::remove(fmt::format("{}.r{}.done.h5", checkpoints.stem, r), ec);
    }
  return res;
}


const core::Schema& fill_source_schema() {
  static const core::Schema s =
      core::Schema("dem", "the DEM of the bunker's filling (spheres of Tables 6.2/6.3, section 12.2), discharged by position; cached")
          .integer("particles", 4000, 10, 10000000, "spheres of one replicate's charge")
          .integer("replicates", 2, 1, 1000, "independent fillings (seeds), averaged")
          .integer("seed", 1, 0, 4294967295L, "seed of the first replicate (replicate r: seed + r)")
          .text("parameters", "", "DEM materials and pairs (default configs/dem/thesis_ch6.yaml: Tables 6.2/6.3)")
          .text("bulk_material", "sinter_A", "the particles' material in the parameter file")
          .text("wall_material", "steel", "the bunker's and the turbine's material in the parameter file")
          .number("finest", "length", "mm", 16.0, 0.1, 1e4, "classes with this upper edge and finer are fed as one class of spheres of this diameter "
                                                           "(section 12.2 combined 6, 10 and 16 mm)")
          .number("largest_diameter", "length", "mm", 50.0, 0.1, 1e4, "coarser classes are fed as spheres of this diameter (section 12.3: 100 mm as 50 mm)")
          .choice("class_diameter", names_of(class_diameters()), "geometric_mean",
                  "a coarse class's sphere: geometric_mean of its sieve edges, or upper_edge (the thesis's EDEM particle sizes)")
          .number("slice", "dimensionless", "", 0.0, 0.0, 1e4, "0: a square model bunker; n >= 2: a slice of it n of the largest spheres deep "
                                                             "across the belt (plane flow: a wedge hopper over a slot outlet, flat end walls): a "
                                                             "wider model, longer heap slopes, for the same particles")
          .number("fill_aspect", "fraction", "", 0.25, 0.05, 10.0, "mean height of the charge above the bin's floor over the model's width, the hopper below full (sets the width)")
          .number("feed_speed", "speed", "m/s", 2.0, 0.0, 20.0, "the filling belt's speed at the plant (Froude-scaled into the model)")
          .number("fill_time", "time", "s", 6.0, 0.01, 1e4, "simulated time over which the charge is fed")
          .number("settle_time", "time", "s", 2.0, 0.01, 1e4, "longest simulated time after the feed before the pile is taken as it is")
          .number("settle_speed", "speed", "m/s", 0.05, 1e-6, 10.0, "the pile has settled when no particle is faster")
          .number("stream_width", "fraction", "", 0.3, 0.01, 1.0, "the stream's width across the belt, a share of the model's extent across it "
                                                                  "(its width; a slice's depth)")
          .choice("belt_layer", names_of(belt_layers()), "mixed",
                  "the filling belt's layer: mixed (every class at random heights, all at the belt's speed), or stratified (coarse on top, "
                  "thrown farther off the head pulley: the belt's segregation of section 12.1)")
          .number("pulley_radius", "length", "m", 0.4, 0.01, 10.0, "stratified: the filling belt's head pulley at the plant")
          .number("layer_depth", "length", "m", 0.12, 0.0, 10.0, "stratified: the depth of the material's layer on the filling belt at the plant "
                                                                "(its top leaves the pulley (R + depth) / R times the belt's speed)")
          .flag("rotates", false, "spheres that turn (free rolling, no rolling resistance: a sensitivity study) instead of the capped "
                                  "rotation the parameters of Tables 6.2/6.3 were calibrated with")
          .flag("turbine", false, "fill through a cross-flow turbine (ten curved blades, hollow centre, chapter 12) above the heap")
          .number("turbine_speed", "rotational_speed", "rpm", 5.0, 0.0, 1000.0, "the turbine's speed at the plant in rpm (Froude-scaled into the model)")
          .number("turbine_diameter", "length", "m", 1.2, 0.01, 100.0, "the turbine's diameter at the plant (for the Froude scale of its speed)")
          .number("turbine_share", "fraction", "", 0.5, 0.05, 0.95, "the model turbine's diameter, a share of the model's width (large enough to pass "
                                                                    "largest_diameter between its blades)")
          .number("entry_drop", "length", "m", 0.5, 0.0, 100.0, "drop from the belt onto the turbine's top at the plant (scaled)")
          .number("retained_limit", "fraction", "%", 15.0, 0.0, 100.0, "share of the charge the turbine may still hold at the end (the "
                                                                       "material on its blades, not part of the pile); more is a blockage")
          .choice("discharge", names_of(discharge_orders()), "outlet",
                  "discharge order: outlet (the DEM opens the gate, as section 12.2 discharged its bunker), or a key of the settled "
                  "positions: core_flow, mass_flow")
          .number("crater_angle", "angle", "deg", 60.0, 0.0, 89.0, "core_flow: slope of the crater over the outlet")
          .number("hopper_angle", "angle", "deg", 60.0, 0.0, 80.0, "slope of the hopper's walls down to the outlet (0: a flat floor; with "
                                                                  "a keyed order a closed one)")
          .number("outlet_share", "fraction", "", 0.25, 0.01, 0.9, "the square outlet's width, a share of the model's width")
          .number("outlet_diameters", "dimensionless", "", 5.0, 1.0, 100.0, "the outlet at least this many of the largest spheres wide "
                                                                           "(against arching)")
          .number("discharge_time", "time", "s", 30.0, 0.01, 1e5, "outlet: longest simulated discharge")
          .number("stall_time", "time", "s", 1.0, 0.001, 1e4, "outlet: the flow has stopped when nothing left for this long")
          .number("residual_limit", "fraction", "%", 1.0, 0.0, 100.0, "outlet: share of the pile that may stay when the flow stops "
                                                                     "(taken last, by the core-flow key); more is an error")
          .integer("bins", 10, 1, 1000, "equal bins of the discharged fraction")
          .number("time_step", "time", "s", 0.0, 0.0, 1e-2, "0: 1/16 of the shortest contact time (at most 1e-4 s)")
          .integer("threads", 0, 0, 1024, "threads of a run (0: all cores); the profile does not depend on it");
  return s;
}

FillOptions read_fill_options(const core::Params& p, const plant::SegregationSpec& x) {
  FillOptions o;
  o.particles = static_cast<int>(p.integer("particles"));
  o.replicates = static_cast<int>(p.integer("replicates"));
  o.seed = static_cast<std::uint32_t>(p.integer("seed"));
  o.parameters = p.text("parameters").empty() ? std::string(SINTERTWIN_CONFIG_DIR) + "/dem/thesis_ch6.yaml" : core::resolve_path(x.flowsheet, p.text("parameters"));
  if (!fs::is_regular_file(o.parameters))
    (p.given("parameters") ? p.node("parameters") : x.unit_node).fail("a readable DEM parameter file", "'" + o.parameters + "'");
  o.bulk_material = p.text("bulk_material");
  o.wall_material = p.text("wall_material");
  o.finest = p.number("finest");
  o.largest_diameter = p.number("largest_diameter");
  o.class_diameter = p.text("class_diameter");
  if (o.largest_diameter < o.finest)
    p.node("largest_diameter").fail(fmt::format("at least 'finest' ({:g} mm)", o.finest * 1e3), fmt::format("{:g} mm", o.largest_diameter * 1e3));
  o.slice = p.number("slice");
  if (o.slice > 0.0 && o.slice < 2.0)
    p.node("slice").fail("0 (a square bunker) or a slice at least 2 of the largest spheres deep", fmt::format("{:g}", o.slice));
  o.fill_aspect = p.number("fill_aspect");
  o.feed_speed = p.number("feed_speed");
  o.fill_time = p.number("fill_time");
  o.settle_time = p.number("settle_time");
  o.settle_speed = p.number("settle_speed");
  o.stream_width = p.number("stream_width");
  o.belt_layer = p.text("belt_layer");
  o.pulley_radius = p.number("pulley_radius");
  o.layer_depth = p.number("layer_depth");
  o.rotates = p.flag("rotates");
  o.turbine = p.flag("turbine");
  o.turbine_speed = p.number("turbine_speed");
  o.turbine_diameter = p.number("turbine_diameter");
  o.turbine_share = p.number("turbine_share");
  o.entry_drop = p.number("entry_drop");
  o.retained_limit = p.number("retained_limit");
  o.discharge = p.text("discharge");
  o.crater_angle = p.number("crater_angle");
  o.hopper_angle = p.number("hopper_angle");
  o.outlet_share = p.number("outlet_share");
  o.outlet_diameters = p.number("outlet_diameters");
  o.discharge_time = p.number("discharge_time");
  o.stall_time = p.number("stall_time");
  o.residual_limit = p.number("residual_limit");
  o.bins = static_cast<int>(p.integer("bins"));
  o.time_step = p.number("time_step");
  o.threads = static_cast<int>(p.integer("threads"));
  return o;
}

namespace {
/// The cache key: everything the profile depends on.
std::string fill_key(const plant::SegregationSpec& x, const FillOptions& o, double dt) {
  std::string k = std::string("segregation engine: ") + kDemEngineVersion + "\nsegregation source 2\n";
  k += fmt::format("discharge: {} crater {:.17g} bins {} settle {:.17g} {:.17g} replicates {} retained {:.17g}\n", o.discharge, o.crater_angle, o.bins,
                   o.settle_speed, o.settle_time, o.replicates, o.retained_limit);
  if (!discharge_order(o.discharge).key)  // the simulated discharge's own limits (keys of keyed orders unchanged)
    k += fmt::format("outlet: stall {:.17g} residual {:.17g} time {:.17g}\n", o.stall_time, o.residual_limit, o.discharge_time);
  for (int r = 0; r < o.replicates; ++r) k += make_fill_scenario(x, o, r, dt).yaml;
  std::ifstream pf(o.parameters);
  std::stringstream ss;
  ss << pf.rdbuf();
  k += ss.str();
  return k;
}

class DemSegregationSource final : public plant::SegregationSource {
 public:
  DemSegregationSource(const core::Params& p, const core::ConfigNode& where, const plant::SegregationSpec& x, std::shared_ptr<DemContext> ctx)
      : m_o(read_fill_options(p, x)), m_ctx(std::move(ctx)), m_where(where.defined() ? where : x.unit_node) {}

  const plant::SegregationProfile& profile(const plant::SegregationSpec& x) override {
    if (m_built) return m_result.profile;
    try {
      resolve(x);
    } catch (const core::ConfigError&) {
      throw;
    } catch (const BuildInterrupted&) {
      throw;
    } catch (const std::exception& e) {
      m_where.fail("a DEM of the bunker's filling that runs (segregation: dem)", e.what());
    }
    m_built = true;
    return m_result.profile;
  }

  std::vector<std::pair<std::string, std::string>> details(const plant::SegregationSpec& x) const override {
    if (!m_built) return {};
    const FillScenario& s = m_result.scenario;
    std::vector<std::pair<std::string, std::string>> d;
    std::size_t n = 0;
    for (const auto& gr : s.groups) n += static_cast<std::size_t>(gr.count);
    const std::string discharge =
        s.outlet > 0.0 ? fmt::format("{} discharge through a {:.3g} m {} under a {:.3g} m hopper", m_o.discharge, s.outlet, m_o.slice > 0.0 ? "slot" : "outlet", s.hopper_depth)
                       : m_o.discharge + " discharge";
    const std::string simulated = m_result.discharged_in > 0.0
                                      ? fmt::format(" (the discharge {:.3g} s simulated, {:.2g} % left when the flow stopped)", m_result.discharged_in,
                                                    100.0 * m_result.residual)
                                      : std::string();
    const std::string model = m_o.slice > 0.0 ? fmt::format("a {:.3g} m wide slice {:.3g} m deep", s.width, s.depth) : fmt::format("a {:.3g} m model", s.width);
    d.emplace_back("segregation", fmt::format("DEM of the filling{}: {} spheres x {} replicates in {} (lambda {:.3g}), {}{}; {}",
                                              m_o.turbine ? fmt::format(" through a cross-flow turbine at {:g} rpm ({:.3g} rpm in the model)", m_o.turbine_speed * 30.0 / M_PI, s.turbine_rpm) : "",
                                              n, m_o.replicates, model, s.scale, discharge, simulated,
                                              m_result.from_cache ? "from the cache " + m_result.cache_file
                                                                  : fmt::format("built in {:.1f} s ({:.3g} s simulated, dt {:.3g} s)", m_result.wall, m_result.simulated, m_result.time_step)));
    // the small classes' share at the start and the end of the discharge, per replicate
    const pbm::SizeClasses& c = *x.classes;
    std::size_t small = c.size();
    for (std::size_t i = 0; i < c.size(); ++i)
      if (c.upper(i) <= m_o.finest + 1e-12) { small = i; break; }
    if (small < c.size() && !m_result.replicates.empty()) {
      std::string reps;
      for (const auto& m : m_result.replicates) {
        const auto tail = static_cast<Eigen::Index>(c.size() - small);
        reps += fmt::format("{}{:.1f} -> {:.1f} %", reps.empty() ? "" : ", ", 100.0 * m.row(0).tail(tail).sum(), 100.0 * m.row(m.rows() - 1).tail(tail).sum());
      }
      d.emplace_back(fmt::format("classes of {:g} mm and finer, first -> last discharged bin, per replicate", c.upper(small) * 1e3), reps);
    }
    return d;
  }

 private:
  void resolve(const plant::SegregationSpec& x) {
    const std::string dir = cache_directory(*m_ctx, x.flowsheet);
    FillOptions o = m_o;  // the step chosen once: for the key and the build
    o.time_step = fill_time_step(x, m_o);
    const double dt = o.time_step;
    const std::string key = fill_key(x, m_o, dt);
    const std::string base = (fs::path(dir) / fmt::format("{}-segregation-{}", x.node, content_hash(key))).string();
    const std::string file = base + ".csv";
    if (fs::is_regular_file(file)) {
      m_result.profile = plant::read_segregation_csv(file, m_where, x.classes->size());
      for (int r = 0; r < m_o.replicates; ++r) {
        const std::string rf = fmt::format("{}.r{}.csv", base, r);
        if (fs::is_regular_file(rf)) m_result.replicates.push_back(plant::read_segregation_csv(rf, m_where, x.classes->size()).discharge());
      }
      m_result.scenario = make_fill_scenario(x, m_o, 0, dt);
      m_result.from_cache = true;
      m_result.cache_file = file;
      return;
    }
    if (m_ctx->read_only) m_where.fail("a cached segregation profile (building is off)", "none for this bunker and inflow in " + dir);
    fs::create_directories(dir);
    ReplicateCheckpoints checkpoints;  // beside the profile: an interrupted build resumes
    checkpoints.stem = base;
    checkpoints.interval = m_ctx->checkpoint_interval;
    checkpoints.interrupt = m_ctx->interrupt;
    m_result = build_fill_profile(x, o, m_ctx->progress, checkpoints);
    m_result.cache_file = file;
    fs::create_directories(dir);
    std::vector<std::pair<std::string, std::function<void(std::ostream&)>>> files;
    files.emplace_back(file, [&](std::ostream& os) { os << "# key " << content_hash(key) << "\n" << m_result.profile.csv(*x.classes); });
    for (std::size_t r = 0; r < m_result.replicates.size(); ++r)
      files.emplace_back(fmt::format("{}.r{}.csv", base, r),
                         [&, r](std::ostream& os) { os << plant::SegregationProfile(m_result.replicates[r]).csv(*x.classes); });
    files.emplace_back(base + ".r0.yaml", [&](std::ostream& os) { os << m_result.scenario.yaml; });
    core::write_files_atomically(files);
    for (std::size_t r = 0; r < m_result.piles.size(); ++r)  // the settled piles for ParaView
      write_pile_vtp(fmt::format("{}.r{}.pile.vtp", base, r), m_result.piles[r], m_result.scenario.groups, m_result.orders[r]);
  }

  FillOptions m_o;
  std::shared_ptr<DemContext> m_ctx;
  core::ConfigNode m_where;
  bool m_built = false;
  FillResult m_result;
};
}  // namespace

void register_dem_segregation_source(plant::SegregationSourceRegistry& registry, std::shared_ptr<DemContext> context) {
  registry.add_or_replace("dem", fill_source_schema(), [context](const core::Params& p, const core::ConfigNode& where, const plant::SegregationSpec& x) {
    return std::make_unique<DemSegregationSource>(p, where, x, context);
  });
}

}  // namespace st::coupling
