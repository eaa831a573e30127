// Matrices over an operating parameter: linear interpolation between grid points (stochastic, lower
// triangular, never beyond its neighbours), adaptive refinement against the matrices' own standard errors,
// and a bunker's inlet matrices over its fill levels from a matrix source (a toy of known truth, the DEM).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "coupling/dem_source.hpp"
#include "plant/flowsheet.hpp"
#include "plant/forecast.hpp"
#include "plant/matrix_grid.hpp"
#include "plant/transfer.hpp"
#include "dem_source_util.hpp"
#include "test_util.hpp"

using namespace st;

namespace {
constexpr std::size_t kN = 7, kFines = 6;

/// Every coarse class puts `f` into fines and `0.5 f` into the next finer class; standard errors `se`.
pbm::BreakageMatrix toy_matrix(double f, double se) {
  Eigen::MatrixXd b = Eigen::MatrixXd::Identity(kN, kN);
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kFines); ++j) {
    b(static_cast<Eigen::Index>(kFines), j) += f;
    b(j + 1, j) += j + 1 < static_cast<Eigen::Index>(kFines) ? 0.5 * f : 0.0;
    b(j, j) -= j + 1 < static_cast<Eigen::Index>(kFines) ? 1.5 * f : f;
  }
  pbm::BreakageMatrix m(b);
  m.set_standard_errors(Eigen::MatrixXd::Constant(kN, kN, se));
  return m;
}
}  // namespace

TEST(MatrixGrid, InterpolationIsStochasticLowerTriangularAndBetweenItsNeighbours) {
  plant::MatrixGrid g;
  g.add(0.9, toy_matrix(0.01, 0.0));
  g.add(0.1, toy_matrix(0.08, 0.0));
  g.add(0.5, toy_matrix(0.03, 0.0));
  EXPECT_EQ(g.points(), (std::vector<double>{0.1, 0.5, 0.9}));
  EXPECT_THROW(g.add(0.5, toy_matrix(0.02, 0.0)), std::invalid_argument);
  double previous = 1.0;
  for (double x = 0.0; x <= 1.0; x += 0.01) {
    const pbm::BreakageMatrix m = g.at(x);
    for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(kN); ++j) {
      EXPECT_NEAR(m.matrix().col(j).sum(), 1.0, 1e-14);
      for (Eigen::Index i = 0; i < j; ++i) EXPECT_EQ(m.matrix()(i, j), 0.0);
      EXPECT_GE(m.matrix().col(j).minCoeff(), 0.0);
    }
    // the grid's fines fall with x: so does the interpolation, never outside its neighbours
    const double f = plant::MatrixGrid::fines(m, 2, kFines);
    EXPECT_LE(f, previous + 1e-15) << x;
    EXPECT_GE(f, 0.01 - 1e-15);
    EXPECT_LE(f, 0.08 + 1e-15);
    previous = f;
  }
  // exact at the grid points, linear between them, constant beyond the ends
  EXPECT_NEAR(plant::MatrixGrid::fines(g.at(0.3), 2, kFines), 0.055, 1e-14);
  EXPECT_EQ(g.at(0.0).matrix(), g.at(0.1).matrix());
  EXPECT_EQ(g.at(1.0).matrix(), g.at(0.9).matrix());
}

TEST(MatrixGrid, RefinesWhereTheInterpolationMissesByMoreThanTheStandardErrors) {
  int builds = 0;
  // linear in x: the midpoint agrees, no refinement beyond it
  const plant::MatrixGrid linear = plant::MatrixGrid::refine(
      [&](double x) {
        ++builds;
        return toy_matrix(0.01 + 0.05 * x, 1e-4);
      },
      0.0, 1.0, kFines, 20);
  EXPECT_EQ(linear.size(), 3u);
  EXPECT_EQ(builds, 3);
  // curved: points are added where the curvature beats the error, up to the cap
  const plant::MatrixGrid curved = plant::MatrixGrid::refine([](double x) { return toy_matrix(0.01 + 0.05 * x * x, 1e-4); }, 0.0, 1.0, kFines, 9);
  EXPECT_EQ(curved.size(), 9u);
  for (double x = 0.0; x <= 1.0; x += 0.05)
    EXPECT_NEAR(plant::MatrixGrid::fines(curved.at(x), 2, kFines), 0.01 + 0.05 * x * x, 0.05 / 64.0 + 1e-12) << x;
  // the same curvature hidden in a large error: nothing to gain from more points
  const plant::MatrixGrid noisy = plant::MatrixGrid::refine([](double x) { return toy_matrix(0.01 + 0.05 * x * x, 0.05); }, 0.0, 1.0, kFines, 9);
  EXPECT_EQ(noisy.size(), 3u);
}

