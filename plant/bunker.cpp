/// Bunkers: a holdup whose inlet drop height falls as it fills (the inlet breakage changes with the level),
/// storage degradation, discharge at a rate or at the blast furnace's demand, full / empty events for the
/// dynamic run (CVODE root finding), and size segregation at discharge (plant/segregation.hpp): well mixed
/// by default, or each class leaving with the mobility of a segregation profile (a file or the DEM of the
/// filling).
#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "pbm/degradation.hpp"
#include "plant/matrix_grid.hpp"
#include "plant/segregation.hpp"
#include "plant/transfer.hpp"
#include "plant/units.hpp"

namespace st::plant {

namespace {
constexpr double g = 9.81;
/// Offset of the flow comparisons of the empty and full modes [kg/s]: a full bunker whose inflow and discharge
/// both stop (0 = 0) has a root function that is not identically zero (CVODE stops on those).
constexpr double kFlowTie = 1e-9;

class Bunker final : public Unit {
 public:
  enum class Mode { normal, empty, full };

  Bunker(const core::Params& p, const core::ConfigNode& node, const BuildContext& ctx)
      : Unit(ctx, "bunker"), m_material(ctx.material), m_capacity(p.number("capacity")),
        m_area(p.number("cross_section")), m_above_rim(p.number("drop_above_rim")),
        m_initial_level(p.number("initial_level")), m_bed_depth(p.number("bed_depth")) {
    m_rho = p.given("bulk_density") ? p.number("bulk_density") : m_material->bulk_density();
    auto where = [&](const char* key) { return p.given(key) ? p.node(key) : node; };
    m_f_empty = surface_factor(*m_material, p.text("empty_surface"), where("empty_surface"));
    m_f_bed = surface_factor(*m_material, p.text("bed_surface"), where("bed_surface"));
    m_kinetics = pbm::DegradationKinetics(classes(), *m_material, p.number("degradation_intensity"));
    m_rate_given = p.given("discharge_rate") || p.given("discharge_schedule");
    m_rate = Schedule::read(p.node("discharge_schedule"), "discharge_rate", "mass_flow", "t/h", p.number("discharge_rate"));
    m_height = m_capacity / (m_rho * m_area);
    if (p.given("inlet_matrix")) make_inlet_sources(p, node, ctx);
    SegregationSpec& z = m_seg_spec;
    z.node = ctx.name;
    z.flowsheet = node.file();
    z.unit_node = node;
    z.classes = ctx.classes;
    z.material = ctx.material;
    z.material_file = ctx.material ? ctx.material->file() : std::string();
    z.capacity = m_capacity;
    z.cross_section = m_area;
    z.depth = m_height;
    z.drop_above_rim = m_above_rim;
    z.bulk_density = m_rho;
    m_seg_source = segregation_sources().create(p.node("segregation"), {}, m_seg_spec);
  }

