#include "plant/forecast.hpp"

#include "core/text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/atomic_file.hpp"
#include "plant/units.hpp"

namespace st::plant {

namespace {
double tph(double kg_s) { return kg_s * 3.6; }

using core::html_escape;
using core::json_escape;
}  // namespace

Forecast make_forecast(const Flowsheet& fs, const SteadyState& s) {
  Forecast f;
  f.name = fs.name();
  f.iterations = s.iterations;
  f.residual = s.residual;
  f.solver = s.solver;
  const auto& c = fs.classes();
  for (std::size_t i = 0; i < c.size(); ++i) f.class_labels.push_back(c.label(i));
  const std::size_t n = fs.units().size();
  // every tonne received by a sink has one origin: the maker of fines, the screen that misplaced coarse,
  // or the sink itself for coarse that reached it unscreened
  Eigen::VectorXd returned_by_origin = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  Eigen::VectorXd coarse_by_origin = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  Eigen::VectorXd charged_mass = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.size()));
  for (std::size_t u = 0; u < n; ++u) {
    const Unit& unit = *fs.units()[u];
    if (const Stream* rf = unit.received_return_fines()) {
      f.return_fines += rf->total();
      returned_by_origin += rf->fines_origin.rowwise().sum();
      coarse_by_origin += rf->misplaced.rowwise().sum();
      coarse_by_origin(static_cast<Eigen::Index>(u)) += rf->unmarked_coarse().sum();
    }
    if (const Stream* ch = unit.charged()) {
      f.charged += ch->total();
      f.fines_charged += ch->fines();
      charged_mass += ch->mass;
    }
  }
  for (std::size_t u = 0; u < n; ++u) {
    const Unit& unit = *fs.units()[u];
    UnitForecast uf;
    uf.name = unit.name();
    uf.type = unit.type();
    for (std::size_t e : fs.inlet_edges(u)) uf.inflow += s.edge[e].total();
    for (std::size_t k = 0; k < s.outlets[u].size(); ++k) {
      uf.outflow += s.outlets[u][k].total();
      if (fs.outlet_edge(u, k) < 0) f.spilled += s.outlets[u][k].total();
    }
    if (unit.is_source()) f.produced += uf.outflow;
    else f.degradation_fines += unit.fines_made();
    uf.fines_made = unit.fines_made();
    uf.fines_returned = returned_by_origin(static_cast<Eigen::Index>(u));
    uf.coarse_returned = coarse_by_origin(static_cast<Eigen::Index>(u));
    Stream shown = Stream::empty(c, n);
    if (!s.outlets[u].empty()) shown = s.outlets[u][0];
    else
      for (std::size_t e : fs.inlet_edges(u)) shown.add(s.edge[e]);
    if (const Stream* ch = unit.charged()) shown = *ch;
    const Eigen::VectorXd psd = shown.psd();
    uf.psd.assign(psd.data(), psd.data() + psd.size());
    uf.details = unit.details();
    f.units.push_back(std::move(uf));
  }
  const double out = f.charged + f.return_fines + f.spilled;
  f.mass_balance_error = f.produced > 0.0 ? std::abs(f.produced - out) / f.produced : 0.0;
  f.cost_per_year = f.return_fines * fs.economics().operating_time * fs.economics().return_fines_cost;
  f.energy_per_year = f.return_fines * fs.economics().operating_time * fs.economics().resintering_energy;
  const double ct = charged_mass.sum();
  for (Eigen::Index i = 0; i < charged_mass.size(); ++i) f.charged_psd.push_back(ct > 0.0 ? charged_mass(i) / ct : 0.0);
  return f;
}

