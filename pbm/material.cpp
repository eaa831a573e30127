#include "pbm/material.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace st::pbm {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
}

const core::Schema& Material::schema() {
  static const core::Schema s =
      core::Schema("material", "a bulk material: breakage threshold, breakage function, surfaces, degradation")
          .text("name", std::nullopt, "material name, used by flowsheets")
          .text("description", "", "free text: origin of the parameters")
          .number("density", "density", "kg/m3", 3717.0, 100.0, 20000.0, "specific weight of the solid (section 5.2)")
          .number("bulk_density", "density", "kg/m3", 1642.0, 100.0, 20000.0, "bulk density (section 5.2)")
          .node("breakage_threshold", true,
                "map with lists passing_size and min_energy: no breakage below (Table 6.1)")
          .node("breakage_function", true, "registered breakage function (a map with 'model')")
          .node("surfaces", true, "map surface name -> degradation factor relative to steel (section 2.4.3)")
          .node("temperature_effect", false, "hot sinter breaks more (Figure 2.14)")
          .node("continuous", false, "continuous degradation by vibration and abrasion (section 2.4.8)")
          .node("replacement_probabilities", false,
                "list of replacement-probability tables of the DEM breakage model (section 10.1), "
                "written by 'sintertwin fit-material'");
  return s;
}

const core::Schema& Material::continuous_schema() {
  static const core::Schema s =
      core::Schema("continuous", "first-order degradation dm_i/dt = -S_i m_i + sum_j b_ij S_j m_j")
          .number("rate", "rate", "1/s", 2e-5, 0.0, 1.0, "S at the reference size and zero age, intensity 1 (a belt)")
          .number("reference_size", "length", "mm", 40.0, 1e-3, 1e4, "passing size of the reference rate")
          .number("size_exponent", "dimensionless", "", 1.0, -5.0, 5.0, "S ~ x^alpha: coarse particles degrade more")
          .number("log_time", "time", "s", 60.0, 1e-3, 1e9, "t0 of S(t) = S0/(1+t/t0): logarithmic trend")
          .number("cushioning", "dimensionless", "", 1.33, 0.0, 10.0, "c of S *= max(0, 1 - c w_fines)")
          .number("abrasion_share", "fraction", "", 0.7, 0.0, 1.0, "share of degraded mass going straight to fines")
          .number("progeny_exponent", "dimensionless", "", 1.0, 0.05, 10.0, "Gaudin-Schuhmann q of the rest")
          .number("fines_exponent", "dimensionless", "", 0.7, 0.05, 10.0, "q of (d/cut)^q within the fines");
  return s;
}

const core::Schema& Material::threshold_schema() {
  static const core::Schema s =
      core::Schema("breakage_threshold", "E_min over passing size, interpolated log-log (Table 6.1)")
          .number_list("passing_size", "length", "mm", true, 1e-3, 1e4, "passing sizes, increasing")
          .number_list("min_energy", "specific_energy", "J/kg", true, 0.0, inf, "E_min at each size");
  return s;
}

const core::Schema& Material::temperature_schema() {
  static const core::Schema s =
      core::Schema("temperature_effect", "breakage multiplier 1 + k (T - T_ref) above T_ref")
          .number("reference_temperature", "temperature", "degC", 25.0, -50.0, 1500.0, "T_ref")
          .number("per_kelvin", "per_kelvin", "1/K", 0.0, 0.0, 0.1, "k: relative increase of breakage per K");
  return s;
}

Material Material::load(const std::string& path) { return from_node(core::load_yaml_file(path)); }

