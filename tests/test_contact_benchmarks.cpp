// The particle-impact benchmarks of Chung and Ooi (2011, Granular Matter 13:643-656), run by the engine and
// held to their analytic results: normal impacts of a sphere on a rigid plane and of two spheres (Hertz and
// Hooke: contact time, largest overlap and force), damped gross sliding (the tangential impulse is mu J_n and
// friction never drives the slip), oblique impacts at constant resultant and at constant normal speed, with
// initial spin, of two identical spheres and of spheres of different radii; in every case the energy ledger's
// dissipation against the mechanical energy lost. Each case parameterised over the laws it holds for.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <string>
#include <tuple>

#include "core/hdf5.hpp"
#include "dem/binary_impact.hpp"
#include "dem/scenario.hpp"
#include "dem/shapes.hpp"
#include "dem_test_util.hpp"

namespace {

using namespace st::dem;

constexpr double kPi = 3.14159265358979323846;

/// Loads a scenario from text written to a file `name` in the temporary directory.
Scenario load_text(const std::string& text, const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return Scenario::load(p.string());
}

Shape sphere_r(double r) {
  Shape s;
  s.sphere_radius = r;
  return s;
}

/// Alumina of Chung and Ooi's tests 2-6 (E 380 GPa, nu 0.23, 4000 kg/m3, R 2.5 mm) with friction 0.092.
BinaryImpact alumina(const std::string& law, double e = 1.0, double mu = 0.0) { return BinaryImpact::alumina(law, e, mu); }

/// The ledger against the mechanical energy lost: within 1 % of the loss (and 1e-4 of the impact's energy
/// for an impact that loses almost nothing), never negative.
void expect_ledger_balances(const BinaryImpactResult& r, const std::string& what) {
  const double lost = r.kinetic_before - r.kinetic_after;
  EXPECT_NEAR(r.dissipated, lost, 0.01 * std::abs(lost) + 1e-4 * r.kinetic_before) << what;
  EXPECT_GE(r.min_dissipated, -1e-12 * r.kinetic_before) << what;
}

// ---- normal impacts: Hertz and Hooke against their closed forms (tests 1 and 2) ----

struct NormalCase {
  const char* law;
  bool plane;
  double youngs, poisson, density, radius, speed;
};

class NormalImpact : public ::testing::TestWithParam<NormalCase> {};

TEST_P(NormalImpact, ContactTimeOverlapAndForceMatchTheClosedForm) {
  const NormalCase c = GetParam();
  BinaryImpact b;
  b.elastic = c.law;
  b.youngs = c.youngs;
  b.poisson = c.poisson;
  b.density = c.density;
  b.shape = sphere_r(c.radius);
  b.plane = c.plane;
  b.velocity = Vec3(0, 0, c.plane ? -c.speed : -0.5 * c.speed);
  b.velocity2 = Vec3(0, 0, c.plane ? 0.0 : 0.5 * c.speed);
  b.steps_per_contact = 200;
  const BinaryImpactResult r = run_binary_impact(b);
  EXPECT_NEAR(r.contact_time / r.analytic_contact_time, 1.0, 1e-3) << c.law;
  EXPECT_NEAR(r.max_overlap / r.analytic_overlap, 1.0, 1e-3) << c.law;
  EXPECT_NEAR(r.max_force / r.analytic_force, 1.0, 1e-3) << c.law;
  EXPECT_NEAR((r.velocity - r.velocity2).norm() / c.speed, 1.0, 1e-3) << c.law;  // e = 1
  expect_ledger_balances(r, c.law);
  // the law's own contact time (the time-step check's) is the impact's
  MaterialTable mats;
  const int m = mats.add("m", c.density, c.youngs / (2.0 * (1.0 + c.poisson)), c.poisson);
  const int w = mats.add("w", 1.0, std::numeric_limits<double>::infinity(), c.poisson);
  mats.set_pair(m, m, 1.0, 0.0, 0.0);
  mats.set_pair(m, w, 1.0, 0.0, 0.0);
  const ContactModel model = make_contact_model(c.law);
  const double mass = 4.0 / 3.0 * kPi * std::pow(c.radius, 3) * c.density;
  const double tc = c.plane ? model.elastic->contact_time(c.radius, mass, mats.pair(m, w), c.speed)
                            : model.elastic->contact_time(0.5 * c.radius, 0.5 * mass, mats.pair(m, m), c.speed);
  EXPECT_NEAR(tc / r.contact_time, 1.0, 2e-3) << c.law;
}

INSTANTIATE_TEST_SUITE_P(
    ChungOoi, NormalImpact,
    ::testing::Values(NormalCase{"hertz_mindlin", false, 4.8e10, 0.20, 2800.0, 0.010, 20.0},  // test 1: glass spheres
                      NormalCase{"hertz_mindlin", true, 3.8e11, 0.23, 4000.0, 0.0025, 0.2},   // test 2: alumina on a plane
                      NormalCase{"hertz_mindlin", true, 7.0e10, 0.33, 2700.0, 0.0025, 0.2},   // test 2: aluminium alloy
                      NormalCase{"hooke", false, 4.8e10, 0.20, 2800.0, 0.010, 20.0},
                      NormalCase{"hooke", true, 3.8e11, 0.23, 4000.0, 0.0025, 0.2}),
    [](const auto& info) { return std::string(info.param.law) + (info.param.plane ? "_plane_" : "_pair_") + std::to_string(info.index); });

TEST(NormalImpact, HertzIsSecondOrderInTheStep) {
  // the contact time's error falls by about four when the step halves
  BinaryImpact b = alumina("hertz_mindlin");
  b.velocity = Vec3(0, 0, -3.9);
  double err[2];
  for (int k = 0; k < 2; ++k) {
    b.steps_per_contact = k == 0 ? 25 : 50;
    const BinaryImpactResult r = run_binary_impact(b);
    err[k] = std::abs(r.contact_time / r.analytic_contact_time - 1.0);
  }
  EXPECT_GT(err[0] / err[1], 3.0) << err[0] << " " << err[1];
}

// ---- damped gross sliding: J_t = mu J_n, friction never along the slip, the ledger balances ----

struct SlidingCase {
  const char* law;
  double e;
  bool plane;
};

class DampedSliding : public ::testing::TestWithParam<SlidingCase> {};

TEST_P(DampedSliding, TheTangentialImpulseIsMuTimesTheNormalOne) {
  const SlidingCase c = GetParam();
  BinaryImpact b = alumina(c.law, c.e, 0.092);
  // 10 m/s at 60 degrees from the normal: tan 60 = 1.73 > 3.5 mu (1 + e), the contact slides throughout
  const Vec3 v(10.0 * std::sin(kPi / 3.0), 0.0, -10.0 * std::cos(kPi / 3.0));
  b.plane = c.plane;
  b.velocity = c.plane ? v : Vec3(0.5 * v);
  b.velocity2 = c.plane ? Vec3::Zero() : Vec3(-0.5 * v);
  const BinaryImpactResult r = run_binary_impact(b);
  const double jn = r.normal_impulse, jt = r.tangential_impulse;
  EXPECT_NEAR(jt / (0.092 * jn), 1.0, 0.01) << c.law << " e " << c.e;
  EXPECT_LE(r.worst_friction_along_slip, 1e-9) << c.law << " e " << c.e;
  expect_ledger_balances(r, std::string(c.law) + " e " + std::to_string(c.e));
}

INSTANTIATE_TEST_SUITE_P(ChungOoi, DampedSliding,
                         ::testing::Values(SlidingCase{"hertz_mindlin", 0.2, true}, SlidingCase{"hertz_mindlin", 0.5, true},
                                           SlidingCase{"hertz_mindlin", 0.8, true}, SlidingCase{"hertz_mindlin", 1.0, true},
                                           SlidingCase{"hooke", 0.2, true}, SlidingCase{"hooke", 0.5, true},
                                           SlidingCase{"hooke", 1.0, true}, SlidingCase{"hertz_mindlin", 0.2, false},
                                           SlidingCase{"hertz_mindlin", 0.8, false}, SlidingCase{"hooke", 0.2, false}),
                         [](const auto& info) {
                           return std::string(info.param.law) + (info.param.plane ? "_plane_" : "_pair_") + std::to_string(info.index);
                         });

TEST(DampedSliding, SinterOnSteelReachesTheCoulombLimit) {
  // sinter C on rigid steel (Table 10.1: G 10 MPa, 1455 kg/m3; e 0.43, mu 0.3), a 40 mm sphere at 5 m/s and
  // 60 degrees, 400 steps per contact; the elastic limit falls 6.4 % short of mu J_n
  BinaryImpact b = BinaryImpact::sinter_on_steel();
  const BinaryImpactResult r = run_binary_impact(b);
  EXPECT_NEAR(r.tangential_impulse / (0.3 * r.normal_impulse), 1.0, 0.01);
  EXPECT_LE(r.worst_friction_along_slip, 1e-9);
  expect_ledger_balances(r, "sinter on steel");
  // the thesis's eq. 2.57 (the limit on the elastic force alone) falls short where the dashpot acts
  b.friction_limit = "elastic";
  const BinaryImpactResult t = run_binary_impact(b);
  EXPECT_LT(t.tangential_impulse / (0.3 * t.normal_impulse), 0.97);
  EXPECT_LE(t.worst_friction_along_slip, 1e-9);
  expect_ledger_balances(t, "sinter on steel, eq. 2.57");
}

// ---- oblique impacts on a plane: the sliding regime's closed form (tests 4 and 5) ----

class ObliqueOnPlane : public ::testing::TestWithParam<std::tuple<const char*, const char*>> {};

TEST_P(ObliqueOnPlane, ReboundAndSpinFollowTheSlidingSolutionAndTheLedgerBalances) {
  const auto [law, stiffness] = GetParam();
  // test 4: 3.9 m/s at angles from 5 to 85 degrees; e = 0.98 (Kharaz, Gorham and Salman's alumina)
  const double e = 0.98, mu = 0.092, r = 0.0025, v = 3.9;
  int sliding = 0;
  for (double deg = 5.0; deg < 89.0; deg += 10.0) {
    BinaryImpact b = alumina(law, e, mu);
    b.tangential_stiffness = stiffness;
    const double th = deg * kPi / 180.0;
    b.velocity = Vec3(v * std::sin(th), 0.0, -v * std::cos(th));
    const BinaryImpactResult res = run_binary_impact(b);
    expect_ledger_balances(res, std::string(law) + " " + std::to_string(deg));
    const double vn = v * std::cos(th), vt = v * std::sin(th);
    // gross sliding throughout when the contact point's slip outlasts the impact: vt >= 3.5 mu (1 + e) vn
    if (vt >= 3.5 * mu * (1.0 + e) * vn * 1.05) {
      ++sliding;
      const double jt = mu * (1.0 + e) * vn;  // per unit mass
      EXPECT_NEAR(res.velocity.x(), vt - jt, 0.003 * vt) << law << " " << deg;
      EXPECT_NEAR(res.angular_velocity.y(), 2.5 * jt / r, 0.01 * 2.5 * jt / r) << law << " " << deg;
      EXPECT_LE(res.worst_friction_along_slip, 1e-9) << law << " " << deg;
    } else {
      // sticking or partly: the impulse stays within the Coulomb cone
      EXPECT_LE(res.tangential_impulse, mu * res.normal_impulse * 1.0001) << law << " " << deg;
    }
  }
  EXPECT_GE(sliding, 5);
}

INSTANTIATE_TEST_SUITE_P(ChungOoi, ObliqueOnPlane,
                         ::testing::Combine(::testing::Values("hertz_mindlin", "hooke"), ::testing::Values("thesis", "mindlin")),
                         [](const auto& info) { return std::string(std::get<0>(info.param)) + "_" + std::get<1>(info.param); });

TEST(ObliqueOnPlane, InitialSpinIsTakenUpAsTheSlidingSolutionSays) {
  // test 6: a normal impact at 3.9 m/s of a sphere spinning at -omega about y: its contact point slides at
  // omega R along +x throughout when omega R >= 3.5 mu (1 + e) v_n (omega >= 995 rad/s); then friction
  // sends it off at v_x = -mu (1 + e) v_n and its spin falls by 2.5 mu (1 + e) v_n / R
  for (const char* law : {"hertz_mindlin", "hooke"}) {
    for (double omega : {1100.0, 3000.0, 6000.0}) {
      BinaryImpact b = alumina(law, 0.98, 0.092);
      b.velocity = Vec3(0, 0, -3.9);
      b.angular_velocity = Vec3(0, -omega, 0);
      const BinaryImpactResult r = run_binary_impact(b);
      const double jt = 0.092 * 1.98 * 3.9;
      EXPECT_NEAR(r.velocity.x(), -jt, 0.01 * jt) << law << " " << omega;
      EXPECT_NEAR(r.angular_velocity.y(), -omega + 2.5 * jt / 0.0025, 0.01 * 2.5 * jt / 0.0025) << law << " " << omega;
      EXPECT_LE(r.worst_friction_along_slip, 1e-9) << law << " " << omega;
      expect_ledger_balances(r, std::string(law) + " spin " + std::to_string(omega));
    }
  }
}

// ---- two spheres: identical and of different radii (tests 7 and 8) ----

TEST(ObliquePair, IdenticalAndUnequalSpheresSlideWithTheImpulseSolution) {
  for (const char* law : {"hertz_mindlin", "hooke"}) {
    for (const double r2 : {0.0025, 0.005}) {
      BinaryImpact b = alumina(law, 0.5, 0.092);
      b.plane = false;
      b.shape2 = sphere_r(r2);
      // head on along z with a tangential speed along x: 5 m/s approaching, 5 m/s sliding
      b.velocity = Vec3(5.0, 0, -5.0);
      const BinaryImpactResult r = run_binary_impact(b);
      const double m1 = 4.0 / 3.0 * kPi * std::pow(0.0025, 3) * 4000.0;
      const double jn = r.normal_impulse, jt = r.tangential_impulse;
      EXPECT_NEAR(jt / (0.092 * jn), 1.0, 0.01) << law << " " << r2;
      // spins from the tangential impulse at each body's lever: dw = R J_t / I
      EXPECT_NEAR(std::abs(r.angular_velocity.y()), 0.0025 * jt / (0.4 * m1 * 0.0025 * 0.0025), 0.01 * std::abs(r.angular_velocity.y()))
          << law;
      const double m2 = 4.0 / 3.0 * kPi * std::pow(r2, 3) * 4000.0;
      EXPECT_NEAR(std::abs(r.angular_velocity2.y()), r2 * jt / (0.4 * m2 * r2 * r2), 0.01 * std::abs(r.angular_velocity2.y())) << law;
      EXPECT_NEAR((m1 * (r.velocity - Vec3(5, 0, -5)) + m2 * r.velocity2).norm(), 0.0, 1e-9 * m1 * 5.0) << law;  // momentum
      EXPECT_LE(r.worst_friction_along_slip, 1e-9) << law;
      expect_ledger_balances(r, std::string(law) + " pair " + std::to_string(r2));
    }
  }
}

// ---- the laws' parts ----

TEST(TangentialStiffness, ThesisAndMindlinRatiosForLikeMaterialsAndARigidWall) {
  MaterialTable mats;
  const double g = 10e6, nu = 0.23;
  const int a = mats.add("a", 3000.0, g, nu);
  const int w = mats.add("w", 1.0, std::numeric_limits<double>::infinity(), 0.3);
  mats.set_pair(a, a, 0.5, 0.5, 0.0);
  mats.set_pair(a, w, 0.5, 0.5, 0.0);
  ContactGeometry geo;
  geo.overlap = 1e-4;
  geo.radius = 0.01;
  geo.mass = 0.01;
  for (const char* law : {"hooke", "hertz_mindlin"}) {
    const Stiffness thesis = make_contact_model(law, "exact", "none", "applied", "thesis").elastic->stiffness(geo, mats.pair(a, a));
    const Stiffness mindlin = make_contact_model(law, "exact", "none", "applied", "mindlin").elastic->stiffness(geo, mats.pair(a, a));
    // k_t against the tangent normal stiffness 2 E* sqrt(R* d) (Hertz) or 2 E* sqrt(R*) (the same ratio for Hooke)
    EXPECT_NEAR(thesis.k_t / thesis.s_n, 2.0 / (1.0 + nu), 1e-12) << law;
    EXPECT_NEAR(mindlin.k_t / mindlin.s_n, 2.0 * (1.0 - nu) / (2.0 - nu), 1e-12) << law;
    // against a rigid wall: E* = E / (1 - nu^2), G* = G / (2 - nu): the particle's alone
    const Stiffness wall = make_contact_model(law, "exact", "none", "applied", "mindlin").elastic->stiffness(geo, mats.pair(a, w));
    EXPECT_NEAR(wall.k_t / wall.s_n, 2.0 * (1.0 - nu) / (2.0 - nu), 1e-12) << law;
  }
  EXPECT_NEAR(mats.pair(a, w).youngs_modulus, 2.0 * g * (1.0 + nu) / (1.0 - nu * nu), 1e-6);
  EXPECT_THROW(mats.set_pair(w, w, 0.5, 0.5, 0.0), std::invalid_argument);
}

/// One Hertz contact of a material with itself (G 10 MPa, nu 0.25) for the tangential law on its own: the
/// pair's restitution and friction, the contact's overlap and relative velocity (R* 10 mm, m* 10 g).
struct SpringCase {
  MaterialTable mats;
  ContactModel model = make_contact_model("hertz_mindlin");
  ContactGeometry geo;
  SpringCase(double e, double mu, double overlap, const Vec3& velocity) {
    const int a = mats.add("a", 3000.0, 10e6, 0.25);
    mats.set_pair(a, a, e, mu, 0.0);
    geo.radius = 0.01;
    geo.mass = 0.01;
    geo.overlap = overlap;
    geo.velocity = velocity;
  }
  const PairParameters& pair() const { return mats.pair(0, 0); }
};

TEST(TangentialSpring, AGrowingStiffnessNeverCreatesEnergy) {
  // the spring loaded, then the normal overlap (and with Hertz k_t) doubled with no tangential motion: the
  // spring keeps its force, so its energy falls (never rises) and the step's dissipation is not negative
  const SpringCase c(1.0, 0.5, 1e-4, Vec3(0.01, 0, 0));
  const ContactModel& m = c.model;
  const PairParameters& p = c.pair();
  ContactGeometry geo = c.geo;
  ContactHistory h;
  Stiffness s = m.elastic->stiffness(geo, p);
  const double big = 1e9;  // no limit
  TangentialResult r = m.tangential->force(geo, p, s, Damping{}, big, 1e-5, h);
  const double f1 = r.force.norm(), u1 = r.elastic;
  geo.overlap = 4e-4;
  geo.velocity = Vec3::Zero();
  s = m.elastic->stiffness(geo, p);
  r = m.tangential->force(geo, p, s, Damping{}, big, 1e-5, h);
  EXPECT_NEAR(r.force.norm(), f1, 1e-12 * f1);
  EXPECT_LT(r.elastic, u1);
  EXPECT_GE(r.dissipated, 0.0);
  // and falling back: the spring keeps its stretch, its force and energy fall with k_t
  geo.overlap = 1e-4;
  s = m.elastic->stiffness(geo, p);
  const double u2 = r.elastic;
  r = m.tangential->force(geo, p, s, Damping{}, big, 1e-5, h);
  EXPECT_LT(r.elastic, u2);
  EXPECT_GE(r.dissipated, 0.0);
}

TEST(TangentialSpring, TheDashpotAloneBeyondTheLimitNeverPushesAlongTheSlide) {
  // the first step of a damped sliding contact: the spring is small, the dashpot alone exceeds mu F_n
  const SpringCase c(0.2, 0.3, 1e-7, Vec3(3.0, 0, -1.0));
  const ContactModel& m = c.model;
  const PairParameters& p = c.pair();
  ContactGeometry geo = c.geo;
  ContactHistory h;
  for (int k = 0; k < 20; ++k) {
    const Stiffness s = m.elastic->stiffness(geo, p);
    const Damping d = m.damping->damping(geo, p, s);
    const double fn = std::max(0.0, s.normal_force + d.gamma_n * 1.0);
    const TangentialResult r = m.tangential->force(geo, p, s, d, fn, 1e-6, h);
    EXPECT_LE(r.force.x(), 0.0) << k;
    EXPECT_NEAR(r.force.norm(), 0.3 * fn, 1e-9 * fn) << k;  // at the limit
    EXPECT_GE(r.dissipated, 0.0) << k;
    // the spring holds no more energy than the work the force has done so far
    EXPECT_LE(r.elastic, 0.3 * fn * 3.0 * 1e-6 * (k + 1)) << k;
    geo.overlap *= 1.5;
  }
}

// ---- scenarios: rigid walls and initial spins from YAML ----

TEST(ContactScenario, ARigidWallAndAnInitialSpinFromYaml) {
  const std::string yaml = R"(name: spin_on_plane
duration: 0.0004
time_step: 2e-8
max_speed: 5
gravity: [0, 0, 0]
materials:
  - {name: alumina, density: 4000, shear_modulus: 154471.5, poisson: 0.23}
  - {name: plate, density: 7800, rigid: true}
interactions:
  - {pair: [alumina, plate], restitution: 0.98, static_friction: 0.092}
  - {pair: [alumina, alumina], restitution: 0.98, static_friction: 0.092}
contact_model: {elastic: hertz_mindlin, rolling: none}
templates:
  - {name: ball, material: alumina, shape: {type: sphere, diameter: 5 mm}}
walls:
  - {name: plate, type: plane, material: plate, point: [0, 0, 0], normal: [0, 0, 1]}
factories:
  - type: bodies
    list:
      - {template: ball, position: [0, 0, 0.0025001], velocity: [0, 0, -3.9], angular_velocity: [0, -3000, 0]}
output: {interval: 0, vtk: false}
)";
  const Scenario s = load_text(yaml, "st_spin.yaml");
  ASSERT_EQ(s.factories.size(), 1u);
  // rigid: E* is the ball's E / (1 - nu^2)
  const Material& ball = s.materials.material(s.materials.find("alumina"));
  EXPECT_NEAR(s.materials.pair(0, 1).youngs_modulus, ball.youngs / (1.0 - 0.23 * 0.23), 1e-6 * ball.youngs);
  const std::string dir = (std::filesystem::temp_directory_path() / "st_contact_spin").string();
  const DemRunSummary sum = run_scenario(s, dir, nullptr);
  EXPECT_GT(sum.particles, 0u);
  st::core::Hdf5Reader r(dir + "/results.h5");
  const auto v = r.doubles("/checkpoint/velocity");
  const double jt = 0.092 * 1.98 * 3.9;
  EXPECT_NEAR(v.at(0), -jt, 0.01 * jt);  // the spin was there: friction sends the ball off along -x
  EXPECT_NEAR(v.at(2), 0.98 * 3.9, 0.01 * 3.9);
  // located errors: a rigid particle material, two rigid materials in a pair, a shear modulus beside rigid
  auto fails = [&](const std::string& from, const std::string& to, const std::string& what) {
    std::string bad = yaml;
    bad.replace(bad.find(from), from.size(), to);
    try {
      load_text(bad, "st_bad.yaml");
      ADD_FAILURE() << "accepted: " << to;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("st_bad.yaml:"), std::string::npos) << e.what();
    }
  };
  fails("material: alumina, shape", "material: plate, shape", "not rigid");
  fails("pair: [alumina, plate]", "pair: [plate, plate]", "two rigid");
  fails("density: 7800, rigid: true", "density: 7800, rigid: true, shear_modulus: 80000", "no shear modulus");
  fails("shear_modulus: 154471.5, ", "", "shear_modulus");
  fails("angular_velocity: [0, -3000, 0]", "angular_velocity: [0, -3000]", "three values");
}

}  // namespace