namespace {
/// The bunker-drop toy: fines = 0.004 per metre of the drop onto the heap, from the spec's geometry.
class DropToy final : public plant::MatrixSource {
 public:
  const pbm::BreakageMatrix& matrix(const plant::TransferSpec& x) override {
    const double drop = x.geometry.drop_height - x.device_params.number("fill_level") * x.device_params.number("depth");
    m = toy_matrix(0.004 * drop, 0.0);
    return m;
  }
  pbm::BreakageMatrix m;
};

std::string bunker_flowsheet(const std::string& inlet, double level, const std::string& size = "capacity: 600 t, drop_above_rim: 2 m") {
  return "name: bunker levels\n"
         "materials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {50 mm: 30 %, 40 mm: 30 %, 25 mm: 40 %}}\n"
         "  - {name: bunker, type: bunker, feed: src, " + size + ", cross_section: 25 m2, bulk_density: 1600 kg/m3, "
         "initial_level: " + std::to_string(level) + ", degradation_intensity: 0" + inlet + "}\n"
         "  - {name: bf, type: blast_furnace, feed: bunker, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}
}  // namespace

TEST(BunkerInletMatrices, InterpolatedOverFillLevelsAsTheSourceSays) {
  plant::matrix_sources().add_or_replace("drop_toy", core::Schema("drop_toy", "test"),
                                         [](const core::Params&, const core::ConfigNode&, const plant::TransferSpec&) { return std::make_unique<DropToy>(); });
  // depth 600 t / (1600 kg/m3 25 m2) = 15 m; drop at level L: 2 + 15 (1 - L) m, linear in L: exact between grid points
  double previous = 1e9;
  for (double level : {0.2, 0.35, 0.5, 0.8}) {
    plant::Flowsheet fs =
        plant::Flowsheet::load(test::write_temp("sintertwin_grid", "bunker.yaml", bunker_flowsheet(", inlet_matrix: drop_toy, inlet_levels: [10 %, 50 %, 90 %]", level)));
    const plant::Forecast f = plant::make_forecast(fs, fs.solve_steady());
    const double drop = 2.0 + 15.0 * (1.0 - level);
    const double made = f.units[fs.unit_index("bunker")].fines_made;
    EXPECT_NEAR(made, 100.0 / 3.6 * 0.004 * drop, 1e-12) << level;
    EXPECT_LT(made, previous);  // a fuller bunker, a shorter drop, fewer fines
    previous = made;
    bool listed = false;
    for (const auto& [k, v] : f.units[fs.unit_index("bunker")].details) listed = listed || k.find("inlet matrices") == 0;
    EXPECT_TRUE(listed);
  }
  // a bad level list is located
  try {
    plant::Flowsheet::load(test::write_temp("sintertwin_grid", "bad.yaml", bunker_flowsheet(", inlet_matrix: drop_toy, inlet_levels: [50 %, 10 %]", 0.5)));
    ADD_FAILURE() << "decreasing levels accepted";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("fill levels increasing"), std::string::npos) << e.what();
  }
}

