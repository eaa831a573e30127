#include "calibration/generator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "pbm/size_classes.hpp"

namespace st::calibration {

namespace {
double beta_draw(std::mt19937& rng, double mean, double kappa) {
  if (mean <= 0.0) return 0.0;
  if (mean >= 1.0) return 1.0;
  std::gamma_distribution<double> ga(mean * kappa, 1.0), gb((1.0 - mean) * kappa, 1.0);
  const double a = ga(rng), b = gb(rng);
  return (a + b) > 0.0 ? a / (a + b) : mean;
}
}  // namespace

double nominal_pressure(double v) { return 0.05e5 * v * v; }

const core::Schema& GeneratorSpec::schema() {
  static const core::Schema s =
      core::Schema("impact-test generator", "a synthetic impact-test series from a known material (sintertwin generate-impact-tests)")
          .text("name", std::nullopt, "series name")
          .integer("seed", 1, 0, 4294967295L, "seed of the mt19937 stream")
          .text("material", std::nullopt, "material file that generates the data (path relative to this file)")
          .number_list("classes", "length", "mm", false, 1e-3, 1e4,
                       "upper edges of the sorter boxes, ascending (default 6.3 10 16 25 40 50 100 mm)")
          .choice("sorting", {"1d", "2d"}, "1d", "1d: the tester's vibrating sorter (Table 6.6 shift); 2d: sieve classes")
          .integer("shots_per_level", 50, 1, 1000000,
                   "valid shots per energy level (shots with a lost fragment come on top, as the tester repeats)")
          .flag("pressure_column", true, "write the nominal air-tank pressure of each level")
          .node("fractions", true, "list of tested fractions: fraction, mean_mass, velocities, batch")
          .node("scatter", false, "scatter of the synthetic data");
  return s;
}

const core::Schema& GeneratorSpec::fraction_schema() {
  static const core::Schema s =
      core::Schema("generator fraction", "one tested size fraction")
          .text("fraction", std::nullopt, "initial fraction, e.g. '25-40 mm' (edges of sorter boxes)")
          .text("batch", "", "batch label")
          .number("mean_mass", "mass", "g", std::nullopt, 1e-3, 1e6, "mean initial particle mass (thesis: 2.9, 10.4, 36.4 g)")
          .number_list("velocities", "speed", "m/s", true, 0.1, 100.0, "nominal impact velocities, one energy level each");
  return s;
}

const core::Schema& GeneratorSpec::scatter_schema() {
  static const core::Schema s =
      core::Schema("generator scatter", "scatter of synthetic impact tests")
          .number("mass", "dimensionless", "", 0.35, 0.0, 2.0, "sigma of ln m0 within a fraction")
          .number("velocity", "speed", "m/s", 0.2, 0.0, 5.0, "standard deviation of v about the nominal level velocity")
          .number("fines_concentration", "dimensionless", "", 6.0, 0.1, 1e6,
                  "Beta concentration of relative fines at the reference size (small: wide scatter)")
          .number("concentration_exponent", "dimensionless", "", 0.7, -5.0, 5.0,
                  "kappa ~ (x/x_ref)^gamma: larger particles scatter less")
          .number("reference_size", "length", "mm", 40.0, 1e-3, 1e4, "x_ref of the concentration")
          .number("progeny_concentration", "dimensionless", "", 30.0, 0.1, 1e6, "Dirichlet concentration of fragments")
          .number("lost_fines", "fraction", "", 0.04, 0.0, 0.5, "up to this share of the fines is missing from box 1")
          .number("invalid_share", "fraction", "", 0.03, 0.0, 0.9, "share of shots that lose a large fragment")
          .number("weighing", "mass", "g", 0.01, 0.0, 10.0, "standard deviation of the weigh cells");
  return s;
}

GeneratorSpec GeneratorSpec::load(const std::string& path) { return from_node(core::load_yaml_file(path)); }

GeneratorSpec GeneratorSpec::from_node(const core::ConfigNode& root) {
  const core::Params p = core::read_params(root, schema());
  GeneratorSpec g;
  g.name = p.text("name");
  g.seed = static_cast<std::uint32_t>(p.integer("seed"));
  g.material_path = core::resolve_path(root.file(), p.text("material"));
  if (p.given("classes")) {
    try {
      g.boxes = SorterBoxes(p.number_list("classes"));
    } catch (const std::invalid_argument& e) {
      p.node("classes").fail(e.what());
    }
  }
  g.sorting = p.text("sorting") == "1d" ? Sorting::one_d : Sorting::two_d;
  g.shots_per_level = static_cast<std::size_t>(p.integer("shots_per_level"));
  g.pressure_column = p.flag("pressure_column");
  const core::ConfigNode list = p.node("fractions");
  list.require_list("a list of fractions");
  for (const auto& e : list.elements()) {
    const core::Params f = core::read_params(e, fraction_schema());
    GeneratorFraction gf;
    std::string t = f.text("fraction");
    const auto mm = t.find("mm");
    if (mm != std::string::npos) t = t.substr(0, mm);
    const auto dash = t.find('-', 1);
    std::optional<std::size_t> box;
    try {
      if (dash != std::string::npos) box = g.boxes.find(std::stod(t.substr(0, dash)) * 1e-3, std::stod(t.substr(dash + 1)) * 1e-3);
    } catch (const std::exception&) {
    }
    if (!box || *box == 0) f.node("fraction").fail("a fraction whose edges are sorter box edges, e.g. '25-40 mm'");
    gf.box = *box;
    gf.batch = f.text("batch");
    gf.mean_mass = f.number("mean_mass");
    gf.velocities = f.number_list("velocities");
    g.fractions.push_back(std::move(gf));
  }
  if (g.fractions.empty()) list.fail("at least one fraction");
  const core::Params s = core::read_params(p.node("scatter"), scatter_schema());
  g.mass_sigma = s.number("mass");
  g.velocity_sd = s.number("velocity");
  g.fines_concentration = s.number("fines_concentration");
  g.concentration_exponent = s.number("concentration_exponent");
  g.reference_size = s.number("reference_size");
  g.progeny_concentration = s.number("progeny_concentration");
  g.lost_fines = s.number("lost_fines");
  g.invalid_share = s.number("invalid_share");
  g.weighing_sd = s.number("weighing");
  return g;
}

GeneratedSeries generate_impact_tests(const GeneratorSpec& spec, const pbm::Material& truth) {
  GeneratedSeries out;
  out.series.file = spec.name;
  std::mt19937 rng(spec.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const SorterBoxes& boxes = spec.boxes;
  const std::size_t nb = boxes.size();
  std::vector<double> edges = {0.0};
  for (double e : boxes.upper_edges()) edges.push_back(e);
  const pbm::SizeClasses classes(edges, boxes.fines_cut());
  auto cls = [&](std::size_t box) { return nb - 1 - box; };  // sorter box -> size class (coarsest first)
  const SorterConversion sorter = SorterConversion::table_6_6(boxes);
  const pbm::BreakageFunction& bf = truth.breakage_function();
  std::size_t shot_no = 0;
  for (const auto& fr : spec.fractions) {
    const std::size_t j = fr.box;
    const double x = boxes.upper(j);
    const double e_min = truth.breakage_threshold(x);
    const double kappa = spec.fines_concentration * std::pow(x / spec.reference_size, spec.concentration_exponent);
    for (double v_nom : fr.velocities) {
      for (std::size_t valid = 0; valid < spec.shots_per_level;) {
        Shot s;
        s.id = fmt::format("{}", ++shot_no);
        s.batch = fr.batch;
        s.fraction = j;
        s.m0 = fr.mean_mass * std::exp(spec.mass_sigma * normal(rng) - 0.5 * spec.mass_sigma * spec.mass_sigma);
        s.v = std::max(0.1, v_nom + spec.velocity_sd * normal(rng));
        if (spec.pressure_column) s.pressure = nominal_pressure(v_nom);
        const double e = 0.5 * s.v * s.v;
        const double mu = std::clamp(bf.relative_fines(classes, cls(j), e, e_min), 0.0, 1.0);
        const double pb = std::clamp(bf.breakage_probability(classes, cls(j), e, e_min), 0.0, 1.0);
        const Eigen::VectorXd prog = bf.broken_progeny(classes, cls(j), e, e_min);
        // classes that count as "kept" by eq. 6.7: the own one and, for the 1D sorter, the next finer
        const std::size_t kept_low = (spec.sorting == Sorting::one_d && j > 1) ? j - 1 : j;
        double g_kept = 0.0;
        for (std::size_t b = kept_low; b <= j; ++b) g_kept += prog(static_cast<Eigen::Index>(cls(b)));
        // a broken particle keeps < 90 %: with kept progeny share g its fines exceed 1 - 0.9 / g
        // (plus a 2 % margin so that weigh-cell noise does not flip a shot across eq. 6.7)
        const double r_min = g_kept > 0.9 ? 1.0 - 0.9 / g_kept + 0.02 : 0.0;
        // the two regimes' mean fines (unbroken: chipping below 8 %), overall mean mu
        constexpr double chip_max = 0.08, cap_u = 0.07, hi_b = 0.98;
        const double lo_b = r_min > 0.0 ? r_min + 0.02 : 0.0;
        double mu_b = std::clamp(std::max(mu, lo_b), lo_b, hi_b), mu_u = 0.0;
        bool clamped = false;
        if (pb <= 1e-12) {
          mu_u = std::min(mu, cap_u);
          clamped = mu > cap_u;
        } else if (pb >= 1.0 - 1e-12) {
          clamped = mu < lo_b || mu > hi_b;
        } else {
          mu_u = (mu - pb * mu_b) / (1.0 - pb);
          if (mu_u < 0.0) {
            mu_u = 0.0;
            mu_b = mu / pb;
          } else if (mu_u > cap_u) {
            mu_u = cap_u;
            mu_b = (mu - (1.0 - pb) * cap_u) / pb;
          }
          if (mu_b < lo_b || mu_b > hi_b) {
            clamped = true;
            mu_b = std::clamp(mu_b, lo_b, hi_b);
          }
        }
        out.clamped += clamped ? 1 : 0;
        const bool broken = uniform(rng) < pb;
        Eigen::VectorXd sieve = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nb));
        double rf;
        if (!broken) {
          rf = chip_max * beta_draw(rng, mu_u / chip_max, kappa);
          sieve(static_cast<Eigen::Index>(j)) = 1.0 - rf;
        } else {
          rf = r_min + (1.0 - r_min) * beta_draw(rng, (mu_b - r_min) / (1.0 - r_min), kappa);
          Eigen::VectorXd w = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nb));
          for (std::size_t b = 1; b <= j; ++b) {
            const double share = prog(static_cast<Eigen::Index>(cls(b)));
            if (share > 0.0) {
              std::gamma_distribution<double> g(spec.progeny_concentration * share, 1.0);
              w(static_cast<Eigen::Index>(b)) = g(rng);
            }
          }
          if (w.sum() <= 0.0) w(static_cast<Eigen::Index>(j)) = 1.0;
          sieve += (1.0 - rf) * w / w.sum();
          // scatter may leave 90 % or more in the kept classes: move the excess one class finer
          double kept = 0.0;
          for (std::size_t b = kept_low; b <= j; ++b) kept += sieve(static_cast<Eigen::Index>(b));
          if (kept >= 0.88 && kept_low > 1) {
            const double excess = kept - 0.88;
            for (std::size_t b = kept_low; b <= j; ++b) {
              const double take = excess * sieve(static_cast<Eigen::Index>(b)) / kept;
              sieve(static_cast<Eigen::Index>(b)) -= take;
              sieve(static_cast<Eigen::Index>(kept_low - 1)) += take;
            }
          }
        }
        Eigen::VectorXd sorted = sieve;
        if (spec.sorting == Sorting::one_d) {
          if (!broken) {
            // a whole particle lands in one box: its own or, by its smallest dimension, the next finer
            if (j > 1 && uniform(rng) >= sorter.share(j)) {
              sorted(static_cast<Eigen::Index>(j - 1)) = sorted(static_cast<Eigen::Index>(j));
              sorted(static_cast<Eigen::Index>(j)) = 0.0;
            }
          } else {
            Eigen::VectorXd coarse = sieve;
            coarse(0) = 0.0;
            sorted = sorter.to_sorter(coarse);
            sorted(0) = 0.0;
          }
        }
        s.m.assign(nb, 0.0);
        const double lost = spec.lost_fines * uniform(rng);
        s.m[0] = rf * s.m0 * (1.0 - lost);
        for (std::size_t b = 1; b < nb; ++b) s.m[b] = sorted(static_cast<Eigen::Index>(b)) * s.m0;
        if (uniform(rng) < spec.invalid_share) {
          // a large fragment is lost: between 8 % and 50 % of m0, from the heaviest boxes
          double missing = (0.08 + 0.42 * uniform(rng)) * s.m0;
          while (missing > 0.0) {
            const auto it = std::max_element(s.m.begin(), s.m.end());
            const double take = std::min(*it, missing);
            *it -= take;
            missing -= take;
            if (take <= 0.0) break;
          }
          ++out.made_invalid;
        } else {
          ++valid;
        }
        // weigh-cell noise on the boxes that hold something (an empty box reads its tare, zero)
        for (double& m : s.m)
          if (m > 0.0) m = std::max(0.0, m + spec.weighing_sd * normal(rng));
        out.series.shots.push_back(std::move(s));
      }
    }
  }
  return out;
}

}  // namespace st::calibration
