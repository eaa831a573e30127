/// Sources, screens, cooler, belts, splitter, mixer, blast furnace and the return-fines sink.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <optional>

#include "pbm/degradation.hpp"
#include "plant/partition.hpp"
#include "plant/units.hpp"

namespace st::plant {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
/// The sinter plant discharge: a source of given mass flow, PSD and temperature.
class SinterPlant final : public Unit {
 public:
  SinterPlant(const core::Params& p, const BuildContext& ctx)
      : Unit(ctx, "sinter_plant"), m_temperature(p.number("temperature")) {
    m_flow = Schedule::read(p.node("schedule"), "mass_flow", "mass_flow", "t/h", p.number("mass_flow"));
    m_psd = read_psd(p.node("psd"), classes());
  }
  std::vector<std::string> outlets() const override { return {"out"}; }
  bool is_source() const override { return true; }
  std::vector<Stream> steady(const std::vector<Stream>&) override { return evaluate(0.0, {}); }
  std::vector<Stream> evaluate(double t, const std::vector<Stream>&) override {
    Stream s = Stream::from_psd(classes(), m_n_origins, m_flow.at(t), m_psd, index(), m_temperature);
    m_fines_made = s.fines();
    return {s};
  }
  std::vector<double> breakpoints() const override { return m_flow.times(); }
  std::vector<std::pair<std::string, std::string>> details() const override {
    return {{"temperature", fmt::format("{:.0f} degC", m_temperature - 273.15)}};
  }

 private:
  double m_temperature;
  Schedule m_flow;
  Eigen::VectorXd m_psd;
};

// ---------------------------------------------------------------------------------------------
/// Degradation inside a unit that holds material for a residence time (screens, cooler, belts).
/// Steady state integrates the kinetics with CVODE; dynamic runs apply the transfer matrix linearised
/// around the last steady solution (exact without cushioning), so no ODE is solved inside the dynamic RHS.
struct Residence {
  pbm::DegradationKinetics kinetics;
  double residence_time = 0.0;
  void init(const BuildContext& ctx, double intensity, double tau) {
    kinetics = pbm::DegradationKinetics(*ctx.classes, *ctx.material, intensity);
    residence_time = tau;
  }
  /// Degrades `s` exactly (CVODE); returns the fines made [kg/s].
  double apply(Stream& s, const pbm::SizeClasses& c, std::size_t origin) {
    m_steady_feed = s;
    m_linearised.reset();
    const double before = s.fines();
    pbm::degrade_plug_flow(s, c, kinetics, residence_time, origin);
    return s.fines() - before;
  }
  /// Degrades `s` with the operator linearised around the last steady solution; returns the fines made [kg/s].
  double apply_linearised(Stream& s, const pbm::SizeClasses& c, std::size_t origin) const {
    if (!m_linearised) {  // once per steady solution: its exposure along the steady trajectory
      double exposure = 0.0;
      Stream feed = m_steady_feed;
      if (feed.mass.size() > 0) pbm::degrade_plug_flow(feed, c, kinetics, residence_time, origin, &exposure);
      m_linearised = pbm::plug_flow_operator(kinetics, exposure);
    }
    const double before = s.fines();
    s.apply(*m_linearised, c, origin);
    return s.fines() - before;
  }

