#include "dem/scenario.hpp"

#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <thread>

#include "core/schema.hpp"
#include "dem/shapes.hpp"
#include "dem/walls.hpp"
#include "dem/yaml_read.hpp"
#include "pbm/size_classes.hpp"


namespace st::dem {

namespace {
/// More snapshots than this are refused (a file per snapshot and part for ParaView) [-].
constexpr double kMaxSnapshots = 1e5;
}  // namespace

namespace {

using yaml::inf;
using yaml::vec3;

// ------------------------------------------------------------------------------------------ schemas

const core::Schema& material_schema() {
  static const core::Schema s = core::Schema("material", "a bulk or wall material (Table 10.1)")
                                    .text("name", std::nullopt, "material name")
                                    .number("density", "density", "kg/m3", std::nullopt, 1.0, 1e5, "particle density")
                                    .number("shear_modulus", "pressure", "MPa", 0.0, 0.0, 1e7, "shear modulus G (required unless rigid)")
                                    .number("poisson", "dimensionless", "", 0.25, -0.99, 0.5, "Poisson's ratio (0.5: incompressible, the belt and liner of Table 11.3)")
                                    .flag("rigid", false, "a rigid wall material (E = G = infinity: E* and G* are the particle's alone; walls only)");
  return s;
}
const core::Schema& interaction_schema() {
  static const core::Schema s = core::Schema("interaction", "a pair of materials (Table 10.2)")
                                    .node("pair", true, "[material, material]")
                                    .number("restitution", "dimensionless", "", std::nullopt, 1e-3, 1.0, "coefficient of restitution")
                                    .number("static_friction", "dimensionless", "", std::nullopt, 0.0, 10.0, "mu_s")
                                    .number("rolling_friction", "dimensionless", "", 0.0, 0.0, 10.0, "mu_r (eq. 2.62)");
  return s;
}
const core::Schema& template_schema() {
  static const core::Schema s =
      core::Schema("template", "a particle template; the name's leading number is its size class (section 10.6)")
          .text("name", std::nullopt, "template name, e.g. 40_sinterC")
          .text("material", std::nullopt, "material name")
          .node("shape", true, "a shape (map with 'type')")
          .number("density", "density", "kg/m3", 0.0, 0.0, 1e5, "density (0: the material's)")
          .number("mass", "mass", "g", 0.0, 0.0, 1e9, "adjust the density to this mass (eq. 10.2; 0: off)")
          .flag("rotates", true, "false: the body keeps its orientation (the capped angular velocity of section 7.3's EDEM calibration)");
  return s;
}
const core::Schema& contact_schema() {
  static const core::Schema s = core::Schema("contact_model", "the composed contact model")
                                    .node("elastic", false, "hooke (default) or hertz_mindlin {tangential_stiffness: thesis|mindlin}")
                                    .node("damping", false, "restitution {calibration: exact|thesis}")
                                    .node("tangential", false, "coulomb_spring {limit: applied|elastic}")
                                    .node("rolling", false, "cdt (default, eq. 2.62), epsd (elastic-plastic spring) or none");
  return s;
}
const core::Schema& output_schema() {
  static const core::Schema s = core::Schema("output", "results")
                                    .number("interval", "time", "s", 0.0, 0.0, 1e9, "snapshot interval (0: start and end only)")
                                    .number("checkpoint", "time", "s", 300.0, 0.0, 1e7,
                                            "wall-clock time between checkpoints (results.h5 rewritten; 0: at the end only)")
                                    .flag("vtk", true, "also write ParaView files (VTK XML .vtp per snapshot and a run.pvd collection)");
  return s;
}
const core::Schema& psd_schema() {
  static const core::Schema s = core::Schema("psd_box", "PSD of the particles in a box at every snapshot")
                                    .text("name", std::nullopt, "sensor name")
                                    .number_list("min", "length", "m", true, -inf, inf, "lower corner")
                                    .number_list("max", "length", "m", true, -inf, inf, "upper corner")
                                    .number_list("sizes", "length", "mm", true, 1e-3, 1e6, "class upper edges, ascending");
  return s;
}

}  // namespace

const core::Schema& Scenario::schema() {
  static const core::Schema s =
      core::Schema("dem scenario", "a DEM run: sintertwin dem FILE")
          .text("name", std::nullopt, "scenario name")
          .text("description", "", "free text")
          .number("duration", "time", "s", std::nullopt, 0.0, 1e9, "simulated time")
          .number("time_step", "time", "s", std::nullopt, 1e-12, 1.0, "integration step (checked against the stiffest contact)")
          .number("max_speed", "speed", "m/s", 10.0, 0.0, 1e4, "highest impact speed expected (time-step check)")
          .number_list("gravity", "acceleration", "m/s2", false, -inf, inf, "gravity (default [0, 0, -9.81])")
          .integer("seed", 1, 0, 4294967295L, "seed of the mt19937 stream of the factories")
          .number("max_overlap_fraction", "fraction", "", 0.5, 1e-6, 10.0, "guard: overlap / contact radius")
          .integer("threads", 0, 0, 1024, "threads of the steps (0: all cores; results do not depend on it)")
          .integer("sort_interval", 1000, 0, 1000000000L,
                   "steps between spatial sorts of the particles (0: never; from 512 particles; the threads' shares become slabs)")
          .node("contact_model", false, "contact model parts")
          .text("parameters", "", "a parameter file with 'materials' and 'interactions' lists (e.g. configs/dem/thesis_ch10.yaml; "
                                  "path relative to the scenario); the scenario's own lists add to it")
          .node("materials", false, "list of materials")
          .node("interactions", false, "list of material pairs")
          .node("templates", true, "list of particle templates")
          .node("walls", false, "list of walls")
          .node("factories", false, "list of particle factories")
          .node("sensors", false, "list of sensors (psd_box)")
          .node("output", false, "output interval and formats")
          .node("domain", false, "{min, max}: particles leaving this box are deleted (and counted as outflow)")
          .node("breakage", false, "the particle-replacement breakage model (see the breakage schema)");
  return s;
}

const core::Schema& parameter_file_schema() {
  static const core::Schema s = core::Schema("dem parameters", "a file of materials and pairs, shared by scenarios ('parameters: FILE')")
                                    .text("description", "", "where the numbers come from")
                                    .node("materials", true, "list of materials")
                                    .node("interactions", true, "list of material pairs");
  return s;
}

void Scenario::print_schemas(std::ostream& out) {
  schema().print(out);
  parameter_file_schema().print(out);
  contact_schema().print(out);
  material_schema().print(out);
  interaction_schema().print(out);
  template_schema().print(out);
  for (const auto& e : shape_types().entries()) e.schema.print(out);
  out << "\nwall keys besides the type's: name, material, motion\n";
  for (const auto& e : wall_types().entries()) e.schema.print(out);
  motion_schema().print(out);
  for (const auto& e : factory_types().entries()) e.schema.print(out);
  psd_schema().print(out);
  output_schema().print(out);
  for (const auto& e : elastic_laws().entries()) e.schema.print(out);
  for (const auto& e : damping_laws().entries()) e.schema.print(out);
  for (const auto& e : tangential_laws().entries()) e.schema.print(out);
  for (const auto& e : rolling_laws().entries()) e.schema.print(out);
  BreakageSetup::schema().print(out);
  BreakageSetup::breakable_schema().print(out);
  BreakageSetup::force_velocity_schema().print(out);
  BreakageSetup::calibration_schema().print(out);
  for (const auto& e : fracture_energies().entries()) e.schema.print(out);
  for (const auto& e : damage_models().entries()) e.schema.print(out);
}

int Scenario::template_index(const std::string& name) const {
  for (std::size_t i = 0; i < templates.size(); ++i)
    if (templates[i].name == name) return static_cast<int>(i);
  return -1;
}

Scenario Scenario::load(const std::string& path) { return from_node(core::load_yaml_file(path)); }

Scenario Scenario::from_node(const core::ConfigNode& root) {
  const core::Params p = core::read_params(root, schema());
  Scenario s;
  s.file = root.file();
  s.name = p.text("name");
  s.duration = p.number("duration");
  s.time_step = p.number("time_step");
  s.max_speed = p.number("max_speed");
  s.gravity = vec3(p, "gravity", Vec3(0, 0, -9.81));
  if (!(s.gravity.allFinite() && s.gravity.norm() <= 1e4))
    p.node("gravity").fail("an acceleration of at most 1e4 m/s2 (1000 g)", fmt::format("{:g} m/s2", s.gravity.norm()));
  s.seed = static_cast<std::uint32_t>(p.integer("seed"));
  s.max_overlap_fraction = p.number("max_overlap_fraction");
  s.threads = static_cast<int>(p.integer("threads"));
  s.sort_interval = static_cast<std::uint64_t>(p.integer("sort_interval"));
  // contact model
  {
    const core::Params c = core::read_params(p.node("contact_model"), contact_schema());
    auto pick = [&](const auto& reg, const std::string& key, const std::string& def) {
      const core::ConfigNode n = c.node(key);
      return n.defined() ? reg.create(n, {}) : reg.create(core::load_yaml_string(def, "<default>"), {});
    };
    s.model.elastic = pick(elastic_laws(), "elastic", "hooke");
    s.model.damping = pick(damping_laws(), "damping", "restitution");
    s.model.tangential = pick(tangential_laws(), "tangential", "coulomb_spring");
    s.model.rolling = pick(rolling_laws(), "rolling", "cdt");
  }
  // materials and pairs: the parameter file's, then the scenario's own
  std::vector<core::ConfigNode> material_lists, interaction_lists;
  if (!p.text("parameters").empty()) {
    const core::ConfigNode file = p.node("parameters");
    const std::string path = core::resolve_path(s.file, p.text("parameters"));
    if (!std::filesystem::is_regular_file(path)) file.fail("a readable parameter file", "'" + path + "' (no such file)");
    const core::Params pf = core::read_params(core::load_yaml_file(path), parameter_file_schema());
    material_lists.push_back(pf.node("materials"));
    interaction_lists.push_back(pf.node("interactions"));
  }
  if (p.given("materials")) material_lists.push_back(p.node("materials"));
  if (p.given("interactions")) interaction_lists.push_back(p.node("interactions"));
  if (material_lists.empty()) root.fail("a 'materials' list or a 'parameters' file");
  if (interaction_lists.empty()) root.fail("an 'interactions' list or a 'parameters' file");
  for (const auto& mats : material_lists) {
    mats.require_list("a list of materials");
    for (const auto& m : mats.elements()) {
      const core::Params q = core::read_params(m, material_schema());
      if (s.materials.find(q.text("name")) >= 0) q.node("name").fail("a new material name", "'" + q.text("name") + "' again");
      double shear = q.number("shear_modulus");
      if (q.flag("rigid")) {
        if (q.given("shear_modulus")) q.node("shear_modulus").fail("no shear modulus for a rigid material", fmt::format("{:g} MPa", shear / 1e6));
        shear = std::numeric_limits<double>::infinity();
      } else if (!(shear > 0.0)) {
        if (q.given("shear_modulus")) q.node("shear_modulus").fail("a shear modulus above 0", fmt::format("{:g} MPa", shear / 1e6));
        m.fail("a 'shear_modulus' (or 'rigid: true' for a wall material)", "neither");
      }
      s.materials.add(q.text("name"), q.number("density"), shear, q.number("poisson"));
    }
  }
  auto material = [&](const core::ConfigNode& n) {
    const std::string name = n.scalar("a material name");
    const int i = s.materials.find(name);
    if (i < 0) {
      std::vector<std::string> names;
      for (std::size_t k = 0; k < s.materials.size(); ++k) names.push_back(s.materials.material(static_cast<int>(k)).name);
      n.fail("a material defined under 'materials' (closest: '" + core::closest(name, names) + "')", "'" + name + "'");
    }
    return i;
  };
  for (const auto& ints : interaction_lists) {
    ints.require_list("a list of material pairs");
    for (const auto& m : ints.elements()) {
      const core::Params q = core::read_params(m, interaction_schema());
      const core::ConfigNode pair = q.node("pair");
      pair.require_list("[material, material]");
      if (pair.size() != 2) pair.fail("two material names", fmt::format("{}", pair.size()));
      const int a = material(pair.at(0)), b = material(pair.at(1));
      if (s.materials.material(a).rigid() && s.materials.material(b).rigid())
        pair.fail("a pair with at most one rigid material (two rigid bodies cannot touch)", "two rigid materials");
      s.materials.set_pair(a, b, q.number("restitution"), q.number("static_friction"), q.number("rolling_friction"));
    }
  }
  // templates
  const core::ConfigNode tl = p.node("templates");
  tl.require_list("a list of particle templates");
  for (const auto& t : tl.elements()) {
    const core::Params q = core::read_params(t, template_schema());
    if (s.template_index(q.text("name")) >= 0) q.node("name").fail("a new template name", "'" + q.text("name") + "' again");
    const int mat = material(q.node("material"));
    if (s.materials.material(mat).rigid()) q.node("material").fail("a material that is not rigid (rigid ones are for walls)", "'" + q.text("material") + "'");
    const Shape shape = shape_types().create(q.node("shape"), {}, s.file)->shape();
    double density = q.number("density");
    if (q.number("mass") > 0.0) density = ParticleTemplate::density_for_mass(shape, q.number("mass"));
    s.templates.push_back(ParticleTemplate::make(q.text("name"), mat, shape, density, s.materials));
    s.templates.back().rotates = q.flag("rotates");
  }
  // walls
  if (p.given("walls")) {
    const core::ConfigNode wl = p.node("walls");
    wl.require_list("a list of walls");
    for (const auto& w : wl.elements()) {
      Wall wall = wall_types().create(w, {"name", "material", "motion"}, s.file)->wall();
      wall.name = w.child("name").defined() ? w.child("name").scalar() : fmt::format("wall{}", s.walls.size());
      for (const auto& other : s.walls)  // the results name each wall's series by it
        if (other.name == wall.name)
          (w.child("name").defined() ? w.child("name") : w).fail("a new wall name", "'" + wall.name + "' again");
      if (!w.child("material").defined()) w.fail("a 'material' key");
      wall.material = material(w.child("material"));
      wall.motion = read_motion(w.child("motion"));
      if (wall.is_plane && wall.motion.kind == WallMotion::Kind::rotation)
        w.child("motion").fail("no rotation for an infinite plane (use a mesh wall)");
      s.walls.push_back(std::move(wall));
    }
  }
  // every pair that can meet must have parameters
  for (const auto& t : s.templates) {
    for (const auto& u : s.templates) {
      try {
        s.materials.pair(t.material, u.material);
      } catch (const std::out_of_range& e) {
        p.node("interactions").fail(std::string("parameters for every pair that can meet (") + e.what() + ")", "a missing pair");
      }
    }
    for (const auto& w : s.walls) {
      try {
        s.materials.pair(t.material, w.material);
      } catch (const std::out_of_range& e) {
        p.node("interactions").fail(std::string("parameters for every pair that can meet (") + e.what() + ")", "a missing pair");
      }
    }
  }
  if (p.given("factories")) {
    const core::ConfigNode fl = p.node("factories");
    fl.require_list("a list of factories");
    for (const auto& f : fl.elements()) {
      s.factories.push_back(factory_types().create(f, {}, s));
      s.factory_nodes.emplace_back(f);
    }
  }
  if (p.given("sensors")) {
    const core::ConfigNode sl = p.node("sensors");
    sl.require_list("a list of sensors");
    for (const auto& f : sl.elements()) {
      if (!f.child("type").defined() || f.child("type").scalar() != "psd_box")
        f.child("type").fail("a sensor type (psd_box; energies, wall forces and compressive forces are always recorded)");
      const core::Params q = core::read_params(f, psd_schema(), {"type"});
      PsdBox b;
      b.name = q.text("name");
      for (const auto& other : s.psd_boxes)
        if (other.name == b.name) q.node("name").fail("a new sensor name", "'" + b.name + "' again");
      b.lo = vec3(q, "min");
      b.hi = vec3(q, "max");
      b.edges = q.number_list("sizes");
      for (std::size_t k = 1; k < b.edges.size(); ++k)
        if (!(b.edges[k] > b.edges[k - 1])) q.node("sizes").fail("strictly increasing sizes");
      s.psd_boxes.push_back(b);
    }
  }
  if (p.given("domain")) {
    static const core::Schema ds = core::Schema("domain", "the simulated region")
                                       .number_list("min", "length", "m", true, -inf, inf, "lower corner")
                                       .number_list("max", "length", "m", true, -inf, inf, "upper corner");
    const core::Params d = core::read_params(p.node("domain"), ds);
    s.has_domain = true;
    s.domain_lo = vec3(d, "min");
    s.domain_hi = vec3(d, "max");
    if (!((s.domain_hi - s.domain_lo).minCoeff() > 0.0)) p.node("domain").fail("max above min in x, y and z");
  }
  if (p.given("breakage")) s.breakage = BreakageSetup::from_node(p.node("breakage"), s.file, s.templates);
  const core::Params o = core::read_params(p.node("output"), output_schema());
  s.output_interval = o.number("interval");
  s.checkpoint_interval = o.number("checkpoint");
  s.vtk = o.flag("vtk");
  // the size before anything is placed: what cannot fit in memory is refused with the estimate
  const SizeEstimate size = s.estimate();
  const double physical = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGE_SIZE));
  if (physical > 0.0 && size.memory > kMemoryShare * physical) {
    const std::string expected = fmt::format("a scenario that fits in {:.0f} % of this machine's {:.3g} GB of memory",
                                             100.0 * kMemoryShare, physical / 1e9);
    if (size.largest_factory < s.factory_nodes.size() && s.factory_nodes[size.largest_factory])
      s.factory_nodes[size.largest_factory]->fail(expected, size.str());
    p.node("factories").fail(expected, size.str());
  }
  if (size.snapshots > kMaxSnapshots)
    p.node("output").child("interval").fail(fmt::format("at most {:g} snapshots (a longer 'interval')", kMaxSnapshots), size.str());
  // the time step against the contacts, with the location of the key (particles are placed by build(): a
  // large scenario is not set up twice)
  try {
    System probe = s.build_empty();
  } catch (const std::invalid_argument& e) {
    p.node("time_step").fail(e.what(), fmt::format("{:g} s", s.time_step));
  }
  return s;
}

