// Material calibration from impact tests (issue 5): the constrained piecewise fit, the least-squares
// solver, the tester CSV with located errors, the evaluation of chapter 6, the sorter conversion of
// Table 6.6, and the recovery of the parameters that generated a synthetic series.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "calibration/calibrate.hpp"
#include "calibration/generator.hpp"
#include "core/config.hpp"
#include "plant/forecast.hpp"
#include "test_util.hpp"

using namespace st;
using namespace st::calibration;

namespace {

// ---------------------------------------------------------------- piecewise-linear simplex fit

double objective(const PiecewiseFit& f, const std::vector<double>& e, const Eigen::MatrixXd& y, const Eigen::MatrixXd& v) {
  PiecewiseFit g = f;
  g.values = v;
  double s = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) s += (g.at(e[i]) - y.row(static_cast<Eigen::Index>(i)).transpose()).squaredNorm();
  return s;
}

TEST(PiecewiseSimplexFit, NonNegativeSumsToOneEverywhereAndIsOptimal) {
  // noisy data whose unconstrained fit would go negative: a class that vanishes at high energy
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.08);
  std::vector<double> e;
  Eigen::MatrixXd y(300, 4);
  for (int i = 0; i < 300; ++i) {
    const double E = 100.0 * i / 299.0;
    e.push_back(E);
    const double own = std::max(0.0, 1.0 - E / 30.0), mid = 0.5 * (1.0 - own), fines = 1.0 - own - mid;
    y.row(i) << own + noise(rng), mid + noise(rng), 0.3 * fines + noise(rng), 0.7 * fines + noise(rng);
  }
  const std::vector<double> knots = {0.0, 14.0, 49.0, 100.0};
  Eigen::VectorXd pin = Eigen::VectorXd::Zero(4);
  pin(0) = 1.0;
  const PiecewiseFit f = piecewise_linear_simplex_fit(knots, e, y, {{0, pin}});
  for (int k = 0; k <= 400; ++k) {
    const Eigen::VectorXd p = f.at(-10.0 + 130.0 * k / 400.0);
    EXPECT_NEAR(p.sum(), 1.0, 1e-12);
    EXPECT_GE(p.minCoeff(), 0.0);
  }
  EXPECT_NEAR(f.values(0, 0), 1.0, 0.0);  // pinned row
  EXPECT_EQ(f.values.row(0).sum(), 1.0);
  // at least one bound is active (own class at the last knots), yet no feasible point is better
  EXPECT_LT(f.values.col(0).tail(2).minCoeff(), 1e-12);
  const double best = objective(f, e, y, f.values);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::MatrixXd v(4, 4);
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) v(j, k) = u(rng);
      v.row(j) /= v.row(j).sum();
    }
    v.row(0) = pin.transpose();
    for (double t : {1e-3, 1e-2, 0.1}) EXPECT_GE(objective(f, e, y, f.values + t * (v - f.values)), best - 1e-12);
  }
}

TEST(PiecewiseSimplexFit, RecoversExactPiecewiseData) {
  const std::vector<double> knots = {0.0, 10.0, 40.0};
  Eigen::MatrixXd truth(3, 3);
  truth << 0.9, 0.1, 0.0, 0.5, 0.3, 0.2, 0.2, 0.3, 0.5;
  PiecewiseFit t{knots, truth, 0.0, 0};
  std::vector<double> e;
  Eigen::MatrixXd y(41, 3);
  for (int i = 0; i <= 40; ++i) {
    e.push_back(i * 1.0);
    y.row(i) = t.at(i).transpose();
  }
  const PiecewiseFit f = piecewise_linear_simplex_fit(knots, e, y);
  EXPECT_LT((f.values - truth).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(f.rss, 1e-18);
}

// ---------------------------------------------------------------- least squares

TEST(LeastSquares, RecoversLogisticOnExactData) {
  std::vector<double> x, y;
  for (int i = 1; i <= 30; ++i) {
    x.push_back(0.05 * i * i);
    y.push_back(logistic_curve(x.back(), 0.0, 0.45, 2.5, 1.3));
  }
  auto r = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd out(30);
    for (int i = 0; i < 30; ++i) out(i) = logistic_curve(x[i], 0.0, p(0), p(1), p(2)) - y[i];
    return out;
  };
  Eigen::VectorXd start(3), lo(3), hi(3);
  start << 0.9, 10.0, 0.6;
  lo << 0.0, 1e-6, 0.05;
  hi << 1.0, 1e6, 10.0;
  const LeastSquaresResult f = least_squares(r, {start}, lo, hi);
  EXPECT_NEAR(f.params(0), 0.45, 1e-6);
  EXPECT_NEAR(f.params(1), 2.5, 1e-5);
  EXPECT_NEAR(f.params(2), 1.3, 1e-6);
  EXPECT_TRUE(f.converged);
}

