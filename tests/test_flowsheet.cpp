// Flowsheets: mass balance and attribution of the default plant, recycle convergence against the
// analytic result, physics trends of devices, bunkers, surfaces and temperature, matrix files,
// overrides, outputs, and one data-driven driver over the malformed files in tests/data.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "plant/flowsheet.hpp"
#include "plant/forecast.hpp"
#include "plant/transfer.hpp"
#include "test_util.hpp"

using namespace st;
namespace fs = std::filesystem;

namespace {
std::string write_temp(const std::string& name, const std::string& text) { return test::write_temp("sintertwin_tests", name, text); }

std::string header(const std::string& material = "sinter_A") {
  return "name: test\nmaterials: {" + material + ": " + test::source_path("configs/materials/" + material + ".yaml") + "}\n";
}

const char* kPsd = "psd: {100 mm: 9.393 %, 50 mm: 6.404 %, 40 mm: 17.033 %, 25 mm: 14.925 %, 16 mm: 17.560 %, 10 mm: 22.043 %, 6.3 mm: 12.642 %}";

/// source -> transfer(device) -> blast furnace (sharp screen) -> return fines
std::string one_transfer(const std::string& transfer_keys, const std::string& source_extra = "") {
  return header() + "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, " + std::string(kPsd) + source_extra + "}\n"
         "  - {name: tp, type: transfer, feed: src, " + transfer_keys + "}\n"
         "  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}

plant::Forecast forecast(const std::string& file, const std::vector<std::string>& sets = {}) {
  plant::Flowsheet f = plant::Flowsheet::load(file, sets);
  const plant::SteadyState s = f.solve_steady();
  return plant::make_forecast(f, s);
}

double made_by(const plant::Forecast& f, const std::string& unit) {
  for (const auto& u : f.units)
    if (u.name == unit) return u.fines_made;
  throw std::out_of_range(unit);
}
}  // namespace

TEST(Flowsheet, DefaultPlantConservesMassAndAttributesEveryTonne) {
  plant::Flowsheet f = plant::Flowsheet::load(test::source_path("configs/plant/default.yaml"), test::kAnalytic);
  const plant::SteadyState s = f.solve_steady();
  const plant::Forecast fc = plant::make_forecast(f, s);
  EXPECT_LT(fc.mass_balance_error, 1e-13);
  EXPECT_NEAR(fc.produced * 3.6, 300.0, 1e-9);
  double attributed = 0.0;
  for (const auto& u : fc.units) attributed += u.fines_returned + u.coarse_returned;
  EXPECT_NEAR(attributed, fc.return_fines, 1e-12 * fc.return_fines);
  for (const auto& st : s.edge) EXPECT_LT(st.attribution_error(f.classes()), 1e-12);
  // every unit conserves mass
  for (std::size_t u = 0; u < f.units().size(); ++u) {
    if (f.units()[u]->is_source()) continue;
    double in = 0.0, out = 0.0;
    for (std::size_t e : f.inlet_edges(u)) in += s.edge[e].total();
    for (const auto& o : s.outlets[u]) out += o.total();
    if (f.units()[u]->type() == "blast_furnace") out += fc.charged;
    if (f.units()[u]->type() == "return_fines") out += fc.return_fines;
    EXPECT_NEAR(in, out, 1e-12 * std::max(1.0, in)) << f.units()[u]->name();
  }
  // plausibility: the path makes fines, the blast-furnace screen returns a few percent of its feed
  EXPECT_GT(fc.degradation_fines, 0.0);
  EXPECT_GT(fc.return_fines, fc.units.front().fines_returned);
}

TEST(Flowsheet, RecycleConvergesToTheGeometricSeries) {
  // src -> mixer -> splitter (30 % back to the mixer) -> bf ; analytic recycle flow = F r / (1 - r)
  const std::string units = "units:\n"
      "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, " + std::string(kPsd) + "}\n"
      "  - {name: mix, type: mixer, feed: [src, split.back]}\n"
      "  - {name: split, type: splitter, feed: mix, outlets: [on, back], fractions: [0.7, 0.3]}\n"
      "  - {name: bf, type: blast_furnace, feed: split.on, partition: sharp, residence_time: 0 s}\n"
      "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
  const std::string file = write_temp("recycle.yaml", header() + units);
  plant::Flowsheet f = plant::Flowsheet::load(file);
  const plant::SteadyState s = f.solve_steady();
  // substitution converges like 0.3^k; Wegstein needs fewer sweeps to the same tolerance
  const plant::SteadyState sub =
      plant::Flowsheet::load(write_temp("recycle_sub.yaml", header() + "steady: {method: substitution}\n" + units)).solve_steady();
  EXPECT_GT(sub.iterations, 10);
  EXPECT_LT(s.iterations, sub.iterations);
  const std::size_t split = f.unit_index("split");
  EXPECT_NEAR(s.outlets[split][1].total() * 3.6, 100.0 * 0.3 / 0.7, 1e-6);
  EXPECT_NEAR(s.outlets[split][0].total() * 3.6, 100.0, 1e-6);
  bool torn = false;
  for (const auto& e : f.edges()) torn = torn || e.tear;
  EXPECT_TRUE(torn);
}

TEST(Flowsheet, DeviceTrends) {
  auto made = [&](const std::string& keys) {
    return made_by(forecast(write_temp("dev.yaml", one_transfer(keys))), "tp");
  };
  // section 7.2: a dynamic transfer chute makes much less fines than a conventional chute (1.6 m, 1.5 m/s)
  const double chute = made("device: chute_baffle, drop_height: 1.6 m, feed_speed: 1.5 m/s, receiving_speed: 1.5 m/s");
  const double flow = made("device: dynamic_chute, drop_height: 1.6 m, feed_speed: 1.5 m/s, receiving_speed: 1.5 m/s");
  EXPECT_GT(chute, 0.0);
  EXPECT_LT(flow, 0.7 * chute);
  // fines grow with drop height
  double last = 0.0;
  for (double h : {0.5, 1.0, 2.0, 4.0, 8.0}) {
    const double m = made("device: free_drop, drop_height: " + std::to_string(h) + " m");
    EXPECT_GT(m, last) << h;
    last = m;
  }
  // a drop onto a sinter bed breaks 66 % less than onto steel: fines made scale by 0.34 (section 2.4.3)
  const double steel = made("device: free_drop, drop_height: 3 m, surface: steel");
  const double bed = made("device: free_drop, drop_height: 3 m, surface: sinter_bed");
  EXPECT_NEAR(bed / steel, 0.34, 1e-9);
  // two identical transfers make more than one; two drops of half the height make less than one
  // drop of the full height (section 2.4.1: replace a large drop by several smaller ones)
  const double one = made("device: free_drop, drop_height: 3 m");
  const double two = made("device: free_drop, drop_height: 3 m, count: 2");
  const double halves = made("device: free_drop, drop_height: 1.5 m, count: 2");
  EXPECT_GT(two, one);
  EXPECT_LT(halves, one);
  // the turbine reduces the drop below it; at 5 rpm it makes less than a free 6 m drop
  const double drop6 = made("device: free_drop, drop_height: 6 m, surface: sinter_bed");
  const double turbine = made("device: {model: cross_flow_turbine, diameter: 1.5 m, rotational_speed: 5 rpm}, drop_height: 6 m, surface: sinter_bed");
  EXPECT_LT(turbine, drop6);
}

// Belt-to-belt discharge with inclines: the impact speeds normal and tangential to the receiving belt.
// Horizontal belts: sqrt(2 g h) normal and |v_feed - v_receiving| tangential; a receiving belt rising at
// a under a horizontal stream: the stream's velocity (v_f, -sqrt(2 g h)) minus the belt's v_r (cos a, sin a),
// projected on the belt's normal (-sin a, cos a) and its direction.
TEST(Flowsheet, FreeDropImpactSpeedsFollowBeltSpeedsAndInclines) {
  const auto& free_drop = *plant::transfer_devices().find("free_drop");
  const auto device = free_drop.make(core::read_params(core::ConfigNode(), free_drop.schema), core::ConfigNode());
  plant::TransferGeometry g;
  g.drop_height = 2.0;
  g.feed_speed = 1.6;
  g.receiving_speed = 2.0;
  g.surface = "conveyor_belt";
  const double vz = std::sqrt(2.0 * 9.81 * 2.0);
  auto im = device->impacts(g).at(0);
  EXPECT_NEAR(im.normal_speed, vz, 1e-12);
  EXPECT_NEAR(im.tangential_speed, 0.4, 1e-12);
  for (double deg : {-10.0, 5.0, 15.0}) {
    const double a = deg * M_PI / 180.0;
    g.receiving_incline = a;
    im = device->impacts(g).at(0);
    const double wx = 1.6 - 2.0 * std::cos(a), wz = -vz - 2.0 * std::sin(a);
    EXPECT_NEAR(im.normal_speed, std::abs(-wx * std::sin(a) + wz * std::cos(a)), 1e-12) << deg;
    EXPECT_NEAR(im.tangential_speed, std::abs(wx * std::cos(a) + wz * std::sin(a)), 1e-12) << deg;
  }
  // a discharging belt rising at 12 deg throws the stream up: it lands faster, and the horizontal part is
  // v cos 12 deg
  g.receiving_incline = 0.0;
  g.feed_incline = 12.0 * M_PI / 180.0;
  im = device->impacts(g).at(0);
  EXPECT_NEAR(im.normal_speed, std::sqrt(std::pow(1.6 * std::sin(g.feed_incline), 2) + vz * vz), 1e-12);
  EXPECT_NEAR(im.tangential_speed, 2.0 - 1.6 * std::cos(g.feed_incline), 1e-12);
  // the flowsheet takes both inclines from the neighbouring belts unless given
  const std::string file = write_temp("inclines.yaml", header() + "units:\n"
      "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, " + std::string(kPsd) + "}\n"
      "  - {name: up, type: belt, feed: src, length: 50 m, speed: 1.6 m/s, incline: 12 deg}\n"
      "  - {name: tp, type: transfer, feed: up, drop_height: 2 m}\n"
      "  - {name: flat, type: belt, feed: tp, length: 50 m, speed: 1.6 m/s}\n"
      "  - {name: bf, type: blast_furnace, feed: flat, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
      "  - {name: rf, type: return_fines, feed: bf.undersize}\n");
  const double inclined = made_by(forecast(file), "tp");
  const double level = made_by(forecast(file, {"tp.feed_incline=0 deg"}), "tp");
  EXPECT_GT(inclined, level);
}

// A drop into a bunker at a fill level: the fall onto the material is the drop to the empty bunker's bottom
// less the filled depth, onto the sinter bed; fuller bunkers break less.
TEST(Flowsheet, BunkerDropFallsOntoTheMaterialAtItsFillLevel) {
  double last = 1e30;
  for (double level : {0.0, 0.4, 0.8}) {
    const double m = made_by(forecast(write_temp("bd.yaml", one_transfer(
        "device: {model: bunker_drop, depth: 10 m, fill_level: " + std::to_string(level) + "}, drop_height: 12 m"))), "tp");
    EXPECT_LT(m, last) << level;
    last = m;
  }
  // at 50 % of 10 m under a 12 m drop it is a 7 m drop onto the sinter bed
  const double bunker = made_by(forecast(write_temp("bd.yaml", one_transfer("device: {model: bunker_drop, depth: 10 m, fill_level: 0.5}, drop_height: 12 m"))), "tp");
  const double drop = made_by(forecast(write_temp("fd.yaml", one_transfer("device: free_drop, drop_height: 7 m, surface: sinter_bed, feed_speed: 0 m/s"))), "tp");
  EXPECT_NEAR(bunker, drop, 1e-9 * drop);
}

TEST(Flowsheet, HotSinterBreaksMore) {
  const double cold = made_by(forecast(write_temp("t1.yaml", one_transfer("drop_height: 2 m", ", temperature: 25 degC"))), "tp");
  const double hot = made_by(forecast(write_temp("t2.yaml", one_transfer("drop_height: 2 m", ", temperature: 650 degC"))), "tp");
  EXPECT_GT(hot, cold * 1.3);
}

TEST(Flowsheet, BunkerInletBreakageFallsAsItFills) {
  double last = 1e30;
  for (double level : {0.05, 0.3, 0.6, 0.95}) {
    const std::string file = write_temp("bunker.yaml", header() + "units:\n"
        "  - {name: src, type: sinter_plant, mass_flow: 300 t/h, " + std::string(kPsd) + "}\n"
        "  - {name: bunker, type: bunker, feed: src, capacity: 600 t, cross_section: 25 m2, degradation_intensity: 0,"
        " initial_level: " + std::to_string(level) + "}\n"
        "  - {name: bf, type: blast_furnace, feed: bunker.out}\n"
        "  - {name: rf, type: return_fines, feed: bf.undersize}\n");
    const double m = made_by(forecast(file), "bunker");
    EXPECT_LT(m, last) << level;
    last = m;
  }
}

TEST(Flowsheet, MatrixFromFile) {
  const std::string ident = write_temp("identity.csv", "# identity: nothing breaks\n1,0,0,0,0,0,0\n0,1,0,0,0,0,0\n0,0,1,0,0,0,0\n"
                                                       "0,0,0,1,0,0,0\n0,0,0,0,1,0,0\n0,0,0,0,0,1,0\n0,0,0,0,0,0,1\n");
  EXPECT_NEAR(made_by(forecast(write_temp("mf.yaml", one_transfer("drop_height: 3 m, matrix: file, matrix_file: identity.csv"))), "tp"), 0.0, 1e-15);
  const std::string half = write_temp("half.csv", "0.9,0,0,0,0,0,0\n0.1,1,0,0,0,0,0\n0,0,1,0,0,0,0\n"
                                                  "0,0,0,1,0,0,0\n0,0,0,0,1,0,0\n0,0,0,0,0,1,0\n0,0,0,0,0,0,1\n");
  EXPECT_NEAR(made_by(forecast(write_temp("mf2.yaml", one_transfer("drop_height: 3 m, matrix: file, matrix_file: half.csv"))), "tp"), 0.0, 1e-15);
  const std::string bad = write_temp("bad.csv", "0.9,0,0,0,0,0,0\n0,1,0,0,0,0,0\n0,0,1,0,0,0,0\n"
                                                "0,0,0,1,0,0,0\n0,0,0,0,1,0,0\n0,0,0,0,0,1,0\n0,0,0,0,0,0,1\n");
  try {
    forecast(write_temp("mf3.yaml", one_transfer("drop_height: 3 m, matrix: file, matrix_file: bad.csv")));
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("column 0 sums to 0.9"), std::string::npos) << e.what();
  }
  try {
    forecast(write_temp("mf4.yaml", one_transfer("drop_height: 3 m, matrix: flie")));
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("a matrix source (one of: analytic, file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("closest: 'file'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mf4.yaml:5:"), std::string::npos) << e.what();
  }
}

TEST(Flowsheet, OverridesForWhatIf) {
  const std::string file = test::source_path("configs/plant/default.yaml");
  const plant::Forecast base = forecast(file, test::kAnalytic);
  const plant::Forecast soft = forecast(file, {"transfer_matrix=analytic", "tp_1.device=dynamic_chute"});
  EXPECT_LT(made_by(soft, "tp_1"), made_by(base, "tp_1"));
  EXPECT_THROW(forecast(file, {"tp_9.drop_height=2 m"}), core::ConfigError);
  EXPECT_THROW(forecast(file, {"tp_1.drop_heigt=2 m"}), core::ConfigError);
}

TEST(Flowsheet, FiveMillimetreCutAndFinerGrid) {
  const std::string file = write_temp("five.yaml",
      "name: five\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
      "size_classes: {edges: [0 mm, 2 mm, 5 mm, 6.3 mm, 10 mm, 16 mm, 25 mm, 40 mm, 50 mm, 100 mm], return_fines_cut: 5 mm}\n"
      "units:\n"
      "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {100 mm: 10 %, 50 mm: 10 %, 40 mm: 20 %, 25 mm: 20 %, 16 mm: 15 %,"
      " 10 mm: 10 %, 6.3 mm: 5 %, 5 mm: 5 %, 2 mm: 5 %}}\n"
      "  - {name: tp, type: transfer, feed: src, drop_height: 3 m}\n"
      "  - {name: bf, type: blast_furnace, feed: tp, aperture: 5 mm}\n"
      "  - {name: rf, type: return_fines, feed: bf.undersize}\n");
  plant::Flowsheet f = plant::Flowsheet::load(file);
  EXPECT_EQ(f.classes().n_fines(), 2u);
  const plant::Forecast fc = plant::make_forecast(f, f.solve_steady());
  EXPECT_LT(fc.mass_balance_error, 1e-13);
  EXPECT_GT(made_by(fc, "tp"), 0.0);
}

TEST(Flowsheet, WritesOutputsAtomically) {
  plant::Flowsheet f = plant::Flowsheet::load(test::source_path("configs/plant/default.yaml"), test::kAnalytic);
  const plant::SteadyState s = f.solve_steady();
  const plant::Forecast fc = plant::make_forecast(f, s);
  const fs::path dir = fs::temp_directory_path() / "sintertwin_out_test";
  fs::remove_all(dir);
  plant::write_forecast_csv((dir / "forecast.csv").string(), fc);
  plant::write_forecast_json((dir / "forecast.json").string(), fc);
  plant::write_forecast_html((dir / "report.html").string(), fc);
  plant::write_streams_csv((dir / "streams.csv").string(), f, s);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
    EXPECT_GT(fs::file_size(e.path()), 100u);
  }
  EXPECT_EQ(files, 4u);
  std::ifstream in(dir / "report.html");
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("bunker"), std::string::npos);
  fs::remove_all(dir);
}

// One driver over tests/data/bad_*.yaml: the first line says "# expect: LINE:COL substring".
TEST(Flowsheet, MalformedFilesGiveLocatedErrors) {
  const std::size_t cases = test::check_malformed_files(test::source_path("tests/data"),
                                                        [](const std::string& f) { plant::Flowsheet::load(f); });
  EXPECT_GE(cases, 8u);
}
