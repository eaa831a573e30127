#include "calibration/calibrate.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.hpp"

namespace st::calibration {

namespace {

constexpr double mm = 1e-3;

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Energy at which an increasing series first reaches `level` (linear interpolation); median if never.
double crossing(const std::vector<double>& e, const std::vector<double>& y, double level) {
  for (std::size_t k = 1; k < e.size(); ++k)
    if (y[k - 1] < level && y[k] >= level) return e[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (e[k] - e[k - 1]);
  return median_of(e);
}

/// Fits y = f(p, x) over points; p in the units the model uses.
CurveFit fit_points(std::string model, std::vector<std::string> names, std::vector<std::string> units,
                    const std::function<double(const Eigen::VectorXd&, double)>& f, const std::vector<double>& x,
                    const std::vector<double>& y, const std::vector<Eigen::VectorXd>& starts, const Eigen::VectorXd& lo,
                    const Eigen::VectorXd& hi) {
  CurveFit c;
  c.model = std::move(model);
  c.names = std::move(names);
  c.units = std::move(units);
  c.points = x.size();
  Eigen::Index free = 0;
  for (Eigen::Index k = 0; k < lo.size(); ++k) free += lo(k) < hi(k) ? 1 : 0;
  if (static_cast<Eigen::Index>(x.size()) < free + 1) {
    c.note = fmt::format("{} points for {} parameters: not fitted", x.size(), free);
    return c;
  }
  auto res = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd r(static_cast<Eigen::Index>(x.size()));
    for (std::size_t i = 0; i < x.size(); ++i) r(static_cast<Eigen::Index>(i)) = f(p, x[i]) - y[i];
    return r;
  };
  const LeastSquaresResult ls = least_squares(res, starts, lo, hi);
  c.values.assign(ls.params.data(), ls.params.data() + ls.params.size());
  c.errors.assign(ls.std_errors.data(), ls.std_errors.data() + ls.std_errors.size());
  std::vector<double> pred;
  for (double xi : x) pred.push_back(f(ls.params, xi));
  c.r2 = r_squared(y, pred);
  c.converged = ls.converged;
  c.valid = true;
  std::string bound;
  for (Eigen::Index k = 0; k < lo.size(); ++k) {
    const double v = ls.params(k), tol = 1e-6 * std::max(std::abs(v), 1e-9);
    if (lo(k) < hi(k) && (v - lo(k) <= tol || hi(k) - v <= tol)) bound += (bound.empty() ? "" : ", ") + c.names[static_cast<std::size_t>(k)];
  }
  if (!bound.empty()) c.note = "at a bound: " + bound + " (not identifiable from these data)";
  if (!ls.converged) c.note += std::string(c.note.empty() ? "" : "; ") + "did not converge";
  return c;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index k = 0;
  for (double x : v) out(k++) = x;
  return out;
}

double weibull_p(double de, double ec, double m) { return de <= 0.0 ? 0.0 : 1.0 - std::exp(-std::pow(de / ec, m)); }

double lognormal_p(double de, double e50, double sigma, double e_max) {
  if (de <= 0.0) return 0.0;
  if (de >= e_max) return 1.0;
  const double es = e_max * de / (e_max - de);
  return 0.5 * (1.0 + std::erf((std::log(es) - std::log(e50)) / (std::sqrt(2.0) * sigma)));
}

/// Gaudin-Schuhmann shares of boxes 1..j (index b-1) of a broken particle of passing size x.
std::vector<double> gs_shares(const SorterBoxes& boxes, std::size_t j, double q) {
  const double x = boxes.upper(j), cut = boxes.fines_cut();
  auto cum = [&](double d) { return std::pow(std::min(d, x) / x, q); };
  const double span = 1.0 - cum(cut);
  std::vector<double> s;
  for (std::size_t b = 1; b <= j; ++b) {
    const double hi = b == j ? x : boxes.upper(b);
    const double lo = b == 1 ? cut : boxes.lower(b);
    s.push_back((cum(hi) - cum(lo)) / span);
  }
  return s;
}

}  // namespace

std::string default_base_material_yaml() {
  return R"(# Base values for what impact tests do not measure (thesis): density and bulk density (section 5.2),
# breakage thresholds (Table 6.1, no-breakage energies per fraction), impact surfaces (section 2.4.3).
name: base
density: 3717 kg/m3
bulk_density: 1642 kg/m3
breakage_threshold:
  passing_size: [10 mm, 16 mm, 25 mm, 40 mm, 50 mm, 100 mm]
  min_energy: [16.7 J/kg, 5.36 J/kg, 1.64 J/kg, 0.59 J/kg, 0.30 J/kg, 0.15 J/kg]
breakage_function: {model: logistic_fines, probability: {model: weibull}}
surfaces:
  steel: 1.0
  sinter_bed: 0.34
  conveyor_belt: 0.92
  rubber: 0.8
)";
}

