#include "dem/breakage_setup.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "pbm/size_classes.hpp"

namespace st::dem {

double ForceVelocity::a(const std::string& name, double mass) const {
  const auto it = per_template.find(name);
  if (it != per_template.end()) return it->second;
  return coefficient * std::pow(mass / reference_mass, exponent);
}

const core::Schema& BreakageSetup::force_velocity_schema() {
  static const core::Schema s =
      core::Schema("force_velocity", "eq. 10.3 maxCF = a v with the power law a = c (m / m_ref)^k of Figure 10.12")
          .number("coefficient", "force_per_speed", "N s/m", 1673.0, 1e-6, 1e12,
                  "c; default: fit of Table 10.3 (sinter B, Hooke), recalibrate with calibrate-force")
          .number("exponent", "dimensionless", "-", 0.495, 0.0, 3.0, "k; Table 10.3 gives 0.495 (sqrt(k_n m) would be 0.5)")
          .number("reference_mass", "mass", "kg", 1.0, 1e-9, 1e6, "m_ref");
  return s;
}

const core::Schema& BreakageSetup::calibration_schema() {
  static const core::Schema s =
      core::Schema("force calibration", "a file written by `sintertwin calibrate-force`")
          .text("scenario", "", "the scenario it was calibrated with")
          .include(force_velocity_schema())
          .node("templates", false, "list of {name, mass, a, impacts, velocities}");
  return s;
}

const core::Schema& BreakageSetup::breakable_schema() {
  static const core::Schema s = core::Schema("breakable", "a breakable root template")
                                    .text("template", std::nullopt, "a polyhedral template of the scenario")
                                    .number("class", "length", "mm", 0.0, 0.0, 1e4,
                                            "upper edge of its size class (0: the name's leading number)");
  return s;
}

const core::Schema& BreakageSetup::schema() {
  static const core::Schema s =
      core::Schema("breakage", "the particle-replacement breakage model (chapter 10)")
          .text("material", std::nullopt, "pbm material file: E_min, replacement probabilities or breakage function")
          .number_list("classes", "length", "mm", false, 1e-3, 1e4,
                       "upper edges of the size classes, coarsest first (default 100, 50, 40, 25, 16, 10, 6.3 mm)")
          .number("fines_cut", "length", "mm", 0.0, 0.0, 1e4, "return-fines cut, an inner edge (0: the finest class's upper edge)")
          .number_list("class_mean_mass", "mass", "g", false, 1e-9, 1e9,
                       "mean particle mass per class for eq. 10.1 (default: a sphere of the class's geometric mean size)")
          .node("breakable", true, "list of {template, class}")
          .integer("levels", 1, 1, 8, "breakage levels L (section 10.7)")
          .number("breakable_down_to", "length", "mm", 0.0, 0.0, 1e4,
                  "instead of levels: step fragments break again while their class's upper edge is at least this "
                  "(16 mm: the thesis's 16/25/40 mm bodies with L = 1/2/3, section 12.4.2; 0: off)")
          .integer("seeds_per_level", 2, 2, 64, "seeds s of a step pattern (Figure 10.10)")
          .integer("max_seeds", 30, 1, 2000, "most seeds of a direct pattern (finer fragments are represented coarser)")
          .number("min_volume_fraction", "fraction", "-", 0.1, 0.0, 0.9, "sliver merge threshold of the tessellation")
          .integer("delay", 50, 1, 1000000, "breakage delay in steps (50 sinter C, 100 sinter B)")
          .integer("seed", 1, 0, 4294967295L, "seed of the decision stream and of the tessellations")
          .choice("mode", {"replace", "label"}, "replace", "replace: fragments; label: keep the shape, take the class's name")
          .node("force_velocity", false, "{coefficient, exponent, reference_mass}")
          .text("calibration", "", "a calibrate-force file (per-template a and the power law; relative to the scenario)")
          .node("energy", false, "fracture energy model: none (default), griffith, fraction")
          .node("damage", false, "damage model: none (default), tavares")
          .text("cache", "", "HDF5 pattern-library cache (relative to the scenario); built once, reused when it matches")
          .number_list("probability_energies", "specific_energy", "J/kg", false, 0.0, 1e6,
                       "knots of tables generated from the breakage function (default 0 ... 300 J/kg)")
          .text("surface", "steel", "impact surface of generated tables (a surface of the material)")
          .number("temperature", "temperature", "degC", 25.0, -50.0, 1500.0, "sinter temperature of generated tables");
  return s;
}

namespace {
void read_force_velocity(const core::Params& p, ForceVelocity& fv) {
  fv.coefficient = p.number("coefficient");
  fv.exponent = p.number("exponent");
  fv.reference_mass = p.number("reference_mass");
}
}  // namespace

void read_force_calibration(const std::string& path, ForceVelocity& fv) {
  const core::ConfigNode root = core::load_yaml_file(path);
  const core::Params p = core::read_params(root, BreakageSetup::calibration_schema());
  read_force_velocity(p, fv);
  if (p.given("templates")) {
    static const core::Schema ts = core::Schema("calibrated template", "a template's measured a")
                                       .text("name", std::nullopt, "template name")
                                       .number("mass", "mass", "g", 0.0, 0.0, 1e9, "its mass")
                                       .number("a", "force_per_speed", "N s/m", std::nullopt, 1e-9, 1e12, "median maxCF / v")
                                       .integer("impacts", 0, 0, 100000000, "impacts per velocity")
                                       .number_list("velocities", "speed", "m/s", false, 0.0, 1e3, "impact speeds")
                                       .number("r2", "dimensionless", "-", 0.0, -1e9, 1.0, "R^2 of the line through 0");
    const core::ConfigNode list = p.node("templates");
    list.require_list("a list of calibrated templates");
    for (const auto& e : list.elements()) {
      const core::Params q = core::read_params(e, ts);
      fv.per_template[q.text("name")] = q.number("a");
    }
  }
}

std::shared_ptr<const BreakageSetup> BreakageSetup::from_node(const core::ConfigNode& node, const std::string& file,
                                                              const std::vector<ParticleTemplate>& templates) {
  const core::Params p = core::read_params(node, schema());
  auto s = std::make_shared<BreakageSetup>();
  s->file = file;
  {
    const std::string path = core::resolve_path(file, p.text("material"));
    if (!std::filesystem::is_regular_file(path)) p.node("material").fail("a readable material file", "'" + path + "' (no such file)");
    s->material = std::make_shared<pbm::Material>(pbm::Material::load(path));
  }
  {
    const std::vector<double> uppers =
        p.given("classes") ? p.number_list("classes") : std::vector<double>{0.1, 0.05, 0.04, 0.025, 0.016, 0.01, 0.0063};
    if (uppers.size() < 2) p.node("classes").fail("at least two classes");
    for (std::size_t k = 1; k < uppers.size(); ++k)
      if (!(uppers[k] < uppers[k - 1])) p.node("classes").fail("upper edges decreasing (coarsest first)");
    try {
      s->library.classes = pbm::SizeClasses::from_uppers(uppers, p.number("fines_cut"));
    } catch (const std::invalid_argument& e) {
      p.node("fines_cut").fail(std::string("an inner edge of 'classes' (") + e.what() + ")", fmt::format("{:g} mm", p.number("fines_cut") * 1e3));
    }
  }
  const std::vector<double>& cu = s->library.classes.uppers();
  const std::size_t nc = cu.size();
  if (p.given("class_mean_mass")) {
    s->library.class_mean_mass = p.number_list("class_mean_mass");
    if (s->library.class_mean_mass.size() != nc) p.node("class_mean_mass").fail(fmt::format("{} masses (one per class)", nc));
  } else {
    for (std::size_t k = 0; k < nc; ++k) {
      const double lower = k + 1 < nc ? cu[k + 1] : 0.5 * cu[k];
      const double d = std::sqrt(cu[k] * lower);
      s->library.class_mean_mass.push_back(s->material->density() * M_PI / 6.0 * d * d * d);
    }
  }
  s->library.levels = static_cast<int>(p.integer("levels"));
  s->library.breakable_down_to = p.number("breakable_down_to");
  if (p.given("levels") && p.given("breakable_down_to"))
    p.node("breakable_down_to").fail("either 'levels' or 'breakable_down_to'", "both");
  s->library.seeds_per_level = static_cast<int>(p.integer("seeds_per_level"));
  s->library.max_seeds = static_cast<int>(p.integer("max_seeds"));
  s->library.min_volume_fraction = p.number("min_volume_fraction");
  s->library.seed = static_cast<std::uint32_t>(p.integer("seed"));
  s->settings.delay = static_cast<int>(p.integer("delay"));
  s->settings.seed = static_cast<std::uint32_t>(p.integer("seed"));
  s->settings.label_only = p.text("mode") == "label";
  if (p.given("energy")) s->settings.energy = fracture_energies().create(p.node("energy"), {});
  if (p.given("damage")) s->settings.damage = damage_models().create(p.node("damage"), {});
  if (p.given("force_velocity")) read_force_velocity(core::read_params(p.node("force_velocity"), force_velocity_schema()), s->force_velocity);
  if (!p.text("calibration").empty()) {
    if (p.given("force_velocity")) p.node("calibration").fail("either 'force_velocity' or 'calibration', not both", "both");
    const std::string path = core::resolve_path(file, p.text("calibration"));
    if (!std::filesystem::is_regular_file(path)) p.node("calibration").fail("a readable calibration file", "'" + path + "' (no such file)");
    read_force_calibration(path, s->force_velocity);
  }
  if (!p.text("cache").empty()) s->cache = core::resolve_path(file, p.text("cache"));
  s->table_energies = p.given("probability_energies")
                          ? p.number_list("probability_energies")
                          : std::vector<double>{0, 2, 5, 10, 15, 20, 30, 40, 50, 70, 100, 150, 200, 300};
  for (std::size_t k = 1; k < s->table_energies.size(); ++k)
    if (!(s->table_energies[k] > s->table_energies[k - 1])) p.node("probability_energies").fail("increasing energies");
  try {
    s->surface_factor = s->material->surface_factor(p.text("surface"));
  } catch (const std::out_of_range&) {
    p.node("surface").fail("a surface of the material (closest: '" + core::closest(p.text("surface"), s->material->surfaces()) + "')",
                           "'" + p.text("surface") + "'");
  }
  s->temperature = p.number("temperature");
  // breakable roots
  const core::ConfigNode list = p.node("breakable");
  list.require_list("a list of {template, class}");
  std::vector<std::string> names;
  for (const auto& t : templates) names.push_back(t.name);
  for (const auto& e : list.elements()) {
    const core::Params q = core::read_params(e, breakable_schema());
    const std::string name = q.text("template");
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) q.node("template").fail("a template of the scenario (closest: '" + core::closest(name, names) + "')", "'" + name + "'");
    const ParticleTemplate& t = templates[static_cast<std::size_t>(it - names.begin())];
    if (!t.shape.polyhedron) q.node("template").fail("a polyhedral template (spheres cannot be tessellated)", "a sphere");
    double upper = q.number("class");
    if (upper == 0.0) {
      upper = ParticleTemplate::named_size(name);
      if (upper == 0.0) q.node("template").fail("a name with a leading size in mm, or a 'class' key", "'" + name + "'");
    }
    std::size_t cls = nc;
    for (std::size_t k = 0; k < nc; ++k)
      if (std::abs(cu[k] - upper) <= 1e-9) cls = k;
    if (cls == nc) (q.given("class") ? q.node("class") : q.node("template")).fail("a class upper edge of 'classes'", fmt::format("{:g} mm", upper * 1e3));
    if (cls + 1 == nc) (q.given("class") ? q.node("class") : q.node("template")).fail("a class above the finest (fines do not break)", fmt::format("{:g} mm", upper * 1e3));
    for (const auto& r : s->roots)
      if (r.first == name) q.node("template").fail("each template once", "'" + name + "' again");
    s->roots.emplace_back(name, cls);
  }
  if (s->roots.empty()) list.fail("at least one breakable template", "an empty list");
  // every class a body can have gets its table now, so that a bad one is reported with the location
  const PatternLibrary rule(s->library);
  for (std::size_t c = 0; c + 1 < nc; ++c) {
    bool used = false;
    for (const auto& r : s->roots) {
      // a body of class c exists when c is the root's class, or every step down to c makes breakable fragments
      bool reached = c >= r.second;
      for (std::size_t k = r.second + 1; k <= c && reached; ++k) reached = rule.step_fragments_breakable(static_cast<int>(k - r.second), k);
      used = used || reached;
    }
    if (!used) continue;
    try {
      s->tables.emplace(c, s->table_for(c));
    } catch (const std::exception& ex) {
      p.node("material").fail(fmt::format("replacement probabilities for the {:g} mm class ({})", cu[c] * 1e3, ex.what()));
    }
  }
  return s;
}

