#include "dem/breakage_model.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace st::dem {

// ------------------------------------------------------------------------------------- sub-models

namespace {
class NoFractureEnergy final : public FractureEnergy {
 public:
  double energy(double, double, double) const override { return 0.0; }
};
/// Griffith: the surface energy of the new surface.
class GriffithEnergy final : public FractureEnergy {
 public:
  explicit GriffithEnergy(double gamma) : m_gamma(gamma) {}
  double energy(double, double, double new_surface) const override { return m_gamma * std::max(0.0, new_surface); }

 private:
  double m_gamma;  ///< [J/m2]
};
/// A fixed fraction of the impact energy m E_cs.
class FractionEnergy final : public FractureEnergy {
 public:
  explicit FractionEnergy(double f) : m_fraction(f) {}
  double energy(double mass, double e_cs, double) const override { return m_fraction * mass * e_cs; }

 private:
  double m_fraction;  ///< [-]
};

class NoDamage final : public DamageModel {
 public:
  double effective_energy(double e, double) const override { return e; }
  double after_survival(double d, double, double) const override { return d; }
};
/// Tavares and King: E_n = E_{n-1} (1 - D_n) (eq. 2.43) with D_n from eq. 2.44. The particle's
/// strength relative to a fresh one is 1 - D (D the accumulated damage), so an impact of E_cs acts as
/// E_cs / (1 - D) on a fresh particle's probabilities.
class TavaresDamage final : public DamageModel {
 public:
  explicit TavaresDamage(double gamma) : m_gamma(gamma) {}
  double effective_energy(double e, double d) const override { return e / std::max(1.0 - d, 1e-6); }
  double after_survival(double d, double e, double e_ref) const override {
    const double strength = std::max(1.0 - d, 1e-6) * e_ref;  // E_{n-1}
    const double dn = tavares_damage(std::min(1.0, e / strength), m_gamma);
    return 1.0 - (1.0 - d) * (1.0 - dn);
  }

 private:
  double m_gamma;
};
}  // namespace

double tavares_damage(double x, double gamma) {
  if (!(x > 0.0)) return 0.0;
  if (x >= 1.0) return 1.0;
  const double p = 2.0 * gamma / 5.0;
  double d = 0.0;
  for (int k = 0; k < 1000; ++k) {  // monotone from below to the smallest root in (0, 1)
    const double next = std::pow(2.0 * gamma / (2.0 * gamma - 5.0 * d + 5.0) * x, p);
    if (std::abs(next - d) < 1e-15) return next;
    d = next;
  }
  return d;
}

const FractureEnergyRegistry& fracture_energies() {
  static const FractureEnergyRegistry r = [] {
    FractureEnergyRegistry reg("fracture energy model", "model", "none");
    reg.add("none", core::Schema("none", "fragments keep the parent's kinetic energy (the thesis's model)"),
            [](const core::Params&, const core::ConfigNode&) { return std::make_unique<NoFractureEnergy>(); });
    reg.add("griffith",
            core::Schema("griffith", "surface energy times the new surface of the pattern (Griffith)")
                .number("surface_energy", "energy_per_area", "J/m2", std::nullopt, 0.0, 1e9, "energy per new surface"),
            [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<GriffithEnergy>(p.number("surface_energy")); });
    reg.add("fraction",
            core::Schema("fraction", "a fraction of the impact energy m E_cs")
                .number("fraction", "fraction", "-", std::nullopt, 0.0, 1.0, "share of m E_cs taken at breakage"),
            [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<FractionEnergy>(p.number("fraction")); });
    return reg;
  }();
  return r;
}

const DamageRegistry& damage_models() {
  static const DamageRegistry r = [] {
    DamageRegistry reg("damage model", "model", "none");
    reg.add("none", core::Schema("none", "every impact is judged on a fresh particle (the thesis's model)"),
            [](const core::Params&, const core::ConfigNode&) { return std::make_unique<NoDamage>(); });
    reg.add("tavares",
            core::Schema("tavares", "continuum damage over sub-critical impacts (Tavares and King, eqs. 2.43/2.44)")
                .number("gamma", "dimensionless", "-", 5.0, 0.1, 100.0, "damage parameter gamma of eq. 2.44"),
            [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<TavaresDamage>(p.number("gamma")); });
    return reg;
  }();
  return r;
}

// ------------------------------------------------------------------------------------- the model

