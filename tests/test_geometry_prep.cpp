// Geometry preparation with CGAL (issue 12, part 3): hulls of scans, their simplification, degenerate
// point sets, and wall meshes whose defects are located by triangle index and repaired on request.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "core/config.hpp"
#include "dem/geometry.hpp"
#include "dem/mesh_check.hpp"
#include "dem/scenario.hpp"
#include "dem/shape_library.hpp"
#include "dem/shape_prep.hpp"
#include "dem/shapes.hpp"
#include "test_util.hpp"

using namespace st::dem;

namespace {

std::vector<Vec3> cube_grid(int n, double edge) {
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) p.emplace_back(Vec3(i, j, k) * edge / (n - 1));
  return p;
}

std::vector<Vec3> sphere_points(int n, double radius, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> p;
  for (int k = 0; k < n; ++k) p.push_back(radius * Vec3(g(rng), g(rng), g(rng)).normalized());
  return p;
}

/// Largest n . p - d over the faces of a convex mesh: <= 0 when p is inside or on it [m].
double outside_by(const TriMesh& m, const Vec3& p) {
  double s = -1e300;
  for (const auto& t : m.triangles) {
    const Vec3& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Vec3 n = (m.vertices[static_cast<std::size_t>(t[1])] - a).cross(m.vertices[static_cast<std::size_t>(t[2])] - a).normalized();
    s = std::max(s, n.dot(p - a));
  }
  return s;
}

std::string what_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST(ConvexShape, HullOfAGridOnACubeHasTwelveTriangles) {
  // main's own hull kept every coplanar grid point: 698 triangles for 11 x 11 x 11 points
  const TriMesh h = convex_hull(cube_grid(11, 0.04));
  EXPECT_EQ(h.vertices.size(), 8u);
  EXPECT_EQ(h.triangles.size(), 12u);
  EXPECT_NEAR(mass_properties(h).volume, 0.04 * 0.04 * 0.04, 1e-18);
  EXPECT_NO_THROW(ConvexPolyhedron::from_mesh(h));
}

TEST(ConvexShape, HullOfManyPointsOnASphereContainsThemAll) {
  const std::vector<Vec3> p = sphere_points(20000, 0.02, 3);
  const TriMesh h = convex_hull(p);
  EXPECT_EQ(h.vertices.size(), 20000u);          // every point is extreme
  EXPECT_EQ(h.triangles.size(), 2u * 20000 - 4);  // Euler for a triangulated sphere
  for (std::size_t i = 0; i < p.size(); i += 97) EXPECT_LE(outside_by(h, p[i]), 1e-15);
  EXPECT_NO_THROW(ConvexPolyhedron::from_mesh(h));
}

TEST(ConvexShape, DegeneratePointSetsAreRefusedWithTheReason) {
  // a slab 1e-9 thick (main's hull did not return in 200 s), collinear, coplanar, too few, not finite
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> slab;
  for (int k = 0; k < 2000; ++k) slab.emplace_back(u(rng), u(rng), 1e-9 * u(rng));
  EXPECT_NE(what_of([&] { make_convex_shape(slab); }).find("flat"), std::string::npos);
  std::vector<Vec3> line;
  for (int k = 0; k < 10; ++k) line.emplace_back(1e-3 * k, 2e-3 * k, 3e-3 * k);  // rounded: not exactly collinear
  EXPECT_NE(what_of([&] { make_convex_shape(line); }).find("collinear"), std::string::npos);
  std::vector<Vec3> plane;
  for (int k = 0; k < 50; ++k) plane.emplace_back(u(rng), u(rng), 0.005);
  EXPECT_NE(what_of([&] { make_convex_shape(plane); }).find("flat"), std::string::npos);
  EXPECT_NE(what_of([&] { make_convex_shape({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 1, 0)}); }).find("too few"),
            std::string::npos);
  EXPECT_NE(what_of([&] { make_convex_shape({}); }).find("too few"), std::string::npos);
  EXPECT_NE(what_of([&] { make_convex_shape({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, NAN)}); }).find("not finite"),
            std::string::npos);
  EXPECT_THROW(convex_hull(plane), std::invalid_argument);
  // exactly coplanar points pass the tolerance test only if the bound is 0: then CGAL's exact test says it
  ConvexShapeOptions exact;
  exact.min_thickness_ratio = 0.0;
  EXPECT_NE(what_of([&] { make_convex_shape(plane, exact); }).find("coplanar"), std::string::npos);
}

