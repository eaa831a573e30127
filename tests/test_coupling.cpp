// The coupling: DEM breakage matrices of transfer points. Small particle counts; what is asserted is what a
// matrix must be (stochastic, lower triangular, the fed mass collected, reproducible, independent of the
// thread count), the agreement of a single drop with the analytic impact matrix of the same material, the
// cache (hit, miss on a changed input, corrupt and foreign files rejected), the devices passing a small
// feed, a blockage reported, and the flowsheet running on DEM matrices.
#include <gtest/gtest.h>

#include <algorithm>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <fstream>
#include <sstream>

#include "coupling/dem_source.hpp"
#include "dem/scenario.hpp"
#include "plant/flowsheet.hpp"
#include "plant/forecast.hpp"
#include "test_util.hpp"

using namespace st;
namespace fs = std::filesystem;

namespace {
/// A transfer point as the flowsheet would describe it, built by hand.
struct Spec {
  pbm::SizeClasses classes = pbm::SizeClasses::standard();
  std::shared_ptr<pbm::Material> material =
      std::make_shared<pbm::Material>(pbm::Material::load(test::source_path("configs/materials/sinter_A.yaml")));
  plant::TransferSpec x;
  Spec(const std::string& device, const std::string& device_yaml, double drop, const std::string& surface,
       const std::vector<std::pair<std::size_t, double>>& psd) {
    x.node = "tp";
    x.flowsheet = test::write_temp("sintertwin_coupling", "flowsheet.yaml", "# the spec's flowsheet\n");
    x.unit_node = core::load_yaml_string("{name: tp, type: transfer}", x.flowsheet);
    x.device = device;
    const core::ConfigNode dn = core::load_yaml_string(device_yaml.empty() ? "{}" : device_yaml, x.flowsheet);
    x.device_params = core::read_params(dn, plant::transfer_devices().find(device)->schema, {"model"});
    x.geometry.drop_height = drop;
    x.geometry.feed_speed = 1.6;
    x.geometry.receiving_speed = 2.0;
    x.geometry.surface = surface;
    x.classes = &classes;
    x.material = material.get();
    x.material_file = material->file();
    x.inflow_psd = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(classes.size()));
    for (const auto& [cls, share] : psd) x.inflow_psd(static_cast<Eigen::Index>(cls)) = share;
    x.inflow_psd /= x.inflow_psd.sum();
    x.mass_flow = 300.0 / 3.6;
    x.temperature = 298.15;
  }
};

coupling::DemOptions small(int particles, int replicates = 2) {
  coupling::DemOptions o;
  o.particles = particles;
  o.replicates = replicates;
  o.parameters = test::source_path("configs/dem/thesis_ch11.yaml");
  o.bulk_material = "sinter_B";
  o.calibration_impacts = 20;
  o.precision = 0.0;  // one round: the stop rule has its own tests
  return o;
}

std::string work_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "sintertwin_coupling" / name;
  fs::create_directories(d);
  return d.string();
}

void expect_valid(const coupling::DemMatrix& m, const pbm::SizeClasses& c) {
  const Eigen::MatrixXd& b = m.matrix.matrix();
  ASSERT_EQ(static_cast<std::size_t>(b.rows()), c.size());
  for (Eigen::Index j = 0; j < b.cols(); ++j) {
    EXPECT_NEAR(b.col(j).sum(), 1.0, 1e-12) << "column " << j;
    for (Eigen::Index i = 0; i < j; ++i) EXPECT_EQ(b(i, j), 0.0) << "above the diagonal: " << i << "," << j;
    EXPECT_GE(b.col(j).minCoeff(), 0.0);
    // every kilogram fed is collected, class by class of origin
    if (m.fed(j) > 0.0) {
      EXPECT_NEAR(m.collected.col(j).sum(), m.fed(j), 1e-12 * m.fed(j)) << "column " << j;
    }
  }
  ASSERT_TRUE(m.matrix.standard_errors().has_value());
  EXPECT_GE(m.matrix.standard_errors()->minCoeff(), 0.0);
}
}  // namespace

