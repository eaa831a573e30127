/// The HTML report of `sintertwin fit-material`: the plots a materials engineer expects from an impact
/// test series (chapter 6 figures), as inline SVG, with the fit tables.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "calibration/calibrate.hpp"
#include "core/text.hpp"

namespace st::calibration {

namespace {

const char* const colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};

std::string esc(const std::string& s) { return core::html_escape(s); }

struct Series {
  std::string name;
  std::vector<double> x, y;
  bool line = false;    // polyline (a fit) or markers (data)
  bool dashed = false;
  int color = 0;
};

/// An x-y chart with linear or logarithmic x axis.
std::string chart(const std::string& title, const std::string& xlabel, const std::string& ylabel,
                  const std::vector<Series>& series, bool log_x) {
  const double W = 560, H = 300, L = 60, R = 170, T = 30, B = 45;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = 0.0, y1 = -x0;
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (log_x && !(s.x[k] > 0.0)) continue;
      x0 = std::min(x0, s.x[k]);
      x1 = std::max(x1, s.x[k]);
      y0 = std::min(y0, s.y[k]);
      y1 = std::max(y1, s.y[k]);
    }
  if (!std::isfinite(x0) || !std::isfinite(x1)) return "<p>(no data for " + esc(title) + ")</p>\n";
  if (!log_x) x0 = std::min(0.0, x0);
  if (x1 <= x0) x1 = x0 + 1.0;
  if (y1 <= y0) y1 = y0 + 1.0;
  const double lx0 = log_x ? std::log10(x0) : x0, lx1 = log_x ? std::log10(x1) : x1;
  auto px = [&](double x) { return L + (W - L - 10) * ((log_x ? std::log10(x) : x) - lx0) / (lx1 - lx0); };
  auto py = [&](double y) { return T + (H - T - B) * (1.0 - (y - y0) / (y1 - y0)); };
  std::ostringstream o;
  o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\">\n", W + R, H);
  o << fmt::format("<text x=\"{}\" y=\"18\" font-size=\"13\" font-weight=\"bold\">{}</text>\n", L, esc(title));
  o << fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#000\"/>\n", L, T, W - L - 10, H - T - B);
  for (int t = 0; t <= 4; ++t) {
    const double y = y0 + (y1 - y0) * t / 4.0;
    o << fmt::format("<text x=\"{}\" y=\"{:.1f}\" font-size=\"10\" text-anchor=\"end\">{:.3g}</text>", L - 4, py(y) + 3, y);
    const double xv = log_x ? std::pow(10.0, lx0 + (lx1 - lx0) * t / 4.0) : x0 + (x1 - x0) * t / 4.0;
    o << fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"10\" text-anchor=\"middle\">{:.3g}</text>", px(xv), H - B + 14, xv);
  }
  o << fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">{}</text>", (L + W) / 2, H - 8, esc(xlabel));
  o << fmt::format("<text x=\"12\" y=\"{}\" font-size=\"11\" transform=\"rotate(-90 12 {})\" text-anchor=\"middle\">{}</text>\n",
                   (T + H - B) / 2, (T + H - B) / 2, esc(ylabel));
  int legend = 0;
  for (const auto& s : series) {
    const char* c = colors[s.color % 8];
    if (s.line) {
      std::string pts;
      for (std::size_t k = 0; k < s.x.size(); ++k)
        if (!log_x || s.x[k] > 0.0) pts += fmt::format("{:.1f},{:.1f} ", px(s.x[k]), py(s.y[k]));
      o << fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\"{} points=\"{}\"/>\n", c,
                       s.dashed ? " stroke-dasharray=\"5,3\"" : "", pts);
    } else {
      for (std::size_t k = 0; k < s.x.size(); ++k)
        if (!log_x || s.x[k] > 0.0)
          o << fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" fill=\"{}\"/>", px(s.x[k]), py(s.y[k]), c);
      o << "\n";
    }
    if (!s.name.empty()) {
      o << fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"{}\">{}{}</text>\n", W + 4, T + 12 + 14 * legend, c,
                       s.line ? (s.dashed ? "- - " : "— ") : "● ", esc(s.name));
      ++legend;
    }
  }
  o << "</svg>\n";
  return o.str();
}

