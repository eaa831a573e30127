// The breakage model (issue 4): Voronoi breakage patterns first. Volume and mass conservation,
// convexity, fragment count, tiling and determinism over many seeds and parent shapes.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include "core/hdf5.hpp"
#include "dem/breakage_model.hpp"
#include "dem/scenario.hpp"
#include "dem/tessellation.hpp"
#include "dem_test_util.hpp"
#include "test_util.hpp"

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

/// Sinter C alone (material 0, Tables 10.1-10.2), Hooke contacts.
System sinter_c_system() {
  MaterialTable mats;
  const int sinter = mats.add("sinter_C", 1455.0, 10e6, 0.25);
  mats.set_pair(sinter, sinter, 0.75, 0.62, 0.5);
  return System(mats, make_contact_model("hooke"));
}

TEST(Breakage, FragmentsOfABodyThatKeepsItsOrientationKeepTheirs) {
  System sys = sinter_c_system();
  const int sinter = 0;
  Shape shape;
  shape.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(uv_sphere(0.040, 8, 8)));
  for (const bool rotates : {false, true}) {
    ParticleTemplate t = ParticleTemplate::make(rotates ? "40_free" : "40_capped", sinter, shape, 0.0, sys.materials());
    t.rotates = rotates;
    const Pattern pattern = make_pattern(sys, sys.add_template(t), tessellate(shape.polyhedron->mesh(), {4, 5, 0.1}),
                                         rotates ? "16_free" : "16_capped");
    for (const int f : pattern.templates) EXPECT_EQ(sys.particle_template(f).rotates, rotates) << sys.particle_template(f).name;
  }
}

TEST(Breakage, ReplacementConservesMassMomentumAndAngularMomentum) {
  System sys = sinter_c_system();
  const int sinter = 0;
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

// A body that breaks while pressed onto a plate: the contact's elastic energy passes to the fragments' contacts
// (the energy ledger counted it as taken out, so the fragments' new contacts looked like energy from nothing
// and the guard fired in the coupling's runs)
TEST(Breakage, ReplacementInContactHandsItsElasticEnergyOn) {
  MaterialTable mats;
  const int sinter = mats.add("sinter_C", 1455.0, 10e6, 0.25);
  const int steel = mats.add("steel", 7850.0, 10e6, 0.25);
  mats.set_pair(sinter, sinter, 0.75, 0.62, 0.5);
  mats.set_pair(sinter, steel, 0.5, 0.5, 0.1);
  System sys(mats, make_contact_model("hooke"));
  Shape shape;
  shape.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(box(0.04, 0.04, 0.04)));
  const int parent = sys.add_template(ParticleTemplate::make("40_ptc_1", sinter, shape, 0.0, sys.materials()));
  const Pattern pattern = make_pattern(sys, parent, tessellate(shape.polyhedron->mesh(), {2, 3, 0.1}), "25_ptc_2");
  sys.add_wall(System::plane("plate", steel, Vec3::Zero(), Vec3::UnitZ()));
  sys.set_gravity(Vec3::Zero());
  sys.set_time_step(1e-6);
  sys.add_particle(parent, Vec3(0, 0, 0.0199));  // face-on, 0.1 mm into the plate
  auto total = [&] {
    const Energies e = sys.energies();
    return e.kinetic + e.rotational + e.potential + e.elastic - e.wall_work - e.inserted;
  };
  sys.step();
  const double e0 = sys.energies().elastic, t0 = total();
  ASSERT_GT(e0, 0.0);
  replace_particle(sys, 0, pattern);
  sys.step();
  const double e1 = sys.energies().elastic;
  EXPECT_GT(e1, 0.1 * e0);  // the fragments rest on the plate as the body did
  EXPECT_NEAR(total() - t0, e1 - e0, 0.05 * e0);  // not e1: the parent's elastic energy stays in the books
}

}  // namespace

namespace {

/// A system with one breakable sinter template (a UV sphere of diameter d) and a steel plate.
struct OneTemplate {
  System sys;
  int root = -1;
};
OneTemplate one_template(double d = 0.050, int n_phi = 12, int n_theta = 10) {
  MaterialTable mats;
  const int sinter = mats.add("sinter_B", 1800.0, 10e6, 0.25);
  const int steel = mats.add("steel", 7850.0, 210e9, 0.3);
  mats.set_pair(sinter, sinter, 0.75, 0.62, 0.5);
  mats.set_pair(sinter, steel, 0.43, 0.54, 0.2);
  OneTemplate o{System(mats, make_contact_model("hooke")), -1};
  Shape shape;
  shape.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(uv_sphere(d, n_phi, n_theta)));
  o.root = o.sys.add_template(ParticleTemplate::make(fmt::format("{:g}_sinter", d * 1e3), sinter, shape, 0.0, o.sys.materials()));
  o.sys.add_wall(System::plane("plate", steel, Vec3::Zero(), Vec3::UnitZ()));
  return o;
}