Material Material::from_node(const core::ConfigNode& root) {
  const core::Params p = core::read_params(root, schema());
  Material m;
  m.m_file = root.file();
  m.m_name = p.text("name");
  m.m_density = p.number("density");
  m.m_bulk_density = p.number("bulk_density");

  // breakage threshold table
  const core::ConfigNode& th = p.node("breakage_threshold");
  const core::Params tp = core::read_params(th, threshold_schema());
  m.m_threshold_size = tp.number_list("passing_size");
  m.m_threshold_energy = tp.number_list("min_energy");
  if (m.m_threshold_size.empty() || m.m_threshold_size.size() != m.m_threshold_energy.size())
    th.child("min_energy").fail("as many min_energy values as passing sizes (at least one)");
  for (std::size_t i = 1; i < m.m_threshold_size.size(); ++i)
    if (!(m.m_threshold_size[i] > m.m_threshold_size[i - 1]))
      th.child("passing_size").fail("strictly increasing passing sizes");

  m.m_function = breakage_functions().create(p.node("breakage_function"), {});

  const core::ConfigNode& surf = p.node("surfaces");
  surf.require_map("a map surface -> factor, e.g. {steel: 1.0, sinter_bed: 0.34}");
  for (const auto& [k, v] : surf.entries()) {
    const double f = core::read_quantity(v, "dimensionless", "");
    if (f < 0.0 || f > 5.0) v.fail("a factor in [0, 5]");
    m.m_surfaces[k.scalar()] = f;
  }
  if (!m.m_surfaces.count("steel")) surf.fail("a map that includes 'steel' (the reference surface, factor 1)");

  if (p.given("temperature_effect")) {
    const core::Params t = core::read_params(p.node("temperature_effect"), temperature_schema());
    m.m_t_ref = t.number("reference_temperature");
    m.m_t_coeff = t.number("per_kelvin");
  }
  const core::Params c = core::read_params(p.node("continuous"), continuous_schema());
  m.m_continuous.rate = c.number("rate");
  m.m_continuous.reference_size = c.number("reference_size");
  m.m_continuous.size_exponent = c.number("size_exponent");
  m.m_continuous.log_time = c.number("log_time");
  m.m_continuous.cushioning = c.number("cushioning");
  m.m_continuous.abrasion_share = c.number("abrasion_share");
  m.m_continuous.progeny_exponent = c.number("progeny_exponent");
  m.m_continuous.fines_exponent = c.number("fines_exponent");
  if (p.given("replacement_probabilities")) {
    const core::ConfigNode& list = p.node("replacement_probabilities");
    list.require_list("a list of tables, one per parent fraction");
    for (const auto& e : list.elements()) {
      ReplacementTable t = ReplacementTable::from_node(e);
      if (m.replacement_table(t.parent_upper()))
        e.fail("one table per parent fraction", fmt::format("a second table for {:g} mm", t.parent_upper() * 1e3));
      m.m_replacement.push_back(std::move(t));
    }
  }
  return m;
}

double Material::breakage_threshold(double x) const {
  const auto& xs = m_threshold_size;
  const auto& es = m_threshold_energy;
  if (x <= xs.front()) return es.front();
  if (x >= xs.back()) return es.back();
  std::size_t k = 1;
  while (xs[k] < x) ++k;
  const double w = (std::log(x) - std::log(xs[k - 1])) / (std::log(xs[k]) - std::log(xs[k - 1]));
  if (es[k - 1] > 0.0 && es[k] > 0.0) return std::exp(std::log(es[k - 1]) + w * (std::log(es[k]) - std::log(es[k - 1])));
  return es[k - 1] + w * (es[k] - es[k - 1]);
}

const ReplacementTable* Material::replacement_table(double parent_upper) const {
  for (const auto& t : m_replacement)
    if (std::abs(t.parent_upper() - parent_upper) <= 1e-9 * parent_upper) return &t;
  return nullptr;
}

double Material::surface_factor(const std::string& surface) const {
  auto it = m_surfaces.find(surface);
  if (it == m_surfaces.end()) throw std::out_of_range("material '" + m_name + "' has no surface '" + surface + "'");
  return it->second;
}

std::vector<std::string> Material::surfaces() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : m_surfaces) out.push_back(k);
  return out;
}

double Material::temperature_factor(double t) const { return 1.0 + m_t_coeff * std::max(0.0, t - m_t_ref); }

BreakageMatrix Material::impact_matrix(const SizeClasses& classes, double e_cs, double surface_factor,
                                       double temperature) const {
  const auto n = static_cast<Eigen::Index>(classes.size());
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t j = 0; j < classes.size(); ++j)
    b.col(static_cast<Eigen::Index>(j)) =
        m_function->column(classes, j, e_cs, breakage_threshold(classes.passing_size(j)));
  BreakageMatrix steel(std::move(b), 1e-10);
  const double s = surface_factor * temperature_factor(temperature);
  return s == 1.0 ? steel : steel.scaled(s);
}

Eigen::MatrixXd Material::continuous_daughters(const SizeClasses& c) const {
  const auto n = static_cast<Eigen::Index>(c.size());
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t j = 0; j < c.n_coarse(); ++j) {
    Eigen::VectorXd col = Eigen::VectorXd::Zero(n);
    const double abrasion = (j + 1 == c.n_coarse()) ? 1.0 : m_continuous.abrasion_share;
    spread_gaudin_schuhmann(c, c.first_fines(), c.size() - 1, c.fines_cut(), 0.0, m_continuous.fines_exponent,
                            abrasion, col);
    if (abrasion < 1.0)
      spread_gaudin_schuhmann(c, j + 1, c.first_fines() - 1, c.lower(j), c.fines_cut(),
                              m_continuous.progeny_exponent, 1.0 - abrasion, col);
    b.col(static_cast<Eigen::Index>(j)) = col;
  }
  return b;
}

}  // namespace st::pbm