BreakageModel::BreakageModel(System& system, PatternLibrary library, std::vector<BodyLaw> laws, BreakageSettings settings)
    : m_library(std::move(library)), m_laws(std::move(laws)), m_settings(std::move(settings)), m_rng(m_settings.seed) {
  if (m_laws.size() != m_library.bodies().size()) throw std::invalid_argument("breakage model: one law per breakable body");
  for (std::size_t b = 0; b < m_laws.size(); ++b) {
    const BodyLaw& l = m_laws[b];
    if (!(l.a > 0.0)) throw std::invalid_argument("breakage model: the force-velocity parameter a must be positive");
    if (l.table_class.size() != l.table.n_classes()) throw std::invalid_argument("breakage model: table classes unmapped");
    for (std::size_t k = 0; k < l.table_class.size(); ++k) {
      const std::size_t c = l.table_class[k];
      const BreakableBody& body = m_library.bodies()[b];
      if (c != body.cls && (c >= body.pattern.size() || body.pattern[c] < 0))
        throw std::invalid_argument(fmt::format("breakage model: no pattern for class {} of '{}'", m_library.class_label(c),
                                                system.particle_template(body.tmpl).name));
    }
  }
  if (m_settings.label_only) {
    m_label_template.assign(m_library.patterns().size(), -1);
    for (std::size_t p = 0; p < m_library.patterns().size(); ++p) {
      const LibraryPattern& lp = m_library.patterns()[p];
      const BreakableBody& body = m_library.bodies()[static_cast<std::size_t>(lp.body)];
      if (body.level != 1) continue;
      ParticleTemplate t = system.particle_template(body.tmpl);
      t.name = lp.pattern.name + "_label";
      m_label_template[p] = system.add_template(t);
    }
  }
}

std::int64_t BreakageModel::new_record(std::uint64_t id) {
  std::int64_t slot;
  if (!m_free.empty()) {
    slot = m_free.back();
    m_free.pop_back();
  } else {
    slot = static_cast<std::int64_t>(m_records.size());
    m_records.emplace_back();
  }
  Record& r = m_records[static_cast<std::size_t>(slot)];
  r = Record{};
  r.id = id;
  r.used = true;
  return slot;
}

void BreakageModel::free_record(System& system, std::size_t i) {
  const std::int64_t slot = system.state_slot(i);
  if (slot < 0) return;
  m_records[static_cast<std::size_t>(slot)].used = false;
  m_free.push_back(slot);
  system.set_state_slot(i, -1);
}

std::size_t BreakageModel::breakages() const {
  std::size_t n = 0;
  for (const auto& e : m_events) n += e.pattern >= 0 ? 1 : 0;
  return n;
}

std::size_t BreakageModel::active_records() const { return m_records.size() - m_free.size(); }

void BreakageModel::Watch::flag(const System& system, std::size_t lo, std::size_t hi, std::vector<std::size_t>& flagged) const {
  for (std::size_t i = lo; i < hi; ++i) {
    const auto t = static_cast<std::size_t>(system.template_of(i));
    // a template newer than the table is looked at; as after_step's test, so is a NaN force
    if (t >= breakable.size() || (breakable[t] && (system.state_slot(i) >= 0 || !(system.compressive_force(i) < min_force[t]))))
      flagged.push_back(i);
  }
}

void BreakageModel::after_step(System& system) {
  m_due.clear();
  const std::vector<int>& body_of = m_library.body_of_template();
  const std::size_t n = system.size();
  // the step's threads flag the particles to look at (Watch); a new table when templates were added
  if (!m_watch || m_watched != &system || m_watch->breakable.size() != system.template_count()) {
    auto watch = std::make_shared<Watch>();
    watch->breakable.assign(system.template_count(), 0);
    watch->min_force.assign(system.template_count(), 0.0);
    for (std::size_t t = 0; t < watch->min_force.size() && t < body_of.size(); ++t)
      if (body_of[t] >= 0) {
        watch->breakable[t] = 1;
        watch->min_force[t] = m_laws[static_cast<std::size_t>(body_of[t])].min_force;
      }
    m_watch = std::move(watch);
    m_watch_number = system.add_watch(m_watch);
    m_watched = &system;
  }
  auto look_at = [&](std::size_t i) {
    const auto t = static_cast<std::size_t>(system.template_of(i));
    if (t >= body_of.size() || body_of[t] < 0) return;  // not breakable: skip everything
    const BodyLaw& law = m_laws[static_cast<std::size_t>(body_of[t])];
    const double cf = system.compressive_force(i);
    std::int64_t slot = system.state_slot(i);
    if (slot < 0) {
      if (cf < law.min_force) return;
      slot = new_record(system.id(i));
      system.set_state_slot(i, slot);
    }
    Record& r = m_records[static_cast<std::size_t>(slot)];
    const double due = advance(r.state, cf, BreakageRule{law.min_force, m_settings.delay}, system.compressive_partner(i));
    if (due > 0.0) {
      m_due.push_back({system.id(i), due, r.state.max_partner});
    } else if (r.state.timer == 0 && r.state.max_cf == 0.0 && r.state.cf_1 < law.min_force && r.damage == 0.0 &&
               law.min_force > 0.0) {
      // idle below the minimum force: no peak can follow from this history (a new record starting
      // from zeros detects the same peaks), so the record is released
      free_record(system, i);
    }
  };
  // in index order either way (the decisions draw from one stream in that order)
  if (const std::vector<std::size_t>* flagged = system.watched(m_watch_number)) {
    for (std::size_t i : *flagged) look_at(i);
    for (std::size_t i = system.watched_size(); i < n; ++i) look_at(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) look_at(i);
  }
  for (const Due& d : m_due) decide(system, d.id, d.max_cf, d.partner);
  if (system.steps() % 10000 == 0) collect(system);
}

