#include "dem/factories.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <unordered_map>
#include <stdexcept>

#include "core/schema.hpp"
#include "dem/scenario.hpp"
#include "dem/yaml_read.hpp"

namespace st::dem {

using yaml::inf;
using yaml::vec3;

namespace {
constexpr long kProgressEvery = 20000;  ///< particles between two progress calls of a placement [-]
}  // namespace

LatticeFactory::LatticeFactory(Options o) : m_o(std::move(o)) {
  if (m_o.count < 0 || m_o.per_row < 1 || m_o.per_layer < 1 || !(m_o.spacing > 0.0))
    throw std::invalid_argument("lattice: count >= 0, per_row and per_layer >= 1, a positive spacing");
}

void LatticeFactory::place(System& sys, std::mt19937& rng, const PlacingProgress& progress) const {
  for (long k = 0; k < m_o.count; ++k) {
    if (progress && k % kProgressEvery == 0) progress(k, m_o.count);
    const long ix = k % m_o.per_row, iy = (k / m_o.per_row) % m_o.per_layer, iz = k / (m_o.per_row * m_o.per_layer);
    const Vec3 x = m_o.origin + m_o.spacing * Vec3(static_cast<double>(ix), static_cast<double>(iy), static_cast<double>(iz));
    sys.add_particle(m_o.tmpl, x, m_o.velocity, m_o.random_orientation ? random_orientation(rng) : Quat::Identity(), m_o.angular_velocity);
  }
}

BoxFillFactory::BoxFillFactory(Options o, std::optional<core::ConfigNode> where) : m_o(std::move(o)), m_where(std::move(where)) {
  if (m_o.count < 0 || !((m_o.hi - m_o.lo).minCoeff() > 0.0)) throw std::invalid_argument("box_fill: count >= 0, max above min");
}

void BoxFillFactory::place(System& sys, std::mt19937& rng, const PlacingProgress& progress) const {
  const double r = sys.particle_template(m_o.tmpl).shape.bounding_radius();
  if (m_o.count > 0 && (m_o.hi - m_o.lo).minCoeff() < 2.0 * r) {
    const std::string expected = fmt::format("a box wider than the particle's bounding diameter {:g} m in x, y and z", 2.0 * r);
    if (m_where) m_where->fail(expected, "a box too small");
    throw std::runtime_error("box_fill: " + expected);
  }
  std::uniform_real_distribution<double> ux(m_o.lo.x() + r, m_o.hi.x() - r), uy(m_o.lo.y() + r, m_o.hi.y() - r),
      uz(m_o.lo.z() + r, m_o.hi.z() - r);
  // a hash grid of every particle present (of any factory): a candidate can only meet particles in its own
  // and the 26 neighbouring cells when a cell is as wide as r plus the largest bounding radius
  double r_max = r;
  for (std::size_t i = 0; i < sys.size(); ++i) r_max = std::max(r_max, sys.particle_template(sys.template_of(i)).shape.bounding_radius());
  const double cell = r + r_max;
  struct Hash {
    std::size_t operator()(const std::array<long, 3>& c) const {
      return static_cast<std::size_t>(c[0] * 73856093L ^ c[1] * 19349663L ^ c[2] * 83492791L);
    }
  };
  std::unordered_map<std::array<long, 3>, std::vector<std::size_t>, Hash> grid;
  const auto cell_of = [&](const Vec3& x) {
    return std::array<long, 3>{static_cast<long>(std::floor(x.x() / cell)), static_cast<long>(std::floor(x.y() / cell)),
                               static_cast<long>(std::floor(x.z() / cell))};
  };
  for (std::size_t i = 0; i < sys.size(); ++i) grid[cell_of(sys.position(i))].push_back(i);
  for (long k = 0; k < m_o.count; ++k) {
    if (progress && k % kProgressEvery == 0) progress(k, m_o.count);
    bool placed = false;
    for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
      const Vec3 x(ux(rng), uy(rng), uz(rng));
      const auto c = cell_of(x);
      bool free = true;
      for (long dx = -1; dx <= 1 && free; ++dx)
        for (long dy = -1; dy <= 1 && free; ++dy)
          for (long dz = -1; dz <= 1 && free; ++dz) {
            const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
            if (it == grid.end()) continue;
            for (const std::size_t i : it->second)
              if ((sys.position(i) - x).norm() < r + sys.particle_template(sys.template_of(i)).shape.bounding_radius()) {
                free = false;
                break;
              }
          }
      if (free) {
        sys.add_particle(m_o.tmpl, x, m_o.velocity, m_o.random_orientation ? random_orientation(rng) : Quat::Identity(), m_o.angular_velocity);
        grid[c].push_back(sys.size() - 1);
        placed = true;
      }
    }
    if (!placed) {
      const std::string expected = fmt::format("room for {} particles in the box (placed {} in 10000 attempts each)", m_o.count, k);
      if (m_where) m_where->fail(expected, "a box too small");
      throw std::runtime_error("box_fill: " + expected);
    }
  }
}