// ---- polyhedra: a UV sphere on the plane in several poses, two of them head on, contact features ----

namespace {

BinaryImpact uv_impact(int n) { return BinaryImpact::uv_sinter(n); }

class PolyhedralImpact : public ::testing::TestWithParam<int> {};

TEST_P(PolyhedralImpact, AUvSphereOnAPlaneIsTheSphereItApproximates) {
  const Quat poses[] = {Quat::Identity(), Quat(Eigen::AngleAxisd(0.5 * kPi, Vec3::UnitX())), Quat(Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized()))};
  for (int k = 0; k < 3; ++k) {
    BinaryImpact b = uv_impact(GetParam());
    b.orientation = poses[k];
    const BinaryImpactResult r = run_binary_impact(b);
    const double tol = k < 2 ? 1e-3 : 0.02;  // a face down is the law itself; a tilted body meets the plane off its centre
    EXPECT_NEAR(r.contact_time / r.analytic_contact_time, 1.0, tol) << k;
    EXPECT_NEAR(r.max_force / r.analytic_force, 1.0, tol) << k;
    EXPECT_LT(r.energy_error, 1e-4) << k;
    EXPECT_NEAR(std::hypot(r.velocity.x(), r.velocity.y()), 0.0, 1e-9) << k;  // frictionless: straight up
  }
}

