// The DEM engine (issue 3): shapes and mass properties, contact laws against analytic results
// (restitution, peak force scaling, energy conservation), friction (incline, belt), free fall.
// Physics tests follow Chrono's utest_SMC_cor_normal: parameterised over law and parameter, asserting a
// measured quantity against the analytic one.
#include <gtest/gtest.h>

#include <memory>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include "dem/peer_drop.hpp"
#include "dem/spatial_order.hpp"
#include "dem/system.hpp"
#include "dem/thread_team.hpp"

using namespace st::dem;

namespace {

// ---------------------------------------------------------------- geometry

TEST(Geometry, BoxMassPropertiesAreExact) {
  const TriMesh b = box(0.1, 0.2, 0.3);
  const MassProperties mp = mass_properties(b);
  EXPECT_NEAR(mp.volume, 0.006, 1e-15);
  EXPECT_LT(mp.centroid.norm(), 1e-15);
  const double m = mp.volume;  // density 1
  EXPECT_NEAR(mp.inertia(0, 0), m / 12 * (0.04 + 0.09), 1e-15);
  EXPECT_NEAR(mp.inertia(1, 1), m / 12 * (0.01 + 0.09), 1e-15);
  EXPECT_NEAR(mp.inertia(2, 2), m / 12 * (0.01 + 0.04), 1e-15);
  EXPECT_NEAR(mp.inertia(0, 1), 0.0, 1e-18);
}

TEST(Geometry, ShiftedRotatedMeshGoesToPrincipalFrame) {
  TriMesh b = box(0.1, 0.2, 0.3);
  const Quat r(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  for (Vec3& v : b.vertices) v = r * v + Vec3(1, -2, 0.5);
  Quat placement;
  Vec3 offset;
  const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(b, &placement, &offset);
  EXPECT_LT((offset - Vec3(1, -2, 0.5)).norm(), 1e-12);
  const MassProperties body = mass_properties(p.mesh());
  EXPECT_LT(body.centroid.norm(), 1e-12);
  EXPECT_NEAR(body.inertia(0, 1), 0.0, 1e-15);
  EXPECT_NEAR(body.inertia(1, 2), 0.0, 1e-15);
  EXPECT_NEAR(p.volume(), 0.006, 1e-15);
  // x_input = R x_body + c reproduces the input
  for (std::size_t k = 0; k < b.vertices.size(); ++k) EXPECT_LT((placement * p.vertices()[k] + offset - b.vertices[k]).norm(), 1e-12);
}

TEST(Geometry, UvSphereConvergesToTheSphere) {
  double last_err = 1.0;
  for (int n : {8, 18, 36, 72}) {
    const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(uv_sphere(0.04, n, n));
    const double v_sphere = M_PI / 6 * std::pow(0.04, 3);
    const double err = 1.0 - p.volume() / v_sphere;
    EXPECT_GT(err, 0.0);  // inscribed
    EXPECT_LT(err, last_err);
    last_err = err;
    const double i_sphere = 0.1 * v_sphere * 0.04 * 0.04;  // (2/5) m r^2 for density 1
    EXPECT_NEAR(p.principal_inertia()(0) / i_sphere, 1.0, 3.0 * err);
  }
  EXPECT_LT(last_err, 2e-3);
  // the thesis's 18 x 18 mesh: 2 + 17 * 18 vertices, 2 * 18 * 17 faces
  const TriMesh m = uv_sphere(0.04);
  EXPECT_EQ(m.vertices.size(), 308u);
  EXPECT_EQ(m.triangles.size(), 612u);
}

TEST(Geometry, EllipsoidPrincipalAxesFollowTheDiameters) {
  const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(ellipsoid(0.02, 0.03, 0.05));
  // principal moments ascending: the smallest about the longest axis
  EXPECT_LT(p.principal_inertia()(0), p.principal_inertia()(1));
  EXPECT_LT(p.principal_inertia()(1), p.principal_inertia()(2));
  EXPECT_NEAR(p.volume() / (M_PI / 6 * 0.02 * 0.03 * 0.05), 1.0, 0.03);
}

TEST(Geometry, ConvexHullOfCubeAndInteriorPoints) {
  std::vector<Vec3> pts = box(1, 1, 1).vertices;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.45, 0.45);
  for (int k = 0; k < 200; ++k) pts.emplace_back(u(rng), u(rng), u(rng));
  const TriMesh h = convex_hull(pts);
  EXPECT_EQ(h.vertices.size(), 8u);
  EXPECT_NEAR(mass_properties(h).volume, 1.0, 1e-12);
  EXPECT_NO_THROW(ConvexPolyhedron::from_mesh(h));  // convex and closed
  // random points on a sphere: every point inside or on the hull
  std::vector<Vec3> s;
  std::normal_distribution<double> g(0, 1);
  for (int k = 0; k < 300; ++k) s.push_back(Vec3(g(rng), g(rng), g(rng)).normalized());
  const TriMesh hs = convex_hull(s);
  EXPECT_EQ(hs.vertices.size(), 300u);
  EXPECT_NO_THROW(ConvexPolyhedron::from_mesh(hs));
  EXPECT_THROW(convex_hull({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)}), std::invalid_argument);
}

TEST(Geometry, ThePlaneClimbProvesAPointOutsideFromEveryStart) {
  // Planes::violated climbs the polar dual to a plane the point lies beyond: for a convex body a climb that
  // stops found the farthest plane, so from any start it must prove every outside point outside and never
  // an inside one; over a UV sphere (the bench's and the thesis's), a box (merged coplanar triangles) and
  // a random hull (ellipsoid-like, of unequal faces)
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  std::vector<Vec3> cloud;
  for (int k = 0; k < 200; ++k) cloud.push_back(Vec3(g(rng), 0.6 * g(rng), 0.3 * g(rng)).normalized().cwiseProduct(Vec3(0.03, 0.02, 0.01)));
  for (const TriMesh& mesh : {uv_sphere(0.04, 10, 11), uv_sphere(0.04, 18, 18), box(0.05, 0.03, 0.02), convex_hull(cloud)}) {
    const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(mesh);
    const ConvexPolyhedron::Planes& pl = p.planes();
    ASSERT_EQ(pl.adj_start.size(), pl.size() + 1);
    ASSERT_EQ(pl.of_vertex.size(), p.vertices().size());
    std::size_t outside = 0, inside = 0;
    for (int k = 0; k < 400; ++k) {
      // points about the surface: within 20 % of the radius of it, either side
      const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
      const Vec3 x = p.vertices()[static_cast<std::size_t>(p.support(dir))].dot(dir) * (0.8 + 0.4 * (k % 100) / 99.0) * dir;
      double worst = -std::numeric_limits<double>::infinity();
      for (std::size_t q = 0; q < pl.size(); ++q) worst = std::max(worst, pl.nx[q] * x.x() + pl.ny[q] * x.y() + pl.nz[q] * x.z() - pl.offset[q]);
      for (std::size_t start = 0; start < pl.size(); start += 7) {
        const int found = pl.violated(x, static_cast<int>(start));
        if (found >= 0) {
          const auto q = static_cast<std::size_t>(found);
          EXPECT_LE(pl.offset[q] - (pl.nx[q] * x.x() + pl.ny[q] * x.y() + pl.nz[q] * x.z()), 0.0) << "a plane the point is beyond";
        }
        if (worst > 1e-12) {
          EXPECT_GE(found, 0) << "outside by " << worst << " m, from plane " << start << " of " << pl.size();
        }
        if (worst < -1e-12) {
          EXPECT_EQ(found, -1) << "inside by " << -worst << " m";
        }
      }
      ++(worst > 0.0 ? outside : inside);
    }
    EXPECT_GT(outside, 50u);
    EXPECT_GT(inside, 20u);
  }
}

TEST(Geometry, StlRoundTrip) {
  const TriMesh m = uv_sphere(0.04, 10, 8);
  const std::string path = (std::filesystem::temp_directory_path() / "st_dem_sphere.stl").string();
  write_stl(path, m);
  const TriMesh r = read_stl(path);
  EXPECT_EQ(r.vertices.size(), m.vertices.size());
  EXPECT_EQ(r.triangles.size(), m.triangles.size());
  EXPECT_NEAR(mass_properties(r).volume / mass_properties(m).volume, 1.0, 1e-6);  // float precision
}

// ---------------------------------------------------------------- a sinter-on-steel set-up (Tables 10.1, 10.2)

struct SinterSteel {
  MaterialTable mats;
  int sinter = 0, steel = 0;
};

SinterSteel sinter_steel(double e_sinter_steel, double mu_s = 0.839, double mu_r = 0.5) {
  SinterSteel s;
  s.sinter = s.mats.add("sinter_C", 1455.0, 10e6, 0.25);
  s.steel = s.mats.add("steel", 7850.0, 210e9, 0.25);
  s.mats.set_pair(s.sinter, s.sinter, 0.75, 0.62, 0.5);
  s.mats.set_pair(s.sinter, s.steel, e_sinter_steel, mu_s, mu_r);
  return s;
}

/// Drops one particle straight onto a steel plate at `speed` without gravity; returns rebound speed
/// ratio and the peak compressive force.
std::pair<double, double> impact(const std::string& law, const std::string& calibration, double e, double speed,
                                 const Shape& shape, const Quat& q = Quat::Identity()) {
  SinterSteel s = sinter_steel(e, 0.0, 0.0);
  System sys(s.mats, make_contact_model(law, calibration, "none"));
  const int t = sys.add_template(ParticleTemplate::make("40_sinter", s.sinter, shape, 0.0, sys.materials()));
  sys.add_wall(System::plane("plate", s.steel, Vec3::Zero(), Vec3::UnitZ()));
  sys.set_gravity(Vec3::Zero());
  sys.set_time_step(2e-6, speed);
  sys.add_particle(t, Vec3(0, 0, shape.bounding_radius() + 1e-4), Vec3(0, 0, -speed), q);
  double peak = 0.0;
  for (int k = 0; k < 200000; ++k) {
    sys.step();
    peak = std::max(peak, sys.compressive_force(0));
    if (sys.position(0).z() > shape.bounding_radius() + 2e-4 && sys.velocity(0).z() > 0.0) break;
  }
  return {sys.velocity(0).norm() / speed, peak};
}

Shape poly(const TriMesh& m) {
  Shape s;
  s.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(m));
  return s;
}

Shape sphere(double d) {
  Shape s;
  s.sphere_radius = 0.5 * d;
  return s;
}

struct RestitutionCase {
  std::string law;
  double e;
};
void PrintTo(const RestitutionCase& c, std::ostream* os) { *os << c.law << " e=" << c.e; }
class NormalRestitution : public ::testing::TestWithParam<RestitutionCase> {};

TEST_P(NormalRestitution, MeasuredEqualsConfiguredForSpheres) {
  const auto& c = GetParam();
  const auto [ratio, peak] = impact(c.law, "exact", c.e, 5.0, sphere(0.04));
  EXPECT_NEAR(ratio, c.e, 2e-3) << c.law;
  // the thesis's eqs. 2.59-2.61 verbatim, for the record
  const auto [thesis, peak_t] = impact(c.law, "thesis", c.e, 5.0, sphere(0.04));
  RecordProperty("restitution_with_thesis_formula", std::to_string(thesis));
  (void)peak;
  (void)peak_t;
}

