// Dynamic runs: a steady start stays steady, bunker empty/full events at the analytic times, schedules,
// mass balance, and the CSV/HDF5 round trip.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <algorithm>
#include <fstream>
#include <sstream>

#include "plant/dynamic.hpp"
#include "plant/forecast.hpp"
#include "test_util.hpp"

using namespace st;
namespace fs = std::filesystem;

namespace {
std::string write_temp(const std::string& name, const std::string& text) { return test::write_temp("sintertwin_dyn_tests", name, text); }

/// src (schedule) -> bunker (100 t, discharge 200 t/h) -> bf -> rf; no degradation, so flows are exact.
std::string bunker_case(const std::string& src_extra, double level) {
  return "name: dyn\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
         "dynamic: {output_interval: 1 min, rtol: 1e-8}\n"
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 200 t/h, psd: {100 mm: 50 %, 6.3 mm: 50 %}" + src_extra + "}\n"
         "  - {name: bunker, type: bunker, feed: src, capacity: 100 t, discharge_rate: 200 t/h, degradation_intensity: 0,"
         " initial_level: " + std::to_string(level) + "}\n"
         "  - {name: bf, type: blast_furnace, feed: bunker.out, residence_time: 0 s, partition: sharp}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}
double event_time(const plant::DynamicResult& r, const std::string& what) {
  for (const auto& e : r.events)
    if (e.text.find(what) != std::string::npos) return e.time;
  return -1.0;
}
}  // namespace

TEST(Dynamic, SteadyStartStaysSteady) {
  plant::Flowsheet f = plant::Flowsheet::load(test::source_path("configs/plant/default.yaml"), test::kAnalytic);
  const plant::Forecast steady = plant::make_forecast(f, f.solve_steady());
  const plant::DynamicResult r = plant::run_dynamic(f, 2 * 3600.0);
  const auto& rf = r.series("return_fines_t_per_h");
  const auto& ch = r.series("charged_t_per_h");
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    // the belts' cells-in-series start from the plug-flow profile: differences stay below 0.5 %
    EXPECT_NEAR(rf[k], steady.return_fines * 3.6, 5e-3 * steady.return_fines * 3.6) << r.time[k];
    EXPECT_NEAR(ch[k], steady.charged * 3.6, 5e-3 * steady.charged * 3.6) << r.time[k];
  }
  EXPECT_TRUE(r.events.empty());
}

TEST(Dynamic, BunkerEmptiesWhenTheSinterPlantStops) {
  // 50 t held, inflow stops at 0.25 h, discharge 200 t/h: empty at 0.25 + 50/200 = 0.5 h
  const std::string file = write_temp("empty.yaml", bunker_case(", schedule: [{at: 0.25 h, mass_flow: 0 t/h}, {at: 1 h, mass_flow: 200 t/h}]", 0.5));
  plant::Flowsheet f = plant::Flowsheet::load(file);
  const plant::DynamicResult r = plant::run_dynamic(f, 1.5 * 3600.0);
  const double t_empty = event_time(r, "normal -> empty");
  EXPECT_NEAR(t_empty / 3600.0, 0.5, 1e-3);
  // after the restart at 1 h the inflow equals the discharge: the bunker passes the feed through
  EXPECT_LT(event_time(r, "empty -> normal"), 0.0);
  const auto& charged = r.series("charged_t_per_h");
  // 200 t/h, half coarse (sharp 6.3 mm screen), less what the drop into the empty bunker breaks
  EXPECT_NEAR(charged.back(), 100.0, 0.2);
  EXPECT_LT(charged.back(), 100.0);
  EXPECT_LT(r.max_mass_balance_error, 1e-6);
}

TEST(Dynamic, BunkerRunsFullAndOverflows) {
  // 50 t held, inflow 300 t/h from t = 0, discharge 200 t/h: full (100 t) at 0.5 h, then 100 t/h overflow
  const std::string file = write_temp("full.yaml", bunker_case(", schedule: [{at: 0 h, mass_flow: 300 t/h}, {at: 1 h, mass_flow: 100 t/h}]", 0.5));
  plant::Flowsheet f = plant::Flowsheet::load(file);
  const plant::DynamicResult r = plant::run_dynamic(f, 1.5 * 3600.0);
  EXPECT_NEAR(event_time(r, "normal -> full") / 3600.0, 0.5, 1e-3);
  EXPECT_NEAR(event_time(r, "full -> normal") / 3600.0, 1.0, 1e-3);
  const auto& spilled = r.series("spilled_t_per_h");
  const auto& holdup = r.series("bunker.holdup_t");
  bool overflowed = false;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] > 0.55 * 3600 && r.time[k] < 0.95 * 3600) {
      EXPECT_NEAR(spilled[k], 100.0, 1e-6);
      EXPECT_NEAR(holdup[k], 100.0, 1e-3);
      overflowed = true;
    }
  }
  EXPECT_TRUE(overflowed);
  // after 1 h: 100 t/h in, 200 t/h out: 100 t - 100 t/h * 0.5 h = 50 t at 1.5 h
  EXPECT_NEAR(holdup.back(), 50.0, 0.1);
}

