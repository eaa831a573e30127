#include "plant/forecast.hpp"

#include "core/text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <sstream>

#include "core/atomic_file.hpp"
#include "plant/transfer.hpp"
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
  f.coupling_iterations = s.coupling_iterations;
  f.coupling_drift = s.coupling_drift;
  f.coupling_node = s.coupling_node;
  f.coupling_converged = s.coupling_converged;
  f.inflow_dependent = s.inflow_dependent;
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
    if (const auto sources = unit.breakage_sources(); sources.size() == 1)  // one matrix: its impacts
      if (const ImpactSpectrum* sp = sources.front()->spectrum()) uf.spectrum = *sp;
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

Interval percentile_interval(std::vector<double> d, double level) {
  if (d.empty()) return {};
  std::sort(d.begin(), d.end());
  auto q = [&](double p) {
    const double h = p * static_cast<double>(d.size() - 1);
    const auto k = static_cast<std::size_t>(std::floor(h));
    return k + 1 < d.size() ? d[k] + (h - static_cast<double>(k)) * (d[k + 1] - d[k]) : d.back();
  };
  return {q(0.5 * (1.0 - level)), q(0.5 * (1.0 + level))};
}

void add_intervals(Flowsheet& fs, Forecast& f, const IntervalOptions& o) {
  std::vector<std::pair<std::size_t, MatrixSource*>> sources;
  for (std::size_t u = 0; u < fs.units().size(); ++u)
    for (MatrixSource* m : fs.units()[u]->breakage_sources())
      if (m->uncertain()) sources.emplace_back(u, m);
  if (sources.empty() || o.samples <= 0) return;
  // the estimates come back whatever happens (a draw that fails to solve is an error of the whole forecast)
  struct Restore {
    std::vector<std::pair<std::size_t, MatrixSource*>>& s;
    ~Restore() {
      for (auto& [u, m] : s) m->draw(nullptr);
    }
  } restore{sources};
  ForecastIntervals iv;
  iv.samples = o.samples;
  iv.level = o.level;
  iv.seed = o.seed;
  for (const auto& [u, m] : sources)
    if (iv.sources.empty() || iv.sources.back() != fs.units()[u]->name()) iv.sources.push_back(fs.units()[u]->name());
  const std::size_t n = f.units.size();
  std::vector<double> degradation, fines_charged;
  std::vector<std::vector<double>> returned(n);
  iv.fines_made_draws.assign(n, {});
  for (int k = 0; k < o.samples; ++k) {
    std::uint32_t own = 0;  // the source's place among its unit's
    for (std::size_t q = 0; q < sources.size(); ++q) {
      const auto& [u, m] = sources[q];
      own = q > 0 && sources[q - 1].first == u ? own + 1 : 0;
      // one stream per (draw, unit, the unit's source): a draw does not depend on which other units are uncertain
      std::seed_seq seq{o.seed, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(u), own};
      std::mt19937 rng(seq);
      m->draw(&rng);
    }
    const Forecast d = make_forecast(fs, fs.solve_current());
    iv.return_fines_draws.push_back(d.return_fines);
    degradation.push_back(d.degradation_fines);
    fines_charged.push_back(d.fines_charged);
    for (std::size_t u = 0; u < n; ++u) {
      iv.fines_made_draws[u].push_back(d.units[u].fines_made);
      returned[u].push_back(d.units[u].fines_returned + d.units[u].coarse_returned);
    }
  }
  for (auto& [u, m] : sources) m->draw(nullptr);
  fs.solve_current();  // the units' state back at the estimates (no rebuilds: they were decided before the draws)
  iv.return_fines = percentile_interval(iv.return_fines_draws, o.level);
  iv.degradation_fines = percentile_interval(degradation, o.level);
  iv.fines_charged = percentile_interval(fines_charged, o.level);
  // cost and energy are proportional to the return fines
  const double hours = fs.economics().operating_time;
  iv.cost_per_year = {iv.return_fines.lo * hours * fs.economics().return_fines_cost, iv.return_fines.hi * hours * fs.economics().return_fines_cost};
  iv.energy_per_year = {iv.return_fines.lo * hours * fs.economics().resintering_energy,
                        iv.return_fines.hi * hours * fs.economics().resintering_energy};
  for (std::size_t u = 0; u < n; ++u) {
    iv.fines_made.push_back(percentile_interval(iv.fines_made_draws[u], o.level));
    iv.returned.push_back(percentile_interval(returned[u], o.level));
  }
  f.intervals = std::move(iv);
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
  if (f.inflow_dependent)
    out << fmt::format("  two-way coupling           {} solve(s), largest inflow drift of a DEM matrix {:.3g} % ({}){}\n", f.coupling_iterations,
                       100.0 * f.coupling_drift, f.coupling_node,
                       f.coupling_converged ? "" : ": NOT within rebuild_drift after steady.coupling_iterations");
  if (f.intervals) {
    const ForecastIntervals& iv = *f.intervals;
    std::string who;
    for (const auto& s : iv.sources) who += (who.empty() ? "" : ", ") + s;
    out << fmt::format("\n{:.0f} % intervals ({} bootstrap draws of the DEM matrices of {}, seed {})\n", 100.0 * iv.level, iv.samples, who, iv.seed);
    out << fmt::format("  return fines               {:10.2f} t/h  [{:.2f}, {:.2f}]\n", tph(f.return_fines), tph(iv.return_fines.lo),
                       tph(iv.return_fines.hi));
    out << fmt::format("  fines made along the path  {:10.2f} t/h  [{:.2f}, {:.2f}]\n", tph(f.degradation_fines),
                       tph(iv.degradation_fines.lo), tph(iv.degradation_fines.hi));
    out << fmt::format("  cost of return fines       {:10.0f} EUR/a [{:.0f}, {:.0f}]\n", f.cost_per_year, iv.cost_per_year.lo, iv.cost_per_year.hi);
    out << fmt::format("  re-sintering energy        {:10.1f} TJ/a  [{:.1f}, {:.1f}]\n", f.energy_per_year / 1e12, iv.energy_per_year.lo / 1e12,
                       iv.energy_per_year.hi / 1e12);
    out << "  fines made per unit (t/h)\n";
    for (std::size_t u = 0; u < f.units.size(); ++u)
      if (iv.fines_made[u].hi > iv.fines_made[u].lo)
        out << fmt::format("    {:<24} {:10.3f}      [{:.3f}, {:.3f}]\n", f.units[u].name, tph(f.units[u].fines_made), tph(iv.fines_made[u].lo),
                           tph(iv.fines_made[u].hi));
  }
}