INSTANTIATE_TEST_SUITE_P(
    Laws, NormalRestitution,
    ::testing::Values(RestitutionCase{"hooke", 0.1}, RestitutionCase{"hooke", 0.3}, RestitutionCase{"hooke", 0.43},
                      RestitutionCase{"hooke", 0.7}, RestitutionCase{"hooke", 0.9}, RestitutionCase{"hertz_mindlin", 0.1},
                      RestitutionCase{"hertz_mindlin", 0.3}, RestitutionCase{"hertz_mindlin", 0.43},
                      RestitutionCase{"hertz_mindlin", 0.7}, RestitutionCase{"hertz_mindlin", 0.9}),
    [](const auto& info) { return info.param.law + "_" + std::to_string(static_cast<int>(info.param.e * 100)); });

// The law's damping number for a target restitution (the root-finder of damping_for_restitution) gives
// that restitution, for both springs over the range of materials, and agrees with a plain bisection.
TEST(NormalRestitution, TheDampingNumberOfARestitutionGivesItBack) {
  for (const bool hertz : {false, true})
    for (const double e : {0.02, 0.1, 0.3, 0.43, 0.7, 0.9, 0.99}) {
      const double zeta = damping_for_restitution(hertz, e);
      EXPECT_NEAR(restitution_of_damping(hertz, zeta), e, 1e-12) << (hertz ? "hertz" : "linear") << " e " << e;
      double lo = std::log(1e-9), hi = std::log(20.0);
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (restitution_of_damping(hertz, std::exp(mid)) > e ? lo : hi) = mid;
      }
      EXPECT_NEAR(zeta, std::exp(0.5 * (lo + hi)), 1e-9 * zeta) << (hertz ? "hertz" : "linear") << " e " << e;
      EXPECT_EQ(damping_for_restitution(hertz, e), zeta);  // (the kept answer)
    }
  EXPECT_EQ(damping_for_restitution(true, 1.0), 0.0);
  EXPECT_THROW(damping_for_restitution(true, 0.0), std::invalid_argument);
}

TEST(NormalRestitution, ReportedForUvSpherePolyhedra) {
  // The thesis configured e = 0.43 and measured 0.77 with 18 x 18 UV-sphere polyhedra (large overlaps of
  // vertex contacts). Here: 25 random orientations at 5 m/s, Hooke, exact damping.
  const Shape shape = poly(uv_sphere(0.04));
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  double sum = 0.0, lo = 1.0, hi = 0.0, fsum = 0.0;
  const int n = 25;
  for (int k = 0; k < n; ++k) {
    const Quat q = Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
    const auto [e, f] = impact("hooke", "exact", 0.43, 5.0, shape, q);
    sum += e;
    fsum += f;
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  const double sphere_force = impact("hooke", "exact", 0.43, 5.0, sphere(0.04)).second;
  std::cout << "UV sphere 18x18, Hooke, e = 0.43 configured: rebound speed ratio mean " << sum / n << " (" << lo << " - " << hi
            << "), peak force mean " << fsum / n << " N vs sphere " << sphere_force << " N\n";
  RecordProperty("uv_sphere_restitution_mean", std::to_string(sum / n));
  // the depth is a smooth maximum of the vertex depths, as stiff at a face or an edge as at a vertex: the
  // rebound stays near the configured value (below it: eccentric contacts spin the body) and never
  // reaches the thesis's 0.77
  EXPECT_NEAR(sum / n, 0.43, 0.06);
  EXPECT_LT(hi, 0.6);
}

TEST(PeakForce, LinearInVelocityForHookePowerLawForHertz) {
  // eq. 10.3: F = a v (Hooke); eq. 10.4: F ~ v^(6/5) (Hertz)
  const double h5 = impact("hooke", "exact", 0.43, 5.0, sphere(0.04)).second;
  const double h10 = impact("hooke", "exact", 0.43, 10.0, sphere(0.04)).second;
  const double h15 = impact("hooke", "exact", 0.43, 15.0, sphere(0.04)).second;
  EXPECT_NEAR(h10 / h5, 2.0, 0.01);
  EXPECT_NEAR(h15 / h5, 3.0, 0.015);
  const double z5 = impact("hertz_mindlin", "exact", 0.43, 5.0, sphere(0.04)).second;
  const double z10 = impact("hertz_mindlin", "exact", 0.43, 10.0, sphere(0.04)).second;
  EXPECT_NEAR(std::log(z10 / z5) / std::log(2.0), 1.2, 0.01);
  // elastic Hooke limit: F_max = v sqrt(k m)
  SinterSteel s = sinter_steel(0.43);
  const auto& p = s.mats.pair(s.sinter, s.steel);
  const double m = 1455.0 * M_PI / 6 * std::pow(0.04, 3), k = 4.0 / 3.0 * p.youngs_modulus * std::sqrt(0.02);
  const double elastic = impact("hooke", "exact", 1.0, 5.0, sphere(0.04)).second;
  EXPECT_NEAR(elastic / (5.0 * std::sqrt(k * m)), 1.0, 2e-3);
}

/// What a body hits in the mesh-convergence cases: a plane wall, the same plane as a two-triangle mesh wall,
/// or a free polyhedral steel block of 212 kg (the polyhedron-polyhedron contact).
enum class Target { plane, mesh, block };

/// Median over `orientations` seeded random orientations of the peak compressive force over the impact
/// speed (eq. 10.3's slope a) of a 47 g sinter C body dropped onto `target` at `speed`, Hooke, e = 0.43.
double median_slope(const Shape& shape, double speed, Target target, int orientations, const Quat* fixed = nullptr) {
  SinterSteel s = sinter_steel(0.43);
  std::mt19937 rng(20261215);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> slopes;
  for (int k = 0; k < orientations; ++k) {
    System sys(s.mats, make_contact_model("hooke", "exact", "cdt"));
    const int t = sys.add_template(
        ParticleTemplate::make("body", s.sinter, shape, ParticleTemplate::density_for_mass(shape, 0.047), sys.materials()));
    if (target == Target::plane) {
      sys.add_wall(System::plane("plate", s.steel, Vec3::Zero(), Vec3::UnitZ()));
    } else if (target == Target::mesh) {
      TriMesh plate;
      plate.vertices = {Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)};
      plate.triangles = {{0, 1, 2}, {0, 2, 3}};
      sys.add_wall(System::mesh_wall("plate", s.steel, plate));
    } else {
      sys.add_particle(sys.add_template(ParticleTemplate::make("block", s.steel, poly(box(0.3, 0.3, 0.3)), 7850.0, sys.materials())),
                       Vec3(0, 0, -0.15));
    }
    sys.set_gravity(Vec3::Zero());
    sys.set_time_step(5e-6, 24.0);
    const Quat q = fixed ? *fixed : Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
    sys.add_particle(t, Vec3(0.003, 0.002, shape.bounding_radius() + 1e-4), Vec3(0, 0, -speed), q);
    const std::size_t body = sys.size() - 1;
    double peak = 0.0;
    for (int step = 0; step < 4000; ++step) {
      sys.step();
      peak = std::max(peak, sys.compressive_force(body));
      if (sys.velocity(body).z() > 0.0 && sys.contact_count() == 0 && peak > 0.0) break;
    }
    slopes.push_back(peak / speed);
  }
  std::nth_element(slopes.begin(), slopes.begin() + orientations / 2, slopes.end());
  return slopes[static_cast<std::size_t>(orientations / 2)];
}

struct MeshCase {
  Target target;
  int n;  ///< UV-sphere facets n x n
};
void PrintTo(const MeshCase& c, std::ostream* os) { *os << static_cast<int>(c.target) << " UV " << c.n; }
class MeshConvergence : public ::testing::TestWithParam<MeshCase> {};
std::string mesh_case_name(const ::testing::TestParamInfo<MeshCase>& info) {
  static const std::array<const char*, 3> targets = {"plane", "mesh_wall", "polyhedron"};
  return std::string(targets.at(static_cast<std::size_t>(info.param.target))) + "_uv" + std::to_string(info.param.n);
}

// Issue 12: the slope of eq. 10.3 is a property of the body, not of its mesh, and constant over speed.
// With the former p-norm depth (n vertices at depth d gave n^(1/4) d) the 36 x 36 body was 76 % stiffer
// than the sphere at 24 m/s and its slope drifted 51 % from 3 to 24 m/s. Full table:
// ./build/examples/contact_convergence.
TEST_P(MeshConvergence, SlopeWithinFivePercentOfTheSphereAtEverySpeedAndConstant) {
  const MeshCase c = GetParam();
  const Shape body = poly(uv_sphere(0.040, c.n, c.n));
  std::vector<double> slopes;
  for (const double v : {3.0, 10.0, 24.0}) {
    const double a = median_slope(body, v, c.target, 9), ref = median_slope(sphere(0.04), v, c.target, 1);
    EXPECT_NEAR(a / ref, 1.0, 0.05) << v << " m/s: a = " << a << " N s/m, sphere " << ref;
    slopes.push_back(a);
  }
  const auto [lo, hi] = std::minmax_element(slopes.begin(), slopes.end());
  EXPECT_LT(*hi / *lo - 1.0, 0.05) << "slope over 3-24 m/s from " << *lo << " to " << *hi << " N s/m";
}

INSTANTIATE_TEST_SUITE_P(Contact, MeshConvergence,
                         ::testing::Values(MeshCase{Target::plane, 12}, MeshCase{Target::plane, 18}, MeshCase{Target::plane, 36},
                                           MeshCase{Target::mesh, 12}, MeshCase{Target::mesh, 18}, MeshCase{Target::mesh, 36},
                                           MeshCase{Target::block, 12}, MeshCase{Target::block, 18}, MeshCase{Target::block, 36}),
                         mesh_case_name);

TEST(MeshConvergence, ThesisBodyAndFaceOnAgainstEdgeOn) {
  // the thesis's 18 x 18 body: 367.29 N s/m (Figure 10.8); ours within 15 % (measured 401)
  const double a = median_slope(poly(uv_sphere(0.040, 18, 18)), 10.0, Target::plane, 25);
  EXPECT_NEAR(a / 367.29, 1.0, 0.15) << a;
  // A face-on and an edge-on cube of the same mass: the Hooke law of the thesis is a spring on the depth
  // (k from G and the equivalent radius), so at the same depth a face and an edge carry the same force and
  // the slopes agree. A contact whose stiffness grew with the contact area would need a law that reads
  // the patch (a Hertz-type law on the local curvature); the former p-norm depth made the face 2^(1/4)
  // stiffer than the edge for a reason that was not physical (the count of its vertices).
  const Shape cube = poly(box(0.0323, 0.0323, 0.0323));
  const Quat face = Quat::Identity(), edge(Eigen::AngleAxisd(M_PI / 4, Vec3::UnitX()));
  for (const double v : {3.0, 24.0}) {
    const double f = median_slope(cube, v, Target::plane, 1, &face), e = median_slope(cube, v, Target::plane, 1, &edge);
    EXPECT_NEAR(f / e, 1.0, 0.03) << v << " m/s: face-on " << f << ", edge-on " << e;
  }
}

TEST(FreeFall, MatchesTheAnalyticSolution) {
  SinterSteel s = sinter_steel(0.43);
  System sys(s.mats, make_contact_model("hooke"));
  const int t = sys.add_template(ParticleTemplate::make("40_sinter", s.sinter, sphere(0.04), 0.0, sys.materials()));
  sys.set_time_step(4e-5);
  sys.add_particle(t, Vec3(0, 0, 10), Vec3(1, 0, 2));
  sys.run(5000);
  const double time = sys.time();
  EXPECT_NEAR(sys.position(0).z(), 10 + 2 * time - 0.5 * 9.81 * time * time, 1e-9);
  EXPECT_NEAR(sys.position(0).x(), time, 1e-12);
  EXPECT_NEAR(sys.velocity(0).z(), 2 - 9.81 * time, 1e-10);
}