TEST(LeastSquares, StandardErrorsEqualLinearRegression) {
  // straight line: SE(slope) = s / sqrt(Sxx), SE(intercept) = s sqrt(1/n + xbar^2/Sxx)
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  const int n = 40;
  std::vector<double> x, y;
  for (int i = 0; i < n; ++i) {
    x.push_back(i * 0.25);
    y.push_back(1.5 + 0.8 * x.back() + noise(rng));
  }
  auto r = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd out(n);
    for (int i = 0; i < n; ++i) out(i) = p(0) + p(1) * x[static_cast<std::size_t>(i)] - y[static_cast<std::size_t>(i)];
    return out;
  };
  const LeastSquaresResult f = least_squares(r, {Eigen::Vector2d(0.0, 0.0)}, Eigen::Vector2d(-1e3, -1e3), Eigen::Vector2d(1e3, 1e3));
  double xbar = 0.0;
  for (double v : x) xbar += v / n;
  double sxx = 0.0;
  for (double v : x) sxx += (v - xbar) * (v - xbar);
  const double s = std::sqrt(f.rss / (n - 2));
  EXPECT_NEAR(f.std_errors(1), s / std::sqrt(sxx), 1e-6 * s);
  EXPECT_NEAR(f.std_errors(0), s * std::sqrt(1.0 / n + xbar * xbar / sxx), 1e-6 * s);
}

// ---------------------------------------------------------------- CSV and evaluation

const char* const header = "shot,fraction,m0 [g],v [m/s],m1,m2,m3,m4,m5,m6,m7\n";

TEST(ImpactCsv, ReadsUnitsCommentsAndFractions) {
  const std::string text = std::string("# tester export\n") + "shot,fraction,pressure [kPa],m0 [kg],v,m1,m2,m3,m4,m5,m6,m7\n" +
                           "a,25-40 mm,200,0.0364,10,0.001,0,0,0.0014,0.034,0,0\n" + "b,>50,200,0.3,10,0,0,0,0,0,0,0.3\n";
  const ImpactSeries s = parse_impact_csv(text, "t.csv", SorterBoxes::standard());
  ASSERT_EQ(s.shots.size(), 2u);
  EXPECT_EQ(s.shots[0].id, "a");
  EXPECT_EQ(s.shots[0].fraction, 4u);
  EXPECT_DOUBLE_EQ(s.shots[0].m0, 0.0364);
  EXPECT_DOUBLE_EQ(s.shots[0].m[0], 1e-6);  // bare number in the default unit g
  EXPECT_DOUBLE_EQ(*s.shots[0].pressure, 2e5);
  EXPECT_EQ(s.shots[1].fraction, 6u);
  EXPECT_EQ(s.shots[0].row, 3u);
}

struct BadCsv {
  std::string name, body, where, what;
};
void PrintTo(const BadCsv& c, std::ostream* os) { *os << c.name; }
class ImpactCsvErrors : public ::testing::TestWithParam<BadCsv> {};