void print_forecast(std::ostream& out, const Forecast& f) {
  out << fmt::format("Return-fines forecast: {}\n\n", f.name);
  out << fmt::format("{:<18} {:<14} {:>9} {:>9} {:>10} {:>10} {:>8} {:>7}\n", "unit", "type", "in t/h", "out t/h",
                     "fines t/h", "ret. t/h", "kg/t ch.", "share");
  const double ch_t = tph(f.charged);
  for (const auto& u : f.units) {
    const double share = f.return_fines > 0.0 ? (u.fines_returned + u.coarse_returned) / f.return_fines : 0.0;
    out << fmt::format("{:<18} {:<14} {:>9.2f} {:>9.2f} {:>10.3f} {:>10.3f} {:>8.2f} {:>6.1f}%\n", u.name, u.type,
                       tph(u.inflow), tph(u.outflow), tph(u.fines_made), tph(u.fines_returned + u.coarse_returned),
                       ch_t > 0.0 ? tph(u.fines_made) / ch_t * 1000.0 : 0.0, 100.0 * share);
  }
  out << "\nPlant totals\n";
  out << fmt::format("  sinter produced            {:10.2f} t/h\n", tph(f.produced));
  out << fmt::format("  charged to blast furnaces  {:10.2f} t/h\n", tph(f.charged));
  out << fmt::format("  return fines               {:10.2f} t/h  ({:.2f} % of production, {:.1f} kg/t charged)\n",
                     tph(f.return_fines), f.produced > 0 ? 100.0 * f.return_fines / f.produced : 0.0,
                     f.charged > 0 ? 1000.0 * f.return_fines / f.charged : 0.0);
  out << fmt::format("  fines made along the path  {:10.2f} t/h  ({:.1f} kg/t charged)\n", tph(f.degradation_fines),
                     f.charged > 0 ? 1000.0 * f.degradation_fines / f.charged : 0.0);
  out << fmt::format("  fines charged (misplaced)  {:10.2f} t/h  ({:.2f} % of the charge)\n", tph(f.fines_charged),
                     f.charged > 0 ? 100.0 * f.fines_charged / f.charged : 0.0);
  if (f.spilled > 0) out << fmt::format("  spilled (bunker overflow)  {:10.2f} t/h\n", tph(f.spilled));
  out << fmt::format("  cost of return fines       {:10.0f} EUR/a\n", f.cost_per_year);
  out << fmt::format("  re-sintering energy        {:10.1f} TJ/a\n", f.energy_per_year / 1e12);
  out << fmt::format("  mass balance error         {:10.2e} (relative)\n", f.mass_balance_error);
  out << fmt::format("  steady solver              {} sweep(s), {}, tear residual {:.2e}\n", f.iterations,
                     f.solver, f.residual);
}

void write_forecast_csv(const std::string& path, const Forecast& f) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "unit,type,inflow_t_per_h,outflow_t_per_h,fines_made_t_per_h,returned_t_per_h,coarse_misplaced_t_per_h,"
         "fines_made_kg_per_t_charged,share_of_return_fines";
    for (const auto& l : f.class_labels) o << ",psd " << l;
    o << "\n";
    for (const auto& u : f.units) {
      o << fmt::format("{},{},{},{},{},{},{},{},{}", u.name, u.type, tph(u.inflow),
                       tph(u.outflow), tph(u.fines_made), tph(u.fines_returned), tph(u.coarse_returned),
                       f.charged > 0 ? 1000.0 * u.fines_made / f.charged : 0.0,
                       f.return_fines > 0 ? (u.fines_returned + u.coarse_returned) / f.return_fines : 0.0);
      for (double x : u.psd) o << fmt::format(",{}", x);
      o << "\n";
    }
  });
}

void write_streams_csv(const std::string& path, const Flowsheet& fs, const SteadyState& s) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    const auto& c = fs.classes();
    o << "from,port,to,mass_flow_t_per_h,fines_t_per_h,temperature_degC";
    for (std::size_t i = 0; i < c.size(); ++i) o << ",t_per_h " << c.label(i);
    o << "\n";
    for (std::size_t u = 0; u < fs.units().size(); ++u) {
      const auto outs = fs.units()[u]->outlets();
      for (std::size_t k = 0; k < s.outlets[u].size(); ++k) {
        const long e = fs.outlet_edge(u, k);
        const Stream& st = s.outlets[u][k];
        o << fmt::format("{},{},{},{},{},{}", fs.units()[u]->name(), outs[k],
                         e >= 0 ? fs.units()[fs.edges()[static_cast<std::size_t>(e)].to]->name() : std::string("(spill)"),
                         tph(st.total()), tph(st.fines()), st.temperature - 273.15);
        for (Eigen::Index i = 0; i < st.mass.size(); ++i) o << fmt::format(",{}", tph(st.mass(i)));
        o << "\n";
      }
    }
  });
}

