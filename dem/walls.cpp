#include "dem/walls.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <stdexcept>

#include "core/schema.hpp"
#include "dem/mesh_check.hpp"
#include "dem/yaml_read.hpp"

namespace st::dem {

using yaml::inf;
using yaml::vec3;

TriMesh quad_mesh(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  TriMesh m;
  m.vertices = {a, b, c, d};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

void append_mesh(TriMesh& to, const TriMesh& m) {
  const int off = static_cast<int>(to.vertices.size());
  to.vertices.insert(to.vertices.end(), m.vertices.begin(), m.vertices.end());
  for (auto t : m.triangles) to.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
}

TriMesh plate_mesh(const Vec3& c, double length_x, double length_y) {
  if (!(length_x > 0.0 && length_y > 0.0)) throw std::invalid_argument("plate: positive lengths");
  const double a = 0.5 * length_x, b = 0.5 * length_y;
  return quad_mesh(c + Vec3(-a, -b, 0), c + Vec3(a, -b, 0), c + Vec3(a, b, 0), c + Vec3(-a, b, 0));
}

TriMesh container_mesh(const Vec3& lo, const Vec3& hi, bool open_top) {
  if (!((hi - lo).minCoeff() > 0.0)) throw std::invalid_argument("box: max above min in x, y and z");
  auto v = [&](int k) { return Vec3(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z()); };
  TriMesh m;
  append_mesh(m, quad_mesh(v(0), v(1), v(3), v(2)));  // floor, facing +z
  append_mesh(m, quad_mesh(v(0), v(4), v(5), v(1)));  // y = lo, facing +y
  append_mesh(m, quad_mesh(v(2), v(3), v(7), v(6)));  // y = hi, facing -y
  append_mesh(m, quad_mesh(v(0), v(2), v(6), v(4)));  // x = lo, facing +x
  append_mesh(m, quad_mesh(v(1), v(5), v(7), v(3)));  // x = hi, facing -x
  if (!open_top) append_mesh(m, quad_mesh(v(4), v(6), v(7), v(5)));  // lid, facing -z
  return m;
}

TriMesh cylinder_mesh(const Vec3& c, double diameter, double h, int n) {
  if (!(diameter > 0.0 && h > 0.0 && n >= 3)) throw std::invalid_argument("cylinder: positive diameter and height, 3 segments or more");
  const double r = 0.5 * diameter;
  TriMesh m;
  for (int k = 0; k < n; ++k) {
    const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
    const Vec3 p0 = c + Vec3(r * std::cos(a0), r * std::sin(a0), 0), p1 = c + Vec3(r * std::cos(a1), r * std::sin(a1), 0);
    append_mesh(m, quad_mesh(p0, p0 + Vec3(0, 0, h), p1 + Vec3(0, 0, h), p1));  // facing inwards
  }
  return m;
}

TriMesh trough_belt_mesh(const TroughBelt& b) {
  if (!(b.length > 0.0 && b.width > 0.0 && b.middle_share > 0.0 && b.middle_share <= 1.0))
    throw std::invalid_argument("trough belt: positive length and width, middle share in (0, 1]");
  const double m = 0.5 * b.width * b.middle_share, wing = 0.5 * b.width - m, l = b.length;
  const double dy = wing * std::cos(b.trough_angle), dz = wing * std::sin(b.trough_angle);
  TriMesh mesh;
  auto at = [&](double x, double y, double z) -> Vec3 { return b.start + Vec3(x, y, z); };
  append_mesh(mesh, quad_mesh(at(0, -m, 0), at(l, -m, 0), at(l, m, 0), at(0, m, 0)));
  append_mesh(mesh, quad_mesh(at(0, -m - dy, dz), at(l, -m - dy, dz), at(l, -m, 0), at(0, -m, 0)));
  append_mesh(mesh, quad_mesh(at(0, m, 0), at(l, m, 0), at(l, m + dy, dz), at(0, m + dy, dz)));
  return mesh;
}

TriMesh chute_baffle_mesh(const ChuteBaffle& c) {
  if (!(c.width > 0.0 && c.baffle_height > 0.0 && c.chute_length > 0.0))
    throw std::invalid_argument("chute_baffle: positive width, baffle height and chute length");
  const Vec3& b = c.baffle_bottom;
  const double w = 0.5 * c.width, h = c.baffle_height, l = c.chute_length, a = c.chute_angle;
  TriMesh mesh;
  append_mesh(mesh, quad_mesh(b + Vec3(0, -w, 0), b + Vec3(0, -w, h), b + Vec3(0, w, h), b + Vec3(0, w, 0)));  // faces -x
  const Vec3 e = b + Vec3(-l * std::cos(a), 0, -l * std::sin(a));
  append_mesh(mesh, quad_mesh(e + Vec3(0, -w, 0), b + Vec3(0, -w, 0), b + Vec3(0, w, 0), e + Vec3(0, w, 0)));  // faces up
  return mesh;
}

TriMesh blades_mesh(const Blades& b) {
  const double ri = 0.5 * b.inner_diameter, ro = 0.5 * b.outer_diameter, w = 0.5 * b.width;
  if (!(ri >= 0.0 && ro > ri && w > 0.0 && b.count >= 1 && b.segments >= 1))
    throw std::invalid_argument("blades: outer_diameter above inner_diameter, positive width, a blade and a segment at least");
  const int nb = b.count, ns = b.segments;
  TriMesh mesh;
  for (int k = 0; k < nb; ++k)
    for (int s = 0; s < ns; ++s) {
      auto pt = [&](int j, double y) -> Vec3 {
        const double f = static_cast<double>(j) / ns, r = ri + f * (ro - ri), phi = 2 * M_PI * k / nb + f * b.curvature;
        return b.centre + Vec3(r * std::cos(phi), y, r * std::sin(phi));
      };
      // both faces of the blade (particles hit either side)
      append_mesh(mesh, quad_mesh(pt(s, -w), pt(s + 1, -w), pt(s + 1, w), pt(s, w)));
      append_mesh(mesh, quad_mesh(pt(s, w), pt(s + 1, w), pt(s + 1, -w), pt(s, -w)));
    }
  return mesh;
}

TriMesh slab_mesh(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double front, double back) {
  const Vec3 n = ((c - a).cross(d - b));
  const double size = std::max((c - a).norm(), (d - b).norm());
  if (!(n.norm() > 1e-9 * size * size) || !(front + back > 0.0)) throw std::invalid_argument("a slab: a quadrilateral with an area and a thickness");
  const Vec3 u = n.normalized();
  const Vec3 q[4] = {a, b, c, d};
  for (int k = 0; k < 4; ++k) {
    if (std::abs(u.dot(q[k] - a)) > 1e-6 * size) throw std::invalid_argument("a slab: a planar quadrilateral");
    const Vec3 e = q[(k + 1) % 4] - q[k], f = q[(k + 2) % 4] - q[(k + 1) % 4];
    if (!(u.dot(e.cross(f)) > 0.0)) throw std::invalid_argument("a slab: a convex quadrilateral, corners counter-clockwise");
  }
  TriMesh m;
  for (int k = 0; k < 4; ++k) m.vertices.push_back(q[k] + front * u);
  for (int k = 0; k < 4; ++k) m.vertices.push_back(q[k] - back * u);
  m.triangles = {{0, 1, 2}, {0, 2, 3},   // front
                 {4, 6, 5}, {4, 7, 6}};  // back
  for (int k = 0; k < 4; ++k) {
    const int j = (k + 1) % 4;  // side k: front edge k-j, back edge below it
    m.triangles.push_back({k, k + 4, j + 4});
    m.triangles.push_back({k, j + 4, j});
  }
  return m;
}

std::vector<TriMesh> blades_solids(const Blades& b) {
  const double ri = 0.5 * b.inner_diameter, ro = 0.5 * b.outer_diameter, w = 0.5 * b.width;
  if (!(ri >= 0.0 && ro > ri && w > 0.0 && b.count >= 1 && b.segments >= 1 && b.thickness > 0.0))
    throw std::invalid_argument("blades: outer_diameter above inner_diameter, positive width and thickness, a blade and a segment at least");
  std::vector<TriMesh> out;
  for (int k = 0; k < b.count; ++k)
    for (int s = 0; s < b.segments; ++s) {
      auto pt = [&](int j, double y) -> Vec3 {
        const double f = static_cast<double>(j) / b.segments, r = ri + f * (ro - ri), phi = 2 * M_PI * k / b.count + f * b.curvature;
        return b.centre + Vec3(r * std::cos(phi), y, r * std::sin(phi));
      };
      out.push_back(slab_mesh(pt(s, -w), pt(s + 1, -w), pt(s + 1, w), pt(s, w), 0.5 * b.thickness, 0.5 * b.thickness));
    }
  return out;
}

WallMotion conveyor_motion(const Vec3& v) {
  WallMotion m;
  m.kind = WallMotion::Kind::conveyor;
  m.velocity = v;
  return m;
}

WallMotion translation_motion(const Vec3& v) {
  WallMotion m;
  m.kind = WallMotion::Kind::translation;
  m.velocity = v;
  return m;
}

WallMotion rotation_motion(const Vec3& axis_point, const Vec3& axis, double omega) {
  if (!(axis.norm() > 0.0)) throw std::invalid_argument("rotation: a non-zero axis");
  WallMotion m;
  m.kind = WallMotion::Kind::rotation;
  m.axis_point = axis_point;
  m.axis = axis.normalized();
  m.omega = omega;
  return m;
}

WallMotion oscillation_motion(const Vec3& amplitude, double omega) {
  WallMotion m;
  m.kind = WallMotion::Kind::oscillation;
  m.amplitude = amplitude;
  m.omega = omega;
  return m;
}

WallMotion path_motion(std::vector<Vec3> waypoints, double speed) {
  if (waypoints.size() < 2) throw std::invalid_argument("path: at least two waypoints");
  WallMotion m;
  m.kind = WallMotion::Kind::path;
  m.waypoints = std::move(waypoints);
  m.speed = speed;
  return m;
}

namespace {

class FixedWall final : public WallBuilder {
 public:
  explicit FixedWall(Wall w) : m_wall(std::move(w)) {}
  Wall wall() const override { return m_wall; }

 private:
  Wall m_wall;
};

/// A mesh wall from a builder, its std::invalid_argument located at the wall's YAML node.
template <class F>
std::unique_ptr<WallBuilder> mesh_from(const core::ConfigNode& where, F&& build) {
  try {
    return std::make_unique<FixedWall>(System::mesh_wall("", 0, build()));
  } catch (const std::invalid_argument& e) {
    where.fail(e.what());
  }
}

}  // namespace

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
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              const auto& s = p.number_list("size");
              if (s.size() != 2) p.node("size").fail("two lengths [x, y]");
              return mesh_from(n, [&] { return plate_mesh(vec3(p, "centre"), s[0], s[1]); });
            });
    reg.add("box",
            core::Schema("box", "the inside of an axis-aligned box (a container), optionally open at the top")
                .number_list("min", "length", "m", true, -inf, inf, "lower corner")
                .number_list("max", "length", "m", true, -inf, inf, "upper corner")
                .flag("open_top", true, "no lid"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              return mesh_from(n, [&] { return container_mesh(vec3(p, "min"), vec3(p, "max"), p.flag("open_top")); });
            });
    reg.add("cylinder",
            core::Schema("cylinder", "the inside of a vertical cylinder (the angle-of-repose tube, section 7.3)")
                .number_list("centre", "length", "m", false, -inf, inf, "centre of the bottom circle")
                .number("diameter", "length", "mm", std::nullopt, 1e-3, 1e6, "inner diameter")
                .number("height", "length", "mm", std::nullopt, 1e-3, 1e6, "height")
                .integer("segments", 48, 8, 4096, "facets around"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              return mesh_from(n, [&] {
                return cylinder_mesh(vec3(p, "centre"), p.number("diameter"), p.number("height"), static_cast<int>(p.integer("segments")));
              });
            });
    reg.add("trough_belt",
            core::Schema("trough_belt", "a three-roll troughed belt along x: flat middle and two inclined wings, facing up")
                .number_list("start", "length", "m", false, -inf, inf, "centre of the belt's tail end")
                .number("length", "length", "m", std::nullopt, 1e-3, 1e5, "belt length along +x")
                .number("width", "length", "mm", std::nullopt, 1.0, 1e5, "belt width (flat)")
                .number("trough_angle", "angle", "deg", 30.0, 0.0, 60.0, "wing inclination")
                .number("middle_share", "fraction", "", 0.38, 0.05, 1.0, "share of the width lying flat"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              return mesh_from(n, [&] {
                return trough_belt_mesh({vec3(p, "start"), p.number("length"), p.number("width"), p.number("trough_angle"),
                                         p.number("middle_share")});
              });
            });
    reg.add("chute_baffle",
            core::Schema("chute_baffle", "a transfer chute: a vertical baffle plate facing -x and a chute plate below it "
                                         "sloping down towards -x (Figure 7.3b)")
                .number_list("baffle_bottom", "length", "m", false, -inf, inf, "centre of the baffle's lower edge")
                .number("width", "length", "mm", std::nullopt, 1.0, 1e5, "width along y")
                .number("baffle_height", "length", "mm", std::nullopt, 1.0, 1e5, "baffle height")
                .number("chute_length", "length", "mm", std::nullopt, 1.0, 1e5, "chute plate length")
                .number("chute_angle", "angle", "deg", 45.0, 0.0, 89.0, "chute inclination below horizontal"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              return mesh_from(n, [&] {
                return chute_baffle_mesh({vec3(p, "baffle_bottom"), p.number("width"), p.number("baffle_height"),
                                          p.number("chute_length"), p.number("chute_angle")});
              });
            });
    reg.add("blades",
            core::Schema("blades", "a cross-flow turbine rotor about the y axis: curved blades between two radii (chapter 12)")
                .number_list("centre", "length", "m", false, -inf, inf, "centre of the rotor axis (axis along y)")
                .integer("count", 8, 1, 256, "number of blades")
                .number("inner_diameter", "length", "mm", std::nullopt, 1.0, 1e5, "inner blade diameter")
                .number("outer_diameter", "length", "mm", std::nullopt, 1.0, 1e5, "outer blade diameter")
                .number("width", "length", "mm", std::nullopt, 1.0, 1e5, "rotor width along y")
                .number("curvature", "angle", "deg", 30.0, -90.0, 90.0, "angle the blade turns from inner to outer edge")
                .integer("segments", 4, 1, 64, "flat segments per blade")
                .number("thickness", "length", "mm", 0.0, 0.0, 1e3,
                        "blade thickness: convex solids with exact tips; 0: two-sided surfaces (a tip sweeping into a "
                        "particle meets it with a jump in depth)"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              if (!(p.number("outer_diameter") > p.number("inner_diameter"))) n.fail("outer_diameter above inner_diameter");
              const Blades b{vec3(p, "centre"),      static_cast<int>(p.integer("count")),    p.number("inner_diameter"),
                             p.number("outer_diameter"), p.number("width"), p.number("curvature"),
                             static_cast<int>(p.integer("segments")), p.number("thickness")};
              if (b.thickness > 0.0) {
                try {
                  return std::unique_ptr<WallBuilder>(std::make_unique<FixedWall>(System::solid_wall("", 0, blades_solids(b))));
                } catch (const std::invalid_argument& e) {
                  n.fail(e.what());
                }
              }
              return mesh_from(n, [&] { return blades_mesh(b); });
            });
    reg.add("quads",
            core::Schema("quads", "any wall from quadrilaterals, each four corners counter-clockwise seen from the particles")
                .node("quads", true, "list of [[x,y,z], [x,y,z], [x,y,z], [x,y,z]] in m")
                .number("thickness", "length", "mm", 0.0, 0.0, 1e4,
                        "each quadrilateral a convex plate this thick behind its face (exact rims and edges); 0: one-sided "
                        "surfaces"),
            [](const core::Params& p, const core::ConfigNode&, const std::string&) {
              const double thickness = p.number("thickness");
              std::vector<TriMesh> solids;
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
                if (thickness > 0.0) {
                  try {
                    solids.push_back(slab_mesh(c[0], c[1], c[2], c[3], 0.0, thickness));
                  } catch (const std::invalid_argument& e) {
                    q.fail(e.what() + 8);  // past "a slab: "
                  }
                } else {
                  append_mesh(mesh, quad_mesh(c[0], c[1], c[2], c[3]));
                }
              }
              if (thickness > 0.0) return std::make_unique<FixedWall>(System::solid_wall("", 0, solids));
              return std::make_unique<FixedWall>(System::mesh_wall("", 0, mesh));
            });
    reg.add("stl",
            core::Schema("stl", "a triangle mesh from an STL file; triangles face the particles. Checked on load (CGAL): "
                                "degenerate, duplicate, non-manifold, misoriented and intersecting triangles, holes if closed")
                .text("file", std::nullopt, "STL file (path relative to the scenario)")
                .number("scale", "dimensionless", "", 1e-3, 1e-9, 1e9, "file unit in m (1e-3: the file is in mm)")
                .flag("flip_normals", false, "turn every triangle around")
                .choice("defects", {"stop", "repair"}, "stop",
                        "a defective mesh stops the run, or is repaired (degenerate and duplicate triangles removed, "
                        "orientation made consistent); intersections and non-manifold edges always stop")
                .flag("closed", false, "the mesh encloses a volume: holes are defects too"),
            [](const core::Params& p, const core::ConfigNode&, const std::string& base) {
              const std::string path = core::resolve_path(base, p.text("file"));
              TriMesh m;
              try {
                m = read_stl_soup(path, p.number("scale"));
              } catch (const std::exception& e) {
                p.node("file").fail(std::string("a readable STL file (") + e.what() + ")");
              }
              const bool closed = p.flag("closed");
              const MeshCheck check = check_mesh(m);
              if (!check.ok(closed)) {
                std::string d = check.describe(closed);
                if (!d.empty() && d.back() == '\n') d.pop_back();
                for (std::size_t at = d.find('\n'); at != std::string::npos; at = d.find('\n', at)) d.replace(at, 1, "; ");
                if (p.text("defects") == "stop")
                  p.node("file").fail("a wall mesh without defects (or 'defects: repair')", "'" + path + "': " + d);
                try {
                  MeshRepair r = repair_mesh(m);
                  if (closed && check.holes > 0) throw std::invalid_argument(d);
                  const core::Location at = p.node("file").location();
                  for (const auto& a : r.actions) std::cerr << fmt::format("{}: note: wall mesh '{}': {}\n", at.str(), path, a);
                  m = std::move(r.mesh);
                } catch (const std::invalid_argument& e) {
                  p.node("file").fail("a wall mesh the repair can fix", "'" + path + "': " + e.what());
                }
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

WallMotion read_motion(const core::ConfigNode& node) {
  const core::Params mp = core::read_params(node, motion_schema());
  const std::string type = mp.text("type");
  // each type reads its own keys; a key of another type is refused, not silently ignored
  static const std::vector<std::pair<std::string, std::vector<std::string>>> keys_of = {
      {"fixed", {}},
      {"conveyor", {"velocity"}},
      {"translation", {"velocity", "axis_point"}},
      {"rotation", {"axis_point", "axis", "speed"}},
      {"oscillation", {"amplitude", "frequency", "axis_point"}},
      {"path", {"waypoints", "path_speed", "axis_point"}}};
  for (const auto& [t, own] : keys_of)
    if (t == type)
      for (const std::string key : {"velocity", "axis_point", "axis", "speed", "amplitude", "frequency", "waypoints", "path_speed"})
        if (mp.given(key) && std::find(own.begin(), own.end(), key) == own.end())
          mp.node(key).fail(fmt::format("a key of a '{}' motion ({})", type, own.empty() ? std::string("none") : fmt::format("{}", fmt::join(own, ", "))),
                            "'" + key + "'");
  WallMotion m;
  if (type == "conveyor") m = conveyor_motion(vec3(mp, "velocity"));
  if (type == "translation") {
    m = translation_motion(vec3(mp, "velocity"));
    m.axis_point = vec3(mp, "axis_point");
  }
  if (type == "rotation") {
    const Vec3 axis = vec3(mp, "axis", Vec3::UnitZ());
    if (!(axis.norm() > 1e-12)) mp.node("axis").fail("a non-zero axis");
    m = rotation_motion(vec3(mp, "axis_point"), axis, mp.number("speed"));
  }
  if (type == "oscillation") {
    m = oscillation_motion(vec3(mp, "amplitude"), mp.number("frequency"));  // Hz read as 2 pi rad/s
    m.axis_point = vec3(mp, "axis_point");
  }
  if (type == "path") {
    std::vector<Vec3> wps;
    if (mp.given("waypoints")) {
      const core::ConfigNode wp = mp.node("waypoints");
      wp.require_list("a list of [x, y, z] offsets in m");
      for (const auto& e : wp.elements()) {
        e.require_list("[x, y, z]");
        if (e.size() != 3) e.fail("three coordinates");
        wps.emplace_back(core::read_quantity(e.at(0), "length", "m"), core::read_quantity(e.at(1), "length", "m"),
                         core::read_quantity(e.at(2), "length", "m"));
      }
    }
    if (wps.size() < 2) node.fail("at least two waypoints for a path");
    m = path_motion(std::move(wps), mp.number("path_speed"));
    m.axis_point = vec3(mp, "axis_point");
  }
  return m;
}

}  // namespace st::dem