TEST_P(ImpactCsvErrors, AreLocatedAndWriteNothing) {
  const BadCsv& c = GetParam();
  const std::string path = test::write_temp("st_calibration", c.name + ".csv", c.body);
  const std::string out = (std::filesystem::temp_directory_path() / "st_calibration" / (c.name + "_material.yaml")).string();
  std::filesystem::remove(out);
  try {
    const ImpactSeries s = read_impact_csv(path, SorterBoxes::standard());
    FAIL() << "no error for " << c.name;
  } catch (const core::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path + ":" + c.where), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.what), std::string::npos) << msg;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

// a spreadsheet's UTF-8 byte-order mark before the header is read as nothing
TEST(ImpactCsv, ByteOrderMarkIsAccepted) {
  const std::string body = "shot,fraction,m0,v,m1,m2,m3,m4,m5,m6,m7\n1,25-40,36.4,10,1,0,0,0,35.4,0,0\n";
  const ImpactSeries plain = parse_impact_csv(body, "plain.csv", SorterBoxes::standard());
  const ImpactSeries bom = parse_impact_csv("\xEF\xBB\xBF" + body, "bom.csv", SorterBoxes::standard());
  ASSERT_EQ(bom.shots.size(), 1u);
  EXPECT_EQ(bom.shots[0].m0, plain.shots[0].m0);
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, ImpactCsvErrors,
    ::testing::Values(
        BadCsv{"missing_column", "shot,fraction,m0,v,m1,m2,m3,m4,m5,m6\n1,25-40,36,10,1,0,0,0,35,0\n", "1:1:", "m7"},
        BadCsv{"text_in_number", std::string(header) + "1,25-40,36.4,ten,1,0,0,0,35,0,0\n", "2:14:", "'ten'"},
        BadCsv{"negative_mass", std::string(header) + "1,25-40,36.4,10,1,0,0,-2,35,0,0\n", "2:23:", "non-negative"},
        BadCsv{"fragment_heavier", std::string(header) + "1,25-40,36.4,10,1,0,0,0,350,0,0\n", "2:25:", "at most m0"},
        BadCsv{"unknown_fraction", std::string(header) + "1,20-40,36.4,10,1,0,0,0,35,0,0\n", "2:3:", "sorter boxes"},
        BadCsv{"unknown_column", "shot,fraction,m0,v,m1,m2,m3,m4,m5,m6,m7,mass\n", "1:41:", "closest"},
        BadCsv{"short_row", std::string(header) + "1,25-40,36.4,10,1,0,0\n", "2:", "fields"},
        BadCsv{"long_row", std::string(header) + "1,25-40,36.4,10,1,0,0,0,35,0,0,7\n", "2:32:", "11 fields as in the header"},
        BadCsv{"bad_unit", "shot,fraction,m0 [stone],v,m1,m2,m3,m4,m5,m6,m7\n", "1:15:", "stone"}),
    [](const auto& info) { return info.param.name; });

ImpactSeries hand_series() {
  // 25-40 mm (box 4), 1D sorter; one level at 10 m/s (E = 50 J/kg)
  const std::string text = std::string(header) +
                           "1,25-40,40,10,1.0,0,0,4,35,0,0\n"    // fines 1 (2.5 %), kept 39 -> not broken
                           "2,25-40,40,10,3.0,0,8,14,14,0,0\n"   // fines 4 (eq. 6.4: 40 - 36), kept 28 -> broken
                           "3,25-40,40,10,1.0,0,0,0,30,0,0\n";   // sum 31: invalid
  return parse_impact_csv(text, "hand.csv", SorterBoxes::standard());
}