void BreakageModel::collect(System& system) {
  for (std::size_t s = 0; s < m_records.size(); ++s)
    if (m_records[s].used && !system.contains(m_records[s].id)) {  // left the domain
      m_records[s].used = false;
      m_free.push_back(static_cast<std::int64_t>(s));
    }
}

void BreakageModel::decide(System& system, std::uint64_t id, double max_cf, int partner) {
  std::size_t i = system.index_of(id);
  const int tmpl = system.template_of(i);
  const int b = m_library.body_of_template()[static_cast<std::size_t>(tmpl)];
  const BodyLaw& law = m_laws[static_cast<std::size_t>(b)];
  const BreakableBody& body = m_library.bodies()[static_cast<std::size_t>(b)];
  Record& rec = m_records[static_cast<std::size_t>(system.state_slot(i))];
  BreakageEvent ev;
  ev.time = system.time();
  ev.step = system.steps();
  ev.parent = id;
  ev.parent_template = tmpl;
  ev.max_cf = max_cf;
  ev.partner = partner;
  const double v = max_cf / law.a;  // eq. 10.3
  ev.e_cs = 0.5 * v * v;            // eq. 2.13
  ev.damage = rec.damage;
  const double e_eff = m_settings.damage ? m_settings.damage->effective_energy(ev.e_cs, rec.damage) : ev.e_cs;
  const Eigen::VectorXd p = law.table.at(e_eff);
  ev.u = static_cast<double>(m_rng()) / 4294967296.0;
  const int k = choose_class(std::vector<double>(p.data(), p.data() + p.size()), ev.u);
  const std::size_t cls = law.table_class[static_cast<std::size_t>(k)];
  if (cls == body.cls) {  // survived
    if (m_settings.damage) rec.damage = m_settings.damage->after_survival(rec.damage, ev.e_cs, law.reference_energy);
    m_events.push_back(ev);
    return;
  }
  ev.pattern = body.pattern[cls];
  const LibraryPattern& lp = m_library.patterns()[static_cast<std::size_t>(ev.pattern)];
  free_record(system, i);
  if (m_settings.label_only) {
    const int label = m_label_template.empty() ? -1 : m_label_template[static_cast<std::size_t>(ev.pattern)];
    if (label < 0) throw std::logic_error("breakage: no label template for pattern " + lp.pattern.name);
    system.set_template(i, label);
    ev.first_fragment = id;
    ev.fragments = 1;
    m_events.push_back(ev);
    return;
  }
  const double mass = system.particle_template(tmpl).mass;
  const Replacement rep = replace_particle(system, i, lp.pattern);
  ev.first_fragment = rep.fragments.empty() ? 0 : rep.fragments.front();
  ev.fragments = static_cast<std::uint32_t>(rep.fragments.size());
  ev.mass_error = rep.mass_error;
  ev.momentum_error = rep.momentum_error;
  ev.angular_momentum_error = rep.angular_momentum_error;
  if (m_settings.energy) {
    ev.energy_requested = m_settings.energy->energy(mass, ev.e_cs, lp.new_surface);
    if (ev.energy_requested > 0.0) {
      double kinetic = 0.0;
      for (std::uint64_t f : rep.fragments) {
        const std::size_t j = system.index_of(f);
        kinetic += 0.5 * system.particle_template(system.template_of(j)).mass * system.velocity(j).squaredNorm() +
                   0.5 * system.angular_momentum(j).dot(system.angular_velocity(j));
      }
      // kinetic energy is quadratic in the velocities: one common factor removes exactly the request
      // (or all there is; the rest is reported as not available)
      const double factor = kinetic > 0.0 ? std::sqrt(std::max(0.0, 1.0 - ev.energy_requested / kinetic)) : 1.0;
      for (std::uint64_t f : rep.fragments) system.scale_motion(system.index_of(f), factor);
      ev.energy_removed = kinetic * (1.0 - factor * factor);
    }
  }
  m_events.push_back(ev);
}