TEST(EnergyConservation, ElasticFrictionlessPolyhedronWithRotation) {
  // e = 1, mu = 0: a tumbling box bounces on a plate; kinetic + rotational + potential + elastic is conserved
  SinterSteel s = sinter_steel(1.0, 0.0, 0.0);
  System sys(s.mats, make_contact_model("hooke", "exact", "none"));
  const Shape shape = poly(box(0.03, 0.04, 0.05));
  const int t = sys.add_template(ParticleTemplate::make("40_box", s.sinter, shape, 0.0, sys.materials()));
  sys.add_wall(System::plane("plate", s.steel, Vec3::Zero(), Vec3::UnitZ()));
  sys.set_time_step(1e-6);
  sys.add_particle(t, Vec3(0, 0, 0.036), Vec3(0.1, 0, -1.0), Quat(Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized())),
                   Vec3(3, -5, 8));
  const double e0 = sys.energies().total();
  double peak = 0.0, worst = 0.0;
  for (int k = 0; k < 10000; ++k) {
    sys.step();
    peak = std::max(peak, sys.compressive_force(0));
    worst = std::max(worst, std::abs(sys.energies().total() / e0 - 1.0));  // at every step, during contacts too
  }
  EXPECT_GT(peak, 0.0);  // it did hit the plate (rotation changes there: kinetic energy moves between the parts)
  EXPECT_EQ(sys.energies().dissipated, 0.0);
  EXPECT_LT(worst, 1e-4);
}

TEST(Friction, BlockOnInclineSlidesOnlyAboveTheFrictionAngle) {
  // gravity tilted by theta is an incline; mu_s = 0.5 -> friction angle 26.57 deg
  for (double theta_deg : {24.0, 29.0}) {
    SinterSteel s = sinter_steel(0.43, 0.5, 0.0);
    System sys(s.mats, make_contact_model("hooke", "exact", "none"));
    const Shape shape = poly(box(0.04, 0.04, 0.02));
    const int t = sys.add_template(ParticleTemplate::make("40_block", s.sinter, shape, 0.0, sys.materials()));
    sys.add_wall(System::plane("incline", s.steel, Vec3::Zero(), Vec3::UnitZ()));
    const double th = theta_deg * M_PI / 180.0;
    sys.set_gravity(9.81 * Vec3(std::sin(th), 0, -std::cos(th)));
    sys.set_time_step(5e-6);
    sys.add_particle(t, Vec3(0, 0, 0.01001));
    sys.run(20000);  // settle 0.1 s
    const double x0 = sys.position(0).x();
    sys.run(40000);  // 0.2 s
    const double moved = sys.position(0).x() - x0;
    if (std::tan(th) < 0.5) {
      EXPECT_LT(std::abs(moved), 1e-5) << theta_deg;
    } else {
      const double a = 9.81 * (std::sin(th) - 0.5 * std::cos(th));
      const double v0 = sys.velocity(0).x() - a * 0.2;  // velocity at the start of the window
      EXPECT_NEAR(moved, v0 * 0.2 + 0.5 * a * 0.04, 0.03 * (v0 * 0.2 + 0.5 * a * 0.04)) << theta_deg;
    }
  }
}

TEST(Friction, SphereOnBeltReachesBeltSpeed) {
  SinterSteel s = sinter_steel(0.43, 0.5, 0.5);
  System sys(s.mats, make_contact_model("hooke"));
  const int t = sys.add_template(ParticleTemplate::make("40_sinter", s.sinter, sphere(0.04), 0.0, sys.materials()));
  Wall belt = System::plane("belt", s.steel, Vec3::Zero(), Vec3::UnitZ());
  belt.motion.kind = WallMotion::Kind::conveyor;
  belt.motion.velocity = Vec3(2.0, 0, 0);
  sys.add_wall(belt);
  sys.set_time_step(1e-5);
  sys.add_particle(t, Vec3(0, 0, 0.0199));
  sys.run(100000);  // 1 s
  EXPECT_NEAR(sys.velocity(0).x(), 2.0, 0.02);
  EXPECT_LT(sys.angular_velocity(0).norm(), 2.0);  // rolling friction has stopped the rolling
}

TEST(Stability, SharpPolyhedronOnBeltStaysBoundedWithHooke) {
  // the Hertz-Mindlin explosion of Figure 10.7 must not happen with Hooke: a coarse polyhedron carried 3 s
  SinterSteel s = sinter_steel(0.43);
  System sys(s.mats, make_contact_model("hooke"));
  const Shape shape = poly(uv_sphere(0.04, 6, 4));
  const int t = sys.add_template(ParticleTemplate::make("40_coarse", s.sinter, shape, 0.0, sys.materials()));
  Wall belt = System::plane("belt", s.steel, Vec3::Zero(), Vec3::UnitZ());
  belt.motion.kind = WallMotion::Kind::conveyor;
  belt.motion.velocity = Vec3(1.5, 0, 0);
  sys.add_wall(belt);
  sys.set_time_step(5e-6);
  sys.add_particle(t, Vec3(0, 0, 0.03), Vec3::Zero(), Quat(Eigen::AngleAxisd(0.3, Vec3(1, 0, 1).normalized())));
  double zmax = 0.0, vmax = 0.0;
  for (int k = 0; k < 600000; ++k) {
    sys.step();
    zmax = std::max(zmax, sys.position(0).z());
    vmax = std::max(vmax, sys.velocity(0).norm());
  }
  EXPECT_LT(zmax, 0.031);
  EXPECT_LT(vmax, 1.6);
  EXPECT_NEAR(sys.velocity(0).x(), 1.5, 0.05);
}