MassFlowFactory::MassFlowFactory(Options o) : m_o(std::move(o)) {
  if (m_o.templates.empty() || m_o.templates.size() != m_o.fractions.size())
    throw std::invalid_argument("mass_flow: one mass fraction per template, at least one template");
  double sum = 0.0;
  for (double f : m_o.fractions) {
    if (!(f >= 0.0)) throw std::invalid_argument("mass_flow: mass fractions >= 0");
    sum += f;
  }
  if (!(sum > 0.0)) throw std::invalid_argument("mass_flow: at least one positive mass fraction");
  for (double& f : m_o.fractions) f /= sum;
  if (!(m_o.rate >= 0.0)) throw std::invalid_argument("mass_flow: a rate >= 0");
}

void MassFlowFactory::feed(System& sys, std::mt19937& rng, double dt, double& owed) const {
  owed += m_o.rate * dt;
  for (int guard = 0; guard < 1000; ++guard) {
    // the template of the next particle, drawn deterministically from the stream
    std::vector<double> w;
    for (std::size_t k = 0; k < m_o.templates.size(); ++k) w.push_back(m_o.fractions[k] / sys.particle_template(m_o.templates[k]).mass);
    std::discrete_distribution<std::size_t> pick(w.begin(), w.end());
    std::mt19937 probe = rng;  // look ahead without consuming: draw only if it can be inserted
    const std::size_t k = pick(probe);
    const ParticleTemplate& t = sys.particle_template(m_o.templates[k]);
    if (owed < t.mass) return;
    const double r = t.shape.bounding_radius();
    const Vec3& lo = m_o.lo;
    const Vec3& hi = m_o.hi;
    std::uniform_real_distribution<double> ux(lo.x() + r, std::max(lo.x() + r, hi.x() - r)),
        uy(lo.y() + r, std::max(lo.y() + r, hi.y() - r)), uz(lo.z() + r, std::max(lo.z() + r, hi.z() - r));
    const Vec3 x(ux(probe), uy(probe), uz(probe));
    for (std::size_t i = 0; i < sys.size(); ++i)
      if ((sys.position(i) - x).norm() < r + sys.particle_template(sys.template_of(i)).shape.bounding_radius())
        return;  // the inlet is occupied: try again next step (the stream is not advanced)
    rng = probe;
    sys.add_particle(m_o.templates[k], x, m_o.velocity, m_o.random_orientation ? random_orientation(rng) : Quat::Identity(),
                     m_o.angular_velocity);
    owed -= t.mass;
  }
}

void BodiesFactory::place(System& sys, std::mt19937&, const PlacingProgress&) const {
  for (const Body& b : m_bodies) sys.add_particle(b.tmpl, b.position, b.velocity, b.orientation, b.angular_velocity);
}