  /// The inlet drop's matrix from a matrix source (`inlet_matrix`, e.g. the DEM) at each of the grid's fill
  /// levels: a `bunker_drop` transfer point of this bunker's depth and rim drop filled to that level, onto
  /// its bed surface. Interpolated linearly in the level between them (MatrixGrid: stochastic, lower
  /// triangular, no overshoot); below the lowest and above the highest level, the end matrices.
  void make_inlet_sources(const core::Params& p, const core::ConfigNode& node, const BuildContext& ctx) {
    m_levels = p.given("inlet_levels") ? p.number_list("inlet_levels") : std::vector<double>{0.05, 0.5, 0.95};
    if (m_levels.empty()) p.node("inlet_levels").fail("at least one fill level", "an empty list");
    for (std::size_t k = 1; k < m_levels.size(); ++k)
      if (!(m_levels[k] > m_levels[k - 1])) p.node("inlet_levels").fail("fill levels increasing", fmt::format("{} after {}", m_levels[k], m_levels[k - 1]));
    for (double level : m_levels) {
      TransferSpec x;
      x.node = fmt::format("{}_inlet_{:.0f}", name(), 100.0 * level);
      x.flowsheet = node.file();
      x.unit_node = node;
      x.device = "bunker_drop";
      const std::string device = fmt::format("{{model: bunker_drop, depth: {:.17g} m, fill_level: {:.17g}, bed_surface: {}}}", m_height, level,
                                             p.text("bed_surface"));
      const core::ConfigNode dn = core::load_yaml_string(device, node.file());
      x.device_params = core::read_params(dn, transfer_devices().find("bunker_drop")->schema, {"model"});
      m_inlet_devices.push_back(transfer_devices().create(dn, {}));
      x.device_model = m_inlet_devices.back().get();
      x.geometry.drop_height = m_height + m_above_rim;
      x.geometry.surface = p.text("bed_surface");
      x.classes = ctx.classes;
      x.material = ctx.material;
      x.material_file = ctx.material ? ctx.material->file() : std::string();
      m_inlet_specs.push_back(x);
      m_inlet_sources.push_back(matrix_sources().create(p.node("inlet_matrix"), {}, m_inlet_specs.back()));
    }
  }
  std::vector<MatrixSource*> breakage_sources() const override {
    std::vector<MatrixSource*> s;
    for (const auto& m : m_inlet_sources) s.push_back(m.get());
    return s;
  }
  /// The grid of inlet matrices for the inflow `in` (asked of every source: built or read once, kept).
  void update_inlet_grid(const Stream& in) {
    MatrixGrid grid;
    for (std::size_t k = 0; k < m_inlet_sources.size(); ++k) {
      TransferSpec& x = m_inlet_specs[k];
      x.inflow_psd = in.psd();
      x.mass_flow = in.total();
      x.temperature = in.temperature;
      grid.add(m_levels[k], m_inlet_sources[k]->matrix(x));
    }
    m_grid = std::move(grid);
  }

  void follow_demand(const DemandSource* d) override { m_demand = d; }

  std::vector<std::string> outlets() const override { return {"out", "overflow"}; }
  bool holds_material() const override { return true; }

  double level_height(double holdup) const { return holdup / (m_rho * m_area); }
  double drop_height(double holdup) const { return std::max(0.0, m_height + m_above_rim - level_height(holdup)); }
  double surface_factor_at(double holdup) const {
    const double w = m_bed_depth > 0.0 ? std::min(1.0, level_height(holdup) / m_bed_depth) : 1.0;
    return (1.0 - w) * m_f_empty + w * m_f_bed;
  }
  /// Inlet stream after its drop onto the current surface.
  Stream broken_inlet(const std::vector<Stream>& inlets, double holdup) const {
    Stream s = mix(inlets);
    if (s.total() <= 0.0) return s;
    if (!m_inlet_sources.empty()) {
      if (m_grid.size() == 0) throw std::logic_error(name() + ": the inlet matrices are made in the steady state first");
      s.apply(m_grid.at(std::min(1.0, level_height(holdup) / m_height)), classes(), index());
      return s;
    }
    const double e = g * drop_height(holdup);  // E_cs = v^2 / 2 with v^2 = 2 g h
    s.apply(m_material->impact_matrix(classes(), e, surface_factor_at(holdup), s.temperature), classes(), index());
    return s;
  }