TEST(TimeStep, RefusedWhenItCannotResolveAContact) {
  SinterSteel s = sinter_steel(0.43);
  System sys(s.mats, make_contact_model("hooke"));
  sys.add_template(ParticleTemplate::make("40_sinter", s.sinter, sphere(0.04), 0.0, sys.materials()));
  sys.add_wall(System::plane("plate", s.steel, Vec3::Zero(), Vec3::UnitZ()));
  try {
    sys.set_time_step(1e-3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contact time"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(sys.set_time_step(5e-6).empty());
}

}  // namespace

namespace {

TEST(NarrowPhase, GjkAgreesWithSeparationOfBoxes) {
  const TriMesh b = box(1, 1, 1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int agree = 0, total = 0;
  for (int k = 0; k < 400; ++k) {
    // axis-aligned unit cubes: they overlap iff every centre difference is below 1
    const Vec3 off(1.6 * u(rng), 1.6 * u(rng), 1.6 * u(rng));
    std::vector<Vec3> a = b.vertices, c = b.vertices;
    for (Vec3& v : c) v += off;
    const bool truth = std::abs(off.x()) < 1 && std::abs(off.y()) < 1 && std::abs(off.z()) < 1;
    agree += gjk_intersect(a, c) == truth ? 1 : 0;
    ++total;
  }
  EXPECT_EQ(agree, total);
}

TEST(NarrowPhase, FaceOnFaceBoxesGiveExactDepthAndNormal) {
  const TriMesh b = box(0.04, 0.04, 0.02);
  const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(b);
  std::vector<Vec3> vi, vj, ni, nj;
  for (const Vec3& v : p.vertices()) {
    vj.push_back(v);
    vi.push_back(v + Vec3(0.005, 0, 0.02 - 1e-4));  // i stacked on j, overlap 0.1 mm, shifted 5 mm
  }
  ni = nj = p.face_normals();
  ContactPoint c;
  ASSERT_TRUE(polyhedron_polyhedron(vi, p.mesh(), ni, vj, p.mesh(), nj, c));
  EXPECT_NEAR(c.normal.z(), 1.0, 1e-9);       // EPA: exact depth and normal
  EXPECT_NEAR(c.overlap, 1e-4, 1e-12);
  EXPECT_GT(c.point.x(), -0.015 - 1e-12);      // inside the overlapping part of the faces
  EXPECT_LT(c.point.x(), 0.02 + 1e-12);
  EXPECT_NEAR(c.point.z(), 0.01 - 0.5e-4, 1e-9);
  // apart by 0.1 mm: no contact; an edge-edge crossing: exact depth
  for (Vec3& v : vi) v.z() += 2e-4;
  EXPECT_FALSE(polyhedron_polyhedron(vi, p.mesh(), ni, vj, p.mesh(), nj, c));
}

TEST(Contacts, TwoSpheresCollideWithTheConfiguredRestitution) {
  SinterSteel s = sinter_steel(0.43);
  System sys(s.mats, make_contact_model("hooke", "exact", "none"));
  const int t = sys.add_template(ParticleTemplate::make("40_sinter", s.sinter, sphere(0.04), 0.0, sys.materials()));
  sys.set_gravity(Vec3::Zero());
  sys.set_time_step(1e-6);
  sys.add_particle(t, Vec3(-0.021, 0, 0), Vec3(1, 0, 0));
  sys.add_particle(t, Vec3(0.021, 0, 0), Vec3(-1, 0, 0));
  sys.run(10000);
  EXPECT_NEAR(sys.velocity(1).x() - sys.velocity(0).x(), 2.0 * 0.75, 2e-3);  // sinter-sinter e = 0.75
  EXPECT_NEAR(sys.velocity(0).x() + sys.velocity(1).x(), 0.0, 1e-12);       // momentum
}

TEST(Contacts, PolyhedraCollideConservingMomentumAndEnergyWhenElastic) {
  SinterSteel s = sinter_steel(1.0, 0.0, 0.0);
  s.mats.set_pair(s.sinter, s.sinter, 1.0, 0.0, 0.0);
  System sys(s.mats, make_contact_model("hooke", "exact", "none"));
  const int t = sys.add_template(ParticleTemplate::make("40_sinter", s.sinter, poly(uv_sphere(0.04, 10, 8)), 0.0, sys.materials()));
  const int u = sys.add_template(ParticleTemplate::make("20_sinter", s.sinter, sphere(0.02), 0.0, sys.materials()));
  sys.set_gravity(Vec3::Zero());
  sys.set_time_step(1e-6);
  sys.add_particle(t, Vec3(-0.021, 0.003, 0), Vec3(1, 0, 0), Quat(Eigen::AngleAxisd(0.3, Vec3::UnitY())));
  sys.add_particle(t, Vec3(0.021, 0, 0.002), Vec3(-1, 0, 0), Quat(Eigen::AngleAxisd(1.1, Vec3::UnitZ())));
  sys.add_particle(u, Vec3(0, 0.06, 0), Vec3(0, -1.5, 0));
  Vec3 p0 = Vec3::Zero();
  for (std::size_t i = 0; i < 3; ++i) p0 += sys.particle_template(sys.template_of(i)).mass * sys.velocity(i);
  const double e0 = sys.energies().total();
  double worst = 0.0;
  std::size_t max_contacts = 0;
  for (int k = 0; k < 60000; ++k) {
    sys.step();
    worst = std::max(worst, std::abs(sys.energies().total() / e0 - 1.0));
    max_contacts = std::max(max_contacts, sys.contact_count());
  }
  Vec3 p1 = Vec3::Zero();
  for (std::size_t i = 0; i < 3; ++i) p1 += sys.particle_template(sys.template_of(i)).mass * sys.velocity(i);
  EXPECT_GE(max_contacts, 1u);
  EXPECT_LT((p1 - p0).norm(), 1e-12);
  EXPECT_LT(worst, 1e-4);
  // they bounced apart
  EXPECT_LT(sys.velocity(0).x(), 0.0);
}

}  // namespace

namespace {

/// A small mixed pile on a belt: spheres and polyhedra with friction and rolling friction.
System pile(int n) {
  SinterSteel s = sinter_steel(0.43);
  System sys(s.mats, make_contact_model("hooke"));
  const int a = sys.add_template(ParticleTemplate::make("40_poly", s.sinter, poly(uv_sphere(0.04, 8, 6)), 0.0, sys.materials()));
  const int b = sys.add_template(ParticleTemplate::make("25_sphere", s.sinter, sphere(0.025), 0.0, sys.materials()));
  Wall belt = System::plane("belt", s.steel, Vec3::Zero(), Vec3::UnitZ());
  belt.motion.kind = WallMotion::Kind::conveyor;
  belt.motion.velocity = Vec3(1.0, 0, 0);
  sys.add_wall(belt);
  sys.set_time_step(5e-6);
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const Vec3 x(0.045 * (k % 3), 0.045 * ((k / 3) % 3), 0.03 + 0.045 * (k / 9));
    sys.add_particle(k % 2 ? b : a, x, Vec3(0, 0, -0.5), Quat(g(rng), g(rng), g(rng), g(rng)).normalized());
  }
  return sys;
}

/// The message of the SimulationError that running `sys` for `steps` throws (empty: none thrown).
std::string guard_message(System& sys, int steps) {
  try {
    sys.run(steps);
  } catch (const SimulationError& e) {
    return e.what();
  }
  return {};
}

/// `into` given the state of `from` through a checkpoint file `name` in the temporary directory.
void restore_through_file(const System& from, System& into, const std::string& name) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  {
    st::core::Hdf5Writer w(path);
    from.save_state(w, "/state");
    w.commit();
  }
  st::core::Hdf5Reader r(path);
  into.load_state(r, "/state");
}

TEST(Guards, AnOverlapBeyondTheGuardStopsTheRunNamingTheContact) {
  // polyhedra pressed together: the contact opens shallow and deepens while it goes on (its laws run in the
  // narrow phase, here forced onto the threads), on one thread and on two; a sphere pressed into a plane
  for (int threads : {1, 2}) {
    SinterSteel s = sinter_steel(0.43);
    System sys(s.mats, make_contact_model("hooke"));
    const int t = sys.add_template(ParticleTemplate::make("40_poly", s.sinter, poly(uv_sphere(0.04, 10, 8)), 0.0, sys.materials()));
    sys.set_gravity(Vec3::Zero());
    sys.set_time_step(1e-6);
    sys.set_threads(threads);
    sys.set_parallel_threshold(0);
    sys.set_max_overlap_fraction(0.01);
    sys.add_particle(t, Vec3(-0.0201, 0, 0), Vec3(3, 0, 0));
    sys.add_particle(t, Vec3(0.0201, 0, 0), Vec3(-3, 0, 0));
    const std::string m = guard_message(sys, 20000);
    EXPECT_NE(m.find("of particle 1 (40_poly) with particle 2 exceeds 1 % of its contact radius"), std::string::npos)
        << threads << " threads: " << m;
    EXPECT_GT(sys.steps(), 10u) << "the contact went on before it got too deep";
  }
  SinterSteel s = sinter_steel(0.43);
  System sys(s.mats, make_contact_model("hooke"));
  const int t = sys.add_template(ParticleTemplate::make("40_sphere", s.sinter, sphere(0.04), 0.0, sys.materials()));
  sys.add_wall(System::plane("plate", s.steel, Vec3::Zero(), Vec3::UnitZ()));
  sys.set_gravity(Vec3::Zero());
  sys.set_time_step(1e-6);
  sys.set_max_overlap_fraction(0.01);
  sys.add_particle(t, Vec3(0, 0, 0.0201), Vec3(0, 0, -5));
  const std::string m = guard_message(sys, 20000);
  EXPECT_NE(m.find("of particle 1 (40_sphere) with wall plate exceeds 1 %"), std::string::npos) << m;
}

TEST(Contacts, TheContactsKeptAreExactlyThoseThatTouch) {
  // the history map is swept only in steps where a contact ended (a count of the touched ones decides):
  // at every step it must hold exactly the touching pairs and wall contacts, as a fresh narrow phase sees them
  System sys = pile(18);
  std::size_t ended = 0, last = 0;
  for (int k = 0; k < 300; ++k) {
    sys.run(20);
    const std::vector<System::Overlap> touching = sys.overlaps(0.0);
    ASSERT_EQ(sys.contact_count(), touching.size()) << "after step " << sys.steps();
    // the census (bench-drop --timing) counts the same contacts by kind
    const System::ContactCensus census = sys.census();
    const auto with_walls = static_cast<std::size_t>(std::count_if(touching.begin(), touching.end(), [](const System::Overlap& o) { return o.j < 0; }));
    ASSERT_EQ(census.wall_contacts, with_walls) << "after step " << sys.steps();
    ASSERT_EQ(census.pair_contacts, touching.size() - with_walls) << "after step " << sys.steps();
    ASSERT_GE(census.listed_pairs, census.pair_contacts) << "every touching pair is a listed one";
    if (sys.contact_count() < last) ++ended;
    last = sys.contact_count();
  }
  EXPECT_GT(ended, 3u) << "contacts began and ended in this run";
}

TEST(Contacts, ThePairContactsAreThoseANarrowPhaseWithoutWarmStartsFinds) {
  // a pair keeps from step to step its separating direction, its enclosing tetrahedron and its climbs'
  // starts (PairWarmStart), and a patch's vertices are proved outside by a climb over the planes (Planes::
  // violated): every 25 steps of a settling, spinning pile of polyhedra the system's pair contacts must be
  // exactly the pairs a narrow phase without any warm start finds touching at the same poses
  SinterSteel s = sinter_steel(0.43);
  System sys(s.mats, make_contact_model("hooke"));
  const ConvexPolyhedron shape = ConvexPolyhedron::from_mesh(uv_sphere(0.04, 10, 11));
  const int t = sys.add_template(ParticleTemplate::make("40_poly", s.sinter, poly(uv_sphere(0.04, 10, 11)), 0.0, sys.materials()));
  sys.add_wall(System::plane("plate", s.steel, Vec3::Zero(), Vec3::UnitZ()));
  sys.set_time_step(5e-6);
  std::mt19937 rng(21);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 36; ++k) {
    const Vec3 x(0.043 * (k % 3), 0.043 * ((k / 3) % 3), 0.025 + 0.043 * (k / 9));
    sys.add_particle(t, x, Vec3(0.2 * g(rng), 0.2 * g(rng), -0.5), Quat(g(rng), g(rng), g(rng), g(rng)).normalized(),
                     Vec3(20 * g(rng), 20 * g(rng), 20 * g(rng)));
  }
  std::size_t contacts = 0;
  for (int k = 0; k < 400; ++k) {
    sys.run(25);
    std::size_t touching = 0;
    for (std::size_t i = 0; i < sys.size(); ++i)
      for (std::size_t j = i + 1; j < sys.size(); ++j) {
        ContactPoint cp;
        const Mat3 ri = sys.orientation(i).toRotationMatrix(), rj = sys.orientation(j).toRotationMatrix();
        touching += polyhedron_polyhedron(shape, ri, sys.position(i), shape, rj, sys.position(j), cp);
      }
    const System::ContactCensus census = sys.census();
    ASSERT_EQ(census.pair_contacts, touching) << "after step " << sys.steps();
    contacts += touching;
  }
  EXPECT_GT(contacts, 300u) << "the pile has contacts";
}

TEST(Contacts, AProbeOfTheOverlapsLeavesTheRunAsItWas) {
  // overlaps() evaluates the contacts on a copy; the copy once kept the original's wall-contact links
  // (pointers into the original's histories) when its evaluation rebuilt the pair list, and advanced the
  // original's tangential springs: the probed run left the unprobed one at step 3502
  System probed = pile(18), plain = pile(18);
  for (int k = 0; k < 60; ++k) {
    probed.run(100);
    plain.run(100);
    (void)probed.overlaps(0.0);
  }
  for (std::size_t i = 0; i < plain.size(); ++i) {
    EXPECT_EQ(probed.position(i), plain.position(i)) << i;
    EXPECT_EQ(probed.angular_momentum(i), plain.angular_momentum(i)) << i;
  }
}

TEST(Threads, ThePhaseTimerAccountsForTheStepsWallTime) {
  System sys = pile(18);
  sys.run(2000);
  EXPECT_EQ(sys.phase_times().total(), 0.0) << "off by default";
  // every moment of a step is booked to one phase: the sum is the loop's wall time less the loop itself. A
  // run of 0.1 s on a loaded machine can lose a time slice in the loop's own few instructions, so the
  // first of up to five runs that books 90 % is checked (a phase left unbooked fails all five)
  double wall = 0.0;
  for (int attempt = 0; attempt < 5; ++attempt) {
    sys.set_timing(true);  // (resets the times)
    const auto t0 = std::chrono::steady_clock::now();
    sys.run(6000);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (sys.phase_times().total() > 0.9 * wall) break;
  }
  const System::PhaseTimes& p = sys.phase_times();
  for (double t : {p.pair_list, p.poses, p.pair_contacts, p.open_pairs, p.wall_contacts, p.open_walls, p.laws, p.sums, p.end_contacts,
                   p.integration, p.guards})
    EXPECT_GE(t, 0.0);
  EXPECT_GT(p.pair_contacts, 0.0);
  EXPECT_GT(p.integration, 0.0);
  EXPECT_LE(p.total(), wall);
  EXPECT_GT(p.total(), 0.9 * wall);
  const std::string table = st::dem::phase_table(p);
  EXPECT_NE(table.find("pair narrow phase"), std::string::npos);
  EXPECT_NE(table.find("loads reset and summed"), std::string::npos);
  sys.set_timing(false);
  EXPECT_EQ(sys.phase_times().total(), 0.0);
}

TEST(Checkpoint, ACopyMadeWithLiveContactsStepsAsTheOriginal) {
  // pair contacts keep pointers to their histories; a copy must use its own (it would otherwise advance
  // the original's springs, and both would drift apart from the run that was not copied)
  System original = pile(18), reference = pile(18);
  original.run(20000);
  while (original.contact_count() < 6 && original.steps() < 60000) original.step();
  reference.run(original.steps());
  ASSERT_GE(original.contact_count(), 6u);
  auto copy = std::make_unique<System>(original);
  copy->set_threads(2);
  copy->set_parallel_threshold(0);
  copy->run(3000);
  original.run(3000);
  reference.run(3000);
  System second(*copy);
  copy.reset();  // the copy's copy outlives the map it was made from
  second.run(2000);
  original.run(2000);
  reference.run(2000);
  for (std::size_t i = 0; i < reference.size(); ++i) {
    EXPECT_EQ(original.position(i), reference.position(i)) << i;
    EXPECT_EQ(second.position(i), reference.position(i)) << i;
    EXPECT_EQ(second.angular_momentum(i), reference.angular_momentum(i)) << i;
  }
}

TEST(Checkpoint, RestartContinuesExactlyAsTheUninterruptedRun) {
  // checkpoint at a step with live contacts (their histories must survive)
  System first = pile(12);
  first.run(10000);
  while (first.contact_count() == 0 && first.steps() < 30000) first.step();
  System full = pile(12);
  full.run(first.steps() + 4000);
  System second = pile(12);
  restore_through_file(first, second, "st_dem_checkpoint.h5");
  EXPECT_GT(first.contact_count(), 0u);
  EXPECT_EQ(second.contact_count(), first.contact_count());
  second.run(4000);
  ASSERT_EQ(second.size(), full.size());
  for (std::size_t i = 0; i < full.size(); ++i) {
    EXPECT_EQ(second.id(i), full.id(i));
    EXPECT_EQ(second.position(i), full.position(i)) << i;  // bit for bit
    EXPECT_EQ(second.velocity(i), full.velocity(i)) << i;
    EXPECT_EQ(second.angular_momentum(i), full.angular_momentum(i)) << i;
  }
  EXPECT_EQ(second.time(), full.time());
}