std::string Scenario::SizeEstimate::str() const {
  return fmt::format("up to {:.3g} particles, {:.3g} MB of memory, {:.3g} MB of output in {:.3g} snapshots", particles, memory / 1e6,
                     output / 1e6, snapshots);
}

Scenario::SizeEstimate Scenario::estimate() const {
  // per particle: its state, neighbour-list entries and about six contacts with their histories (measured:
  // about 0.7 kB for a free particle), and for a polyhedron in contact its cached world vertices and normals
  const auto memory_of = [&](int t) {
    const Shape& sh = templates.at(static_cast<std::size_t>(t)).shape;
    return 1024.0 + (sh.polyhedron ? 48.0 * static_cast<double>(sh.polyhedron->vertices().size() + sh.polyhedron->face_normals().size()) : 0.0);
  };
  // per particle and snapshot: the HDF5 snapshot (16 numbers), and the ParaView point and its surface
  const auto output_of = [&](int t) {
    const Shape& sh = templates.at(static_cast<std::size_t>(t)).shape;
    double b = 16.0 * 8.0;
    if (vtk) b += 15.0 * 8.0 + (sh.polyhedron ? 24.0 * static_cast<double>(sh.polyhedron->vertices().size()) +
                                                     40.0 * static_cast<double>(sh.polyhedron->mesh().triangles.size())
                                               : 0.0);
    return b;
  };
  SizeEstimate e;
  e.snapshots = output_interval > 0.0 ? std::floor(duration / output_interval) + 2.0 : 2.0;
  double per_snapshot = 0.0, most = -1.0;
  for (std::size_t f = 0; f < factories.size(); ++f) {
    const Factory::Size sz = factories[f]->size();
    double n = 0.0;
    for (const auto& [t, count] : sz.placed) {
      n += static_cast<double>(count);
      e.memory += static_cast<double>(count) * memory_of(t);
      per_snapshot += static_cast<double>(count) * output_of(t);
    }
    for (const auto& [t, rate] : sz.fed) {
      const double count = rate * duration / templates.at(static_cast<std::size_t>(t)).mass;
      n += count;
      e.memory += count * memory_of(t);
      per_snapshot += count * output_of(t);
    }
    e.particles += n;
    if (n > most) {
      most = n;
      e.largest_factory = f;
    }
  }
  // snapshots with their particles, and the series (ten samples per interval: nine numbers and seven per wall)
  e.output = e.snapshots * per_snapshot + 10.0 * e.snapshots * 8.0 * (9.0 + 7.0 * static_cast<double>(walls.size()));
  return e;
}