void write_forecast_json(const std::string& path, const Forecast& f) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "{\n  \"name\": \"" << json_escape(f.name) << "\",\n  \"units_of_measure\": \"t/h, EUR/a, TJ/a\",\n";
    o << "  \"classes\": [";
    for (std::size_t i = 0; i < f.class_labels.size(); ++i) o << (i ? ", " : "") << '"' << json_escape(f.class_labels[i]) << '"';
    o << "],\n  \"totals\": {";
    o << fmt::format("\"produced_t_per_h\": {}, \"charged_t_per_h\": {}, \"return_fines_t_per_h\": {}, "
                     "\"return_fines_percent\": {}, \"fines_made_t_per_h\": {}, \"fines_charged_t_per_h\": {}, "
                     "\"spilled_t_per_h\": {}, \"cost_eur_per_year\": {}, \"energy_tj_per_year\": {}, "
                     "\"mass_balance_error\": {}, \"iterations\": {}, \"tear_residual\": {}, \"steady_method\": \"{}\"",
                     tph(f.produced), tph(f.charged), tph(f.return_fines),
                     f.produced > 0 ? 100 * f.return_fines / f.produced : 0.0, tph(f.degradation_fines),
                     tph(f.fines_charged), tph(f.spilled), f.cost_per_year, f.energy_per_year / 1e12,
                     f.mass_balance_error, f.iterations, f.residual, json_escape(f.solver));
    o << "},\n  \"units\": [\n";
    for (std::size_t k = 0; k < f.units.size(); ++k) {
      const auto& u = f.units[k];
      o << fmt::format("    {{\"name\": \"{}\", \"type\": \"{}\", \"inflow_t_per_h\": {}, \"outflow_t_per_h\": {}, "
                       "\"fines_made_t_per_h\": {}, \"fines_returned_t_per_h\": {}, \"coarse_misplaced_t_per_h\": {}, \"psd\": [",
                       json_escape(u.name), json_escape(u.type), tph(u.inflow), tph(u.outflow), tph(u.fines_made),
                       tph(u.fines_returned), tph(u.coarse_returned));
      for (std::size_t i = 0; i < u.psd.size(); ++i) o << (i ? ", " : "") << fmt::format("{}", u.psd[i]);
      o << "], \"details\": {";
      for (std::size_t i = 0; i < u.details.size(); ++i)
        o << (i ? ", " : "") << '"' << json_escape(u.details[i].first) << "\": \"" << json_escape(u.details[i].second) << '"';
      o << "}}" << (k + 1 < f.units.size() ? "," : "") << "\n";
    }
    o << "  ]\n}\n";
  });
}

void write_forecast_html(const std::string& path, const Forecast& f) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << html_escape(f.name)
      << "</title>\n<style>body{font-family:sans-serif;max-width:60em;margin:2em auto;color:#222}"
         "table{border-collapse:collapse}td,th{padding:.2em .6em;border-bottom:1px solid #ddd;text-align:right}"
         "td:first-child,th:first-child{text-align:left}</style></head><body>\n";
    o << "<h1>Return-fines forecast: " << html_escape(f.name) << "</h1>\n";
    o << fmt::format("<p>Sinter produced <b>{:.1f} t/h</b>, charged <b>{:.1f} t/h</b>, return fines <b>{:.2f} t/h "
                     "({:.2f} %)</b>. Cost <b>{:.0f} EUR/a</b>, re-sintering energy <b>{:.1f} TJ/a</b>.</p>\n",
                     tph(f.produced), tph(f.charged), tph(f.return_fines),
                     f.produced > 0 ? 100 * f.return_fines / f.produced : 0.0, f.cost_per_year, f.energy_per_year / 1e12);
    // bar chart: return fines by origin
    std::vector<std::pair<std::string, double>> bars;
    for (const auto& u : f.units) {
      const double v = u.fines_returned + u.coarse_returned;
      if (v > 0.0) bars.emplace_back(u.name, tph(v));
    }
    std::sort(bars.begin(), bars.end(), [](auto& a, auto& b) { return a.second > b.second; });
    double vmax = 0.0;
    for (const auto& b : bars) vmax = std::max(vmax, b.second);
    const int bh = 22, left = 160, width = 420;
    o << "<h2>Return fines by origin (t/h)</h2>\n";
    o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n", left + width + 80,
                     static_cast<int>(bars.size()) * bh + 10);
    for (std::size_t i = 0; i < bars.size(); ++i) {
      const double w = vmax > 0 ? width * bars[i].second / vmax : 0.0;
      const int y = static_cast<int>(i) * bh + 4;
      o << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"12\">{}</text>", left - 6, y + 14,
                       html_escape(bars[i].first));
      o << fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{:.1f}\" height=\"{}\" fill=\"#d9822b\"/>", left, y, w, bh - 6);
      o << fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"12\">{:.2f}</text>\n", left + w + 4, y + 14, bars[i].second);
    }
    o << "</svg>\n";
    // PSD chart at the main points: sources, bunkers, blast furnaces (charged)
    o << "<h2>PSD at the main points (mass %)</h2>\n";
    std::vector<const UnitForecast*> shown;
    for (const auto& u : f.units)
      if (u.type == "sinter_plant" || u.type == "bunker" || u.type == "blast_furnace" || u.type == "cooler") shown.push_back(&u);
    const int W = 560, H = 260, L = 50, B = 40;
    const std::size_t nc = f.class_labels.size();
    o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n", W + 160, H + B + 10);
    o << fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#000\"/>", L, H, W, H);
    o << fmt::format("<line x1=\"{}\" y1=\"10\" x2=\"{}\" y2=\"{}\" stroke=\"#000\"/>", L, L, H);
    double pmax = 0.0;
    for (const auto* u : shown)
      for (double x : u->psd) pmax = std::max(pmax, x);
    pmax = std::max(0.05, std::ceil(pmax * 20.0) / 20.0);
    for (int t = 0; t <= 4; ++t) {
      const double y = H - (H - 10) * t / 4.0;
      o << fmt::format("<text x=\"{}\" y=\"{:.0f}\" text-anchor=\"end\" font-size=\"11\">{:.0f}</text>", L - 4, y + 4, 100.0 * pmax * t / 4.0);
    }
    auto xpos = [&](std::size_t i) { return L + (W - L) * (static_cast<double>(nc - 1 - i) + 0.5) / static_cast<double>(nc); };
    for (std::size_t i = 0; i < nc; ++i)
      o << fmt::format("<text x=\"{:.0f}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\">{}</text>", xpos(i), H + 16,
                       html_escape(f.class_labels[i]));
    const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
    for (std::size_t k = 0; k < shown.size(); ++k) {
      std::string pts;
      for (std::size_t i = 0; i < nc; ++i)
        pts += fmt::format("{:.1f},{:.1f} ", xpos(i), H - (H - 10) * shown[k]->psd[i] / pmax);
      o << fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"2\" points=\"{}\"/>", colors[k % 8], pts);
      o << fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\" fill=\"{}\">{}</text>\n", W + 10, 20 + 16 * static_cast<int>(k),
                       colors[k % 8], html_escape(shown[k]->name));
    }
    o << "</svg>\n<h2>Units</h2>\n<table><tr><th>unit</th><th>type</th><th>in t/h</th><th>out t/h</th><th>fines made t/h</th>"
         "<th>returned t/h</th><th>share %</th></tr>\n";
    for (const auto& u : f.units)
      o << fmt::format("<tr><td>{}</td><td>{}</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.1f}</td></tr>\n",
                       html_escape(u.name), u.type, tph(u.inflow), tph(u.outflow), tph(u.fines_made),
                       tph(u.fines_returned + u.coarse_returned),
                       f.return_fines > 0 ? 100 * (u.fines_returned + u.coarse_returned) / f.return_fines : 0.0);
    o << "</table>\n</body></html>\n";
  });
}