TEST(Pile, SettlesOnTheBeltWithoutExploding) {
  System sys = pile(18);
  double vmax = 0.0;
  for (int k = 0; k < 40000; ++k) {
    sys.step();
    if (k > 20000)
      for (std::size_t i = 0; i < sys.size(); ++i) vmax = std::max(vmax, sys.velocity(i).norm());
  }
  EXPECT_LT(vmax, 1.5);  // nothing flies off faster than the belt could make it
  for (std::size_t i = 0; i < sys.size(); ++i) EXPECT_GT(sys.position(i).z(), 0.0);
}

}  // namespace

#include <fstream>
#include <regex>
#include <tuple>

#include <fmt/format.h>

#include "core/config.hpp"
#include "dem/scenario.hpp"
#include "dem_test_util.hpp"
#include "test_util.hpp"

namespace {

std::string source(const std::string& rel) { return std::string(SINTERTWIN_SOURCE_DIR) + "/" + rel; }

// One driver over tests/data/dem/bad_*.yaml: the first line says "# expect: LINE:COL substring".
TEST(Scenario, MalformedFilesGiveLocatedErrors) {
  // loaded and built: set-up errors found when the factories place their particles are located too
  const std::size_t cases =
      st::test::check_malformed_files(source("tests/data/dem"), [](const std::string& f) { (void)Scenario::load(f).build(); });
  EXPECT_GE(cases, 11u);
}

TEST(Scenario, ParameterFilesOfTheThesisTablesLoad) {
  // Tables 10.1/10.2 and 11.3/11.4 as shipped, read through a scenario that names them
  for (const auto& [file, material, wall, e, mu] :
       {std::tuple{"configs/dem/thesis_ch10.yaml", "sinter_C", "steel", 0.43, 0.839},
        std::tuple{"configs/dem/thesis_ch11.yaml", "sinter_B", "flowscrape", 0.49, 0.7}}) {
    const std::string text = fmt::format(
        "name: t\nduration: 1 ms\ntime_step: 5e-6 s\nparameters: {}\ntemplates:\n"
        "  - {{name: 40_x, material: {}, shape: {{type: sphere, diameter: 40 mm}}}}\n",
        source(file), material);
    const std::string path = (std::filesystem::temp_directory_path() / "st_params_scenario.yaml").string();
    std::ofstream(path) << text;
    const Scenario sc = Scenario::load(path);
    const PairParameters& p = sc.materials.pair(sc.materials.find(material), sc.materials.find(wall));
    EXPECT_DOUBLE_EQ(p.restitution, e) << file;
    EXPECT_DOUBLE_EQ(p.static_friction, mu) << file;
  }
  // an error inside a parameter file names that file, its line and column
  try {
    Scenario::load(source("tests/data/dem/parameters/uses_typo.yaml"));
    ADD_FAILURE() << "loaded";
  } catch (const st::core::ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("typo.yaml:4:"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("shear_modulus"), std::string::npos) << err.what();
  }
}

TEST(Scenario, ImpactExampleRunsAndRestartsExactly) {
  // the shipped Figure 10.4 scenario: rebound close to the configured sinter-steel restitution
  const std::string dir = (std::filesystem::temp_directory_path() / "st_dem_scenario").string();
  Scenario s = Scenario::load(source("examples/impact_test/impact_test.yaml"));
  s.vtk = false;
  const DemRunSummary full = run_scenario(s, dir + "/full", nullptr);
  EXPECT_EQ(full.particles, 25u);
  const double ke_in = 25 * 0.5 * 0.047 * 100.0;
  const double e = std::sqrt(full.energies.kinetic / ke_in);
  EXPECT_NEAR(e, 0.43, 0.06);
  EXPECT_GT(full.max_compressive_force, 1000.0);
  // half, then a restart for the other half: the same final state as the full run
  Scenario half = s;
  half.duration = 0.5 * s.duration;
  run_scenario(half, dir + "/a", nullptr);
  run_scenario(half, dir + "/b", nullptr, dir + "/a/results.h5");
  st::core::Hdf5Reader ra(dir + "/full/results.h5"), rb(dir + "/b/results.h5");
  EXPECT_EQ(ra.doubles("/checkpoint/position"), rb.doubles("/checkpoint/position"));
  EXPECT_EQ(ra.doubles("/checkpoint/velocity"), rb.doubles("/checkpoint/velocity"));
  EXPECT_EQ(ra.doubles("/checkpoint/clock")[0], rb.doubles("/checkpoint/clock")[0]);
  // the snapshots read back
  EXPECT_EQ(ra.u64("/snapshots/000000/id").size(), 25u);
  EXPECT_EQ(ra.doubles("/series/time").size(), ra.doubles("/series/kinetic_energy").size());
}

}  // namespace

namespace {

TEST(Threads, TheTeamRunsEveryShareOnItsOwnThreadAndPassesOnExceptions) {
  for (int size : {1, 2, 3}) {
    ThreadTeam team(size);
    ASSERT_EQ(team.size(), size);
    // many short jobs in a row (the steps' hand-offs): each share once per job, each on its own thread,
    // share 0 on the caller; the results written by the workers are seen after run returns
    std::vector<long> sum(static_cast<std::size_t>(size), 0);
    std::vector<std::thread::id> who(static_cast<std::size_t>(size));
    for (int job = 1; job <= 5000; ++job)
      team.run([&](int t) {
        sum[static_cast<std::size_t>(t)] += job;
        who[static_cast<std::size_t>(t)] = std::this_thread::get_id();
      });
    for (int t = 0; t < size; ++t) EXPECT_EQ(sum[static_cast<std::size_t>(t)], 5000L * 5001L / 2) << size << " threads, share " << t;
    EXPECT_EQ(who[0], std::this_thread::get_id());
    for (int t = 1; t < size; ++t)
      for (int u = 0; u < t; ++u) EXPECT_NE(who[static_cast<std::size_t>(t)], who[static_cast<std::size_t>(u)]);
    // a pause longer than the spin: the workers sleep, and the next job wakes them
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::atomic<int> ran{0};
    team.run([&](int) { ran.fetch_add(1); });
    EXPECT_EQ(ran.load(), size);
    // an exception on any thread comes back from run (the lowest share's first), after every share ended;
    // the team works on after it
    for (int bad = 0; bad < size; ++bad) {
      ran = 0;
      try {
        team.run([&](int t) {
          ran.fetch_add(1);
          if (t >= bad) throw std::runtime_error("share " + std::to_string(t));
        });
        ADD_FAILURE() << "no exception";
      } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()), "share " + std::to_string(bad));
      }
      EXPECT_EQ(ran.load(), size);
      ran = 0;
      team.run([&](int) { ran.fetch_add(1); });
      EXPECT_EQ(ran.load(), size);
    }
  }
  EXPECT_THROW(ThreadTeam(0), std::invalid_argument);
}

TEST(Threads, SerialAndThreadedRunsGiveTheSameTrajectories) {
  // one, two and three threads (three shares on a two-core machine: the shares then move with the measured
  // times as they would anywhere): trajectories, the dissipation ledger and the belt's loads bit for bit
  System one = pile(18);
  one.set_threads(1);
  one.run(15000);
  for (int threads : {2, 3}) {
    System many = pile(18);
    many.set_threads(threads);
    many.set_parallel_threshold(0);  // thread even this small pile
    // (in chunks: the step's largest compressive force, found by the threads where they summed the forces,
    // is the largest of the particles' at every thousandth step; some of them while the pile is pressed)
    int pressed = 0;
    for (int chunk = 0; chunk < 15; ++chunk) {
      many.run(1000);
      double cf_max = 0.0;
      for (std::size_t i = 0; i < many.size(); ++i) cf_max = std::max(cf_max, many.compressive_force(i));
      EXPECT_EQ(many.max_compressive_force(), cf_max) << threads << " threads, chunk " << chunk;
      pressed += cf_max > 0.0;
    }
    EXPECT_GT(pressed, 0) << threads;
    for (std::size_t i = 0; i < one.size(); ++i) {
      EXPECT_EQ(one.position(i), many.position(i)) << threads << " threads, particle " << i;
      EXPECT_EQ(one.angular_momentum(i), many.angular_momentum(i)) << threads << " threads, particle " << i;
      EXPECT_EQ(one.force(i), many.force(i)) << threads << " threads, particle " << i;
    }
    EXPECT_EQ(one.energies().dissipated, many.energies().dissipated) << threads;
    EXPECT_EQ(one.energies().wall_work, many.energies().wall_work) << threads;
    EXPECT_EQ(one.wall(0).impulse, many.wall(0).impulse) << threads;  // the belt's load summed over every step
    EXPECT_EQ(one.wall(0).angular_impulse, many.wall(0).angular_impulse) << threads;
    EXPECT_GT(many.energies().dissipated, 0.0);
    EXPECT_GT(many.wall(0).impulse.norm(), 0.0);
    EXPECT_EQ(one.max_compressive_force(), many.max_compressive_force()) << threads;
  }
}

/// Flags the particles pressed above `force` or lower than `z`, the kind of test the observers run.
struct PressedOrLow final : ParticleWatch {
  double force = 0.0, z = 0.0;  // [N], [m]
  bool pressed_or_low(const System& s, std::size_t i) const { return s.compressive_force(i) > force || s.position(i).z() < z; }
  void flag(const System& s, std::size_t lo, std::size_t hi, std::vector<std::size_t>& flagged) const override {
    for (std::size_t i = lo; i < hi; ++i)
      if (pressed_or_low(s, i)) flagged.push_back(i);
  }
};

TEST(Threads, AWatchFlagsOnTheThreadsWhatAPassOverTheParticlesWould) {
  // after every step the watch's indices are those a serial pass over the particles finds, in ascending
  // order, on one, two and three threads; none before a step, after an edit or once the watch has ended
  for (int threads : {1, 2, 3}) {
    System s = pile(18);
    s.set_threads(threads);
    s.set_parallel_threshold(0);
    auto watch = std::make_shared<PressedOrLow>();
    watch->force = 0.5;
    watch->z = 0.06;
    const std::size_t k = s.add_watch(watch);
    EXPECT_EQ(s.watched(k), nullptr) << "no step yet";
    std::size_t flagged = 0, steps_with_flags = 0;
    for (int step = 0; step < 6000; ++step) {
      s.step();
      const std::vector<std::size_t>* got = s.watched(k);
      ASSERT_NE(got, nullptr) << threads << " threads, step " << step;
      std::vector<std::size_t> want;
      for (std::size_t i = 0; i < s.size(); ++i)
        if (watch->pressed_or_low(s, i)) want.push_back(i);
      ASSERT_EQ(*got, want) << threads << " threads, step " << step;
      EXPECT_EQ(s.watched_size(), s.size());
      flagged += want.size();
      steps_with_flags += !want.empty() && want.size() < s.size();
    }
    EXPECT_GT(steps_with_flags, 1000u) << "the watch told some particles from others";
    EXPECT_GT(flagged, 0u);
    // an edit of the particles makes the flags stale; an added particle is outside them
    s.add_particle(0, Vec3(0.0, 0.0, 1.0));
    EXPECT_NE(s.watched(k), nullptr) << "an addition keeps the flags of the particles before it";
    EXPECT_EQ(s.watched_size() + 1, s.size());
    s.remove_particle(s.id(0));
    EXPECT_EQ(s.watched(k), nullptr) << "a removal makes them stale";
    s.step();
    EXPECT_NE(s.watched(k), nullptr);
    s.move_free_particle(s.size() - 1, Vec3(0.0, 0.0, 0.9), Vec3::Zero());
    EXPECT_EQ(s.watched(k), nullptr) << "so does a move";
    // the system holds the watch weakly: once its owner lets go, it is neither tested nor reported
    const std::size_t k2 = s.add_watch(std::make_shared<PressedOrLow>());
    s.step();
    EXPECT_NE(s.watched(k), nullptr);
    EXPECT_EQ(s.watched(k2), nullptr) << "ended with its last owner";
    watch.reset();
    s.step();
    EXPECT_EQ(s.watched(k), nullptr);
  }
  System s = pile(3);
  EXPECT_THROW(s.add_watch(nullptr), std::invalid_argument);
}

