/// Transfer points: a registered device turns the geometry into a sequence of impacts; a registered matrix
/// source turns the point into its breakage matrix: `analytic` (the material's breakage function at each
/// impact, their product), `file`, or a source another library registers (the coupling's `dem`).
#include "plant/transfer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "plant/units.hpp"

namespace st::plant {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double g = 9.81;

double fall_speed(double h) { return std::sqrt(2.0 * g * std::max(0.0, h)); }

/// The speeds normal and tangential to the receiving surface of a stream that leaves the discharging belt
/// along its incline and falls `drop` below its head pulley onto a belt that runs (and rises) along x.
/// Horizontal belts: fall_speed(drop) normal, |v_feed - v_receiving| tangential.
Impact landing(const TransferGeometry& x, double drop) {
  const Eigen::Vector2d v = landing_velocity(x, drop);
  const double vx = v.x(), vz = v.y();
  const double a = x.receiving_incline;
  const double nx = -std::sin(a), nz = std::cos(a);  // the receiving surface's normal
  const double wx = vx - x.receiving_speed * std::cos(a), wz = vz - x.receiving_speed * std::sin(a);
  const double wn = wx * nx + wz * nz;
  const double tx = wx - wn * nx, tz = wz - wn * nz;
  return {"receiving surface", std::abs(wn), std::sqrt(tx * tx + tz * tz), x.surface};
}

/// Belt-to-belt discharge: free fall from the head pulley onto the receiving surface, with both belts'
/// speeds and inclines.
class FreeDrop final : public TransferDevice {
 public:
  explicit FreeDrop(const core::Params&) {}
  std::vector<Impact> impacts(const TransferGeometry& x) const override { return {landing(x, x.drop_height)}; }
};

/// Drop into a bunker at a given fill level: the stream falls from the discharge onto the heap of material
/// in the bunker, whose surface stands `fill_level` x `depth` above the bottom; `drop_height` is the drop
/// to the bottom of the empty bunker. (A `bunker` unit models its inlet drop itself, as its level moves:
/// this device is the transfer point of a bunker modelled by its fill level alone.)
class BunkerDrop final : public TransferDevice {
 public:
  explicit BunkerDrop(const core::Params& p)
      : m_depth(p.number("depth")), m_level(p.number("fill_level")), m_bed(p.text("bed_surface")) {}
  double drop(const TransferGeometry& x) const { return std::max(0.0, x.drop_height - m_level * m_depth); }
  std::vector<Impact> impacts(const TransferGeometry& x) const override {
    TransferGeometry onto_heap = x;
    onto_heap.receiving_speed = 0.0;
    onto_heap.receiving_incline = 0.0;
    onto_heap.surface = m_bed;
    Impact i = landing(onto_heap, drop(x));
    i.what = "material in the bunker";
    return {i};
  }
  std::vector<std::string> surfaces() const override { return {m_bed}; }

 private:
  double m_depth, m_level;
  std::string m_bed;
};

/// Conventional chute with a baffle plate (section 7.2): the stream hits an inclined steel plate,
/// slides off it with a fraction of its tangential speed and falls the rest of the height.
class ChuteBaffle final : public TransferDevice {
 public:
  explicit ChuteBaffle(const core::Params& p)
      : m_h1(p.number("baffle_drop")), m_angle(p.number("baffle_angle")), m_keep(p.number("retained_speed")),
        m_plate(p.text("plate_surface")) {}
  std::vector<Impact> impacts(const TransferGeometry& x) const override {
    const double h1 = std::min(m_h1, x.drop_height);
    const double vz = fall_speed(h1), vx = x.feed_speed;
    // plate inclined at `angle` from the vertical, facing the stream
    const double vn = vx * std::cos(m_angle) + vz * std::sin(m_angle);
    const double vt = std::sqrt(std::max(0.0, vx * vx + vz * vz - vn * vn));
    const double v_after = m_keep * vt;  // sliding down the plate
    const double vz2 = std::sqrt(std::pow(v_after * std::cos(m_angle), 2) + 2.0 * g * std::max(0.0, x.drop_height - h1));
    const double vx2 = v_after * std::sin(m_angle);
    return {{"baffle plate", vn, vt, m_plate},
            {"receiving surface", vz2, std::abs(x.receiving_speed - vx2), x.surface}};
  }
  std::vector<std::string> surfaces() const override { return {m_plate}; }