TEST(ConvexShape, SimplifiedToTheBudgetConvexAndVolumeKept) {
  const std::vector<Vec3> p = sphere_points(5000, 0.02, 5);
  const double hull_volume = mass_properties(convex_hull(p)).volume;
  double last_deviation = 0.0;
  for (int faces : {400, 200, 100, 40}) {
    ConvexShapeOptions o;
    o.max_faces = faces;
    const ConvexShape s = make_convex_shape(p, o);
    EXPECT_TRUE(s.report.simplified);
    EXPECT_LE(static_cast<int>(s.mesh.triangles.size()), faces);
    EXPECT_GE(static_cast<int>(s.mesh.triangles.size()), faces / 2) << "the budget is used";
    EXPECT_NO_THROW(ConvexPolyhedron::from_mesh(s.mesh));  // closed and convex
    EXPECT_NEAR(s.report.volume / hull_volume, 1.0, 0.03) << faces;
    EXPECT_NEAR(s.report.hull_volume / hull_volume, 1.0, 1e-12);
    // the coarser, the farther the hull's vertices from the result, but within a fraction of the size
    EXPECT_GT(s.report.max_deviation, last_deviation) << faces;
    EXPECT_LT(s.report.max_deviation, 0.2 * 0.02) << faces;
    last_deviation = s.report.max_deviation;
  }
  // a tolerance the simplification cannot meet is refused with the change it would make
  ConvexShapeOptions tight;
  tight.max_faces = 8;
  tight.volume_tolerance = 0.0;
  EXPECT_NE(what_of([&] { make_convex_shape(p, tight); }).find("changes the volume"), std::string::npos);
  ConvexShapeOptions few;
  few.max_faces = 3;
  EXPECT_THROW(make_convex_shape(p, few), std::invalid_argument);
  // a budget above the hull's faces keeps the hull
  ConvexShapeOptions wide;
  wide.max_faces = 1000;
  const ConvexShape c = make_convex_shape(cube_grid(5, 0.01), wide);
  EXPECT_FALSE(c.report.simplified);
  EXPECT_EQ(c.mesh.triangles.size(), 12u);
}

TEST(ConvexShape, PrincipalFrameOfAnEllipsoidScan) {
  // the shipped stand-in scan: 400 points on an ellipsoid 24 x 36 x 50 mm with 4 % radial noise
  const std::vector<Vec3> p = read_scan_points(st::test::source_path("tests/data/shape/rock_scan.ply"), 1e-3);
  EXPECT_EQ(p.size(), 400u);
  ConvexShapeOptions o;
  o.max_faces = 200;
  const ConvexShape s = make_convex_shape(p, o);
  const PrincipalFrame f = principal_frame(s.mesh);
  EXPECT_NEAR(f.sorted_extents(0), 0.024 * 1.02, 0.024 * 0.04);
  EXPECT_NEAR(f.sorted_extents(1), 0.036 * 1.02, 0.036 * 0.04);
  EXPECT_NEAR(f.sorted_extents(2), 0.050 * 1.02, 0.050 * 0.04);
  // smallest moment about the longest axis, which is z in the scan
  EXPECT_NEAR(std::abs(f.axes(2, 0)), 1.0, 1e-2);
  EXPECT_LT(f.moments(0), f.moments(1));
  EXPECT_NEAR(f.sphericity, 0.9, 0.07);
  EXPECT_NEAR(f.equivalent_diameter, std::cbrt(24.0 * 36 * 50) * 1e-3 * 1.02, 1.5e-3);
}

TEST(ConvexShape, ScanFormatsReadTheSamePoints) {
  const std::vector<Vec3> pts = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(0, 20, 0), Vec3(0, 0, 30), Vec3(5, 5, 5)};
  const std::string dir = (std::filesystem::temp_directory_path() / "st_scan_formats").string();
  std::filesystem::create_directories(dir);
  {
    std::ofstream xyz(dir + "/s.xyz"), off(dir + "/s.off"), obj(dir + "/s.obj"), ply(dir + "/s.ply");
    off << "OFF\n" << pts.size() << " 0 0\n";
    ply << "ply\nformat ascii 1.0\nelement vertex " << pts.size() << "\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
    for (const Vec3& v : pts) {
      xyz << v.x() << " " << v.y() << " " << v.z() << "\n";
      off << v.x() << " " << v.y() << " " << v.z() << "\n";
      obj << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
      ply << v.x() << " " << v.y() << " " << v.z() << "\n";
    }
    obj << "f 1 2 3\n";
  }
  for (const char* ext : {"xyz", "off", "obj", "ply"}) {
    const std::vector<Vec3> r = read_scan_points(dir + "/s." + ext, 1e-3);
    ASSERT_EQ(r.size(), pts.size()) << ext;
    for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR((r[i] - 1e-3 * pts[i]).norm(), 0.0, 1e-12) << ext;
  }
  write_stl(dir + "/s.stl", box(0.01, 0.02, 0.03));
  EXPECT_EQ(read_scan_points(dir + "/s.stl", 1.0).size(), 8u);
  EXPECT_NE(what_of([&] { read_scan_points(dir + "/none.ply"); }).find("no such file"), std::string::npos);
  std::ofstream(dir + "/s.dat") << "1 2 3\n";
  EXPECT_NE(what_of([&] { read_scan_points(dir + "/s.dat"); }).find(".dat"), std::string::npos);
  std::ofstream(dir + "/broken.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n";
  EXPECT_THROW(read_scan_points(dir + "/broken.ply"), std::invalid_argument);
}