TEST(SpatialOrder, SlabsAlongTheWidestHorizontalAxisTheVerticalLast) {
  // 300 points in a box 0.3 m along x, 1 m along y, 0.5 m high
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> x(300);
  for (Vec3& p : x) p = Vec3(0.3 * u(rng), u(rng), 0.5 * u(rng));
  EXPECT_EQ(spatial_axes(x, Vec3(0, 0, -9.81)), (std::array<int, 3>{1, 0, 2})) << "y (widest across gravity), x, z";
  EXPECT_EQ(spatial_axes(x, Vec3(-9.81, 0, 0)), (std::array<int, 3>{1, 2, 0})) << "gravity along x: x last";
  EXPECT_EQ(spatial_axes(x, Vec3::Zero()), (std::array<int, 3>{1, 2, 0})) << "no gravity: by extent";
  const double cell = 0.1;
  const std::vector<std::size_t> order = spatial_order(x, Vec3(0, 0, -9.81), cell);
  std::vector<std::size_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], k) << "a permutation";
  auto key = [&](std::size_t i) {
    return std::array<double, 4>{std::floor(x[i].y() / cell), std::floor(x[i].x() / cell), std::floor(x[i].z() / cell), static_cast<double>(i)};
  };
  for (std::size_t k = 1; k < order.size(); ++k) EXPECT_LT(key(order[k - 1]), key(order[k])) << k;
  // the halves of the order are slabs across y: no cell of the first lies beyond a cell of the second
  double first_max = -1e9, second_min = 1e9;
  for (std::size_t k = 0; k < order.size(); ++k)
    (k < order.size() / 2 ? first_max : second_min) =
        k < order.size() / 2 ? std::max(first_max, key(order[k])[0]) : std::min(second_min, key(order[k])[0]);
  EXPECT_LE(first_max, second_min);
  EXPECT_EQ(spatial_order(x, Vec3(0, 0, -9.81), cell), order) << "a function of its input";
}

TEST(Threads, ASpatialSortKeepsTheContactsAndTheRunRepeatableOnAnyThreads) {
  // sorted every 97 steps: the same contacts as a fresh narrow phase sees, the same trajectories (by id) on
  // one and two threads, the unsorted run's to round-off (the sums' terms come in another order), and a
  // restart between two sorts continues bit for bit
  auto sorted = [](int threads) {
    System s = pile(18);
    s.set_sort_interval(97, 1);
    s.set_threads(threads);
    s.set_parallel_threshold(0);
    return s;
  };
  System plain = pile(18), one = sorted(1), two = sorted(2);
  plain.set_sort_interval(0);
  bool reordered = false;
  std::size_t most = 0;
  // 30 000 steps: the bodies, dropped from 3 to 12 cm, land and pile up on the belt from about step 20 000
  for (int k = 0; k < 300; ++k) {
    plain.run(100);
    one.run(100);
    two.run(100);
    ASSERT_EQ(one.contact_count(), one.overlaps(0.0).size()) << "after step " << one.steps();
    for (std::size_t i = 0; i < one.size(); ++i) reordered = reordered || one.id(i) != plain.id(i);
    most = std::max(most, one.contact_count());
  }
  EXPECT_TRUE(reordered) << "the sort changed the order";
  EXPECT_GE(most, 4u) << "contacts went on across sorts";
  EXPECT_EQ(one.contact_count(), plain.contact_count());
  for (std::size_t i = 0; i < one.size(); ++i) {
    const std::uint64_t id = one.id(i);
    EXPECT_EQ(one.position(i), two.position(two.index_of(id))) << "particle " << id;
    EXPECT_EQ(one.angular_momentum(i), two.angular_momentum(two.index_of(id))) << "particle " << id;
    EXPECT_LT((one.position(i) - plain.position(plain.index_of(id))).norm(), 1e-9) << "particle " << id;
    EXPECT_LT((one.velocity(i) - plain.velocity(plain.index_of(id))).norm(), 1e-6) << "particle " << id;
  }
  EXPECT_NEAR(one.energies().dissipated, plain.energies().dissipated, 1e-9 * plain.energies().dissipated);
  EXPECT_EQ(one.energies().dissipated, two.energies().dissipated);
  // a checkpoint 50 steps after a sort, read into a fresh system, continues across the next sorts
  System full = sorted(1);
  full.run(30000 + 2 * 97 * 3);
  one.run(50 + 97 * 310 - 30000);  // to step 97 x 310 + 50
  System again = sorted(1);
  restore_through_file(one, again, "st_dem_sorted_checkpoint.h5");
  again.run(full.steps() - again.steps());
  ASSERT_EQ(again.size(), full.size());
  for (std::size_t i = 0; i < full.size(); ++i) {
    EXPECT_EQ(again.id(i), full.id(i));
    EXPECT_EQ(again.position(i), full.position(i)) << i;
    EXPECT_EQ(again.angular_momentum(i), full.angular_momentum(i)) << i;
  }
}

TEST(Threads, TheOwnerSharesAreWholeBlocksAndFollowTheMeasuredCost) {
  for (std::size_t n : {1u, 7u, 64u, 1000u, 4097u}) {
    OwnerSplit split;
    split.set_shares(3);
    std::vector<std::size_t> cut;
    split.cuts(n, cut);
    ASSERT_EQ(cut.size(), 4u);
    EXPECT_EQ(cut.front(), 0u);
    EXPECT_EQ(cut.back(), n);
    const std::size_t b = OwnerSplit::block_size(n);
    EXPECT_LE((n + b - 1) / b, 64u) << n;
    for (std::size_t t = 1; t < 3; ++t) {
      EXPECT_LE(cut[t - 1], cut[t]) << n;
      EXPECT_EQ(cut[t] % b, 0u) << n;
    }
  }
  // a pile at one end of the index range: the first 200 of 1000 particles cost ten times the others; the
  // shares start equal and move toward equal cost (within one block of 16 particles, 2 % of the total)
  const std::size_t n = 1000;
  auto cost = [](std::size_t lo, std::size_t hi) {
    double c = 0.0;
    for (std::size_t i = lo; i < hi; ++i) c += i < 200 ? 10e-6 : 1e-6;
    return c;
  };
  const double total = cost(0, n);
  OwnerSplit split;
  split.set_shares(2);
  std::vector<std::size_t> cut;
  split.cuts(n, cut);
  EXPECT_EQ(cut[1], 512u);  // 32 of 63 blocks of 16
  EXPECT_GT(cost(0, cut[1]) / total, 0.8);
  for (int step = 0; step < 200; ++step) {
    split.cuts(n, cut);
    for (std::size_t t = 0; t < 2; ++t) split.record(t, cost(cut[t], cut[t + 1]));
    split.rebalance();
  }
  split.cuts(n, cut);
  EXPECT_NEAR(cost(0, cut[1]) / total, 0.5, 0.03) << cut[1];
  // too little booked to tell: nothing moves
  const std::vector<double> before = split.fractions();
  split.record(0, 1e-9);
  split.rebalance();
  EXPECT_EQ(split.fractions(), before);
  // a new share count starts equal again
  split.set_shares(4);
  EXPECT_EQ(split.fractions(), (std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}));
}

}  // namespace

namespace {

TEST(WallMotion, OscillationAndPathFollowTheirPrescribedMotion) {
  WallMotion m;
  m.kind = WallMotion::Kind::oscillation;
  m.amplitude = Vec3(0.01, 0, 0);
  m.omega = 2 * M_PI * 5;
  EXPECT_NEAR(m.offset_at(0.05).x(), 0.01, 1e-15);  // a quarter period of 5 Hz
  EXPECT_NEAR(m.offset_at(0.1).x(), 0.0, 1e-15);
  EXPECT_NEAR(m.offset_at(0.0125).x(), 0.01 * std::sin(M_PI / 8), 1e-15);
  EXPECT_NEAR(m.velocity_at_time(0.0).x(), 0.01 * 2 * M_PI * 5, 1e-12);
  WallMotion p;
  p.kind = WallMotion::Kind::path;
  p.waypoints = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};  // a 4 m loop
  p.speed = 2.0;
  EXPECT_LT((p.offset_at(0.25) - Vec3(0.5, 0, 0)).norm(), 1e-12);
  EXPECT_LT((p.offset_at(0.75) - Vec3(1, 0.5, 0)).norm(), 1e-12);
  EXPECT_LT((p.offset_at(2.0 + 0.25) - Vec3(0.5, 0, 0)).norm(), 1e-12);  // periodic
  EXPECT_LT((p.velocity_at_time(0.6) - Vec3(0, 2, 0)).norm(), 1e-6);
}

TEST(Turbine, WallPowerEqualsMinusTorqueTimesSpeed) {
  SinterSteel s = sinter_steel(0.43);
  System sys(s.mats, make_contact_model("hooke"));
  const int t = sys.add_template(ParticleTemplate::make("25_sinter", s.sinter, sphere(0.025), 0.0, sys.materials()));
  // a 4-blade rotor about y at 30 rpm, spheres falling into it
  TriMesh rotor;
  for (int b = 0; b < 4; ++b) {
    const double phi = M_PI / 2 * b;
    const Vec3 d(std::cos(phi), 0, std::sin(phi));
    TriMesh q;
    q.vertices = {0.05 * d + Vec3(0, -0.1, 0), 0.25 * d + Vec3(0, -0.1, 0), 0.25 * d + Vec3(0, 0.1, 0), 0.05 * d + Vec3(0, 0.1, 0)};
    q.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 2, 1}, {0, 3, 2}};  // both faces
    const int off = static_cast<int>(rotor.vertices.size());
    rotor.vertices.insert(rotor.vertices.end(), q.vertices.begin(), q.vertices.end());
    for (auto tr : q.triangles) rotor.triangles.push_back({tr[0] + off, tr[1] + off, tr[2] + off});
  }
  Wall w = System::mesh_wall("rotor", s.steel, rotor);
  w.motion.kind = WallMotion::Kind::rotation;
  w.motion.axis = Vec3::UnitY();
  w.motion.omega = 30 * 2 * M_PI / 60;
  sys.add_wall(w);
  sys.set_time_step(1e-5);
  for (int k = 0; k < 6; ++k) sys.add_particle(t, Vec3(0.08 + 0.03 * k, 0.02 * (k % 3) - 0.02, 0.06));
  double worst = 0.0, max_power = 0.0;
  for (int k = 0; k < 30000; ++k) {
    sys.step();
    const Wall& r = sys.wall(0);
    const double power_from_torque = -r.torque.dot(r.motion.omega * r.motion.axis);
    worst = std::max(worst, std::abs(r.power - power_from_torque));
    max_power = std::max(max_power, std::abs(r.power));
  }
  EXPECT_GT(max_power, 1e-3);  // the blades did hit the spheres
  EXPECT_LT(worst, 1e-9 * std::max(1.0, max_power));
}

