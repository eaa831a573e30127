// Walls of convex solids (dem::Wall::pieces): a plate's rim and a blade's tip are met as a particle
// would meet another particle (GJK/EPA and the smooth maximum depth), so a contact there starts from
// zero depth. The one-sided surface of the same plate jumps: its vertex test counts a vertex behind the
// plane with its whole depth once its projection enters the triangle (measured: a cross-flow turbine's
// blade tip put 95 J into one contact within 1000 steps and stopped a transfer-point run).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dem/contact_law.hpp"
#include "dem/narrow_phase.hpp"
#include "dem/system.hpp"
#include "dem/walls.hpp"

using namespace st::dem;

namespace {

struct Pair {
  MaterialTable mats;
  int sinter = 0, steel = 0;
};

/// Elastic and frictionless sinter on steel: the total energy is a constant of the motion.
Pair elastic_pair() {
  Pair p;
  p.sinter = p.mats.add("sinter_C", 1455.0, 10e6, 0.25);
  p.steel = p.mats.add("steel", 7850.0, 210e9, 0.25);
  p.mats.set_pair(p.sinter, p.sinter, 1.0, 0.0, 0.0);
  p.mats.set_pair(p.sinter, p.steel, 1.0, 0.0, 0.0);
  return p;
}

Shape shape_of(const std::string& kind) {
  Shape s;
  if (kind == "sphere") {
    s.sphere_radius = 0.02;
  } else {
    const TriMesh m = kind == "box" ? box(0.04, 0.04, 0.04) : uv_sphere(0.04, 12, 12);
    s.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(m));
  }
  return s;
}

/// A plate 10 mm thick under z = 0 over x < 0 (its rim at x = 0, facing +x), as a convex solid or as
/// its one-sided top surface.
Wall rim_plate(const Pair& p, bool solid) {
  const Vec3 a(-0.5, -0.5, 0), b(0, -0.5, 0), c(0, 0.5, 0), d(-0.5, 0.5, 0);
  if (solid) return System::solid_wall("plate", p.steel, {slab_mesh(a, b, c, d, 0.0, 0.01)});
  return System::mesh_wall("plate", p.steel, quad_mesh(a, b, c, d));
}

struct RimCase {
  std::string body;
  bool solid;
};
void PrintTo(const RimCase& c, std::ostream* os) { *os << c.body << (c.solid ? " solid" : " surface"); }
class RimImpact : public ::testing::TestWithParam<RimCase> {};

/// A body whose lower part lies 8 mm below the plate's top moves at 1 m/s straight at the rim, without
/// gravity; returns the largest relative change of the total energy and the final velocity along x.
std::pair<double, double> rim_impact(const RimCase& c) {
  Pair p = elastic_pair();
  System sys(p.mats, make_contact_model("hooke", "exact", "none"));
  const Shape shape = shape_of(c.body);
  const int t = sys.add_template(ParticleTemplate::make("40_body", p.sinter, shape, 0.0, sys.materials()));
  sys.add_wall(rim_plate(p, c.solid));
  sys.set_gravity(Vec3::Zero());
  sys.set_time_step(2e-6, 1.0);
  const double half = c.body == "box" ? 0.02 : shape.bounding_radius();
  sys.add_particle(t, Vec3(half + 0.002, 0, half - 0.008), Vec3(-1.0, 0, 0));
  const double e0 = sys.energies().total();
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    sys.step();
    worst = std::max(worst, std::abs(sys.energies().total() / e0 - 1.0));
  }
  return {worst, sys.velocity(0).x()};
}

TEST_P(RimImpact, SolidConservesEnergyAndRebounds) {
  const auto [drift, vx] = rim_impact(GetParam());
  if (GetParam().solid) {
    // measured: sphere 6.6e-5, UV sphere 5.0e-5 (both glance off the rim's upper edge, vx 0.27 and 0.26
    // m/s: the elastic reflection on a normal 31 deg above the horizontal gives 0.47 for a smooth sphere,
    // the rest goes up); the box's front face meets the rim's end face with only its two lower corners
    // inside the plate (the plate's upper edge crossing the face has no vertex in the smooth maximum: the
    // polyhedral contact's approximation at an edge crossing a face, the same between two particles):
    // 1.7e-2, and it is sent straight back at 0.55 m/s
    EXPECT_LT(drift, GetParam().body == "box" ? 3e-2 : 2e-4) << "an elastic impact on the rim keeps the energy";
    EXPECT_GT(vx, 0.2) << "the rim stops the body and sends it back";
  } else {
    // the surface's rim: the vertices below the top count with their whole depth as they cross x = 0
    // (measured: the energy grows 3900-fold and the body is pushed on over the plate)
    EXPECT_GT(drift, 10.0) << "the one-sided surface was expected to jump at its rim (what the solids fix)";
  }
}

INSTANTIATE_TEST_SUITE_P(Bodies, RimImpact,
                         ::testing::Values(RimCase{"box", true}, RimCase{"uv_sphere", true}, RimCase{"sphere", true},
                                           RimCase{"box", false}),
                         [](const auto& info) { return info.param.body + (info.param.solid ? "_solid" : "_surface"); });