TEST(Dynamic, CsvAndHdf5RoundTrip) {
  const std::string file = write_temp("rt.yaml", bunker_case(", schedule: [{at: 0.25 h, mass_flow: 0 t/h}]", 0.5));
  plant::Flowsheet f = plant::Flowsheet::load(file);
  const plant::DynamicResult r = plant::run_dynamic(f, 1.0 * 3600.0);
  const fs::path dir = fs::temp_directory_path() / "sintertwin_dyn_out";
  fs::remove_all(dir);
  const std::string h5 = (dir / "ts.h5").string();
  plant::write_dynamic_csv((dir / "ts.csv").string(), r);
  plant::write_dynamic_hdf5(h5, r, f.name());
  const hid_t file_id = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file_id, 0);
  auto read = [&](const char* name) {
    const hid_t ds = H5Dopen2(file_id, name, H5P_DEFAULT);
    EXPECT_GE(ds, 0) << name;
    const hid_t sp = H5Dget_space(ds);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(sp, &n, nullptr);
    std::vector<double> v(n);
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(sp);
    H5Dclose(ds);
    return v;
  };
  const auto t = read("/time");
  const auto holdup = read("/series/bunker.holdup_t");
  const auto ev = read("/events/time");
  H5Fclose(file_id);
  ASSERT_EQ(t.size(), r.time.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_DOUBLE_EQ(t[k], r.time[k] / 3600.0);
    EXPECT_DOUBLE_EQ(holdup[k], r.series("bunker.holdup_t")[k]);
  }
  EXPECT_EQ(ev.size(), r.events.size());
  std::ifstream csv(dir / "ts.csv");
  std::string line;
  std::size_t lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, r.time.size() + 1);
  fs::remove_all(dir);
}

TEST(Dynamic, MassBalanceClosesFromTheWrittenFiles) {
  // the default plant with degradation everywhere, a sinter-plant stop and a restart: the CSV alone shows
  // produced = left + holdup change at every output time, to the run's own reported error
  plant::Flowsheet f = plant::Flowsheet::load(test::source_path("configs/plant/bunker_week.yaml"));
  const plant::DynamicResult r = plant::run_dynamic(f, 48 * 3600.0);
  const fs::path dir = fs::temp_directory_path() / "sintertwin_dyn_balance";
  fs::remove_all(dir);
  plant::write_dynamic_csv((dir / "ts.csv").string(), r);
  std::ifstream csv(dir / "ts.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) head.push_back(c);
  }
  auto col = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    EXPECT_NE(it, head.end()) << name;
    return static_cast<std::size_t>(it - head.begin());
  };
  const std::size_t p = col("produced_cum_t"), l = col("left_cum_t"), h = col("holdup_change_t"), e = col("mass_balance_error");
  const std::size_t inv = col("inventory_t");
  std::size_t rows = 0;
  double worst = 0.0, inv0 = 0.0;
  for (; std::getline(csv, line); ++rows) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(std::stod(c));
    ASSERT_EQ(v.size(), head.size());
    if (rows == 0) inv0 = v[inv];
    EXPECT_NEAR(v[h], v[inv] - inv0, 1e-12 * std::max(1.0, v[inv]));  // full precision: the inventory's change
    if (v[p] > 0.0) {
      const double err = std::abs(v[p] - v[l] - v[h]) / v[p];
      EXPECT_NEAR(err, v[e], 1e-9);
      worst = std::max(worst, err);
    }
  }
  EXPECT_EQ(rows, r.time.size());
  EXPECT_NEAR(worst, r.max_mass_balance_error, 1e-9);
  EXPECT_LT(worst, 1e-5);
  fs::remove_all(dir);
}

TEST(Dynamic, AlgebraicRecycleIsRefusedWithAReason) {
  const std::string file = write_temp("loop.yaml",
      "name: loop\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
      "units:\n"
      "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {100 mm: 50 %, 6.3 mm: 50 %}}\n"
      "  - {name: mix, type: mixer, feed: [src, split.back]}\n"
      "  - {name: split, type: splitter, feed: mix, outlets: [on, back], fractions: [0.7, 0.3]}\n"
      "  - {name: bf, type: blast_furnace, feed: split.on}\n"
      "  - {name: rf, type: return_fines, feed: bf.undersize}\n");
  plant::Flowsheet f = plant::Flowsheet::load(file);
  try {
    plant::run_dynamic(f, 3600.0);
    FAIL() << "an algebraic loop was run";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("algebraic loop"), std::string::npos) << e.what();
  }
}