 private:
  Stream m_steady_feed;
  mutable std::optional<pbm::BreakageMatrix> m_linearised;
};

/// A screen deck: vibration degradation over its residence time, then separation by a partition curve.
class Screen : public Unit {
 public:
  Screen(const core::Params& p, const BuildContext& ctx, std::string type)
      : Unit(ctx, std::move(type)), m_aperture(p.number("aperture")) {
    m_curve = partition_curves().create(p.node("partition"), {});
    m_residence.init(ctx, p.number("degradation_intensity"), p.number("residence_time"));
    const auto n = static_cast<Eigen::Index>(classes().size());
    m_to_over = Eigen::VectorXd(n);
    for (Eigen::Index i = 0; i < n; ++i)
      m_to_over(i) = m_curve->to_oversize(classes().mean_size(static_cast<std::size_t>(i)), m_aperture);
  }
  std::vector<std::string> outlets() const override { return {"oversize", "undersize"}; }
  bool misplaces() const override { return true; }
  std::vector<Stream> steady(const std::vector<Stream>& inlets) override {
    Stream s = mix(inlets);
    m_fines_made = m_residence.apply(s, classes(), index());
    return separate(s);
  }
  std::vector<Stream> evaluate(double, const std::vector<Stream>& inlets) override {
    Stream s = mix(inlets);
    m_fines_made = m_residence.apply_linearised(s, classes(), index());
    return separate(s);
  }
  std::vector<std::pair<std::string, std::string>> details() const override {
    return {{"aperture", fmt::format("{:g} mm", m_aperture * 1e3)},
            {"coarse in undersize", fmt::format("{:.2f} t/h", m_coarse_to_undersize * 3.6)},
            {"fines in oversize", fmt::format("{:.2f} t/h", m_fines_to_oversize * 3.6)}};
  }

 protected:
  /// Splits the degraded feed into the outlets {oversize, undersize}.
  virtual std::vector<Stream> separate(const Stream& s) {
    Stream under;
    Stream over = s.split(m_to_over, classes(), under);
    over.clear_misplaced();
    under.mark_misplaced(index());
    m_coarse_to_undersize = under.total() - under.fines();
    m_fines_to_oversize = over.fines();
    return {over, under};
  }

  double m_aperture;
  std::unique_ptr<PartitionCurve> m_curve;
  Residence m_residence;
  Eigen::VectorXd m_to_over;
  double m_coarse_to_undersize = 0.0, m_fines_to_oversize = 0.0;
};

core::Schema screen_schema(std::string name, std::string doc, double aperture_mm, double intensity) {
  return core::Schema(std::move(name), std::move(doc))
      .number("aperture", "length", "mm", aperture_mm, 0.1, 1000.0, "screen aperture (square mesh)")
      .node("partition", false, "partition curve: 'whiten' (default) or 'sharp', or a map with 'partition' and its keys")
      .number("residence_time", "time", "s", 15.0, 0.0, 3600.0, "time the material spends on the deck")
      .number("degradation_intensity", "dimensionless", "", intensity, 0.0, 1e4,
              "continuous degradation rate relative to belt conveying");
}

// ---------------------------------------------------------------------------------------------
/// The sinter cooler: sets the outlet temperature; some degradation over its residence time.
class Cooler final : public Unit {
 public:
  Cooler(const core::Params& p, const BuildContext& ctx) : Unit(ctx, "cooler"), m_out_t(p.number("outlet_temperature")) {
    m_residence.init(ctx, p.number("degradation_intensity"), p.number("residence_time"));
  }
  std::vector<std::string> outlets() const override { return {"out"}; }
  std::vector<Stream> steady(const std::vector<Stream>& inlets) override {
    Stream s = mix(inlets);
    m_fines_made = m_residence.apply(s, classes(), index());
    s.temperature = m_out_t;
    return {s};
  }
  std::vector<Stream> evaluate(double, const std::vector<Stream>& inlets) override {
    Stream s = mix(inlets);
    m_fines_made = m_residence.apply_linearised(s, classes(), index());
    s.temperature = m_out_t;
    return {s};
  }

 private:
  double m_out_t;
  Residence m_residence;
};

// ---------------------------------------------------------------------------------------------
/// A belt conveyor: plug flow over L / v with continuous degradation; in dynamic runs a chain of
/// well-mixed cells with the same mean residence time (transport delay and spreading).
class Belt final : public Unit {
 public:
  Belt(const core::Params& p, const BuildContext& ctx)
      : Unit(ctx, "belt"), m_length(p.number("length")), m_speed(p.number("speed")), m_incline(p.number("incline")),
        m_cells(static_cast<std::size_t>(p.integer("transport_cells"))) {
    m_tau = m_length / m_speed;
    m_residence.init(ctx, p.number("degradation_intensity"), m_tau);
  }
  double belt_speed() const override { return m_speed; }
  double belt_incline() const override { return m_incline; }
  std::vector<std::string> outlets() const override { return {"out"}; }
  bool holds_material() const override { return true; }
  std::vector<Stream> steady(const std::vector<Stream>& inlets) override {
    Stream s = mix(inlets);
    m_steady_in = s;
    m_fines_made = m_residence.apply(s, classes(), index());
    m_temperature = s.temperature;
    return {s};
  }
  std::vector<std::pair<std::string, std::string>> details() const override {
    return {{"residence time", fmt::format("{:.0f} s", m_tau)},
            {"lift", fmt::format("{:.1f} m", m_length * std::sin(m_incline))}};
  }