  std::vector<Stream> steady(const std::vector<Stream>& inlets) override {
    const double holdup = m_initial_level * m_capacity;
    Stream in = mix(inlets);
    const double before = in.fines();
    if (!m_inlet_sources.empty() && in.total() > 0.0) update_inlet_grid(in);
    Stream s = broken_inlet(inlets, holdup);
    if (s.total() > 0.0) {  // the profile for what lands in the bunker
      m_seg_spec.inflow_psd = s.psd();
      m_seg_spec.mass_flow = s.total();
      m_profile = m_seg_source->profile(m_seg_spec);
      if (!m_profile.empty() && m_profile.classes() != classes().size())
        throw std::logic_error(name() + ": the segregation profile has " + std::to_string(m_profile.classes()) + " classes");
    }
    const double tau = in.total() > 0.0 ? holdup / in.total() : 0.0;
    m_steady_e = g * drop_height(holdup);
    // storage: first-order degradation over the mean residence time
    pbm::degrade_plug_flow(s, classes(), m_kinetics, tau, index());
    m_fines_made = s.fines() - before;
    m_steady_out = s;
    m_steady_inflow = in.total();
    m_temperature = s.temperature;
    m_tau = tau;
    return {s, empty_stream()};
  }
  std::vector<std::pair<std::string, std::string>> details() const override {
    const double holdup = m_initial_level * m_capacity;
    std::vector<std::pair<std::string, std::string>> d = {
        {"level", fmt::format("{:.0f} t of {:.0f} t ({:.1f} m of {:.1f} m)", holdup / 1e3, m_capacity / 1e3, level_height(holdup), m_height)},
        {"inlet drop", fmt::format("{:.1f} m, E_cs {:.1f} J/kg", drop_height(holdup), m_steady_e)},
        {"mean residence time", fmt::format("{:.1f} h", m_tau / 3600.0)}};
    for (auto& line : m_seg_source->details(m_seg_spec)) d.push_back(line);
    if (!m_profile.empty()) {
      std::string bins;
      const std::size_t last = classes().size() - 1;
      std::size_t small = classes().size();  // the classes of 16 mm and finer: the thesis's "small particles" (Figure 12.2)
      for (std::size_t i = 0; i < classes().size(); ++i)
        if (classes().upper(i) <= 0.016 + 1e-9) { small = i; break; }
      if (small <= last) {
        for (std::size_t b = 0; b < m_profile.bins(); ++b)
          bins += fmt::format("{}{:.1f}", b ? ", " : "", 100.0 * m_profile.discharge().row(static_cast<Eigen::Index>(b)).tail(static_cast<Eigen::Index>(last - small + 1)).sum());
        d.emplace_back(fmt::format("discharge of a full bunker, classes of {:g} mm and finer, % by discharged bin", classes().upper(small) * 1e3), bins);
      }
    }
    if (!m_inlet_sources.empty() && m_grid.size() == m_levels.size()) {
      std::string grid;
      for (std::size_t k = 0; k < m_levels.size(); ++k) {
        double fines = 0.0, fed = 0.0;  // fines made per unit of coarse inflow at that level
        for (std::size_t j = 0; j < classes().n_coarse(); ++j) {
          const double w = m_inlet_specs[k].inflow_psd.size() > 0 ? m_inlet_specs[k].inflow_psd(static_cast<Eigen::Index>(j)) : 0.0;
          fines += w * MatrixGrid::fines(m_grid.matrix(k), j, classes().first_fines());
          fed += w;
        }
        grid += fmt::format("{}{:.0f} %: {:.3f} %", grid.empty() ? "" : ", ", 100.0 * m_levels[k], fed > 0.0 ? 100.0 * fines / fed : 0.0);
      }
      d.emplace_back("inlet matrices (fines made of the coarse inflow, by fill level)", grid + "; linear in the level between them");
      for (std::size_t k = 0; k < m_inlet_sources.size(); ++k)
        for (auto& line : m_inlet_sources[k]->details(m_inlet_specs[k])) d.emplace_back(fmt::format("inlet at {:.0f} %: {}", 100.0 * m_levels[k], line.first), line.second);
    }
    return d;
  }