LibraryOptions sinter_b_options(int levels) {
  LibraryOptions o;
  o.classes = st::pbm::SizeClasses::from_uppers({0.050, 0.040, 0.025, 0.016, 0.010, 0.0063});
  for (double x : o.classes.uppers()) o.class_mean_mass.push_back(1800.0 * M_PI / 6.0 * std::pow(0.8 * x, 3));
  o.levels = levels;
  o.seeds_per_level = 2;
  o.max_seeds = 6;
  o.seed = 4;
  return o;
}

// Section 12.4.2: 16, 25 and 40 mm bodies with L = 1, 2 and 3 are one rule, "fragments of 16 mm or coarser
// break again" (breakable_down_to); a 50 mm body gets L = 4 by it.
TEST(PatternLibrary, BreakableDownToGivesTheThesisLevelsPerClass) {
  for (const auto& [d, cls, bodies, deepest] : std::vector<std::tuple<double, std::size_t, std::size_t, int>>{
           {0.045, 0, 15u, 4}, {0.032, 1, 7u, 3}, {0.020, 2, 3u, 2}, {0.013, 3, 1u, 1}}) {
    OneTemplate o = one_template(d);
    LibraryOptions opt = sinter_b_options(1);
    opt.breakable_down_to = 0.016;
    PatternLibrary lib(opt);
    lib.add_root(o.sys, o.root, cls);
    EXPECT_EQ(lib.bodies().size(), bodies) << d;  // 1 + 2 + 4 + ... down to the 16 mm class
    int top = 0;
    for (const auto& b : lib.bodies()) {
      top = std::max(top, b.level);
      EXPECT_GE(lib.options().classes.upper(b.cls), 0.016 * (1 - 1e-9)) << d;  // no breakable body below 16 mm
    }
    EXPECT_EQ(top, deepest) << d;
    if (cls == 1) {  // the same library as a fixed L = 3 for the 40 mm body (Figure 10.10)
      OneTemplate p = one_template(d);
      PatternLibrary fixed(sinter_b_options(3));
      fixed.add_root(p.sys, p.root, cls);
      EXPECT_EQ(fixed.bodies().size(), lib.bodies().size());
      EXPECT_EQ(fixed.patterns().size(), lib.patterns().size());
    }
  }
}

// Figure 10.10 / 10.11 and Table 10.3: a 50 mm sphere, L = 3, s = 2.
TEST(PatternLibrary, NamesAndLevelsFollowFigure10_11AndTable10_3) {
  OneTemplate o = one_template();
  PatternLibrary lib(sinter_b_options(3));
  lib.add_root(o.sys, o.root, 0);
  ASSERT_EQ(lib.bodies().size(), 7u);  // 1 + 2 + 4
  const std::vector<int> levels{1, 2, 2, 3, 3, 3, 3};
  for (std::size_t b = 0; b < 7; ++b) EXPECT_EQ(lib.bodies()[b].level, levels[b]);
  auto step_name = [&](std::size_t b) {
    return lib.patterns()[static_cast<std::size_t>(lib.bodies()[b].pattern[lib.bodies()[b].cls + 1])].pattern.name;
  };
  EXPECT_EQ(step_name(0), "40_ptc_2");
  EXPECT_EQ(step_name(1), "25_ptc_3");
  EXPECT_EQ(step_name(2), "25_ptc_4");
  EXPECT_EQ(step_name(3), "16_ptc_5");
  EXPECT_EQ(step_name(6), "16_ptc_8");
  EXPECT_EQ(o.sys.particle_template(lib.bodies()[1].tmpl).name, "40_ptc_2_v0");
  EXPECT_EQ(o.sys.particle_template(lib.bodies()[2].tmpl).name, "40_ptc_2_v1");
  EXPECT_EQ(o.sys.particle_template(lib.bodies()[4].tmpl).name, "25_ptc_3_v1");
  EXPECT_EQ(o.sys.particle_template(lib.bodies()[5].tmpl).name, "25_ptc_4_v0");
  // every body has a pattern for every finer class, none for its own
  for (const auto& b : lib.bodies()) {
    EXPECT_EQ(b.pattern[b.cls], -1);
    for (std::size_t c = b.cls + 1; c < 6; ++c) EXPECT_GE(b.pattern[c], 0);
  }
  // the root's jumps are compounds of the chain: 25 mm = the four quarters, 16 mm = eight pieces
  const LibraryPattern& to25 = lib.patterns()[static_cast<std::size_t>(lib.bodies()[0].pattern[2])];
  EXPECT_EQ(to25.kind, LibraryPattern::Kind::compound);
  EXPECT_EQ(to25.pattern.templates.size(), 4u);
  EXPECT_EQ(o.sys.particle_template(to25.pattern.templates[0]).name, "25_ptc_3_v0");
  EXPECT_EQ(o.sys.particle_template(to25.pattern.templates[3]).name, "25_ptc_4_v1");
  EXPECT_EQ(lib.patterns()[static_cast<std::size_t>(lib.bodies()[0].pattern[3])].pattern.templates.size(), 8u);
  // level-3 bodies (the quarters) break into 10 mm and fines directly (eq. 10.1 seeds, at most max_seeds)
  const LibraryPattern& q10 = lib.patterns()[static_cast<std::size_t>(lib.bodies()[3].pattern[4])];
  EXPECT_EQ(q10.kind, LibraryPattern::Kind::direct);
  EXPECT_LE(q10.pattern.templates.size(), 6u);
  EXPECT_EQ(lib.body_of_template()[static_cast<std::size_t>(q10.pattern.templates[0])], -1);  // not breakable
}