/// Box plots of relative fines per level (Figures 6.26-6.28).
std::string box_chart(const std::string& title, const std::vector<const Level*>& levels) {
  const double W = 560, H = 260, L = 60, T = 30, B = 45;
  if (levels.empty()) return "";
  double ymax = 0.0;
  for (const auto* l : levels) ymax = std::max(ymax, l->rel_fines_box.max);
  ymax = std::max(ymax, 0.01);
  const double n = static_cast<double>(levels.size());
  auto py = [&](double y) { return T + (H - T - B) * (1.0 - y / ymax); };
  std::ostringstream o;
  o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\">\n", W + 20, H);
  o << fmt::format("<text x=\"{}\" y=\"18\" font-size=\"13\" font-weight=\"bold\">{}</text>\n", L, esc(title));
  for (int t = 0; t <= 4; ++t)
    o << fmt::format("<text x=\"{}\" y=\"{:.1f}\" font-size=\"10\" text-anchor=\"end\">{:.3g}</text>", L - 4,
                     py(ymax * t / 4.0) + 3, ymax * t / 4.0);
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const Level& l = *levels[k];
    const double cx = L + (W - L) * (static_cast<double>(k) + 0.5) / n, w = std::min(30.0, 0.5 * (W - L) / n);
    const BoxStats& b = l.rel_fines_box;
    o << fmt::format("<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1:.1f}\" y2=\"{2:.1f}\" stroke=\"#000\"/>", cx, py(b.min), py(b.max));
    o << fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"#9ecae1\" stroke=\"#000\"/>",
                     cx - w / 2, py(b.q3), w, std::max(0.5, py(b.q1) - py(b.q3)));
    o << fmt::format("<line x1=\"{:.1f}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#d62728\" stroke-width=\"2\"/>",
                     cx - w / 2, cx + w / 2, py(b.median), py(b.median));
    o << fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"10\" text-anchor=\"middle\">{:.0f}</text>\n", cx, H - B + 14, l.e_mean);
  }
  o << fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">E_cs [J/kg] (level mean)</text>", (L + W) / 2, H - 8);
  o << "</svg>\n";
  return o.str();
}

std::vector<double> grid(double a, double b, int n, bool log) {
  std::vector<double> g;
  for (int k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    g.push_back(log ? a * std::pow(b / a, t) : a + (b - a) * t);
  }
  return g;
}

std::string fit_row(const std::string& what, const CurveFit& f) {
  std::string p;
  if (f.valid)
    for (std::size_t k = 0; k < f.names.size(); ++k)
      p += fmt::format("{}{} = {:.4g}{} {}", p.empty() ? "" : "; ", f.names[k], f.values[k],
                       k < f.errors.size() && std::isfinite(f.errors[k]) ? fmt::format(" ± {:.2g}", f.errors[k]) : "",
                       f.units[k] == "-" ? "" : f.units[k]);
  return fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", esc(what), esc(f.model),
                     esc(p), f.valid ? fmt::format("{:.4f}", f.r2) : "-", f.points, esc(f.note));
}

}  // namespace

