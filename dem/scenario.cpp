#include "dem/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/hdf5.hpp"
#include "core/schema.hpp"

#include <omp.h>

namespace st::dem {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

Vec3 vec3(const core::Params& p, const std::string& key, const Vec3& def = Vec3::Zero()) {
  if (!p.given(key)) return def;
  const auto& v = p.number_list(key);
  if (v.size() != 3) p.node(key).fail("three values [x, y, z]", fmt::format("{} values", v.size()));
  return Vec3(v[0], v[1], v[2]);
}

// ------------------------------------------------------------------------------------------ shapes

class ShapeGenerator {
 public:
  virtual ~ShapeGenerator() = default;
  virtual Shape shape() const = 0;
};

Shape polyhedron_of(const TriMesh& m, const core::ConfigNode& where) {
  Shape s;
  try {
    s.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(m));
  } catch (const std::invalid_argument& e) {
    where.fail(std::string("a closed convex shape (") + e.what() + ")", "a mesh that is not");
  }
  return s;
}

class MeshShape final : public ShapeGenerator {
 public:
  explicit MeshShape(Shape s) : m_shape(std::move(s)) {}
  Shape shape() const override { return m_shape; }

 private:
  Shape m_shape;
};

using ShapeRegistry = core::Registry<ShapeGenerator, const std::string&>;
const ShapeRegistry& shapes() {
  static const ShapeRegistry r = [] {
    ShapeRegistry reg("particle shape", "type");
    reg.add("sphere", core::Schema("sphere", "a sphere").number("diameter", "length", "mm", std::nullopt, 1e-3, 1e4, "diameter"),
            [](const core::Params& p, const core::ConfigNode&, const std::string&) {
              Shape s;
              s.sphere_radius = 0.5 * p.number("diameter");
              return std::make_unique<MeshShape>(s);
            });
    reg.add("uv_sphere",
            core::Schema("uv_sphere", "polyhedral sphere of the thesis (ParaView Sphere, section 10.1)")
                .number("diameter", "length", "mm", std::nullopt, 1e-3, 1e4, "diameter of the vertices' sphere")
                .integer("n_phi", 18, 3, 400, "segments around the axis")
                .integer("n_theta", 18, 2, 400, "rings from pole to pole"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              return std::make_unique<MeshShape>(polyhedron_of(
                  uv_sphere(p.number("diameter"), static_cast<int>(p.integer("n_phi")), static_cast<int>(p.integer("n_theta"))), n));
            });
    reg.add("ellipsoid",
            core::Schema("ellipsoid", "ellipsoid-like polyhedron from the particle dimensions (Table 5.1)")
                .number("d_min", "length", "mm", std::nullopt, 1e-3, 1e4, "smallest dimension")
                .number("d_med", "length", "mm", std::nullopt, 1e-3, 1e4, "middle dimension")
                .number("d_max", "length", "mm", std::nullopt, 1e-3, 1e4, "largest dimension")
                .integer("n_phi", 18, 3, 400, "segments around the axis")
                .integer("n_theta", 18, 2, 400, "rings from pole to pole"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              if (!(p.number("d_min") <= p.number("d_med") && p.number("d_med") <= p.number("d_max")))
                n.fail("d_min <= d_med <= d_max");
              return std::make_unique<MeshShape>(polyhedron_of(ellipsoid(p.number("d_min"), p.number("d_med"), p.number("d_max"),
                                                                         static_cast<int>(p.integer("n_phi")),
                                                                         static_cast<int>(p.integer("n_theta"))),
                                                               n));
            });
    reg.add("box",
            core::Schema("box", "a cuboid").number_list("size", "length", "mm", true, 1e-3, 1e4, "edge lengths [a, b, c]"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              const auto& s = p.number_list("size");
              if (s.size() != 3) p.node("size").fail("three edge lengths");
              return std::make_unique<MeshShape>(polyhedron_of(box(s[0], s[1], s[2]), n));
            });
    reg.add("stl",
            core::Schema("stl", "a convex polyhedron from an STL file (path relative to the scenario)")
                .text("file", std::nullopt, "STL file")
                .number("scale", "dimensionless", "", 1e-3, 1e-9, 1e9, "file unit in m (1e-3: the file is in mm)"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string& base) {
              TriMesh m;
              try {
                m = read_stl(core::resolve_path(base, p.text("file")), p.number("scale"));
              } catch (const std::exception& e) {
                p.node("file").fail(std::string("a readable STL file (") + e.what() + ")");
              }
              return std::make_unique<MeshShape>(polyhedron_of(m, n));
            });
    return reg;
  }();
  return r;
}

