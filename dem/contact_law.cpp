#include "dem/contact_law.hpp"

#include <cmath>
#include <algorithm>
#include <map>
#include <mutex>
#include <limits>
#include <stdexcept>

namespace st::dem {

namespace {

/// G* of the tangential stiffness: the thesis's eq. 2.55 or Mindlin's.
double tangential_shear(const PairParameters& p, bool mindlin) { return mindlin ? p.shear_mindlin : p.shear_modulus; }

class Hooke final : public ElasticLaw {
 public:
  explicit Hooke(bool mindlin) : m_mindlin(mindlin) {}
  Stiffness stiffness(const ContactGeometry& g, const PairParameters& p) const override {
    Stiffness s;
    const double sr = std::sqrt(g.radius);
    const double gs = tangential_shear(p, m_mindlin);
    s.k_n = 4.0 / 3.0 * p.youngs_modulus * sr;
    s.k_t = 8.0 * gs * sr;
    s.s_n = 2.0 * p.youngs_modulus * sr;
    s.s_t = 8.0 * gs * sr;
    s.normal_force = s.k_n * g.overlap;
    s.energy = 0.5 * s.k_n * g.overlap * g.overlap;
    return s;
  }
  const char* name() const override { return "hooke"; }
  double contact_time(double r, double m, const PairParameters& p, double) const override {
    return M_PI * std::sqrt(m / (4.0 / 3.0 * p.youngs_modulus * std::sqrt(r)));
  }

 private:
  bool m_mindlin;
};

class HertzMindlin final : public ElasticLaw {
 public:
  explicit HertzMindlin(bool mindlin) : m_mindlin(mindlin) {}
  Stiffness stiffness(const ContactGeometry& g, const PairParameters& p) const override {
    Stiffness s;
    const double srd = std::sqrt(g.radius * g.overlap);
    const double gs = tangential_shear(p, m_mindlin);
    s.k_n = 4.0 / 3.0 * p.youngs_modulus * srd;
    s.k_t = 8.0 * gs * srd;
    s.s_n = 2.0 * p.youngs_modulus * srd;
    s.s_t = 8.0 * gs * srd;
    s.normal_force = s.k_n * g.overlap;
    s.energy = 0.4 * s.normal_force * g.overlap;  // integral of K d^1.5 = 2/5 K d^2.5
    s.exponent = 1.5;
    return s;
  }
  const char* name() const override { return "hertz_mindlin"; }
  double contact_time(double r, double m, const PairParameters& p, double v) const override {
    // Hertz, F = K d^1.5 with K = 4/3 E* sqrt(R*): d_max = (5 m v^2 / (4 K))^(2/5) and
    // t = 2 d_max / v * int_0^1 dx / sqrt(1 - x^2.5) = 2.9432 d_max / v = 3.2180 (m^2 / (K^2 v))^(1/5)
    const double k = 4.0 / 3.0 * p.youngs_modulus * std::sqrt(r);
    return 3.2180 * std::pow(m * m / (k * k * std::max(v, 1e-6)), 0.2);
  }

 private:
  bool m_mindlin;
};

/// Viscous damping from restitution; `exact`: zeta from the tabulated inverse, `thesis`: eq. 2.59-2.61.
class RestitutionDamping final : public DampingLaw {
 public:
  explicit RestitutionDamping(bool exact) : m_exact(exact) {}
  Damping damping(const ContactGeometry& g, const PairParameters& p, const Stiffness& s) const override {
    Damping d;
    if (p.restitution >= 1.0) return d;
    if (m_exact) {
      // gamma_n = 2 zeta sqrt(k_n m*): the dimensionless damping number of the law (see restitution_of_damping)
      const double zeta = s.exponent > 1.0 ? p.zeta_hertz : p.zeta_linear;
      d.gamma_n = 2.0 * zeta * std::sqrt(s.k_n * g.mass);
      d.gamma_t = d.gamma_n * std::sqrt(s.s_t / s.s_n);
      return d;
    }
    const double beta = std::abs(p.beta);
    const double f = 2.0 * std::sqrt(5.0 / 6.0) * beta;
    d.gamma_n = f * std::sqrt(s.s_n * g.mass);
    d.gamma_t = f * std::sqrt(s.s_t * g.mass);
    return d;
  }