// Every pattern of every body conserves the body's mass (the fragments tile it), and the fragments'
// class prefix is the pattern's target class.
TEST(PatternLibrary, EveryPatternConservesItsBodysMass) {
  OneTemplate o = one_template();
  PatternLibrary lib(sinter_b_options(3));
  lib.add_root(o.sys, o.root, 0);
  for (const auto& p : lib.patterns()) {
    const double m = o.sys.particle_template(lib.bodies()[static_cast<std::size_t>(p.body)].tmpl).mass;
    double sum = 0.0;
    for (int t : p.pattern.templates) {
      sum += o.sys.particle_template(t).mass;
      EXPECT_NEAR(std::stod(o.sys.particle_template(t).name) * 1e-3, lib.options().classes.upper(p.target), 1e-12) << p.pattern.name;
    }
    EXPECT_NEAR(sum / m, 1.0, 1e-9) << p.pattern.name;
    EXPECT_GT(p.new_surface, 0.0) << p.pattern.name;
  }
}

/// (template, position, orientation) of every particle, sorted by template then position.
std::vector<std::tuple<int, Vec3, Quat>> poses(const System& s) {
  std::vector<std::tuple<int, Vec3, Quat>> out;
  for (std::size_t i = 0; i < s.size(); ++i) out.emplace_back(s.template_of(i), s.position(i), s.orientation(i));
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return std::get<0>(a) != std::get<0>(b) ? std::get<0>(a) < std::get<0>(b) : std::get<1>(a).x() < std::get<1>(b).x();
  });
  return out;
}

// Section 10.7: a direct jump 50 -> 25 mm gives exactly the fragments of 50 -> 40 -> 25.
TEST(PatternLibrary, CompoundJumpEqualsTwoSteps) {
  OneTemplate o = one_template();
  PatternLibrary lib(sinter_b_options(2));
  lib.add_root(o.sys, o.root, 0);
  o.sys.set_gravity(Vec3::Zero());
  const Quat q(Eigen::AngleAxisd(1.1, Vec3(0.3, -1.0, 0.4).normalized()));
  const Vec3 x(0.2, 0.1, 0.3), v(1.0, 2.0, -3.0), w(20.0, -5.0, 8.0);
  System two = o.sys, one = o.sys;
  two.add_particle(o.root, x, v, q, w);
  one.add_particle(o.root, x, v, q, w);
  const BreakableBody& root = lib.bodies()[0];
  replace_particle(two, 0, lib.patterns()[static_cast<std::size_t>(root.pattern[1])].pattern);
  for (std::uint64_t id : {2u, 3u}) {
    const std::size_t i = two.index_of(id);
    const int b = lib.body_of_template()[static_cast<std::size_t>(two.template_of(i))];
    ASSERT_GE(b, 0);
    replace_particle(two, i, lib.patterns()[static_cast<std::size_t>(lib.bodies()[static_cast<std::size_t>(b)].pattern[2])].pattern);
  }
  replace_particle(one, 0, lib.patterns()[static_cast<std::size_t>(root.pattern[2])].pattern);
  const auto a = poses(two), b = poses(one);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), 4u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(std::get<0>(a[k]), std::get<0>(b[k]));
    EXPECT_LT((std::get<1>(a[k]) - std::get<1>(b[k])).norm(), 1e-14);
    EXPECT_LT(std::get<2>(a[k]).angularDistance(std::get<2>(b[k])), 1e-12);
  }
  // and the same velocities: the rigid-body field of the parent either way
  for (std::size_t i = 0; i < one.size(); ++i) {
    const Vec3 r = one.position(i) - x;
    EXPECT_LT((one.velocity(i) - (v + w.cross(r))).norm(), 1e-12);
  }
}

