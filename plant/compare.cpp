#include "plant/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/text.hpp"

namespace st::plant {

namespace {
constexpr std::size_t kPlant = std::numeric_limits<std::size_t>::max();
double tph(double kg_s) { return kg_s * 3.6; }

double value_of(const Forecast& f, std::size_t unit) { return unit == kPlant ? f.return_fines : f.units.at(unit).fines_made; }
const std::vector<double>* draws_of(const Forecast& f, std::size_t unit) {
  if (!f.intervals) return nullptr;
  return unit == kPlant ? &f.intervals->return_fines_draws : &f.intervals->fines_made_draws.at(unit);
}
std::optional<Interval> interval_of(const Forecast& f, std::size_t unit) {
  if (!f.intervals) return std::nullopt;
  return unit == kPlant ? f.intervals->return_fines : f.intervals->fines_made.at(unit);
}
std::string interval_text(const std::optional<Interval>& iv) {
  return iv ? fmt::format("[{:.3f}, {:.3f}]", tph(iv->lo), tph(iv->hi)) : std::string("exact");
}
}  // namespace

Interval difference_interval(const Forecast& a, const Forecast& b, std::size_t unit, double level) {
  const std::vector<double>* da = draws_of(a, unit);
  const std::vector<double>* db = draws_of(b, unit);
  const double va = value_of(a, unit), vb = value_of(b, unit);
  if (!da && !db) return {va - vb, va - vb};
  const std::size_t n = da && db ? std::min(da->size(), db->size()) : (da ? da->size() : db->size());
  std::vector<double> d(n);
  for (std::size_t k = 0; k < n; ++k) d[k] = (da ? (*da)[k] : va) - (db ? (*db)[k] : vb);
  return percentile_interval(std::move(d), level);
}

DeviceComparison compare_devices(const std::string& node, std::vector<std::string> labels, std::vector<Forecast> forecasts) {
  if (forecasts.empty() || labels.size() != forecasts.size()) throw std::invalid_argument("compare_devices: one label per forecast");
  DeviceComparison c;
  c.node = node;
  c.labels = std::move(labels);
  c.forecasts = std::move(forecasts);
  const auto& units = c.forecasts.front().units;
  const auto it = std::find_if(units.begin(), units.end(), [&](const UnitForecast& u) { return u.name == node; });
  if (it == units.end()) throw std::invalid_argument("compare: no unit '" + node + "' in the flowsheet");
  c.unit = static_cast<std::size_t>(it - units.begin());
  for (const Forecast& f : c.forecasts) {
    if (f.units.size() != units.size() || f.units[c.unit].name != node)
      throw std::invalid_argument("compare: the options' flowsheets differ in their units");
    if (f.intervals) c.level = f.intervals->level;
  }
  for (std::size_t i = 1; i < c.forecasts.size(); ++i)
    if (c.forecasts[i].return_fines < c.forecasts[c.best].return_fines) c.best = i;
  const Forecast& best = c.forecasts[c.best];
  for (std::size_t i = 0; i < c.forecasts.size(); ++i) {
    const Forecast& f = c.forecasts[i];
    c.plant_difference.push_back(difference_interval(f, best, kPlant, c.level));
    c.node_difference.push_back(difference_interval(f, best, c.unit, c.level));
  }
  const double pct = 100.0 * c.level;
  std::vector<std::string> tied;
  for (std::size_t i = 0; i < c.forecasts.size(); ++i)
    if (i != c.best && !(c.plant_difference[i].lo > 0.0)) tied.push_back(c.labels[i]);
  for (std::size_t i = 0; i < c.forecasts.size(); ++i) {
    const Interval& p = c.plant_difference[i];
    const Interval& n = c.node_difference[i];
    std::string v;
    if (i == c.best) {
      v = "lowest plant return fines";
      if (!tied.empty()) {
        std::string who;
        for (const auto& t : tied) who += (who.empty() ? "" : ", ") + t;
        v += fmt::format(" (not separated at {:.0f} % from {})", pct, who);
      }
    } else if (p.lo > 0.0) {
      v = fmt::format("more plant return fines than {}: +{:.3f} t/h {}", c.labels[c.best], tph(c.forecasts[i].return_fines - best.return_fines),
                      p.hi > p.lo ? fmt::format("[{:.3f}, {:.3f}]", tph(p.lo), tph(p.hi)) : std::string("(exact)"));
    } else {
      v = fmt::format("plant return fines not separated from {} at {:.0f} % (difference [{:.3f}, {:.3f}] t/h)", c.labels[c.best], pct, tph(p.lo), tph(p.hi));
    }
    if (i != c.best)
      v += n.lo > 0.0   ? fmt::format("; more fines at {}", node)
           : n.hi < 0.0 ? fmt::format("; fewer fines at {}", node)
                        : fmt::format("; fines at {} not separated", node);
    c.verdicts.push_back(v);
  }
  return c;
}

void print_device_comparison(std::ostream& out, const DeviceComparison& c) {
  const double pct = 100.0 * c.level;
  out << fmt::format("Transfer devices at {} ({:.0f} % intervals; exact: no estimated matrix)\n\n", c.node, pct);
  out << fmt::format("{:<40} {:>10} {:>20} {:>12} {:>20} {:>14}\n", "option", "fines t/h", "interval", "ret. t/h", "interval", "cost EUR/a");
  for (std::size_t i = 0; i < c.forecasts.size(); ++i) {
    const Forecast& f = c.forecasts[i];
    out << fmt::format("{:<40} {:>10.3f} {:>20} {:>12.3f} {:>20} {:>14.0f}\n", c.labels[i], tph(f.units[c.unit].fines_made),
                       interval_text(interval_of(f, c.unit)), tph(f.return_fines), interval_text(interval_of(f, kPlant)), f.cost_per_year);
  }
  out << "\nVerdicts (a difference counts only where its interval excludes zero)\n";
  for (std::size_t i = 0; i < c.forecasts.size(); ++i) out << fmt::format("  {:<38} {}\n", c.labels[i], c.verdicts[i]);
}

void write_device_comparison_csv(const std::string& path, const DeviceComparison& c) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "option,node,fines_made_t_per_h,fines_made_lo_t_per_h,fines_made_hi_t_per_h,return_fines_t_per_h,return_fines_lo_t_per_h,"
         "return_fines_hi_t_per_h,cost_eur_per_year,difference_to_best_lo_t_per_h,difference_to_best_hi_t_per_h,verdict\n";
    auto opt = [](const std::optional<Interval>& iv, bool hi) { return iv ? fmt::format("{}", tph(hi ? iv->hi : iv->lo)) : std::string(); };
    for (std::size_t i = 0; i < c.forecasts.size(); ++i) {
      const Forecast& f = c.forecasts[i];
      const auto ni = interval_of(f, c.unit), pi = interval_of(f, kPlant);
      o << fmt::format("\"{}\",{},{},{},{},{},{},{},{},{},{},\"{}\"\n", c.labels[i], c.node, tph(f.units[c.unit].fines_made), opt(ni, false), opt(ni, true),
                       tph(f.return_fines), opt(pi, false), opt(pi, true), f.cost_per_year, tph(c.plant_difference[i].lo), tph(c.plant_difference[i].hi),
                       c.verdicts[i]);
    }
  });
}