void BreakageModel::write_events(core::Hdf5Writer& out, const std::string& g) const {
  out.group(g);
  const std::uint64_t n = m_events.size();
  std::vector<double> time, cf, e, u, me, pe, le, er, ed, dmg;
  std::vector<std::uint64_t> step, parent, first, count;
  std::vector<std::int64_t> tmpl, pattern, partner;
  for (const auto& ev : m_events) {
    partner.push_back(ev.partner);
    time.push_back(ev.time);
    cf.push_back(ev.max_cf);
    e.push_back(ev.e_cs);
    u.push_back(ev.u);
    me.push_back(ev.mass_error);
    pe.push_back(ev.momentum_error);
    le.push_back(ev.angular_momentum_error);
    er.push_back(ev.energy_requested);
    ed.push_back(ev.energy_removed);
    dmg.push_back(ev.damage);
    step.push_back(ev.step);
    parent.push_back(ev.parent);
    first.push_back(ev.first_fragment);
    count.push_back(ev.fragments);
    tmpl.push_back(ev.parent_template);
    pattern.push_back(ev.pattern);
  }
  out.write(g + "/time", time, {n}, "s");
  out.write(g + "/step", step, {n});
  out.write(g + "/parent", parent, {n});
  out.write(g + "/parent_template", tmpl, {n});
  out.write(g + "/pattern", pattern, {n});
  out.write(g + "/max_compressive_force", cf, {n}, "N");
  out.write(g + "/partner", partner, {n});
  out.attribute(g + "/partner", "meaning", "strongest normal force at the peak: wall index (scenario order), -1 a particle, -2 unknown");
  out.write(g + "/specific_energy", e, {n}, "J/kg (E_cs = (maxCF / a)^2 / 2)");
  out.write(g + "/draw", u, {n}, "uniform [0, 1)");
  out.write(g + "/first_fragment", first, {n});
  out.write(g + "/fragments", count, {n});
  out.write(g + "/mass_error", me, {n}, "relative");
  out.write(g + "/momentum_error", pe, {n}, "relative");
  out.write(g + "/angular_momentum_error", le, {n}, "relative");
  out.write(g + "/energy_requested", er, {n}, "J");
  out.write(g + "/energy_removed", ed, {n}, "J");
  out.write(g + "/damage", dmg, {n}, "before the decision");
  std::vector<std::string> names;
  std::vector<std::int64_t> kinds, bodies, fragments;
  std::vector<double> target, surface;
  for (const auto& p : m_library.patterns()) {
    names.push_back(p.pattern.name);
    kinds.push_back(static_cast<std::int64_t>(p.kind));
    bodies.push_back(m_library.bodies()[static_cast<std::size_t>(p.body)].tmpl);
    fragments.push_back(static_cast<std::int64_t>(p.pattern.templates.size()));
    target.push_back(m_library.options().classes.upper(p.target));
    surface.push_back(p.new_surface);
  }
  const std::uint64_t np = names.size();
  out.write_strings(g + "/pattern_names", names.empty() ? std::vector<std::string>{""} : names);
  out.write(g + "/pattern_kind", kinds, {np});
  out.write(g + "/pattern_body_template", bodies, {np});
  out.write(g + "/pattern_fragments", fragments, {np});
  out.write(g + "/pattern_class_upper", target, {np}, "m");
  out.write(g + "/pattern_new_surface", surface, {np}, "m2");
  out.attribute(g + "/pattern_kind", "meaning", "0 step, 1 compound, 2 direct");
}