TEST(DemMatrix, FreeDropIsStochasticConservesMassAndRepeats) {
  Spec s("free_drop", "", 3.0, "steel", {{1, 0.3}, {2, 0.3}, {3, 0.4}});
  coupling::DemOptions o = small(48);
  const std::string dir = work_dir("free_drop");
  o.threads = 1;
  const coupling::DemMatrix a = coupling::build_dem_matrix(s.x, o, dir);
  expect_valid(a, s.classes);
  EXPECT_GE(a.report.particles, 48u);
  for (std::size_t j : {1u, 2u, 3u}) EXPECT_GT(a.particles[j], 0u) << j;  // every fed class has a sample
  EXPECT_EQ(a.particles[0], 0u);                                          // a class absent from the inflow is not fed
  EXPECT_EQ(a.matrix(0, 0), 1.0);
  // the same seed gives the same matrix, on one thread or two
  o.threads = 2;
  const coupling::DemMatrix b = coupling::build_dem_matrix(s.x, o, dir);
  EXPECT_EQ(a.matrix.matrix(), b.matrix.matrix());
  EXPECT_EQ(a.collected, b.collected);
  EXPECT_EQ(a.report.breakages, b.report.breakages);
  // another seed, another sample
  o.seed = 7;
  const coupling::DemMatrix c = coupling::build_dem_matrix(s.x, o, dir);
  expect_valid(c, s.classes);
  EXPECT_NE(a.collected, c.collected);
}

// a build stopped mid-way (Ctrl-C in `sintertwin matrices`) resumes: the finished replicates are read
// back, the running one goes on from its checkpoint, and the matrix is the uninterrupted build's bit for bit
TEST(DemMatrix, AnInterruptedBuildResumesFromItsCheckpointsBitForBit) {
  Spec s("free_drop", "", 3.0, "steel", {{1, 0.3}, {2, 0.3}, {3, 0.4}});
  const std::string dir = work_dir("resume");
  coupling::DemOptions o = small(24, 3);
  o.threads = 1;  // the replicates one after the other: which ones finished is known
  const coupling::DemMatrix a = coupling::build_dem_matrix(s.x, o, dir);
  ASSERT_GT(a.report.breakages, 0u);
  const std::string stem = dir + "/node-0123456789abcdef";
  for (int r = 0; r < 3; ++r) {
    fs::remove(fmt::format("{}.r{}.part.h5", stem, r));
    fs::remove(fmt::format("{}.r{}.done", stem, r));
  }
  // the steps of the whole build (the interrupt is polled once per step), then a stop half-way: in replicate 1
  // (with checkpoints on the timer as often as it goes: every 64 steps; seen beside the running replicate)
  std::size_t steps = 0;
  bool periodic = false;
  coupling::ReplicateCheckpoints count;
  count.stem = stem;
  count.interval = 1e-9;
  count.interrupt = [&] {
    if (steps % 50 == 0 && fs::is_regular_file(stem + ".r1.part.h5")) periodic = true;
    return ++steps == 0;
  };
  const coupling::DemMatrix counted = coupling::build_dem_matrix(s.x, o, dir, {}, "", nullptr, count);
  EXPECT_TRUE(periodic) << "the timer's checkpoints";
  EXPECT_EQ(counted.matrix.matrix(), a.matrix.matrix()) << "checkpointing changes nothing";
  EXPECT_EQ(counted.outcomes.outcomes(), a.outcomes.outcomes());
  count.interval = 0.0;
  EXPECT_FALSE(fs::exists(stem + ".r0.done")) << "a built matrix leaves no replicate files";
  ASSERT_GT(steps, 300u);
  // stopped 40 steps into replicate 1 (while it feeds: its stream's state is in the checkpoint), then
  // again half-way through what is left, from that checkpoint
  std::size_t calls = 0;
  coupling::ReplicateCheckpoints stop = count;
  stop.interrupt = [&] { return fs::exists(stem + ".r0.done") && ++calls > 40; };
  EXPECT_THROW(coupling::build_dem_matrix(s.x, o, dir, {}, "", nullptr, stop), coupling::BuildInterrupted);
  EXPECT_TRUE(fs::is_regular_file(stem + ".r0.done"));
  EXPECT_TRUE(fs::is_regular_file(stem + ".r1.part.h5"));
  EXPECT_FALSE(fs::exists(stem + ".r1.done"));
  EXPECT_FALSE(fs::exists(stem + ".r2.part.h5"));
  calls = 0;
  stop.interrupt = [&] { return ++calls > steps / 6; };
  EXPECT_THROW(coupling::build_dem_matrix(s.x, o, dir, {}, "", nullptr, stop), coupling::BuildInterrupted);
  EXPECT_TRUE(fs::is_regular_file(stem + ".r1.part.h5"));
  coupling::ReplicateCheckpoints resume = count;
  resume.interrupt = {};
  const coupling::DemMatrix b = coupling::build_dem_matrix(s.x, o, dir, {}, "", nullptr, resume);
  EXPECT_EQ(b.matrix.matrix(), a.matrix.matrix());
  EXPECT_EQ(*b.matrix.standard_errors(), *a.matrix.standard_errors());
  EXPECT_EQ(b.outcomes.outcomes(), a.outcomes.outcomes());
  EXPECT_EQ(b.collected, a.collected);
  EXPECT_EQ(b.report.breakages, a.report.breakages);
  EXPECT_EQ(b.spectrum.counts, a.spectrum.counts);
  EXPECT_EQ(b.decided_expectation, a.decided_expectation);
  for (int r = 0; r < 3; ++r) {
    EXPECT_FALSE(fs::exists(fmt::format("{}.r{}.part.h5", stem, r))) << r;
    EXPECT_FALSE(fs::exists(fmt::format("{}.r{}.done", stem, r))) << r;
  }
  // a damaged checkpoint is named, never silently restarted
  {
    std::ofstream bad(stem + ".r0.part.h5");
    bad << "not an HDF5 file";
  }
  try {
    coupling::build_dem_matrix(s.x, o, dir, {}, "", nullptr, resume);
    ADD_FAILURE() << "a damaged checkpoint was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(stem + ".r0.part.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot be resumed"), std::string::npos) << e.what();
  }
  fs::remove(stem + ".r0.part.h5");
}