pbm::ReplacementTable BreakageSetup::table_for(std::size_t cls) const {
  const std::vector<double>& cu = library.classes.uppers();
  const std::size_t nc = cu.size();
  if (const pbm::ReplacementTable* t = material->replacement_table(cu[cls])) {
    std::vector<double> want(cu.begin() + static_cast<long>(cls), cu.end());
    bool same = t->class_upper().size() == want.size();
    for (std::size_t k = 0; same && k < want.size(); ++k) same = std::abs(t->class_upper()[k] - want[k]) <= 1e-9;
    if (!same)
      throw std::invalid_argument(fmt::format("the material's table for the {:g} mm fraction has other classes than the scenario's "
                                              "'classes' from {:g} mm down",
                                              cu[cls] * 1e3, cu[cls] * 1e3));
    return *t;
  }
  // generated from the breakage function: column `cls` of the impact matrix at every knot
  const pbm::SizeClasses& classes = library.classes;
  Eigen::MatrixXd prob(static_cast<Eigen::Index>(table_energies.size()), static_cast<Eigen::Index>(nc - cls));
  for (std::size_t r = 0; r < table_energies.size(); ++r) {
    const pbm::BreakageMatrix b = material->impact_matrix(classes, table_energies[r], surface_factor, temperature);
    for (std::size_t k = cls; k < nc; ++k) prob(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k - cls)) = b(k, cls);
  }
  return pbm::ReplacementTable(cls + 1 < nc ? cu[cls + 1] : 0.0, cu[cls], std::vector<double>(cu.begin() + static_cast<long>(cls), cu.end()),
                               table_energies, prob);
}

