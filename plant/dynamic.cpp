#include "plant/dynamic.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <set>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "pbm/cvode.hpp"
#include "plant/units.hpp"

namespace st::plant {

const std::vector<double>& DynamicResult::series(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return values[i];
  throw std::out_of_range("no series '" + name + "'");
}

namespace {

class FlowsheetOde final : public pbm::OdeSystem {
 public:
  explicit FlowsheetOde(Flowsheet& fs) : m_fs(fs) {
    const std::size_t n = fs.units().size();
    m_offset.assign(n, 0);
    for (std::size_t u = 0; u < n; ++u) {
      m_offset[u] = m_size;
      m_size += fs.units()[u]->state_size();
    }
    // order of algebraic units: edges leaving units that hold material are known first
    m_order = fs.topological_order([&](const Edge& e) { return !fs.units()[e.from]->holds_material(); });
    if (m_order.size() != n)
      throw std::runtime_error(fs.path() + ": a recycle loop without a belt or bunker (an algebraic loop) cannot be run "
                                           "dynamically; put a belt or a bunker into the loop");
    m_edge.assign(fs.edges().size(), Stream::empty(fs.classes(), n));
    m_outlets.assign(n, {});
    m_roots = 0;
    for (const auto& u : fs.units()) m_roots += u->n_roots();
    m_size += 2;  // accumulators: mass produced, mass that left (charged, returned, spilled) [kg]
  }

  std::size_t size() const override { return m_size; }
  std::size_t n_roots() const override { return m_roots; }
  std::size_t offset(std::size_t u) const { return m_offset[u]; }

  /// Evaluates every stream at (t, y).
  void evaluate(double t, const double* y) {
    const auto& units = m_fs.units();
    for (std::size_t u = 0; u < units.size(); ++u)
      if (units[u]->holds_material()) store(u, units[u]->outflow(t, y + m_offset[u]));
    algebraic_pass(t);
    // holders that pass their inflow on (full or empty bunkers) complete their outlets now that their
    // inlets are known; downstream units are evaluated again (once per such holder in a chain)
    std::size_t passing = 0;
    for (const auto& u : units) passing += u->passes_through() ? 1 : 0;
    for (std::size_t round = 0; round < passing; ++round) {
      for (std::size_t u = 0; u < units.size(); ++u)
        if (units[u]->passes_through()) store(u, units[u]->pass_through(t, y + m_offset[u], inlets(u)));
      algebraic_pass(t);
    }
  }
  void algebraic_pass(double t) {
    for (std::size_t u : m_order)
      if (!m_fs.units()[u]->holds_material()) store(u, m_fs.units()[u]->evaluate(t, inlets(u)));
  }
  std::vector<Stream> inlets(std::size_t u) const {
    std::vector<Stream> in;
    for (std::size_t e : m_fs.inlet_edges(u)) in.push_back(m_edge[e]);
    return in;
  }
  void rhs(double t, const double* y, double* ydot) override {
    evaluate(t, y);
    const auto& units = m_fs.units();
    for (std::size_t u = 0; u < units.size(); ++u)
      if (units[u]->state_size() > 0) units[u]->derivative(t, y + m_offset[u], inlets(u), ydot + m_offset[u]);
    const Flows f = flows();
    ydot[m_size - 2] = f.produced;
    ydot[m_size - 1] = f.charged + f.returned + f.spilled;
  }
  struct Flows {
    double produced = 0.0, charged = 0.0, returned = 0.0, spilled = 0.0;  ///< [kg/s]
  };
  /// Plant-level flows of the last evaluate().
  Flows flows() const {
    Flows f;
    const auto& units = m_fs.units();
    for (std::size_t u = 0; u < units.size(); ++u) {
      const auto& outs = m_outlets[u];
      if (units[u]->is_source() && !outs.empty()) f.produced += outs[0].total();
      if (const Stream* c = units[u]->charged()) f.charged += c->total();
      if (const Stream* s = units[u]->received_return_fines()) f.returned += s->total();
      for (std::size_t k = 0; k < outs.size(); ++k)
        if (m_fs.outlet_edge(u, k) < 0) f.spilled += outs[k].total();
    }
    return f;
  }
  void roots(double t, const double* y, double* g) override {
    evaluate(t, y);
    std::size_t k = 0;
    for (std::size_t u = 0; u < m_fs.units().size(); ++u) {
      const Unit& unit = *m_fs.units()[u];
      if (unit.n_roots() == 0) continue;
      unit.roots(t, y + m_offset[u], inlets(u), g + k);
      k += unit.n_roots();
    }
  }
  /// Hands crossed roots to their units; returns the events.
  std::vector<std::string> handle_roots(double t, const double* y, const std::vector<int>& found) {
    evaluate(t, y);
    std::vector<std::string> ev;
    std::size_t k = 0;
    for (std::size_t u = 0; u < m_fs.units().size(); ++u) {
      Unit& unit = *m_fs.units()[u];
      for (std::size_t r = 0; r < unit.n_roots(); ++r, ++k)
        if (found[k] != 0) {
          const std::string s = unit.on_root(r, t, y + m_offset[u], inlets(u));
          if (!s.empty()) ev.push_back(s);
        }
    }
    return ev;
  }
  const std::vector<std::vector<Stream>>& outlets() const { return m_outlets; }

