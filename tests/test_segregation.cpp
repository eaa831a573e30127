// Segregation at bunker discharge: the profile's mobilities reproduce its discharge when a charge of its
// PSD is emptied, a uniform profile is the well-mixed holdup, the CSV round trip and its located errors, the
// bunker's dynamic run over a cycle (mass conserved, the discharge PSD drifting with a profile and constant
// without), the DEM pile's binning by discharge order, a small DEM filling through the source (cached), and
// the filling belt's stratified layer (the coarse on top, thrown farther).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <fstream>
#include <iterator>

#include "core/config.hpp"
#include "core/hdf5.hpp"
#include "coupling/bunker_fill.hpp"
#include "dem/simulation.hpp"
#include "plant/dynamic.hpp"
#include "plant/segregation.hpp"
#include "test_util.hpp"

using namespace st;
namespace fs = std::filesystem;

namespace {
std::string write_temp(const std::string& name, const std::string& text) { return test::write_temp("sintertwin_seg_tests", name, text); }

/// Three classes, five bins: the fine class leaves first, the coarse one last (a core flow's profile).
Eigen::MatrixXd core_flow_profile() {
  Eigen::MatrixXd d(5, 3);
  d << 0.05, 0.25, 0.70,  //
      0.15, 0.30, 0.55,   //
      0.25, 0.35, 0.40,   //
      0.35, 0.35, 0.30,   //
      0.45, 0.35, 0.20;
  return d;
}

/// Empties a charge of `m0` class masses from full, in `steps` equal steps of discharged mass; returns the
/// discharged mass per (bin, class).
Eigen::MatrixXd empty_charge(const plant::SegregationProfile& p, Eigen::VectorXd m, int steps) {
  const double total = m.sum();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p.bins()), m.size());
  const double dm = total / steps;
  for (int s = 0; s < steps; ++s) {
    // midpoint rule in the discharged fraction
    const double phi = (s + 0.5) / steps;
    const Eigen::VectorXd c = p.discharge_from(m, phi);
    const Eigen::VectorXd take = (dm * c).cwiseMin(m);
    m -= take;
    out.row(static_cast<Eigen::Index>(std::min<double>(p.bins() - 1, std::floor(phi * p.bins())))) += take.transpose();
  }
  return out;
}
}  // namespace

TEST(Segregation, MobilitiesReproduceTheProfileWhenItsChargeIsEmptied) {
  const plant::SegregationProfile p(core_flow_profile());
  const Eigen::VectorXd charge = p.charge();
  EXPECT_NEAR(charge.sum(), 1.0, 1e-12);
  const Eigen::MatrixXd out = empty_charge(p, 1000.0 * charge, 20000);
  // every class conserved: what left plus nothing held (the last bin empties the charge)
  EXPECT_NEAR(out.sum(), 1000.0, 1e-6);
  for (Eigen::Index b = 0; b < out.rows(); ++b) {
    const Eigen::VectorXd c = out.row(b).transpose() / out.row(b).sum();
    for (Eigen::Index i = 0; i < c.size(); ++i) EXPECT_NEAR(c(i), p.discharge()(b, i), 0.02) << "bin " << b << " class " << i;
  }
  // the fine class leaves first, the coarse one last
  EXPECT_GT(out(0, 2) / out.row(0).sum(), 0.6);
  EXPECT_LT(out(4, 2) / out.row(4).sum(), 0.3);
}

TEST(Segregation, AUniformProfileIsTheWellMixedHoldup) {
  Eigen::MatrixXd d(4, 3);
  for (int b = 0; b < 4; ++b) d.row(b) << 0.2, 0.3, 0.5;
  const plant::SegregationProfile p(d);
  Eigen::VectorXd h(3);
  h << 10.0, 50.0, 40.0;
  for (double phi : {0.0, 0.3, 0.77, 1.0}) {
    const Eigen::VectorXd c = p.discharge_from(h, phi);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(c(i), h(i) / h.sum(), 1e-12) << phi;
  }
  // an absent class (no mass in any bin) leaves with the holdup's mix too
  Eigen::MatrixXd e(2, 3);
  e << 0.0, 0.4, 0.6, 0.0, 0.4, 0.6;
  const plant::SegregationProfile q(e);
  const Eigen::VectorXd c = q.discharge_from(h, 0.25);
  EXPECT_NEAR(c(0), h(0) / h.sum(), 1e-12);
}