TEST(BunkerInletMatrices, DemMatricesAtEachLevel) {
  const auto ctx = test::fresh_dem_source("sintertwin_grid");
  plant::Flowsheet fs = plant::Flowsheet::load(test::write_temp(
      "sintertwin_grid", "bunker_dem.yaml",
      bunker_flowsheet(", inlet_matrix: {source: dem, particles: 12, replicates: 2, precision: 0, calibration_impacts: 20}, inlet_levels: [20 %, 80 %]", 0.5,
                       "capacity: 100 t, drop_above_rim: 1 m")));  // 2.5 m deep: drops of 3 and 1.5 m
  const plant::Forecast f = plant::make_forecast(fs, fs.solve_steady());
  ASSERT_EQ(ctx->reports.size(), 2u);
  EXPECT_EQ(ctx->reports[0].node, "bunker_inlet_20");
  EXPECT_EQ(ctx->reports[1].node, "bunker_inlet_80");
  EXPECT_EQ(ctx->reports[0].device, "bunker_drop");
  EXPECT_NE(ctx->reports[0].cache_file, ctx->reports[1].cache_file);
  EXPECT_LT(f.mass_balance_error, 1e-12);
  // the two matrices are estimates: the forecast's intervals draw from both
  plant::Forecast g = f;
  plant::add_intervals(fs, g, fs.interval_options());
  ASSERT_TRUE(g.intervals.has_value());
  EXPECT_EQ(g.intervals->sources, std::vector<std::string>{"bunker"});
}

// a transfer point over a range of feed belt speeds: DEM matrices at grid points, the point's speed
// interpolated; a what-if at another speed in the range reads the same grid from the cache, builds nothing
TEST(OperatingRange, FeedSpeedGridIsBuiltOnceAndInterpolated) {
  const auto ctx = test::fresh_dem_source("sintertwin_range");
  auto flowsheet = [](const std::string& speed) {
    return "name: range\n"
           "materials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
           "units:\n"
           "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {40 mm: 50 %, 25 mm: 50 %}}\n"
           "  - {name: tp, type: transfer, feed: src, device: free_drop, drop_height: 3 m, surface: steel, feed_speed: " + speed + ", "
           "matrix: {source: dem, particles: 12, replicates: 2, precision: 0, calibration_impacts: 20, feed_speed_range: [1 m/s, 3 m/s], range_points: 3}}\n"
           "  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
           "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
  };
  plant::Flowsheet a = plant::Flowsheet::load(test::write_temp("sintertwin_range", "a.yaml", flowsheet("2 m/s")));
  const plant::Forecast fa = plant::make_forecast(a, a.solve_steady());
  ASSERT_EQ(ctx->reports.size(), 3u);  // 1, 3 and the midpoint 2 m/s
  for (const auto& r : ctx->reports) EXPECT_FALSE(r.from_cache);
  bool said = false;
  for (const auto& [k, v] : fa.units[1].details) said = said || (k == "operating range" && v.find("DEM matrices at 1, 2, 3") != std::string::npos);
  EXPECT_TRUE(said);
  // 1.5 m/s: the same three matrices from the cache, the mean of the 1 and 2 m/s ones
  plant::Flowsheet b = plant::Flowsheet::load(test::write_temp("sintertwin_range", "b.yaml", flowsheet("1.5 m/s")));
  const plant::Forecast fb = plant::make_forecast(b, b.solve_steady());
  ASSERT_EQ(ctx->reports.size(), 6u);
  for (std::size_t k = 3; k < 6; ++k) EXPECT_TRUE(ctx->reports[k].from_cache) << k;
  plant::Flowsheet lo = plant::Flowsheet::load(test::write_temp("sintertwin_range", "lo.yaml", flowsheet("1 m/s")));
  const plant::Forecast flo = plant::make_forecast(lo, lo.solve_steady());
  EXPECT_NEAR(fb.units[1].fines_made, 0.5 * (flo.units[1].fines_made + fa.units[1].fines_made), 1e-12);
  // draws resample every grid point
  plant::Forecast g = fb;
  plant::add_intervals(b, g, b.interval_options());
  ASSERT_TRUE(g.intervals.has_value());
  EXPECT_LE(g.intervals->fines_made[1].lo, fb.units[1].fines_made);
  EXPECT_GE(g.intervals->fines_made[1].hi, fb.units[1].fines_made);
}