void write_forecast_csv(const std::string& path, const Forecast& f) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "unit,type,inflow_t_per_h,outflow_t_per_h,fines_made_t_per_h,returned_t_per_h,coarse_misplaced_t_per_h,"
         "fines_made_kg_per_t_charged,share_of_return_fines,fines_made_lo_t_per_h,fines_made_hi_t_per_h,returned_lo_t_per_h,"
         "returned_hi_t_per_h";
    for (const auto& l : f.class_labels) o << ",psd " << l;
    o << "\n";
    for (const auto& u : f.units) {
      o << fmt::format("{},{},{},{},{},{},{},{},{}", u.name, u.type, tph(u.inflow),
                       tph(u.outflow), tph(u.fines_made), tph(u.fines_returned), tph(u.coarse_returned),
                       f.charged > 0 ? 1000.0 * u.fines_made / f.charged : 0.0,
                       f.return_fines > 0 ? (u.fines_returned + u.coarse_returned) / f.return_fines : 0.0);
      // the intervals (fines and misplaced coarse returned): empty without uncertain matrices
      const std::size_t k = static_cast<std::size_t>(&u - f.units.data());
      if (f.intervals)
        o << fmt::format(",{},{},{},{}", tph(f.intervals->fines_made[k].lo), tph(f.intervals->fines_made[k].hi), tph(f.intervals->returned[k].lo),
                         tph(f.intervals->returned[k].hi));
      else
        o << ",,,,";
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
                     "\"mass_balance_error\": {}, \"iterations\": {}, \"tear_residual\": {}, \"steady_method\": \"{}\", "
                     "\"coupling_iterations\": {}, \"coupling_drift\": {}, \"coupling_node\": \"{}\", \"coupling_converged\": {}",
                     tph(f.produced), tph(f.charged), tph(f.return_fines),
                     f.produced > 0 ? 100 * f.return_fines / f.produced : 0.0, tph(f.degradation_fines),
                     tph(f.fines_charged), tph(f.spilled), f.cost_per_year, f.energy_per_year / 1e12,
                     f.mass_balance_error, f.iterations, f.residual, json_escape(f.solver), f.coupling_iterations, f.coupling_drift,
                     json_escape(f.coupling_node), f.coupling_converged ? "true" : "false");
    o << "},\n  \"intervals\": ";
    if (f.intervals) {
      const ForecastIntervals& iv = *f.intervals;
      o << fmt::format("{{\"level\": {}, \"samples\": {}, \"seed\": {}, \"method\": \"percentile bootstrap of the DEM matrices' fed particles\", \"sources\": [",
                       iv.level, iv.samples, iv.seed);
      for (std::size_t i = 0; i < iv.sources.size(); ++i) o << (i ? ", " : "") << '"' << json_escape(iv.sources[i]) << '"';
      o << fmt::format("], \"return_fines_t_per_h\": [{}, {}], \"fines_made_t_per_h\": [{}, {}], \"fines_charged_t_per_h\": [{}, {}], "
                       "\"cost_eur_per_year\": [{}, {}], \"energy_tj_per_year\": [{}, {}]}}",
                       tph(iv.return_fines.lo), tph(iv.return_fines.hi), tph(iv.degradation_fines.lo), tph(iv.degradation_fines.hi),
                       tph(iv.fines_charged.lo), tph(iv.fines_charged.hi), iv.cost_per_year.lo, iv.cost_per_year.hi, iv.energy_per_year.lo / 1e12,
                       iv.energy_per_year.hi / 1e12);
    } else {
      o << "null";
    }
    o << ",\n  \"units\": [\n";
    for (std::size_t k = 0; k < f.units.size(); ++k) {
      const auto& u = f.units[k];
      o << fmt::format("    {{\"name\": \"{}\", \"type\": \"{}\", \"inflow_t_per_h\": {}, \"outflow_t_per_h\": {}, "
                       "\"fines_made_t_per_h\": {}, \"fines_returned_t_per_h\": {}, \"coarse_misplaced_t_per_h\": {}, ",
                       json_escape(u.name), json_escape(u.type), tph(u.inflow), tph(u.outflow), tph(u.fines_made),
                       tph(u.fines_returned), tph(u.coarse_returned));
      if (f.intervals)
        o << fmt::format("\"fines_made_interval_t_per_h\": [{}, {}], \"returned_interval_t_per_h\": [{}, {}], ", tph(f.intervals->fines_made[k].lo),
                         tph(f.intervals->fines_made[k].hi), tph(f.intervals->returned[k].lo), tph(f.intervals->returned[k].hi));
      if (u.spectrum) {
        const ImpactSpectrum& sp = *u.spectrum;
        auto list = [&](const std::vector<double>& v) {
          std::string t;
          for (std::size_t i = 0; i < v.size(); ++i) t += fmt::format("{}{}", i ? ", " : "", v[i]);
          return "[" + t + "]";
        };
        std::string parts;
        for (std::size_t i = 0; i < sp.parts.size(); ++i) parts += (i ? ", \"" : "\"") + json_escape(sp.parts[i]) + "\"";
        o << fmt::format("\"impact_spectrum\": {{\"edges_j_per_kg\": {}, \"parts\": [{}], \"particles_per_class\": {}, "
                         "\"counts_part_class_bin\": {}}}, ",
                         list(sp.edges), parts, list(sp.particles), list(sp.counts));
      }
      o << "\"psd\": [";
      for (std::size_t i = 0; i < u.psd.size(); ++i) o << (i ? ", " : "") << fmt::format("{}", u.psd[i]);
      o << "], \"details\": {";
      for (std::size_t i = 0; i < u.details.size(); ++i)
        o << (i ? ", " : "") << '"' << json_escape(u.details[i].first) << "\": \"" << json_escape(u.details[i].second) << '"';
      o << "}}" << (k + 1 < f.units.size() ? "," : "") << "\n";
    }
    o << "  ]\n}\n";
  });
}