  std::size_t state_size() const override { return m_cells * packed_size(); }
  void init_state(double* y) override {
    // cell k holds the steady plug-flow stream degraded to the cell's mean age, times the cell time
    const double dt = m_tau / static_cast<double>(m_cells);
    for (std::size_t k = 0; k < m_cells; ++k) {
      Stream s = m_steady_in;
      pbm::degrade_plug_flow(s, classes(), m_residence.kinetics, (static_cast<double>(k) + 0.5) * dt, index());
      pack(s.scaled(dt), y + k * packed_size());
    }
  }
  std::vector<Stream> outflow(double, const double* y) const override {
    const double dt = m_tau / static_cast<double>(m_cells);
    return {unpack(y + (m_cells - 1) * packed_size(), m_temperature).scaled(1.0 / dt)};
  }
  void derivative(double, const double* y, const std::vector<Stream>& inlets, double* dydt) const override {
    const std::size_t ps = packed_size();
    const double dt = m_tau / static_cast<double>(m_cells);
    std::vector<double> in(ps, 0.0);
    pack(mix(inlets), in.data());
    for (std::size_t k = 0; k < m_cells; ++k) {
      const double* yk = y + k * ps;
      double* dk = dydt + k * ps;
      for (std::size_t i = 0; i < ps; ++i) dk[i] = in[i] - yk[i] / dt;
      for (std::size_t i = 0; i < ps; ++i) in[i] = yk[i] / dt;  // feeds the next cell
      add_degradation(m_residence.kinetics, yk, (static_cast<double>(k) + 0.5) * dt, dk);
    }
  }
  double holdup(const double* y) const override {
    double m = 0.0;
    for (std::size_t k = 0; k < m_cells; ++k)
      for (std::size_t i = 0; i < classes().size(); ++i) m += y[k * packed_size() + i];
    return m;
  }
  std::vector<std::pair<std::string, double>> monitors(const double* y) const override {
    return {{"holdup_t", holdup(y) / 1000.0}};
  }

 private:
  double m_length, m_speed, m_incline;
  std::size_t m_cells;
  double m_tau = 0.0;
  double m_temperature = 298.15;
  Residence m_residence;
  Stream m_steady_in;
};

// ---------------------------------------------------------------------------------------------
/// Splits a stream by fixed fractions into named outlets (no classification).
class Splitter final : public Unit {
 public:
  Splitter(const core::Params& p, const BuildContext& ctx) : Unit(ctx, "splitter") {
    const core::ConfigNode& outs = p.node("outlets");
    outs.require_list("a list of outlet names");
    for (const auto& o : outs.elements()) m_outlets.push_back(o.scalar("an outlet name"));
    const core::ConfigNode& fr = p.node("fractions");
    fr.require_list("a list of fractions, one per outlet");
    if (fr.size() != m_outlets.size()) fr.fail(fmt::format("{} fractions, one per outlet", m_outlets.size()));
    double sum = 0.0;
    for (const auto& f : fr.elements()) {
      const double v = core::read_quantity(f, "fraction", "");
      if (v < 0.0 || v > 1.0) f.fail("a fraction in [0, 1]");
      m_fractions.push_back(v);
      sum += v;
    }
    if (std::abs(sum - 1.0) > 1e-9) fr.fail("fractions that sum to 1", fmt::format("a sum of {:.12g}", sum));
    if (m_outlets.size() < 2) outs.fail("at least two outlets");
  }
  std::vector<std::string> outlets() const override { return m_outlets; }
  std::vector<Stream> steady(const std::vector<Stream>& inlets) override {
    Stream rest = mix(inlets);
    std::vector<Stream> out;
    double left = 1.0;
    for (std::size_t k = 0; k + 1 < m_fractions.size(); ++k) {
      const double share = left > 0.0 ? m_fractions[k] / left : 0.0;
      Stream remaining;
      const Eigen::VectorXd f = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(classes().size()), share);
      out.push_back(rest.split(f, classes(), remaining));
      rest = remaining;
      left -= m_fractions[k];
    }
    out.push_back(rest);
    return out;
  }