Calibration calibrate(const ImpactSeries& series, const SorterBoxes& boxes, const CalibrationOptions& opt,
                      const SorterConversion& conversion, const pbm::Material& base) {
  Calibration c;
  c.source = series.file;
  c.name = opt.name.empty() ? std::filesystem::path(series.file).stem().string() : opt.name;
  c.evaluation = evaluate(series, boxes, opt.evaluation, conversion);
  const Evaluation& ev = c.evaluation;
  c.probability = opt.probability;
  c.lognormal_e_max = opt.lognormal_e_max;
  const bool sieve_classes = opt.evaluation.sorting == Sorting::two_d || opt.evaluation.to_sieve;
  for (const auto& l : ev.levels)
    if (!l.used)
      c.notes.push_back(fmt::format("level {} of {}{} ({:.1f} m/s) has {} valid shots (< {}): not fitted", l.key,
                                    boxes.label(l.fraction), l.batch.empty() ? "" : " batch " + l.batch, l.v_mean,
                                    l.shots.size(), opt.evaluation.min_shots));
  if (opt.evaluation.sorting == Sorting::one_d && !opt.evaluation.to_sieve)
    c.notes.push_back("PSDs are 1D-sorter classes (no --to-sieve): the progeny exponent and the replacement tables "
                      "are biased towards finer classes if used with 2D sieve classes (Table 6.6)");

  const std::vector<std::size_t> fractions = ev.fractions();
  double x_ref = 0.0;
  for (std::size_t f : fractions) x_ref = std::max(x_ref, boxes.upper(f));

  // general curve data and all-fraction probability data
  std::vector<double> gs, gy;
  struct PData {
    std::size_t fraction;
    double x, e_min, e, p;
  };
  std::vector<PData> pdata;

  for (std::size_t f : fractions) {
    FractionFits ff;
    ff.fraction = f;
    ff.x = boxes.upper(f);
    ff.e_min = base.breakage_threshold(ff.x);
    std::vector<double> e, abs_fines, rel, pb, sd;
    for (const auto& l : ev.levels)
      if (l.used && l.fraction == f) {
        e.push_back(l.e_mean);
        abs_fines.push_back(l.fines_mean / 1e-3);
        rel.push_back(l.rel_fines_mean);
        pb.push_back(l.p_broken);
        sd.push_back(l.rel_fines_std);
        gs.push_back(std::max(0.0, l.e_mean - ff.e_min) / std::pow(ff.x / mm, 2));
        gy.push_back(l.rel_fines_mean);
        pdata.push_back(PData{f, ff.x, ff.e_min, l.e_mean, l.p_broken});
      }
    // sort by energy (levels of several batches interleave)
    std::vector<std::size_t> o(e.size());
    std::iota(o.begin(), o.end(), 0);
    std::sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) { return e[a] < e[b]; });
    auto sorted = [&](const std::vector<double>& v) {
      std::vector<double> out;
      for (std::size_t k : o) out.push_back(v[k]);
      return out;
    };
    e = sorted(e);
    abs_fines = sorted(abs_fines);
    rel = sorted(rel);
    pb = sorted(pb);
    sd = sorted(sd);
    const double e_med = std::max(median_of(e), 1e-3);
    const double ymax = *std::max_element(abs_fines.begin(), abs_fines.end());
    double m0_mean = 0.0;
    std::size_t n0 = 0;
    for (const auto& l : ev.levels)
      if (l.used && l.fraction == f) {
        m0_mean += l.m0_mean * static_cast<double>(l.shots.size());
        n0 += l.shots.size();
      }
    m0_mean /= static_cast<double>(n0);
    {
      std::vector<Eigen::VectorXd> st;
      for (double a : {1.2, 3.0})
        for (double b : {0.3, 1.0, 3.0}) st.push_back(vec({std::min(std::max(ymax, 1e-6) * a, m0_mean / 1e-3), b / e_med}));
      // the fines of a particle cannot outweigh it: a <= mean m0
      ff.absolute_fines = fit_points("limited growth (eq. 6.5), a <= mean m0", {"a", "b"}, {"g", "kg/J"},
                                     [](const Eigen::VectorXd& p, double x) { return limited_growth(x, p(0), p(1)); },
                                     e, abs_fines, st, vec({0.0, 0.0}), vec({m0_mean / 1e-3, 1e3}));
    }
    {
      std::vector<Eigen::VectorXd> st;
      const double rmax = *std::max_element(rel.begin(), rel.end());
      for (double einf : {std::min(1.0, rmax * 1.5), 1.0})
        for (double et : {0.3 * e_med, e_med, 3.0 * e_med})
          for (double p : {0.7, 1.5}) st.push_back(vec({0.0, einf, et, p}));
      ff.relative_fines = fit_points(
          "logistic (eq. 6.6), E0 = 0", {"E0", "E_inf", "E_t", "p"}, {"-", "-", "J/kg", "-"},
          [](const Eigen::VectorXd& p, double x) { return logistic_curve(x, p(0), p(1), p(2), p(3)); }, e, rel, st,
          vec({0.0, 0.0, 1e-6, 0.05}), vec({0.0, 1.0, 1e6, 10.0}));
    }
    {
      const double e63 = std::max(crossing(e, pb, 0.632) - ff.e_min, 1e-3);
      std::vector<Eigen::VectorXd> st;
      for (double ec : {e63, e_med, 3.0 * e_med})
        for (double m : {0.8, 1.5, 3.0}) st.push_back(vec({ec, m}));
      const double emin = ff.e_min;
      ff.weibull = fit_points("Weibull", {"E_c", "m"}, {"J/kg", "-"},
                              [emin](const Eigen::VectorXd& p, double x) { return weibull_p(x - emin, p(0), p(1)); }, e, pb,
                              st, vec({1e-3, 0.1}), vec({1e6, 20.0}));
      const double e50 = std::max(crossing(e, pb, 0.5) - ff.e_min, 1e-3);
      std::vector<Eigen::VectorXd> sl;
      for (double m : {e50, e_med, 3.0 * e_med})
        for (double s : {0.4, 1.0, 2.0}) sl.push_back(vec({m, s}));
      const double emax = opt.lognormal_e_max;
      ff.lognormal = fit_points(
          "lognormal", {"E50", "sigma"}, {"J/kg", "-"},
          [emin, emax](const Eigen::VectorXd& p, double x) { return lognormal_p(x - emin, p(0), p(1), emax); }, e, pb, sl,
          vec({1e-3, 0.01}), vec({1e6, 10.0}));
    }
    {
      const double range = std::max(e.back() - e.front(), 1e-3);
      const std::size_t imax = static_cast<std::size_t>(std::max_element(sd.begin(), sd.end()) - sd.begin());
      std::vector<Eigen::VectorXd> st;
      for (double w : {range / 8, range / 4})
        for (double t0 : {range / 10, range / 3, range}) st.push_back(vec({sd[imax] * w * 2.5, e[imax], w, t0}));
      ff.fines_std = fit_points(
          "exponentially modified Gaussian peak", {"area", "xc", "w", "t0"}, {"J/kg", "J/kg", "J/kg", "J/kg"},
          [](const Eigen::VectorXd& p, double x) { return emg_peak(x, p(0), p(1), p(2), p(3)); }, e, sd, st,
          vec({0.0, -e.back(), 1e-3 * range, 1e-3 * range}), vec({1e6, 3.0 * e.back(), 3.0 * range, 10.0 * range}));
    }
    // replacement probabilities from the valid shots of the used levels (section 10.1)
    {
      std::vector<double> es;
      std::vector<Eigen::VectorXd> ys;
      for (const auto& l : ev.levels)
        if (l.used && l.fraction == f)
          for (std::size_t i : l.shots) {
            es.push_back(ev.shots[i].e_cs);
            const Eigen::VectorXd& psd = ev.shots[i].psd;
            Eigen::VectorXd row(static_cast<Eigen::Index>(f + 1));
            for (std::size_t b = 0; b <= f; ++b) row(static_cast<Eigen::Index>(b)) = psd(static_cast<Eigen::Index>(f - b));
            // mass above the parent's class (possible only by sorting noise) counts as the parent's own
            for (std::size_t b = f + 1; b < boxes.size(); ++b) row(0) += psd(static_cast<Eigen::Index>(b));
            ys.push_back(row);
          }
      const double emax = *std::max_element(es.begin(), es.end());
      std::vector<double> knots = {0.0};
      for (double b : opt.breakpoints)
        if (b > 0.0 && b < emax) knots.push_back(b);
      if (emax > knots.back()) knots.push_back(emax);
      Eigen::MatrixXd y(static_cast<Eigen::Index>(es.size()), static_cast<Eigen::Index>(f + 1));
      for (std::size_t i = 0; i < ys.size(); ++i) y.row(static_cast<Eigen::Index>(i)) = ys[i].transpose();
      std::vector<std::pair<std::size_t, Eigen::VectorXd>> pins;
      const bool own = opt.zero_anchor == "own" || (opt.zero_anchor == "auto" && sieve_classes);
      if (own) {
        Eigen::VectorXd unit = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f + 1));
        unit(0) = 1.0;
        pins.emplace_back(0, unit);
      }
      const PiecewiseFit pw = piecewise_linear_simplex_fit(knots, es, y, pins);
      std::vector<double> class_upper;
      for (std::size_t b = f + 1; b-- > 0;) class_upper.push_back(boxes.upper(b));
      ff.replacement = pbm::ReplacementTable(boxes.lower(f), boxes.upper(f), class_upper, knots, pw.values);
      ff.replacement_rss = pw.rss;
    }
    c.fractions.push_back(std::move(ff));
  }
  for (double b : opt.breakpoints) c.knots_inside.push_back(b);

  // general curve over (E - E_min)/x^2 (section 6.5.7)
  {
    const double s_med = std::max(median_of(gs), 1e-9);
    std::vector<Eigen::VectorXd> st;
    const double rmax = *std::max_element(gy.begin(), gy.end());
    for (double einf : {std::min(1.0, rmax * 1.5), 1.0})
      for (double et : {0.1 * s_med, 0.3 * s_med, s_med, 3.0 * s_med})
        for (double p : {0.7, 1.0, 1.5}) st.push_back(vec({0.0, einf, et, p}));
    c.general = fit_points(
        "logistic (eq. 6.6) over (E_cs - E_min)/x^2, E0 = 0", {"E0", "E_inf", "E_t", "p"}, {"-", "-", "J/kg/mm2", "-"},
        [](const Eigen::VectorXd& p, double x) { return logistic_curve(x, p(0), p(1), p(2), p(3)); }, gs, gy, st,
        vec({0.0, 0.0, 1e-9, 0.05}), vec({0.0, 1.0, 1e9, 10.0}));
    if (!c.general.valid) throw std::invalid_argument(c.source + ": too few energy levels for the general fines curve (" +
                                                      c.general.note + ")");
  }

  // breakage probability over all fractions
  {
    std::vector<double> xi(pdata.size());
    std::iota(xi.begin(), xi.end(), 0.0);
    std::vector<double> yp;
    for (const auto& d : pdata) yp.push_back(d.p);
    const double xr = x_ref;
    auto wb = [&pdata, xr](const Eigen::VectorXd& p, double i) {
      const PData& d = pdata[static_cast<std::size_t>(i)];
      return weibull_p(d.e - d.e_min, p(0) * std::pow(d.x / xr, -p(2)), p(1));
    };
    std::vector<Eigen::VectorXd> st;
    double ec0 = 1.0, m0 = 1.0;
    for (const auto& ff : c.fractions)
      if (ff.weibull.valid && ff.x == x_ref) {
        ec0 = ff.weibull.values[0];
        m0 = ff.weibull.values[1];
      }
    for (double s : {0.0, 1.0, 2.0})
      for (double m : {m0, 1.0, 2.0}) st.push_back(vec({ec0, m, s}));
    const bool one = fractions.size() < 2;
    c.weibull = fit_points("Weibull over all fractions, E_c(x) = E_c,ref (x/x_ref)^-s", {"E_c,ref", "m", "s"},
                           {"J/kg", "-", "-"}, wb, xi, yp, st, vec({1e-3, 0.1, one ? 1.0 : -5.0}),
                           vec({1e6, 20.0, one ? 1.0 : 5.0}));
    if (one) c.weibull.note = "one fraction: size exponent s held at 1";
    const double emax = opt.lognormal_e_max;
    const std::size_t nf = fractions.size();
    auto ln = [&pdata, emax](const Eigen::VectorXd& p, double i) {
      const PData& d = pdata[static_cast<std::size_t>(i)];
      const double e50 = p(0) * (1.0 + std::pow(p(1) / (d.x / mm), p(2)));
      return lognormal_p(d.e - d.e_min, e50, p(3), emax);
    };
    double e50_min = 1e9, sig = 1.0;
    for (const auto& ff : c.fractions)
      if (ff.lognormal.valid) {
        e50_min = std::min(e50_min, ff.lognormal.values[0]);
        sig = ff.lognormal.values[1];
      }
    if (e50_min > 1e8) e50_min = 10.0;
    std::vector<Eigen::VectorXd> sl;
    Eigen::VectorXd lo = vec({1e-3, 1e-3, 0.05, 0.01}), hi = vec({1e6, 1e4, 10.0, 10.0});
    std::string note;
    if (nf == 1) {
      lo(1) = hi(1) = x_ref / mm;
      lo(2) = hi(2) = 1.0;
      note = "one fraction: d0 = x and phi = 1 held (E50 = 2 E_inf)";
    } else if (nf == 2) {
      lo(2) = hi(2) = 1.0;
      note = "two fractions: phi held at 1";
    }
    for (double f : {0.25, 0.5, 0.9})
      for (double d0 : {0.5 * x_ref / mm, x_ref / mm, 3.0 * x_ref / mm}) sl.push_back(vec({e50_min * f, d0, 1.0, sig}));
    c.lognormal = fit_points("lognormal over all fractions, E50(x) = E_inf (1 + (d0/x)^phi) (eq. 2.42)",
                             {"E_inf", "d0", "phi", "sigma"}, {"J/kg", "mm", "-", "-"}, ln, xi, yp, sl, lo, hi);
    if (!note.empty()) c.lognormal.note = note;
    // R^2 of the all-fraction models per fraction, summed (the thesis's criterion, section 6.5.3)
    for (auto& ff : c.fractions) {
      std::vector<double> y, pw, pl;
      for (std::size_t k = 0; k < pdata.size(); ++k)
        if (pdata[k].fraction == ff.fraction) {
          y.push_back(pdata[k].p);
          const Eigen::VectorXd pwv = Eigen::Map<const Eigen::VectorXd>(c.weibull.values.data(), 3);
          const Eigen::VectorXd plv = Eigen::Map<const Eigen::VectorXd>(c.lognormal.values.data(), 4);
          pw.push_back(c.weibull.valid ? wb(pwv, static_cast<double>(k)) : 0.0);
          pl.push_back(c.lognormal.valid ? ln(plv, static_cast<double>(k)) : 0.0);
        }
      ff.weibull_global_r2 = r_squared(y, pw);
      ff.lognormal_global_r2 = r_squared(y, pl);
      c.weibull_r2_sum += ff.weibull_global_r2;
      c.lognormal_r2_sum += ff.lognormal_global_r2;
    }
    if (!c.weibull.valid && !c.lognormal.valid)
      throw std::invalid_argument(c.source + ": too few energy levels to fit a breakage probability model");
    if (opt.probability == "auto")
      c.probability = (c.weibull.valid && (!c.lognormal.valid || c.weibull_r2_sum >= c.lognormal_r2_sum)) ? "weibull" : "lognormal";
    else if ((opt.probability == "weibull" && !c.weibull.valid) || (opt.probability == "lognormal" && !c.lognormal.valid))
      throw std::invalid_argument(c.source + ": the " + opt.probability + " model could not be fitted (too few levels)");
  }

  // progeny exponent of broken particles (Gaudin-Schuhmann, the logistic_fines breakage function)
  {
    struct PL {
      std::size_t fraction;
      std::vector<double> mean;
    };
    std::vector<PL> pls;
    for (const auto& l : ev.levels) {
      if (!l.used || l.fraction < 2) continue;
      std::vector<double> mean(l.fraction, 0.0);
      std::size_t nb = 0;
      for (std::size_t i : l.shots) {
        const ShotResult& s = ev.shots[i];
        if (!s.broken || s.psd(0) >= 1.0 - 1e-12) continue;
        ++nb;
        for (std::size_t b = 1; b <= l.fraction; ++b) mean[b - 1] += s.psd(static_cast<Eigen::Index>(b)) / (1.0 - s.psd(0));
      }
      if (nb < 3) continue;
      for (double& m : mean) m /= static_cast<double>(nb);
      pls.push_back(PL{l.fraction, mean});
    }
    std::vector<double> xi, yv;
    std::vector<std::pair<std::size_t, std::size_t>> where;
    for (std::size_t k = 0; k < pls.size(); ++k)
      for (std::size_t b = 0; b < pls[k].mean.size(); ++b) {
        xi.push_back(static_cast<double>(xi.size()));
        yv.push_back(pls[k].mean[b]);
        where.emplace_back(k, b);
      }
    auto model = [&](const Eigen::VectorXd& p, double i) {
      const auto& [k, b] = where[static_cast<std::size_t>(i)];
      return gs_shares(boxes, pls[k].fraction, p(0))[b];
    };
    std::vector<Eigen::VectorXd> st = {vec({0.5}), vec({1.0}), vec({2.0}), vec({4.0})};
    c.progeny = fit_points("Gaudin-Schuhmann progeny of broken particles (d/x)^q", {"q"}, {"-"}, model, xi, yv, st,
                           vec({0.05}), vec({10.0}));
    if (!c.progeny.valid) c.progeny.note = "no broken shots in fractions above 10 mm: q from the base material";
  }

  // t_n curves (eq. 2.37) pooled over fractions by n (Table 6.7)
  {
    struct TnPoint {
      double n, e, t;
      std::size_t fraction;
    };
    std::vector<TnPoint> pts;
    for (const auto& l : ev.levels)
      if (l.used)
        for (std::size_t k = 0; k < l.tn_n.size(); ++k) pts.push_back(TnPoint{l.tn_n[k], l.e_mean, l.tn_mean[k], l.fraction});
    std::sort(pts.begin(), pts.end(), [](const TnPoint& a, const TnPoint& b) { return a.n < b.n; });
    std::vector<std::vector<TnPoint>> groups;
    for (const auto& p : pts) {
      if (groups.empty() || p.n > groups.back().front().n * 1.03) groups.emplace_back();
      groups.back().push_back(p);
    }
    for (const auto& g : groups) {
      TnCurve t;
      double nsum = 0.0;
      std::vector<double> e, y;
      for (const auto& p : g) {
        nsum += p.n;
        e.push_back(p.e);
        y.push_back(p.t);
        if (std::find(t.fractions.begin(), t.fractions.end(), p.fraction) == t.fractions.end()) t.fractions.push_back(p.fraction);
      }
      t.n = nsum / static_cast<double>(g.size());
      const double e_med = std::max(median_of(e), 1e-3);
      const double ymax = *std::max_element(y.begin(), y.end());
      std::vector<Eigen::VectorXd> st;
      for (double a : {std::min(1.0, 1.2 * ymax), 1.0})
        for (double b : {0.3, 1.0, 3.0}) st.push_back(vec({a, b / e_med}));
      t.fit = fit_points(fmt::format("t_n limited growth (eq. 2.37), n = {:.3g}", t.n), {"A", "b"}, {"-", "kg/J"},
                         [](const Eigen::VectorXd& p, double x) { return limited_growth(x, p(0), p(1)); }, e, y, st,
                         vec({0.0, 0.0}), vec({1.0, 1e3}));
      c.tn.push_back(std::move(t));
    }
  }
  return c;
}