TEST(WallMesh, DefectsAreLocatedByTriangle) {
  // a 200 mm plate of 8 triangles; triangle 3 flipped, 9 degenerate, 10 a copy of 1, 11 piercing the plate
  const TriMesh soup = read_stl_soup(st::test::source_path("tests/data/shape/wall_defects.stl"), 1e-3);
  ASSERT_EQ(soup.triangles.size(), 11u);
  const MeshCheck c = check_mesh(soup);
  EXPECT_EQ(c.degenerate, (std::vector<std::size_t>{8}));
  ASSERT_EQ(c.duplicates.size(), 1u);
  EXPECT_EQ(c.duplicates[0], (std::pair<std::size_t, std::size_t>{0, 9}));
  using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;
  EXPECT_EQ(c.misoriented, (Pairs{{1, 2}, {2, 3}, {2, 7}}));
  EXPECT_TRUE(c.intersections_checked);
  EXPECT_EQ(c.intersecting, (Pairs{{5, 10}, {6, 10}}));
  EXPECT_TRUE(c.non_manifold.empty());
  EXPECT_EQ(c.holes, 2u);  // the plate's rim and the piercing triangle's
  EXPECT_FALSE(c.ok(false));
  const std::string d = c.describe(false);
  EXPECT_NE(d.find("degenerate triangle (zero area): 9"), std::string::npos) << d;
  EXPECT_NE(d.find("1 = 10"), std::string::npos) << d;
  EXPECT_NE(d.find("3 and 8"), std::string::npos) << d;
  EXPECT_NE(d.find("7 and 11"), std::string::npos) << d;
  // intersections cannot be repaired
  EXPECT_NE(what_of([&] { repair_mesh(soup); }).find("cut each other"), std::string::npos);
}

TEST(WallMesh, ClosedMeshesHolesAndNonManifoldEdges) {
  TriMesh cube = box(0.1, 0.1, 0.1);
  EXPECT_TRUE(check_mesh(cube).ok(true));
  EXPECT_EQ(check_mesh(cube).border_edges, 0u);
  TriMesh open = cube;
  open.triangles.pop_back();  // a hole of three border edges
  const MeshCheck h = check_mesh(open);
  EXPECT_TRUE(h.ok(false));
  EXPECT_FALSE(h.ok(true));
  EXPECT_EQ(h.holes, 1u);
  EXPECT_EQ(h.border_edges, 3u);
  EXPECT_NE(h.describe(true).find("1 hole (3 border edges)"), std::string::npos) << h.describe(true);
  // a fin on an edge of the cube: that edge has three triangles
  TriMesh fin = cube;
  const auto e = cube.triangles[0];
  fin.vertices.push_back(Vec3(0.3, 0.3, 0.3));
  fin.triangles.push_back({e[0], e[1], static_cast<int>(fin.vertices.size() - 1)});
  const MeshCheck n = check_mesh(fin);
  ASSERT_EQ(n.non_manifold.size(), 1u);
  EXPECT_FALSE(n.intersections_checked);
  EXPECT_NE(n.describe(false).find("more than two triangles"), std::string::npos);
  EXPECT_THROW(repair_mesh(fin), std::invalid_argument);
}

TEST(WallMesh, RepairRemovesAndReorientsToTheMajority) {
  const TriMesh soup = read_stl_soup(st::test::source_path("tests/data/shape/wall_repairable.stl"), 1e-3);
  const MeshRepair r = repair_mesh(soup);
  EXPECT_EQ(r.mesh.triangles.size(), 8u);
  EXPECT_EQ(r.actions.size(), 3u);
  const MeshCheck after = check_mesh(r.mesh);
  EXPECT_TRUE(after.ok(false)) << after.describe(false);
  // every triangle faces +z, as 7 of the 8 did in the file
  for (const auto& t : r.mesh.triangles) {
    const Vec3 n = (r.mesh.vertices[static_cast<std::size_t>(t[1])] - r.mesh.vertices[static_cast<std::size_t>(t[0])])
                       .cross(r.mesh.vertices[static_cast<std::size_t>(t[2])] - r.mesh.vertices[static_cast<std::size_t>(t[0])]);
    EXPECT_GT(n.z(), 0.0);
  }
  // a closed cube with 5 of 12 triangles flipped: all outward again, the volume positive
  TriMesh cube = box(0.1, 0.1, 0.1);
  for (int k : {0, 3, 5, 8, 11}) std::swap(cube.triangles[static_cast<std::size_t>(k)][1], cube.triangles[static_cast<std::size_t>(k)][2]);
  EXPECT_EQ(check_mesh(cube).misoriented.size() > 0, true);
  const MeshRepair rc = repair_mesh(cube);
  EXPECT_TRUE(check_mesh(rc.mesh).ok(true));
  EXPECT_NEAR(mass_properties(rc.mesh).volume, 1e-3, 1e-15);
}

