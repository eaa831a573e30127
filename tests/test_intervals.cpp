// Matrices estimated from particles and the forecast's intervals: the ratio estimate and its standard
// error (1/sqrt(n), analytic), bootstrap draws (mass conserving, spread = standard error), the flowsheet's
// resampled intervals covering the true value in a seeded Monte-Carlo check, and the writers carrying them.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "pbm/particle_outcomes.hpp"
#include "plant/compare.hpp"
#include "plant/flowsheet.hpp"
#include "plant/forecast.hpp"
#include "plant/transfer.hpp"
#include "test_util.hpp"

using namespace st;

namespace {
// classes 100-50, 50-40, 40-25, 25-16, 16-10, 10-6.3, 6.3-0 mm (the thesis grid) in the toy flowsheet
constexpr std::size_t kClasses = 7, kFines = 6;

/// The toy breakage process: a particle of class j breaks with probability p; a broken one puts a
/// uniform share in [0.1, 0.5] of its mass into fines, the rest stays. True fines fraction p * 0.3.
std::vector<double> toy_particle(std::size_t j, double mass, double p, std::mt19937& rng) {
  std::vector<double> y(kClasses, 0.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng) < p) {
    const double share = 0.1 + 0.4 * u(rng);
    y[kFines] = share * mass;
    y[j] = mass - y[kFines];
  } else {
    y[j] = mass;
  }
  return y;
}

pbm::ParticleOutcomes toy_sample(std::size_t per_class, double p, std::uint32_t seed) {
  std::mt19937 rng(seed);
  pbm::ParticleOutcomes o(kClasses);
  for (std::size_t j = 0; j < kFines; ++j)
    for (std::size_t k = 0; k < per_class; ++k) o.add(j, 0.05, toy_particle(j, 0.05, p, rng));
  return o;
}

/// A matrix source whose matrix is estimated from toy particles (`particles` per class, `seed`): the
/// flowsheet-level check of the intervals without a DEM run.
class ToySource final : public plant::MatrixSource {
 public:
  explicit ToySource(const core::Params& p) : m_sample(toy_sample(static_cast<std::size_t>(p.integer("particles")), p.number("p"),
                                                                  static_cast<std::uint32_t>(p.integer("seed")))) {
    m_estimate = m_sample.matrix();
  }
  const pbm::BreakageMatrix& matrix(const plant::TransferSpec&) override { return m_draw ? *m_draw : m_estimate; }
  bool uncertain() const override { return true; }
  void draw(std::mt19937* rng) override {
    if (rng)
      m_draw = m_sample.resample(*rng);
    else
      m_draw.reset();
  }

 private:
  pbm::ParticleOutcomes m_sample;
  pbm::BreakageMatrix m_estimate;
  std::optional<pbm::BreakageMatrix> m_draw;
};

void register_toy() {
  plant::matrix_sources().add_or_replace(
      "toy_particles",
      core::Schema("toy_particles", "test: a matrix estimated from simulated particles")
          .integer("particles", 100, 2, 1000000, "per class")
          .integer("seed", 1, 0, 1000000000, "")
          .number("p", "fraction", "", 0.3, 0.0, 1.0, "breakage probability"),
      [](const core::Params& p, const core::ConfigNode&, const plant::TransferSpec&) { return std::make_unique<ToySource>(p); });
}

std::string toy_flowsheet(int particles, int seed, int samples, double p = 0.3) {
  return "name: toy\n"
         "materials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n"
         "intervals: {samples: " + std::to_string(samples) + ", seed: " + std::to_string(seed) + "}\n"
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 360 t/h, psd: {100 mm: 20 %, 50 mm: 20 %, 40 mm: 20 %, 25 mm: 20 %, 16 mm: 20 %}}\n"
         "  - {name: tp, type: transfer, feed: src, drop_height: 2 m, matrix: {source: toy_particles, particles: " + std::to_string(particles) +
         ", seed: " + std::to_string(seed) + ", p: " + std::to_string(p) + "}}\n"
         "  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}
}  // namespace