void print_comparison(std::ostream& out, const std::vector<std::string>& labels, const std::vector<Forecast>& fs) {
  out << fmt::format("{:<34}", "");
  for (const auto& l : labels) out << fmt::format(" {:>16}", l.size() > 16 ? l.substr(l.size() - 16) : l);
  out << "\n";
  auto row = [&](const std::string& name, auto get, const char* f) {
    out << fmt::format("{:<34}", name);
    for (const auto& x : fs) out << fmt::format(fmt::runtime(f), get(x));
    out << "\n";
  };
  row("return fines [t/h]", [](const Forecast& x) { return tph(x.return_fines); }, " {:>16.3f}");
  row("return fines [% of production]", [](const Forecast& x) { return x.produced > 0 ? 100 * x.return_fines / x.produced : 0.0; }, " {:>16.3f}");
  row("fines made along the path [t/h]", [](const Forecast& x) { return tph(x.degradation_fines); }, " {:>16.3f}");
  row("charged [t/h]", [](const Forecast& x) { return tph(x.charged); }, " {:>16.2f}");
  row("cost [EUR/a]", [](const Forecast& x) { return x.cost_per_year; }, " {:>16.0f}");
  row("re-sintering energy [TJ/a]", [](const Forecast& x) { return x.energy_per_year / 1e12; }, " {:>16.2f}");
  // per-unit fines made, for units present in the first forecast
  out << "fines made per unit [t/h]\n";
  for (std::size_t u = 0; u < fs.front().units.size(); ++u) {
    const std::string& name = fs.front().units[u].name;
    out << fmt::format("  {:<32}", name);
    for (const auto& x : fs) {
      auto it = std::find_if(x.units.begin(), x.units.end(), [&](const UnitForecast& v) { return v.name == name; });
      out << (it == x.units.end() ? fmt::format(" {:>16}", "-") : fmt::format(" {:>16.3f}", tph(it->fines_made)));
    }
    out << "\n";
  }
}

}  // namespace st::plant