std::string material_yaml(const Calibration& c, const core::ConfigNode& base_root) {
  const Evaluation& ev = c.evaluation;
  std::ostringstream o;
  o << "# Material fitted by 'sintertwin fit-material' from " << c.source << "\n";
  o << fmt::format("# {} shots: {} valid, {} invalid (fragment sum off by >= {:.0f} % of m0); {} energy levels, {} used\n",
                   ev.shots.size(), ev.n_valid, ev.n_invalid, 100 * ev.options.validity_tolerance, ev.levels.size(),
                   std::count_if(ev.levels.begin(), ev.levels.end(), [](const Level& l) { return l.used; }));
  o << fmt::format("# sorting: {}{}\n", ev.options.sorting == Sorting::one_d ? "1D vibrating sorter" : "2D sieve",
                   ev.options.to_sieve ? ", converted to 2D sieve classes (Table 6.6)" : "");
  auto line = [&](const CurveFit& f) {
    std::string s = "# " + f.model + ":\n#  ";
    if (!f.valid) return s + " not fitted (" + f.note + ")\n";
    for (std::size_t k = 0; k < f.names.size(); ++k)
      s += fmt::format(" {} = {:.5g}{}{}{};", f.names[k], f.values[k],
                       k < f.errors.size() && std::isfinite(f.errors[k]) ? fmt::format(" +- {:.2g}", f.errors[k]) : "",
                       f.units[k] == "-" ? "" : " ", f.units[k] == "-" ? "" : f.units[k]);
    return s + fmt::format(" R^2 = {:.4f}{}\n", f.r2, f.note.empty() ? "" : " (" + f.note + ")");
  };
  o << line(c.general);
  o << line(c.weibull) << fmt::format("#   summed R^2 over fractions: Weibull {:.4f}, lognormal {:.4f}; chosen: {}\n",
                                      c.weibull_r2_sum, c.lognormal_r2_sum, c.probability);
  o << line(c.lognormal);
  o << line(c.progeny);
  o << "# Other parts (density, thresholds, surfaces, temperature, continuous degradation) come from the base material.\n";

  // base keys, minus what is fitted
  YAML::Node root = YAML::Clone(base_root.yaml());
  double fines_q = 0.7;
  if (root["breakage_function"] && root["breakage_function"].IsMap() && root["breakage_function"]["fines_exponent"])
    fines_q = core::read_quantity(base_root.child("breakage_function").child("fines_exponent"), "dimensionless", "");
  double base_q = 1.0;
  if (root["breakage_function"] && root["breakage_function"].IsMap() && root["breakage_function"]["progeny_exponent"])
    base_q = core::read_quantity(base_root.child("breakage_function").child("progeny_exponent"), "dimensionless", "");
  for (const char* k : {"name", "description", "breakage_function", "replacement_probabilities"}) root.remove(k);
  o << "name: " << c.name << "\n";
  o << "description: \"fitted from " << std::filesystem::path(c.source).filename().string() << " by sintertwin fit-material\"\n";
  YAML::Emitter em;
  em << root;
  o << em.c_str() << "\n";
  o << "breakage_function:\n  model: logistic_fines\n";
  o << fmt::format("  initial_fines: {:.10g}\n  final_fines: {:.10g}\n  turning_point: {:.10g} J/kg/mm2\n  power: {:.10g}\n",
                   c.general.value("E0"), c.general.value("E_inf"), c.general.value("E_t"), c.general.value("p"));
  o << fmt::format("  progeny_exponent: {:.10g}\n  fines_exponent: {:.10g}\n", c.progeny.valid ? c.progeny.values[0] : base_q,
                   fines_q);
  o << "  probability:\n";
  if (c.probability == "weibull") {
    double x_ref = 0.0;
    for (const auto& f : c.fractions) x_ref = std::max(x_ref, f.x);
    o << fmt::format("    model: weibull\n    characteristic_energy: {:.10g} J/kg\n    shape: {:.10g}\n"
                     "    reference_size: {:.10g} mm\n    size_exponent: {:.10g}\n",
                     c.weibull.value("E_c,ref"), c.weibull.value("m"), x_ref / mm, c.weibull.value("s"));
  } else {
    o << fmt::format("    model: lognormal\n    e_inf: {:.10g} J/kg\n    d0: {:.10g} mm\n    phi: {:.10g}\n    sigma: {:.10g}\n"
                     "    e_max: {:.10g} J/kg\n",
                     c.lognormal.value("E_inf"), c.lognormal.value("d0"), c.lognormal.value("phi"), c.lognormal.value("sigma"),
                     c.lognormal_e_max);
  }
  o << "# Replacement probabilities of the DEM breakage model (section 10.1): constrained piecewise-linear\n"
       "# least squares over the valid shots, knots at 0, the breakpoints and the highest tested energy.\n";
  o << "replacement_probabilities:\n";
  for (const auto& f : c.fractions) f.replacement.write_yaml(o, 2);
  return o.str();
}