System Scenario::build_empty() const {
  System sys(materials, model);
  for (const auto& t : templates) sys.add_template(t);
  for (const auto& w : walls) sys.add_wall(w);
  sys.set_gravity(gravity);
  sys.set_max_overlap_fraction(max_overlap_fraction);
  sys.set_threads(threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  sys.set_sort_interval(sort_interval);
  sys.set_time_step(time_step, max_speed);
  return sys;
}

System Scenario::build(const PlacingProgress& placing) const {
  System sys = build_empty();
  std::mt19937 rng(seed);
  std::vector<std::size_t> first;  // the first particle index of each factory
  long total = 0;
  for (const auto& f : factories)
    for (const auto& [t, count] : f->size().placed) total += count;
  for (const auto& f : factories) {
    first.push_back(sys.size());
    const long before = static_cast<long>(sys.size());
    f->place(sys, rng, placing ? PlacingProgress([&](long k, long) { placing(before + k, total); }) : PlacingProgress());
  }
  if (placing) placing(static_cast<long>(sys.size()), total);
  if (sys.size() == 0) return sys;
  const std::vector<System::Overlap> ov = sys.overlaps(max_initial_overlap);
  if (ov.empty()) return sys;
  // the deepest overlap, located at the factory that placed the particle
  const System::Overlap& o = ov.front();
  const auto factory_of = [&](std::size_t i) {
    return static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), i) - first.begin()) - 1;
  };
  const std::size_t fi = factory_of(o.i);
  const auto describe = [&](std::size_t i) {
    return fmt::format("particle {} ('{}' at [{:.4g}, {:.4g}, {:.4g}] m)", sys.id(i), sys.particle_template(sys.template_of(i)).name,
                       sys.position(i).x(), sys.position(i).y(), sys.position(i).z());
  };
  const std::string other = o.j >= 0 ? describe(static_cast<std::size_t>(o.j)) : "wall '" + sys.wall(o.wall).name + "'";
  const double d = 2.0 * sys.particle_template(sys.template_of(o.i)).shape.bounding_radius();
  const std::string expected =
      fmt::format("particles that do not overlap at the start (deeper than {:g} % of the contact radius; for a lattice, a spacing "
                  "of at least the bounding diameter {:.4g} mm, and clear of the walls)",
                  100.0 * max_initial_overlap, 1e3 * d);
  const std::string found = fmt::format("{} and {} {:.3g} mm into each other ({:.0f} % of the contact radius); {} overlapping "
                                        "contact{} in all",
                                        describe(o.i), other, 1e3 * o.depth, 100.0 * o.fraction, ov.size(), ov.size() == 1 ? "" : "s");
  if (fi < factory_nodes.size() && factory_nodes[fi]) factory_nodes[fi]->fail(expected, found);
  throw std::invalid_argument("scenario '" + this->name + "': expected " + expected + ", found " + found);
}