// the stop rule: rounds of replicates with the next seeds, so a run the cap stopped after R rounds is the
// one-round run of R times the replicates and particles, bit for bit; a loose target stops after one round;
// the interval it reports is the particles' and shrinks with more of them
TEST(DemMatrix, StopRuleRoundsAreTheReplicatesOfOneLongerRun) {
  Spec s("free_drop", "", 3.0, "steel", {{1, 0.3}, {2, 0.3}, {3, 0.4}});
  const std::string dir = work_dir("stop_rule");
  coupling::DemOptions o = small(16, 2);
  o.threads = 2;
  o.precision = 1e-9;  // unreachable unless nothing breaks: the cap stops it
  o.precision_floor = 0.0;
  o.max_particles = 80;
  const coupling::DemMatrix a = coupling::build_dem_matrix(s.x, o, dir);
  expect_valid(a, s.classes);
  ASSERT_GT(a.report.breakages, 0u);
  EXPECT_FALSE(a.report.precise);
  ASSERT_GE(a.report.rounds, 2);
  EXPECT_EQ(a.report.replicates, 2 * a.report.rounds);
  EXPECT_LE(a.report.particles, 80u);
  EXPECT_EQ(a.outcomes.size(), a.report.particles);
  coupling::DemOptions one = small(16 * a.report.rounds, 2 * a.report.rounds);
  one.threads = 2;
  const coupling::DemMatrix b = coupling::build_dem_matrix(s.x, one, dir);
  EXPECT_EQ(b.report.rounds, 1);
  EXPECT_EQ(a.matrix.matrix(), b.matrix.matrix());
  EXPECT_EQ(a.outcomes.outcomes(), b.outcomes.outcomes());
  EXPECT_EQ(*a.matrix.standard_errors(), *b.matrix.standard_errors());
  // a target every interval meets: one round
  o.precision = 1.0;
  o.precision_floor = 1.0;
  const coupling::DemMatrix c = coupling::build_dem_matrix(s.x, o, dir);
  EXPECT_TRUE(c.report.precise);
  EXPECT_EQ(c.report.rounds, 1);
  EXPECT_EQ(c.report.replicates, 2);
  // the matrix file keeps the particles and the stop rule's outcome: a read draws the same bootstrap matrices
  const std::string file = dir + "/a.h5";
  coupling::write_matrix_file(file, "key", a);
  const coupling::DemMatrix r = coupling::read_matrix_file(file, "key", s.classes.size());
  EXPECT_EQ(r.outcomes.outcomes(), a.outcomes.outcomes());
  EXPECT_EQ(r.report.rounds, a.report.rounds);
  EXPECT_FALSE(r.report.precise);
  std::mt19937 g1(3), g2(3);
  EXPECT_EQ(r.outcomes.resample(g1).matrix(), a.outcomes.resample(g2).matrix());
}

