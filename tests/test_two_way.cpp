// Two-way coupling: a matrix made for an inflow is rebuilt when the converged inflow drifts from it, and
// the flowsheet is solved again until no drift exceeds its tolerance. A toy source whose breakage falls
// with the fines in its feed (cushioning) converges on a recycle; the DEM source rebuilds for the
// converged inflow and says so.
#include <gtest/gtest.h>

#include <filesystem>

#include "coupling/dem_source.hpp"
#include "plant/flowsheet.hpp"
#include "plant/forecast.hpp"
#include "plant/transfer.hpp"
#include "dem_source_util.hpp"
#include "test_util.hpp"

using namespace st;

namespace {
/// Breaks f0 (1 - c * fines share of the inflow) of every coarse class into fines: a matrix that depends
/// on the inflow it was made for, rebuilt only when asked (as a DEM matrix).
class CushionedSource final : public plant::MatrixSource {
 public:
  explicit CushionedSource(const core::Params& p) : m_tol(p.number("tolerance")) {}
  const pbm::BreakageMatrix& matrix(const plant::TransferSpec& x) override {
    m_last = x.inflow_psd;
    if (m_design.size() == 0) make(x.inflow_psd);
    return m_matrix;
  }
  bool depends_on_inflow() const override { return m_design.size() > 0; }
  double drift() const override { return (m_last - m_design).cwiseAbs().maxCoeff(); }
  double drift_tolerance() const override { return m_tol; }
  void rebuild() override {
    ++rebuilds;
    make(m_last);
  }
  static inline int rebuilds = 0;

 private:
  void make(const Eigen::VectorXd& psd) {
    m_design = psd;
    const auto n = psd.size();
    const double f = 0.2 * (1.0 - 2.0 * psd(n - 1));
    Eigen::MatrixXd b = Eigen::MatrixXd::Identity(n, n);
    for (Eigen::Index j = 0; j + 1 < n; ++j) {
      b(j, j) = 1.0 - f;
      b(n - 1, j) = f;
    }
    m_matrix = pbm::BreakageMatrix(b);
  }
  double m_tol;
  Eigen::VectorXd m_design, m_last;
  pbm::BreakageMatrix m_matrix;
};

std::string recycle_flowsheet(const std::string& matrix, int iterations) {
  // src -> mix -> tp -> split (30 % back to mix) -> bf: the recycle brings tp's own fines back to its feed
  return "name: two-way\n"
         "materials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
         "steady: {coupling_iterations: " + std::to_string(iterations) + "}\n"
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {50 mm: 30 %, 40 mm: 30 %, 25 mm: 40 %}}\n"
         "  - {name: mix, type: mixer, feed: [src, split.back]}\n"
         "  - {name: tp, type: transfer, feed: mix, device: free_drop, drop_height: 3 m, surface: steel, matrix: " + matrix + "}\n"
         "  - {name: split, type: splitter, feed: tp, outlets: [on, back], fractions: [0.7, 0.3]}\n"
         "  - {name: bf, type: blast_furnace, feed: split.on, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}
}  // namespace

TEST(TwoWayCoupling, RebuildsUntilTheInflowIsTheOneItsMatrixWasMadeFor) {
  plant::matrix_sources().add_or_replace(
      "cushioned", core::Schema("cushioned", "test: breakage falls with the feed's fines").number("tolerance", "fraction", "", 1e-6, 0.0, 1.0, ""),
      [](const core::Params& p, const core::ConfigNode&, const plant::TransferSpec&) { return std::make_unique<CushionedSource>(p); });
  CushionedSource::rebuilds = 0;
  plant::Flowsheet fs = plant::Flowsheet::load(test::write_temp("sintertwin_two_way", "toy.yaml", recycle_flowsheet("{source: cushioned, tolerance: 1e-6}", 20)));
  const plant::SteadyState s = fs.solve_steady();
  EXPECT_TRUE(s.inflow_dependent);
  EXPECT_TRUE(s.coupling_converged);
  EXPECT_GE(s.coupling_iterations, 3);  // the first inflow has no recycle in it: at least one rebuild
  EXPECT_EQ(CushionedSource::rebuilds, s.coupling_iterations - 1);
  EXPECT_LE(s.coupling_drift, 1e-6);
  EXPECT_EQ(s.coupling_node, "tp");
  // the fixed point: tp breaks f = 0.2 (1 - 2 x) of its coarse inflow into fines, x the fines share of that
  // very inflow (its recycle included): the converged state must satisfy it
  const std::size_t tp = fs.unit_index("tp");
  const plant::Stream in = [&] {
    plant::Stream m = plant::Stream::empty(fs.classes(), fs.units().size());
    for (std::size_t e : fs.inlet_edges(tp)) m.add(s.edge[e]);
    return m;
  }();
  const double x = in.psd()(static_cast<Eigen::Index>(fs.classes().size() - 1));
  const double f = 0.2 * (1.0 - 2.0 * x);
  const plant::Stream& out = s.outlets[tp][0];
  EXPECT_NEAR(out.fines() - in.fines(), f * (in.total() - in.fines()), 1e-5 * in.total());
  // the forecast reports it; one allowed solve: not converged, said so
  const plant::Forecast fc = plant::make_forecast(fs, s);
  EXPECT_EQ(fc.coupling_iterations, s.coupling_iterations);
  std::ostringstream text;
  plant::print_forecast(text, fc);
  EXPECT_NE(text.str().find("two-way coupling"), std::string::npos);
  plant::Flowsheet once = plant::Flowsheet::load(test::write_temp("sintertwin_two_way", "toy1.yaml", recycle_flowsheet("{source: cushioned, tolerance: 1e-6}", 1)));
  const plant::SteadyState s1 = once.solve_steady();
  EXPECT_FALSE(s1.coupling_converged);
  EXPECT_GT(s1.coupling_drift, 1e-3);
  std::ostringstream text1;
  plant::print_forecast(text1, plant::make_forecast(once, s1));
  EXPECT_NE(text1.str().find("NOT within rebuild_drift"), std::string::npos) << text1.str();
}