// ------------------------------------------------------------------------------------------ walls

class WallBuilder {
 public:
  virtual ~WallBuilder() = default;
  virtual Wall wall() const = 0;
};

class FixedWall final : public WallBuilder {
 public:
  explicit FixedWall(Wall w) : m_wall(std::move(w)) {}
  Wall wall() const override { return m_wall; }

 private:
  Wall m_wall;
};

TriMesh quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  TriMesh m;
  m.vertices = {a, b, c, d};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

void append(TriMesh& to, const TriMesh& m) {
  const int off = static_cast<int>(to.vertices.size());
  to.vertices.insert(to.vertices.end(), m.vertices.begin(), m.vertices.end());
  for (auto t : m.triangles) to.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
}

using WallRegistry = core::Registry<WallBuilder, const std::string&>;
const WallRegistry& wall_types() {
  static const WallRegistry r = [] {
    WallRegistry reg("wall", "type");
    reg.add("plane",
            core::Schema("plane", "an infinite plane (the plate of the impact test)")
                .number_list("point", "length", "m", false, -inf, inf, "a point of the plane (default origin)")
                .number_list("normal", "dimensionless", "", false, -inf, inf, "outward normal, towards the particles (default +z)"),
            [](const core::Params& p, const core::ConfigNode&, const std::string&) {
              const Vec3 n = vec3(p, "normal", Vec3::UnitZ());
              if (n.norm() < 1e-12) p.node("normal").fail("a non-zero normal");
              return std::make_unique<FixedWall>(System::plane("", 0, vec3(p, "point"), n));
            });
    reg.add("plate",
            core::Schema("plate", "a finite horizontal rectangle facing up (two triangles)")
                .number_list("centre", "length", "m", false, -inf, inf, "centre (default origin)")
                .number_list("size", "length", "m", true, 0.0, inf, "[length x, length y]"),
            [](const core::Params& p, const core::ConfigNode&, const std::string&) {
              const auto& s = p.number_list("size");
              if (s.size() != 2) p.node("size").fail("two lengths [x, y]");
              const Vec3 c = vec3(p, "centre");
              const double a = 0.5 * s[0], b = 0.5 * s[1];
              return std::make_unique<FixedWall>(System::mesh_wall(
                  "", 0, quad(c + Vec3(-a, -b, 0), c + Vec3(a, -b, 0), c + Vec3(a, b, 0), c + Vec3(-a, b, 0))));
            });
    reg.add("box",
            core::Schema("box", "the inside of an axis-aligned box (a container), optionally open at the top")
                .number_list("min", "length", "m", true, -inf, inf, "lower corner")
                .number_list("max", "length", "m", true, -inf, inf, "upper corner")
                .flag("open_top", true, "no lid"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              const Vec3 lo = vec3(p, "min"), hi = vec3(p, "max");
              if (!((hi - lo).minCoeff() > 0.0)) n.fail("max above min in x, y and z");
              auto v = [&](int k) { return Vec3(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z()); };
              TriMesh m;
              append(m, quad(v(0), v(1), v(3), v(2)));  // floor, facing +z
              append(m, quad(v(0), v(4), v(5), v(1)));  // y = lo, facing +y
              append(m, quad(v(2), v(3), v(7), v(6)));  // y = hi, facing -y
              append(m, quad(v(0), v(2), v(6), v(4)));  // x = lo, facing +x
              append(m, quad(v(1), v(5), v(7), v(3)));  // x = hi, facing -x
              if (!p.flag("open_top")) append(m, quad(v(4), v(6), v(7), v(5)));  // lid, facing -z
              return std::make_unique<FixedWall>(System::mesh_wall("", 0, m));
            });
    reg.add("cylinder",
            core::Schema("cylinder", "the inside of a vertical cylinder (the angle-of-repose tube, section 7.3)")
                .number_list("centre", "length", "m", false, -inf, inf, "centre of the bottom circle")
                .number("diameter", "length", "mm", std::nullopt, 1e-3, 1e6, "inner diameter")
                .number("height", "length", "mm", std::nullopt, 1e-3, 1e6, "height")
                .integer("segments", 48, 8, 4096, "facets around"),
            [](const core::Params& p, const core::ConfigNode&, const std::string&) {
              const Vec3 c = vec3(p, "centre");
              const double r = 0.5 * p.number("diameter"), h = p.number("height");
              const int n = static_cast<int>(p.integer("segments"));
              TriMesh m;
              for (int k = 0; k < n; ++k) {
                const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
                const Vec3 p0 = c + Vec3(r * std::cos(a0), r * std::sin(a0), 0), p1 = c + Vec3(r * std::cos(a1), r * std::sin(a1), 0);
                append(m, quad(p0, p0 + Vec3(0, 0, h), p1 + Vec3(0, 0, h), p1));  // facing inwards
              }
              return std::make_unique<FixedWall>(System::mesh_wall("", 0, m));
            });
    reg.add("trough_belt",
            core::Schema("trough_belt", "a three-roll troughed belt along x: flat middle and two inclined wings, facing up")
                .number_list("start", "length", "m", false, -inf, inf, "centre of the belt's tail end")
                .number("length", "length", "m", std::nullopt, 1e-3, 1e5, "belt length along +x")
                .number("width", "length", "mm", std::nullopt, 1.0, 1e5, "belt width (flat)")
                .number("trough_angle", "angle", "deg", 30.0, 0.0, 60.0, "wing inclination")
                .number("middle_share", "fraction", "", 0.38, 0.05, 1.0, "share of the width lying flat"),
            [](const core::Params& p, const core::ConfigNode&, const std::string&) {
              const Vec3 c = vec3(p, "start");
              const double l = p.number("length"), w = p.number("width"), a = p.number("trough_angle");
              const double m = 0.5 * w * p.number("middle_share"), wing = 0.5 * w - m;
              const double dy = wing * std::cos(a), dz = wing * std::sin(a);
              TriMesh mesh;
              auto at = [&](double x, double y, double z) -> Vec3 { return c + Vec3(x, y, z); };
              append(mesh, quad(at(0, -m, 0), at(l, -m, 0), at(l, m, 0), at(0, m, 0)));
              append(mesh, quad(at(0, -m - dy, dz), at(l, -m - dy, dz), at(l, -m, 0), at(0, -m, 0)));
              append(mesh, quad(at(0, m, 0), at(l, m, 0), at(l, m + dy, dz), at(0, m + dy, dz)));
              return std::make_unique<FixedWall>(System::mesh_wall("", 0, mesh));
            });
    reg.add("chute_baffle",
            core::Schema("chute_baffle", "a transfer chute: a vertical baffle plate facing -x and a chute plate below it "
                                         "sloping down towards -x (Figure 7.3b)")
                .number_list("baffle_bottom", "length", "m", false, -inf, inf, "centre of the baffle's lower edge")
                .number("width", "length", "mm", std::nullopt, 1.0, 1e5, "width along y")
                .number("baffle_height", "length", "mm", std::nullopt, 1.0, 1e5, "baffle height")
                .number("chute_length", "length", "mm", std::nullopt, 1.0, 1e5, "chute plate length")
                .number("chute_angle", "angle", "deg", 45.0, 0.0, 89.0, "chute inclination below horizontal"),
            [](const core::Params& p, const core::ConfigNode&, const std::string&) {
              const Vec3 b = vec3(p, "baffle_bottom");
              const double w = 0.5 * p.number("width"), h = p.number("baffle_height"), l = p.number("chute_length"),
                           a = p.number("chute_angle");
              TriMesh mesh;
              append(mesh, quad(b + Vec3(0, -w, 0), b + Vec3(0, -w, h), b + Vec3(0, w, h), b + Vec3(0, w, 0)));  // faces -x
              const Vec3 e = b + Vec3(-l * std::cos(a), 0, -l * std::sin(a));
              append(mesh, quad(e + Vec3(0, -w, 0), b + Vec3(0, -w, 0), b + Vec3(0, w, 0), e + Vec3(0, w, 0)));  // faces up
              return std::make_unique<FixedWall>(System::mesh_wall("", 0, mesh));
            });
    reg.add("blades",
            core::Schema("blades", "a cross-flow turbine rotor about the y axis: curved blades between two radii (chapter 12)")
                .number_list("centre", "length", "m", false, -inf, inf, "centre of the rotor axis (axis along y)")
                .integer("count", 8, 1, 256, "number of blades")
                .number("inner_diameter", "length", "mm", std::nullopt, 1.0, 1e5, "inner blade diameter")
                .number("outer_diameter", "length", "mm", std::nullopt, 1.0, 1e5, "outer blade diameter")
                .number("width", "length", "mm", std::nullopt, 1.0, 1e5, "rotor width along y")
                .number("curvature", "angle", "deg", 30.0, -90.0, 90.0, "angle the blade turns from inner to outer edge")
                .integer("segments", 4, 1, 64, "flat segments per blade"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              const Vec3 c = vec3(p, "centre");
              const double ri = 0.5 * p.number("inner_diameter"), ro = 0.5 * p.number("outer_diameter"), w = 0.5 * p.number("width");
              if (!(ro > ri)) n.fail("outer_diameter above inner_diameter");
              const int nb = static_cast<int>(p.integer("count")), ns = static_cast<int>(p.integer("segments"));
              const double turn = p.number("curvature");
              TriMesh mesh;
              for (int b = 0; b < nb; ++b)
                for (int k = 0; k < ns; ++k) {
                  auto pt = [&](int j, double y) -> Vec3 {
                    const double f = static_cast<double>(j) / ns, r = ri + f * (ro - ri), phi = 2 * M_PI * b / nb + f * turn;
                    return c + Vec3(r * std::cos(phi), y, r * std::sin(phi));
                  };
                  // both faces of the blade (particles hit either side)
                  append(mesh, quad(pt(k, -w), pt(k + 1, -w), pt(k + 1, w), pt(k, w)));
                  append(mesh, quad(pt(k, w), pt(k + 1, w), pt(k + 1, -w), pt(k, -w)));
                }
              return std::make_unique<FixedWall>(System::mesh_wall("", 0, mesh));
            });
    reg.add("quads",
            core::Schema("quads", "any wall from quadrilaterals, each four corners counter-clockwise seen from the particles")
                .node("quads", true, "list of [[x,y,z], [x,y,z], [x,y,z], [x,y,z]] in m"),
            [](const core::Params& p, const core::ConfigNode&, const std::string&) {
              TriMesh mesh;
              const core::ConfigNode list = p.node("quads");
              list.require_list("a list of quadrilaterals");
              for (const auto& q : list.elements()) {
                q.require_list("four corners");
                if (q.size() != 4) q.fail("four corners", fmt::format("{}", q.size()));
                Vec3 c[4];
                for (std::size_t k = 0; k < 4; ++k) {
                  const core::ConfigNode e = q.at(k);
                  e.require_list("[x, y, z]");
                  if (e.size() != 3) e.fail("three coordinates");
                  c[k] = Vec3(core::read_quantity(e.at(0), "length", "m"), core::read_quantity(e.at(1), "length", "m"),
                              core::read_quantity(e.at(2), "length", "m"));
                }
                append(mesh, quad(c[0], c[1], c[2], c[3]));
              }
              return std::make_unique<FixedWall>(System::mesh_wall("", 0, mesh));
            });
    reg.add("stl",
            core::Schema("stl", "a triangle mesh from an STL file; triangles face the particles")
                .text("file", std::nullopt, "STL file (path relative to the scenario)")
                .number("scale", "dimensionless", "", 1e-3, 1e-9, 1e9, "file unit in m (1e-3: the file is in mm)")
                .flag("flip_normals", false, "turn every triangle around"),
            [](const core::Params& p, const core::ConfigNode&, const std::string& base) {
              TriMesh m;
              try {
                m = read_stl(core::resolve_path(base, p.text("file")), p.number("scale"));
              } catch (const std::exception& e) {
                p.node("file").fail(std::string("a readable STL file (") + e.what() + ")");
              }
              if (p.flag("flip_normals"))
                for (auto& t : m.triangles) std::swap(t[1], t[2]);
              return std::make_unique<FixedWall>(System::mesh_wall("", 0, m));
            });
    return reg;
  }();
  return r;
}