  // ----- dynamic -----
  std::size_t state_size() const override { return packed_size(); }
  void init_state(double* y) override {
    const double holdup = m_initial_level * m_capacity;
    Stream h = m_steady_out.total() > 0.0 ? m_steady_out.scaled(holdup / m_steady_out.total()) : empty_stream();
    m_bin = m_profile.empty() ? -1 : static_cast<int>(m_profile.bin_of(phi(holdup)));
    if (!m_profile.empty() && h.total() > 0.0) {
      // the holdup that discharges the steady outflow at the initial level: m_i proportional to out_i / mu_i
      const Eigen::VectorXd mu = m_profile.discharge_mobility(phi(holdup), m_bin);  // as discharge() draws
      Eigen::VectorXd f(mu.size());
      for (Eigen::Index i = 0; i < mu.size(); ++i) f(i) = mu(i) > 0.0 ? 1.0 / mu(i) : 0.0;
      const double total = h.mass.dot(f);
      if (total > 0.0) {
        Stream rest;
        h = h.split(f * (holdup / total), classes(), rest);
      }
    }
    pack(h, y);
    m_empty_at = empty_threshold();
    m_mode = holdup >= m_capacity ? Mode::full : (holdup <= empty_threshold() ? Mode::empty : Mode::normal);
  }
  double rate(double t) const {
    if (m_rate_given) return m_rate.at(t);
    if (m_demand) return m_demand->demand(t);
    return m_steady_inflow;
  }
  double holdup(const double* y) const override {
    double m = 0.0;
    for (std::size_t i = 0; i < classes().size(); ++i) m += y[i];
    return m;
  }
  double empty_threshold() const { return 1e-4 * m_capacity; }