 private:
  double m_h1, m_angle, m_keep;
  std::string m_plate;
};

/// Rock box: the stream falls onto its own material bed (sinter bed surface), then leaves the box
/// through its outlet and drops onto the belt.
class RockBox final : public TransferDevice {
 public:
  explicit RockBox(const core::Params& p)
      : m_outlet(p.number("outlet_drop")), m_bed_impacts(static_cast<int>(p.integer("bed_impacts"))),
        m_bed(p.text("bed_surface")) {}
  std::vector<Impact> impacts(const TransferGeometry& x) const override {
    const double h1 = std::max(0.0, x.drop_height - m_outlet);
    std::vector<Impact> out;
    for (int k = 0; k < m_bed_impacts; ++k) out.push_back({"rock box bed", fall_speed(h1), x.feed_speed, m_bed});
    out.push_back({"receiving surface", fall_speed(std::min(m_outlet, x.drop_height)), x.receiving_speed, x.surface});
    return out;
  }
  std::vector<std::string> surfaces() const override { return {m_bed}; }

 private:
  double m_outlet;
  int m_bed_impacts;
  std::string m_bed;
};

/// Dynamic transfer chute (FlowScrape, section 7.1): a short drop onto rubber chains running with the
/// receiving belt, directed transfer, and a small drop onto the belt at belt speed (soft loading).
class DynamicChute final : public TransferDevice {
 public:
  explicit DynamicChute(const core::Params& p)
      : m_entry(p.number("entry_drop")), m_exit(p.number("exit_drop")), m_chain(p.text("chain_surface")) {}
  std::vector<Impact> impacts(const TransferGeometry& x) const override {
    return {{"chain entry", fall_speed(std::min(m_entry, x.drop_height)), std::abs(x.feed_speed - chain_speed(x)), m_chain},
            {"receiving surface", fall_speed(m_exit), 0.0, x.surface}};
  }
  std::vector<std::string> surfaces() const override { return {m_chain}; }

 private:
  double m_entry, m_exit;
  std::string m_chain;
};

/// Cross-flow turbine above a bunker (chapter 12): a short drop onto the blades moving at tip speed,
/// flow through the turbine, then the remaining drop below it (reduced by the turbine diameter).
class CrossFlowTurbine final : public TransferDevice {
 public:
  explicit CrossFlowTurbine(const core::Params& p)
      : m_d(p.number("diameter")), m_omega(p.number("rotational_speed")), m_entry(p.number("entry_drop")),
        m_internal(static_cast<int>(p.integer("internal_impacts"))), m_blade(p.text("blade_surface")) {}
  std::vector<Impact> impacts(const TransferGeometry& x) const override {
    const double tip = 0.5 * m_d * m_omega;
    std::vector<Impact> out;
    out.push_back({"turbine blade", fall_speed(m_entry), std::abs(x.feed_speed - tip), m_blade});
    for (int k = 0; k < m_internal; ++k)
      out.push_back({"inside the turbine", fall_speed(0.5 * m_d), tip, "sinter_bed"});
    out.push_back({"receiving surface", fall_speed(x.drop_height - m_entry - m_d), 0.0, x.surface});
    return out;
  }
  std::vector<std::string> surfaces() const override { return {m_blade, "sinter_bed"}; }

 private:
  double m_d, m_omega, m_entry;
  int m_internal;
  std::string m_blade;
};

/// A user's own device: a triangle mesh from an STL file in the transfer point's frame (x along the
/// discharging belt, z up, origin on the receiving surface below the head pulley, which discharges at the
/// drop height). Only the DEM knows its impacts (matrix: dem); the file is checked when the flowsheet loads.
class StlGeometry final : public TransferDevice {
 public:
  StlGeometry(const core::Params& p, const core::ConfigNode& node) : m_surface(p.text("mesh_surface")) {
    const std::string path = core::resolve_path(node.file(), p.text("file"));
    if (!std::ifstream(path)) p.node("file").fail("a readable STL file", "'" + path + "'");
  }
  std::vector<Impact> impacts(const TransferGeometry&) const override { return {}; }
  std::vector<std::string> surfaces() const override { return {m_surface}; }
  bool has_impact_model() const override { return false; }

 private:
  std::string m_surface;
};

using DeviceRegistry = core::Registry<TransferDevice>;

const DeviceRegistry& devices() { return transfer_devices(); }
}  // namespace