 private:
  void store(std::size_t u, std::vector<Stream> outs) {
    for (std::size_t k = 0; k < outs.size(); ++k) {
      const long e = m_fs.outlet_edge(u, k);
      if (e >= 0) m_edge[static_cast<std::size_t>(e)] = outs[k];
    }
    m_outlets[u] = std::move(outs);
  }

  Flowsheet& m_fs;
  std::vector<std::size_t> m_offset, m_order;
  std::size_t m_size = 0, m_roots = 0;
  std::vector<Stream> m_edge;
  std::vector<std::vector<Stream>> m_outlets;
};

}  // namespace

DynamicResult run_dynamic(Flowsheet& fs, double duration, const Progress& progress) {
  if (!(duration > 0.0)) throw std::invalid_argument("the dynamic run needs a duration > 0");
  fs.solve_steady();  // initial condition and unit caches
  FlowsheetOde ode(fs);
  const auto& units = fs.units();
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(ode.size()));
  for (std::size_t u = 0; u < units.size(); ++u)
    if (units[u]->state_size() > 0) units[u]->init_state(y0.data() + ode.offset(u));

  DynamicResult r;
  r.state_size = ode.size();
  // series
  // the balance columns: cumulative in, cumulative out and holdup change, so that
  // produced_cum_t = left_cum_t + holdup_change_t can be checked from the files
  r.names = {"produced_t_per_h", "charged_t_per_h", "return_fines_t_per_h", "spilled_t_per_h", "inventory_t",
             "produced_cum_t", "left_cum_t", "holdup_change_t", "mass_balance_error"};
  for (std::size_t u = 0; u < units.size(); ++u)
    for (const auto& [name, v] : units[u]->monitors(y0.data() + ode.offset(u))) r.names.push_back(units[u]->name() + "." + name);
  r.values.assign(r.names.size(), {});

  double inv0 = 0.0;
  auto record = [&](double t, const Eigen::VectorXd& y) {
    ode.evaluate(t, y.data());
    const auto fl = ode.flows();
    double inventory = 0.0;
    for (std::size_t u = 0; u < units.size(); ++u) inventory += units[u]->holdup(y.data() + ode.offset(u));
    if (r.time.empty()) inv0 = inventory;
    const double produced_total = y(y.size() - 2), left_total = y(y.size() - 1);
    double err = 0.0;
    if (produced_total > 0.0) {
      err = std::abs((inventory - inv0) - (produced_total - left_total)) / produced_total;
      r.max_mass_balance_error = std::max(r.max_mass_balance_error, err);
    }
    std::vector<double> row = {fl.produced * 3.6, fl.charged * 3.6, fl.returned * 3.6, fl.spilled * 3.6, inventory / 1e3,
                               produced_total / 1e3, left_total / 1e3, (inventory - inv0) / 1e3, err};
    for (std::size_t u = 0; u < units.size(); ++u)
      for (const auto& [name, v] : units[u]->monitors(y.data() + ode.offset(u))) row.push_back(v);
    for (std::size_t i = 0; i < row.size(); ++i) r.values[i].push_back(row[i]);
    r.time.push_back(t);
  };