TEST(Segregation, CsvRoundTripAndLocatedErrors) {
  const pbm::SizeClasses classes = pbm::SizeClasses::from_uppers({0.1, 0.02, 0.01}, 0.02);
  const plant::SegregationProfile p(core_flow_profile());
  const std::string file = write_temp("profile.csv", p.csv(classes));
  const plant::SegregationProfile q = plant::read_segregation_csv(file, core::ConfigNode(), 3);
  ASSERT_EQ(q.bins(), 5u);
  EXPECT_LT((q.discharge() - p.discharge()).cwiseAbs().maxCoeff(), 1e-9);
  // a row with a wrong number of columns, a word, unequal bins: file:line:column
  auto error_of = [&](const std::string& text) {
    try {
      plant::read_segregation_csv(write_temp("bad.csv", text), core::ConfigNode(), 3);
    } catch (const core::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("discharged_pct,a,b,c\n50,1,2\n100,1,2,3\n").find("bad.csv:2:1"), std::string::npos);
  EXPECT_NE(error_of("50,1,2,3\n100,1,x,3\n").find("bad.csv:2:7"), std::string::npos);
  const std::string unequal = error_of("# c\n40,1,2,3\n100,1,2,3\n");
  EXPECT_NE(unequal.find("bad.csv:2:1"), std::string::npos) << unequal;
  EXPECT_NE(unequal.find("equal bins"), std::string::npos) << unequal;
  EXPECT_NE(error_of("50,1,2,3\n100,0,-1,3\n").find("bad.csv:2:"), std::string::npos);
}

namespace {
/// 200 t/h fill a 100 t bunker for half an hour, then the furnace draws 200 t/h; `segregation` is the
/// bunker's key (empty: none).
std::string cycle(const std::string& segregation) {
  return "name: cycle\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
         "size_classes: {edges: [0 mm, 6.3 mm, 16 mm, 100 mm], return_fines_cut: 6.3 mm}\n"
         "dynamic: {output_interval: 1 min, rtol: 1e-8}\n"
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 200 t/h, psd: {100 mm: 50 %, 16 mm: 30 %, 6.3 mm: 20 %},"
         " schedule: [{at: 0.5 h, mass_flow: 0 t/h}]}\n"
         "  - {name: bunker, type: bunker, feed: src, capacity: 100 t, initial_level: 0.001, degradation_intensity: 0,"
         " discharge_schedule: [{at: 0 h, discharge_rate: 0 t/h}, {at: 0.55 h, discharge_rate: 200 t/h}]" +
         (segregation.empty() ? std::string() : ", segregation: " + segregation) + "}\n"
         "  - {name: bf, type: blast_furnace, feed: bunker.out, residence_time: 0 s, partition: sharp, degradation_intensity: 0}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}

/// The configuration error of solving the bunker cycle with `segregation` (empty: none raised).
std::string steady_error(const std::string& name, const std::string& segregation) {
  plant::Flowsheet f = plant::Flowsheet::load(write_temp(name, cycle(segregation)));
  try {
    f.solve_steady();
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << name << ": no error";
  return {};
}
}  // namespace

TEST(Segregation, BunkerCycleDriftsWithAProfileAndConservesMass) {
  // the profile: the 16 mm and finer classes 80 % of the first discharge, 20 % of the last
  const std::string profile = write_temp("cycle_profile.csv",
                                         "discharged_pct,100 mm,16 mm,6.3 mm\n25,20,48,32\n50,40,36,24\n75,60,24,16\n100,80,12,8\n");
  plant::Flowsheet mixed = plant::Flowsheet::load(write_temp("mixed.yaml", cycle("")));
  plant::Flowsheet seg = plant::Flowsheet::load(write_temp("seg.yaml", cycle("{source: file, file: " + profile + "}")));
  const plant::DynamicResult a = plant::run_dynamic(mixed, 1.1 * 3600.0);
  const plant::DynamicResult b = plant::run_dynamic(seg, 1.1 * 3600.0);
  EXPECT_LT(a.max_mass_balance_error, 1e-7);
  EXPECT_LT(b.max_mass_balance_error, 1e-7);
  // the coarse share of the discharge while it discharges (holdup between 90 and 10 t)
  auto coarse_range = [](const plant::DynamicResult& r) {
    const auto& h = r.series("bunker.holdup_t");
    const auto& c = r.series("bunker.discharge_100mm_pct");
    double lo = 100.0, hi = 0.0;
    for (std::size_t k = 0; k < r.time.size(); ++k)
      if (r.time[k] > 0.56 * 3600 && h[k] < 90.0 && h[k] > 10.0) {
        lo = std::min(lo, c[k]);
        hi = std::max(hi, c[k]);
      }
    return std::pair{lo, hi};
  };
  const auto [alo, ahi] = coarse_range(a);
  const auto [blo, bhi] = coarse_range(b);
  EXPECT_NEAR(alo, ahi, 1e-6);   // well mixed: the same PSD throughout (the feed's 50 % less the inlet's breakage)
  EXPECT_NEAR(alo, 50.0, 2.0);
  EXPECT_LT(blo, 35.0);          // segregated: from about 25 % (at 90 t) up to about 75 % (at 10 t)
  EXPECT_GT(bhi, 65.0);
  // every class is conserved: over the cycle the same mass of each class leaves, mixed or not, so the charge
  // (what passes the 6.3 mm screen) is the same
  auto charged = [](const plant::DynamicResult& r) {
    double c = 0.0;
    const auto& ch = r.series("charged_t_per_h");
    for (std::size_t k = 1; k < r.time.size(); ++k) c += 0.5 * (ch[k] + ch[k - 1]) * (r.time[k] - r.time[k - 1]) / 3600.0;
    return c;
  };
  EXPECT_GT(charged(a), 70.0);
  EXPECT_NEAR(charged(b), charged(a), 2e-3 * charged(a));
}

TEST(Segregation, AProfileWithBinsOfOneClassRunsThroughABunkerCycle) {
  // the profile a 60-sphere slice gave: bins of only the fine classes, bins of only the coarse one; the
  // bunker is filled while it discharges, so its holdup runs out of a bin's mobile classes before the bin
  // ends (a jump to the holdup's mix there stopped CVODE: "corrector convergence test failed")
  const std::string csv = write_temp("one_class.csv",
                                     "discharged_pct,100 mm,16 mm,6.3 mm\n10,0,61.6823459,38.3176541\n20,0,61.6823459,38.3176541\n"
                                     "30,0,61.6823459,38.3176541\n40,34.4948534,40.4051111,25.1000355\n50,100,0,0\n60,100,0,0\n"
                                     "70,66.9804985,20.3672031,12.6522984\n80,0,61.6823459,38.3176541\n90,98.5759655,0.878377897,0.54565662\n"
                                     "100,52.2185306,29.4727312,18.3087382\n");
  plant::Flowsheet f = plant::Flowsheet::load(write_temp("one_class.yaml", cycle("{source: file, file: " + csv + "}")));
  f.solve_steady();
  const plant::DynamicResult r = plant::run_dynamic(f, 1.1 * 3600.0);
  EXPECT_LT(r.max_mass_balance_error, 1e-7);
  EXPECT_NEAR(r.time.back(), 1.1 * 3600.0, 1e-6);
  // the discharge follows the profile: only coarse while the bunker passes its coarse bins
  const auto& coarse = r.series("bunker.discharge_100mm_pct");
  EXPECT_GT(*std::max_element(coarse.begin(), coarse.end()), 90.0);
  EXPECT_LT(*std::min_element(coarse.begin(), coarse.end()), 10.0);
}

TEST(Segregation, DischargeOrderBinsThePileByMass) {
  // a column of fine particles on the axis above coarse ones at the rim: core flow takes the fine first,
  // mass flow the lowest (the coarse) first
  std::vector<coupling::PileParticle> pile;
  for (int k = 0; k < 10; ++k) pile.push_back({dem::Vec3(0.0, 0.0, 0.1 + 0.01 * k), 1, 1.0});
  for (int k = 0; k < 5; ++k) pile.push_back({dem::Vec3(0.2, 0.0, 0.01 * k), 0, 2.0});
  coupling::FillOptions o;
  o.bins = 2;
  o.discharge = "core_flow";
  const Eigen::MatrixXd core = coupling::discharge_by_group(pile, 2, o);
  EXPECT_NEAR(core(0, 1), 1.0, 1e-12);
  EXPECT_NEAR(core(1, 0), 1.0, 1e-12);
  o.discharge = "mass_flow";
  const Eigen::MatrixXd mass = coupling::discharge_by_group(pile, 2, o);
  EXPECT_NEAR(mass(0, 0), 1.0, 1e-12);
  // a particle on a bin edge is split by mass: three bins of 20/3 kg
  o.bins = 3;
  const Eigen::MatrixXd three = coupling::discharge_by_group(pile, 2, o);
  EXPECT_NEAR(three(1, 0), (10.0 - 20.0 / 3.0) / (20.0 / 3.0), 1e-12);
  // an explicit order (the simulated discharge's): every particle exactly once
  std::vector<std::size_t> order(pile.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = order.size() - 1 - k;  // the coarse rim first
  EXPECT_NEAR(coupling::discharge_by_group(pile, 2, order, 2)(0, 0), 1.0, 1e-12);
  order.back() = order.front();
  EXPECT_THROW(coupling::discharge_by_group(pile, 2, order, 2), std::invalid_argument);
  order.pop_back();
  EXPECT_THROW(coupling::discharge_by_group(pile, 2, order, 2), std::invalid_argument);
  // the simulated order is not a key of the settled positions
  o.discharge = "outlet";
  EXPECT_THROW(coupling::key_order(pile, o), std::invalid_argument);
}

namespace {
/// A bunker of 25 m2 fed 50 % of 16-100 mm, 30 % of 6.3-16 mm and 20 % of fines, and the filling's options.
struct FillCase {
  pbm::SizeClasses classes{{0.0, 0.0063, 0.016, 0.1}, 0.0063};
  plant::SegregationSpec x;
  coupling::FillOptions o;
  explicit FillCase(int particles) {
    x.classes = &classes;
    x.node = "bunker";
    x.cross_section = 25.0;
    x.inflow_psd = Eigen::Vector3d(0.5, 0.3, 0.2);
    o.parameters = test::source_path("configs/dem/thesis_ch6.yaml");
    o.particles = particles;
  }
};

/// The triangles of a filling scenario's bunker walls; each must face the axis (its normal, by the
/// right-hand rule over its corners, points to a point on it) and lie within |y| <= half_depth.
int bunker_triangles(const std::string& yaml, double half_depth) {
  const dem::Scenario sc = dem::Scenario::from_node(core::load_yaml_string(yaml, "fill"));
  const dem::Simulation sim(sc);
  const dem::System& sys = sim.system();
  int triangles = 0;
  for (std::size_t w = 0; w < sys.wall_count(); ++w) {
    const dem::Wall& wall = sys.wall(static_cast<int>(w));
    if (wall.name != "bunker") continue;
    for (std::size_t t = 0; t < wall.normals.size(); ++t) {
      const dem::Vec3 p = wall.mesh.vertices[static_cast<std::size_t>(wall.mesh.triangles[t][0])];
      EXPECT_GT(wall.normals[t].dot(dem::Vec3(0.0, 0.0, 0.1) - p), 0.0) << "triangle " << t;
      for (int k = 0; k < 3; ++k)
        EXPECT_LE(std::abs(wall.mesh.vertices[static_cast<std::size_t>(wall.mesh.triangles[t][k])].y()), half_depth + 1e-12) << "triangle " << t;
      ++triangles;
    }
  }
  return triangles;
}
}  // namespace

TEST(Segregation, TheModelBunkerHasAHopperAndAGateForTheSimulatedDischarge) {
  FillCase fc(500);
  const plant::SegregationSpec& x = fc.x;
  coupling::FillOptions& o = fc.o;
  const coupling::FillScenario s = coupling::make_fill_scenario(x, o, 0, 1e-5);
  // the outlet: a quarter of the width, but at least five of the largest spheres (16-100 mm as 40 mm); the
  // hopper at 60 deg
  ASSERT_EQ(s.groups.size(), 2u);
  EXPECT_NEAR(s.groups[0].diameter, 0.04, 1e-12);
  EXPECT_NEAR(s.outlet, std::min(0.9 * s.width, std::max(0.25 * s.width, 5 * 0.04)), 1e-12);
  EXPECT_NEAR(s.hopper_depth, 0.5 * (s.width - s.outlet) * std::tan(M_PI / 3.0), 1e-12);
  EXPECT_NE(s.yaml.find("name: gate, type: plate"), std::string::npos);
  EXPECT_NE(s.yaml.find("type: quads"), std::string::npos);
  EXPECT_GT(s.duration, o.fill_time + o.settle_time + o.discharge_time);
  EXPECT_EQ(bunker_triangles(s.yaml, 0.5 * s.width), 16);  // four sides and four hopper walls, two triangles each, facing the axis
  // the thesis's EDEM sizes: a coarse class as a sphere of its upper sieve edge (up to largest_diameter)
  coupling::FillOptions up = o;
  up.class_diameter = "upper_edge";
  EXPECT_NEAR(coupling::make_fill_scenario(x, up, 0, 1e-5).groups[0].diameter, 0.05, 1e-12);
  up.largest_diameter = 0.2;
  EXPECT_NEAR(coupling::make_fill_scenario(x, up, 0, 1e-5).groups[0].diameter, 0.1, 1e-12);
  EXPECT_THROW(coupling::class_diameter("median"), std::invalid_argument);
  // a keyed order on a flat floor: the closed box of before
  o.discharge = "core_flow";
  o.hopper_angle = 0.0;
  const coupling::FillScenario b = coupling::make_fill_scenario(x, o, 0, 1e-5);
  EXPECT_EQ(b.outlet, 0.0);
  EXPECT_NE(b.yaml.find("type: box"), std::string::npos);
  EXPECT_EQ(b.yaml.find("gate"), std::string::npos);
}

TEST(Segregation, ASliceModelHasAWedgeHopperOverASlotAndFlatEndWalls) {
  FillCase fc(2000);
  const plant::SegregationSpec& x = fc.x;
  coupling::FillOptions& o = fc.o;
  const coupling::FillScenario sq = coupling::make_fill_scenario(x, o, 0, 1e-5);
  EXPECT_EQ(sq.depth, sq.width);  // a square bunker
  o.slice = 4.0;
  o.stream_width = 1.0;
  const coupling::FillScenario s = coupling::make_fill_scenario(x, o, 0, 1e-5);
  const double d_max = 0.04;  // 16-100 mm as 40 mm spheres
  EXPECT_NEAR(s.depth, 4.0 * d_max, 1e-12);
  EXPECT_GT(s.width, sq.width);  // the same charge, a wider model
  // the charge's volume: the wedge full and fill_aspect W deep above the bin's floor
  double charge = 0.0, rho = 0.0;
  for (const auto& g : s.groups) charge += g.count * g.mass;
  rho = s.groups[0].mass / (M_PI / 6.0 * std::pow(s.groups[0].diameter, 3));
  const double wedge = 0.5 * (s.width + s.outlet) * s.hopper_depth * s.depth;
  EXPECT_NEAR(wedge + o.fill_aspect * s.width * s.width * s.depth, charge / (0.6 * rho), 1e-9 * charge / rho);
  EXPECT_NEAR(s.hopper_depth, 0.5 * (s.width - s.outlet) * std::tan(M_PI / 3.0), 1e-12);
  EXPECT_NEAR(s.release_half.y(), 0.5 * s.depth, 1e-12);  // the stream across the slice's depth
  EXPECT_NE(s.yaml.find(fmt::format("size: [{:.9g}, {:.9g}]", s.outlet + d_max, s.depth + d_max)), std::string::npos);  // the gate under the slot
  // two sides and their wedge walls, two end walls over two trapezoids, two triangles each, facing the
  // axis, nothing outside the slice's depth
  EXPECT_EQ(bunker_triangles(s.yaml, 0.5 * s.depth), 16);
  // the core-flow key of a slice is the distance from the slot's plane
  coupling::FillOptions k = o;
  k.discharge = "core_flow";
  const auto& key = coupling::discharge_order("core_flow").key;
  EXPECT_DOUBLE_EQ(key(dem::Vec3(0.1, 0.07, 0.2), k), key(dem::Vec3(0.1, 0.0, 0.2), k));
  k.slice = 0.0;  // a square bunker's: the distance from the outlet's axis
  EXPECT_LT(key(dem::Vec3(0.1, 0.07, 0.2), k), key(dem::Vec3(0.1, 0.0, 0.2), k));
}

TEST(Segregation, DemFillingThroughTheSourceIsCached) {
  auto ctx = std::make_shared<coupling::DemContext>();
  ctx->cache_dir = (fs::temp_directory_path() / "sintertwin_seg_tests" / "cache").string();
  fs::remove_all(ctx->cache_dir);
  coupling::register_dem_segregation_source(plant::segregation_sources(), ctx);
  const std::string seg = "{source: dem, particles: 60, replicates: 1, fill_time: 0.5 s, settle_time: 1 s, settle_speed: 0.1 m/s, bins: 4, fill_aspect: 1.0}";
  const std::string file = write_temp("dem.yaml", cycle(seg));
  plant::Flowsheet f = plant::Flowsheet::load(file);
  f.solve_steady();
  std::size_t written = 0;
  for (const auto& e : fs::directory_iterator(ctx->cache_dir)) written += e.path().extension() == ".csv" || e.path().extension() == ".vtp";
  EXPECT_EQ(written, 3u);  // the profile, replicate 0's profile, its pile
  const plant::DynamicResult r = plant::run_dynamic(f, 1.1 * 3600.0);
  EXPECT_LT(r.max_mass_balance_error, 1e-7);
  // read back from the cache, nothing built: the same dynamic run
  ctx->read_only = true;
  plant::Flowsheet g = plant::Flowsheet::load(file);
  g.solve_steady();
  const plant::DynamicResult s = plant::run_dynamic(g, 1.1 * 3600.0);
  ASSERT_EQ(r.time.size(), s.time.size());
  const auto& x = r.series("bunker.discharge_100mm_pct");
  const auto& y = s.series("bunker.discharge_100mm_pct");
  const auto& held = r.series("bunker.holdup_t");
  // the cache holds the profile to 9 digits; near empty the last tonnes' mix is that sensitive, and on a
  // bin's edge (every 25 t) the output may fall just before or after the edge's event
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double to_edge = std::abs(held[k] - 25.0 * std::round(held[k] / 25.0));
    if (held[k] > 1.0 && to_edge > 0.5) {
      EXPECT_NEAR(x[k], y[k], 1e-3) << r.time[k];
    }
  }
  // an outlet the coarse spheres cannot pass: the flow stops with the pile in the bunker, a located error
  ctx->read_only = false;
  const std::string small = "particles: 60, replicates: 1, fill_time: 0.5 s, settle_time: 1 s, settle_speed: 0.1 m/s, fill_aspect: 1.0";
  std::string e = steady_error("arch.yaml", "{source: dem, " + small + ", outlet_share: 0.05, outlet_diameters: 1, stall_time: 0.3 s}");
  EXPECT_NE(e.find("arch.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("stays in the bunker"), std::string::npos) << e;
  // a slice, filled and discharged through its slot; a slice shallower than two spheres refused
  {
    plant::Flowsheet f = plant::Flowsheet::load(write_temp("slice.yaml", cycle("{source: dem, " + small + ", slice: 3, stream_width: 1}")));
    f.solve_steady();
    EXPECT_LT(plant::run_dynamic(f, 1.1 * 3600.0).max_mass_balance_error, 1e-7);
    int slices = 0;  // its scenario in the cache names the slice
    for (const auto& entry : fs::directory_iterator(ctx->cache_dir)) {
      if (entry.path().extension() != ".yaml") continue;
      std::ifstream in(entry.path());
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      slices += text.find(", a slice ") != std::string::npos;
    }
    EXPECT_EQ(slices, 1);
  }
  try {
    plant::Flowsheet::load(write_temp("slice1.yaml", cycle("{source: dem, " + small + ", slice: 1.5}")));
    ADD_FAILURE() << "a slice of 1.5 spheres accepted";
  } catch (const core::ConfigError& x) {
    e = x.what();
  }
  EXPECT_NE(e.find("slice1.yaml:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("segregation.slice"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 2 of the largest spheres"), std::string::npos) << e;
  // a discharge cut short while it still flows: a located error naming discharge_time
  e = steady_error("short.yaml", "{source: dem, " + small + ", discharge_time: 0.05 s}");
  EXPECT_NE(e.find("short.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("raise discharge_time"), std::string::npos) << e;
  ctx->read_only = true;
  // another seed is not in the cache: a located error, not a silent rebuild
  e = steady_error("dem2.yaml", "{source: dem, particles: 60, replicates: 1, seed: 9}");
  EXPECT_NE(e.find("dem2.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("segregation"), std::string::npos) << e;
}

TEST(Segregation, AStratifiedBeltLayerPutsTheCoarseOnTopAndThrowsThemFarther) {
  FillCase fc(400);
  const plant::SegregationSpec& x = fc.x;
  coupling::FillOptions& o = fc.o;
  // the registered rules: mixed draws the whole slab at the belt's speed, stratified the group's band
  EXPECT_DOUBLE_EQ(coupling::belt_layer("mixed").height(0.2, 0.4, 0.75), 0.75);
  EXPECT_DOUBLE_EQ(coupling::belt_layer("stratified").height(0.2, 0.4, 0.75), 0.35);
  EXPECT_FALSE(coupling::belt_layer("mixed").pulley);
  EXPECT_THROW(coupling::belt_layer("sorted"), std::invalid_argument);
  const coupling::FillScenario mixed = coupling::make_fill_scenario(x, o, 0, 1e-5);
  EXPECT_EQ(mixed.top_speedup, 0.0);
  EXPECT_EQ(mixed.yaml.find("Belt layer"), std::string::npos);  // a mixed stream's scenario (its cache key) as before
  EXPECT_TRUE(coupling::release_velocity(mixed, 1.0).isApprox(mixed.velocity));
  o.belt_layer = "stratified";
  o.pulley_radius = 0.5;
  o.layer_depth = 0.15;
  const coupling::FillScenario s = coupling::make_fill_scenario(x, o, 0, 1e-5);
  EXPECT_NE(s.yaml.find("Belt layer stratified"), std::string::npos);
  // the bands: the finest on the belt, the coarsest on top, each as deep as its share of the charge
  ASSERT_EQ(s.groups.size(), 2u);
  double charge = 0.0;
  for (const auto& g : s.groups) charge += g.count * g.mass;
  EXPECT_EQ(s.groups[1].band_lo, 0.0);
  EXPECT_NEAR(s.groups[1].band_hi, s.groups[1].count * s.groups[1].mass / charge, 1e-12);
  EXPECT_DOUBLE_EQ(s.groups[0].band_lo, s.groups[1].band_hi);
  EXPECT_EQ(s.groups[0].band_hi, 1.0);
  // the layer's top leaves the head pulley (R + h) / R times the belt's speed, its bottom at the belt's
  EXPECT_NEAR(s.top_speedup, 0.3, 1e-12);
  EXPECT_NEAR(coupling::release_velocity(s, 1.0).x(), 1.3 * s.belt_speed, 1e-12);
  EXPECT_NEAR(coupling::release_velocity(s, 0.0).x(), s.belt_speed, 1e-12);
  EXPECT_EQ(coupling::release_velocity(s, 1.0).z(), s.velocity.z());
  // filled into a closed box: the coarse land farther in the conveying direction (+x) than the fines, by more
  // than with the mixed stream
  o.replicates = 1;
  o.fill_time = 1.0;
  o.settle_time = 1.0;
  o.settle_speed = 0.1;
  o.fill_aspect = 0.5;
  o.discharge = "core_flow";
  o.hopper_angle = 0.0;
  auto lead = [&](const std::string& layer, std::uint32_t seed) {
    coupling::FillOptions q = o;
    q.belt_layer = layer;
    q.seed = seed;
    const coupling::FillResult r = coupling::build_fill_profile(x, q);
    double m[2] = {0.0, 0.0}, mx[2] = {0.0, 0.0};
    for (const auto& p : r.piles[0]) {
      m[p.group] += p.mass;
      mx[p.group] += p.mass * p.position.x();
    }
    return mx[0] / m[0] - mx[1] / m[1];  // [m]
  };
  // over six seeds the stratified layer's coarse lead the fines by more than the mixed stream's, separated
  // from zero by two standard errors (measured with engine 8: 1.05 +- 0.46 cm, five seeds of six positive; a
  // single seed is within the fillings' scatter, -0.4 cm for seed 1)
  std::vector<double> more;
  for (std::uint32_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) more.push_back(lead("stratified", seed) - lead("mixed", seed));
  double mean = 0.0, var = 0.0;
  for (double m : more) mean += m / static_cast<double>(more.size());
  for (double m : more) var += (m - mean) * (m - mean) / static_cast<double>(more.size() - 1);
  const double se = std::sqrt(var / static_cast<double>(more.size()));
  EXPECT_GT(mean, 2.0 * se) << mean << " +- " << se;
  EXPECT_GT(mean, 0.005) << mean;
}

TEST(Segregation, TheFillingsOverlapGuardAdmitsASmallSphereStruckAgainstTheFloor) {
  // the wide slice of the README (15 000 spheres, 3 coarse spheres deep) with the thesis's sizes, 16 and 50 mm
  FillCase fc(15000);
  const plant::SegregationSpec& x = fc.x;
  coupling::FillOptions& o = fc.o;
  o.slice = 3.0;
  o.stream_width = 1.0;
  o.class_diameter = "upper_edge";
  const double dt = coupling::fill_time_step(x, o);
  const coupling::FillScenario s = coupling::make_fill_scenario(x, o, 0, dt);
  ASSERT_EQ(s.groups.size(), 2u);
  ASSERT_NEAR(s.groups[0].diameter, 0.05, 1e-12);
  ASSERT_NEAR(s.groups[1].diameter, 0.016, 1e-12);
  const dem::Scenario sc = dem::Scenario::from_node(core::load_yaml_string(s.yaml, "fill"));
  EXPECT_DOUBLE_EQ(sc.max_overlap_fraction, s.overlap_guard);
  // the worst blow: the heaviest sphere falling from the slab's bottom onto the lightest, on the closed gate
  const double floor = -s.hopper_depth, rf = 0.008, rc = 0.025, g = 9.81;
  const double speed = std::sqrt(s.velocity.squaredNorm() + 2.0 * g * (s.release.z() - s.release_half.z() - floor));
  EXPECT_NEAR(s.blow_speed, speed, 1e-12);
  EXPECT_GT(speed, 5.0);
  // Hertz, the small sphere massless between its two contacts: the same force F through both, each overlap
  // (F / k)^(2/3) with k = 4/3 E* sqrt(R*), the blow's kinetic energy 2/5 F^(5/3) (k1^(-2/3) + k2^(-2/3))
  const double G = 9e6, nu = 0.25, E = 2.0 * G * (1.0 + nu), Es = E / (2.0 * (1.0 - nu * nu));  // Table 6.2: sinter and steel alike
  const double k_wall = 4.0 / 3.0 * Es * std::sqrt(rf), k_pair = 4.0 / 3.0 * Es * std::sqrt(rf * rc / (rf + rc));
  const double F = std::pow(0.5 * s.groups[0].mass * speed * speed / (0.4 * (std::pow(k_wall, -2.0 / 3.0) + std::pow(k_pair, -2.0 / 3.0))), 0.6);
  const double elastic = std::pow(F / k_wall, 2.0 / 3.0) / rf;
  EXPECT_NEAR(s.blow_overlap, elastic, 1e-9);
  // the blow in the filling's own scene: its materials, contact law, time step and guard
  dem::Simulation sim(sc);
  dem::System& sys = sim.system();
  ASSERT_NEAR(sys.time_step(), dt, 1e-8 * dt);
  sys.add_particle(1, dem::Vec3(0.0, 0.0, floor + rf), dem::Vec3::Zero());
  sys.add_particle(0, dem::Vec3(0.0, 0.0, floor + 2.0 * rf + rc + 1e-4), dem::Vec3(0.0, 0.0, -speed));
  double deepest = 0.0;
  for (int n = 0; n < 400; ++n) {
    ASSERT_NO_THROW(sys.step()) << "step " << n;
    deepest = std::max(deepest, rf - (sys.position(0).z() - floor));
  }
  // (measured: 0.850 of the radius at 6.42 m/s, the elastic estimate 0.882: the contact's damping and the
  // small sphere's own mass take a little off)
  EXPECT_GT(deepest / rf, 0.5);  // the engine's default guard would have stopped the filling
  EXPECT_LT(deepest / rf, elastic);
  EXPECT_GT(deepest / rf, 0.9 * elastic);
  EXPECT_LT(deepest / rf, sc.max_overlap_fraction);
  std::printf("[ measured ] blow at %.2f m/s: the small sphere's deepest overlap with the floor %.3f of its radius (elastic Hertz %.3f, guard %.3f)\n",
              speed, deepest / rf, elastic, sc.max_overlap_fraction);
  // a stiff parameter set keeps the engine's guard
  FillCase stiff(400);
  stiff.o.parameters = write_temp("stiff.yaml",
                                  "materials:\n"
                                  "  - {name: sinter_A, density: 3717 kg/m3, shear_modulus: 9000 MPa, poisson: 0.25}\n"
                                  "  - {name: steel, density: 7850 kg/m3, shear_modulus: 80000 MPa, poisson: 0.3}\n"
                                  "interactions:\n"
                                  "  - {pair: [sinter_A, sinter_A], restitution: 0.5, static_friction: 0.25}\n"
                                  "  - {pair: [sinter_A, steel], restitution: 0.5, static_friction: 0.839}\n");
  const coupling::FillScenario t = coupling::make_fill_scenario(stiff.x, stiff.o, 0, 1e-6);
  EXPECT_GT(t.blow_overlap, 0.0);
  EXPECT_EQ(t.overlap_guard, 0.5);
}

TEST(Segregation, AnInterruptedFillingResumesBitForBit) {
  FillCase fc(150);
  const plant::SegregationSpec& x = fc.x;
  coupling::FillOptions& o = fc.o;
  o.fill_time = 0.6;
  o.settle_time = 1.0;
  o.settle_speed = 0.1;
  o.fill_aspect = 1.0;
  o.bins = 4;
  // replicate 0 alone: its steps, and those of its discharge through the outlet
  o.replicates = 1;
  const coupling::FillResult one = coupling::build_fill_profile(x, o);
  const auto dt = one.time_step;
  const auto discharge = static_cast<long>(std::llround(one.discharged_in / dt));
  ASSERT_GT(discharge, 200);
  ASSERT_GT(static_cast<long>(one.steps), discharge + 2000);
  o.replicates = 2;
  const coupling::FillResult ref = coupling::build_fill_profile(x, o);
  // the same build, interrupted three times: in replicate 0's filling, in its discharge, in replicate 1's filling
  const fs::path dir = fs::temp_directory_path() / "sintertwin_seg_tests" / "resume";
  fs::remove_all(dir);
  fs::create_directories(dir);
  coupling::ReplicateCheckpoints cp;
  cp.stem = (dir / "bunker").string();
  cp.interval = 0.0;
  auto phase = [&](int r) { return core::Hdf5Reader(fmt::format("{}.r{}.part.h5", cp.stem, r)).strings("/fill/phase").at(0); };
  auto interrupted_after = [&](long polls) {
    long n = 0;
    cp.interrupt = [&n, polls] { return ++n > polls; };
    try {
      coupling::build_fill_profile(x, o, {}, cp);
    } catch (const coupling::BuildInterrupted& e) {
      EXPECT_NE(std::string(e.what()).find(cp.stem), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  ASSERT_TRUE(interrupted_after(1000));
  EXPECT_EQ(phase(0), "filling");
  ASSERT_TRUE(interrupted_after(static_cast<long>(one.steps) - 1000 - discharge / 2));
  EXPECT_EQ(phase(0), "settled");
  ASSERT_TRUE(interrupted_after(discharge + 1000));  // the discharge again from the settled pile, then into replicate 1
  EXPECT_TRUE(fs::is_regular_file(cp.stem + ".r0.done.h5"));
  EXPECT_FALSE(fs::exists(cp.stem + ".r0.part.h5"));
  EXPECT_EQ(phase(1), "filling");
  cp.interrupt = {};
  const coupling::FillResult resumed = coupling::build_fill_profile(x, o, {}, cp);
  // bit for bit the uninterrupted build, and nothing left behind
  EXPECT_TRUE(resumed.profile.discharge() == ref.profile.discharge());
  ASSERT_EQ(resumed.replicates.size(), 2u);
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_TRUE(resumed.replicates[r] == ref.replicates[r]) << "replicate " << r;
    EXPECT_EQ(resumed.orders[r], ref.orders[r]) << "replicate " << r;
    ASSERT_EQ(resumed.piles[r].size(), ref.piles[r].size());
    for (std::size_t k = 0; k < ref.piles[r].size(); ++k) ASSERT_EQ(resumed.piles[r][k].position, ref.piles[r][k].position) << r << " " << k;
  }
  EXPECT_EQ(resumed.steps, ref.steps);
  EXPECT_EQ(resumed.discharged_in, ref.discharged_in);
  EXPECT_TRUE(fs::is_empty(dir));
  // a checkpoint of another filling is refused, naming the file
  o.replicates = 1;
  ASSERT_TRUE(interrupted_after(500));
  coupling::FillOptions other = o;
  other.particles = 100;
  cp.interrupt = {};
  try {
    coupling::build_fill_profile(x, other, {}, cp);
    ADD_FAILURE() << "a checkpoint of another filling resumed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("r0.part.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("delete it"), std::string::npos) << e.what();
  }
}