BreakageModel BreakageSetup::build(System& system, std::vector<std::string>* notes) const {
  std::vector<std::pair<int, std::size_t>> roots_idx;
  for (const auto& [name, cls] : roots) {
    const int t = system.find_template(name);
    if (t < 0) throw std::invalid_argument("breakage: template '" + name + "' is not in the system");
    roots_idx.emplace_back(t, cls);
  }
  PatternLibrary lib(library);
  const bool cached = !cache.empty() && PatternLibrary::load(cache, system, library, roots_idx, lib);
  if (!cached) {
    for (const auto& [t, cls] : roots_idx) lib.add_root(system, t, cls);
    if (!cache.empty()) lib.save(cache);
  }
  if (notes)
    notes->push_back(fmt::format("breakage: {} bodies, {} patterns, {} fragment templates ({})", lib.bodies().size(),
                                 lib.patterns().size(), lib.fragment_templates(),
                                 cached ? "read from the cache " + cache : cache.empty() ? "tessellated" : "tessellated, cached in " + cache));
  std::vector<BodyLaw> laws;
  for (const BreakableBody& b : lib.bodies()) {
    const ParticleTemplate& t = system.particle_template(b.tmpl);
    BodyLaw law;
    law.a = force_velocity.a(t.name, t.mass);
    // minimum breakage force: E_min of the class (Table 6.1, at its passing size) through eq. 10.3
    law.min_force = law.a * std::sqrt(2.0 * material->breakage_threshold(library.classes.upper(b.cls)));
    const auto table = tables.find(b.cls);
    law.table = table != tables.end() ? table->second : table_for(b.cls);  // set-ups made in code may lack it
    for (std::size_t k = 0; k < law.table.n_classes(); ++k) law.table_class.push_back(b.cls + k);
    // reference fracture energy (damage): where the own-class probability falls to 1/2
    const auto& e = law.table.energy();
    law.reference_energy = e.back();
    for (std::size_t k = 1; k < e.size(); ++k) {
      const double p0 = law.table.probability()(static_cast<Eigen::Index>(k - 1), 0),
                   p1 = law.table.probability()(static_cast<Eigen::Index>(k), 0);
      if (p1 <= 0.5 && p0 > 0.5) {
        law.reference_energy = e[k - 1] + (p0 - 0.5) / (p0 - p1) * (e[k] - e[k - 1]);
        break;
      }
    }
    laws.push_back(std::move(law));
  }
  return BreakageModel(system, std::move(lib), std::move(laws), settings);
}

}  // namespace st::dem