TEST(ParticleOutcomes, RatioEstimateConservesMassAndRefusesBadOutcomes) {
  const pbm::ParticleOutcomes o = toy_sample(50, 0.3, 7);
  const pbm::BreakageMatrix b = o.matrix();
  for (std::size_t j = 0; j < kClasses; ++j) EXPECT_NEAR(b.matrix().col(static_cast<Eigen::Index>(j)).sum(), 1.0, 1e-14) << j;
  EXPECT_EQ(b(kFines, kFines), 1.0);  // a class without particles is an identity column
  EXPECT_EQ(o.count(2), 50u);
  EXPECT_NEAR(o.fed().sum(), 6 * 50 * 0.05, 1e-12);
  pbm::ParticleOutcomes bad(kClasses);
  EXPECT_THROW(bad.add(2, 1.0, {0, 0, 0.5, 0, 0, 0, 0.4}), std::invalid_argument);  // 0.9 kg of 1 kg
  EXPECT_THROW(bad.add(2, 1.0, {0.5, 0, 0.5, 0, 0, 0, 0}), std::invalid_argument);  // mass in a coarser class
  EXPECT_THROW(bad.add(2, 1.0, {0, 0, 1.0}), std::invalid_argument);                // wrong size
  EXPECT_THROW(bad.add(2, -1.0, {0, 0, -1.0, 0, 0, 0, 0}), std::invalid_argument);
  EXPECT_EQ(bad.size(), 0u);
  // the arrays of a cache file give the same sample back
  const pbm::ParticleOutcomes back = pbm::ParticleOutcomes::from_arrays(kClasses, o.feed_classes(), o.masses(), o.outcomes());
  EXPECT_EQ(back.matrix().matrix(), b.matrix());
}

TEST(ParticleOutcomes, StandardErrorShrinksAsOneOverSqrtNAndMatchesTheAnalyticOne) {
  // per particle: X = fines share; E X = p m, var X = p E[s^2] - (p m)^2 with s ~ U(0.1, 0.5)
  const double p = 0.3, m = 0.3, es2 = (0.5 * 0.5 * 0.5 - 0.1 * 0.1 * 0.1) / (3.0 * 0.4);
  const double sd = std::sqrt(p * es2 - p * m * p * m);
  double previous = 0.0;
  for (std::size_t n : {100u, 400u, 1600u, 6400u}) {
    double se = 0.0, mean = 0.0;
    const int reps = 20;
    for (int r = 0; r < reps; ++r) {
      const pbm::ShareEstimate f = toy_sample(n, p, 1000u + static_cast<std::uint32_t>(r)).share(3, kFines);
      se += f.standard_error / reps;
      mean += f.mean / reps;
      EXPECT_EQ(f.particles, n);
    }
    EXPECT_NEAR(se, sd / std::sqrt(static_cast<double>(n)), 0.05 * sd / std::sqrt(static_cast<double>(n))) << n;
    EXPECT_NEAR(mean, p * m, 4.0 * sd / std::sqrt(static_cast<double>(n * reps))) << n;
    if (previous > 0.0) {
      EXPECT_NEAR(previous / se, 2.0, 0.1) << n;  // four times the particles, half the error
    }
    previous = se;
  }
}

TEST(ParticleOutcomes, BootstrapDrawsConserveMassAndSpreadAsTheStandardError) {
  const pbm::ParticleOutcomes o = toy_sample(400, 0.3, 11);
  const pbm::BreakageMatrix b = o.matrix();
  std::mt19937 rng(5);
  double sum = 0.0, sum2 = 0.0;
  const int draws = 2000;
  for (int k = 0; k < draws; ++k) {
    const pbm::BreakageMatrix d = o.resample(rng);
    for (std::size_t j = 0; j < kClasses; ++j) ASSERT_NEAR(d.matrix().col(static_cast<Eigen::Index>(j)).sum(), 1.0, 1e-14);
    sum += d(kFines, 1);
    sum2 += d(kFines, 1) * d(kFines, 1);
  }
  const double mean = sum / draws, sd = std::sqrt(sum2 / draws - mean * mean);
  EXPECT_NEAR(mean, b(kFines, 1), 0.1 * (*b.standard_errors())(kFines, 1));
  EXPECT_NEAR(sd, (*b.standard_errors())(kFines, 1), 0.06 * (*b.standard_errors())(kFines, 1));
  // the same seed draws the same matrix
  std::mt19937 a(9), c(9);
  EXPECT_EQ(o.resample(a).matrix(), o.resample(c).matrix());
}