 private:
  std::vector<std::string> m_outlets;
  std::vector<double> m_fractions;
};

/// Joins its feeds (any unit accepts several feeds; the mixer exists to name the junction).
class Mixer final : public Unit {
 public:
  Mixer(const core::Params&, const BuildContext& ctx) : Unit(ctx, "mixer") {}
  std::vector<std::string> outlets() const override { return {"out"}; }
  std::vector<Stream> steady(const std::vector<Stream>& inlets) override { return {mix(inlets)}; }
};

// ---------------------------------------------------------------------------------------------
/// The blast furnace: its final screen sends the undersize to the return fines, the oversize is charged.
class BlastFurnace final : public Screen, public DemandSource {
 public:
  BlastFurnace(const core::Params& p, const BuildContext& ctx) : Screen(p, ctx, "blast_furnace") {
    m_demand = Schedule::read(p.node("demand_schedule"), "demand", "mass_flow", "t/h", p.number("demand"));
  }
  std::vector<std::string> outlets() const override { return {"undersize"}; }
  const Stream* charged() const override { return &m_charged; }
  const DemandSource* demand_source() const override { return has_demand() ? this : nullptr; }
  double demand(double t) const override { return m_demand.at(t); }
  bool has_demand() const override { return m_demand.at(0.0) > 0.0 || m_demand.times().size() > 1; }
  std::vector<double> breakpoints() const override { return m_demand.times(); }

 private:
  /// The oversize is charged; the only outlet is the undersize.
  std::vector<Stream> separate(const Stream& s) override {
    auto both = Screen::separate(s);
    m_charged = both[0];
    return {both[1]};
  }

  Schedule m_demand;
  Stream m_charged;
};

/// Collects return fines (the undersize of screens) and sends them back to the sinter plant.
class ReturnFines final : public Unit {
 public:
  ReturnFines(const core::Params&, const BuildContext& ctx) : Unit(ctx, "return_fines") {}
  std::vector<std::string> outlets() const override { return {}; }
  std::vector<Stream> steady(const std::vector<Stream>& inlets) override {
    m_received = mix(inlets);
    return {};
  }
  const Stream* received_return_fines() const override { return &m_received; }

 private:
  Stream m_received;
};

}  // namespace

Eigen::VectorXd read_psd(const core::ConfigNode& node, const pbm::SizeClasses& c) {
  node.require_map("a map passing size -> mass fraction, e.g. {100 mm: 9.4 %, 50 mm: 6.4 %, ...}");
  Eigen::VectorXd psd = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.size()));
  std::vector<bool> seen(c.size(), false);
  double sum = 0.0;
  for (const auto& [k, v] : node.entries()) {
    const double size = core::read_quantity(k, "length", "mm");
    std::size_t cls = c.size();
    for (std::size_t i = 0; i < c.size(); ++i)
      if (std::abs(c.upper(i) - size) <= 1e-9) cls = i;
    if (cls == c.size()) {
      std::string all;
      for (std::size_t i = 0; i < c.size(); ++i) all += (all.empty() ? "" : ", ") + fmt::format("{:g} mm", c.upper(i) * 1e3);
      k.fail("the passing (upper) size of a flowsheet class (" + all + ")");
    }
    if (seen[cls]) k.fail("each class once", "a second entry for " + c.label(cls));
    seen[cls] = true;
    const double f = core::read_quantity(v, "fraction", "");
    if (f < 0.0 || f > 1.0) v.fail("a mass fraction in [0, 1] (or 0-100 %)");
    psd(static_cast<Eigen::Index>(cls)) = f;
    sum += f;
  }
  if (std::abs(sum - 1.0) > 0.005) node.fail("mass fractions that sum to 100 % (within 0.5 %)", fmt::format("a sum of {:.3f} %", sum * 100));
  return psd / sum;
}