std::string calibration_report_html(const Calibration& c) {
  const Evaluation& ev = c.evaluation;
  const SorterBoxes& bx = ev.boxes;
  std::ostringstream o;
  o << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>Impact-test calibration: " << esc(c.name)
    << "</title><style>body{font-family:sans-serif;max-width:64em;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;font-size:90%}td,th{padding:.2em .5em;border-bottom:1px solid #ddd;text-align:left}"
       "</style></head><body>\n";
  o << "<h1>Impact-test calibration: " << esc(c.name) << "</h1>\n";
  o << fmt::format("<p>Source <code>{}</code>: {} shots, <b>{} valid</b>, {} invalid (fragment masses off by 5 % or more "
                   "of m0, section 6.4); {} energy levels, {} with enough valid shots. Sorting: {}{}. Chosen breakage "
                   "probability model: <b>{}</b> (summed R² Weibull {:.4f}, lognormal {:.4f}).</p>\n",
                   esc(c.source), ev.shots.size(), ev.n_valid, ev.n_invalid, ev.levels.size(),
                   std::count_if(ev.levels.begin(), ev.levels.end(), [](const Level& l) { return l.used; }),
                   ev.options.sorting == Sorting::one_d ? "1D vibrating sorter" : "2D sieve",
                   ev.options.to_sieve ? ", PSDs converted to 2D sieve classes (Table 6.6)" : "", c.probability,
                   c.weibull_r2_sum, c.lognormal_r2_sum);
  if (!c.notes.empty()) {
    o << "<h2>Notes</h2><ul>\n";
    for (const auto& n : c.notes) o << "<li>" << esc(n) << "</li>\n";
    o << "</ul>\n";
  }
  o << "<h2>Fits</h2>\n<table><tr><th>quantity</th><th>model</th><th>parameters</th><th>R²</th><th>points</th><th>note</th></tr>\n";
  o << fit_row("general return-fines curve", c.general);
  o << fit_row("breakage probability, all fractions", c.weibull);
  o << fit_row("breakage probability, all fractions", c.lognormal);
  o << fit_row("progeny of broken particles", c.progeny);
  for (const auto& f : c.fractions) {
    const std::string fr = bx.label(f.fraction);
    o << fit_row(fr + ": absolute fines", f.absolute_fines);
    o << fit_row(fr + ": relative fines", f.relative_fines);
    o << fit_row(fr + ": breakage probability", f.weibull);
    o << fit_row(fr + ": breakage probability", f.lognormal);
    o << fit_row(fr + ": STD of relative fines", f.fines_std);
  }
  for (const auto& t : c.tn) o << fit_row(fmt::format("t_n, n = {:.3g}", t.n), t.fit);
  o << "</table>\n";

  // relative fines per fraction (Figure 6.24) and the general curve (Figures 6.25, 6.41)
  {
    std::vector<Series> s, g;
    int k = 0;
    double smax = 0.0, smin = 1e300;
    for (const auto& f : c.fractions) {
      Series d{bx.label(f.fraction), {}, {}, false, false, k}, fit{"", {}, {}, true, false, k}, gd{bx.label(f.fraction), {}, {}, false, false, k};
      double emax = 0.0;
      for (const auto& l : ev.levels)
        if (l.used && l.fraction == f.fraction) {
          d.x.push_back(l.e_mean);
          d.y.push_back(l.rel_fines_mean);
          emax = std::max(emax, l.e_mean);
          const double sc = std::max(0.0, l.e_mean - f.e_min) / std::pow(f.x * 1e3, 2);
          gd.x.push_back(sc);
          gd.y.push_back(l.rel_fines_mean);
          if (sc > 0) {
            smax = std::max(smax, sc);
            smin = std::min(smin, sc);
          }
        }
      if (f.relative_fines.valid)
        for (double e : grid(0.0, emax * 1.05, 60, false)) {
          fit.x.push_back(e);
          fit.y.push_back(logistic_curve(e, f.relative_fines.values[0], f.relative_fines.values[1], f.relative_fines.values[2],
                                         f.relative_fines.values[3]));
        }
      s.push_back(d);
      s.push_back(fit);
      g.push_back(gd);
      ++k;
    }
    if (smax > 0.0) {
      Series gf{"eq. 6.6 fit", {}, {}, true, false, 7};
      for (double x : grid(smin * 0.5, smax * 2.0, 60, true)) {
        gf.x.push_back(x);
        gf.y.push_back(logistic_curve(x, c.general.values[0], c.general.values[1], c.general.values[2], c.general.values[3]));
      }
      g.push_back(gf);
    }
    o << "<h2>Return fines</h2>\n" << chart("Relative return fines m_RF/m0 (eq. 6.4, 6.6)", "E_cs [J/kg]", "m_RF / m0 [-]", s, false);
    o << chart("General return-fines curve", "(E_cs - E_min) / x² [J/kg/mm²]", "m_RF / m0 [-]", g, true);
  }
  // absolute fines (Figure 6.23)
  {
    std::vector<Series> s;
    int k = 0;
    for (const auto& f : c.fractions) {
      Series d{bx.label(f.fraction), {}, {}, false, false, k}, fit{"", {}, {}, true, false, k};
      double emax = 0.0;
      for (const auto& l : ev.levels)
        if (l.used && l.fraction == f.fraction) {
          d.x.push_back(l.e_mean);
          d.y.push_back(l.fines_mean * 1e3);
          emax = std::max(emax, l.e_mean);
        }
      if (f.absolute_fines.valid)
        for (double e : grid(0.0, emax * 1.05, 60, false)) {
          fit.x.push_back(e);
          fit.y.push_back(limited_growth(e, f.absolute_fines.values[0], f.absolute_fines.values[1]));
        }
      s.push_back(d);
      s.push_back(fit);
      ++k;
    }
    o << chart("Absolute return fines (eq. 6.5)", "E_cs [J/kg]", "m_RF [g]", s, false);
  }
  // variability (Figures 6.26-6.29)
  o << "<h2>Variability</h2>\n";
  {
    std::vector<Series> s;
    int k = 0;
    for (const auto& f : c.fractions) {
      std::vector<const Level*> ls;
      Series d{bx.label(f.fraction), {}, {}, false, false, k}, fit{"", {}, {}, true, false, k};
      double emax = 0.0;
      for (const auto& l : ev.levels)
        if (l.used && l.fraction == f.fraction) {
          ls.push_back(&l);
          d.x.push_back(l.e_mean);
          d.y.push_back(l.rel_fines_std);
          emax = std::max(emax, l.e_mean);
        }
      o << box_chart("Relative return fines per level, " + bx.label(f.fraction), ls);
      if (f.fines_std.valid)
        for (double e : grid(0.0, emax * 1.05, 80, false)) {
          fit.x.push_back(e);
          fit.y.push_back(emg_peak(e, f.fines_std.values[0], f.fines_std.values[1], f.fines_std.values[2], f.fines_std.values[3]));
        }
      s.push_back(d);
      s.push_back(fit);
      ++k;
    }
    o << chart("Standard deviation of relative fines (EMG peak)", "E_cs [J/kg]", "STD of m_RF/m0 [-]", s, false);
  }
  // breakage probability (Figures 6.30, 6.31)
  {
    std::vector<Series> s;
    int k = 0;
    double x_ref = 0.0;
    for (const auto& f : c.fractions) x_ref = std::max(x_ref, f.x);
    for (const auto& f : c.fractions) {
      Series d{bx.label(f.fraction), {}, {}, false, false, k}, w{k == 0 ? "Weibull (all fractions)" : "", {}, {}, true, false, k},
          ln{k == 0 ? "lognormal (all fractions)" : "", {}, {}, true, true, k};
      double emax = 0.0;
      for (const auto& l : ev.levels)
        if (l.used && l.fraction == f.fraction) {
          d.x.push_back(l.e_mean);
          d.y.push_back(l.p_broken);
          emax = std::max(emax, l.e_mean);
        }
      for (double e : grid(0.0, emax * 1.05, 60, false)) {
        const double de = e - f.e_min;
        if (c.weibull.valid) {
          const double ec = c.weibull.values[0] * std::pow(f.x / x_ref, -c.weibull.values[2]);
          w.x.push_back(e);
          w.y.push_back(de <= 0 ? 0.0 : 1.0 - std::exp(-std::pow(de / ec, c.weibull.values[1])));
        }
        if (c.lognormal.valid) {
          const double e50 = c.lognormal.values[0] * (1.0 + std::pow(c.lognormal.values[1] / (f.x * 1e3), c.lognormal.values[2]));
          const double em = c.lognormal_e_max;
          double p = 0.0;
          if (de >= em) p = 1.0;
          else if (de > 0) p = 0.5 * (1.0 + std::erf((std::log(em * de / (em - de)) - std::log(e50)) / (std::sqrt(2.0) * c.lognormal.values[3])));
          ln.x.push_back(e);
          ln.y.push_back(p);
        }
      }
      s.push_back(d);
      s.push_back(w);
      s.push_back(ln);
      ++k;
    }
    o << "<h2>Breakage probability</h2>\n"
      << chart("Breakage probability (eq. 6.7: 10 % mass loss)", "E_cs [J/kg]", "P [-]", s, false);
  }
  // t_n (Figures 6.32, 6.33)
  {
    std::vector<Series> s;
    int k = 0;
    for (const auto& t : c.tn) {
      Series d{fmt::format("t_{:.3g}", t.n), {}, {}, false, false, k}, fit{"", {}, {}, true, false, k};
      double emax = 0.0;
      for (const auto& l : ev.levels)
        if (l.used)
          for (std::size_t q = 0; q < l.tn_n.size(); ++q)
            if (std::abs(l.tn_n[q] / t.n - 1.0) < 0.03) {
              d.x.push_back(l.e_mean);
              d.y.push_back(l.tn_mean[q]);
              emax = std::max(emax, l.e_mean);
            }
      if (t.fit.valid)
        for (double e : grid(0.0, emax * 1.05, 60, false)) {
          fit.x.push_back(e);
          fit.y.push_back(limited_growth(e, t.fit.values[0], t.fit.values[1]));
        }
      s.push_back(d);
      s.push_back(fit);
      ++k;
    }
    o << "<h2>t<sub>n</sub> curves (Table 6.7)</h2>\n" << chart("t_n over E_cs (eq. 2.37)", "E_cs [J/kg]", "t_n [-]", s, false);
  }
  // PSD after impact and replacement probabilities (Figures 6.20-6.22, 6.40, 10.3)
  o << "<h2>PSD after impact and replacement probabilities</h2>\n";
  for (const auto& f : c.fractions) {
    std::vector<Series> s;
    const auto& t = f.replacement;
    for (std::size_t q = 0; q < t.n_classes(); ++q) {
      const std::size_t b = f.fraction - q;
      Series d{bx.label(b), {}, {}, false, false, static_cast<int>(q)}, line{"", {}, {}, true, false, static_cast<int>(q)};
      for (const auto& l : ev.levels)
        if (l.used && l.fraction == f.fraction) {
          d.x.push_back(l.e_mean);
          d.y.push_back(l.psd_mean(static_cast<Eigen::Index>(b)));
        }
      for (std::size_t kn = 0; kn < t.energy().size(); ++kn) {
        line.x.push_back(t.energy()[kn]);
        line.y.push_back(t.probability()(static_cast<Eigen::Index>(kn), static_cast<Eigen::Index>(q)));
      }
      s.push_back(d);
      s.push_back(line);
    }
    o << chart("Initial fraction " + bx.label(f.fraction) + ": mean PSD (points), replacement table (lines)", "E_cs [J/kg]",
               "mass fraction / probability [-]", s, false);
  }
  // levels
  o << "<h2>Energy levels</h2>\n<table><tr><th>batch</th><th>fraction</th><th>level</th><th>valid</th><th>invalid</th>"
       "<th>v [m/s]</th><th>E_cs [J/kg]</th><th>m0 [g]</th><th>m_RF/m0</th><th>STD</th><th>P broken</th><th>used</th></tr>\n";
  for (const auto& l : ev.levels)
    o << fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.2f} ± {:.2f}</td><td>{:.1f}</td>"
                     "<td>{:.2f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.3f}</td><td>{}</td></tr>\n",
                     esc(l.batch), bx.label(l.fraction), esc(l.key), l.shots.size(), l.n_invalid, l.v_mean, l.v_std, l.e_mean,
                     l.m0_mean * 1e3, l.rel_fines_mean, l.rel_fines_std, l.p_broken, l.used ? "yes" : "no");
  o << "</table>\n";
  // invalid shots
  o << fmt::format("<h2>Invalid shots ({})</h2>\n<p>", ev.n_invalid);
  std::size_t listed = 0;
  for (std::size_t i = 0; i < ev.shots.size() && listed < 500; ++i)
    if (!ev.shots[i].valid) {
      o << fmt::format("{}{} ({:+.1f} %)", listed ? ", " : "", esc(ev.shots[i].id), 100.0 * ev.shots[i].deviation);
      ++listed;
    }
  o << (ev.n_invalid > listed ? ", ..." : "") << "</p>\n</body></html>\n";
  return o.str();
}

}  // namespace st::calibration