const core::Schema& motion_schema() {
  static const core::Schema s =
      core::Schema("motion", "how a wall moves")
          .choice("type", {"fixed", "conveyor", "translation", "rotation", "oscillation", "path"}, "fixed",
                  "conveyor: the surface moves, the mesh stays (section 10.5); path: cleats on a chain loop")
          .number_list("velocity", "speed", "m/s", false, -inf, inf, "conveyor surface or translation velocity")
          .number_list("axis_point", "length", "m", false, -inf, inf, "a point of the rotation axis")
          .number_list("axis", "dimensionless", "", false, -inf, inf, "rotation axis (default +z)")
          .number("speed", "rotational_speed", "rpm", 0.0, -1e6, 1e6, "rotation speed (turbine)")
          .number_list("amplitude", "length", "m", false, -inf, inf, "oscillation: displacement amplitude [x, y, z]")
          .number("frequency", "rotational_speed", "Hz", 0.0, 0.0, 1e6, "oscillation frequency (Hz = cycles per second)")
          .node("waypoints", false, "path: list of offsets [x, y, z] in m from the start pose, a closed loop")
          .number("path_speed", "speed", "m/s", 0.0, -1e4, 1e4, "path: speed along the loop");
  return s;
}

// ------------------------------------------------------------------------------------------ factories