// --write-scenarios: every replicate's scenario file, with the builder's feed as a mass_flow factory, loads
// as an ordinary DEM scenario (what `sintertwin dem` runs)
// levels: 0 makes the step fragments of 16 mm (smallest_breakable) and coarser breakable again: the 25 and 40 mm
// classes' bodies get L = 2 and 3 as in section 12.4.2; the matrix stays valid
TEST(DemMatrix, LevelsZeroBreaksCoarseFragmentsAgain) {
  Spec s("free_drop", "", 3.0, "steel", {{2, 0.5}, {3, 0.5}});
  coupling::DemOptions o = small(12, 1);
  o.levels = 0;
  const coupling::TransferScenario t = coupling::make_transfer_scenario(s.x, o, 0, 1e-5, "", "");
  EXPECT_NE(t.yaml.find("breakable_down_to: 16 mm"), std::string::npos);
  const dem::Scenario sc = dem::Scenario::from_node(core::load_yaml_string(t.yaml, s.x.flowsheet));
  dem::System sys = sc.build();
  const dem::BreakageModel model = sc.breakage->build(sys);
  std::map<std::size_t, int> deepest;  // root class -> deepest level
  for (const auto& b : model.library().bodies()) {
    EXPECT_GE(s.classes.upper(b.cls), 0.016 * (1 - 1e-9));
    int& d = deepest[b.cls - static_cast<std::size_t>(b.level - 1)];
    d = std::max(d, b.level);
  }
  EXPECT_EQ(deepest[2], 3);  // 25-40 mm: 40 -> 25 -> 16 mm
  EXPECT_EQ(deepest[3], 2);  // 16-25 mm: 25 -> 16 mm
  const coupling::DemMatrix m = coupling::build_dem_matrix(s.x, o, work_dir("levels0"));
  expect_valid(m, s.classes);
}

TEST(DemMatrix, WrittenScenariosCarryTheirFeed) {
  Spec s("free_drop", "", 2.0, "conveyor_belt", {{2, 0.5}, {3, 0.5}});
  const std::string dir = work_dir("written");
  fs::remove_all(dir + "/scenarios");
  coupling::build_dem_matrix(s.x, small(8, 2), dir, {}, dir + "/scenarios");
  for (int r : {0, 1}) {
    const std::string file = fmt::format("{}/scenarios/tp_r{}.yaml", dir, r);
    ASSERT_TRUE(fs::is_regular_file(file)) << file;
    const dem::Scenario sc = dem::Scenario::load(file);
    EXPECT_EQ(sc.factories.size(), 1u) << file;
    EXPECT_EQ(sc.seed, 1u + static_cast<unsigned>(r));
  }
}

TEST(DemMatrix, SingleDropAgreesWithTheAnalyticImpactMatrix) {
  // one class, 16-25 mm, dropped 5 m onto steel: the DEM judges E_cs from the peak force through the bodies'
  // own force calibration and draws from the replacement tables of the material's breakage function; the
  // analytic matrix evaluates that breakage function at E_cs = g h. They must agree within the sampling
  // error (a second, weaker impact after the rebound can only add breakage: it is shown, not hidden).
  Spec s("free_drop", "", 5.0, "steel", {{3, 1.0}});
  const coupling::DemMatrix m = coupling::build_dem_matrix(s.x, small(400, 2), work_dir("single_drop"));
  expect_valid(m, s.classes);
  const double e = 9.81 * 5.0;
  const pbm::BreakageMatrix an = s.material->impact_matrix(s.classes, e, s.material->surface_factor("steel"), 298.15);
  const Eigen::MatrixXd& se = *m.matrix.standard_errors();
  const std::size_t j = 3;
  double dem_broken = 1.0 - m.matrix(j, j), an_broken = 1.0 - an(j, j);
  double se_broken = se(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j));
  std::cout << fmt::format("[ single drop ] 16-25 mm at {:.1f} J/kg: kept in class DEM {:.4f} +- {:.4f}, analytic {:.4f}\n", e,
                           m.matrix(j, j), se_broken, an(j, j));
  for (std::size_t i = j + 1; i < s.classes.size(); ++i)
    std::cout << fmt::format("[ single drop ]   into {}: DEM {:.4f} +- {:.4f}, analytic {:.4f}\n", s.classes.label(i), m.matrix(i, j),
                             se(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)), an(i, j));
  EXPECT_GT(dem_broken, 0.0);
  EXPECT_NEAR(dem_broken, an_broken, 4.0 * se_broken + 0.02);
  // at the same E_cs the agreement is exact in expectation: the mass the replacement probabilities put into
  // each class at the energies the DEM judged (every decision, the rebounds' too) against what was collected
  ASSERT_GT(m.decisions[j], m.particles[j] / 2);
  const Eigen::Index jj = static_cast<Eigen::Index>(j);
  std::cout << fmt::format("[ single drop ] {} decisions on {} bodies, mean judged E_cs {:.2f} J/kg, of the first impacts {:.2f} "
                           "(g h = {:.2f})\n",
                           m.decisions[j], m.particles[j], m.mean_decided_energy[j], m.mean_first_energy[j], e);
  EXPECT_LT(m.mean_decided_energy[j], m.mean_first_energy[j]);  // the rebounds are weaker
  for (std::size_t i = j; i < s.classes.size(); ++i) {
    const Eigen::Index ii = static_cast<Eigen::Index>(i);
    const double sd = std::sqrt(m.decided_variance.col(jj).sum());  // the own class carries all the others' noise
    std::cout << fmt::format("[ single drop ]   {}: collected {:.4f} kg, expected at the judged E_cs {:.4f} kg +- {:.4f}\n",
                             s.classes.label(i), m.collected(ii, jj), m.decided_expectation(ii, jj),
                             i == j ? sd : std::sqrt(m.decided_variance(ii, jj)));
    EXPECT_NEAR(m.collected(ii, jj), m.decided_expectation(ii, jj), 4.0 * (i == j ? sd : std::sqrt(m.decided_variance(ii, jj))) + 1e-9)
        << s.classes.label(i);
  }
  EXPECT_NEAR(m.decided_expectation.col(jj).sum(), m.fed(jj), 1e-9 * m.fed(jj));
}