 private:
  bool m_exact;
};

/// The tangential spring-dashpot with a Coulomb slider (Cundall and Strack; LAMMPS' and LIGGGHTS' history
/// models). Per step:
///   1. the spring turns with the contact (projected on today's tangent plane) and follows a changed stiffness
///      passively: when k_t grows (loading) the spring keeps its force, when it falls it keeps its stretch
///      (LAMMPS' mindlin_rescale), so it never holds more energy than the bodies gave it;
///   2. the trial force is spring plus dashpot, -k_t xi - gamma_t v_t, with xi advanced by v_t dt;
///   3. above the limit L = mu_s N: if the spring alone exceeds L the contact slides, the spring is cut back
///      to carry L and the dashpot is out (the slider carries the force: friction opposes the slider's slip,
///      and in gross sliding the contact's slip); if only the dashpot takes it beyond L, the dashpot's share is
///      reduced until the total is L (the spring keeps its stretch; the dashpot only dissipates).
/// The dissipated energy is that of the non-conservative parts, each by its own exact rule for a step whose
/// relative displacement grows evenly: the slider's force times its slip, the dashpot's force times the
/// step's displacement (v_t is the mid-step velocity) and what a changed stiffness takes from the spring.
/// The spring's own energy (from the stretch and stiffness kept in ContactHistory) is exchanged with the
/// bodies as the normal spring's is, so the ledger carries no O(dt) bias from the explicit update; every part
/// is zero or more.
class CoulombSpring final : public TangentialLaw {
 public:
  explicit CoulombSpring(bool limit_on_elastic) : m_limit_on_elastic(limit_on_elastic) {}
  double friction_normal_force(double elastic, double applied) const override {
    return m_limit_on_elastic ? std::max(elastic, 0.0) : applied;
  }
  TangentialResult force(const ContactGeometry& g, const PairParameters& p, const Stiffness& s, const Damping& d,
                         double limit_force, double dt, ContactHistory& h) const override {
    TangentialResult r;
    const Vec3 vt = g.velocity - g.velocity.dot(g.normal) * g.normal;
    Vec3& xi = h.tangential_displacement;
    const double k = s.k_t;
    const double u_old = 0.5 * h.tangential_stiffness * xi.squaredNorm();  // the energy the spring holds
    xi -= xi.dot(g.normal) * g.normal;
    if (k > h.tangential_stiffness && h.tangential_stiffness > 0.0) xi *= h.tangential_stiffness / k;
    h.tangential_stiffness = k;
    if (!(k > 0.0)) xi.setZero();
    r.dissipated = u_old - 0.5 * k * xi.squaredNorm();  // (the passive follow-up above: zero or more)
    xi += vt * dt;
    const Vec3 spring = -k * xi;
    const Vec3 damper = -d.gamma_t * vt;
    Vec3 f = spring + damper;
    double share = 1.0;  // of the dashpot
    const double limit = p.static_friction * limit_force;
    if (f.squaredNorm() > limit * limit) {
      const double ss = spring.squaredNorm();
      if (ss >= limit * limit) {
        // sliding: the slider carries the limit, the spring what the slider transmits; the slider slips by
        // what the spring gives up
        const double sn = std::sqrt(ss);
        f = sn > 0.0 ? Vec3(spring * (limit / sn)) : Vec3::Zero();
        share = 0.0;
        if (k > 0.0) {
          r.dissipated += limit * (sn - limit) / k;
          xi = -f / k;
        } else {
          xi.setZero();
        }
      } else {
        // the dashpot's share in [0, 1) with |spring + share damper| = limit
        const double a = damper.squaredNorm(), b = spring.dot(damper), c = ss - limit * limit;
        share = a > 0.0 ? std::clamp((-b + std::sqrt(std::max(b * b - a * c, 0.0))) / a, 0.0, 1.0) : 0.0;
        f = spring + share * damper;
      }
    }
    r.dissipated += share * d.gamma_t * vt.squaredNorm() * dt;
    r.force = f;
    r.elastic = 0.5 * k * xi.squaredNorm();
    return r;
  }