class Lattice final : public Factory {
 public:
  Lattice(int tmpl, long count, Vec3 origin, double spacing, long per_row, long per_layer, Vec3 velocity, bool random)
      : m_tmpl(tmpl), m_count(count), m_origin(origin), m_spacing(spacing), m_row(per_row), m_layer(per_layer),
        m_velocity(velocity), m_random(random) {}
  void place(System& sys, std::mt19937& rng) const override {
    for (long k = 0; k < m_count; ++k) {
      const long ix = k % m_row, iy = (k / m_row) % m_layer, iz = k / (m_row * m_layer);
      const Vec3 x = m_origin + m_spacing * Vec3(static_cast<double>(ix), static_cast<double>(iy), static_cast<double>(iz));
      sys.add_particle(m_tmpl, x, m_velocity, m_random ? random_orientation(rng) : Quat::Identity());
    }
  }

 private:
  int m_tmpl;
  long m_count;
  Vec3 m_origin;
  double m_spacing;
  long m_row, m_layer;
  Vec3 m_velocity;
  bool m_random;
};

class BoxFill final : public Factory {
 public:
  BoxFill(int tmpl, long count, Vec3 lo, Vec3 hi, Vec3 velocity, bool random, core::ConfigNode where)
      : m_tmpl(tmpl), m_count(count), m_lo(lo), m_hi(hi), m_velocity(velocity), m_random(random), m_where(std::move(where)) {}
  void place(System& sys, std::mt19937& rng) const override {
    const double r = sys.particle_template(m_tmpl).shape.bounding_radius();
    std::uniform_real_distribution<double> ux(m_lo.x() + r, m_hi.x() - r), uy(m_lo.y() + r, m_hi.y() - r),
        uz(m_lo.z() + r, m_hi.z() - r);
    for (long k = 0; k < m_count; ++k) {
      bool placed = false;
      for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
        const Vec3 x(ux(rng), uy(rng), uz(rng));
        bool free = true;
        for (std::size_t i = 0; i < sys.size() && free; ++i)
          free = (sys.position(i) - x).norm() >= r + sys.particle_template(sys.template_of(i)).shape.bounding_radius();
        if (free) {
          sys.add_particle(m_tmpl, x, m_velocity, m_random ? random_orientation(rng) : Quat::Identity());
          placed = true;
        }
      }
      if (!placed)
        m_where.fail(fmt::format("room for {} particles in the box (placed {} in 10000 attempts each)", m_count, k),
                     "a box too small");
    }
  }

 private:
  int m_tmpl;
  long m_count;
  Vec3 m_lo, m_hi, m_velocity;
  bool m_random;
  core::ConfigNode m_where;
};