TEST(ForecastIntervals, CoverTheTrueReturnFinesInASeededMonteCarlo) {
  register_toy();
  // true: 360 t/h, the five fed classes 20 % each, fines fraction p * 0.3 = 0.09 in each
  const double truth = 100.0 * 0.09;  // [kg/s]
  int covered = 0, trials = 200;
  double width = 0.0;
  for (int t = 0; t < trials; ++t) {
    const std::string file = test::write_temp("sintertwin_intervals", "toy.yaml", toy_flowsheet(80, 100 + t, 300));
    plant::Flowsheet fs = plant::Flowsheet::load(file);
    plant::Forecast f = plant::make_forecast(fs, fs.solve_steady());
    plant::add_intervals(fs, f, fs.interval_options());
    ASSERT_TRUE(f.intervals.has_value());
    const plant::Interval& iv = f.intervals->return_fines;
    EXPECT_LE(iv.lo, f.return_fines);
    EXPECT_GE(iv.hi, f.return_fines);
    if (iv.lo <= truth && truth <= iv.hi) ++covered;
    width += (iv.hi - iv.lo) / trials;
    // the flowsheet is back at its estimate after the draws
    EXPECT_EQ(plant::make_forecast(fs, fs.solve_steady()).return_fines, f.return_fines);
  }
  const double coverage = static_cast<double>(covered) / trials;
  std::cerr << "coverage of the 95 % intervals: " << coverage << " in " << trials << " trials, mean width " << width << " kg/s about " << truth << "\n";
  // binomial sd of the coverage at 200 trials: 1.5 %; the percentile bootstrap of a ratio undercovers a little
  EXPECT_GT(coverage, 0.89) << coverage << " mean width " << width << " kg/s about " << truth;
  EXPECT_LT(coverage, 0.99) << coverage;
  EXPECT_GT(width, 0.0);
}

TEST(ForecastIntervals, SameSeedSameIntervalsAndWritersCarryThem) {
  register_toy();
  const std::string file = test::write_temp("sintertwin_intervals", "toy_w.yaml", toy_flowsheet(60, 3, 200));
  auto run = [&]() {
    plant::Flowsheet fs = plant::Flowsheet::load(file);
    plant::Forecast f = plant::make_forecast(fs, fs.solve_steady());
    plant::add_intervals(fs, f, fs.interval_options());
    return f;
  };
  const plant::Forecast a = run(), b = run();
  ASSERT_TRUE(a.intervals && b.intervals);
  EXPECT_EQ(a.intervals->return_fines_draws, b.intervals->return_fines_draws);
  EXPECT_EQ(a.intervals->sources, std::vector<std::string>{"tp"});
  // cost and energy follow the return fines; the unit's interval holds its estimate
  EXPECT_NEAR(a.intervals->cost_per_year.hi / a.intervals->return_fines.hi, a.cost_per_year / a.return_fines, 1e-9 * a.cost_per_year / a.return_fines);
  const std::size_t tp = 1;
  EXPECT_LE(a.intervals->fines_made[tp].lo, a.units[tp].fines_made);
  EXPECT_GE(a.intervals->fines_made[tp].hi, a.units[tp].fines_made);
  EXPECT_GT(a.intervals->fines_made[tp].hi, a.intervals->fines_made[tp].lo);
  const std::string dir = (std::filesystem::temp_directory_path() / "sintertwin_intervals").string();
  plant::write_forecast_json(dir + "/f.json", a);
  plant::write_forecast_csv(dir + "/f.csv", a);
  plant::write_forecast_html(dir + "/f.html", a);
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string json = slurp(dir + "/f.json"), csv = slurp(dir + "/f.csv"), html = slurp(dir + "/f.html");
  EXPECT_NE(json.find(fmt::format("\"return_fines_t_per_h\": [{}, {}]", a.intervals->return_fines.lo * 3.6, a.intervals->return_fines.hi * 3.6)),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"fines_made_interval_t_per_h\": ["), std::string::npos);
  EXPECT_NE(csv.find("fines_made_lo_t_per_h,fines_made_hi_t_per_h"), std::string::npos);
  EXPECT_NE(csv.find(fmt::format(",{},{},", a.intervals->fines_made[tp].lo * 3.6, a.intervals->fines_made[tp].hi * 3.6)), std::string::npos) << csv;
  EXPECT_NE(html.find("class=\"error-bar\""), std::string::npos);
  // without uncertain matrices: no intervals, empty CSV columns, null in JSON
  plant::Forecast none = a;
  none.intervals.reset();
  plant::write_forecast_json(dir + "/n.json", none);
  EXPECT_NE(slurp(dir + "/n.json").find("\"intervals\": null"), std::string::npos);
  // samples: 0 switches them off
  plant::Flowsheet fs = plant::Flowsheet::load(test::write_temp("sintertwin_intervals", "toy_0.yaml", toy_flowsheet(60, 3, 0)));
  plant::Forecast f = plant::make_forecast(fs, fs.solve_steady());
  plant::add_intervals(fs, f, fs.interval_options());
  EXPECT_FALSE(f.intervals.has_value());
}