TEST_P(PolyhedralImpact, TwoHeadOnInASymmetricPoseReboundAlongTheirLineOfCentres) {
  // 36 x 36: pole on pole (a vertex's fan on a vertex's fan); 18 x 18: their principal frames put an edge on
  // top, so two parallel edges meet. Before the axis without a preferred side: 10-11 degrees, 0.42-0.47 v/R,
  // rebound 0.936-0.949, and the 18 x 18 pair lost 0.24 % of its energy at every step
  double loss[2];
  for (int k = 0; k < 2; ++k) {
    BinaryImpact b = uv_impact(GetParam());
    b.plane = false;
    b.velocity = Vec3(0, 0, -0.5);
    b.velocity2 = Vec3(0, 0, 0.5);
    b.steps_per_contact = k == 0 ? 50 : 400;
    const BinaryImpactResult r = run_binary_impact(b);
    const Vec3 dv = r.velocity - r.velocity2;
    EXPECT_LT(std::atan2(std::hypot(dv.x(), dv.y()), dv.z()) * 180.0 / kPi, 0.5) << k;
    EXPECT_LT(r.angular_velocity.norm(), 0.01 * 0.5 / 0.02) << k;
    EXPECT_GE(dv.z(), 0.99) << k;
    loss[k] = std::abs(1.0 - r.kinetic_after / r.kinetic_before);
    EXPECT_LT(loss[k], 5e-4) << k;
  }
  EXPECT_LT(loss[1], loss[0]);  // falls with the step
}

