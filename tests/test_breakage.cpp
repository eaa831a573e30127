// The breakage model (issue 4): Voronoi breakage patterns first. Volume and mass conservation,
// convexity, fragment count, tiling and determinism over many seeds and parent shapes.
#include <gtest/gtest.h>

#include <random>

#include "dem/tessellation.hpp"

using namespace st::dem;

namespace {

struct ParentCase {
  std::string name;
  TriMesh mesh;
};

std::vector<ParentCase> parents() {
  return {{"uv_sphere_18", uv_sphere(0.040, 18, 18)},
          {"uv_sphere_8", uv_sphere(0.050, 8, 6)},
          {"ellipsoid", ellipsoid(0.026, 0.032, 0.040, 12, 10)},
          {"box", box(0.04, 0.03, 0.02)}};
}

/// True if p is inside (or on) the convex mesh, within tol.
bool inside(const TriMesh& m, const Vec3& p, double tol) {
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[static_cast<std::size_t>(t[0])], &b = m.vertices[static_cast<std::size_t>(t[1])],
               &c = m.vertices[static_cast<std::size_t>(t[2])];
    if ((b - a).cross(c - a).normalized().dot(p - a) > tol) return false;
  }
  return true;
}

TEST(Tessellation, FragmentsAreConvexAndConserveVolumeOverManySeedsAndShapes) {
  int patterns = 0;
  for (const auto& parent : parents()) {
    const double v0 = mass_properties(parent.mesh).volume;
    for (int s : {2, 3, 5, 8, 20, 40}) {
      for (std::uint32_t seed = 1; seed <= 6; ++seed) {
        const auto frags = tessellate(parent.mesh, {s, seed, 0.0});  // no sliver merge: exactly s
        ASSERT_EQ(frags.size(), static_cast<std::size_t>(s)) << parent.name;
        double sum = 0.0;
        Vec3 moment = Vec3::Zero();
        for (const auto& f : frags) {
          ASSERT_GT(f.volume, 0.0);
          EXPECT_NO_THROW(ConvexPolyhedron::from_mesh(f.mesh)) << parent.name << " s=" << s << " seed=" << seed;  // closed, convex
          sum += f.volume;
          moment += f.volume * f.centroid;
        }
        EXPECT_NEAR(sum / v0, 1.0, 1e-9) << parent.name << " s=" << s << " seed=" << seed;
        // the fragments' centre of mass is the parent's (the parent mesh is not centred: compare)
        EXPECT_LT((moment / sum - mass_properties(parent.mesh).centroid).norm(), 1e-9 * 0.05) << parent.name;
        ++patterns;
      }
    }
  }
  EXPECT_EQ(patterns, 4 * 6 * 6);
}

TEST(Tessellation, FragmentsTileTheParent) {
  // every random point of the parent lies in exactly one fragment (up to points on shared faces)
  const TriMesh parent = uv_sphere(0.040, 18, 18);
  const auto frags = tessellate(parent, {12, 7, 0.0});
  std::mt19937 rng(11);
  const auto points = random_seeds_inside(parent, 4000, rng);
  int once = 0;
  for (const Vec3& p : points) {
    int n = 0;
    for (const auto& f : frags) n += inside(f.mesh, p, 1e-12) ? 1 : 0;
    once += n == 1 ? 1 : 0;
  }
  EXPECT_EQ(once, 4000);
}

TEST(Tessellation, SameSeedSameFragmentsOtherSeedOthers) {
  const TriMesh parent = ellipsoid(0.026, 0.032, 0.040);
  const auto a = tessellate(parent, {6, 3, 0.1}), b = tessellate(parent, {6, 3, 0.1}), c = tessellate(parent, {6, 4, 0.1});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].mesh.vertices, b[k].mesh.vertices);
    EXPECT_EQ(a[k].volume, b[k].volume);
  }
  EXPECT_NE(a[0].centroid, c[0].centroid);
}