TEST(WallMesh, ScenarioWallsAreCheckedOnLoadAndRepairedOnRequest) {
  const std::string dir = (std::filesystem::temp_directory_path() / "st_wall_mesh").string();
  std::filesystem::create_directories(dir);
  auto scenario = [&](const std::string& file, const std::string& extra) {
    const std::string path = dir + "/s.yaml";
    std::ofstream(path) << "name: wall_mesh\nduration: 1 ms\ntime_step: 5e-6 s\nparameters: "
                        << st::test::source_path("configs/dem/thesis_ch10.yaml")
                        << "\ntemplates:\n  - {name: 40_x, material: sinter_C, shape: {type: sphere, diameter: 40 mm}}\n"
                        << "walls:\n  - {name: plate, material: steel, type: stl, file: "
                        << st::test::source_path("tests/data/shape/" + file) << extra << "}\n";
    return Scenario::load(path);
  };
  EXPECT_EQ(scenario("wall_plate.stl", "").walls.at(0).mesh.triangles.size(), 8u);
  try {
    scenario("wall_repairable.stl", "");
    ADD_FAILURE() << "loaded";
  } catch (const st::core::ConfigError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("s.yaml:8:"), std::string::npos) << w;
    EXPECT_NE(w.find("walls[0].file"), std::string::npos) << w;
    EXPECT_NE(w.find("defects: repair"), std::string::npos) << w;
    EXPECT_NE(w.find("2 and 3"), std::string::npos) << w;
  }
  EXPECT_EQ(scenario("wall_repairable.stl", ", defects: repair").walls.at(0).mesh.triangles.size(), 8u);
  EXPECT_THROW(scenario("wall_defects.stl", ", defects: repair"), st::core::ConfigError);
  EXPECT_THROW(scenario("wall_plate.stl", ", closed: true"), st::core::ConfigError);
}

TEST(ConvexShape, ScanTemplateInAScenario) {
  const std::string path = st::test::write_temp(
      "st_scan_template", "s.yaml",
      "name: scan_template\nduration: 1 ms\ntime_step: 5e-6 s\nparameters: " + st::test::source_path("configs/dem/thesis_ch10.yaml") +
          "\ntemplates:\n  - {name: 40_rock, material: sinter_C, shape: {type: scan, file: " +
          st::test::source_path("tests/data/shape/rock_scan.ply") + ", faces: 60}}\n");
  const Scenario s = Scenario::load(path);
  ASSERT_TRUE(s.templates.at(0).shape.polyhedron);
  EXPECT_LE(s.templates.at(0).shape.polyhedron->mesh().triangles.size(), 60u);
  const std::string flat = st::test::write_temp(
      "st_scan_template", "flat.yaml",
      "name: scan_template\nduration: 1 ms\ntime_step: 5e-6 s\nparameters: " + st::test::source_path("configs/dem/thesis_ch10.yaml") +
          "\ntemplates:\n  - {name: 40_rock, material: sinter_C, shape: {type: scan, file: " +
          st::test::source_path("tests/data/shape/flat_scan.xyz") + "}}\n");
  try {
    Scenario::load(flat);
    ADD_FAILURE() << "loaded";
  } catch (const st::core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("flat"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("flat.yaml:6:"), std::string::npos) << e.what();
  }
}