/// Feeds particles at a mass flow with a PSD given as mass fractions per template: the next template is
/// drawn with probability proportional to fraction / particle mass (so masses follow the PSD), and
/// inserted at a random free place of the inlet box when the mass owed covers it.
class MassFlowFeed final : public Factory {
 public:
  MassFlowFeed(std::vector<int> tmpl, std::vector<double> fraction, double rate, Vec3 lo, Vec3 hi, Vec3 velocity, bool random)
      : m_tmpl(std::move(tmpl)), m_fraction(std::move(fraction)), m_rate(rate), m_lo(lo), m_hi(hi), m_velocity(velocity),
        m_random(random) {}
  void feed(System& sys, std::mt19937& rng, double dt, double& owed) const override {
    owed += m_rate * dt;
    for (int guard = 0; guard < 1000; ++guard) {
      // the template of the next particle, drawn deterministically from the stream
      std::vector<double> w;
      for (std::size_t k = 0; k < m_tmpl.size(); ++k) w.push_back(m_fraction[k] / sys.particle_template(m_tmpl[k]).mass);
      std::discrete_distribution<std::size_t> pick(w.begin(), w.end());
      std::mt19937 probe = rng;  // look ahead without consuming: draw only if it can be inserted
      const std::size_t k = pick(probe);
      const ParticleTemplate& t = sys.particle_template(m_tmpl[k]);
      if (owed < t.mass) return;
      const double r = t.shape.bounding_radius();
      std::uniform_real_distribution<double> ux(m_lo.x() + r, std::max(m_lo.x() + r, m_hi.x() - r)),
          uy(m_lo.y() + r, std::max(m_lo.y() + r, m_hi.y() - r)), uz(m_lo.z() + r, std::max(m_lo.z() + r, m_hi.z() - r));
      const Vec3 x(ux(probe), uy(probe), uz(probe));
      for (std::size_t i = 0; i < sys.size(); ++i)
        if ((sys.position(i) - x).norm() < r + sys.particle_template(sys.template_of(i)).shape.bounding_radius())
          return;  // the inlet is occupied: try again next step (the stream is not advanced)
      rng = probe;
      sys.add_particle(m_tmpl[k], x, m_velocity, m_random ? random_orientation(rng) : Quat::Identity());
      owed -= t.mass;
    }
  }