TEST(TwoWayCoupling, DemMatrixIsRebuiltForTheConvergedInflow) {
  const auto ctx = test::fresh_dem_source("sintertwin_two_way");
  plant::Flowsheet fs = plant::Flowsheet::load(test::write_temp(
      "sintertwin_two_way", "dem.yaml",
      recycle_flowsheet("{source: dem, particles: 16, replicates: 2, precision: 0, calibration_impacts: 20, rebuild_drift: 0.01 %}", 2)));
  const plant::SteadyState s = fs.solve_steady();
  // the first matrix was built for the feed without the recycle; the recycle's fines move the inflow
  ASSERT_EQ(ctx->reports.size(), 2u);
  EXPECT_EQ(ctx->reports[0].rebuilt_for_drift, 0.0);
  EXPECT_GT(ctx->reports[1].rebuilt_for_drift, 1e-4);
  EXPECT_NE(ctx->reports[1].cache_file, ctx->reports[0].cache_file);  // another inflow, another key
  EXPECT_EQ(s.coupling_iterations, 2);
  const plant::Forecast fc = plant::make_forecast(fs, s);
  bool said = false;
  for (const auto& [k, v] : fc.units[fs.unit_index("tp")].details) said = said || (k == "two-way coupling" && v.find("rebuilt") != std::string::npos);
  EXPECT_TRUE(said);
  EXPECT_LT(fc.mass_balance_error, 1e-12);
}

namespace {
std::string drop_flowsheet(const std::string& psd, const std::string& flow) {
  return "name: reuse\n"
         "materials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: " + flow + ", psd: " + psd + "}\n"
         "  - {name: tp, type: transfer, feed: src, device: free_drop, drop_height: 3 m, surface: steel, "
         "matrix: {source: dem, particles: 16, replicates: 2, precision: 0, calibration_impacts: 20}}\n"
         "  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}
}  // namespace

TEST(MatrixReuse, NodeNotCachedForItsInflowReadsTheMatrixOfAnInflowWithinRebuildDrift) {
  // a compared device changes what reaches the nodes downstream a little: within rebuild_drift (2 %) they
  // read the matrix already made (the comparison's paired draws then share it), beyond it they build.
  // (Two inflows whose scenarios are the same, as a PSD change that leaves the fed counts at their floors,
  // share one key: an exact hit, not a reuse.)
  const auto ctx = test::fresh_dem_source("sintertwin_reuse");
  auto solve = [&](const std::string& psd, const std::string& flow) {
    plant::Flowsheet fs = plant::Flowsheet::load(test::write_temp("sintertwin_reuse", "f.yaml", drop_flowsheet(psd, flow)));
    const plant::SteadyState s = fs.solve_steady();
    return plant::make_forecast(fs, s);
  };
  solve("{50 mm: 30 %, 40 mm: 30 %, 25 mm: 40 %}", "100 t/h");
  solve("{50 mm: 31 %, 40 mm: 29 %, 25 mm: 40 %}", "101 t/h");  // 1 % in two classes and in mass flow
  solve("{50 mm: 30 %, 40 mm: 30 %, 25 mm: 40 %}", "105 t/h");  // the mass flow 5 % off
  const plant::Forecast near = solve("{50 mm: 30 %, 40 mm: 30 %, 25 mm: 40 %}", "100.5 t/h");
  ASSERT_EQ(ctx->reports.size(), 4u);
  EXPECT_FALSE(ctx->reports[0].from_cache);
  EXPECT_LT(ctx->reports[0].reused_within, 0.0);
  EXPECT_TRUE(ctx->reports[1].from_cache);
  EXPECT_NEAR(ctx->reports[1].reused_within, 0.01, 1e-9);
  EXPECT_EQ(ctx->reports[1].cache_file, ctx->reports[0].cache_file);
  EXPECT_FALSE(ctx->reports[2].from_cache);  // beyond the tolerance: its own matrix
  EXPECT_NE(ctx->reports[2].cache_file, ctx->reports[0].cache_file);
  EXPECT_LT(ctx->reports[2].reused_within, 0.0);
  // the nearest of the family: the first (0.5 %), not the second (1 %) or the third (4.5 %)
  EXPECT_EQ(ctx->reports[3].cache_file, ctx->reports[0].cache_file);
  EXPECT_NEAR(ctx->reports[3].reused_within, 0.5 / 100.5, 1e-9);
  bool said = false;
  for (const auto& u : near.units)
    for (const auto& [k, v] : u.details) said = said || (k == "reused" && v.find("rebuild_drift 2 %") != std::string::npos);
  EXPECT_TRUE(said);
  // rebuild_drift 0: never reused
  const auto off = test::fresh_dem_source("sintertwin_reuse_off");
  for (const char* flow : {"100 t/h", "101 t/h"}) {
    std::string y = drop_flowsheet("{50 mm: 30 %, 40 mm: 30 %, 25 mm: 40 %}", flow);
    y.replace(y.find("calibration_impacts: 20"), 23, "calibration_impacts: 20, rebuild_drift: 0 %");
    plant::Flowsheet fs = plant::Flowsheet::load(test::write_temp("sintertwin_reuse_off", "f.yaml", y));
    fs.solve_steady();
  }
  ASSERT_EQ(off->reports.size(), 2u);
  EXPECT_FALSE(off->reports[1].from_cache);
}