  /// Normal mode: discharge at the rate from the mixed holdup. (Empty and full modes pass their inflow
  /// on: pass_through() completes their outlets once the inlets are known.)
  std::vector<Stream> outflow(double t, const double* y) const override {
    if (m_mode == Mode::empty) return {empty_stream(), empty_stream()};
    return {discharge(unpack(y, m_temperature), rate(t)), empty_stream()};
  }
  /// Emptiness of the bunker at holdup `m`: the profile's discharged fraction [-].
  double phi(double m) const { return 1.0 - m / m_capacity; }
  /// What leaves the holdup `h` at `r` [kg/s]: its mix (well mixed), or each class by its mobility.
  Stream discharge(const Stream& h, double r) const {
    const double m = h.total();
    if (!(m > 0.0)) return empty_stream();
    if (m_profile.empty()) return h.scaled(r / m);
    const Eigen::VectorXd c = m_profile.discharge_from(h.mass, phi(m), m_bin);  // the discharge PSD
    Eigen::VectorXd f(c.size());
    for (Eigen::Index i = 0; i < c.size(); ++i) f(i) = h.mass(i) > 0.0 ? r * c(i) / h.mass(i) : 0.0;
    Stream rest;
    return h.split(f, classes(), rest);
  }
  bool passes_through() const override { return m_mode != Mode::normal; }
  std::vector<Stream> pass_through(double t, const double* y, const std::vector<Stream>& inlets) const override {
    const Stream in = broken_inlet(inlets, holdup(y));
    const double r = rate(t), q = in.total();
    if (m_mode == Mode::empty) return {in.scaled(q > 0.0 ? std::min(1.0, r / q) : 0.0), empty_stream()};
    auto outs = outflow(t, y);
    if (m_mode == Mode::full && q > r) outs[1] = in.scaled((q - r) / q);
    return outs;
  }
  void derivative(double t, const double* y, const std::vector<Stream>& inlets, double* dydt) const override {
    const std::size_t ps = packed_size();
    const double m = holdup(y);
    const Stream in = broken_inlet(inlets, m);
    const double r = rate(t);
    std::vector<double> pin(ps, 0.0), pout(ps, 0.0);
    if (m_mode == Mode::empty) {
      for (std::size_t i = 0; i < ps; ++i) dydt[i] = 0.0;
      return;
    }
    const double accepted = (m_mode == Mode::full && in.total() > r) ? r / in.total() : 1.0;
    pack(in.scaled(accepted), pin.data());
    if (m > 0.0) pack(discharge(unpack(y, m_temperature), r), pout.data());
    for (std::size_t i = 0; i < ps; ++i) dydt[i] = pin[i] - pout[i];
    if (m > 0.0) add_degradation(m_kinetics, y, m / std::max({in.total(), r, 1e-9}), dydt);
  }
  /// Full, empty, and the edges of the segregation profile's current bin (the mobilities' formula changes there).
  std::size_t n_roots() const override { return 3; }
  /// The holdups at the edges of profile bin `b`: (lower, upper) [kg].
  std::pair<double, double> bin_edges(int b) const {
    const double k = static_cast<double>(m_profile.bins());
    return {m_capacity * (1.0 - (b + 1) / k), m_capacity * (1.0 - b / k)};
  }
  void roots(double t, const double* y, const std::vector<Stream>& inlets, double* gv) const override {
    const double m = holdup(y);
    const double in = mix(inlets).total();
    if (m_bin >= 0 && m_mode == Mode::normal) {  // positive inside the current bin (a full or empty holdup stays put)
      const auto [lo, hi] = bin_edges(m_bin);
      gv[2] = m_bin == static_cast<int>(m_profile.bins()) - 1 ? hi - m : (m - lo) * (hi - m) / (m_capacity * m_capacity);
    } else {
      gv[2] = 1.0;
    }
    switch (m_mode) {
      case Mode::normal:
        gv[0] = m - m_capacity;        // rises through zero: full
        gv[1] = m - m_empty_at;        // falls through zero: empty
        break;
      case Mode::empty:
        gv[0] = in - rate(t) - kFlowTie;  // inflow exceeds discharge: fills again
        gv[1] = 1.0;
        break;
      case Mode::full:
        gv[0] = rate(t) - in - kFlowTie;  // discharge exceeds inflow: level falls again
        gv[1] = 1.0;
        break;
    }
  }
  std::string on_root(std::size_t which, double t, const double* y, const std::vector<Stream>& inlets) override {
    const double m = holdup(y);
    const double in = mix(inlets).total();
    if (which == 2 && m_bin >= 0) {  // into the next bin in the direction the holdup moves
      const auto [lo, hi] = bin_edges(m_bin);
      m_bin = std::clamp(m_bin + (m < 0.5 * (lo + hi) ? 1 : -1), 0, static_cast<int>(m_profile.bins()) - 1);
      return {};
    }
    const Mode old = m_mode;
    if (m_mode == Mode::normal && which == 0 && m >= m_capacity * (1.0 - 1e-6)) m_mode = Mode::full;
    else if (m_mode == Mode::normal && which == 1 && m <= m_empty_at * (1.0 + 1e-6)) m_mode = Mode::empty;
    else if (m_mode == Mode::empty && which == 0 && in > rate(t)) {
      m_mode = Mode::normal;
      m_empty_at = 0.5 * m;  // hysteresis: the resumed holdup must not re-trigger the empty event at once
    }
    else if (m_mode == Mode::full && which == 0 && rate(t) > in) m_mode = Mode::normal;
    if (m_mode == old) return {};
    const char* names[] = {"normal", "empty", "full"};
    return fmt::format("{} {} -> {} at {:.0f} t", name(), names[static_cast<int>(old)], names[static_cast<int>(m_mode)], m / 1e3);
  }
  std::vector<double> breakpoints() const override { return m_rate.times(); }
  std::vector<std::pair<std::string, double>> monitors(const double* y) const override {
    const double m = holdup(y);
    std::vector<std::pair<std::string, double>> v = {{"holdup_t", m / 1e3}, {"level_m", level_height(m)}, {"drop_height_m", drop_height(m)},
                                                     {"mode", static_cast<double>(static_cast<int>(m_mode))}};
    // the discharge PSD (what the bunker charges on), per class in %
    const Stream h = unpack(y, m_temperature);
    const Eigen::VectorXd c = m <= 0.0 ? Eigen::VectorXd(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(classes().size())))
                              : m_profile.empty() ? Eigen::VectorXd(h.mass / m) : m_profile.discharge_from(h.mass, phi(m), m_bin);
    for (std::size_t i = 0; i < classes().size(); ++i)
      v.emplace_back(fmt::format("discharge_{:g}mm_pct", classes().upper(i) * 1e3), 100.0 * c(static_cast<Eigen::Index>(i)));
    return v;
  }