// the device comparison: paired difference intervals, verdicts only where they separate, every option in
// the table, the CSV and the HTML report
TEST(DeviceComparison, VerdictsOnlyWhereTheIntervalsSeparateAndEveryOptionIsReported) {
  register_toy();
  auto forecast = [](const std::string& name, int seed, double p) {
    plant::Flowsheet fs = plant::Flowsheet::load(test::write_temp("sintertwin_intervals", name, toy_flowsheet(200, seed, 300, p)));
    plant::Forecast f = plant::make_forecast(fs, fs.solve_steady());
    plant::add_intervals(fs, f, fs.interval_options());
    return f;
  };
  // "gentle" breaks a third as often as "harsh"; "harsh_again" is harsh with another sample
  const plant::Forecast harsh = forecast("harsh.yaml", 1, 0.3), gentle = forecast("gentle.yaml", 2, 0.1), again = forecast("again.yaml", 3, 0.3);
  const plant::DeviceComparison c = plant::compare_devices("tp", {"harsh", "gentle", "harsh_again"}, {harsh, gentle, again});
  EXPECT_EQ(c.best, 1u);
  EXPECT_EQ(c.unit, 1u);
  ASSERT_EQ(c.verdicts.size(), 3u);
  EXPECT_GT(c.plant_difference[0].lo, 0.0);  // harsh - gentle: separated
  EXPECT_NE(c.verdicts[0].find("more plant return fines than gentle"), std::string::npos) << c.verdicts[0];
  EXPECT_NE(c.verdicts[1].find("lowest plant return fines"), std::string::npos) << c.verdicts[1];
  // the same device twice is not separated from itself
  const plant::Interval same = plant::difference_interval(harsh, again, static_cast<std::size_t>(-1), 0.95);
  EXPECT_LT(same.lo, 0.0);
  EXPECT_GT(same.hi, 0.0);
  // a difference with itself is exactly zero in every draw (paired)
  const plant::Interval self = plant::difference_interval(harsh, harsh, 1, 0.95);
  EXPECT_EQ(self.lo, 0.0);
  EXPECT_EQ(self.hi, 0.0);
  // exact forecasts (no intervals): the difference is a number
  plant::Forecast a = harsh, b = gentle;
  a.intervals.reset();
  b.intervals.reset();
  const plant::Interval exact = plant::difference_interval(a, b, static_cast<std::size_t>(-1), 0.95);
  EXPECT_EQ(exact.lo, a.return_fines - b.return_fines);
  EXPECT_EQ(exact.hi, exact.lo);
  EXPECT_THROW(plant::compare_devices("nowhere", {"harsh"}, {harsh}), std::invalid_argument);
  // the table, the CSV and the HTML report hold every option
  std::ostringstream table;
  plant::print_device_comparison(table, c);
  const std::string dir = (std::filesystem::temp_directory_path() / "sintertwin_intervals").string();
  plant::write_device_comparison_csv(dir + "/compare.csv", c);
  plant::write_device_comparison_html(dir + "/compare.html", c);
  std::ifstream csv_in(dir + "/compare.csv"), html_in(dir + "/compare.html");
  std::stringstream csv, html;
  csv << csv_in.rdbuf();
  html << html_in.rdbuf();
  std::size_t rows = 0;
  for (char ch : csv.str()) rows += ch == '\n';
  EXPECT_EQ(rows, 4u);  // header + three options
  for (const std::string label : {"harsh", "gentle", "harsh_again"}) {
    EXPECT_NE(table.str().find(label + " "), std::string::npos) << label;
    EXPECT_NE(csv.str().find("\"" + label + "\","), std::string::npos) << label;
    EXPECT_NE(html.str().find(">" + label + "<"), std::string::npos) << label;
  }
  std::size_t bars = 0;
  for (std::size_t pos = html.str().find("class=\"error-bar\""); pos != std::string::npos; pos = html.str().find("class=\"error-bar\"", pos + 1)) ++bars;
  EXPECT_EQ(bars, 6u);  // three options x (node, plant)
}