TEST(Scenario, MassFlowFeedAndDomainOutflowBalance) {
  Scenario s = Scenario::load(source("examples/belt_transfer/belt_transfer.yaml"));
  s.vtk = false;
  s.duration = 0.3;
  const std::string dir = (std::filesystem::temp_directory_path() / "st_dem_belt").string();
  const DemRunSummary r = run_scenario(s, dir, nullptr);
  double fed = 0.0, out = 0.0;
  for (double m : r.fed_mass) fed += m;
  for (double m : r.outflow_mass) out += m;
  st::core::Hdf5Reader h(dir + "/results.h5");
  const auto tm = h.i64("/checkpoint/template");
  double in_system = 0.0;
  for (auto t : tm) in_system += s.templates[static_cast<std::size_t>(t)].mass;
  EXPECT_GT(fed, 0.5);  // 20 t/h for 0.3 s is 1.67 kg; the inlet throttles when occupied
  EXPECT_LE(fed, 20.0 / 3.6 * 0.3 + 0.07);
  EXPECT_NEAR(fed, in_system + out, 1e-12);  // mass is conserved: fed = in the system + deleted
}

}  // namespace

namespace {

TEST(NarrowPhase, MeshEdgeIntoPolyhedronFaceIsSeen) {
  // a box resting with its flat face across the ridge of a roof-shaped mesh: no box vertex pierces a
  // triangle, the ridge edge presses into the face
  const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(box(0.1, 0.1, 0.02));
  std::vector<Vec3> v;
  for (const Vec3& x : p.vertices()) v.push_back(x + Vec3(0, 0, 0.01 - 1e-4));  // bottom face 0.1 mm below z = 0
  TriMesh roof;
  roof.vertices = {Vec3(-1, -1, -0.5), Vec3(0, -1, 0), Vec3(0, 1, 0), Vec3(-1, 1, -0.5), Vec3(1, -1, -0.5), Vec3(1, 1, -0.5)};
  roof.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
  Wall w = System::mesh_wall("roof", 0, roof);
  std::vector<ContactPoint> out;
  polyhedron_mesh(v, p.bounding_radius(), w.mesh, w.normals, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].overlap, 1e-4, 1e-9);
  EXPECT_NEAR(out[0].normal.z(), 1.0, 1e-6);
}

TEST(NarrowPhase, TheMeshContactInTheBodyFrameIsTheWorldVertexOne) {
  // a particle against a mesh in its pose (the vertices below each triangle found by a walk over the
  // body's cap, moved into the world one by one) must give the contacts of the world-vertex overload: a
  // UV sphere, a box and a random hull, in random poses around a roof ridge and a trough (a belt), from
  // clear of it to a few millimetres deep, and the ridge pressing into a flat face (no vertex below)
  std::mt19937 rng(20261223);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<Vec3> cloud;
  for (int k = 0; k < 80; ++k) cloud.push_back(Vec3(0.03 * gauss(rng), 0.02 * gauss(rng), 0.015 * gauss(rng)));
  TriMesh roof;
  roof.vertices = {Vec3(-1, -1, -0.5), Vec3(0, -1, 0), Vec3(0, 1, 0), Vec3(-1, 1, -0.5), Vec3(1, -1, -0.5), Vec3(1, 1, -0.5)};
  roof.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
  TriMesh trough;  // a troughed belt's cross-section: two wings at 30 deg beside a flat middle, 0.1 m wide
  const double w = 0.05, s30 = 0.5, c30 = std::sqrt(3.0) / 2.0;
  trough.vertices = {Vec3(-w - 0.3 * c30, -1, 0.3 * s30), Vec3(-w, -1, 0), Vec3(w, -1, 0), Vec3(w + 0.3 * c30, -1, 0.3 * s30),
                     Vec3(-w - 0.3 * c30, 1, 0.3 * s30),  Vec3(-w, 1, 0),  Vec3(w, 1, 0),  Vec3(w + 0.3 * c30, 1, 0.3 * s30)};
  trough.triangles = {{0, 5, 1}, {0, 4, 5}, {1, 6, 2}, {1, 5, 6}, {2, 7, 3}, {2, 6, 7}};
  const std::vector<Wall> walls = {System::mesh_wall("roof", 0, roof), System::mesh_wall("trough", 0, trough)};
  int compared = 0, touching = 0, ridge = 0;
  for (const TriMesh& shape : {uv_sphere(0.04, 18, 18), box(0.06, 0.04, 0.03), convex_hull(cloud)}) {
    const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(shape);
    for (const Wall& wall : walls)
      for (int trial = 0; trial < 300; ++trial) {
        const Quat q = Quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
        const Mat3 r = q.toRotationMatrix();
        // the centre over the surface: the lowest vertex from 2 mm clear to 4 mm deep
        Vec3 x(0.06 * uni(rng), 0.3 * uni(rng), 0.0);
        if (&wall == &walls[1]) x.x() = 0.12 * uni(rng);
        double low = std::numeric_limits<double>::infinity();
        for (const Vec3& v : p.vertices()) low = std::min(low, (r * v).z());
        const double surface = &wall == &walls[0] ? -0.5 * std::abs(x.x()) : (std::abs(x.x()) <= w ? 0.0 : (std::abs(x.x()) - w) * s30 / c30);
        x.z() = surface - low - 0.004 + 0.006 * (0.5 + 0.5 * uni(rng));
        std::vector<Vec3> world;
        for (const Vec3& v : p.vertices()) world.push_back(x + r * v);
        std::vector<ContactPoint> a, b;
        polyhedron_mesh(world, p.bounding_radius(), wall.mesh, wall.normals, a);
        polyhedron_mesh(p, r, x, wall.mesh, wall.normals, b);
        ASSERT_EQ(a.size(), b.size()) << "trial " << trial;
        for (std::size_t k = 0; k < a.size(); ++k) {
          EXPECT_NEAR(a[k].overlap, b[k].overlap, 1e-12 + 1e-9 * a[k].overlap);
          EXPECT_NEAR((a[k].normal - b[k].normal).norm(), 0.0, 1e-9);
          EXPECT_NEAR((a[k].point - b[k].point).norm(), 0.0, 1e-9);
          EXPECT_NEAR(a[k].stiffness_scale, b[k].stiffness_scale, 1e-9 * a[k].stiffness_scale);
          EXPECT_EQ(a[k].feature, b[k].feature);
        }
        ++compared;
        if (!a.empty()) ++touching;
      }
  }
  // the ridge into a face: the box's flat bottom over the ridge, 0.1 mm deep, no vertex below a triangle
  const ConvexPolyhedron flat = ConvexPolyhedron::from_mesh(box(0.1, 0.1, 0.02));
  std::vector<ContactPoint> b;
  polyhedron_mesh(flat, Mat3::Identity(), Vec3(0, 0, 0.01 - 1e-4), walls[0].mesh, walls[0].normals, b);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_NEAR(b[0].overlap, 1e-4, 1e-9);
  EXPECT_NEAR(b[0].normal.z(), 1.0, 1e-6);
  ridge = static_cast<int>(b.size());
  EXPECT_EQ(compared, 1800);
  EXPECT_GT(touching, 600);  // most poses touch (the cases are not all clear of the wall)
  EXPECT_LT(touching, compared);
  EXPECT_EQ(ridge, 1);
}

}  // namespace

namespace {

TEST(EnergyLedger, DampedSphereImpactBalancesToOrderDt) {
  // kinetic + potential + elastic + dissipated stays at its start value when the contact is resolved
  // by ~400 steps, with sliding, rolling and damping (the ledger is exact to O(dt): 0.55 % here, 1.1 % at 2e-6 s)
  // for each rolling law (the spring of epsd stores and gives up energy too)
  for (const char* rolling : {"cdt", "epsd"}) {
    SinterSteel s = sinter_steel(0.43, 0.839, 0.5);
    System sys(s.mats, make_contact_model("hooke", "exact", rolling));
    const int t = sys.add_template(ParticleTemplate::make("40_sinter", s.sinter, sphere(0.04), 0.0, sys.materials()));
    sys.add_wall(System::plane("plate", s.steel, Vec3::Zero(), Vec3::UnitZ()));
    sys.set_time_step(1e-6);
    sys.add_particle(t, Vec3(0, 0, 0.0205), Vec3(1.0, 0, -5.0), Quat::Identity(), Vec3(0, 30, 0));
    const Energies e0 = sys.energies();
    sys.run(6000);
    const Energies e1 = sys.energies();
    EXPECT_GT(e1.dissipated, 0.5 * (e0.kinetic + e0.rotational)) << rolling;  // most of it went
    EXPECT_NEAR(e1.total(), e0.total(), 0.01 * e0.total()) << rolling;
  }
}

}  // namespace

namespace {

// Data-driven regression: every tests/data/dem/cases/*.yaml is a scenario whose first line states the
// expected restitution and tolerance; the driver runs it, checks the rebound, runs it again in two halves
// with a restart in between and checks the final state bit for bit, and reads the HDF5 results back.
TEST(Regression, ScenarioCasesReboundRestartAndReadBack) {
  std::size_t cases = 0;
  for (const auto& e : std::filesystem::directory_iterator(source("tests/data/dem/cases"))) {
    if (e.path().extension() != ".yaml") continue;
    std::ifstream in(e.path());
    std::string first;
    std::getline(in, first);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(first, m, std::regex("# expect_restitution: ([0-9.]+) ([0-9.]+)"))) << e.path();
    const double expected = std::stod(m[1]), tol = std::stod(m[2]);
    ++cases;
    const std::string name = e.path().stem().string();
    const std::string dir = (std::filesystem::temp_directory_path() / "st_dem_cases" / name).string();
    Scenario s = Scenario::load(e.path().string());
    const DemRunSummary full = run_scenario(s, dir + "/full", nullptr);
    st::core::Hdf5Reader r(dir + "/full/results.h5");
    const std::vector<double> v0 = r.doubles("/snapshots/000000/velocity"), v1 = r.doubles("/checkpoint/velocity");
    double in_speed = 0.0, out_speed = 0.0;
    for (std::size_t k = 0; k + 2 < v0.size(); k += 3) {
      in_speed += Vec3(v0[k], v0[k + 1], v0[k + 2]).norm();
      out_speed += Vec3(v1[k], v1[k + 1], v1[k + 2]).norm();
    }
    EXPECT_NEAR(out_speed / in_speed, expected, tol) << name;
    EXPECT_EQ(full.snapshots, 5u);  // 2 ms at 0.5 ms: the start and four more
    EXPECT_GE(r.doubles("/series/time").size(), full.snapshots);
    EXPECT_EQ(r.u64("/snapshots/000000/id").size(), full.particles) << name;
    st::test::expect_restart_matches(s, dir, r, name);
  }
  EXPECT_GE(cases, 4u);
}