TEST(DemMatrix, DevicesPassASmallFeed) {
  const std::vector<std::tuple<std::string, std::string, double, std::string>> devices = {
      {"chute_baffle", "{model: chute_baffle, baffle_drop: 0.8 m}", 2.5, "conveyor_belt"},
      {"rock_box", "{model: rock_box, outlet_drop: 0.6 m}", 2.5, "conveyor_belt"},
      {"cross_flow_turbine", "{model: cross_flow_turbine, rotational_speed: 30 rpm}", 3.0, "sinter_bed"},
      {"dynamic_chute", "{model: dynamic_chute}", 1.0, "conveyor_belt"},
      {"free_drop", "", 2.0, "conveyor_belt"},
      {"bunker_drop", "{model: bunker_drop, depth: 4 m, fill_level: 0.5}", 4.0, "sinter_bed"},
  };
  for (const auto& [device, yaml, drop, surface] : devices) {
    SCOPED_TRACE(device);
    Spec s(device, yaml, drop, surface, {{2, 0.5}, {3, 0.5}});
    const coupling::DemMatrix m = coupling::build_dem_matrix(s.x, small(12, 1), work_dir("devices"));
    expect_valid(m, s.classes);
    EXPECT_EQ(m.report.particles, 12u);
  }
  // belt to belt with inclines: a discharging belt rising at 12 deg onto a receiving belt rising at 10 deg
  // (the receiving plane of the belt's own frame, gravity tilted)
  Spec s("free_drop", "", 2.0, "conveyor_belt", {{2, 0.5}, {3, 0.5}});
  s.x.geometry.feed_incline = 12.0 * M_PI / 180.0;
  s.x.geometry.receiving_incline = 10.0 * M_PI / 180.0;
  const coupling::TransferScenario t = coupling::make_transfer_scenario(s.x, small(12, 1), 0, 1e-5, "", "");
  EXPECT_NEAR(t.scene.gravity.x(), -9.81 * std::sin(s.x.geometry.receiving_incline), 1e-12);
  EXPECT_NE(t.yaml.find("gravity: [-1.70"), std::string::npos) << t.yaml;
  const coupling::DemMatrix m = coupling::build_dem_matrix(s.x, small(12, 1), work_dir("devices"));
  expect_valid(m, s.classes);
}