void write_device_comparison_html(const std::string& path, const DeviceComparison& c) {
  using core::html_escape;
  core::write_file_atomically(path, [&](std::ostream& o) {
    const double pct = 100.0 * c.level;
    o << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Transfer devices at " << html_escape(c.node)
      << "</title>\n<style>body{font-family:sans-serif;max-width:64em;margin:2em auto;color:#222}"
         "table{border-collapse:collapse}td,th{padding:.2em .6em;border-bottom:1px solid #ddd;text-align:right}"
         "td:first-child,th:first-child,td:last-child{text-align:left}</style></head><body>\n";
    o << "<h1>Transfer devices at " << html_escape(c.node) << ": " << html_escape(c.forecasts.front().name) << "</h1>\n";
    o << fmt::format("<p>The same feed through each option. Intervals: {:.0f} %, from bootstrap draws of the DEM matrices' fed "
                     "particles, solved through the flowsheet (exact: analytic matrices). A verdict counts only where the interval "
                     "of the difference to the best option excludes zero.</p>\n", pct);
    o << "<table><tr><th>option</th><th>fines made at the node t/h</th><th>interval</th><th>plant return fines t/h</th><th>interval</th>"
         "<th>cost EUR/a</th><th>verdict</th></tr>\n";
    for (std::size_t i = 0; i < c.forecasts.size(); ++i) {
      const Forecast& f = c.forecasts[i];
      o << fmt::format("<tr><td>{}</td><td>{:.3f}</td><td>{}</td><td>{:.3f}</td><td>{}</td><td>{:.0f}</td><td>{}</td></tr>\n", html_escape(c.labels[i]),
                       tph(f.units[c.unit].fines_made), interval_text(interval_of(f, c.unit)), tph(f.return_fines),
                       interval_text(interval_of(f, kPlant)), f.cost_per_year, html_escape(c.verdicts[i]));
    }
    o << "</table>\n";
    // two panels of horizontal bars with error bars
    auto panel = [&](const std::string& title, std::size_t unit) {
      double vmax = 0.0;
      for (const Forecast& f : c.forecasts) {
        vmax = std::max(vmax, tph(value_of(f, unit)));
        if (const auto iv = interval_of(f, unit)) vmax = std::max(vmax, tph(iv->hi));
      }
      const int bh = 24, left = 260, width = 420;
      o << "<h2>" << html_escape(title) << "</h2>\n";
      o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n", left + width + 110,
                       static_cast<int>(c.forecasts.size()) * bh + 10);
      for (std::size_t i = 0; i < c.forecasts.size(); ++i) {
        const double v = tph(value_of(c.forecasts[i], unit));
        const double w = vmax > 0 ? width * v / vmax : 0.0;
        const int y = static_cast<int>(i) * bh + 4;
        o << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"12\">{}</text>", left - 6, y + 14, html_escape(c.labels[i]));
        o << fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{:.1f}\" height=\"{}\" fill=\"{}\"/>", left, y, w, bh - 8,
                         i == c.best ? "#2b8cd9" : "#d9822b");
        double label_x = left + w + 4;
        if (const auto iv = interval_of(c.forecasts[i], unit); iv && vmax > 0) {
          const double x0 = left + width * tph(iv->lo) / vmax, x1 = left + width * tph(iv->hi) / vmax, ym = y + (bh - 8) / 2.0;
          o << fmt::format("<path class=\"error-bar\" d=\"M{0:.1f},{1:.1f}H{2:.1f}M{0:.1f},{3:.1f}V{4:.1f}M{2:.1f},{3:.1f}V{4:.1f}\" stroke=\"#222\"/>",
                           x0, ym, x1, ym - 4, ym + 4);
          label_x = std::max(label_x, x1 + 4);
        }
        o << fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"12\">{:.3f}</text>\n", label_x, y + 14, v);
      }
      o << "</svg>\n";
    };
    panel("Fines made at " + c.node + " (t/h)", c.unit);
    panel("Plant return fines (t/h)", kPlant);
    o << "</body></html>\n";
  });
}

}  // namespace st::plant