TEST(WallSolids, FaceOnImpactMatchesTheSurfaceOfTheSamePlate) {
  // away from the rim the solid's top is the surface: the same rebound and peak force (e = 0.43)
  for (const char* body : {"box", "uv_sphere"}) {
    double peak[2] = {0, 0}, rebound[2] = {0, 0};
    for (int solid = 0; solid < 2; ++solid) {
      Pair p = elastic_pair();
      p.mats.set_pair(p.sinter, p.steel, 0.43, 0.0, 0.0);
      System sys(p.mats, make_contact_model("hooke", "exact", "none"));
      const Shape shape = shape_of(body);
      const int t = sys.add_template(ParticleTemplate::make("40_body", p.sinter, shape, 0.0, sys.materials()));
      sys.add_wall(rim_plate(p, solid == 1));
      sys.set_gravity(Vec3::Zero());
      sys.set_time_step(2e-6, 5.0);
      sys.add_particle(t, Vec3(-0.2, 0, shape.bounding_radius() + 1e-4), Vec3(0, 0, -5.0));
      for (int k = 0; k < 20000; ++k) {
        sys.step();
        peak[solid] = std::max(peak[solid], sys.compressive_force(0));
      }
      rebound[solid] = sys.velocity(0).norm() / 5.0;
    }
    EXPECT_GT(peak[0], 0.0) << body;
    // the surface's vertex depths and the solid's EPA depth with its patch agree to 0.1 % (measured: a
    // face-on box 5e-5 in the peak force, 3e-4 in the rebound)
    EXPECT_NEAR(peak[1] / peak[0], 1.0, 1e-3) << body;
    EXPECT_NEAR(rebound[1], rebound[0], 1e-3) << body;
  }
}

TEST(WallSolids, ThickBladesDoTheWorkTheLedgerBooks) {
  // elastic, frictionless polyhedra fall into a thick-bladed rotor at 30 rpm: kinetic + rotational +
  // potential + elastic energy changes by the work the rotor does, and the rotor's power is its torque
  // times its speed
  Pair p = elastic_pair();
  System sys(p.mats, make_contact_model("hooke", "exact", "none"));
  const int t = sys.add_template(ParticleTemplate::make("25_body", p.sinter, shape_of("uv_sphere"), 0.0, sys.materials()));
  Blades b;
  b.count = 6;
  b.inner_diameter = 0.15;
  b.outer_diameter = 0.4;
  b.width = 0.2;
  b.segments = 2;
  b.thickness = 0.01;
  Wall w = System::solid_wall("rotor", p.steel, blades_solids(b));
  ASSERT_EQ(w.pieces.size(), 12u);
  w.motion = rotation_motion(Vec3::Zero(), Vec3::UnitY(), 30 * 2 * M_PI / 60);
  sys.add_wall(w);
  sys.set_time_step(2e-6, 4.0);
  for (int k = 0; k < 6; ++k) sys.add_particle(t, Vec3(-0.12 + 0.05 * k, 0.04 * (k % 2) - 0.02, 0.25), Vec3(0, 0, -2.0));
  const Energies e0 = sys.energies();
  const double scale = e0.kinetic + 6 * sys.particle_template(t).mass * 9.81 * 0.5;
  double worst = 0.0, worst_power = 0.0, max_power = 0.0;
  for (int k = 0; k < 100000; ++k) {
    sys.step();
    const Energies e = sys.energies();
    const double mech = e.kinetic + e.rotational + e.potential + e.elastic;
    const double mech0 = e0.kinetic + e0.rotational + e0.potential + e0.elastic;
    worst = std::max(worst, std::abs(mech - mech0 - e.wall_work) / scale);
    const Wall& r = sys.wall(0);
    worst_power = std::max(worst_power, std::abs(r.power + r.torque.dot(r.motion.omega * r.motion.axis)));
    max_power = std::max(max_power, std::abs(r.power));
  }
  EXPECT_GT(max_power, 1e-2) << "the blades hit the bodies";
  EXPECT_GT(std::abs(sys.energies().wall_work), 1e-4);
  EXPECT_LT(worst, 5e-3);
  EXPECT_LT(worst_power, 1e-9 * std::max(1.0, max_power));
}

TEST(WallSolids, RefusedWhenOpenNotConvexOrInsideOut) {
  const TriMesh slab = slab_mesh(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), 0.0, 0.1);
  EXPECT_NO_THROW(System::solid_wall("ok", 0, {slab}));
  TriMesh open = slab;
  open.triangles.pop_back();
  TriMesh inside_out = slab;
  for (auto& tr : inside_out.triangles) std::swap(tr[1], tr[2]);
  TriMesh dented = slab;
  dented.vertices[0] = Vec3(0.5, 0.5, -0.05);  // a front corner pushed in, behind the back
  auto message = [](const TriMesh& m) {
    try {
      System::solid_wall("w", 0, {box(1, 1, 1), m});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(open).find("solid 1 of the wall: not closed"), std::string::npos) << message(open);
  EXPECT_NE(message(inside_out).find("solid 1 of the wall: triangle 0 does not face outward"), std::string::npos) << message(inside_out);
  EXPECT_NE(message(dented).find("solid 1 of the wall"), std::string::npos) << message(dented);
  EXPECT_THROW(slab_mesh(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0.2), Vec3(0, 1, 0), 0.0, 0.1), std::invalid_argument);  // not planar
  EXPECT_THROW(slab_mesh(Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.0, 0.1), std::invalid_argument);  // crossed
}

}  // namespace
