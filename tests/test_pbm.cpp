// Population balance: size classes, breakage matrices, breakage functions against their equations,
// streams with attribution, and CVODE degradation against the analytic solution.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "pbm/breakage_function.hpp"
#include "pbm/degradation.hpp"
#include "pbm/special.hpp"
#include "pbm/stream.hpp"
#include "test_util.hpp"

using namespace st;
using pbm::BreakageMatrix;
using pbm::SizeClasses;

TEST(SizeClasses, StandardGrid) {
  const SizeClasses c = SizeClasses::standard();
  ASSERT_EQ(c.size(), 7u);
  EXPECT_EQ(c.label(0), "50-100 mm");
  EXPECT_EQ(c.label(6), "<6.3 mm");
  EXPECT_EQ(c.first_fines(), 6u);
  EXPECT_EQ(c.n_fines(), 1u);
  EXPECT_DOUBLE_EQ(c.passing_size(4), 0.016);
  EXPECT_THROW(SizeClasses({0.0, 0.005, 0.01}, 0.006), std::invalid_argument);  // cut not an edge
  const SizeClasses five({0.0, 0.002, 0.005, 0.0063, 0.01, 0.016, 0.025, 0.04}, 0.005);
  EXPECT_EQ(five.n_fines(), 2u);
  EXPECT_EQ(five.label(five.first_fines()), "2-5 mm");
}

TEST(SizeClasses, OneClassingRuleForFlowsheetLibraryAndSensors) {
  const SizeClasses c = SizeClasses::standard();
  EXPECT_EQ(c.index_of(0.080), 0u);
  EXPECT_EQ(c.index_of(0.100), 0u);            // on the top edge: still the coarsest class
  EXPECT_EQ(c.index_of(0.1001), c.size());     // oversize
  EXPECT_EQ(c.index_of(0.040), 2u);            // an edge belongs to the class below it: 25-40 mm
  EXPECT_EQ(c.index_of(0.040 * (1 + 1e-12)), 2u);
  EXPECT_EQ(c.index_of(0.0401), 1u);
  EXPECT_EQ(c.index_of(0.001), 6u);
  EXPECT_EQ(c.index_of(0.0), 6u);
  // the DEM's breakage setup lists upper edges coarsest first: the same grid
  const SizeClasses d = SizeClasses::from_uppers({0.1, 0.05, 0.04, 0.025, 0.016, 0.01, 0.0063});
  EXPECT_TRUE(d == c);
  EXPECT_EQ(d.uppers(), c.uppers());
  EXPECT_THROW(SizeClasses::from_uppers({0.05}), std::invalid_argument);
  EXPECT_THROW(SizeClasses::from_uppers({0.04, 0.05}), std::invalid_argument);
  EXPECT_THROW(SizeClasses::from_uppers({0.05, 0.04}, 0.03), std::invalid_argument);  // cut not an inner edge
  // a PSD sensor's ascending edges follow the rule of index_of
  const std::vector<double> asc{0.0063, 0.01, 0.016, 0.025, 0.04, 0.05, 0.1};
  for (double x : {0.0, 0.003, 0.0063, 0.0064, 0.02, 0.04, 0.045, 0.1, 0.2})
    EXPECT_EQ(pbm::ascending_class_index(asc, x), x > 0.1 ? asc.size() : c.size() - 1 - c.index_of(x)) << x;
}

TEST(SpecialFunctions, IncompleteBeta) {
  EXPECT_NEAR(pbm::incomplete_beta(0.5, 2.0, 3.0), 0.6875, 1e-13);
  for (double x : {0.01, 0.2, 0.7, 0.99})
    for (double b : {0.25, 1.0, 3.5}) EXPECT_NEAR(pbm::incomplete_beta(x, 1.0, b), 1.0 - std::pow(1.0 - x, b), 1e-12);
  EXPECT_NEAR(pbm::incomplete_beta(0.3, 4.0, 4.0) + pbm::incomplete_beta(0.7, 4.0, 4.0), 1.0, 1e-13);
}

// ----- breakage matrices over materials, energies and surfaces --------------------------------------------
class ImpactMatrix : public ::testing::TestWithParam<std::tuple<std::string, double, std::string>> {};