// Built once, cached: the cache replays the same templates in the same order; other options miss.
TEST(PatternLibrary, CacheReplaysTheSameTemplates) {
  const std::string path = (std::filesystem::temp_directory_path() / "st_pattern_cache" / "lib.h5").string();
  std::filesystem::remove(path);
  OneTemplate a = one_template();
  PatternLibrary built(sinter_b_options(2));
  built.add_root(a.sys, a.root, 0);
  built.save(path);
  OneTemplate b = one_template();
  PatternLibrary read(sinter_b_options(1));
  ASSERT_TRUE(PatternLibrary::load(path, b.sys, sinter_b_options(2), {{b.root, 0}}, read));
  ASSERT_EQ(a.sys.template_count(), b.sys.template_count());
  for (std::size_t t = 0; t < a.sys.template_count(); ++t) {
    const auto &ta = a.sys.particle_template(static_cast<int>(t)), &tb = b.sys.particle_template(static_cast<int>(t));
    EXPECT_EQ(ta.name, tb.name);
    EXPECT_EQ(ta.mass, tb.mass);
    EXPECT_EQ(ta.shape.polyhedron->vertices(), tb.shape.polyhedron->vertices());
  }
  EXPECT_EQ(read.patterns().size(), built.patterns().size());
  // other options, another root class: no match, nothing registered
  OneTemplate c = one_template();
  LibraryOptions other = sinter_b_options(2);
  other.seed = 5;
  PatternLibrary miss(other);
  EXPECT_FALSE(PatternLibrary::load(path, c.sys, other, {{c.root, 0}}, miss));
  EXPECT_FALSE(PatternLibrary::load(path, c.sys, sinter_b_options(2), {{c.root, 1}}, miss));
  EXPECT_EQ(c.sys.template_count(), 1u);
}

/// A model on one 50 mm body whose table sends it to the 40 mm class at every energy.
BreakageModel always_breaks(OneTemplate& o, std::shared_ptr<const FractureEnergy> energy) {
  PatternLibrary lib(sinter_b_options(1));
  lib.add_root(o.sys, o.root, 0);
  BodyLaw law;
  law.a = 400.0;
  law.min_force = 50.0;
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(2, 6);
  p(0, 1) = p(1, 1) = 1.0;
  law.table = st::pbm::ReplacementTable(0.040, 0.050, lib.options().classes.uppers(), {0.0, 100.0}, p);
  for (std::size_t k = 0; k < 6; ++k) law.table_class.push_back(k);
  law.reference_energy = 50.0;
  BreakageSettings set;
  set.delay = 20;
  set.energy = std::move(energy);
  return BreakageModel(o.sys, std::move(lib), {law}, set);
}

double kinetic(const System& s) {
  const Energies e = s.energies();
  return e.kinetic + e.rotational;
}

// The energy option: the fragments' kinetic energy drops by exactly the configured breakage energy,
// and the ledger books it as fracture energy.
TEST(BreakageModel, FractureEnergyIsTakenExactlyFromTheFragments) {
  for (const std::string model : {"fraction", "griffith"}) {
    OneTemplate o = one_template();
    const auto node = st::core::load_yaml_string(model == "fraction" ? "{model: fraction, fraction: 0.02}"
                                                                     : "{model: griffith, surface_energy: 20 J/m2}", "<test>");
    BreakageModel bm = always_breaks(o, fracture_energies().create(node, {}));
    o.sys.set_time_step(2e-6, 10.0);
    o.sys.add_particle(o.root, Vec3(0, 0, 0.0252), Vec3(0, 0, -8.0), Quat(Eigen::AngleAxisd(0.4, Vec3::UnitX())));
    bool seen = false;
    for (int k = 0; k < 3000 && !seen; ++k) {
      o.sys.step();
      const double before = kinetic(o.sys);
      bm.after_step(o.sys);
      if (bm.breakages() == 0) continue;
      seen = true;
      const BreakageEvent& e = bm.events().back();
      const double mass = o.sys.particle_template(o.root).mass;
      const double expected =
          model == "fraction" ? 0.02 * mass * e.e_cs : 20.0 * bm.library().patterns()[static_cast<std::size_t>(e.pattern)].new_surface;
      EXPECT_NEAR(e.energy_requested / expected, 1.0, 1e-12) << model;
      ASSERT_LT(e.energy_requested, before) << model;  // enough kinetic energy to take it from
      EXPECT_NEAR((before - kinetic(o.sys)) / e.energy_requested, 1.0, 1e-9) << model;
      EXPECT_NEAR(e.energy_removed / e.energy_requested, 1.0, 1e-12) << model;
      EXPECT_NEAR(o.sys.energies().fracture / e.energy_requested, 1.0, 1e-12) << model;
      EXPECT_EQ(o.sys.size(), 2u);
    }
    EXPECT_TRUE(seen) << model;
  }
}