// the energy spectrum beside the matrix: every judged impact on a feed body, attributed to what gave its
// peak force; the chute's baffle takes impacts of a 0.8 m fall, the receiving belt the rest; kept in the cache
TEST(DemMatrix, ImpactSpectrumCountsEveryDecisionByDevicePart) {
  Spec s("chute_baffle", "{model: chute_baffle, baffle_drop: 0.8 m}", 2.5, "conveyor_belt", {{2, 0.5}, {3, 0.5}});
  coupling::DemOptions o = small(40, 2);
  const std::string dir = work_dir("spectrum");
  const coupling::DemMatrix m = coupling::build_dem_matrix(s.x, o, dir);
  const plant::ImpactSpectrum& sp = m.spectrum;
  ASSERT_EQ(sp.bins(), 16u);
  ASSERT_EQ(sp.classes, s.classes.size());
  const auto part = [&](const std::string& name) {
    const auto it = std::find(sp.parts.begin(), sp.parts.end(), name);
    EXPECT_NE(it, sp.parts.end()) << name;
    return static_cast<std::size_t>(it - sp.parts.begin());
  };
  const std::size_t baffle = part("baffle"), particles = part("particles");
  double all = 0.0;
  for (std::size_t p = 0; p < sp.parts.size(); ++p) all += sp.total(p);
  std::size_t decisions = 0;
  for (std::size_t d : m.decisions) decisions += d;
  EXPECT_EQ(all, static_cast<double>(decisions));  // every decision on a feed body, once
  EXPECT_GT(sp.total(baffle), 0.0);
  EXPECT_GE(sp.total(particles), 0.0);
  EXPECT_EQ(sp.total(part("other")), 0.0);  // every peak has a partner
  for (std::size_t j = 0; j < s.classes.size(); ++j) EXPECT_EQ(sp.particles[j], static_cast<double>(m.particles[j])) << j;
  // the baffle's impacts: a 0.8 m fall is 7.8 J/kg; the plate's 20 deg take the normal part to 6.9: most above 1 J/kg
  double above = 0.0;
  for (std::size_t c = 0; c < sp.classes; ++c)
    for (std::size_t b = 0; b < sp.bins(); ++b)
      if (sp.edges[b] >= 1.0) above += sp.at(baffle, c, b);
  EXPECT_GT(above, 0.5 * sp.total(baffle));
  // the cache keeps it
  coupling::write_matrix_file(dir + "/m.h5", "key", m);
  const coupling::DemMatrix r = coupling::read_matrix_file(dir + "/m.h5", "key", s.classes.size());
  EXPECT_EQ(r.spectrum.counts, sp.counts);
  EXPECT_EQ(r.spectrum.parts, sp.parts);
  EXPECT_EQ(r.spectrum.edges, sp.edges);
}

TEST(DemMatrix, ABlockedDeviceIsReportedNotMatrixed) {
  // a baffle plate 80 deg from the vertical is a shelf: the sinter comes to rest on it (sinter-steel
  // friction 0.84 is above tan 10 deg)
  Spec s("chute_baffle", "{model: chute_baffle, baffle_drop: 0.3 m, baffle_angle: 80 deg}", 2.0, "conveyor_belt", {{2, 1.0}});
  coupling::DemOptions o = small(10, 1);
  o.hold_time = 0.3;
  o.retained_limit = 0.0;
  try {
    coupling::build_dem_matrix(s.x, o, work_dir("blocked"));
    ADD_FAILURE() << "a blocked device gave a matrix";
  } catch (const core::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("a device that passes its flow"), std::string::npos) << msg;
    EXPECT_NE(msg.find("blockage"), std::string::npos) << msg;
  }
}

