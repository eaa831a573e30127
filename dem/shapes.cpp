#include "dem/shapes.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "core/schema.hpp"
#include "dem/geometry.hpp"
#include "dem/shape_library.hpp"
#include "dem/shape_prep.hpp"

namespace st::dem {

Shape sphere_shape(double diameter) {
  if (!(diameter > 0.0)) throw std::invalid_argument("sphere: a positive diameter");
  Shape s;
  s.sphere_radius = 0.5 * diameter;
  return s;
}

Shape polyhedron_shape(const TriMesh& mesh) {
  Shape s;
  s.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(mesh));
  return s;
}

Shape uv_sphere_shape(double diameter, int n_phi, int n_theta) {
  return polyhedron_shape(uv_sphere(diameter, n_phi, n_theta));
}

Shape ellipsoid_shape(double d_min, double d_med, double d_max, int n_phi, int n_theta) {
  if (!(d_min > 0.0 && d_min <= d_med && d_med <= d_max)) throw std::invalid_argument("ellipsoid: 0 < d_min <= d_med <= d_max");
  return polyhedron_shape(ellipsoid(d_min, d_med, d_max, n_phi, n_theta));
}

Shape box_shape(double a, double b, double c) {
  if (!(a > 0.0 && b > 0.0 && c > 0.0)) throw std::invalid_argument("box: positive edge lengths");
  return polyhedron_shape(box(a, b, c));
}

TriMesh convex_mesh_from_file(const TriMesh& m) {
  const double volume = mass_properties(m).volume;
  TriMesh hull = convex_hull(m.vertices);
  const double hull_volume = mass_properties(hull).volume;
  // an STL stores single precision: its coplanar triangles tilt by 1e-7 and the hull absorbs that; a dent,
  // a hole or an inverted triangle changes the volume by far more
  if (!(volume > 0.0) || std::abs(hull_volume / volume - 1.0) > 1e-5)
    throw std::invalid_argument(fmt::format("polyhedron mesh is not convex: its convex hull has {:.6g} times its volume", hull_volume / volume));
  return hull;
}

Shape stl_shape(const std::string& path, double scale) { return polyhedron_shape(convex_mesh_from_file(read_stl(path, scale))); }

namespace {

class FixedShape final : public ShapeGenerator {
 public:
  explicit FixedShape(Shape s) : m_shape(std::move(s)) {}
  Shape shape() const override { return m_shape; }

 private:
  Shape m_shape;
};

/// Runs a builder and turns its std::invalid_argument into an error at the shape's YAML node.
template <class F>
std::unique_ptr<ShapeGenerator> located(const core::ConfigNode& where, F&& build) {
  try {
    return std::make_unique<FixedShape>(build());
  } catch (const std::invalid_argument& e) {
    where.fail(std::string("a closed convex shape (") + e.what() + ")", "a shape that is not");
  }
}

}  // namespace