// Eq. 2.44 solved: D = [2 gamma / (2 gamma - 5 D + 5) x]^(2 gamma / 5), 0 at x = 0, 1 at x = 1,
// increasing; repeated sub-critical impacts accumulate (eq. 2.43) and raise the effective energy.
TEST(Damage, TavaresSolvesEquation2_44AndAccumulates) {
  for (double gamma : {2.0, 5.0, 8.0}) {
    double last = 0.0;
    for (double x : {0.05, 0.2, 0.5, 0.8, 0.95}) {
      const double d = tavares_damage(x, gamma);
      EXPECT_NEAR(d, std::pow(2.0 * gamma / (2.0 * gamma - 5.0 * d + 5.0) * x, 2.0 * gamma / 5.0), 1e-12);
      EXPECT_GT(d, last);
      EXPECT_LT(d, 1.0);
      last = d;
    }
    EXPECT_EQ(tavares_damage(0.0, gamma), 0.0);
    EXPECT_EQ(tavares_damage(1.0, gamma), 1.0);
  }
  const auto model = damage_models().create(st::core::load_yaml_string("{model: tavares, gamma: 5}", "<test>"), {});
  double d = 0.0, e_eff = 10.0;
  for (int k = 0; k < 5; ++k) {  // five impacts at 20 % of the fresh fracture energy
    const double next = model->after_survival(d, 10.0, 50.0);
    EXPECT_GT(next, d);
    d = next;
    EXPECT_GT(model->effective_energy(10.0, d), e_eff);
    e_eff = model->effective_energy(10.0, d);
  }
  // E_n = E_0 prod (1 - D_k): the strength left after the five impacts
  EXPECT_NEAR(10.0 / e_eff, 1.0 - d, 1e-12);
}

/// Masses per template index, from the scenario's system with its breakage library.
std::vector<double> template_masses(const Scenario& s) {
  System sys = s.build();
  if (s.breakage) (void)s.breakage->build(sys);
  std::vector<double> m;
  for (std::size_t t = 0; t < sys.template_count(); ++t) m.push_back(sys.particle_template(static_cast<int>(t)).mass);
  return m;
}