void BreakageModel::save_state(core::Hdf5Writer& out, const std::string& g) const {
  out.group(g);
  std::vector<double> rec;
  std::vector<std::uint64_t> ids;
  for (const auto& r : m_records) {
    rec.insert(rec.end(), {r.state.cf_2, r.state.cf_1, r.state.max_cf, static_cast<double>(r.state.timer), r.damage,
                           r.used ? 1.0 : 0.0, static_cast<double>(r.state.partner_1), static_cast<double>(r.state.max_partner)});
    ids.push_back(r.id);
  }
  out.write(g + "/records", rec, {m_records.size(), 8},
            "CF(t-2) N, CF(t-1) N, maxCF N, timer, damage, used, partner at t-1, partner at maxCF");
  out.write(g + "/record_ids", ids, {ids.size()});
  out.write(g + "/free", m_free, {m_free.size()});
  std::ostringstream rng;
  rng << m_rng;
  out.write_strings(g + "/rng", {rng.str()});
}

void BreakageModel::load_state(const core::Hdf5Reader& in, const std::string& g) {
  const std::vector<double> rec = in.doubles(g + "/records");
  const std::vector<std::uint64_t> ids = in.u64(g + "/record_ids");
  // 8 numbers per record; checkpoints before the partners held 6
  const std::size_t w = !ids.empty() && rec.size() == 6 * ids.size() ? 6 : 8;
  if (rec.size() != w * ids.size()) throw std::runtime_error("checkpoint: breakage records do not match");
  m_records.assign(ids.size(), Record{});
  for (std::size_t k = 0; k < ids.size(); ++k) {
    Record& r = m_records[k];
    r.state.cf_2 = rec[w * k];
    r.state.cf_1 = rec[w * k + 1];
    r.state.max_cf = rec[w * k + 2];
    r.state.timer = static_cast<int>(rec[w * k + 3]);
    r.damage = rec[w * k + 4];
    r.used = rec[w * k + 5] != 0.0;
    if (w == 8) {
      r.state.partner_1 = static_cast<int>(rec[w * k + 6]);
      r.state.max_partner = static_cast<int>(rec[w * k + 7]);
    }
    r.id = ids[k];
  }
  m_free = in.i64(g + "/free");
  std::istringstream rng(in.strings(g + "/rng").at(0));
  rng >> m_rng;
  m_events.clear();
}

void BreakageModel::load_events(const core::Hdf5Reader& in, const std::string& g) {
  m_events.clear();
  if (!in.exists(g + "/time")) return;
  const auto time = in.doubles(g + "/time"), cf = in.doubles(g + "/max_compressive_force"), e = in.doubles(g + "/specific_energy"),
             u = in.doubles(g + "/draw"), me = in.doubles(g + "/mass_error"), pe = in.doubles(g + "/momentum_error"),
             le = in.doubles(g + "/angular_momentum_error"), er = in.doubles(g + "/energy_requested"),
             ed = in.doubles(g + "/energy_removed"), dmg = in.doubles(g + "/damage");
  const auto step = in.u64(g + "/step"), parent = in.u64(g + "/parent"), first = in.u64(g + "/first_fragment"),
             count = in.u64(g + "/fragments");
  const auto tmpl = in.i64(g + "/parent_template"), pattern = in.i64(g + "/pattern");
  const auto partner = in.exists(g + "/partner") ? in.i64(g + "/partner") : std::vector<std::int64_t>(time.size(), -2);
  const std::size_t n = time.size();
  for (const std::size_t m : {cf.size(), e.size(), u.size(), me.size(), pe.size(), le.size(), er.size(), ed.size(), dmg.size(),
                              step.size(), parent.size(), first.size(), count.size(), tmpl.size(), pattern.size(), partner.size()})
    if (m != n) throw std::runtime_error("results file: the breakage events under " + g + " differ in length");
  for (std::size_t k = 0; k < n; ++k) {
    BreakageEvent ev;
    ev.time = time[k];
    ev.step = step[k];
    ev.parent = parent[k];
    ev.parent_template = static_cast<int>(tmpl[k]);
    ev.pattern = static_cast<int>(pattern[k]);
    ev.partner = static_cast<int>(partner[k]);
    ev.max_cf = cf[k];
    ev.e_cs = e[k];
    ev.u = u[k];
    ev.first_fragment = first[k];
    ev.fragments = static_cast<std::uint32_t>(count[k]);
    ev.mass_error = me[k];
    ev.momentum_error = pe[k];
    ev.angular_momentum_error = le[k];
    ev.energy_requested = er[k];
    ev.energy_removed = ed[k];
    ev.damage = dmg[k];
    m_events.push_back(ev);
  }
}

}  // namespace st::dem