namespace {
std::string drop_flowsheet(const std::string& drop, const std::string& matrix_keys) {
  return "name: dem drop\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {40 mm: 50 %, 25 mm: 50 %}}\n"
         "  - {name: tp, type: transfer, feed: src, device: free_drop, drop_height: " + drop + ", surface: steel, "
         "matrix: {source: dem, particles: 16, replicates: 1, precision: 0, calibration_impacts: 20" + matrix_keys + "}}\n"
         "  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}
}  // namespace

TEST(DemSource, FlowsheetRunsOnACachedDemMatrix) {
  auto ctx = std::make_shared<coupling::DemContext>();
  ctx->cache_dir = work_dir("cache");
  fs::remove_all(ctx->cache_dir);
  coupling::register_dem_source(plant::matrix_sources(), ctx);
  const std::string file = test::write_temp("sintertwin_coupling", "drop.yaml", drop_flowsheet("3 m", ""));
  auto solve = [&](const std::string& f) {
    plant::Flowsheet fs = plant::Flowsheet::load(f);
    const plant::SteadyState st = fs.solve_steady();
    return plant::make_forecast(fs, st);
  };
  // miss: built and written
  const plant::Forecast first = solve(file);
  ASSERT_EQ(ctx->reports.size(), 1u);
  EXPECT_FALSE(ctx->reports[0].from_cache);
  EXPECT_TRUE(fs::is_regular_file(ctx->reports[0].cache_file));
  EXPECT_LT(first.mass_balance_error, 1e-12);
  double attributed = 0.0;
  for (const auto& u : first.units) attributed += u.fines_returned + u.coarse_returned;
  EXPECT_NEAR(attributed, first.return_fines, 1e-12 * first.return_fines);
  // hit: the same inputs read the file, and the forecast is the same
  const plant::Forecast again = solve(file);
  ASSERT_EQ(ctx->reports.size(), 2u);
  EXPECT_TRUE(ctx->reports[1].from_cache);
  EXPECT_EQ(ctx->reports[1].cache_file, ctx->reports[0].cache_file);
  EXPECT_EQ(again.return_fines, first.return_fines);
  // miss on a changed input: the drop height, the seed, the material file's contents
  const std::string higher = test::write_temp("sintertwin_coupling", "drop_higher.yaml", drop_flowsheet("4 m", ""));
  solve(higher);
  EXPECT_FALSE(ctx->reports.back().from_cache);
  EXPECT_NE(ctx->reports.back().cache_file, ctx->reports[0].cache_file);
  const std::string seeded = test::write_temp("sintertwin_coupling", "drop_seed.yaml", drop_flowsheet("3 m", ", seed: 5"));
  solve(seeded);
  EXPECT_FALSE(ctx->reports.back().from_cache);
  // a corrupt file under the expected name is rejected with a message naming it
  const std::string path = ctx->reports[0].cache_file;
  std::ofstream(path, std::ios::trunc) << "not an HDF5 file";
  try {
    solve(file);
    ADD_FAILURE() << "a corrupt cache file was used";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
  }
  // a foreign file (a matrix built for other inputs) under the expected name is rejected too
  fs::copy_file(ctx->reports[2].cache_file, path, fs::copy_options::overwrite_existing);
  try {
    solve(file);
    ADD_FAILURE() << "a foreign cache file was used";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("made for other inputs"), std::string::npos) << e.what();
  }
  fs::remove(path);
  // read-only: a missing matrix is an error, not a silent build
  ctx->read_only = true;
  EXPECT_THROW(solve(file), std::runtime_error);
  ctx->read_only = false;
}