void write_calibration(const Calibration& c, const core::ConfigNode& base_root, const std::string& material_path,
                       const std::string& report_path, const std::string& levels_csv_path) {
  const std::string text = material_yaml(c, base_root);
  // the file must load as a material before anything is written
  pbm::Material::from_node(core::load_yaml_string(text, material_path));
  const std::string html = report_path.empty() ? "" : calibration_report_html(c);
  const Evaluation& ev = c.evaluation;
  // the material, its report and its table as one: a failure writing any of them leaves none behind
  std::vector<std::pair<std::string, std::function<void(std::ostream&)>>> files;
  files.emplace_back(material_path, [&](std::ostream& o) { o << text; });
  if (!report_path.empty()) files.emplace_back(report_path, [&](std::ostream& o) { o << html; });
  if (!levels_csv_path.empty())
    files.emplace_back(levels_csv_path, [&](std::ostream& o) {
      o << "batch,fraction,level,used,valid_shots,invalid_shots,v_mean_m_per_s,v_std_m_per_s,E_cs_J_per_kg,m0_mean_g,"
           "fines_mean_g,rel_fines_mean,rel_fines_std,rel_fines_min,rel_fines_q1,rel_fines_median,rel_fines_q3,"
           "rel_fines_max,p_broken";
      for (std::size_t b = 0; b < ev.boxes.size(); ++b) o << ",psd_" << ev.boxes.label(b);
      o << "\n";
      for (const auto& l : ev.levels) {
        o << fmt::format("{},{},{},{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.5f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}",
                         l.batch, ev.boxes.label(l.fraction), l.key, l.used ? 1 : 0, l.shots.size(), l.n_invalid, l.v_mean,
                         l.v_std, l.e_mean, l.m0_mean * 1e3, l.fines_mean * 1e3, l.rel_fines_mean, l.rel_fines_std,
                         l.rel_fines_box.min, l.rel_fines_box.q1, l.rel_fines_box.median, l.rel_fines_box.q3,
                         l.rel_fines_box.max, l.p_broken);
        for (Eigen::Index b = 0; b < l.psd_mean.size(); ++b) o << fmt::format(",{:.6f}", l.psd_mean(b));
        o << "\n";
      }
    });
  core::write_files_atomically(files);
}

}  // namespace st::calibration