 private:
  bool m_limit_on_elastic;
};

class ConstantDirectionalTorque final : public RollingLaw {
 public:
  RollingResult torque(const RollingGeometry& g, const PairParameters& p, double dt, ContactHistory&) const override {
    RollingResult r;
    const double w = g.omega.norm();
    if (w < 1e-12 || p.rolling_friction <= 0.0) return r;
    r.torque = -p.rolling_friction * g.normal_force * g.lever.norm() * g.omega / w;
    r.dissipated = -r.torque.dot(g.omega) * dt;
    return r;
  }
};

/// Elastic-plastic spring-dashpot rolling resistance (Ai, Chen, Rotter and Ooi 2011, model C): the
/// torque is a spring on the relative rolling angle, M += -k_r omega_r dt, limited by the Coulomb-like
/// M_max = mu_r F_n |R|; the spring turns with the contact normal; below the limit a dashpot
/// eta_r 2 sqrt(I_r k_r) damps the rolling oscillation. The twist about the normal is not resisted.
class ElasticPlasticRolling final : public RollingLaw {
 public:
  explicit ElasticPlasticRolling(double viscous) : m_viscous(viscous) {}
  bool uses_inertia() const override { return m_viscous > 0.0; }
  RollingResult torque(const RollingGeometry& g, const PairParameters& p, double dt, ContactHistory& h) const override {
    RollingResult r;
    Vec3& m = h.rolling_torque;
    const double arm = p.rolling_friction * g.lever.norm();  // mu_r |R| [m]
    const double k_r = 2.25 * g.k_n * arm * arm;
    if (!(k_r > 0.0)) {
      m.setZero();
      return r;
    }
    // keep the spring in the tangent plane of the current normal with its magnitude (it turns with the contact)
    const double before = m.norm();
    m -= m.dot(g.normal) * g.normal;
    const double after = m.norm();
    if (after > 0.0) m *= before / after;
    const Vec3 wr = g.omega - g.omega.dot(g.normal) * g.normal;  // the rolling part of the relative spin
    m -= k_r * dt * wr;
    // dissipated: the limit torque times the slip angle where it slips, and the dashpot's work; the
    // elastic part is exchanged with the bodies (booking -M.w dt - dU instead would count the explicit
    // update's O(dt^2) per step as dissipation, a drift of the ledger of O(dt) over an oscillation)
    const double limit = arm * g.normal_force;
    const double mm = m.norm();
    const bool slips = mm >= limit;
    if (slips) m *= mm > 0.0 ? limit / mm : 0.0;  // fully mobilised: rolls at the limit torque, no dashpot
    r.elastic = 0.5 * m.squaredNorm() / k_r;
    r.torque = m;
    if (slips) {
      r.dissipated = limit * (mm - limit) / k_r;  // the limit torque times the slip angle
    } else if (m_viscous > 0.0 && g.inertia > 0.0) {
      const double c = m_viscous * 2.0 * std::sqrt(g.inertia * k_r);
      r.torque -= c * wr;
      r.dissipated = c * wr.squaredNorm() * dt;
    }
    return r;
  }

 private:
  double m_viscous;  // eta_r [-]
};

class NoRolling final : public RollingLaw {
 public:
  RollingResult torque(const RollingGeometry&, const PairParameters&, double, ContactHistory& h) const override {
    h.rolling_torque.setZero();
    return {};
  }
};

}  // namespace

double beta_of_restitution(double e) {
  if (e <= 0.0) return -1.0;
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return l / std::sqrt(l * l + M_PI * M_PI);
}

double restitution_of_damping(bool hertz, double zeta) {
  // dimensionless impact x(0) = 0, x'(0) = 1; the contact ends when x returns to 0 or the force would pull
  auto acc = [&](double x, double v) {
    const double xp = std::max(x, 0.0);
    // (x^1.5 and x^0.25 from square roots: a pow costs as much as the rest of a step of the integration)
    const double r = std::sqrt(xp);
    const double f = hertz ? -xp * r - 2.0 * zeta * std::sqrt(r) * v : -xp - 2.0 * zeta * v;
    return std::min(f, 0.0);  // never attractive
  };
  double x = 0.0, v = 1.0;
  const double h = 5e-4;
  for (int step = 0; step < 10000000; ++step) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (xn <= 0.0 && step > 0) {
      // interpolate to x = 0
      const double w = x / (x - xn);
      return -(v + w * (vn - v));
    }
    if (vn < 0.0 && acc(xn, vn) >= 0.0) {
      // the force would pull: the body leaves with its current velocity
      return -vn;
    }
    x = xn;
    v = vn;
  }
  return 0.0;
}