// Data-driven breakage cases (tests/data/dem/breakage/*.yaml): breakages happen, every event conserves
// mass, momentum and angular momentum, the system's mass is the initial one, the events read back from
// results.h5, a second run repeats every draw, and two halves with a restart end bit for bit where
// the full run ends.
TEST(BreakageModel, ScenarioCasesConserveRepeatAndRestart) {
  std::size_t cases = 0;
  for (const auto& entry : std::filesystem::directory_iterator(st::test::source_path("tests/data/dem/breakage"))) {
    if (entry.path().extension() != ".yaml") continue;
    ++cases;
    std::ifstream in(entry.path());
    std::string line, expect, expect_fragments;
    while (std::getline(in, line)) {
      if (line.rfind("# expect_breakages_at_least:", 0) == 0) expect = line.substr(28);
      if (line.rfind("# expect_fragment_decisions_at_least:", 0) == 0) expect_fragments = line.substr(37);
    }
    ASSERT_FALSE(expect.empty()) << entry.path();
    const std::string name = entry.path().stem().string();
    const std::string dir = (std::filesystem::temp_directory_path() / "st_breakage_cases" / name).string();
    const Scenario s = Scenario::load(entry.path().string());
    const DemRunSummary full = run_scenario(s, dir + "/full", nullptr);
    EXPECT_GE(full.breakages, static_cast<std::size_t>(std::stoul(expect))) << name;
    st::core::Hdf5Reader r(dir + "/full/results.h5");
    const auto pattern = r.i64("/breakage/pattern");
    ASSERT_EQ(pattern.size(), full.breakage_events) << name;
    if (!expect_fragments.empty()) {  // multiple breakage: fragments (templates beyond the scenario's) judged again
      std::size_t judged = 0;
      for (auto t : r.i64("/breakage/parent_template")) judged += static_cast<std::size_t>(t) >= s.templates.size() ? 1 : 0;
      EXPECT_GE(judged, static_cast<std::size_t>(std::stoul(expect_fragments))) << name;
    }
    for (double e : r.doubles("/breakage/mass_error")) EXPECT_LT(e, 1e-12) << name;
    for (double e : r.doubles("/breakage/momentum_error")) EXPECT_LT(e, 1e-12) << name;
    for (double e : r.doubles("/breakage/angular_momentum_error")) EXPECT_LT(e, 1e-9) << name;
    const auto removed = r.doubles("/breakage/energy_removed"), requested = r.doubles("/breakage/energy_requested");
    for (std::size_t k = 0; k < removed.size(); ++k) EXPECT_LE(removed[k], requested[k] * (1.0 + 1e-12)) << name;
    // the system's mass at the end is the mass at the start
    const std::vector<double> m = template_masses(s);
    auto total = [&](const std::vector<std::int64_t>& tmpl) {
      double sum = 0.0;
      for (auto t : tmpl) sum += m.at(static_cast<std::size_t>(t));
      return sum;
    };
    const auto start = r.i64("/snapshots/000000/template"), end = r.i64("/checkpoint/template");
    EXPECT_NEAR(total(end) / total(start), 1.0, 1e-12) << name;
    if (s.breakage->settings.label_only) {
      EXPECT_EQ(end.size(), start.size()) << name;
      std::size_t labelled = 0;
      const auto names = r.strings("/template_names");
      for (auto t : end) labelled += names.at(static_cast<std::size_t>(t)).find("_label") != std::string::npos ? 1 : 0;
      EXPECT_EQ(labelled, full.breakages) << name;
    } else {
      EXPECT_GT(end.size(), start.size()) << name;
    }
    // the same seed repeats every draw
    run_scenario(s, dir + "/again", nullptr);
    st::core::Hdf5Reader r2(dir + "/again/results.h5");
    EXPECT_EQ(r2.doubles("/breakage/draw"), r.doubles("/breakage/draw")) << name;
    EXPECT_EQ(r2.doubles("/checkpoint/position"), r.doubles("/checkpoint/position")) << name;
    // restart: two halves
    // restart: two halves; the second part's events hold the first part's too (the whole run), draw for draw
    const auto [a, b] = st::test::expect_restart_matches(s, dir, r, name);
    EXPECT_LE(a.breakage_events, b.breakage_events) << name;
    EXPECT_EQ(b.breakage_events, full.breakage_events) << name;
    EXPECT_EQ(st::core::Hdf5Reader(dir + "/b/results.h5").doubles("/breakage/draw"), r.doubles("/breakage/draw")) << name;
  }
  EXPECT_GE(cases, 3u);
}

}  // namespace

#include "dem/force_calibration.hpp"

namespace {

/// A scenario of one sphere template and one 40 mm UV-sphere polyhedron over a steel plate.
Scenario impact_scenario(double e_sinter_steel, double mu) {
  const std::string y = fmt::format(R"(
name: calibration
duration: 1 ms
time_step: 2e-6 s
max_speed: 20 m/s
materials:
  - {{name: sinter, density: 1800 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}}
  - {{name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.3}}
interactions:
  - {{pair: [sinter, sinter], restitution: 0.5, static_friction: 0.5, rolling_friction: 0.1}}
  - {{pair: [sinter, steel], restitution: {}, static_friction: {}, rolling_friction: 0}}
templates:
  - {{name: 30_ball, material: sinter, shape: {{type: sphere, diameter: 30 mm}}}}
  - {{name: 40_poly, material: sinter, shape: {{type: uv_sphere, diameter: 40 mm, n_phi: 12, n_theta: 10}}}}
walls:
  - {{name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}}
)",
                                    e_sinter_steel, mu);
  return Scenario::from_node(st::core::load_yaml_string(y, "<calibration>"));
}