TEST(Tessellation, SliversMergeIntoTheirNeighbours) {
  const TriMesh parent = uv_sphere(0.040, 18, 18);
  const double v0 = mass_properties(parent).volume;
  int merged = 0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const auto frags = tessellate(parent, {10, seed, 0.3});
    double sum = 0.0;
    for (const auto& f : frags) sum += f.volume;
    const double mean = sum / static_cast<double>(frags.size());
    for (const auto& f : frags) EXPECT_GE(f.volume, 0.3 * mean);
    EXPECT_NEAR(sum / v0, 1.0, 1e-9);
    EXPECT_LE(frags.size(), 10u);
    merged += frags.size() < 10 ? 1 : 0;
  }
  EXPECT_GT(merged, 0);  // 0.3 of the mean is strict enough that some patterns lose a seed
}

TEST(Tessellation, CellsOfAKnownSplitAreExact) {
  // two seeds mirrored about x = 0 halve a centred box exactly
  const TriMesh parent = box(0.04, 0.02, 0.02);
  const auto cells = voronoi_cells(parent, {Vec3(-0.01, 0.001, 0), Vec3(0.01, 0.001, 0)});
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_NEAR(mass_properties(cells[0]).volume, 0.02 * 0.02 * 0.02, 1e-18);
  EXPECT_NEAR(mass_properties(cells[0]).centroid.x(), -0.01, 1e-15);
  EXPECT_NEAR(mass_properties(cells[1]).centroid.x(), 0.01, 1e-15);
}

TEST(Tessellation, SeedCountFollowsEquation10_1) {
  EXPECT_EQ(seeds_for_fraction(0.047, 0.047 / 2.0), 2);
  EXPECT_EQ(seeds_for_fraction(0.047, 0.0049), 10);  // 47 g into ~5 g fragments
  EXPECT_EQ(seeds_for_fraction(0.01, 0.047), 1);
  EXPECT_THROW(seeds_for_fraction(0.0, 1.0), std::invalid_argument);
}

}  // namespace

// ---------------------------------------------------------------- the replacement algorithm

#include <cmath>

#include "dem/breakage.hpp"

namespace {

TEST(Breakage, PeakDetectionFollowsEquation10_8AndTheDelay) {
  // a synthetic impact: force rises to 900 N, falls; a second, weaker impact peaks below min_force
  std::vector<double> cf;
  for (int k = 0; k <= 20; ++k) cf.push_back(900.0 * std::sin(M_PI * k / 20.0));
  for (int k = 0; k < 30; ++k) cf.push_back(0.0);
  for (int k = 0; k <= 20; ++k) cf.push_back(100.0 * std::sin(M_PI * k / 20.0));
  for (int k = 0; k < 30; ++k) cf.push_back(0.0);
  BreakageState s;
  const BreakageRule rule{200.0, 5};
  std::vector<std::pair<int, double>> events;
  for (std::size_t t = 0; t < cf.size(); ++t) {
    const double due = advance(s, cf[t], rule);
    if (due > 0.0) events.emplace_back(static_cast<int>(t), due);
  }
  ASSERT_EQ(events.size(), 1u);  // the weak impact is below the minimum breakage force
  EXPECT_DOUBLE_EQ(events[0].second, 900.0);  // the peak at step 10 (sin = 1)
  // the peak at t-1 = 10 is seen at t = 11, the timer is set to 5 there and is due when it reads 1
  EXPECT_EQ(events[0].first, 11 + 4);
  EXPECT_EQ(s.timer, 0);
  EXPECT_EQ(s.max_cf, 0.0);
}

TEST(Breakage, SeveralPeaksOfOneImpactKeepTheLargest) {
  BreakageState s;
  const BreakageRule rule{10.0, 4};
  const double series[] = {0, 50, 30, 40, 120, 60, 0, 0, 0, 0, 0, 0};
  double due = 0.0;
  for (double f : series) due = std::max(due, advance(s, f, rule));
  EXPECT_DOUBLE_EQ(due, 120.0);
  // a contact that ends abruptly after its maximum (CF(t) < CF(t-2)) is a peak too; eq. 10.8 as
  // printed would miss it
  BreakageState a;
  double seen = 0.0;
  for (double f : {0.0, 300.0, 500.0, 0.0, 0.0, 0.0, 0.0, 0.0}) seen = std::max(seen, advance(a, f, rule));
  EXPECT_DOUBLE_EQ(seen, 500.0);
}

TEST(Breakage, ClassChoicesFollowTheProbabilities) {
  // chi-square over 20000 draws of the mt19937 stream: 5 classes, 4 degrees of freedom; the 99.9 %
  // quantile is 18.47
  const std::vector<double> p = {0.05, 0.15, 0.30, 0.10, 0.40};
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<int> count(p.size(), 0);
  const int n = 20000;
  for (int k = 0; k < n; ++k) ++count[static_cast<std::size_t>(choose_class(p, u(rng)))];
  double chi2 = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) chi2 += std::pow(count[k] - n * p[k], 2) / (n * p[k]);
  EXPECT_LT(chi2, 18.47);
  EXPECT_EQ(choose_class({0.5, 0.5, 0.0}, 0.9999999999999999999), 1);  // rounding: never a zero class
  EXPECT_EQ(choose_class({0.0, 1.0}, 0.0), 1);
}

