/// `sintertwin shape`: a particle template from a scan (convex hull, simplification, mass properties), and
/// `sintertwin shape-library`: a library of sinter-like fragments per size class of Table 5.1, and
/// `sintertwin check-mesh`: the defects of a wall mesh, optionally repaired.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/commands.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/units.hpp"
#include "dem/geometry.hpp"
#include "dem/mesh_check.hpp"
#include "dem/shape_library.hpp"
#include "dem/shape_prep.hpp"

namespace st::app {

namespace {

/// Bad input data (a missing file, a degenerate scan, a defective mesh) is a configuration error: exit 2.
[[noreturn]] void input_error(const std::string& file, const std::string& expected, const std::string& found) {
  throw core::ConfigError(core::Location{file, 0, 0}, "", expected, found);
}

/// The mesh in the file's unit (the template's `scale` key reads it back).
dem::TriMesh in_file_unit(dem::TriMesh m, double scale) {
  for (auto& v : m.vertices) v /= scale;
  return m;
}

}  // namespace

void add_shape(CLI::App& app, std::function<int()>& action) {
  struct Options {
    std::string scan, out;
    int faces = 0;
    double scale = 1e-3, volume_tolerance = 0.03, density = 0.0;
    bool quiet = false, closed = false;
    std::string repair_out;
  };
  auto o = std::make_shared<Options>();
  auto* s = app.add_subcommand("shape", "a convex particle template from a scan (.stl .ply .off .obj .xyz): exact hull (CGAL), "
                                        "simplified to a face budget, mass properties in the principal frame");
  s->add_option("scan", o->scan, "scan file: points or a mesh")->required();
  s->add_option("--out", o->out, "STL to write, in the scan's unit (a template names it: {type: stl, file: ..., scale: ...})")->required();
  s->add_option("--faces", o->faces, "largest number of triangles (default: the hull's own)")->check(CLI::Range(4, 1000000));
  s->add_option("--scale", o->scale, "scan unit in m (default 1e-3: millimetres)")->check(CLI::PositiveNumber);
  s->add_option("--volume-tolerance", o->volume_tolerance, "largest relative volume change of the simplification (default 0.03)")
      ->check(CLI::Range(0.0, 1.0));
  s->add_option("--density", o->density, "particle density in kg/m3: also print mass and inertia")->check(CLI::PositiveNumber);
  s->add_flag("--quiet", o->quiet, "print nothing on success");
  s->callback([&action, o]() {
    action = [o]() {
      std::vector<dem::Vec3> pts;
      try {
        pts = dem::read_scan_points(o->scan, o->scale);
      } catch (const std::invalid_argument& e) {
        input_error(o->scan, "a readable scan (.stl, .ply, .off, .obj or .xyz)", e.what());
      }
      dem::ConvexShapeOptions opt;
      opt.max_faces = o->faces;
      opt.volume_tolerance = o->volume_tolerance;
      dem::ConvexShape shape;
      try {
        shape = dem::make_convex_shape(pts, opt);
      } catch (const std::invalid_argument& e) {
        input_error(o->scan, "points that enclose a solid", e.what());
      }
      const dem::PrincipalFrame f = dem::principal_frame(shape.mesh);
      dem::write_stl(o->out, in_file_unit(shape.mesh, o->scale));
      if (o->quiet) return 0;
      const auto& r = shape.report;
      const double mm = 1e3;
      std::cout << fmt::format("{}: {} points; exact convex hull {} vertices, {} triangles, {:.6g} cm3\n", o->scan, r.input_points,
                               r.hull_vertices, r.hull_faces, r.hull_volume * 1e6);
      if (r.simplified)
        std::cout << fmt::format("simplified to {} triangles: volume {:+.3f} %, largest vertex deviation {:.3g} mm\n",
                                 shape.mesh.triangles.size(), 100 * r.volume_change, r.max_deviation * mm);
      std::cout << fmt::format("volume {:.6g} cm3, equivalent diameter {:.3f} mm, surface {:.5g} cm2, sphericity {:.3f}\n", f.volume * 1e6,
                               f.equivalent_diameter * mm, f.surface_area * 1e4, f.sphericity);
      std::cout << fmt::format("principal extents d_min {:.3f}, d_med {:.3f}, d_max {:.3f} mm (Table 5.1: d_min/d_max {:.3f}, "
                               "d_med/d_max {:.3f})\n",
                               f.sorted_extents(0) * mm, f.sorted_extents(1) * mm, f.sorted_extents(2) * mm,
                               f.sorted_extents(0) / f.sorted_extents(2), f.sorted_extents(1) / f.sorted_extents(2));
      std::cout << fmt::format("centroid [{:.4f}, {:.4f}, {:.4f}] mm\n", f.centroid(0) * mm, f.centroid(1) * mm, f.centroid(2) * mm);
      for (int k = 0; k < 3; ++k)
        std::cout << fmt::format("axis {} [{:+.4f}, {:+.4f}, {:+.4f}]  extent {:.3f} mm, moment {:.5g} m5 (density 1){}\n", k + 1,
                                 f.axes(0, k), f.axes(1, k), f.axes(2, k), f.extents(k) * mm, f.moments(k),
                                 o->density > 0 ? fmt::format(", {:.5g} kg m2", f.moments(k) * o->density) : std::string());
      if (o->density > 0) std::cout << fmt::format("mass {:.5g} g at {:g} kg/m3\n", f.volume * o->density * 1e3, o->density);
      std::cout << fmt::format("Written {} (unit {:g} m): template shape {{type: stl, file: {}, scale: {:g}}}\n", o->out, o->scale, o->out,
                               o->scale);
      return 0;
    };
  });

  struct LibraryCommand {
    std::string size_class, out, material = "sinter", density;
    dem::ShapeLibraryOptions library;
    bool quiet = false;
  };
  auto l = std::make_shared<LibraryCommand>();
  std::vector<std::string> class_names;
  for (const auto& c : dem::table_5_1()) class_names.push_back(c.name);
  auto* lib = app.add_subcommand("shape-library", "a library of sinter-like convex fragments of a size class whose mean principal "
                                                  "dimensions are Table 5.1's (the thesis's 25 scans per class are not available): "
                                                  "STL files and the templates that name them");
  lib->add_option("--class", l->size_class, "size fraction of Table 5.1 [mm]")->required()->check(CLI::IsMember(class_names));
  lib->add_option("--out", l->out, "directory to write CLASS_NN.stl (mm) and templates.yaml into")->required();
  lib->add_option("--count", l->library.count, "bodies (default 25, as scanned per class)")->check(CLI::Range(1, 10000));
  lib->add_option("--seed", l->library.seed, "seed of the dimensions and the bodies (default 1)");
  lib->add_option("--faces", l->library.fragment.faces, "largest number of triangles of a body (default 200)")->check(CLI::Range(4, 100000));
  lib->add_option("--cuts", l->library.fragment.cuts, "fracture planes cutting each body's ellipsoid (default 16)")->check(CLI::Range(0, 1000));
  lib->add_option("--cut-depth", l->library.fragment.cut_depth, "largest depth of a cut, a fraction of the ellipsoid's extent (default 0.5)")
      ->check(CLI::Range(0.0, 0.95));
  lib->add_option("--size-scatter", l->library.size_scatter,
                  "coefficient of variation of the size (default: a size uniform over the sieve interval)")
      ->check(CLI::Range(0.0, 0.9));
  lib->add_option("--aspect-scatter", l->library.aspect_scatter, "coefficient of variation of d_med/d_min and d_max/d_med (default 0.06)")
      ->check(CLI::Range(0.0, 0.5));
  lib->add_option("--material", l->material, "material the templates name (default sinter)");
  lib->add_option("--density", l->density, "particle density the templates carry, e.g. '1470 kg/m3' (default: the material's)");
  lib->add_flag("--quiet", l->quiet, "print nothing on success");
  lib->callback([&action, l]() {
    action = [l]() {
      const dem::SizeClassDimensions& c = dem::table_5_1_class(l->size_class);
      std::string density;
      if (!l->density.empty()) {
        double rho = 0.0;
        try {
          rho = core::parse_quantity(l->density, "density", "kg/m3");
        } catch (const core::UnitError& e) {
          throw core::ConfigError(core::Location{"--density", 0, 0}, "", "a density such as '1470 kg/m3'", e.what());
        }
        if (!(rho > 0.0)) throw core::ConfigError(core::Location{"--density", 0, 0}, "", "a positive density", l->density);
        density = fmt::format(", density: {:g} kg/m3", rho);
      }
      std::vector<dem::LibraryShape> bodies;
      try {
        bodies = dem::shape_library(c, l->library);
      } catch (const std::invalid_argument& e) {
        throw core::ConfigError(core::Location{"shape-library", 0, 0}, "", "options that give a library", e.what());
      }
      const int width = l->library.count >= 100 ? 3 : 2;
      auto name = [&](std::size_t k) { return fmt::format("{}_{:0{}d}", c.name, k + 1, width); };
      double total_volume = 0.0;
      for (const auto& b : bodies) total_volume += b.frame.volume;
      std::vector<std::pair<std::string, std::function<void(std::ostream&)>>> files;
      for (std::size_t k = 0; k < bodies.size(); ++k)
        files.emplace_back(l->out + "/" + name(k) + ".stl",
                           [&bodies, k](std::ostream& o) { dem::write_stl(o, in_file_unit(bodies[k].mesh, 1e-3)); });
      files.emplace_back(l->out + "/templates.yaml", [&](std::ostream& o) {
        o << fmt::format("# {} sinter-like fragments of the {} mm class (sintertwin shape-library --class {} --count {} --seed {} "
                         "--faces {} --cuts {} --cut-depth {:g}).\n",
                         bodies.size(), c.name, c.name, l->library.count, l->library.seed, l->library.fragment.faces,
                         l->library.fragment.cuts, l->library.fragment.cut_depth);
        o << fmt::format("# Mean principal dimensions equal Table 5.1's: d_min {:.1f}, d_med {:.1f}, d_max {:.1f} mm. The same bodies "
                         "without the files:\n#   shape: {{type: sinter_fragment, size_class: {}, member: N}}\n",
                         c.mean_extents(0) * 1e3, c.mean_extents(1) * 1e3, c.mean_extents(2) * 1e3, c.name);
        o << "templates:\n";
        for (std::size_t k = 0; k < bodies.size(); ++k)
          o << fmt::format("  - {{name: {}, material: {}, shape: {{type: stl, file: {}.stl, scale: 1e-3}}{}}}\n", name(k), l->material,
                           name(k), density);
        o << "# mass fractions of a feed with equally many of each body (a factory's psd):\npsd: {";
        for (std::size_t k = 0; k < bodies.size(); ++k)
          o << fmt::format("{}{}: {:.6f}", k ? ", " : "", name(k), bodies[k].frame.volume / total_volume);
        o << "}\n";
      });
      core::write_files_atomically(files);
      if (l->quiet) return 0;
      const double mm = 1e3;
      std::cout << fmt::format("{} mm: {} bodies, at most {} triangles, {} cuts of depth up to {:g}, seed {}\n", c.name, bodies.size(),
                               l->library.fragment.faces, l->library.fragment.cuts, l->library.fragment.cut_depth, l->library.seed);
      std::cout << "body        d_min   d_med   d_max [mm]  volume [cm3]  d_eq [mm]  sphericity  triangles\n";
      dem::Vec3 mean = dem::Vec3::Zero();
      double sphericity = 0.0, ratio = 0.0;
      for (std::size_t k = 0; k < bodies.size(); ++k) {
        const auto& f = bodies[k].frame;
        mean += f.sorted_extents;
        sphericity += f.sphericity;
        ratio += f.sorted_extents(1) / f.sorted_extents(0);
        std::cout << fmt::format("{:<10} {:7.2f} {:7.2f} {:7.2f}  {:12.3f}  {:9.2f}  {:10.3f}  {:9}\n", name(k), f.sorted_extents(0) * mm,
                                 f.sorted_extents(1) * mm, f.sorted_extents(2) * mm, f.volume * 1e6, f.equivalent_diameter * mm,
                                 f.sphericity, bodies[k].mesh.triangles.size());
      }
      const double n = static_cast<double>(bodies.size());
      mean /= n;
      std::cout << fmt::format("mean       {:7.2f} {:7.2f} {:7.2f}  {:12.3f}  {:>9}  {:10.3f}\n", mean(0) * mm, mean(1) * mm, mean(2) * mm,
                               total_volume / n * 1e6, "", sphericity / n);
      std::cout << fmt::format("Table 5.1  {:7.2f} {:7.2f} {:7.2f}   (its last column, {:.2f}, is d_med/d_min of the means; the library's "
                               "mean d_med/d_min {:.3f})\n",
                               c.mean_extents(0) * mm, c.mean_extents(1) * mm, c.mean_extents(2) * mm, c.mean_extents(1) / c.mean_extents(0),
                               ratio / n);
      std::cout << fmt::format("Written {} STL files (mm) and {}/templates.yaml\n", bodies.size(), l->out);
      return 0;
    };
  });

  auto* c = app.add_subcommand("check-mesh", "the defects of a wall mesh (STL): degenerate, duplicate, non-manifold, misoriented, "
                                             "intersecting triangles and holes, each located; optionally repaired");
  c->add_option("mesh", o->scan, "STL file")->required();
  c->add_option("--scale", o->scale, "file unit in m (default 1e-3: millimetres)")->check(CLI::PositiveNumber);
  c->add_flag("--closed", o->closed, "the mesh should be closed: holes are defects too");
  c->add_option("--repair", o->repair_out, "write the repaired mesh here (degenerate and duplicate triangles removed, orientation "
                                           "made consistent)");
  c->add_flag("--quiet", o->quiet, "print nothing on success");
  c->callback([&action, o]() {
    action = [o]() {
      dem::TriMesh soup;
      try {
        soup = dem::read_stl_soup(o->scan, o->scale);
      } catch (const std::exception& e) {
        input_error(o->scan, "a readable STL file", e.what());
      }
      const dem::MeshCheck m = dem::check_mesh(soup);
      if (!o->quiet)
        std::cout << fmt::format("{}: {} triangles, {} vertices, {} border edges in {} loop(s){}\n", o->scan, m.triangles, soup.vertices.size(),
                                 m.border_edges, m.holes, m.holes == 0 ? " (closed)" : " (open)");
      if (!o->repair_out.empty()) {
        dem::MeshRepair r;
        try {
          r = dem::repair_mesh(soup);
        } catch (const std::invalid_argument& e) {
          input_error(o->scan, "a mesh the repair can fix", e.what());
        }
        if (o->closed && m.holes > 0) input_error(o->scan, "a closed mesh", m.describe(true));
        dem::write_stl(o->repair_out, in_file_unit(r.mesh, o->scale));
        if (!o->quiet) {
          for (const auto& a : r.actions) std::cout << "repaired: " << a << "\n";
          std::cout << "Written " << o->repair_out << " (" << r.mesh.triangles.size() << " triangles)\n";
        }
        return 0;
      }
      if (!m.ok(o->closed)) {
        std::string d = m.describe(o->closed);
        if (!d.empty() && d.back() == '\n') d.pop_back();
        std::string indented;
        for (char ch : d) indented += ch == '\n' ? std::string("\n  ") : std::string(1, ch);
        input_error(o->scan, "a wall mesh without defects (or --repair OUT.stl)", "\n  " + indented);
      }
      if (!o->quiet) std::cout << "no defects\n";
      return 0;
    };
  });
}

}  // namespace st::app