TEST(ConvexShape, HillClimbingSupportEqualsTheScan) {
  // the narrow phase's support points (GJK, EPA) by hill climbing over the edges must be the maximum the
  // scan over every vertex finds, for any pose and direction: UV spheres (rings of tied vertices), an
  // ellipsoid, a simplified scan
  std::vector<ConvexPolyhedron> shapes = {ConvexPolyhedron::from_mesh(uv_sphere(0.04, 10, 11)),
                                          ConvexPolyhedron::from_mesh(uv_sphere(0.04, 18, 18)),
                                          ConvexPolyhedron::from_mesh(ellipsoid(0.02, 0.03, 0.05, 12, 10)),
                                          ConvexPolyhedron::from_mesh(make_convex_shape(sphere_points(3000, 0.02, 9), {.max_faces = 300}).mesh)};
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const ConvexPolyhedron& p : shapes) {
    ASSERT_GT(p.vertices().size(), 32u);  // the climb, not the scan, is used
    for (int trial = 0; trial < 2000; ++trial) {
      const Quat q = random_orientation(rng);
      const Vec3 x(g(rng), g(rng), g(rng));
      std::vector<Vec3> v;
      for (const Vec3& b : p.vertices()) v.push_back(x + q * b);
      // random directions, and the axes (where rings of vertices tie)
      const Vec3 d = trial % 4 == 0 ? Vec3::Unit(trial / 4 % 3) * (trial % 8 == 0 ? 1.0 : -1.0) : Vec3(g(rng), g(rng), g(rng));
      double best = -1e300;
      for (const Vec3& w : v) best = std::max(best, w.dot(d));
      const double got = v[static_cast<std::size_t>(p.support_in(v, d))].dot(d);
      ASSERT_GE(got, best - 1e-15 * (x.norm() + 1.0)) << "trial " << trial;
      // from any start vertex (GJK and EPA climb from their previous support point)
      const int start = static_cast<int>(rng() % v.size());
      ASSERT_GE(v[static_cast<std::size_t>(p.support_in(v, d, start))].dot(d), best - 1e-15 * (x.norm() + 1.0)) << "trial " << trial;
    }
  }
}

TEST(ConvexShape, CapWalkFindsExactlyTheVerticesTheScanFinds) {
  // the contact's vertices (those beyond a plane) by a walk from the support point over the edges: the
  // very set a scan of all vertices gives, for any direction and depth of the cut
  std::vector<ConvexPolyhedron> shapes = {ConvexPolyhedron::from_mesh(uv_sphere(0.04, 10, 11)),
                                          ConvexPolyhedron::from_mesh(ellipsoid(0.02, 0.03, 0.05, 12, 10)),
                                          ConvexPolyhedron::from_mesh(make_convex_shape(sphere_points(3000, 0.02, 9), {.max_faces = 300}).mesh)};
  std::mt19937 rng(12);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<int> walk;
  for (const ConvexPolyhedron& p : shapes) {
    for (int trial = 0; trial < 1000; ++trial) {
      const Vec3 d = Vec3(g(rng), g(rng), g(rng)).normalized();
      const int top = p.support_in(p.vertices(), d);
      const double hi = d.dot(p.vertices()[static_cast<std::size_t>(top)]);
      const double limit = hi - u(rng) * 2.2 * p.bounding_radius();  // from the tip to past the whole body
      p.cap(p.vertices(), d, limit, top, walk);
      std::vector<int> scan;
      for (std::size_t k = 0; k < p.vertices().size(); ++k)
        if (d.dot(p.vertices()[k]) >= limit) scan.push_back(static_cast<int>(k));
      std::sort(walk.begin(), walk.end());
      ASSERT_EQ(walk, scan) << "trial " << trial;
    }
  }
}

TEST(ConvexShape, DistinctPlanesHoldEveryTriangleOnce) {
  // a UV sphere's quads are planar: 10 x 11 segments give 200 triangles on 110 planes; every triangle's
  // vertices lie on one of them, and every vertex is inside all of them
  const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(uv_sphere(0.04, 10, 11));
  const auto& pl = p.planes();
  EXPECT_EQ(p.mesh().triangles.size(), 200u);
  EXPECT_EQ(pl.size(), 110u);
  for (std::size_t f = 0; f < p.mesh().triangles.size(); ++f) {
    int on = 0;
    for (std::size_t k = 0; k < pl.size(); ++k) {
      bool all = true;
      for (int c = 0; c < 3; ++c) {
        const Vec3& v = p.vertices()[static_cast<std::size_t>(p.mesh().triangles[f][static_cast<std::size_t>(c)])];
        all = all && std::abs(pl.nx[k] * v.x() + pl.ny[k] * v.y() + pl.nz[k] * v.z() - pl.offset[k]) < 1e-12;
      }
      on += all ? 1 : 0;
    }
    EXPECT_EQ(on, 1) << "triangle " << f;
  }
  for (const Vec3& v : p.vertices())
    for (std::size_t k = 0; k < pl.size(); ++k) EXPECT_LE(pl.nx[k] * v.x() + pl.ny[k] * v.y() + pl.nz[k] * v.z(), pl.offset[k] + 1e-12);
}