Eigen::Vector2d landing_velocity(const TransferGeometry& x, double drop) {
  const double vz0 = x.feed_speed * std::sin(x.feed_incline);
  return {x.feed_speed * std::cos(x.feed_incline), -std::sqrt(vz0 * vz0 + 2.0 * g * std::max(0.0, drop))};
}

double chain_speed(const TransferGeometry& x) { return x.receiving_speed > 0.0 ? x.receiving_speed : x.feed_speed; }

const DeviceRegistry& transfer_devices() {
  static const DeviceRegistry registry = [] {
    DeviceRegistry r("transfer device", "model", "free_drop");
    r.add("free_drop", core::Schema("free_drop", "belt-to-belt discharge: free fall onto the receiving surface, with both belts' speeds and inclines"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<FreeDrop>(p); });
    r.add("stl_geometry",
          core::Schema("stl_geometry", "a user's own device from an STL mesh, for the DEM only (matrix: dem)")
              .text("file", std::nullopt, "STL mesh (relative to the flowsheet) in the transfer point's frame: x along "
                                          "the discharging belt, z up, origin on the receiving surface below the head pulley")
              .number("scale", "dimensionless", "", 1e-3, 1e-9, 1e9, "file unit in m (1e-3: the file is in mm)")
              .flag("flip_normals", false, "turn every triangle around (triangles face the particles)")
              .text("mesh_surface", "steel", "surface of the mesh (steel, conveyor_belt, rubber or sinter_bed)"),
          [](const core::Params& p, const core::ConfigNode& n) { return std::make_unique<StlGeometry>(p, n); });
    r.add("bunker_drop",
          core::Schema("bunker_drop", "drop into a bunker at a given fill level: onto the heap of its material")
              .number("depth", "length", "m", 10.0, 0.1, 100.0, "bunker depth from the rim to the bottom")
              .number("fill_level", "fraction", "", 0.5, 0.0, 1.0, "height of the material surface over the depth")
              .text("bed_surface", "sinter_bed", "surface of the material in the bunker"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<BunkerDrop>(p); });
    r.add("chute_baffle",
          core::Schema("chute_baffle", "conventional chute: baffle plate impact, then the receiving surface")
              .number("baffle_drop", "length", "m", 0.5, 0.0, 100.0, "fall from the discharge to the baffle plate")
              .number("baffle_angle", "angle", "deg", 20.0, 0.0, 80.0, "inclination of the plate from the vertical")
              .number("retained_speed", "fraction", "", 0.5, 0.0, 1.0, "share of tangential speed kept sliding off the plate")
              .text("plate_surface", "steel", "surface of the baffle plate"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<ChuteBaffle>(p); });
    r.add("rock_box",
          core::Schema("rock_box", "rock box: impact on its own material bed, then the outlet drop")
              .number("outlet_drop", "length", "m", 0.5, 0.0, 100.0, "drop from the box outlet to the belt")
              .integer("bed_impacts", 1, 0, 10, "impacts on the bed (material accumulation grinds)")
              .text("bed_surface", "sinter_bed", "surface of the accumulated material"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<RockBox>(p); });
    r.add("dynamic_chute",
          core::Schema("dynamic_chute", "dynamic transfer chute (FlowScrape): soft loading at belt speed")
              .number("entry_drop", "length", "m", 0.3, 0.0, 10.0, "drop onto the chains")
              .number("exit_drop", "length", "m", 0.1, 0.0, 10.0, "drop from the chains onto the belt")
              .text("chain_surface", "rubber", "surface of the chains"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<DynamicChute>(p); });
    r.add("cross_flow_turbine",
          core::Schema("cross_flow_turbine", "cross-flow turbine above a bunker (chapter 12)")
              .number("diameter", "length", "m", 1.2, 0.1, 10.0, "turbine diameter (reduces the drop below it)")
              .number("rotational_speed", "rotational_speed", "rpm", 5.0, 0.0, 200.0, "5 rpm against segregation, 30-40 rpm for energy recovery")
              .number("entry_drop", "length", "m", 0.5, 0.0, 10.0, "drop from the discharge onto the blades")
              .integer("internal_impacts", 1, 0, 10, "impacts inside the turbine (blades, material bed)")
              .text("blade_surface", "steel", "surface of the blades"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<CrossFlowTurbine>(p); });
    return r;
  }();
  return registry;
}