 private:
  std::vector<int> m_tmpl;
  std::vector<double> m_fraction;
  double m_rate;
  Vec3 m_lo, m_hi, m_velocity;
  bool m_random;
};

using FactoryRegistry = core::Registry<Factory, const Scenario&>;
const FactoryRegistry& factory_types() {
  static const FactoryRegistry r = [] {
    FactoryRegistry reg("particle factory", "type");
    auto tmpl = [](const core::Params& p, const Scenario& s) {
      const int t = s.template_index(p.text("template"));
      if (t < 0) {
        std::vector<std::string> names;
        for (const auto& x : s.templates) names.push_back(x.name);
        p.node("template").fail("a template defined under 'templates' (closest: '" + core::closest(p.text("template"), names) + "')",
                                "'" + p.text("template") + "'");
      }
      return t;
    };
    reg.add("lattice",
            core::Schema("lattice", "particles on a simple cubic lattice, filled along x, then y, then z")
                .text("template", std::nullopt, "particle template name")
                .integer("count", std::nullopt, 1, 100000000, "number of particles")
                .number_list("origin", "length", "m", true, -inf, inf, "centre of the first particle")
                .number("spacing", "length", "mm", std::nullopt, 1e-3, 1e6, "lattice pitch")
                .integer("per_row", 1, 1, 1000000, "particles along x")
                .integer("per_layer", 1, 1, 1000000, "rows along y")
                .number_list("velocity", "speed", "m/s", false, -inf, inf, "initial velocity")
                .flag("random_orientation", true, "seeded random orientations (section 10.4)"),
            [tmpl](const core::Params& p, const core::ConfigNode&, const Scenario& s) {
              return std::make_unique<Lattice>(tmpl(p, s), p.integer("count"), vec3(p, "origin"), p.number("spacing"),
                                               p.integer("per_row"), p.integer("per_layer"), vec3(p, "velocity"),
                                               p.flag("random_orientation"));
            });
    reg.add("box_fill",
            core::Schema("box_fill", "particles at seeded random non-overlapping positions in a box")
                .text("template", std::nullopt, "particle template name")
                .integer("count", std::nullopt, 1, 100000000, "number of particles")
                .number_list("min", "length", "m", true, -inf, inf, "lower corner")
                .number_list("max", "length", "m", true, -inf, inf, "upper corner")
                .number_list("velocity", "speed", "m/s", false, -inf, inf, "initial velocity")
                .flag("random_orientation", true, "seeded random orientations"),
            [tmpl](const core::Params& p, const core::ConfigNode& n, const Scenario& s) {
              return std::make_unique<BoxFill>(tmpl(p, s), p.integer("count"), vec3(p, "min"), vec3(p, "max"), vec3(p, "velocity"),
                                               p.flag("random_orientation"), n);
            });
    reg.add("mass_flow",
            core::Schema("mass_flow", "feeds particles continuously at a mass flow with a PSD (a belt's load)")
                .number("rate", "mass_flow", "t/h", std::nullopt, 0.0, 1e6, "mass flow")
                .node("psd", true, "map template -> mass fraction (normalised)")
                .number_list("min", "length", "m", true, -inf, inf, "inlet box, lower corner")
                .number_list("max", "length", "m", true, -inf, inf, "inlet box, upper corner")
                .number_list("velocity", "speed", "m/s", false, -inf, inf, "velocity of inserted particles")
                .flag("random_orientation", true, "seeded random orientations"),
            [](const core::Params& p, const core::ConfigNode&, const Scenario& s) {
              std::vector<int> tm;
              std::vector<double> fr;
              const core::ConfigNode psd = p.node("psd");
              psd.require_map("a map template -> mass fraction");
              for (const auto& [k, v] : psd.entries()) {
                const int t = s.template_index(k.scalar());
                if (t < 0) k.fail("a template defined under 'templates'", fmt::format("'{}'", k.scalar()));
                tm.push_back(t);
                fr.push_back(core::read_quantity(v, "fraction", ""));
                if (!(fr.back() >= 0.0)) v.fail("a mass fraction >= 0");
              }
              double sum = 0.0;
              for (double f : fr) sum += f;
              if (!(sum > 0.0)) psd.fail("at least one positive mass fraction");
              for (double& f : fr) f /= sum;
              return std::make_unique<MassFlowFeed>(tm, fr, p.number("rate"), vec3(p, "min"), vec3(p, "max"), vec3(p, "velocity"),
                                                    p.flag("random_orientation"));
            });
    return reg;
  }();
  return r;
}