  pbm::CvodeOptions opt;
  opt.rtol = fs.dynamic_options().rtol;
  double throughput = 0.0;
  for (std::size_t u = 0; u < units.size(); ++u)
    if (units[u]->is_source()) throughput += units[u]->evaluate(0.0, {})[0].total();
  opt.atol = 1e-8 * std::max(1.0, throughput);
  opt.max_step = fs.dynamic_options().output_interval;
  opt.linear = pbm::CvodeOptions::Linear::gmres;
  pbm::Cvode cv(ode, 0.0, y0, opt);

  std::set<double> breaks;
  for (const auto& u : units)
    for (double b : u->breakpoints())
      if (b > 0.0 && b < duration) breaks.insert(b);
  const double dt_out = fs.dynamic_options().output_interval;
  record(0.0, y0);
  double next_out = std::min(dt_out, duration);
  double t = 0.0;
  while (t < duration) {
    double target = next_out;
    auto it = breaks.upper_bound(t);
    if (it != breaks.end() && *it < target) target = *it;
    // an output time and a breakpoint that differ by round-off (33 x 1 min against 0.55 h): the later one is
    // reached without a step (CVODE refuses a target that close) and the integrator moved onto it
    const bool here = target - t <= 1e-9 * std::max(1.0, t);
    std::vector<double> g0(ode.n_roots()), g1(ode.n_roots());
    if (!g0.empty()) {
      const Eigen::VectorXd y0 = cv.state();
      ode.roots(t, y0.data(), g0.data());
    }
    const auto status = here ? pbm::Cvode::Status::reached : cv.advance(target);
    t = here ? target : cv.time();
    Eigen::VectorXd y = cv.state();
    bool restart = here;
    if (status == pbm::Cvode::Status::root) {
      for (const auto& text : ode.handle_roots(t, y.data(), cv.roots_found())) r.events.push_back({t, text});
      restart = true;
    } else if (!g0.empty()) {
      // a root on the stop time itself (an event exactly at an output time or a breakpoint) ends CVODE's step
      // before its root search sees the crossing: a sign change over the interval is handed on as a root
      ode.roots(t, y.data(), g1.data());
      std::vector<int> found(g0.size(), 0);
      bool any = false;
      for (std::size_t k = 0; k < g0.size(); ++k)
        if ((g0[k] > 0.0 && g1[k] <= 0.0) || (g0[k] < 0.0 && g1[k] >= 0.0)) {
          found[k] = g1[k] > g0[k] ? 1 : -1;
          any = true;
        }
      if (any) {
        for (const auto& text : ode.handle_roots(t, y.data(), found)) r.events.push_back({t, text});
        restart = true;
      }
    }
    if (it != breaks.end() && std::abs(t - *it) <= 1e-9 * std::max(1.0, t)) {
      r.events.push_back({t, "schedule step"});
      restart = true;
    }
    if (restart) cv.reinit(t, y);
    if (t >= next_out - 1e-9 * std::max(1.0, t)) {
      record(t, y);
      next_out = std::min(next_out + dt_out, duration);
      if (progress) progress(t, duration, cv.steps());
    }
  }
  r.steps = cv.steps();
  r.rhs_evaluations = cv.rhs_evaluations();
  return r;
}

void write_dynamic_csv(const std::string& path, const DynamicResult& r) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "time_h";
    for (const auto& n : r.names) o << "," << n;
    o << "\n";
    for (std::size_t k = 0; k < r.time.size(); ++k) {
      // shortest text that reads back to the same double (full precision)
      o << fmt::format("{}", r.time[k] / 3600.0);
      for (const auto& v : r.values) o << fmt::format(",{}", v[k]);
      o << "\n";
    }
  });
}