TEST(ConvexShape, PlaneContactInTheBodyFrameIsTheWorldVertexOne) {
  // a particle on a plane: the body-frame contact (the cap walk from the lowest vertex) against the one
  // of its world vertices, over random poses from apart to 3 mm deep, tilted planes included
  const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(uv_sphere(0.04, 10, 11));
  std::mt19937 rng(13);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-0.003, 0.002);
  int touching = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Mat3 r = random_orientation(rng).toRotationMatrix();
    const Vec3 n = trial % 2 ? Vec3::UnitZ() : Vec3(g(rng), g(rng), g(rng)).normalized();
    const Vec3 x(g(rng), g(rng), g(rng));
    std::vector<Vec3> v;
    for (const Vec3& b : p.vertices()) v.push_back(x + r * b);
    double lowest = 1e300;
    for (const Vec3& w : v) lowest = std::min(lowest, n.dot(w));
    const double d = lowest - u(rng);  // the plane from 2 mm below the lowest vertex to 3 mm above it
    ContactPoint in_world, in_body;
    const bool a = polyhedron_plane(v, n, d, in_world), b = polyhedron_plane(p, r, x, n, d, in_body);
    ASSERT_EQ(a, b) << trial;
    if (!a) continue;
    ++touching;
    EXPECT_NEAR(in_body.overlap, in_world.overlap, 1e-12) << trial;
    EXPECT_NEAR(in_body.stiffness_scale, in_world.stiffness_scale, 1e-9 * in_world.stiffness_scale) << trial;
    EXPECT_LT((in_body.point - in_world.point).norm(), 1e-12) << trial;
    EXPECT_EQ(in_body.normal, in_world.normal) << trial;
  }
  EXPECT_GT(touching, 1000);
}

TEST(ConvexShape, SeparationCacheNeverChangesAContact) {
  // a pair of 200-face polyhedra approaching each other: with the per-pair warm start (the last separating
  // direction and the climbs' start vertices), every answer (contact or not, and the contact itself) is
  // bit for bit the one without it
  const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(uv_sphere(0.04, 10, 11));
  std::mt19937 rng(5);
  const Mat3 ri = random_orientation(rng).toRotationMatrix(), rj = random_orientation(rng).toRotationMatrix();
  auto world = [&](const Mat3& r, const Vec3& x) {
    std::vector<Vec3> v;
    for (const Vec3& b : p.vertices()) v.push_back(x + r * b);
    return v;
  };
  PairWarmStart cache;
  int apart = 0, touching = 0, proved_by_cache = 0, from_tetrahedron = 0;
  for (int step = 0; step < 400; ++step) {
    const Vec3 xi(0.0, 0.0, 0.0), xj(0.046 - 2.5e-5 * step, 0.003, -0.002);  // from 6 mm apart to 4 mm overlap
    const std::vector<Vec3> vi = world(ri, xi), vj = world(rj, xj);
    ContactPoint with, without;
    const Vec3 before = cache.separating;
    const std::array<int, 8> tetrahedron_before = cache.tetrahedron;
    const bool hit_with = polyhedron_polyhedron(p, ri, xi, p, rj, xj, with, &cache);
    const bool hit_without = polyhedron_polyhedron(p, ri, xi, p, rj, xj, without);
    ASSERT_EQ(hit_with, hit_without) << step;
    // the body-frame particle contact is the world-frame one of the same vertices and faces (round-off)
    std::vector<Vec3> ni, nj;
    for (const Vec3& n : p.face_normals()) {
      ni.push_back(ri * n);
      nj.push_back(rj * n);
    }
    ContactPoint in_world;
    ASSERT_EQ(polyhedron_polyhedron(vi, p.mesh(), ni, vj, p.mesh(), nj, in_world, &p, &p), hit_without) << step;
    if (hit_without) {
      EXPECT_NEAR(in_world.overlap, without.overlap, 1e-9 * without.overlap + 1e-15) << step;
      EXPECT_LT((in_world.normal - without.normal).norm(), 1e-9) << step;
      EXPECT_LT((in_world.point - without.point).norm(), 1e-9) << step;
    }
    if (hit_with) {
      ++touching;
      EXPECT_EQ(with.overlap, without.overlap) << step;
      EXPECT_EQ(with.normal, without.normal) << step;
      EXPECT_EQ(with.point, without.point) << step;
      EXPECT_EQ(with.stiffness_scale, without.stiffness_scale) << step;
      EXPECT_TRUE(cache.separating.isZero()) << "touching pairs keep no direction";
      // last step's tetrahedron kept: it still enclosed the origin, GJK was skipped
      if (tetrahedron_before[0] >= 0 && cache.tetrahedron == tetrahedron_before) ++from_tetrahedron;
      EXPECT_GE(cache.tetrahedron[0], 0) << step;
      EXPECT_GE(cache.support_i, 0);
      EXPECT_GE(cache.support_j, 0);
    } else {
      ++apart;
      EXPECT_FALSE(cache.separating.isZero()) << step;
      if (cache.separating == before) ++proved_by_cache;
    }
  }
  EXPECT_GT(apart, 100);
  EXPECT_GT(touching, 100);
  EXPECT_GT(proved_by_cache, apart / 2) << "the cached direction proves most steps apart";
  EXPECT_GT(from_tetrahedron, touching / 2) << "the kept tetrahedron proves most steps touching";
}