double damping_for_restitution(bool hertz, double e) {
  if (!(e > 0.0 && e <= 1.0)) throw std::invalid_argument("restitution must be in (0, 1]");
  if (e >= 1.0) return 0.0;
  // a pair table is set up from the same few restitutions again and again (every calibration step, every
  // system of a study): each answer is kept, per process (the function is pure)
  static std::mutex mutex;
  static std::map<std::pair<bool, double>, double> known;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = known.find({hertz, e});
    if (it != known.end()) return it->second;
  }
  // the root of g(u) = e(exp u) - e in u = ln zeta (restitution falls monotonically with zeta), bracketed
  // in [ln 1e-9, ln 20] and narrowed by regula falsi with the Illinois rule (a bisection step whenever the
  // secant would stall): some 10 impacts integrated instead of a bisection's 60
  double lo = std::log(1e-9), hi = std::log(20.0);
  double g_lo = restitution_of_damping(hertz, std::exp(lo)) - e, g_hi = restitution_of_damping(hertz, std::exp(hi)) - e;
  if (g_hi > 0.0) throw std::invalid_argument("restitution too low to reach");
  if (g_lo <= 0.0) return std::exp(lo);  // (an e within 1e-9 of 1: as good as no damping)
  int side = 0;  // which end was kept the last time (the Illinois rule halves its value when kept twice)
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    double u = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
    if (!(u > lo && u < hi)) u = 0.5 * (lo + hi);
    const double g = restitution_of_damping(hertz, std::exp(u)) - e;
    if (std::abs(g) < 1e-15) {  // (the integration's own round-off)
      lo = hi = u;
      break;
    }
    if (g > 0.0) {
      lo = u, g_lo = g;
      if (side == -1) g_hi *= 0.5;
      side = -1;
    } else {
      hi = u, g_hi = g;
      if (side == 1) g_lo *= 0.5;
      side = 1;
    }
  }
  const double zeta = std::exp(0.5 * (lo + hi));
  const std::lock_guard<std::mutex> lock(mutex);
  known.emplace(std::make_pair(hertz, e), zeta);
  return zeta;
}

PairParameters PairParameters::from_targets(double youngs, double shear, double e, double mu_s, double mu_r, double shear_mindlin) {
  if (!(youngs > 0.0) || !(shear > 0.0) || shear_mindlin < 0.0 || !std::isfinite(youngs) || !std::isfinite(shear) ||
      !std::isfinite(shear_mindlin))
    throw std::invalid_argument("pair parameters: moduli must be positive and finite (two rigid materials cannot touch)");
  if (!(e > 0.0 && e <= 1.0)) throw std::invalid_argument("pair parameters: restitution in (0, 1]");
  if (mu_s < 0.0 || mu_r < 0.0) throw std::invalid_argument("pair parameters: friction coefficients >= 0");
  PairParameters p;
  p.youngs_modulus = youngs;
  p.shear_modulus = shear;
  p.shear_mindlin = shear_mindlin > 0.0 ? shear_mindlin : shear;
  p.restitution = e;
  p.static_friction = mu_s;
  p.rolling_friction = mu_r;
  p.beta = beta_of_restitution(e);
  p.zeta_linear = damping_for_restitution(false, e);
  p.zeta_hertz = damping_for_restitution(true, e);
  return p;
}

double youngs_from_shear(double g, double nu) { return 2.0 * g * (1.0 + nu); }

double effective_youngs(double e_i, double nu_i, double e_j, double nu_j) {
  const double inv = (std::isinf(e_i) ? 0.0 : (1.0 - nu_i * nu_i) / e_i) + (std::isinf(e_j) ? 0.0 : (1.0 - nu_j * nu_j) / e_j);
  return 1.0 / inv;
}

double effective_shear_mindlin(double g_i, double nu_i, double g_j, double nu_j) {
  const double inv = (std::isinf(g_i) ? 0.0 : (2.0 - nu_i) / g_i) + (std::isinf(g_j) ? 0.0 : (2.0 - nu_j) / g_j);
  return 1.0 / inv;
}

double rayleigh_time_step(double r, double rho, double g, double nu) {
  return M_PI * r * std::sqrt(rho / g) / (0.1631 * nu + 0.8766);
}