TEST_P(ImpactMatrix, LowerTriangularColumnsSumToOne) {
  const auto& [file, e, surface] = GetParam();
  const pbm::Material m = pbm::Material::load(test::source_path("configs/materials/" + file));
  for (const SizeClasses& c : {SizeClasses::standard(), SizeClasses({0, 0.002, 0.005, 0.0063, 0.01, 0.016, 0.025, 0.04, 0.05, 0.1}, 0.005)}) {
    const BreakageMatrix b = m.impact_matrix(c, e, m.surface_factor(surface), 298.15);
    EXPECT_LT(b.max_column_error(), 1e-15);
    EXPECT_TRUE(pbm::check_breakage_matrix(b.matrix(), 0.0).empty()) << pbm::check_breakage_matrix(b.matrix(), 0.0);
    for (std::size_t j = 0; j < c.size(); ++j) {
      if (c.is_fines(j)) {
        EXPECT_DOUBLE_EQ(b(j, j), 1.0);
      } else if (e > m.breakage_threshold(c.passing_size(j))) {
        EXPECT_LT(b(j, j), 1.0) << "class " << j << " at " << e << " J/kg";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Materials, ImpactMatrix,
                         ::testing::Combine(::testing::Values("sinter_A.yaml", "sinter_B.yaml", "sinter_C.yaml"),
                                            ::testing::Values(0.0, 5.0, 20.0, 50.0, 112.5, 1000.0),
                                            ::testing::Values("steel", "sinter_bed", "conveyor_belt")));

TEST(BreakageMatrix, ComposePowerAndScale) {
  const pbm::Material m = test::material();
  const SizeClasses c = SizeClasses::standard();
  const BreakageMatrix a = m.impact_matrix(c, 30.0, 1.0, 298.15);
  const BreakageMatrix b = m.impact_matrix(c, 10.0, 1.0, 298.15);
  const Eigen::MatrixXd ab = b.matrix() * a.matrix();
  EXPECT_LT((b.after(a).matrix() - ab).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((a.power(3).matrix() - a.matrix() * a.matrix() * a.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(a.power(3).max_column_error(), 1e-15);
  // eq. 2.31: unbroken mass after N events = (1 - K_V)^N
  for (int n : {1, 2, 5}) EXPECT_NEAR(a.power(n)(2, 2), std::pow(a(2, 2), n), 1e-14);
  EXPECT_LT((a.scaled(0.0).matrix() - Eigen::MatrixXd::Identity(7, 7)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((a.scaled(1.0).matrix() - a.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  // a sinter bed degrades 66 % less than steel (section 2.4.3): every off-diagonal entry times 0.34
  const BreakageMatrix bed = m.impact_matrix(c, 30.0, m.surface_factor("sinter_bed"), 298.15);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(1.0 - bed(j, j), 0.34 * (1.0 - a(j, j)), 1e-14);
  EXPECT_THROW(BreakageMatrix(Eigen::MatrixXd::Constant(2, 2, 0.5)), std::invalid_argument);  // above the diagonal
}

TEST(BreakageFunction, LogisticFinesFollowsEquation66) {
  const pbm::Material m = test::material();
  const SizeClasses c = SizeClasses::standard();
  for (std::size_t j : {2u, 3u, 4u})
    for (double e : {5.0, 25.0, 80.0}) {
      const double x = c.passing_size(j), emin = m.breakage_threshold(x);
      const double scaled = (e - emin) / (x * x);
      const double expected = pbm::logistic_fines(scaled, 0.0, 0.6, 3e6, 1.0);
      const Eigen::VectorXd col = m.breakage_function().column(c, j, e, emin);
      EXPECT_NEAR(col(6), expected, 1e-15) << "class " << j << " at " << e;
      EXPECT_NEAR(col.sum(), 1.0, 1e-15);
    }
  // no breakage at or below the threshold
  const Eigen::VectorXd col = m.breakage_function().column(c, 3, m.breakage_threshold(0.025), m.breakage_threshold(0.025));
  EXPECT_DOUBLE_EQ(col(3), 1.0);
}

TEST(BreakageFunction, TnBetaGivesT10AtOneTenth) {
  const pbm::Material m = test::material(
      "breakage_function: {model: tn_beta, t10_max: 50 %, f_mat: 0.8 kg/J/m, n: [2, 4, 10, 25, 75],"
      " alpha: [1, 1, 1, 1, 1], beta: [3.5, 1.8, 1, 0.45, 0.25]}\n");
  // a 100 mm parent and an edge at 10 mm: passing 10 mm must be t10 itself (n = 10, alpha = beta = 1)
  const SizeClasses c({0.0, 0.0063, 0.01, 0.025, 0.05, 0.1}, 0.0063);
  for (double e : {1.0, 10.0, 60.0}) {
    const double emin = m.breakage_threshold(0.1);
    const double t10 = 0.5 * (1.0 - std::exp(-0.8 * 0.1 * (e - emin)));
    const Eigen::VectorXd col = m.breakage_function().column(c, 0, e, emin);
    EXPECT_NEAR(col(3) + col(4), t10, 1e-12) << e;                                // below 10 mm
    EXPECT_NEAR(col(2) + col(3) + col(4), 1.0 - std::pow(1.0 - t10, 1.8), 1e-12);           // passing 25 mm: n = 4
    EXPECT_NEAR(col(1) + col(2) + col(3) + col(4), 1.0 - std::pow(1.0 - t10, 3.5), 1e-12);  // passing 50 mm: n = 2
    EXPECT_NEAR(col.sum(), 1.0, 1e-15);
    EXPECT_GE(col.minCoeff(), 0.0);
  }
}

struct ProbabilityCase {
  std::string yaml;
  double e, x, emin, expected;
};
class Probability : public ::testing::TestWithParam<ProbabilityCase> {};
TEST_P(Probability, MatchesClosedForm) {
  const auto& c = GetParam();
  const auto p = pbm::probability_models().create(core::load_yaml_string(c.yaml, "p.yaml"), {});
  EXPECT_NEAR(p->probability(c.e, c.x, c.emin), c.expected, 1e-12);
}
INSTANTIATE_TEST_SUITE_P(
    Models, Probability,
    ::testing::Values(
        ProbabilityCase{"{model: weibull, characteristic_energy: 60 J/kg, shape: 1.2, reference_size: 40 mm, size_exponent: 1}",
                        61.0, 0.04, 1.0, 1.0 - std::exp(-1.0)},
        ProbabilityCase{"{model: weibull, characteristic_energy: 60 J/kg, shape: 2, reference_size: 40 mm, size_exponent: 1}",
                        30.0, 0.02, 0.0, 1.0 - std::exp(-std::pow(30.0 / 120.0, 2.0))},
        ProbabilityCase{"{model: weibull}", 0.5, 0.04, 1.0, 0.0},
        ProbabilityCase{"{model: vogel_peukert, f_mat: 0.6}", 50.0, 0.04, 2.0, 1.0 - std::exp(-0.6 * 0.04 * 48.0)},
        ProbabilityCase{"{model: lognormal, e_inf: 20 J/kg, d0: 40 mm, phi: 1, sigma: 1, e_max: 1e15 J/kg}", 40.0, 0.04, 0.0, 0.5},
        ProbabilityCase{"{model: lognormal, e_max: 100 J/kg}", 150.0, 0.04, 0.0, 1.0}));

TEST(Stream, ApplyAndSplitKeepAttribution) {
  const SizeClasses c = SizeClasses::standard();
  const pbm::Material m = test::material();
  Eigen::VectorXd psd(7);
  psd << 0.1, 0.1, 0.2, 0.2, 0.2, 0.1, 0.1;
  pbm::Stream s = pbm::Stream::from_psd(c, 3, 80.0, psd, 0, 900.0);
  s.apply(m.impact_matrix(c, 40.0, 1.0, 298.15), c, 1);
  EXPECT_NEAR(s.total(), 80.0, 1e-12);
  EXPECT_LT(s.attribution_error(c), 1e-12);
  EXPECT_NEAR(s.fines_origin(0, 0), 8.0, 1e-12);  // the source's fines stay the source's
  EXPECT_GT(s.fines_origin(1, 0), 0.0);
  Eigen::VectorXd to_first = Eigen::VectorXd::LinSpaced(7, 0.9, 0.1);
  pbm::Stream rest;
  const pbm::Stream first = s.split(to_first, c, rest);
  EXPECT_LT((first.mass + rest.mass - s.mass).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((first.fines_origin + rest.fines_origin - s.fines_origin).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT(first.attribution_error(c), 1e-12);
}

// ----- continuous degradation against the analytic solution ------------------------------------------------
TEST(Degradation, CvodeMatchesAnalyticFirstOrderLogTrend) {
  // one coarse class decaying into fines: m(t) = m0 (1 + t/t0)^(-S0 t0) without cushioning
  const pbm::Material m = test::material("", "continuous: {rate: 2e-3 1/s, reference_size: 10 mm, size_exponent: 0, log_time: 30 s, cushioning: 0}\n");
  const SizeClasses c({0.0, 0.0063, 0.01}, 0.0063);
  for (double intensity : {1.0, 5.0})
    for (double tau : {10.0, 120.0, 3600.0}) {
      pbm::DegradationKinetics k(c, m, intensity);
      Eigen::VectorXd psd(2);
      psd << 1.0, 0.0;
      pbm::Stream s = pbm::Stream::from_psd(c, 2, 10.0, psd, 0, 298.15);
      pbm::degrade_plug_flow(s, c, k, tau, 1);
      const double s0 = intensity * 2e-3, t0 = 30.0;
      const double expected = 10.0 * std::pow(1.0 + tau / t0, -s0 * t0);
      EXPECT_NEAR(s.mass(0), expected, 1e-7 * 10.0) << intensity << " " << tau;
      EXPECT_NEAR(s.total(), 10.0, 1e-13);
      EXPECT_NEAR(s.fines_origin(1, 0), 10.0 - s.mass(0), 1e-12);
    }
}

TEST(Degradation, CushioningSlowsBreakage) {
  const pbm::Material m = test::material("", "continuous: {rate: 1e-3 1/s, cushioning: 1.33}\n");
  const SizeClasses c = SizeClasses::standard();
  pbm::DegradationKinetics k(c, m, 1.0);
  Eigen::VectorXd clean(7), dusty(7);
  clean << 0.1, 0.2, 0.2, 0.2, 0.2, 0.1, 0.0;
  dusty << 0.07, 0.14, 0.14, 0.14, 0.14, 0.07, 0.3;
  std::vector<double> d1(7), d2(7);
  Eigen::VectorXd a = clean, b = dusty;
  k.rate(a.data(), 0.0, d1.data());
  k.rate(b.data(), 0.0, d2.data());
  // 30 % fines: the rate of every coarse class falls by 1.33 * 0.3 = 40 % (section 2.4.2), per unit mass
  EXPECT_NEAR((d2[2] / b(2)) / (d1[2] / a(2)), 1.0 - 1.33 * 0.3, 1e-12);
  double sum = 0.0;
  for (double v : d1) sum += v;
  EXPECT_NEAR(sum, 0.0, 1e-18);  // rates conserve mass
}

TEST(Degradation, LinearisedOperatorIsExactOnItsOwnTrajectory) {
  // dm/dt = f(t, m) K m with a scalar f: along the trajectory the solution is exp(int f dt K) m0, so
  // the operator built from the exposure reproduces the CVODE result for that feed, cushioning included
  const pbm::Material m = test::material("", "continuous: {rate: 1e-3 1/s, cushioning: 1.33, log_time: 20 s}\n");
  const SizeClasses c = SizeClasses::standard();
  const pbm::DegradationKinetics k(c, m, 3.0);
  Eigen::VectorXd psd(7);
  psd << 0.1, 0.1, 0.2, 0.2, 0.2, 0.1, 0.1;
  pbm::Stream exact = pbm::Stream::from_psd(c, 2, 50.0, psd, 0, 298.15);
  pbm::Stream linear = exact;
  double exposure = 0.0;
  pbm::degrade_plug_flow(exact, c, k, 600.0, 1, &exposure);
  EXPECT_GT(exposure, 0.0);
  EXPECT_LT(exposure, 600.0);  // cushioning and ageing slow the rates down
  const BreakageMatrix op = pbm::plug_flow_operator(k, exposure);
  EXPECT_TRUE(pbm::check_breakage_matrix(op.matrix(), 1e-14).empty());
  linear.apply(op, c, 1);
  EXPECT_LT((linear.mass - exact.mass).cwiseAbs().maxCoeff(), 1e-7 * 50.0);
  EXPECT_NEAR(linear.total(), 50.0, 1e-12);
  EXPECT_LT(linear.attribution_error(c), 1e-12);
}