// ------------------------------------------------------------------------------------------ schemas

const core::Schema& material_schema() {
  static const core::Schema s = core::Schema("material", "a bulk or wall material (Table 10.1)")
                                    .text("name", std::nullopt, "material name")
                                    .number("density", "density", "kg/m3", std::nullopt, 1.0, 1e5, "particle density")
                                    .number("shear_modulus", "pressure", "MPa", std::nullopt, 1e-6, 1e7, "shear modulus G")
                                    .number("poisson", "dimensionless", "", 0.25, -0.99, 0.5, "Poisson's ratio (0.5: incompressible, the belt and liner of Table 11.3)");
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
          .number("mass", "mass", "g", 0.0, 0.0, 1e9, "adjust the density to this mass (eq. 10.2; 0: off)");
  return s;
}
const core::Schema& contact_schema() {
  static const core::Schema s = core::Schema("contact_model", "the composed contact model")
                                    .node("elastic", false, "hooke (default) or hertz_mindlin")
                                    .node("damping", false, "restitution {calibration: exact|thesis}")
                                    .node("tangential", false, "coulomb_spring")
                                    .node("rolling", false, "cdt (default) or none");
  return s;
}
const core::Schema& output_schema() {
  static const core::Schema s = core::Schema("output", "results")
                                    .number("interval", "time", "s", 0.0, 0.0, 1e9, "snapshot interval (0: start and end only)")
                                    .flag("vtk", true, "also write ParaView VTK files");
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
          .integer("threads", 0, 0, 1024, "OpenMP threads of the narrow phase (0: all; results do not depend on it)")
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
  for (const auto& e : shapes().entries()) e.schema.print(out);
  out << "\nwall keys besides the type's: name, material, motion\n";
  for (const auto& e : wall_types().entries()) e.schema.print(out);
  motion_schema().print(out);
  for (const auto& e : factory_types().entries()) e.schema.print(out);
  psd_schema().print(out);
  output_schema().print(out);
  for (const auto& e : damping_laws().entries()) e.schema.print(out);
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
  s.seed = static_cast<std::uint32_t>(p.integer("seed"));
  s.max_overlap_fraction = p.number("max_overlap_fraction");
  s.threads = static_cast<int>(p.integer("threads"));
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
      s.materials.add(q.text("name"), q.number("density"), q.number("shear_modulus"), q.number("poisson"));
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
      s.materials.set_pair(material(pair.at(0)), material(pair.at(1)), q.number("restitution"), q.number("static_friction"),
                           q.number("rolling_friction"));
    }
  }
  // templates
  const core::ConfigNode tl = p.node("templates");
  tl.require_list("a list of particle templates");
  for (const auto& t : tl.elements()) {
    const core::Params q = core::read_params(t, template_schema());
    if (s.template_index(q.text("name")) >= 0) q.node("name").fail("a new template name", "'" + q.text("name") + "' again");
    const int mat = material(q.node("material"));
    const Shape shape = shapes().create(q.node("shape"), {}, s.file)->shape();
    double density = q.number("density");
    if (q.number("mass") > 0.0) density = ParticleTemplate::density_for_mass(shape, q.number("mass"));
    s.templates.push_back(ParticleTemplate::make(q.text("name"), mat, shape, density, s.materials));
  }
  // walls
  if (p.given("walls")) {
    const core::ConfigNode wl = p.node("walls");
    wl.require_list("a list of walls");
    for (const auto& w : wl.elements()) {
      Wall wall = wall_types().create(w, {"name", "material", "motion"}, s.file)->wall();
      wall.name = w.child("name").defined() ? w.child("name").scalar() : fmt::format("wall{}", s.walls.size());
      if (!w.child("material").defined()) w.fail("a 'material' key");
      wall.material = material(w.child("material"));
      const core::Params mp = core::read_params(w.child("motion"), motion_schema());
      const std::string type = mp.text("type");
      wall.motion.kind = type == "conveyor"      ? WallMotion::Kind::conveyor
                         : type == "translation" ? WallMotion::Kind::translation
                         : type == "rotation"    ? WallMotion::Kind::rotation
                         : type == "oscillation" ? WallMotion::Kind::oscillation
                         : type == "path"        ? WallMotion::Kind::path
                                                 : WallMotion::Kind::fixed;
      wall.motion.amplitude = vec3(mp, "amplitude");
      wall.motion.speed = mp.number("path_speed");
      if (type == "oscillation") wall.motion.omega = mp.number("frequency");  // Hz read as 2 pi rad/s
      if (mp.given("waypoints")) {
        const core::ConfigNode wp = mp.node("waypoints");
        wp.require_list("a list of [x, y, z] offsets in m");
        for (const auto& e : wp.elements()) {
          e.require_list("[x, y, z]");
          if (e.size() != 3) e.fail("three coordinates");
          wall.motion.waypoints.emplace_back(core::read_quantity(e.at(0), "length", "m"), core::read_quantity(e.at(1), "length", "m"),
                                             core::read_quantity(e.at(2), "length", "m"));
        }
      }
      if (type == "path" && wall.motion.waypoints.size() < 2) w.child("motion").fail("at least two waypoints for a path");
      wall.motion.velocity = vec3(mp, "velocity");
      wall.motion.axis_point = vec3(mp, "axis_point");
      wall.motion.axis = vec3(mp, "axis", Vec3::UnitZ()).normalized();
      wall.motion.omega = mp.number("speed");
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
    for (const auto& f : fl.elements()) s.factories.push_back(factory_types().create(f, {}, s));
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
  s.vtk = o.flag("vtk");
  // the time step against the contacts, with the location of the key
  try {
    System probe = s.build();
  } catch (const std::invalid_argument& e) {
    p.node("time_step").fail(e.what(), fmt::format("{:g} s", s.time_step));
  }
  return s;
}

System Scenario::build() const {
  System sys(materials, model);
  for (const auto& t : templates) sys.add_template(t);
  for (const auto& w : walls) sys.add_wall(w);
  sys.set_gravity(gravity);
  sys.set_max_overlap_fraction(max_overlap_fraction);
  sys.set_threads(threads > 0 ? threads : omp_get_max_threads());
  sys.set_time_step(time_step, max_speed);
  std::mt19937 rng(seed);
  for (const auto& f : factories) f->place(sys, rng);
  return sys;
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
  auto cls = [&](double size) {
    std::size_t k = 0;
    while (k < b.edges.size() && size > b.edges[k] * (1.0 + 1e-9)) ++k;
    return k;
  };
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