namespace {
/// Reads a breakage matrix file: CSV, n rows of n numbers (coarsest class first), '#' comments.
pbm::BreakageMatrix read_matrix_file(const std::string& path, const core::ConfigNode& where, std::size_t n) {
  std::ifstream in(path);
  if (!in) where.fail("a readable matrix file", "'" + path + "' (cannot open)");
  Eigen::MatrixXd b(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  std::string line;
  std::size_t row = 0, line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (row >= n) throw core::ConfigError({path, static_cast<int>(line_no), 1}, "", fmt::format("{} rows", n), "more rows");
    std::stringstream ss(line);
    std::string cell;
    std::size_t col = 0;
    int column_pos = 1;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || cell.find_first_not_of(" \t\r", static_cast<std::size_t>(end - cell.c_str())) != std::string::npos)
        throw core::ConfigError({path, static_cast<int>(line_no), column_pos}, "", "a number", "'" + cell + "'");
      if (col >= n) throw core::ConfigError({path, static_cast<int>(line_no), column_pos}, "", fmt::format("{} columns", n), "more");
      b(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(col++)) = v;
      column_pos += static_cast<int>(cell.size()) + 1;
    }
    if (col != n) throw core::ConfigError({path, static_cast<int>(line_no), 1}, "", fmt::format("{} columns", n), fmt::format("{}", col));
    ++row;
  }
  if (row != n) throw core::ConfigError({path, static_cast<int>(line_no), 1}, "", fmt::format("{} rows", n), fmt::format("{}", row));
  const std::string err = pbm::check_breakage_matrix(b, 1e-6);
  if (!err.empty()) where.fail("a valid breakage matrix (lower triangular, >= 0, columns summing to 1)", "'" + path + "': " + err);
  return pbm::BreakageMatrix(b, 1e-6);
}

/// The analytic source: the device's impacts, each an impact matrix of the material's breakage function at
/// its E_cs and surface, their product, B^count for identical transfers in series.
class AnalyticSource final : public MatrixSource {
 public:
  const pbm::BreakageMatrix& matrix(const TransferSpec& x) override {
    const double key = std::round(x.temperature * 10.0) / 10.0;
    if (m_cached && m_cached_t == key) return m_matrix;
    m_impacts = x.device_model->impacts(x.geometry);
    pbm::BreakageMatrix b = pbm::BreakageMatrix::identity(x.classes->size());
    for (const auto& im : m_impacts)
      b = x.material->impact_matrix(*x.classes, energy(x, im), x.material->surface_factor(im.surface), x.temperature).after(b);
    m_matrix = b.power(x.count);
    m_cached = true;
    m_cached_t = key;
    return m_matrix;
  }
  std::vector<std::pair<std::string, std::string>> details(const TransferSpec& x) const override {
    std::vector<std::pair<std::string, std::string>> d;
    for (const auto& im : m_impacts)
      d.emplace_back(im.what, fmt::format("{:.1f} m/s normal, {:.1f} m/s tangential, E_cs {:.1f} J/kg on {}",
                                          im.normal_speed, im.tangential_speed, energy(x, im), im.surface));
    return d;
  }

 private:
  static double energy(const TransferSpec& x, const Impact& im) {
    return 0.5 * (im.normal_speed * im.normal_speed + x.tangential_weight * im.tangential_speed * im.tangential_speed);
  }
  pbm::BreakageMatrix m_matrix;
  std::vector<Impact> m_impacts;
  bool m_cached = false;
  double m_cached_t = 0.0;
};

/// A matrix from a CSV file (`matrix_file`), read and checked when the flowsheet loads.
class FileSource final : public MatrixSource {
 public:
  explicit FileSource(const TransferSpec& x) {
    if (x.matrix_file.empty()) x.unit_node.fail("the key 'matrix_file' (matrix: file)");
    m_matrix = read_matrix_file(x.matrix_file, x.matrix_file_node, x.classes->size());
  }
  const pbm::BreakageMatrix& matrix(const TransferSpec&) override { return m_matrix; }
  std::vector<std::pair<std::string, std::string>> details(const TransferSpec& x) const override {
    return {{"matrix", "from file " + x.matrix_file}};
  }

 private:
  pbm::BreakageMatrix m_matrix;
};

