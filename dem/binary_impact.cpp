#include "dem/binary_impact.hpp"

#include "dem/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace st::dem {

namespace {

Shape default_sphere(const Shape& s) {
  if (s.polyhedron || s.sphere_radius > 0.0) return s;
  Shape d;
  d.sphere_radius = 0.0025;
  return d;
}

/// How far the body reaches along `n` from its centre in orientation `q` [m].
double reach(const Shape& s, const Quat& q, const Vec3& n) {
  if (!s.polyhedron) return s.sphere_radius;
  double h = -std::numeric_limits<double>::infinity();
  const Mat3 r = q.toRotationMatrix();
  for (const Vec3& v : s.polyhedron->vertices()) h = std::max(h, (r * v).dot(n));
  return h;
}

/// The peak of three samples around the largest (a parabola through them) [-].
double parabolic_peak(double a, double b, double c) {
  const double den = a - 2.0 * b + c;
  if (!(den < 0.0)) return b;
  const double p = 0.5 * (a - c) / den;
  return b - 0.25 * (a - c) * p;
}

}  // namespace

BinaryImpact BinaryImpact::alumina(const std::string& law, double e, double mu) {
  BinaryImpact b;
  b.elastic = law;
  b.restitution = e;
  b.friction = mu;
  b.shape.sphere_radius = 0.0025;
  return b;
}

BinaryImpact BinaryImpact::sinter_on_steel() {
  BinaryImpact b;
  b.elastic = "hooke";
  b.youngs = 2.0 * 10e6 * 1.25;
  b.poisson = 0.25;
  b.density = 1455.0;
  b.restitution = 0.43;
  b.friction = 0.3;
  b.shape.sphere_radius = 0.02;
  b.velocity = Vec3(5.0 * std::sin(M_PI / 3.0), 0.0, -5.0 * std::cos(M_PI / 3.0));
  b.steps_per_contact = 400;
  return b;
}

BinaryImpact BinaryImpact::uv_sinter(int n) {
  BinaryImpact b;
  b.elastic = "hooke";
  b.youngs = 2.0 * 10e6 * 1.25;
  b.poisson = 0.25;
  b.density = 1455.0;
  b.shape = uv_sphere_shape(0.04, n, n);
  b.velocity = Vec3(0, 0, -1.0);
  return b;
}