const ShapeRegistry& shape_types() {
  static const ShapeRegistry r = [] {
    ShapeRegistry reg("particle shape", "type");
    reg.add("sphere", core::Schema("sphere", "a sphere").number("diameter", "length", "mm", std::nullopt, 1e-3, 1e4, "diameter"),
            [](const core::Params& p, const core::ConfigNode&, const std::string&) {
              return std::make_unique<FixedShape>(sphere_shape(p.number("diameter")));
            });
    reg.add("uv_sphere",
            core::Schema("uv_sphere", "polyhedral sphere of the thesis (ParaView Sphere, section 10.1)")
                .number("diameter", "length", "mm", std::nullopt, 1e-3, 1e4, "diameter of the vertices' sphere")
                .integer("n_phi", 18, 3, 400, "segments around the axis")
                .integer("n_theta", 18, 2, 400, "rings from pole to pole"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              return located(n, [&] {
                return uv_sphere_shape(p.number("diameter"), static_cast<int>(p.integer("n_phi")), static_cast<int>(p.integer("n_theta")));
              });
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
              return located(n, [&] {
                return ellipsoid_shape(p.number("d_min"), p.number("d_med"), p.number("d_max"), static_cast<int>(p.integer("n_phi")),
                                       static_cast<int>(p.integer("n_theta")));
              });
            });
    reg.add("box",
            core::Schema("box", "a cuboid").number_list("size", "length", "mm", true, 1e-3, 1e4, "edge lengths [a, b, c]"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              const auto& s = p.number_list("size");
              if (s.size() != 3) p.node("size").fail("three edge lengths");
              return located(n, [&] { return box_shape(s[0], s[1], s[2]); });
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
              return located(n, [&] { return polyhedron_shape(convex_mesh_from_file(m)); });
            });
    reg.add("scan",
            core::Schema("scan", "a convex polyhedron prepared from a scan (.stl .ply .off .obj .xyz) at load, as 'sintertwin shape' "
                                 "does: exact hull (CGAL), simplified to at most 'faces' triangles")
                .text("file", std::nullopt, "scan file (path relative to the scenario)")
                .number("scale", "dimensionless", "", 1e-3, 1e-9, 1e9, "file unit in m (1e-3: the file is in mm)")
                .integer("faces", 200, 0, 100000, "largest number of triangles (0: the hull's own)")
                .number("volume_tolerance", "dimensionless", "", 0.03, 0.0, 1.0, "largest relative volume change the simplification may make"),
            [](const core::Params& p, const core::ConfigNode&, const std::string& base) {
              std::vector<Vec3> pts;
              try {
                pts = read_scan_points(core::resolve_path(base, p.text("file")), p.number("scale"));
              } catch (const std::exception& e) {
                p.node("file").fail(std::string("a readable scan (") + e.what() + ")");
              }
              ConvexShapeOptions opt;
              opt.max_faces = static_cast<int>(p.integer("faces"));
              opt.volume_tolerance = p.number("volume_tolerance");
              if (opt.max_faces > 0 && opt.max_faces < 4) p.node("faces").fail("0 or at least 4 triangles");
              try {
                return std::unique_ptr<ShapeGenerator>(std::make_unique<FixedShape>(polyhedron_shape(make_convex_shape(pts, opt).mesh)));
              } catch (const std::invalid_argument& e) {
                p.node("file").fail("a scan whose points enclose a solid", e.what());
              }
            });
    std::vector<std::string> classes;
    for (const auto& c : table_5_1()) classes.push_back(c.name);
    reg.add("sinter_fragment",
            core::Schema("sinter_fragment", "body 'member' of a library of sinter-like fragments of a size class, whose mean dimensions "
                                            "are Table 5.1's ('sintertwin shape-library' writes the same bodies as STL)")
                .choice("size_class", classes, std::nullopt, "size fraction of Table 5.1 [mm]")
                .integer("member", std::nullopt, 1, 10000, "which body of the library (1 .. count)")
                .integer("count", 25, 1, 10000, "bodies in the library (the thesis scanned 25 per class)")
                .integer("seed", 1, 0, 4294967295L, "seed of the library's dimensions and bodies")
                .integer("faces", 200, 4, 100000, "largest number of triangles of a body")
                .integer("cuts", 16, 0, 1000, "fracture planes cutting each body's ellipsoid")
                .number("cut_depth", "dimensionless", "", 0.5, 0.0, 0.95, "largest depth of a cut, a fraction of the ellipsoid's extent"),
            [](const core::Params& p, const core::ConfigNode& n, const std::string&) {
              ShapeLibraryOptions o;
              o.count = static_cast<int>(p.integer("count"));
              o.seed = static_cast<unsigned>(p.integer("seed"));
              o.fragment.faces = static_cast<int>(p.integer("faces"));
              o.fragment.cuts = static_cast<int>(p.integer("cuts"));
              o.fragment.cut_depth = p.number("cut_depth");
              const long member = p.integer("member");
              if (member > o.count) p.node("member").fail(fmt::format("a member from 1 to count = {}", o.count), std::to_string(member));
              const SizeClassDimensions& c = table_5_1_class(p.text("size_class"));
              return located(n, [&] { return polyhedron_shape(library_shape(c, o, static_cast<int>(member - 1)).mesh); });
            });
    return reg;
  }();
  return r;
}

}  // namespace st::dem