class TransferPoint final : public Unit {
 public:
  TransferPoint(const core::Params& p, const core::ConfigNode& node, const BuildContext& ctx)
      : Unit(ctx, "transfer"), m_params(p) {
    TransferSpec& x = m_spec;
    x.node = ctx.name;
    x.flowsheet = node.file();
    x.unit_node = node;
    x.geometry.drop_height = p.number("drop_height");
    x.geometry.feed_speed = p.number("feed_speed");
    x.geometry.receiving_speed = p.number("receiving_speed");
    x.geometry.feed_incline = p.number("feed_incline");
    x.geometry.receiving_incline = p.number("receiving_incline");
    x.geometry.surface = p.text("surface");
    x.tangential_weight = p.number("tangential_weight");
    x.count = static_cast<int>(p.integer("count"));
    x.classes = ctx.classes;
    x.material = ctx.material;
    x.material_file = ctx.material ? ctx.material->file() : std::string();
    // the device: its model and, for other sources, its name and keys
    const core::ConfigNode dn = p.node("device");
    m_device = devices().create(dn, {});
    x.device = !dn.defined() ? std::string("free_drop") : dn.is_scalar() ? dn.scalar() : dn.child("model").scalar();
    x.device_params = core::read_params(dn.is_map() ? dn : core::ConfigNode(), devices().find(x.device)->schema, {"model"});
    x.device_model = m_device.get();
    surface_factor(*ctx.material, x.geometry.surface, p.given("surface") ? p.node("surface") : node);
    for (const auto& s : m_device->surfaces()) surface_factor(*ctx.material, s, p.given("device") ? p.node("device") : node);
    if (p.given("matrix_file")) {
      x.matrix_file = core::resolve_path(node.file(), p.text("matrix_file"));
      x.matrix_file_node = p.node("matrix_file");
    }
    // the unit's own `matrix`, else the flowsheet's `transfer_matrix`
    const core::ConfigNode mn = p.given("matrix") || !ctx.transfer_matrix.defined() ? p.node("matrix") : ctx.transfer_matrix;
    m_source = matrix_sources().create(mn, {}, x);
    m_source_name = !mn.defined() ? std::string("analytic") : mn.is_scalar() ? mn.scalar() : mn.child("source").scalar();
  }

  void link(const std::vector<const Unit*>& feeds, const std::vector<const Unit*>& receivers) override {
    if (!m_params.given("feed_speed"))
      for (const Unit* f : feeds)
        if (f->belt_speed() > 0.0) m_spec.geometry.feed_speed = f->belt_speed();
    if (!m_params.given("receiving_speed"))
      for (const Unit* r : receivers)
        if (r->belt_speed() > 0.0) m_spec.geometry.receiving_speed = r->belt_speed();
    if (!m_params.given("feed_incline"))
      for (const Unit* f : feeds)
        if (f->belt_speed() > 0.0) m_spec.geometry.feed_incline = f->belt_incline();
    if (!m_params.given("receiving_incline"))
      for (const Unit* r : receivers)
        if (r->belt_speed() > 0.0) m_spec.geometry.receiving_incline = r->belt_incline();
  }

  std::vector<std::string> outlets() const override { return {"out"}; }
  std::vector<MatrixSource*> breakage_sources() const override { return {m_source.get()}; }

  std::vector<Stream> steady(const std::vector<Stream>& inlets) override {
    Stream s = mix(inlets);
    m_spec.inflow_psd = s.psd();
    m_spec.mass_flow = s.total();
    m_spec.temperature = s.temperature;
    const double before = s.fines();
    s.apply(m_source->matrix(m_spec), classes(), index());
    m_fines_made = s.fines() - before;
    return {s};
  }
  std::vector<std::pair<std::string, std::string>> details() const override {
    std::vector<std::pair<std::string, std::string>> d;
    d.emplace_back("drop height", fmt::format("{:.2f} m", m_spec.geometry.drop_height));
    if (m_source_name != "analytic") d.emplace_back("matrix source", m_source_name);
    for (auto& line : m_source->details(m_spec)) d.push_back(std::move(line));
    return d;
  }

 private:
  core::Params m_params;
  TransferSpec m_spec;
  std::unique_ptr<TransferDevice> m_device;
  std::unique_ptr<MatrixSource> m_source;
  std::string m_source_name;
};

}  // namespace