// ---- the shape library of Table 5.1 (a stand-in for the thesis's 25 scans per class) ----

TEST(ShapeLibrary, MeansAreTable51sAndEveryBodyHasItsDrawnExtents) {
  for (const SizeClassDimensions& c : table_5_1()) {
    ShapeLibraryOptions o;
    o.count = c.name == "25-40" ? 25 : 8;
    const std::vector<LibraryShape> lib = shape_library(c, o);
    ASSERT_EQ(lib.size(), static_cast<std::size_t>(o.count));
    Vec3 mean = Vec3::Zero();
    for (const LibraryShape& s : lib) {
      mean += s.frame.sorted_extents;
      EXPECT_LE(s.target(0), s.target(1));
      EXPECT_LE(s.target(1), s.target(2));
      EXPECT_LT((s.frame.sorted_extents - s.target).cwiseQuotient(s.target).cwiseAbs().maxCoeff(), 1e-9) << c.name;
      EXPECT_LE(s.mesh.triangles.size(), 200u);
      EXPECT_GT(s.frame.sphericity, 0.75) << c.name;  // cut, not a sphere: an ellipsoid of these axes has 0.99
      EXPECT_LT(s.frame.sphericity, 0.96) << c.name;
      EXPECT_NO_THROW(polyhedron_shape(s.mesh)) << c.name;
      EXPECT_LT(s.frame.centroid.norm(), 1e-12);  // centred, in its principal frame
    }
    mean /= static_cast<double>(lib.size());
    EXPECT_LT((mean - c.mean_extents).cwiseQuotient(c.mean_extents).cwiseAbs().maxCoeff(), 1e-9) << c.name;
    // the dimensions alone are the same draw
    const std::vector<Vec3> d = library_dimensions(c, o);
    for (std::size_t k = 0; k < lib.size(); ++k) EXPECT_EQ(d[k], lib[k].target);
  }
  // sizes scatter over the sieve interval: the 25-40 library spans a good part of it
  const auto d = library_dimensions(table_5_1_class("25-40"), {});
  double lo = 1e9, hi = 0;
  for (const Vec3& x : d) {
    lo = std::min(lo, x(0));
    hi = std::max(hi, x(0));
  }
  EXPECT_GT(hi / lo, 1.3);
}

TEST(ShapeLibrary, TheSameSeedGivesTheSameBodiesAndAnotherSeedOthers) {
  const auto& c = table_5_1_class("16-25 mm");
  ShapeLibraryOptions o;
  o.count = 6;
  const LibraryShape a = library_shape(c, o, 4), b = library_shape(c, o, 4);
  ASSERT_EQ(a.mesh.vertices.size(), b.mesh.vertices.size());
  for (std::size_t i = 0; i < a.mesh.vertices.size(); ++i) EXPECT_EQ(a.mesh.vertices[i], b.mesh.vertices[i]);
  EXPECT_EQ(shape_library(c, o).at(4).mesh.vertices, a.mesh.vertices);
  o.seed = 2;
  EXPECT_NE(library_shape(c, o, 4).target, a.target);
}

TEST(ShapeLibrary, OptionsThatGiveNoLibraryAreRefused) {
  const auto& c = table_5_1_class("10-16");
  EXPECT_NE(what_of([] { table_5_1_class("6-10"); }).find("not a size class of Table 5.1 (6.3-10, 10-16"), std::string::npos);
  ShapeLibraryOptions o;
  o.count = 0;
  EXPECT_NE(what_of([&] { library_dimensions(c, o); }).find("at least one body"), std::string::npos);
  o = {};
  o.fragment.cut_depth = 1.0;
  EXPECT_NE(what_of([&] { library_shape(c, o, 0); }).find("cut depth in [0, 1)"), std::string::npos);
  o = {};
  o.fragment.faces = 3;
  EXPECT_NE(what_of([&] { library_shape(c, o, 0); }).find("at least 4 faces"), std::string::npos);
  o = {};
  EXPECT_NE(what_of([&] { library_shape(c, o, 25); }).find("body 26 of 25"), std::string::npos);
}