Factory::Size BodiesFactory::size() const {
  std::map<int, long> count;
  for (const Body& b : m_bodies) ++count[b.tmpl];
  return {{count.begin(), count.end()}, {}};
}

const FactoryRegistry& factory_types() {
  static const FactoryRegistry r = [] {
    FactoryRegistry reg("particle factory", "type");
    auto tmpl = [](const core::Params& p, const Scenario& s) {
      const int t = s.template_index(p.text("template"));
      if (t < 0) {
        std::vector<std::string> names;
        for (const auto& x : s.templates) names.push_back(x.name);
        p.node("template").fail("a template defined under 'templates' (closest: '" + core::closest(p.text("template"), names) + "')",
                                "'" + p.text("template") + "'");
      }
      return t;
    };
    reg.add("lattice",
            core::Schema("lattice", "particles on a simple cubic lattice, filled along x, then y, then z")
                .text("template", std::nullopt, "particle template name")
                .integer("count", std::nullopt, 1, 100000000, "number of particles")
                .number_list("origin", "length", "m", true, -inf, inf, "centre of the first particle")
                .number("spacing", "length", "mm", std::nullopt, 1e-3, 1e6, "lattice pitch")
                .integer("per_row", 1, 1, 1000000, "particles along x")
                .integer("per_layer", 1, 1, 1000000, "rows along y")
                .number_list("velocity", "speed", "m/s", false, -inf, inf, "initial velocity")
                .number_list("angular_velocity", "rotational_speed", "rad/s", false, -inf, inf, "initial angular velocity")
                .flag("random_orientation", true, "seeded random orientations (section 10.4)"),
            [tmpl](const core::Params& p, const core::ConfigNode&, const Scenario& s) {
              LatticeFactory::Options o;
              o.tmpl = tmpl(p, s);
              o.count = p.integer("count");
              o.origin = vec3(p, "origin");
              o.spacing = p.number("spacing");
              o.per_row = p.integer("per_row");
              o.per_layer = p.integer("per_layer");
              o.velocity = vec3(p, "velocity");
              o.angular_velocity = vec3(p, "angular_velocity");
              o.random_orientation = p.flag("random_orientation");
              return std::make_unique<LatticeFactory>(o);
            });
    reg.add("box_fill",
            core::Schema("box_fill", "particles at seeded random non-overlapping positions in a box")
                .text("template", std::nullopt, "particle template name")
                .integer("count", std::nullopt, 1, 100000000, "number of particles")
                .number_list("min", "length", "m", true, -inf, inf, "lower corner")
                .number_list("max", "length", "m", true, -inf, inf, "upper corner")
                .number_list("velocity", "speed", "m/s", false, -inf, inf, "initial velocity")
                .number_list("angular_velocity", "rotational_speed", "rad/s", false, -inf, inf, "initial angular velocity")
                .flag("random_orientation", true, "seeded random orientations"),
            [tmpl](const core::Params& p, const core::ConfigNode& n, const Scenario& s) {
              BoxFillFactory::Options o;
              o.tmpl = tmpl(p, s);
              o.count = p.integer("count");
              o.lo = vec3(p, "min");
              o.hi = vec3(p, "max");
              o.velocity = vec3(p, "velocity");
              o.angular_velocity = vec3(p, "angular_velocity");
              o.random_orientation = p.flag("random_orientation");
              if (!((o.hi - o.lo).minCoeff() > 0.0)) n.fail("max above min in x, y and z");
              return std::make_unique<BoxFillFactory>(o, n);
            });
    reg.add("bodies",
            core::Schema("bodies", "bodies listed one by one, each with its own pose and motion (impact benchmarks)")
                .node("list", true,
                      "list of {template, position [m], velocity [m/s], angular_velocity [rad/s], orientation [w, x, y, z]}"),
            [tmpl](const core::Params& p, const core::ConfigNode&, const Scenario& s) {
              static const core::Schema body = core::Schema("body", "one listed body")
                                                   .text("template", std::nullopt, "particle template name")
                                                   .number_list("position", "length", "m", true, -inf, inf, "centre of mass")
                                                   .number_list("velocity", "speed", "m/s", false, -inf, inf, "initial velocity")
                                                   .number_list("angular_velocity", "rotational_speed", "rad/s", false, -inf, inf,
                                                                "initial angular velocity")
                                                   .number_list("orientation", "dimensionless", "", false, -inf, inf,
                                                                "unit quaternion [w, x, y, z] of the body-to-world rotation (normalised)");
              const core::ConfigNode list = p.node("list");
              list.require_list("a list of bodies");
              std::vector<BodiesFactory::Body> bodies;
              for (const auto& e : list.elements()) {
                const core::Params q = core::read_params(e, body);
                BodiesFactory::Body b;
                b.tmpl = tmpl(q, s);
                b.position = vec3(q, "position");
                b.velocity = vec3(q, "velocity");
                b.angular_velocity = vec3(q, "angular_velocity");
                if (q.given("orientation")) {
                  const auto& v = q.number_list("orientation");
                  if (v.size() != 4) q.node("orientation").fail("four values [w, x, y, z]", fmt::format("{} values", v.size()));
                  const Quat r(v[0], v[1], v[2], v[3]);
                  if (!(r.norm() > 1e-12)) q.node("orientation").fail("a quaternion of non-zero length", "[0, 0, 0, 0]");
                  b.orientation = r.normalized();
                }
                if (!(b.position.allFinite() && b.velocity.allFinite() && b.angular_velocity.allFinite()))
                  e.fail("finite position, velocity and angular velocity");
                bodies.push_back(b);
              }
              if (bodies.empty()) list.fail("at least one body", "an empty list");
              return std::make_unique<BodiesFactory>(std::move(bodies));
            });
    reg.add("mass_flow",
            core::Schema("mass_flow", "feeds particles continuously at a mass flow with a PSD (a belt's load)")
                .number("rate", "mass_flow", "t/h", std::nullopt, 0.0, 1e6, "mass flow")
                .node("psd", true, "map template -> mass fraction (normalised)")
                .number_list("min", "length", "m", true, -inf, inf, "inlet box, lower corner")
                .number_list("max", "length", "m", true, -inf, inf, "inlet box, upper corner")
                .number_list("velocity", "speed", "m/s", false, -inf, inf, "velocity of inserted particles")
                .number_list("angular_velocity", "rotational_speed", "rad/s", false, -inf, inf, "angular velocity of inserted particles")
                .flag("random_orientation", true, "seeded random orientations"),
            [](const core::Params& p, const core::ConfigNode&, const Scenario& s) {
              MassFlowFactory::Options o;
              const core::ConfigNode psd = p.node("psd");
              psd.require_map("a map template -> mass fraction");
              for (const auto& [k, v] : psd.entries()) {
                const int t = s.template_index(k.scalar());
                if (t < 0) k.fail("a template defined under 'templates'", fmt::format("'{}'", k.scalar()));
                o.templates.push_back(t);
                o.fractions.push_back(core::read_quantity(v, "fraction", ""));
                if (!(o.fractions.back() >= 0.0)) v.fail("a mass fraction >= 0");
              }
              double sum = 0.0;
              for (double f : o.fractions) sum += f;
              if (!(sum > 0.0)) psd.fail("at least one positive mass fraction");
              o.rate = p.number("rate");
              o.lo = vec3(p, "min");
              o.hi = vec3(p, "max");
              o.velocity = vec3(p, "velocity");
              o.angular_velocity = vec3(p, "angular_velocity");
              o.random_orientation = p.flag("random_orientation");
              return std::make_unique<MassFlowFactory>(o);
            });
    return reg;
  }();
  return r;
}

}  // namespace st::dem