TEST(Evaluation, ValidityFinesBreakageAndTn) {
  EvaluationOptions o;
  o.min_shots = 2;
  const Evaluation ev = evaluate(hand_series(), SorterBoxes::standard(), o, SorterConversion::table_6_6(SorterBoxes::standard()));
  ASSERT_EQ(ev.shots.size(), 3u);
  EXPECT_TRUE(ev.shots[0].valid);
  EXPECT_TRUE(ev.shots[1].valid);
  EXPECT_FALSE(ev.shots[2].valid);
  EXPECT_DOUBLE_EQ(ev.shots[0].e_cs, 50.0);
  EXPECT_NEAR(ev.shots[1].fines, 4e-3, 1e-15);  // m0 - sum(m2..m7), not m1
  EXPECT_NEAR(ev.shots[1].lost_fines, 0.025, 1e-12);
  EXPECT_FALSE(ev.shots[0].broken);
  EXPECT_TRUE(ev.shots[1].broken);
  ASSERT_EQ(ev.levels.size(), 1u);
  const Level& l = ev.levels[0];
  EXPECT_EQ(l.shots.size(), 2u);
  EXPECT_EQ(l.n_invalid, 1u);
  EXPECT_DOUBLE_EQ(l.p_broken, 0.5);
  EXPECT_NEAR(l.rel_fines_mean, 0.5 * (0.025 + 0.1), 1e-12);
  EXPECT_NEAR(l.psd_mean.sum(), 1.0, 1e-12);
  // t_n at the meshes 6.3, 10, 16, 25 mm: n = 40/6.3 ... 1.6 (Table 6.7)
  ASSERT_EQ(l.tn_n.size(), 4u);
  EXPECT_NEAR(l.tn_n[0], 40.0 / 6.3, 1e-12);
  EXPECT_NEAR(l.tn_n[3], 1.6, 1e-12);
  EXPECT_NEAR(l.tn_mean[0], l.rel_fines_mean, 1e-12);
  EXPECT_NEAR(l.tn_mean[3], 0.5 * (0.125 + 0.65), 1e-12);  // passing 25 mm: shot 1 5/40, shot 2 26/40
}

TEST(Evaluation, TwoDimensionalSortingCountsOnlyTheOwnClass) {
  EvaluationOptions o;
  o.min_shots = 1;
  o.sorting = Sorting::two_d;
  const Evaluation ev = evaluate(hand_series(), SorterBoxes::standard(), o, SorterConversion::table_6_6(SorterBoxes::standard()));
  EXPECT_TRUE(ev.shots[0].broken);  // 35/40 = 87.5 % kept in 25-40 mm: broken by the 2D rule (1D: 39/40 kept)
}

TEST(Evaluation, LevelsByPressureOrVelocityGap) {
  std::string by_v = header, by_p = "shot,fraction,pressure,m0,v,m1,m2,m3,m4,m5,m6,m7\n";
  for (int i = 0; i < 30; ++i) {
    const double v = (i < 10 ? 5.0 : i < 20 ? 8.0 : 8.4) + 0.01 * i;
    by_v += fmt::format("{},16-25,10,{},0,0,0,10,0,0,0\n", i, v);
    by_p += fmt::format("{},16-25,{},10,{},0,0,0,10,0,0,0\n", i, i < 10 ? 1 : i < 20 ? 2 : 3, v);
  }
  EvaluationOptions o;
  o.min_shots = 5;
  const auto conv = SorterConversion::table_6_6(SorterBoxes::standard());
  const Evaluation ev = evaluate(parse_impact_csv(by_v, "v.csv", SorterBoxes::standard()), SorterBoxes::standard(), o, conv);
  EXPECT_EQ(ev.levels.size(), 2u);  // 8.x and 8.4x are closer than the 0.5 m/s gap
  const Evaluation ep = evaluate(parse_impact_csv(by_p, "p.csv", SorterBoxes::standard()), SorterBoxes::standard(), o, conv);
  ASSERT_EQ(ep.levels.size(), 3u);
  for (const auto& l : ep.levels) EXPECT_EQ(l.shots.size(), 10u);
  o.min_shots = 11;
  EXPECT_THROW(evaluate(parse_impact_csv(by_p, "p.csv", SorterBoxes::standard()), SorterBoxes::standard(), o, conv),
               std::invalid_argument);
}