namespace {
/// Where the damage happens: per DEM transfer point, the judged impacts per fed particle by E_cs (one
/// line per part that gave the peak force) and, per feed class, the impacts per particle by part.
void write_spectra_html(std::ostream& o, const Forecast& f) {
  bool any = false;
  for (const auto& u : f.units) any = any || u.spectrum.has_value();
  if (!any) return;
  o << "<h2>Impact energy spectra of the DEM transfer points</h2>\n<p>The breakage model's judged impacts on the feed bodies "
       "(every decision, E_cs from its peak force, eq. 10.3), per fed particle, by what gave the peak force.</p>\n";
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
  for (const auto& u : f.units) {
    if (!u.spectrum) continue;
    const ImpactSpectrum& sp = *u.spectrum;
    double fed = 0.0;
    for (double p : sp.particles) fed += p;
    if (fed <= 0.0 || sp.bins() == 0) continue;
    std::vector<std::vector<double>> per_bin(sp.parts.size(), std::vector<double>(sp.bins(), 0.0));
    double ymax = 0.0;
    for (std::size_t p = 0; p < sp.parts.size(); ++p)
      for (std::size_t b = 0; b < sp.bins(); ++b) {
        for (std::size_t c = 0; c < sp.classes; ++c) per_bin[p][b] += sp.at(p, c, b) / fed;
        ymax = std::max(ymax, per_bin[p][b]);
      }
    o << "<h3>" << html_escape(u.name) << "</h3>\n";
    const int W = 520, H = 200, L = 50, B = 36;
    o << fmt::format("<svg class=\"spectrum\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n", W + 170, H + B + 10);
    o << fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#000\"/><line x1=\"{0}\" y1=\"10\" x2=\"{0}\" y2=\"{1}\" stroke=\"#000\"/>", L, H, W);
    const double lo = std::log10(sp.edges.front()), hi = std::log10(sp.edges.back());
    auto xpos = [&](double e) { return L + (W - L) * (std::log10(e) - lo) / (hi - lo); };
    for (double e = std::pow(10.0, std::ceil(lo)); e <= sp.edges.back() * 1.0001; e *= 10.0)
      o << fmt::format("<text x=\"{:.0f}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\">{:g}</text>", xpos(e), H + 14, e);
    o << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\">E_cs (J/kg)</text>", (L + W) / 2, H + 30);
    o << fmt::format("<text x=\"{}\" y=\"20\" text-anchor=\"end\" font-size=\"11\">{:.3g}</text>", L - 4, ymax);
    std::size_t shown = 0;
    for (std::size_t p = 0; p < sp.parts.size(); ++p) {
      if (sp.total(p) <= 0.0) continue;
      std::string pts;
      for (std::size_t b = 0; b < sp.bins(); ++b)
        pts += fmt::format("{:.1f},{:.1f} ", xpos(std::sqrt(sp.edges[b] * sp.edges[b + 1])), H - (H - 10) * (ymax > 0 ? per_bin[p][b] / ymax : 0.0));
      o << fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"2\" points=\"{}\"/>", colors[shown % 8], pts);
      o << fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\" fill=\"{}\">{} ({:.2f} per particle)</text>\n", W + 10,
                       20 + 16 * static_cast<int>(shown), colors[shown % 8], html_escape(sp.parts[p]), sp.total(p) / fed);
      ++shown;
    }
    o << "</svg>\n<table><tr><th>feed class</th><th>fed particles</th>";
    for (std::size_t p = 0; p < sp.parts.size(); ++p)
      if (sp.total(p) > 0.0) o << "<th>" << html_escape(sp.parts[p]) << "</th>";
    o << "</tr>\n";
    for (std::size_t c = 0; c < sp.classes; ++c) {
      if (sp.particles[c] <= 0.0) continue;
      o << fmt::format("<tr><td>{}</td><td>{:.0f}</td>", c < f.class_labels.size() ? html_escape(f.class_labels[c]) : std::to_string(c), sp.particles[c]);
      for (std::size_t p = 0; p < sp.parts.size(); ++p) {
        if (sp.total(p) <= 0.0) continue;
        double k = 0.0;
        for (std::size_t b = 0; b < sp.bins(); ++b) k += sp.at(p, c, b);
        o << fmt::format("<td>{:.2f}</td>", k / sp.particles[c]);
      }
      o << "</tr>\n";
    }
    o << "</table><p>impacts per fed particle of the class, by part</p>\n";
  }
}
}  // namespace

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
    if (f.intervals) {
      const ForecastIntervals& iv = *f.intervals;
      std::string who;
      for (const auto& src : iv.sources) who += (who.empty() ? "" : ", ") + html_escape(src);
      o << fmt::format("<p>{:.0f} % intervals from {} bootstrap draws of the DEM matrices of {} (seed {}): return fines "
                       "<b>[{:.2f}, {:.2f}] t/h</b>, fines made along the path [{:.2f}, {:.2f}] t/h, cost [{:.0f}, {:.0f}] EUR/a, "
                       "energy [{:.1f}, {:.1f}] TJ/a. Error bars below show them per origin.</p>\n",
                       100.0 * iv.level, iv.samples, who, iv.seed, tph(iv.return_fines.lo), tph(iv.return_fines.hi), tph(iv.degradation_fines.lo),
                       tph(iv.degradation_fines.hi), iv.cost_per_year.lo, iv.cost_per_year.hi, iv.energy_per_year.lo / 1e12,
                       iv.energy_per_year.hi / 1e12);
    }
    // bar chart: return fines by origin, with the intervals as error bars
    struct Bar {
      std::string name;
      double value, lo, hi;  // [t/h]
    };
    std::vector<Bar> bars;
    for (std::size_t k = 0; k < f.units.size(); ++k) {
      const auto& u = f.units[k];
      const double v = u.fines_returned + u.coarse_returned;
      if (v > 0.0)
        bars.push_back({u.name, tph(v), f.intervals ? tph(f.intervals->returned[k].lo) : tph(v), f.intervals ? tph(f.intervals->returned[k].hi) : tph(v)});
    }
    std::sort(bars.begin(), bars.end(), [](const Bar& a, const Bar& b) { return a.value > b.value; });
    double vmax = 0.0;
    for (const auto& b : bars) vmax = std::max({vmax, b.value, b.hi});
    const int bh = 22, left = 160, width = 420;
    o << "<h2>Return fines by origin (t/h)</h2>\n";
    o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n", left + width + 100,
                     static_cast<int>(bars.size()) * bh + 10);
    for (std::size_t i = 0; i < bars.size(); ++i) {
      const double w = vmax > 0 ? width * bars[i].value / vmax : 0.0;
      const int y = static_cast<int>(i) * bh + 4;
      o << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"12\">{}</text>", left - 6, y + 14,
                       html_escape(bars[i].name));
      o << fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{:.1f}\" height=\"{}\" fill=\"#d9822b\"/>", left, y, w, bh - 6);
      double label_x = left + w + 4;
      if (bars[i].hi > bars[i].lo) {
        const double x0 = left + width * bars[i].lo / vmax, x1 = left + width * bars[i].hi / vmax, ym = y + (bh - 6) / 2.0;
        o << fmt::format("<path class=\"error-bar\" d=\"M{0:.1f},{1:.1f}H{2:.1f}M{0:.1f},{3:.1f}V{4:.1f}M{2:.1f},{3:.1f}V{4:.1f}\" stroke=\"#222\"/>",
                         x0, ym, x1, ym - 4, ym + 4);
        label_x = std::max(label_x, x1 + 4);
      }
      o << fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"12\">{:.2f}</text>\n", label_x, y + 14, bars[i].value);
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
    o << "</svg>\n";
    write_spectra_html(o, f);
    o << "<h2>Units</h2>\n<table><tr><th>unit</th><th>type</th><th>in t/h</th><th>out t/h</th><th>fines made t/h</th>"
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
  bool any = false;
  for (const auto& x : fs) any = any || x.intervals.has_value();
  if (any) {
    out << fmt::format("{:<34}", "  95 % interval [t/h]");
    for (const auto& x : fs)
      out << (x.intervals ? fmt::format(" {:>16}", fmt::format("[{:.3f}, {:.3f}]", tph(x.intervals->return_fines.lo), tph(x.intervals->return_fines.hi)))
                          : fmt::format(" {:>16}", "exact"));
    out << "\n";
  }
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