Vec3 principal_dimensions(const System& sys, std::size_t i) {
  const Shape& s = sys.particle_template(sys.template_of(i)).shape;
  if (s.is_sphere()) return Vec3::Constant(2.0 * s.sphere_radius);
  Vec3 lo = Vec3::Constant(inf), hi = Vec3::Constant(-inf);
  for (const Vec3& v : s.polyhedron->vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  Vec3 d = hi - lo;
  std::sort(d.data(), d.data() + 3);
  return d;
}

PsdResult measure_psd(const System& sys, const PsdBox& b) {
  PsdResult r;
  const std::size_t nc = b.edges.size() + 1;
  r.by_name.assign(nc, 0.0);
  r.by_1d.assign(nc, 0.0);
  r.by_2d.assign(nc, 0.0);
  auto cls = [&](double size) { return pbm::ascending_class_index(b.edges, size); };  // the flowsheet's rule
  for (std::size_t i = 0; i < sys.size(); ++i) {
    const Vec3& x = sys.position(i);
    if ((x - b.lo).minCoeff() < 0.0 || (b.hi - x).minCoeff() < 0.0) continue;
    const ParticleTemplate& t = sys.particle_template(sys.template_of(i));
    const Vec3 d = principal_dimensions(sys, i);
    const double named = t.size_class > 0.0 ? t.size_class : d(2);  // the template's class (section 10.6)
    r.by_name[cls(named)] += t.mass;
    r.by_1d[cls(d(0))] += t.mass;
    r.by_2d[cls(d(1))] += t.mass;
    r.mass += t.mass;
    ++r.count;
  }
  return r;
}

}  // namespace st::dem