TEST(SorterConversion, Table66AndExactInverse) {
  const SorterBoxes b = SorterBoxes::standard();
  const SorterConversion c = SorterConversion::table_6_6(b);
  Eigen::VectorXd sieve = Eigen::VectorXd::Zero(7);
  sieve(2) = 1.0;  // 10-16 mm by the sieve
  Eigen::VectorXd sorter = c.to_sorter(sieve);
  EXPECT_NEAR(sorter(1), 0.631, 1e-15);  // Table 6.6: 63.1 % into 6.3-10 mm
  EXPECT_NEAR(sorter(2), 0.369, 1e-15);
  sieve << 0.05, 0.1, 0.15, 0.2, 0.3, 0.15, 0.05;
  sorter = c.to_sorter(sieve);
  EXPECT_NEAR(sorter.sum(), 1.0, 1e-15);
  EXPECT_LT((c.to_sieve(sorter) - sieve).cwiseAbs().maxCoeff(), 1e-15);
  // a consistent PSD: the nonnegative inverse is the exact one
  EXPECT_LT((c.to_sieve_nonnegative(sorter) - sieve).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(SorterConversion, NonnegativeInverseNeverGivesANegativeShareAndConservesMass) {
  // examples/impact_breakage at 5 m/s (fine to coarse, kg): 92 % 25-40 mm, 8 % 16-25 mm by the sorter;
  // the exact inverse puts -6.15 % into 16-25 mm (it needs 1D mass in the class below to come from)
  const SorterBoxes b(std::vector<double>{6.3e-3, 10e-3, 16e-3, 25e-3, 40e-3});
  const SorterConversion c = SorterConversion::table_6_6(b);
  Eigen::VectorXd sorter(5);  // boxes < 6.3, 6.3-10, 10-16, 16-25, 25-40 mm
  sorter << 0.0, 0.0, 0.0, 0.08, 0.92;
  EXPECT_LT(c.to_sieve(sorter).minCoeff(), -0.05);
  const Eigen::VectorXd x = c.to_sieve_nonnegative(sorter);
  EXPECT_GE(x.minCoeff(), 0.0);
  EXPECT_NEAR(x.sum(), sorter.sum(), 1e-15);
  // the least-squares optimum among nonnegative sieve PSDs (before the scaling, which is 1 + O(residual)):
  // no nonnegative perturbation along any coordinate lowers the residual
  const Eigen::MatrixXd a = c.matrix(5);
  const double r0 = (a * x - sorter).squaredNorm();
  for (Eigen::Index j = 0; j < 5; ++j)
    for (const double d : {1e-3, -1e-3})
      if (x(j) + d >= 0.0) {
        Eigen::VectorXd y = x;
        y(j) += d;
        y *= sorter.sum() / y.sum();
        EXPECT_GE((a * y - sorter).squaredNorm(), r0 - 1e-12) << j << " " << d;
      }
  // random sorter PSDs: never negative, mass to round-off
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    Eigen::VectorXd s(5);
    for (Eigen::Index j = 0; j < 5; ++j) s(j) = u(rng) < 0.3 ? 0.0 : u(rng);
    const Eigen::VectorXd y = c.to_sieve_nonnegative(s);
    EXPECT_GE(y.minCoeff(), 0.0) << k;
    EXPECT_NEAR(y.sum(), s.sum(), 1e-14) << k;
  }
}

// ---------------------------------------------------------------- replacement table

TEST(ReplacementTable, InterpolatesAndRejectsLocated) {
  const std::string ok =
      "- fraction: [25 mm, 40 mm]\n  classes: [40 mm, 25 mm, 6.3 mm]\n  energy: [0, 14, 49]\n"
      "  probability:\n    - [1, 0, 0]\n    - [0.5, 0.3, 0.2]\n    - [0.1, 0.5, 0.4]\n";
  const auto t = pbm::ReplacementTable::from_node(core::load_yaml_string(ok, "r.yaml").at(0));
  EXPECT_NEAR(t.at(7.0)(0), 0.75, 1e-15);
  EXPECT_NEAR(t.at(100.0)(2), 0.4, 1e-15);
  EXPECT_NEAR(t.at(31.5).sum(), 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(t.class_lower(2), 0.0);
  const std::string bad = ok.substr(0, ok.find("    - [0.5")) + "    - [0.5, 0.3, 0.3]\n    - [0.1, 0.5, 0.4]\n";
  try {
    pbm::ReplacementTable::from_node(core::load_yaml_string(bad, "r.yaml").at(0));
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("r.yaml:6:7"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("summing to 1"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- the fit against a known truth

// A material whose fines curve turns within the tested energies, so that all of eq. 6.6 is identifiable.
const char* const truth_yaml =
    "name: truth\n"
    "breakage_threshold: {passing_size: [10 mm, 16 mm, 25 mm, 40 mm], min_energy: [16.7 J/kg, 5.36 J/kg, 1.64 J/kg, 0.59 J/kg]}\n"
    "surfaces: {steel: 1.0}\n"
    "breakage_function: {model: logistic_fines, final_fines: 0.35, turning_point: 0.25 J/kg/mm2, power: 1.3,\n"
    "  progeny_exponent: 1.4, probability: {model: weibull, characteristic_energy: 40 J/kg, shape: 1.5,\n"
    "  reference_size: 40 mm, size_exponent: 0.8}}\n";

GeneratorSpec spec(std::uint32_t seed, std::size_t shots, const std::string& sorting, double invalid = 0.03) {
  const std::string y = fmt::format(
      "name: synthetic\nseed: {}\nmaterial: unused.yaml\nsorting: {}\nshots_per_level: {}\n"
      "fractions:\n"
      "  - {{fraction: 10-16 mm, mean_mass: 2.9 g, velocities: [6, 8, 10, 12, 14, 17, 20, 24, 28]}}\n"
      "  - {{fraction: 16-25 mm, mean_mass: 10.4 g, velocities: [4, 6, 8, 10, 12, 14, 17, 20, 24]}}\n"
      "  - {{fraction: 25-40 mm, mean_mass: 36.4 g, velocities: [3, 4, 6, 8, 10, 12, 14, 17, 20]}}\n"
      "scatter: {{invalid_share: {}}}\n",
      seed, sorting, shots, invalid);
  return GeneratorSpec::from_node(core::load_yaml_string(y, "spec.yaml"));
}

Calibration fit(const ImpactSeries& s, Sorting sorting, bool to_sieve) {
  const pbm::Material truth = pbm::Material::from_node(core::load_yaml_string(truth_yaml, "truth.yaml"));
  CalibrationOptions o;
  o.evaluation.sorting = sorting;
  o.evaluation.to_sieve = to_sieve;
  o.evaluation.min_shots = 50;
  return calibrate(s, SorterBoxes::standard(), o, SorterConversion::table_6_6(SorterBoxes::standard()), truth);
}

struct Recovery {
  std::string name;
  std::string sorting;
  bool to_sieve;
  std::uint32_t seed;
};
void PrintTo(const Recovery& r, std::ostream* os) { *os << r.name; }
class FitRecovers : public ::testing::TestWithParam<Recovery> {};

TEST_P(FitRecovers, TheGeneratingParameters) {
  const Recovery& r = GetParam();
  const pbm::Material truth = pbm::Material::from_node(core::load_yaml_string(truth_yaml, "truth.yaml"));
  const GeneratedSeries g = generate_impact_tests(spec(r.seed, 150, r.sorting), truth);
  EXPECT_EQ(g.clamped, 0u);
  const Calibration c = fit(g.series, r.sorting == "1d" ? Sorting::one_d : Sorting::two_d, r.to_sieve);
  // Tolerances: about three standard deviations of the estimates over 16 seeds of this design
  // (27 levels of 150 valid shots; spread measured with generate-impact-tests + fit-material, seeds 1-8,
  // 1d and 2d: E_inf 0.326-0.391, E_t 0.208-0.311, p 1.14-1.48, E_c 37.9-42.9, m 1.41-1.76, s 0.70-0.95,
  // q 1.35-1.42).
  EXPECT_NEAR(c.general.value("E_inf"), 0.35, 0.35 * 0.15);
  EXPECT_NEAR(c.general.value("E_t"), 0.25, 0.25 * 0.30);
  EXPECT_NEAR(c.general.value("p"), 1.3, 1.3 * 0.20);
  EXPECT_NEAR(c.weibull.value("E_c,ref"), 40.0, 40.0 * 0.12);
  EXPECT_NEAR(c.weibull.value("m"), 1.5, 0.27);
  EXPECT_NEAR(c.weibull.value("s"), 0.8, 0.2);
  if (r.sorting == "2d" || r.to_sieve) {
    EXPECT_NEAR(c.progeny.value("q"), 1.4, 0.08);
  }
  // the fit is not a lucky one: a wrong truth is far outside (guards against tolerances that accept anything)
  EXPECT_GT(std::abs(c.weibull.value("E_c,ref") - 60.0), 10.0);
  EXPECT_GT(c.general.r2, 0.95);
  // every replacement table is a probability distribution at every energy
  for (const auto& f : c.fractions)
    for (double e = 0.0; e <= 500.0; e += 2.5) {
      const Eigen::VectorXd p = f.replacement.at(e);
      EXPECT_NEAR(p.sum(), 1.0, 1e-12);
      EXPECT_GE(p.minCoeff(), 0.0);
    }
}

INSTANTIATE_TEST_SUITE_P(Series, FitRecovers,
                         ::testing::Values(Recovery{"sieve", "2d", false, 11}, Recovery{"sorter_to_sieve", "1d", true, 12},
                                           Recovery{"sorter", "1d", false, 13}),
                         [](const auto& info) { return info.param.name; });

TEST(FitMaterial, InvalidShotsAreExcluded) {
  const pbm::Material truth = pbm::Material::from_node(core::load_yaml_string(truth_yaml, "truth.yaml"));
  const GeneratedSeries g = generate_impact_tests(spec(21, 60, "2d", 0.2), truth);
  const Calibration all = fit(g.series, Sorting::two_d, false);
  EXPECT_GE(all.evaluation.n_invalid, g.made_invalid);
  for (const auto& l : all.evaluation.levels)
    for (std::size_t i : l.shots) EXPECT_TRUE(all.evaluation.shots[i].valid);
  ImpactSeries valid_only = g.series;
  valid_only.shots.clear();
  for (std::size_t i = 0; i < g.series.shots.size(); ++i)
    if (all.evaluation.shots[i].valid) valid_only.shots.push_back(g.series.shots[i]);
  const Calibration v = fit(valid_only, Sorting::two_d, false);
  EXPECT_EQ(v.evaluation.n_invalid, 0u);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(v.general.values[k], all.general.values[k]);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(v.weibull.values[k], all.weibull.values[k]);
}

TEST(FitMaterial, GeneratorIsDeterministic) {
  const pbm::Material truth = pbm::Material::from_node(core::load_yaml_string(truth_yaml, "truth.yaml"));
  const GeneratedSeries a = generate_impact_tests(spec(5, 20, "1d"), truth), b = generate_impact_tests(spec(5, 20, "1d"), truth),
                        c = generate_impact_tests(spec(6, 20, "1d"), truth);
  ASSERT_EQ(a.series.shots.size(), b.series.shots.size());
  for (std::size_t i = 0; i < a.series.shots.size(); ++i) {
    EXPECT_EQ(a.series.shots[i].v, b.series.shots[i].v);
    EXPECT_EQ(a.series.shots[i].m, b.series.shots[i].m);
  }
  EXPECT_NE(a.series.shots[0].v, c.series.shots[0].v);
}

TEST(FitMaterial, WrittenFileLoadsAndReproducesTheFit) {
  const pbm::Material truth = pbm::Material::from_node(core::load_yaml_string(truth_yaml, "truth.yaml"));
  const GeneratedSeries g = generate_impact_tests(spec(31, 60, "1d"), truth);
  const std::string csv = test::write_temp("st_calibration", "series.csv", "");
  write_impact_csv(csv, g.series, SorterBoxes::standard(), "test series");
  const ImpactSeries back = read_impact_csv(csv, SorterBoxes::standard());
  ASSERT_EQ(back.shots.size(), g.series.shots.size());
  const Calibration c = fit(back, Sorting::one_d, true);
  const std::string dir = (std::filesystem::temp_directory_path() / "st_calibration").string();
  const std::string mat = dir + "/fitted.yaml", html = dir + "/fitted.html", lv = dir + "/fitted_levels.csv";
  write_calibration(c, core::load_yaml_string(truth_yaml, "truth.yaml"), mat, html, lv);
  const pbm::Material m = pbm::Material::load(mat);
  ASSERT_EQ(m.replacement_tables().size(), 3u);
  const pbm::ReplacementTable* t = m.replacement_table(0.040);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->n_classes(), 5u);
  for (Eigen::Index r = 0; r < t->probability().rows(); ++r) EXPECT_NEAR(t->probability().row(r).sum(), 1.0, 1e-12);
  // the material's breakage function is the fitted general curve
  const pbm::SizeClasses sc = pbm::SizeClasses::standard();
  for (double e : {10.0, 50.0, 150.0}) {
    const std::size_t j = 2;  // 25-40 mm in the standard grid (coarsest first)
    const double x = sc.passing_size(j), emin = m.breakage_threshold(x);
    const double expected = logistic_curve(std::max(0.0, e - emin) / (x * x * 1e6), c.general.values[0], c.general.values[1],
                                           c.general.values[2], c.general.values[3]);
    EXPECT_NEAR(m.breakage_function().relative_fines(sc, j, e, emin), expected, 1e-8);
  }
  EXPECT_GT(std::filesystem::file_size(html), 10000u);
  EXPECT_TRUE(std::filesystem::exists(lv));
}

TEST(FitMaterial, FittedMaterialRunsTheDefaultFlowsheet) {
  // the shipped synthetic series, fitted, replaces sinter A in the default plant
  const std::string csv = test::source_path("configs/impact_tests/sinter_A_synthetic.csv");
  CalibrationOptions o;
  o.evaluation.to_sieve = true;
  const core::ConfigNode base = core::load_yaml_file(test::source_path("configs/materials/sinter_A.yaml"));
  const Calibration c = calibrate(read_impact_csv(csv, SorterBoxes::standard()), SorterBoxes::standard(), o,
                                  SorterConversion::table_6_6(SorterBoxes::standard()), pbm::Material::from_node(base));
  const std::string dir = (std::filesystem::temp_directory_path() / "st_calibration" / "plant").string();
  std::filesystem::create_directories(dir);
  write_calibration(c, base, dir + "/fitted.yaml", "", "");
  std::string text = test::analytic_default_text();
  const std::string from = "sinter_A: ../materials/sinter_A.yaml";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "sinter_A: fitted.yaml");
  std::ofstream(dir + "/plant.yaml") << text;
  plant::Flowsheet fs = plant::Flowsheet::load(dir + "/plant.yaml");
  const plant::SteadyState st = fs.solve_steady();
  const plant::Forecast f = plant::make_forecast(fs, st);
  EXPECT_GT(f.return_fines, 0.0);
  EXPECT_LT(std::abs(f.mass_balance_error), 1e-9);
}

}  // namespace