INSTANTIATE_TEST_SUITE_P(Benchmarks, PolyhedralImpact, ::testing::Values(18, 36));

TEST(PolyhedralImpact, VertexFaceFaceFaceAndEdgeEdgeConserveEnergyToAnErrorThatFallsWithTheStep) {
  const Quat corner = Quat::FromTwoVectors(Vec3(1, 1, 1).normalized(), Vec3(0, 0, -1));
  const Quat edge(Eigen::AngleAxisd(kPi / 4, Vec3::UnitY()));
  struct Case {
    const char* name;
    Shape a, b;
    Quat qa, qb;
  } cases[] = {{"vertex-face", box_shape(0.03, 0.03, 0.03), box_shape(0.03, 0.03, 0.03), corner, Quat::Identity()},
               {"face-face", box_shape(0.03, 0.03, 0.03), box_shape(0.04, 0.04, 0.02), Quat::Identity(), Quat::Identity()},
               {"edge-edge", box_shape(0.03, 0.03, 0.03), box_shape(0.03, 0.03, 0.03), edge, Quat(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ())) * edge}};
  for (const Case& c : cases) {
    double err[2];
    for (int k = 0; k < 2; ++k) {
      BinaryImpact b = uv_impact(18);
      b.shape = c.a;
      b.shape2 = c.b;
      b.orientation = c.qa;
      b.orientation2 = c.qb;
      b.plane = false;
      b.velocity = Vec3(0, 0, -0.5);
      b.velocity2 = Vec3(0, 0, 0.5);
      b.steps_per_contact = k == 0 ? 50 : 100;
      const BinaryImpactResult r = run_binary_impact(b);
      err[k] = std::abs(1.0 - r.kinetic_after / r.kinetic_before);
    }
    EXPECT_LT(err[0], 5e-4) << c.name;
    EXPECT_LT(err[1], 0.5 * err[0]) << c.name;  // measured: a factor 8 per halving
  }
}

}  // namespace