TEST(Breakage, ReplacementConservesMassMomentumAndAngularMomentum) {
  MaterialTable mats;
  const int sinter = mats.add("sinter_C", 1455.0, 10e6, 0.25);
  mats.set_pair(sinter, sinter, 0.75, 0.62, 0.5);
  System sys(mats, make_contact_model("hooke"));
  Shape shape;
  shape.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(uv_sphere(0.040, 18, 18)));
  const int parent = sys.add_template(ParticleTemplate::make("40_ptc_1", sinter, shape, 0.0, sys.materials()));
  const Pattern pattern = make_pattern(sys, parent, tessellate(shape.polyhedron->mesh(), {8, 5, 0.1}), "16_ptc_2");
  EXPECT_EQ(sys.particle_template(pattern.templates[0]).name, "16_ptc_2_v0");
  sys.set_gravity(Vec3::Zero());
  sys.add_particle(parent, Vec3(0.1, -0.2, 0.3), Vec3(2.0, -1.0, 0.5), Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())),
                   Vec3(30.0, -10.0, 55.0));
  const double m = sys.particle_template(parent).mass;
  const Replacement r = replace_particle(sys, 0, pattern);
  EXPECT_EQ(sys.size(), pattern.templates.size());
  EXPECT_EQ(r.fragments.size(), pattern.templates.size());
  EXPECT_LT(r.mass_error, 1e-12);
  EXPECT_LT(r.momentum_error, 1e-12);
  EXPECT_LT(r.angular_momentum_error, 1e-9);  // the fragments' inertia about the parent's centre
  // independent check from the system's own state
  double mass = 0.0;
  Vec3 p = Vec3::Zero(), com = Vec3::Zero();
  for (std::size_t i = 0; i < sys.size(); ++i) {
    const double mi = sys.particle_template(sys.template_of(i)).mass;
    mass += mi;
    p += mi * sys.velocity(i);
    com += mi * sys.position(i);
  }
  EXPECT_NEAR(mass / m, 1.0, 1e-12);
  EXPECT_LT((p - m * Vec3(2.0, -1.0, 0.5)).norm(), 1e-12 * m * 2.5);
  EXPECT_LT((com / mass - Vec3(0.1, -0.2, 0.3)).norm(), 1e-12);
  // the fragments fly on together: a few steps later they have not pushed each other apart
  sys.run(200);
  Vec3 p2 = Vec3::Zero();
  for (std::size_t i = 0; i < sys.size(); ++i) p2 += sys.particle_template(sys.template_of(i)).mass * sys.velocity(i);
  EXPECT_LT((p2 - p).norm(), 1e-9 * m);
}

}  // namespace