TEST(DemSource, ConfigurationErrorsAreLocated) {
  auto ctx = std::make_shared<coupling::DemContext>();
  ctx->cache_dir = work_dir("errors");
  coupling::register_dem_source(plant::matrix_sources(), ctx);
  auto message = [](const std::string& name, const std::string& text) -> std::string {
    try {
      plant::Flowsheet::load(test::write_temp("sintertwin_coupling", name, text));
    } catch (const core::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  std::string text = drop_flowsheet("3 m", ", partcles: 10");
  std::string msg = message("bad_key.yaml", text);
  EXPECT_NE(msg.find("bad_key.yaml:5:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'particles'"), std::string::npos) << msg;
  // a receiving surface the material knows but the DEM has no contact parameters for
  {
    std::ifstream in(test::source_path("configs/materials/sinter_A.yaml"));
    std::stringstream ss;
    ss << in.rdbuf();
    std::string mat = ss.str();
    mat.replace(mat.find("  conveyor_belt: 0.92"), 20, "  conveyor_belt: 0.92\n  ceramic_liner: 0.7");
    const std::string mfile = test::write_temp("sintertwin_coupling", "sinter_ceramic.yaml", mat);
    text = drop_flowsheet("3 m", "");
    text.replace(text.find(test::source_path("configs/materials/sinter_A.yaml")), test::source_path("configs/materials/sinter_A.yaml").size(), mfile);
    text.replace(text.find("surface: steel"), 14, "surface: ceramic_liner");
    msg = message("no_dem_surface.yaml", text);
    EXPECT_NE(msg.find("surfaces the DEM can model"), std::string::npos) << msg;
    EXPECT_NE(msg.find("ceramic_liner"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no_dem_surface.yaml:5:"), std::string::npos) << msg;
  }
  text = drop_flowsheet("3 m", "");
  text.replace(text.find("replicates: 1"), 13, "replicates: 40");
  msg = message("replicates.yaml", text);
  EXPECT_NE(msg.find("'units[1].matrix.replicates': expected at most 'particles' (16) replicates"), std::string::npos) << msg;
}

namespace {
/// An ASCII STL (mm) of a plate inclined `angle_deg` from the vertical, centred at `cx` m along the belt and
/// `cz` m up, 1 m long and 1 m wide, its triangles facing the oncoming stream.
std::string plate_stl(double cx, double cz, double angle_deg) {
  const double a = angle_deg * M_PI / 180.0;
  const Eigen::Vector3d c(cx, 0, cz), e1 = 0.5 * Eigen::Vector3d(std::sin(a), 0, std::cos(a)), e2(0, 0.5, 0);
  const Eigen::Vector3d p[4] = {c - e1 - e2, c + e1 - e2, c + e1 + e2, c - e1 + e2};
  auto facet = [&](int i, int j, int k) {
    std::string f = "facet normal 0 0 0\n outer loop\n";
    for (int v : {i, j, k}) f += fmt::format("  vertex {} {} {}\n", 1e3 * p[v].x(), 1e3 * p[v].y(), 1e3 * p[v].z());
    return f + " endloop\nendfacet\n";
  };
  return "solid plate\n" + facet(0, 1, 2) + facet(0, 2, 3) + "endsolid plate\n";
}
std::string stl_flowsheet(const std::string& matrix) {
  return "name: own geometry\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {40 mm: 50 %, 25 mm: 50 %}}\n"
         "  - {name: tp, type: transfer, feed: src, device: {model: stl_geometry, file: plate.stl}, drop_height: 2 m,\n"
         "     feed_speed: 1.6 m/s, receiving_speed: 2 m/s, matrix: " + matrix + "}\n"
         "  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}
}  // namespace

// A user's own device from STL: the plate the stream meets is the file's, the collector sits under its
// lowest point, the matrix is a matrix, the analytic source is refused (it has no impacts to model), and
// the cache key holds the mesh itself: a moved plate is a miss.
TEST(DemSource, UsersOwnStlGeometry) {
  test::write_temp("sintertwin_coupling_stl", "plate.stl", plate_stl(0.65, 1.1, 20.0));
  const std::string file = test::write_temp("sintertwin_coupling_stl", "own.yaml",
                                            stl_flowsheet("{source: dem, particles: 16, replicates: 2, precision: 0, calibration_impacts: 20}"));
  auto ctx = std::make_shared<coupling::DemContext>();
  ctx->cache_dir = work_dir("stl_cache");
  fs::remove_all(ctx->cache_dir);
  coupling::register_dem_source(plant::matrix_sources(), ctx);
  plant::Flowsheet f = plant::Flowsheet::load(file);
  const plant::Forecast fc = plant::make_forecast(f, f.solve_steady());
  EXPECT_LT(fc.mass_balance_error, 1e-12);
  ASSERT_EQ(ctx->reports.size(), 1u);
  EXPECT_EQ(ctx->reports[0].device, "stl_geometry");
  EXPECT_EQ(ctx->reports[0].particles, 16u);
  // the scenario: the file's mesh as a wall, collected below its lowest point (1.1 - 0.5 cos 20 deg)
  Spec s("stl_geometry", "{file: plate.stl}", 2.0, "conveyor_belt", {{2, 0.5}, {3, 0.5}});
  s.x.flowsheet = file;
  const coupling::TransferScenario t = coupling::make_transfer_scenario(s.x, small(12, 1), 0, 1e-5, "", "");
  EXPECT_NE(t.yaml.find("type: stl"), std::string::npos) << t.yaml;
  EXPECT_NEAR(t.scene.collect_below, 1.1 - 0.5 * std::cos(20.0 * M_PI / 180.0) - 0.01, 1e-9);
  expect_valid(coupling::build_dem_matrix(s.x, small(12, 1), work_dir("stl")), s.classes);
  // moved by 5 cm: the key differs, so a read-only cache has no matrix for it
  test::write_temp("sintertwin_coupling_stl", "plate.stl", plate_stl(0.70, 1.1, 20.0));
  ctx->read_only = true;
  plant::Flowsheet moved = plant::Flowsheet::load(file);
  EXPECT_THROW(moved.solve_steady(), std::runtime_error);
  ctx->read_only = false;
  // the analytic source knows no impacts of a mesh: refused where the unit is
  const std::string analytic = test::write_temp("sintertwin_coupling_stl", "own_analytic.yaml", stl_flowsheet("analytic"));
  try {
    plant::Flowsheet::load(analytic);
    ADD_FAILURE() << "an STL device ran on the analytic source";
  } catch (const core::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("use matrix: dem"), std::string::npos) << msg;
    EXPECT_NE(msg.find("own_analytic.yaml:"), std::string::npos) << msg;
  }
  // a missing file: a located error when the flowsheet loads
  fs::remove(fs::path(file).parent_path() / "plate.stl");
  EXPECT_THROW(plant::Flowsheet::load(file), core::ConfigError);
}