const ElasticRegistry& elastic_laws() {
  static const ElasticRegistry r = [] {
    ElasticRegistry reg("elastic contact law");
    auto shear = [](core::Schema s) {
      return s.choice("tangential_stiffness", {"thesis", "mindlin"}, "thesis",
                      "G* of k_t: thesis, E* / (2 (1 + nu)) (eq. 2.55, k_t/k_n = 2/(1 + nu)); mindlin, "
                      "1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j (k_t/k_n = 2 (1 - nu)/(2 - nu) for like materials)");
    };
    reg.add("hooke", shear(core::Schema("hooke", "k_n = 4/3 E* sqrt(R*), k_t = 8 G* sqrt(R*): force linear in overlap (eq. 2.63)")),
            [](const core::Params& p, const core::ConfigNode&) {
              return std::make_unique<Hooke>(p.text("tangential_stiffness") == "mindlin");
            });
    reg.add("hertz_mindlin",
            shear(core::Schema("hertz_mindlin", "k_n = 4/3 E* sqrt(R* d), k_t = 8 G* sqrt(R* d): force ~ d^1.5 (eq. 2.58)")),
            [](const core::Params& p, const core::ConfigNode&) {
              return std::make_unique<HertzMindlin>(p.text("tangential_stiffness") == "mindlin");
            });
    return reg;
  }();
  return r;
}

const DampingRegistry& damping_laws() {
  static const DampingRegistry r = [] {
    DampingRegistry reg("damping law");
    reg.add("restitution",
            core::Schema("restitution", "viscous damping from the coefficient of restitution")
                .choice("calibration", {"exact", "thesis"}, "exact",
                        "exact: rebound with exactly e; thesis: eqs. 2.59-2.61 verbatim"),
            [](const core::Params& p, const core::ConfigNode&) {
              return std::make_unique<RestitutionDamping>(p.text("calibration") == "exact");
            });
    return reg;
  }();
  return r;
}

const TangentialRegistry& tangential_laws() {
  static const TangentialRegistry r = [] {
    TangentialRegistry reg("tangential contact law");
    reg.add("coulomb_spring",
            core::Schema("coulomb_spring", "tangential spring-dashpot with history and a Coulomb slider, |F_t| <= mu_s F_n")
                .choice("limit", {"applied", "elastic"}, "applied",
                        "F_n of the sliding and rolling limits: applied, the normal force on the bodies (elastic plus "
                        "dashpot, never pulling; LAMMPS, LIGGGHTS); elastic, its elastic part (the thesis's eq. 2.57)"),
            [](const core::Params& p, const core::ConfigNode&) {
              return std::make_unique<CoulombSpring>(p.text("limit") == "elastic");
            });
    return reg;
  }();
  return r;
}

const RollingRegistry& rolling_laws() {
  static const RollingRegistry r = [] {
    RollingRegistry reg("rolling friction law");
    reg.add("cdt", core::Schema("cdt", "constant directional torque M = -mu_r F_n |R| omega/|omega| (eq. 2.62)"),
            [](const core::Params&, const core::ConfigNode&) { return std::make_unique<ConstantDirectionalTorque>(); });
    reg.add("epsd",
            core::Schema("epsd", "elastic-plastic spring rolling resistance, k_r = 2.25 k_n (mu_r R)^2, |M| <= mu_r F_n R "
                                 "(Ai et al. 2011, model C)")
                .number("viscous", "dimensionless", "", 0.3, 0.0, 10.0,
                        "eta_r: the dashpot below the limit as a fraction of the critical 2 sqrt(I_r k_r)"),
            [](const core::Params& q, const core::ConfigNode&) { return std::make_unique<ElasticPlasticRolling>(q.number("viscous")); });
    reg.add("none", core::Schema("none", "no rolling friction"),
            [](const core::Params&, const core::ConfigNode&) { return std::make_unique<NoRolling>(); });
    return reg;
  }();
  return r;
}

ContactModel make_contact_model(const std::string& elastic, const std::string& calibration, const std::string& rolling,
                                const std::string& friction_limit, const std::string& tangential_stiffness) {
  auto node = [](const std::string& text) { return core::load_yaml_string(text, "<contact model>"); };
  ContactModel m;
  m.elastic = elastic_laws().create(node("{model: " + elastic + ", tangential_stiffness: " + tangential_stiffness + "}"), {});
  m.damping = damping_laws().create(node("{model: restitution, calibration: " + calibration + "}"), {});
  m.tangential = tangential_laws().create(node("{model: coulomb_spring, limit: " + friction_limit + "}"), {});
  m.rolling = rolling_laws().create(node(rolling), {});
  return m;
}

}  // namespace st::dem