// Data-driven unit cases (tests/data/dem/units/*.yaml), one per wall type, motion and factory: each
// states its expectations in "# expect_...:" lines (mean velocity at the end, a wall carrying the
// particles' weight, the feed's mass balance and rate, a rotor delivering power); the driver checks
// them from results.h5, then runs the case in two halves with a restart and compares bit for bit.
TEST(Regression, UnitCasesMeetTheirExpectationsAndRestart) {
  std::size_t cases = 0, checks = 0;
  for (const auto& e : std::filesystem::directory_iterator(source("tests/data/dem/units"))) {
    if (e.path().extension() != ".yaml") continue;
    ++cases;
    const std::string name = e.path().stem().string();
    const std::string dir = (std::filesystem::temp_directory_path() / "st_dem_units" / name).string();
    const Scenario s = Scenario::load(e.path().string());
    const DemRunSummary full = run_scenario(s, dir + "/full", nullptr);
    st::core::Hdf5Reader r(dir + "/full/results.h5");
    const auto tm = r.i64("/checkpoint/template");
    const auto v = r.doubles("/checkpoint/velocity");
    auto mass_of = [&](const std::vector<std::int64_t>& t) {
      double m = 0.0;
      for (auto k : t) m += s.templates.at(static_cast<std::size_t>(k)).mass;
      return m;
    };
    std::ifstream in(e.path());
    std::string line;
    while (std::getline(in, line)) {
      std::smatch m;
      if (std::regex_search(line, m, std::regex("^# expect_mean_velocity: (\\S+) (\\S+) (\\S+) (\\S+)"))) {
        Vec3 mean = Vec3::Zero();
        for (std::size_t k = 0; k + 2 < v.size(); k += 3) mean += Vec3(v[k], v[k + 1], v[k + 2]) / static_cast<double>(v.size() / 3);
        EXPECT_LT((mean - Vec3(std::stod(m[1]), std::stod(m[2]), std::stod(m[3]))).norm(), std::stod(m[4])) << name << ": " << mean.transpose();
        ++checks;
      } else if (std::regex_search(line, m, std::regex("^# expect_wall_force_z: (\\S+) weight (\\S+)"))) {
        // the force on the wall points down; the contacts of a settled pile of polyhedra chatter (brief
        // spikes, a lower force between them: samples of the force read 0.94 of the weight, the mean over
        // every step 1.000), so the interval means over the last quarter of the run are compared
        const auto f = r.doubles("/walls/" + std::string(m[1]) + "/mean_force");
        const double weight = mass_of(tm) * 9.81;
        const std::size_t samples = f.size() / 3, from = samples - std::max<std::size_t>(1, samples / 4);
        double fz = 0.0;
        for (std::size_t k = from; k < samples; ++k) fz -= f[3 * k + 2] / static_cast<double>(samples - from);
        EXPECT_NEAR(fz / weight, 1.0, std::stod(m[2])) << name;
        ++checks;
      } else if (std::regex_search(line, m, std::regex("^# expect_mass_balance: (\\S+)"))) {
        double fed = 0.0, out = 0.0;
        for (double x : full.fed_mass) fed += x;
        for (double x : full.outflow_mass) out += x;
        const double initial = mass_of(r.i64("/snapshots/000000/template"));
        EXPECT_GT(fed, 0.0) << name;
        EXPECT_GT(out, 0.0) << name;
        EXPECT_NEAR((mass_of(tm) + out) / (initial + fed), 1.0, std::stod(m[1])) << name;
        ++checks;
      } else if (std::regex_search(line, m, std::regex("^# expect_fed_rate: (\\S+) t/h (\\S+)"))) {
        double fed = 0.0;
        for (double x : full.fed_mass) fed += x;
        EXPECT_NEAR(fed / s.duration / (std::stod(m[1]) / 3.6), 1.0, std::stod(m[2])) << name;
        ++checks;
      } else if (std::regex_search(line, m, std::regex("^# expect_wall_power_positive: (\\S+)"))) {
        const auto p = r.doubles("/walls/" + std::string(m[1]) + "/power");
        const auto t = r.doubles("/walls/" + std::string(m[1]) + "/torque");
        double work = 0.0, torque = 0.0;
        for (double x : p) work += x;
        for (double x : t) torque = std::max(torque, std::abs(x));
        EXPECT_GT(work, 0.0) << name;
        EXPECT_GT(torque, 0.0) << name;
        EXPECT_GT(full.energies.wall_work, 0.0) << name;
        ++checks;
      }
    }
    st::test::expect_restart_matches(s, dir, r, name);
  }
  EXPECT_GE(cases, 4u);
  EXPECT_GE(checks, 6u);
}

}  // namespace

namespace {

/// A stack of three flat boxes, offset, settling face on face on a plate: with the sinter's restitution
/// and friction (the realistic case), or elastic and frictionless when `drift` is given (then it
/// receives the largest relative error of the total energy). Returns the largest tilt of the top box
/// [rad] and its largest angular speed [rad/s] over the second half of the run.
std::pair<double, double> stack_rocking(int steps, double* drift = nullptr, bool mesh_plate = false) {
  SinterSteel s = drift ? sinter_steel(1.0, 0.0, 0.0) : sinter_steel(0.43);
  if (drift) s.mats.set_pair(s.sinter, s.sinter, 1.0, 0.0, 0.0);
  System sys(s.mats, make_contact_model("hooke"));
  const int t = sys.add_template(ParticleTemplate::make("40_box", s.sinter, poly(box(0.04, 0.04, 0.02)), 0.0, sys.materials()));
  if (mesh_plate) {
    TriMesh plate;
    plate.vertices = {Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)};
    plate.triangles = {{0, 1, 2}, {0, 2, 3}};
    sys.add_wall(System::mesh_wall("plate", s.steel, plate));
  } else {
    sys.add_wall(System::plane("plate", s.steel, Vec3::Zero(), Vec3::UnitZ()));
  }
  sys.set_time_step(5e-6);
  // offset so that the lowest box also covers the plate's diagonal edge
  for (int k = 0; k < 3; ++k) sys.add_particle(t, Vec3(0.004 * k + 0.003, -0.003 * k + 0.002, 0.0101 + 0.0201 * k), Vec3::Zero());
  double tilt = 0.0, spin = 0.0;
  const double e0 = sys.energies().total();
  for (int k = 0; k < steps; ++k) {
    sys.step();
    if (drift) *drift = std::max(*drift, std::abs(sys.energies().total() / e0 - 1.0));
    if (k > steps / 2) {
      const Vec3 up = sys.orientation(sys.size() - 1) * Vec3::UnitZ();
      tilt = std::max(tilt, std::acos(std::min(1.0, up.z())));
      spin = std::max(spin, sys.angular_velocity(sys.size() - 1).norm());
    }
  }
  return {tilt, spin};
}

TEST(Stability, BoxesStackedFaceOnFaceDoNotRock) {
  const auto [tilt, spin] = stack_rocking(200000);  // 1 s
  // before the patch point (EPA's witness point alone): spin 1.9e-2 rad/s that never decayed
  EXPECT_LT(tilt, 1e-4);
  EXPECT_LT(spin, 1e-4);
}

TEST(Stability, BoxesStackedOnAMeshPlateDoNotRock) {
  const auto [tilt, spin] = stack_rocking(200000, nullptr, true);  // 1 s; measured 9.6e-7 rad/s, 9.9e-7 rad
  EXPECT_LT(tilt, 1e-4);
  EXPECT_LT(spin, 1e-4);
}

TEST(EnergyConservation, ElasticStackOfBoxesDoesNotCreep) {
  double drift = 0.0;
  stack_rocking(100000, &drift);
  EXPECT_LT(drift, 1e-3);  // measured 3.8e-4; with EPA's witness point as the contact point 1.3e-2
}

}  // namespace

namespace {

/// The polyhedron-polyhedron contact as a potential: with U = D^2 / 2 (any law's energy is a function
/// of D), the force on i is lambda D n at the contact point; it must equal -dU/dx_i, and its torque
/// -dU/dtheta_i, by central differences, over near-flat, tilted and arbitrary poses of two boxes.
TEST(NarrowPhase, PolyhedronContactForceIsTheGradientOfItsDepth) {
  const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(box(0.04, 0.04, 0.02));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto pose = [&](const Vec3& x, const Quat& q, std::vector<Vec3>& v, std::vector<Vec3>& n) {
    v.clear();
    n.clear();
    for (const Vec3& a : p.vertices()) v.push_back(x + q * a);
    for (const Vec3& a : p.face_normals()) n.push_back(q * a);
  };
  int checked = 0, exact_torque = 0;
  double worst_force = 0.0, worst_torque = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const double tilt = trial < 100 ? 0.02 : (trial < 200 ? 0.3 : 1.0);
    const Quat qi = Quat(Eigen::AngleAxisd(tilt * u(rng), Vec3(u(rng), u(rng), u(rng)).normalized()));
    const Vec3 xi(0.01 * u(rng), 0.01 * u(rng), 0.0);
    std::vector<Vec3> vi, ni, vj, nj;
    pose(Vec3::Zero(), Quat::Identity(), vj, nj);
    pose(xi, qi, vi, ni);
    // lift i until it just touches, then press it in by 0.05 mm
    double lo = 0.0, hi = 0.1;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      pose(xi + Vec3(0, 0, mid), qi, vi, ni);
      (gjk_intersect(vi, vj) ? lo : hi) = mid;
    }
    const Vec3 xc = xi + Vec3(0, 0, lo - 5e-5);
    auto depth = [&](const Vec3& x, const Quat& q, ContactPoint& c) {
      std::vector<Vec3> v, n;
      pose(x, q, v, n);
      return polyhedron_polyhedron(v, p.mesh(), n, vj, p.mesh(), nj, c) ? c.overlap : 0.0;
    };
    ContactPoint c;
    const double d0 = depth(xc, qi, c);
    if (d0 < 1e-5) continue;
    const Vec3 force = c.stiffness_scale * d0 * c.normal, torque = (c.point - xc).cross(force);
    const double h = 1e-9;
    Vec3 grad_x, grad_t;
    for (int a = 0; a < 3; ++a) {
      ContactPoint tmp;
      const Vec3 e = Vec3::Unit(a);
      const double up = depth(xc + h * e, qi, tmp), dn = depth(xc - h * e, qi, tmp);
      grad_x[a] = -(up * up - dn * dn) / (4 * h);
      const double ru = depth(xc, Quat(Eigen::AngleAxisd(h / 0.02, e)) * qi, tmp),
                   rd = depth(xc, Quat(Eigen::AngleAxisd(-h / 0.02, e)) * qi, tmp);
      grad_t[a] = -(ru * ru - rd * rd) / (4 * h / 0.02);
    }
    const double scale = force.norm();
    worst_force = std::max(worst_force, (grad_x - force).norm() / scale);
    const double torque_error = (grad_t - torque).norm() / (scale * 0.02);
    worst_torque = std::max(worst_torque, torque_error);
    exact_torque += torque_error < 1e-3 ? 1 : 0;
    ++checked;
  }
  EXPECT_GT(checked, 250);
  // translation: exact where each vertex's depth is to the face the normal crosses; a vertex whose depth runs to a
  // side face (depth_along's band) pulls a little across the normal (measured 2.1e-3 since the deepest vertex has a
  // term of its own, which puts a symmetric tie's point at its centre; 1e-4 when D carried it alone)
  EXPECT_LT(worst_force, 3e-3);
  // rotation: exact except where corners tie within a few per cent of the depth (the smoothed
  // face-face case, where EPA's point is blended with the tied corners; measured 7 of 300
  // configurations, the worst 0.22 with the p-norm depth and 0.40 with the smooth maximum depth)
  EXPECT_GT(exact_torque, checked * 95 / 100) << exact_torque << " of " << checked << " exact";
  EXPECT_LT(worst_torque, 0.5) << exact_torque << " of " << checked << " exact";
}

}  // namespace