namespace {
void h5check(long status, const char* call) {
  if (status < 0) throw std::runtime_error(std::string("HDF5 call ") + call + " failed");
}
void write_vector(hid_t group, const std::string& name, const std::vector<double>& v, const std::string& unit) {
  const hsize_t dims[1] = {v.size()};
  const hid_t space = H5Screate_simple(1, dims, nullptr);
  h5check(space, "H5Screate_simple");
  const hid_t ds = H5Dcreate2(group, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  h5check(ds, "H5Dcreate2");
  h5check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "H5Dwrite");
  const hid_t aspace = H5Screate(H5S_SCALAR);
  const hid_t atype = H5Tcopy(H5T_C_S1);
  H5Tset_size(atype, unit.size() + 1);
  const hid_t attr = H5Acreate2(ds, "unit", atype, aspace, H5P_DEFAULT, H5P_DEFAULT);
  h5check(attr, "H5Acreate2");
  h5check(H5Awrite(attr, atype, unit.c_str()), "H5Awrite");
  H5Aclose(attr);
  H5Tclose(atype);
  H5Sclose(aspace);
  H5Dclose(ds);
  H5Sclose(space);
}
std::string unit_of(const std::string& name) {
  if (name.size() > 8 && name.substr(name.size() - 8) == "_t_per_h") return "t/h";
  if (name.size() > 2 && name.substr(name.size() - 2) == "_t") return "t";
  if (name.size() > 2 && name.substr(name.size() - 2) == "_m") return "m";
  return "1";
}
}  // namespace

void write_dynamic_hdf5(const std::string& path, const DynamicResult& r, const std::string& flowsheet_name) {
  const std::string tmp = core::temporary_path_for(path);
  const hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw std::runtime_error("cannot create HDF5 file '" + tmp + "'");
  try {
    std::vector<double> hours(r.time.size());
    for (std::size_t k = 0; k < r.time.size(); ++k) hours[k] = r.time[k] / 3600.0;
    write_vector(file, "time", hours, "h");
    const hid_t g = H5Gcreate2(file, "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    h5check(g, "H5Gcreate2");
    for (std::size_t i = 0; i < r.names.size(); ++i) write_vector(g, r.names[i], r.values[i], unit_of(r.names[i]));
    H5Gclose(g);
    const hid_t ge = H5Gcreate2(file, "events", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    h5check(ge, "H5Gcreate2");
    std::vector<double> et;
    std::vector<const char*> texts;
    for (const auto& e : r.events) {
      et.push_back(e.time / 3600.0);
      texts.push_back(e.text.c_str());
    }
    write_vector(ge, "time", et, "h");
    const hsize_t dims[1] = {texts.size()};
    const hid_t space = H5Screate_simple(1, dims, nullptr);
    const hid_t st = H5Tcopy(H5T_C_S1);
    H5Tset_size(st, H5T_VARIABLE);
    const hid_t ds = H5Dcreate2(ge, "text", st, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    h5check(ds, "H5Dcreate2");
    if (!texts.empty()) h5check(H5Dwrite(ds, st, H5S_ALL, H5S_ALL, H5P_DEFAULT, texts.data()), "H5Dwrite");
    H5Dclose(ds);
    H5Tclose(st);
    H5Sclose(space);
    H5Gclose(ge);
    const hid_t aspace = H5Screate(H5S_SCALAR);
    const hid_t atype = H5Tcopy(H5T_C_S1);
    H5Tset_size(atype, flowsheet_name.size() + 1);
    const hid_t attr = H5Acreate2(file, "flowsheet", atype, aspace, H5P_DEFAULT, H5P_DEFAULT);
    h5check(H5Awrite(attr, atype, flowsheet_name.c_str()), "H5Awrite");
    H5Aclose(attr);
    H5Tclose(atype);
    H5Sclose(aspace);
    h5check(H5Fclose(file), "H5Fclose");
  } catch (...) {
    H5Fclose(file);
    std::remove(tmp.c_str());
    throw;
  }
  core::rename_into_place(tmp, path);
}

}  // namespace st::plant