// Points projected onto fracture planes lie on them only to round-off, and where two planes meet they line
// up along the edge: CGAL's exact hull keeps such points as vertices of slivers whose double-precision
// normals are wrong by far more than ConvexPolyhedron's 1e-9. Deep cuts made 7 of these 25 bodies fail
// before the hull dropped sliver vertices.
TEST(ShapeLibrary, DeeplyCutFragmentsAreSoundConvexBodies) {
  FragmentShapeOptions o;
  o.cuts = 20;
  o.cut_depth = 0.6;
  for (unsigned seed = 0; seed < 25; ++seed) {
    std::mt19937 rng(seed);
    const TriMesh m = fragment_shape(Vec3(27e-3, 31e-3, 35e-3), o, rng);
    EXPECT_NO_THROW(polyhedron_shape(m)) << "seed " << seed;
    const PrincipalFrame f = principal_frame(m);
    EXPECT_NEAR(f.sorted_extents(0), 27e-3, 1e-12);
    EXPECT_NEAR(f.sorted_extents(2), 35e-3, 1e-12);
  }
}

TEST(ConvexShape, HullOfPointsProjectedOntoPlanesHasNoSlivers) {
  std::vector<Vec3> p = sphere_points(2000, 0.02, 5);
  const std::vector<std::pair<Vec3, double>> planes{{Vec3(1, 0.2, 0.1).normalized(), 0.008}, {Vec3(0.1, 1, -0.3).normalized(), 0.01},
                                                    {Vec3(0.7, 0.7, 0.2).normalized(), 0.012}};
  for (int pass = 0; pass < 50; ++pass)
    for (Vec3& x : p)
      for (const auto& [n, d] : planes)
        if (n.dot(x) > d) x -= (n.dot(x) - d) * n;
  const TriMesh m = convex_hull(p);
  EXPECT_NO_THROW(ConvexPolyhedron::from_mesh(m));
  double lowest = 1e300;
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[static_cast<std::size_t>(t[0])], &b = m.vertices[static_cast<std::size_t>(t[1])],
               &c = m.vertices[static_cast<std::size_t>(t[2])];
    lowest = std::min(lowest, (b - a).cross(c - a).norm() / std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()}));
  }
  EXPECT_GE(lowest, 1e-6 * 0.02 * 0.9);
  for (const Vec3& x : p) EXPECT_LT(outside_by(m, x), 1e-7 * 0.02);  // every point inside, within the dropped slivers' size
}

TEST(ShapeLibrary, AFragmentWrittenAsSinglePrecisionStlLoadsAsTheSameBody) {
  const LibraryShape s = library_shape(table_5_1_class("40-50"), {}, 2);
  const std::string path = st::test::write_temp("st_shape_library", "f.stl", "");
  write_stl(path, s.mesh);
  const Shape loaded = stl_shape(path, 1.0);
  ASSERT_TRUE(loaded.polyhedron);
  EXPECT_NEAR(loaded.polyhedron->volume(), s.frame.volume, 1e-5 * s.frame.volume);
  // a dented box is no convex body
  TriMesh dented = box(0.02, 0.02, 0.02);
  dented.vertices[0] *= 0.5;
  write_stl(path, dented);
  EXPECT_NE(what_of([&] { stl_shape(path, 1.0); }).find("not convex: its convex hull has"), std::string::npos);
}

TEST(ShapeLibrary, SinterFragmentTemplatesInAScenario) {
  auto scenario = [](const std::string& name, const std::string& shape) {
    return st::test::write_temp("st_shape_library", name,
                                "name: library\nduration: 1 ms\ntime_step: 5e-6 s\nparameters: " +
                                    st::test::source_path("configs/dem/thesis_ch10.yaml") +
                                    "\ntemplates:\n  - {name: a, material: sinter_C, shape: {type: sinter_fragment, size_class: 25-40, "
                                    "member: 7}}\n  - {name: b, material: sinter_C, shape: " +
                                    shape + "}\n");
  };
  const Scenario s = Scenario::load(scenario("ok.yaml", "{type: sinter_fragment, size_class: 25-40, member: 7, count: 25, seed: 1}"));
  ASSERT_TRUE(s.templates.at(0).shape.polyhedron);
  EXPECT_EQ(s.templates.at(0).shape.polyhedron->mesh().vertices, s.templates.at(1).shape.polyhedron->mesh().vertices);
  EXPECT_NEAR(s.templates.at(0).shape.polyhedron->volume(), library_shape(table_5_1_class("25-40"), {}, 6).frame.volume, 1e-18);
  const std::string bad_member = what_of([&] { Scenario::load(scenario("member.yaml", "{type: sinter_fragment, size_class: 25-40, member: 26}")); });
  EXPECT_NE(bad_member.find("member.yaml:7:"), std::string::npos) << bad_member;
  EXPECT_NE(bad_member.find("a member from 1 to count = 25"), std::string::npos) << bad_member;
  const std::string bad_class = what_of([&] { Scenario::load(scenario("class.yaml", "{type: sinter_fragment, size_class: 25-50, member: 1}")); });
  EXPECT_NE(bad_class.find("class.yaml:7:"), std::string::npos) << bad_class;
  EXPECT_NE(bad_class.find("25-40"), std::string::npos) << bad_class;
}