void register_basic_units(UnitRegistry& r) {
  r.add("sinter_plant",
        core::Schema("sinter_plant", "source: the sinter plant discharge")
            .number("mass_flow", "mass_flow", "t/h", std::nullopt, 0.0, 1e5, "sinter production")
            .node("psd", true, "map passing size -> mass fraction over the flowsheet classes")
            .number("temperature", "temperature", "degC", 25.0, -50.0, 1200.0, "sinter temperature")
            .node("schedule", false, "dynamic runs: list of {at: TIME, mass_flow: FLOW}"),
        [](const core::Params& p, const core::ConfigNode&, const BuildContext& c) {
          return std::make_unique<SinterPlant>(p, c);
        });
  r.add("screen", screen_schema("screen", "screen: oversize continues, undersize is return fines", 6.3, 20.0),
        [](const core::Params& p, const core::ConfigNode&, const BuildContext& c) {
          return std::make_unique<Screen>(p, c, "screen");
        });
  r.add("cooler",
        core::Schema("cooler", "sinter cooler: outlet temperature and some degradation")
            .number("outlet_temperature", "temperature", "degC", 100.0, -50.0, 1200.0, "temperature after cooling")
            .number("residence_time", "time", "min", 60.0, 0.0, 1e4, "time in the cooler")
            .number("degradation_intensity", "dimensionless", "", 0.05, 0.0, 1e4,
                    "continuous degradation rate relative to belt conveying"),
        [](const core::Params& p, const core::ConfigNode&, const BuildContext& c) { return std::make_unique<Cooler>(p, c); });
  r.add("belt",
        core::Schema("belt", "belt conveyor: plug flow over length/speed with continuous degradation")
            .number("length", "length", "m", std::nullopt, 0.1, 1e4, "conveying length")
            .number("speed", "speed", "m/s", 2.0, 0.05, 10.0, "belt speed")
            .number("incline", "angle", "deg", 0.0, -20.0, 20.0, "incline (sinter slides back beyond about 18 deg)")
            .number("degradation_intensity", "dimensionless", "", 1.0, 0.0, 1e4,
                    "continuous degradation rate relative to the material's reference (belt) rate")
            .integer("transport_cells", 3, 1, 100, "dynamic runs: well-mixed cells in series along the belt"),
        [](const core::Params& p, const core::ConfigNode&, const BuildContext& c) { return std::make_unique<Belt>(p, c); });
  r.add("splitter",
        core::Schema("splitter", "splits a stream by fixed fractions")
            .node("outlets", true, "list of outlet names")
            .node("fractions", true, "list of fractions, one per outlet, summing to 1"),
        [](const core::Params& p, const core::ConfigNode&, const BuildContext& c) { return std::make_unique<Splitter>(p, c); });
  r.add("mixer", core::Schema("mixer", "joins its feeds"),
        [](const core::Params& p, const core::ConfigNode&, const BuildContext& c) { return std::make_unique<Mixer>(p, c); });
  r.add("blast_furnace",
        screen_schema("blast_furnace", "sink: final screen, the oversize is charged, outlet 'undersize'", 5.0, 20.0)
            .number("demand", "mass_flow", "t/h", 0.0, 0.0, 1e5,
                    "dynamic runs: sinter drawn from the bunkers that feed it (0: takes what comes)")
            .node("demand_schedule", false, "dynamic runs: list of {at: TIME, demand: FLOW}"),
        [](const core::Params& p, const core::ConfigNode&, const BuildContext& c) {
          return std::make_unique<BlastFurnace>(p, c);
        });
  r.add("return_fines", core::Schema("return_fines", "sink: return fines back to the sinter plant"),
        [](const core::Params& p, const core::ConfigNode&, const BuildContext& c) {
          return std::make_unique<ReturnFines>(p, c);
        });
}

}  // namespace st::plant