// Section 10.4 against the analytic limit: an elastic Hooke sphere on a rigid-enough plate peaks at
// F = v sqrt(k m), so a = m pi / t_c (t_c the law's undamped contact time), at every speed.
TEST(CalibrateForce, ElasticSphereGivesTheSpringsAnalyticSlope) {
  const Scenario s = impact_scenario(1.0, 0.0);
  const ParticleTemplate& ball = s.templates[0];
  const PairParameters& p = s.materials.pair(ball.material, s.walls[0].material);
  const double tc = s.model.elastic->contact_time(ball.shape.contact_radius(), ball.mass, p, 10.0);
  const double a_exact = ball.mass * M_PI / tc;
  std::mt19937 rng(1);
  for (double v : {3.0, 10.0, 20.0}) {
    const std::vector<double> f = impact_peak_forces(s.materials, s.model, ball, s.walls[0].material, v, s.time_step, 4, rng);
    for (double x : f) EXPECT_NEAR(x / v / a_exact, 1.0, 2e-3) << v;
  }
}

// The polyhedra: a positive slope per body with a good line through the origin, and the power law
// over the bodies' masses (Figure 10.12).
TEST(CalibrateForce, BodiesOfALibraryGetSlopesAndAPowerLaw) {
  Scenario s = impact_scenario(0.43, 0.54);
  s.breakage = BreakageSetup::from_node(st::core::load_yaml_string(fmt::format(R"(
material: {}
classes: [50 mm, 40 mm, 25 mm, 16 mm, 10 mm, 6.3 mm]
breakable: [{{template: 40_poly}}]
levels: 2
max_seeds: 4
)", st::test::source_path("configs/materials/sinter_C.yaml")), "<breakage>"), s.file, s.templates);
  ImpactOptions o;
  o.impacts = 40;
  o.velocities = {6.0, 12.0, 18.0};
  const ForceCalibrationResult r = calibrate_force(s, o);
  ASSERT_EQ(r.templates.size(), 3u);  // the root and its two halves
  for (const auto& t : r.templates) {
    EXPECT_GT(t.a, 0.0) << t.name;
    EXPECT_GT(t.r2, 0.9) << t.name;
    for (std::size_t k = 1; k < t.median_force.size(); ++k) EXPECT_GT(t.median_force[k], t.median_force[k - 1]) << t.name;
  }
  EXPECT_GT(r.templates[0].a, r.templates[1].a);  // heavier, stiffer response
  EXPECT_GT(r.exponent, 0.3);
  EXPECT_LT(r.exponent, 0.9);
  for (const auto& t : r.templates) EXPECT_NEAR(r.coefficient * std::pow(t.mass, r.exponent) / t.a, 1.0, 0.05) << t.name;
  // the written file reads back as the scenario's calibration
  const std::string path = (std::filesystem::temp_directory_path() / "st_calibrate_force.yaml").string();
  write_force_calibration(path, r, "test");
  ForceVelocity fv;
  read_force_calibration(path, fv);
  EXPECT_NEAR(fv.coefficient / r.coefficient, 1.0, 1e-5);
  EXPECT_NEAR(fv.a(r.templates[1].name, 1.0) / r.templates[1].a, 1.0, 1e-5);
  EXPECT_NEAR(fv.a("unknown", 0.01) / (r.coefficient * std::pow(0.01, r.exponent)), 1.0, 1e-5);
  // a sample of the fragments per class and level: the root and one half are tested, in the same stream,
  // so the root's slope is the one of the full calibration; the other half takes the power law
  o.per_class_level = 1;
  const ForceCalibrationResult q = calibrate_force(s, o);
  ASSERT_EQ(q.templates.size(), 2u);
  EXPECT_EQ(q.templates[0].name, r.templates[0].name);
  EXPECT_EQ(q.templates[1].name, r.templates[1].name);
  EXPECT_EQ(q.templates[0].a, r.templates[0].a);
  EXPECT_GT(q.exponent, 0.3);
  EXPECT_LT(q.exponent, 0.9);
  EXPECT_NEAR(q.coefficient * std::pow(r.templates[2].mass, q.exponent) / r.templates[2].a, 1.0, 0.1);  // the untested half
  // on two threads (enough impacts for the steps to go to them) the same forces, bit for bit
  o.impacts = 130;
  o.velocities = {12.0};
  const ForceCalibrationResult one = calibrate_force(s, o);
  o.threads = 2;
  const ForceCalibrationResult two = calibrate_force(s, o);
  ASSERT_EQ(one.templates.size(), two.templates.size());
  for (std::size_t k = 0; k < one.templates.size(); ++k) EXPECT_EQ(one.templates[k].median_force, two.templates[k].median_force);
}

// Section 10.5: for spheres the rebound equals the law's restitution, so bisection must return the target.
TEST(CalibrateRestitution, SpheresReturnTheTargetAndPolyhedraAnotherValue) {
  const Scenario s = impact_scenario(0.5, 0.0);
  const RestitutionResult sphere = calibrate_restitution(s, "30_ball", 0.43, 5.0, 4, "steel", 1);
  EXPECT_NEAR(sphere.pair_restitution, 0.43, 4e-3);  // 0.4276: the law is exact to the time step (2e-6 s)
  EXPECT_NEAR(sphere.measured, 0.43, 2e-3);
  const RestitutionResult poly = calibrate_restitution(s, "40_poly", 0.43, 5.0, 30, "steel", 1);
  EXPECT_NEAR(poly.measured, 0.43, 5e-3);  // the bisection reached the target
  EXPECT_GT(poly.pair_restitution, 0.0);
  EXPECT_LE(poly.pair_restitution, 1.0);
}

}  // namespace

namespace {

// Section 10.8: the decisions follow the piecewise-linear table at each judged energy. 400 random
// orientations hit a plate at 8 m/s (their judged E_cs spread with the orientation); the classes drawn
// are compared with the sum of the table's probabilities at every judged energy by chi-square
// (3 degrees of freedom; the 99.9 % quantile is 16.27).
TEST(BreakageModel, ChoicesFollowTheTableAtTheJudgedEnergies) {
  OneTemplate o = one_template(0.040);
  LibraryOptions lo;
  lo.classes = st::pbm::SizeClasses::from_uppers({0.040, 0.025, 0.016, 0.0063});
  for (double x : lo.classes.uppers()) lo.class_mean_mass.push_back(1800.0 * M_PI / 6.0 * std::pow(0.8 * x, 3));
  lo.max_seeds = 4;
  PatternLibrary lib(lo);
  lib.add_root(o.sys, o.root, 0);
  BodyLaw law;
  law.a = 450.0;
  law.min_force = 100.0;
  Eigen::MatrixXd p(3, 4);
  p << 1.0, 0.0, 0.0, 0.0, 0.6, 0.3, 0.1, 0.0, 0.2, 0.4, 0.3, 0.1;
  law.table = st::pbm::ReplacementTable(0.025, 0.040, lo.classes.uppers(), {0.0, 20.0, 60.0}, p);
  law.table_class = {0, 1, 2, 3};
  BreakageSettings set;
  set.delay = 20;
  set.seed = 99;
  BreakageModel bm(o.sys, std::move(lib), {law}, set);
  o.sys.set_time_step(4e-6, 10.0);
  o.sys.set_gravity(Vec3::Zero());
  std::mt19937 rng(5);
  const double r = o.sys.particle_template(o.root).shape.bounding_radius();
  for (int k = 0; k < 400; ++k)
    o.sys.add_particle(o.root, Vec3(3 * r * (k % 20), 3 * r * (k / 20), 1.02 * r), Vec3(0, 0, -8.0), random_orientation(rng));
  for (int k = 0; k < 800; ++k) {
    o.sys.step();
    bm.after_step(o.sys);
  }
  std::vector<double> observed(4, 0.0), expected(4, 0.0);
  std::size_t judged = 0;
  for (const auto& e : bm.events()) {
    if (e.parent > 400) continue;  // fragments (none here: they fly off)
    ++judged;
    const Eigen::VectorXd q = law.table.at(e.e_cs);
    for (int k = 0; k < 4; ++k) expected[static_cast<std::size_t>(k)] += q(k);
    const std::size_t cls = e.pattern < 0 ? 0 : bm.library().patterns()[static_cast<std::size_t>(e.pattern)].target;
    observed[cls] += 1.0;
  }
  EXPECT_EQ(judged, 400u);
  double chi2 = 0.0;
  for (std::size_t k = 0; k < 4; ++k) chi2 += std::pow(observed[k] - expected[k], 2) / expected[k];
  RecordProperty("chi2", std::to_string(chi2));
  RecordProperty("observed", fmt::format("{} {} {} {}", observed[0], observed[1], observed[2], observed[3]));
  RecordProperty("expected", fmt::format("{:.1f} {:.1f} {:.1f} {:.1f}", expected[0], expected[1], expected[2], expected[3]));
  EXPECT_LT(chi2, 16.27) << observed[0] << " " << observed[1] << " " << observed[2] << " " << observed[3] << " vs " << expected[0]
                         << " " << expected[1] << " " << expected[2] << " " << expected[3];
  EXPECT_GT(observed[1] + observed[2] + observed[3], 50.0);  // the test has teeth: many broke
}

}  // namespace