// ---- the benchmarks as data: tests/data/dem/benchmarks/*.yaml, each stating its closed-form outcome ----

namespace {

// Every case's first lines state what theory says of it: "# expect_velocity: k vx vy vz tol" (particle k at
// the end, m/s), "# expect_spin: k wx wy wz tol" (a sphere's angular velocity, rad/s) and "# expect_ledger:
// tol" (the dissipated energy against the kinetic energy lost, relative, never negative). The driver runs
// each, checks them from results.h5, then runs it in two halves with a restart (inside the contact) and
// compares the end bit for bit.
TEST(Regression, ImpactBenchmarkCasesMeetTheirClosedForms) {
  std::size_t cases = 0, checks = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(SINTERTWIN_SOURCE_DIR) / "tests/data/dem/benchmarks")) {
    if (e.path().extension() != ".yaml") continue;
    ++cases;
    const std::string name = e.path().stem().string();
    const std::string dir = (std::filesystem::temp_directory_path() / "st_dem_benchmarks" / name).string();
    const Scenario s = Scenario::load(e.path().string());
    run_scenario(s, dir + "/full", nullptr);
    st::core::Hdf5Reader r(dir + "/full/results.h5");
    const auto v = r.doubles("/checkpoint/velocity"), l = r.doubles("/checkpoint/angular_momentum");
    const auto tm = r.i64("/checkpoint/template");
    std::ifstream in(e.path());
    std::string line;
    while (std::getline(in, line) && line.rfind("#", 0) == 0) {
      std::smatch m;
      if (std::regex_search(line, m, std::regex("^# expect_velocity: (\\S+) (\\S+) (\\S+) (\\S+) (\\S+)"))) {
        const std::size_t k = std::stoul(m[1]);
        ASSERT_LT(3 * k + 2, v.size()) << name;
        const Vec3 got(v[3 * k], v[3 * k + 1], v[3 * k + 2]), want(std::stod(m[2]), std::stod(m[3]), std::stod(m[4]));
        EXPECT_LT((got - want).norm(), std::stod(m[5])) << name << ": " << got.transpose();
        ++checks;
      } else if (std::regex_search(line, m, std::regex("^# expect_spin: (\\S+) (\\S+) (\\S+) (\\S+) (\\S+)"))) {
        const std::size_t k = std::stoul(m[1]);
        const ParticleTemplate& t = s.templates.at(static_cast<std::size_t>(tm.at(k)));
        ASSERT_TRUE(t.shape.is_sphere()) << name;
        const double inertia = 0.4 * t.mass * t.shape.sphere_radius * t.shape.sphere_radius;
        const Vec3 got = Vec3(l[3 * k], l[3 * k + 1], l[3 * k + 2]) / inertia, want(std::stod(m[2]), std::stod(m[3]), std::stod(m[4]));
        EXPECT_LT((got - want).norm(), std::stod(m[5])) << name << ": " << got.transpose();
        ++checks;
      } else if (std::regex_search(line, m, std::regex("^# expect_ledger: (\\S+)"))) {
        const auto kin = r.doubles("/series/kinetic_energy"), rot = r.doubles("/series/rotational_energy"),
                   diss = r.doubles("/series/dissipated_energy");
        ASSERT_GE(kin.size(), 2u) << name;
        const double e0 = kin.front() + rot.front(), lost = e0 - kin.back() - rot.back();
        EXPECT_NEAR(diss.back(), lost, std::stod(m[1]) * std::abs(lost) + 1e-4 * e0) << name;
        for (double d : diss) EXPECT_GE(d, -1e-12 * e0) << name;
        ++checks;
      }
    }
    st::test::expect_restart_matches(s, dir, r, name);
  }
  EXPECT_GE(cases, 3u);
  EXPECT_GE(checks, 8u);
}

}  // namespace