void register_transfer_points(UnitRegistry& r) {
  std::string device_names;
  for (const auto& n : devices().names()) device_names += (device_names.empty() ? "" : ", ") + n;
  r.add("transfer",
        core::Schema("transfer", "transfer point: a device's impacts give the breakage matrix")
            .node("device", false, "device: " + device_names + " (a name, or a map with 'model' and its keys); default free_drop")
            .number("drop_height", "length", "m", std::nullopt, 0.0, 100.0, "height from the discharge to the receiving surface")
            .number("feed_speed", "speed", "m/s", 0.0, 0.0, 20.0, "discharging belt speed (default: the feeding belt's)")
            .number("receiving_speed", "speed", "m/s", 0.0, 0.0, 20.0, "receiving belt speed (default: the receiving belt's)")
            .number("feed_incline", "angle", "deg", 0.0, -20.0, 20.0,
                    "incline of the discharging belt, rising forward (default: the feeding belt's; free_drop)")
            .number("receiving_incline", "angle", "deg", 0.0, -20.0, 20.0,
                    "incline of the receiving belt, rising in its direction (default: the receiving belt's; free_drop)")
            .text("surface", "conveyor_belt", "receiving surface (a surface of the material)")
            .number("tangential_weight", "fraction", "", 0.2, 0.0, 1.0,
                    "weight of the tangential speed in E_cs = (v_n^2 + w v_t^2)/2 (tests were normal impacts)")
            .integer("count", 1, 1, 100, "identical transfers in series (eq. 2.31: B^count)")
            .node("matrix", false, "source of the breakage matrix: analytic (default), file, or a registered source "
                                   "(dem); a name, or a map with 'source' and its keys")
            .text("matrix_file", "", "CSV breakage matrix (matrix: file), coarsest class first"),
        [](const core::Params& p, const core::ConfigNode& n, const BuildContext& c) {
          return std::make_unique<TransferPoint>(p, n, c);
        });
}

void print_device_schemas(std::ostream& out) {
  for (const auto& e : devices().entries()) {
    out << "  device ";
    e.schema.print(out);
  }
}

ImpactSpectrum ImpactSpectrum::log_bins(std::vector<std::string> parts, std::size_t classes, double lo, double hi, std::size_t bins) {
  if (!(lo > 0.0) || !(hi > lo) || bins == 0) throw std::invalid_argument("ImpactSpectrum: bins need 0 < lo < hi");
  ImpactSpectrum s;
  for (std::size_t k = 0; k <= bins; ++k) s.edges.push_back(lo * std::pow(hi / lo, static_cast<double>(k) / static_cast<double>(bins)));
  s.parts = std::move(parts);
  s.classes = classes;
  s.counts.assign(s.parts.size() * classes * bins, 0.0);
  s.particles.assign(classes, 0.0);
  return s;
}

std::size_t ImpactSpectrum::bin_of(double e) const {
  const auto it = std::upper_bound(edges.begin(), edges.end(), e);
  if (it == edges.begin()) return 0;
  return std::min(bins() - 1, static_cast<std::size_t>(it - edges.begin()) - 1);
}

double ImpactSpectrum::total(std::size_t part) const {
  double t = 0.0;
  for (std::size_t k = part * classes * bins(); k < (part + 1) * classes * bins(); ++k) t += counts[k];
  return t;
}

void ImpactSpectrum::merge(const ImpactSpectrum& o) {
  if (o.edges != edges || o.parts != parts || o.classes != classes) throw std::invalid_argument("ImpactSpectrum: merging spectra of other parts or bins");
  for (std::size_t k = 0; k < counts.size(); ++k) counts[k] += o.counts[k];
  for (std::size_t k = 0; k < particles.size(); ++k) particles[k] += o.particles[k];
}

MatrixSourceRegistry& matrix_sources() {
  static MatrixSourceRegistry registry = [] {
    MatrixSourceRegistry r("matrix source", "source", "analytic");
    r.add("analytic",
          core::Schema("analytic", "the device's impacts and the material's breakage function (section 2.9, chapter 6)"),
          [](const core::Params&, const core::ConfigNode& where, const TransferSpec& x) {
            if (x.device_model && !x.device_model->has_impact_model())
              (where.defined() ? where : x.unit_node)
                  .fail("a device with an analytic impact model (matrix: analytic)",
                        "'" + x.device + "': its geometry is known only to the DEM; use matrix: dem");
            return std::make_unique<AnalyticSource>();
          });
    r.add("file", core::Schema("file", "a CSV matrix named by the unit's 'matrix_file' key"),
          [](const core::Params&, const core::ConfigNode&, const TransferSpec& x) { return std::make_unique<FileSource>(x); });
    return r;
  }();
  return registry;
}

}  // namespace st::plant