BinaryImpactResult run_binary_impact(const BinaryImpact& o) {
  MaterialTable mats;
  const int body = mats.add("body", o.density, o.youngs / (2.0 * (1.0 + o.poisson)), o.poisson);
  const int rigid = mats.add("rigid", 1.0, std::numeric_limits<double>::infinity(), o.poisson);
  mats.set_pair(body, body, o.restitution, o.friction, 0.0);
  mats.set_pair(body, rigid, o.restitution, o.friction, 0.0);
  System sys(mats, make_contact_model(o.elastic, "exact", o.rolling, o.friction_limit, o.tangential_stiffness));
  sys.set_gravity(Vec3::Zero());
  const Shape s1 = default_sphere(o.shape);
  const Shape s2 = o.plane ? Shape{} : default_sphere(o.shape2.polyhedron || o.shape2.sphere_radius > 0.0 ? o.shape2 : s1);
  const int t1 = sys.add_template(ParticleTemplate::make("body1", body, s1, 0.0, sys.materials()));
  const int t2 = o.plane ? -1 : sys.add_template(ParticleTemplate::make("body2", body, s2, 0.0, sys.materials()));
  if (o.plane) sys.add_wall(System::plane("plane", rigid, Vec3::Zero(), Vec3::UnitZ()));
  const Vec3 n0 = o.plane ? Vec3::UnitZ() : o.direction.normalized();
  const ParticleTemplate& pt1 = sys.particle_template(t1);
  const double m1 = pt1.mass, m2 = o.plane ? std::numeric_limits<double>::infinity() : sys.particle_template(t2).mass;
  const double r1 = s1.contact_radius(), r2 = o.plane ? std::numeric_limits<double>::infinity() : s2.contact_radius();
  const double m_eff = o.plane ? m1 : m1 * m2 / (m1 + m2);
  const double r_eff = o.plane ? r1 : r1 * r2 / (r1 + r2);
  const double v_n = -(o.velocity - o.velocity2).dot(n0);
  if (!(v_n > 0.0)) throw std::invalid_argument("binary impact: the bodies do not approach along the line of centres");
  BinaryImpactResult res;
  const double e_star = mats.pair(body, o.plane ? rigid : body).youngs_modulus;
  const double k = 4.0 / 3.0 * e_star * std::sqrt(r_eff);
  if (o.elastic == "hooke") {
    res.analytic_overlap = v_n * std::sqrt(m_eff / k);
    res.analytic_force = k * res.analytic_overlap;
    res.analytic_contact_time = M_PI * std::sqrt(m_eff / k);
  } else {
    res.analytic_overlap = std::pow(5.0 * m_eff * v_n * v_n / (4.0 * k), 0.4);
    res.analytic_force = k * std::pow(res.analytic_overlap, 1.5);
    res.analytic_contact_time = 2.0 * 1.4716 * res.analytic_overlap / v_n;
  }
  const double dt = res.analytic_contact_time / o.steps_per_contact;
  res.time_step = dt;
  sys.set_time_step(dt, v_n);
  // the first touch `touch_phase` of a step into the run
  const double h1 = reach(s1, o.orientation, -n0), h2 = o.plane ? 0.0 : reach(s2, o.orientation2, n0);
  const Vec3 x2 = Vec3::Zero();
  const Vec3 x1 = x2 + n0 * (h1 + h2 + v_n * dt * o.touch_phase);
  sys.add_particle(t1, x1, o.velocity, o.orientation, o.angular_velocity);
  if (!o.plane) sys.add_particle(t2, x2, o.velocity2, o.orientation2, o.angular_velocity2);
  const bool spheres = !s1.polyhedron && (o.plane || !s2.polyhedron);
  const Energies e0 = sys.energies();
  res.kinetic_before = e0.kinetic + e0.rotational;
  const double total0 = e0.total();
  // overlap along the line of centres (spheres: exact; polyhedra: their reach along the first normal)
  auto overlap = [&]() {
    const Vec3 a = sys.position(0);
    if (spheres) return o.plane ? r1 - a.z() : r1 + r2 - (a - sys.position(1)).norm();
    const Vec3 b = o.plane ? Vec3::Zero() : sys.position(1);
    return reach(s1, sys.orientation(0), -n0) + (o.plane ? 0.0 : reach(s2, sys.orientation(1), n0)) - (a - b).dot(n0);
  };
  auto normal = [&]() {
    if (o.plane || !spheres) return n0;
    return Vec3((sys.position(0) - sys.position(1)).normalized());
  };
  std::vector<double> delta{overlap()}, force{0.0};
  bool touched = false;
  long after = 0;
  const long max_steps = static_cast<long>(40.0 * o.steps_per_contact) + 100;
  res.min_dissipated = 0.0;
  for (long step = 0; step < max_steps; ++step) {
    sys.step();
    ++res.steps;
    const double d = overlap();
    const Vec3 n = normal();
    const double fn = sys.force(0).dot(n);
    delta.push_back(d);
    force.push_back(fn);
    res.normal_impulse += fn * dt;  // (the force of a step acts in its closing and the next opening half kick)
    const Energies e = sys.energies();
    res.min_dissipated = std::min(res.min_dissipated, e.dissipated);
    res.energy_error = std::max(res.energy_error, std::abs(e.total() - total0) / res.kinetic_before);
    // friction against the slip of the contact point
    const Vec3 ft = sys.force(0) - fn * n;
    res.tangential_impulse += ft.norm() * dt;
    const double reach1 = spheres ? r1 : reach(s1, sys.orientation(0), -n);
    const Vec3 c = sys.position(0) - reach1 * n;
    Vec3 slip = sys.velocity(0) + sys.angular_velocity(0).cross(c - sys.position(0));
    if (!o.plane) slip -= sys.velocity(1) + sys.angular_velocity(1).cross(c - sys.position(1));
    slip -= slip.dot(n) * n;
    if (fn > 0.0 && ft.norm() > 1e-9 * fn && slip.norm() > 1e-9 * v_n)
      res.worst_friction_along_slip = std::max(res.worst_friction_along_slip, ft.dot(slip) / (ft.norm() * slip.norm()));
    if (d > 0.0 || fn > 0.0) {
      touched = true;
      after = 0;
    } else if (touched && ++after >= 3) {
      break;
    }
  }
  if (!touched) throw std::runtime_error("binary impact: the bodies never touched");
  std::size_t first = 0, last = 0, peak_d = 0, peak_f = 0;
  for (std::size_t k = 1; k < delta.size(); ++k) {
    if (delta[k] > 0.0) {
      if (first == 0) first = k;
      last = k;
    }
    if (delta[k] > delta[peak_d]) peak_d = k;
    if (force[k] > force[peak_f]) peak_f = k;
  }
  const double t_start = (static_cast<double>(first) - delta[first] / (delta[first] - delta[first - 1])) * dt;
  const double t_end = last + 1 < delta.size() ? (static_cast<double>(last) + delta[last] / (delta[last] - delta[last + 1])) * dt
                                               : static_cast<double>(last) * dt;
  res.contact_time = t_end - t_start;
  auto peak = [](const std::vector<double>& y, std::size_t k) {
    return k > 0 && k + 1 < y.size() ? parabolic_peak(y[k - 1], y[k], y[k + 1]) : y[k];
  };
  res.max_overlap = peak(delta, peak_d);
  res.max_force = peak(force, peak_f);
  res.velocity = sys.velocity(0);
  res.angular_velocity = sys.angular_velocity(0);
  if (!o.plane) {
    res.velocity2 = sys.velocity(1);
    res.angular_velocity2 = sys.angular_velocity(1);
  }
  const Energies e1 = sys.energies();
  res.kinetic_after = e1.kinetic + e1.rotational;
  res.dissipated = e1.dissipated;
  return res;
}

}  // namespace st::dem