 private:
  const pbm::Material* m_material;
  double m_capacity, m_area, m_above_rim, m_initial_level, m_bed_depth;
  double m_rho = 1642.0, m_height = 0.0;
  double m_f_empty = 1.0, m_f_bed = 0.34;
  pbm::DegradationKinetics m_kinetics;
  bool m_rate_given = false;
  Schedule m_rate;
  const DemandSource* m_demand = nullptr;
  Stream m_steady_out;
  double m_steady_inflow = 0.0, m_temperature = 298.15, m_tau = 0.0, m_steady_e = 0.0;
  Mode m_mode = Mode::normal;
  double m_empty_at = 0.0;  ///< holdup that counts as empty [kg]
  // the inlet matrices over fill levels (inlet_matrix)
  std::vector<double> m_levels;                             ///< fill-level fractions [-]
  std::vector<TransferSpec> m_inlet_specs;                  ///< one bunker_drop point per level
  std::vector<std::unique_ptr<TransferDevice>> m_inlet_devices;
  std::vector<std::unique_ptr<MatrixSource>> m_inlet_sources;
  MatrixGrid m_grid;                                        ///< the matrices at the levels, for the last inflow
  // segregation at discharge
  SegregationSpec m_seg_spec;
  std::unique_ptr<SegregationSource> m_seg_source;
  SegregationProfile m_profile;                             ///< empty: well mixed
  int m_bin = -1;                                           ///< the profile's bin of the dynamic run (-1: none)
};

}  // namespace

void register_bunkers(UnitRegistry& r) {
  r.add("bunker",
        core::Schema("bunker", "bunker: holdup, inlet drop that falls as it fills, discharge, full/empty events")
            .number("capacity", "mass", "t", 600.0, 0.001, 1e6, "largest holdup")
            .number("cross_section", "area", "m2", 25.0, 0.01, 1e4, "horizontal cross-section (level = holdup / (rho A))")
            .number("bulk_density", "density", "kg/m3", 1642.0, 100.0, 1e4, "bulk density (default: the material's)")
            .number("drop_above_rim", "length", "m", 2.0, 0.0, 100.0, "drop from the feeding discharge to the bunker rim")
            .number("initial_level", "fraction", "", 0.5, 0.0, 1.0, "holdup / capacity in steady state and at the start")
            .number("bed_depth", "length", "m", 0.5, 0.0, 100.0, "bed depth over which the impact surface turns from empty to bed")
            .text("empty_surface", "steel", "surface hit when the bunker is empty")
            .text("bed_surface", "sinter_bed", "surface hit on the material bed")
            .number("degradation_intensity", "dimensionless", "", 0.01, 0.0, 1e4,
                    "storage degradation rate relative to belt conveying")
            .number("discharge_rate", "mass_flow", "t/h", 0.0, 0.0, 1e5,
                    "dynamic runs: discharge (default: the demand of the blast furnace it feeds, else the steady inflow)")
            .node("discharge_schedule", false, "dynamic runs: list of {at: TIME, discharge_rate: FLOW}")
            .node("inlet_matrix", false, "matrix source of the inlet drop at the fill levels of inlet_levels (e.g. {source: dem, ...}: "
                                         "a bunker_drop DEM run per level); default: the material's impact model at the current drop")
            .number_list("inlet_levels", "fraction", "%", false, 0.0, 100.0,
                         "with inlet_matrix: fill levels of the inlet matrices, increasing (default 5 %, 50 %, 95 %); linear between them")
            .node("segregation", false, "size segregation at discharge (section 12.1): a segregation source, 'mixed' (default), "
                                        "{source: file, file: CSV} or {source: dem, ...} (the DEM of the filling, discharged by position)"),
        [](const core::Params& p, const core::ConfigNode& n, const BuildContext& c) {
          return std::make_unique<Bunker>(p, n, c);
        });
}

}  // namespace st::plant
