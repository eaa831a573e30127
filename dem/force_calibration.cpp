#include "dem/force_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "core/atomic_file.hpp"

namespace st::dem {

std::vector<double> impact_peak_forces(const MaterialTable& materials, const ContactModel& model, const ParticleTemplate& t,
                                       int wall_material, double speed, double dt, int impacts, std::mt19937& rng,
                                       std::vector<double>* rebound, int threads) {
  if (impacts < 1) throw std::invalid_argument("impacts: at least one");
  System sys(materials, model);
  sys.set_threads(threads);
  const int tmpl = sys.add_template(t);
  sys.add_wall(System::plane("plate", wall_material, Vec3::Zero(), Vec3::UnitZ()));
  sys.set_gravity(Vec3::Zero());
  sys.set_energy_guard(0.0);
  sys.set_time_step(dt, speed);
  const double r = t.shape.bounding_radius();
  const int per_row = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(impacts))));
  for (int k = 0; k < impacts; ++k) {
    const Vec3 x(2.5 * r * (k % per_row), 2.5 * r * (k / per_row), 1.01 * r);
    sys.add_particle(tmpl, x, Vec3(0, 0, -speed), random_orientation(rng));
  }
  const auto n = static_cast<std::size_t>(impacts);
  std::vector<double> peak(n, 0.0);
  std::vector<char> touched(n, 0), done(n, 0);
  std::vector<std::uint64_t> first_touch(n, 0);
  std::size_t finished = 0;
  // an irregular fragment may hit on an edge, turn and come to rest flat on the plate (no gravity holds it,
  // but nothing pushes it off either): its peak is known once the impact is long over, so it is done then
  // with its normal rebound speed (zero or nearly)
  const double t_contact = sys.time_step_limits(speed).contact_time;
  const auto linger = static_cast<std::uint64_t>(std::isfinite(t_contact) ? std::clamp(std::ceil(20.0 * t_contact / dt), 2000.0, 1e7) : 2000.0);
  // the gap is 1 % of the radius; a contact lasts far less than the time to cross the radius once more
  const auto max_steps = static_cast<std::uint64_t>(std::ceil(4.0 * r / speed / dt)) + 100000;
  for (std::uint64_t step = 0; finished < n && step < max_steps; ++step) {
    sys.step();
    for (std::size_t i = 0; i < n; ++i) {
      if (done[i]) continue;
      const double cf = sys.compressive_force(i);
      peak[i] = std::max(peak[i], cf);
      if (cf > 0.0 && !touched[i]) touched[i] = 1, first_touch[i] = step;
      if (touched[i] && ((cf == 0.0 && sys.velocity(i).z() > 0.0) || step - first_touch[i] > linger)) {
        done[i] = 1;
        ++finished;
        if (rebound) rebound->resize(n, 0.0), (*rebound)[i] = std::max(0.0, sys.velocity(i).z()) / speed;
      }
    }
  }
  if (finished < n) throw std::runtime_error(fmt::format("impact test of '{}': {} of {} particles never reached the plate", t.name, n - finished, n));
  return peak;
}

namespace {
double median(std::vector<double> v) {
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(m), v.end());
  if (v.size() % 2) return v[m];
  const double hi = v[m];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<long>(m)));
}

int wall_material_of(const Scenario& s, const std::string& name) {
  if (!name.empty()) {
    const int m = s.materials.find(name);
    if (m < 0) throw std::invalid_argument("no material '" + name + "' in the scenario");
    return m;
  }
  if (s.walls.empty()) throw std::invalid_argument("the scenario has no wall: name the plate's material");
  return s.walls.front().material;
}
}  // namespace

ForceCalibrationResult calibrate_force(const Scenario& s, const ImpactOptions& o, const CalibrationProgress& progress) {
  if (o.velocities.empty()) throw std::invalid_argument("calibrate-force: no velocities");
  const int wall = wall_material_of(s, o.wall_material);
  System templates(s.materials, s.model);
  for (const auto& t : s.templates) templates.add_template(t);
  std::vector<int> bodies;
  if (s.breakage) {
    const BreakageModel model = s.breakage->build(templates);
    std::map<std::pair<std::size_t, int>, int> tested;  // (class, level) -> bodies taken
    for (const auto& b : model.library().bodies())
      if (o.per_class_level <= 0 || b.level == 1 || tested[{b.cls, b.level}]++ < o.per_class_level) bodies.push_back(b.tmpl);
  } else {
    for (std::size_t t = 0; t < s.templates.size(); ++t)
      if (s.templates[t].shape.polyhedron) bodies.push_back(static_cast<int>(t));
  }
  if (bodies.empty()) throw std::invalid_argument("calibrate-force: no polyhedral template");
  ForceCalibrationResult r;
  r.velocities = o.velocities;
  r.impacts = o.impacts;
  std::mt19937 rng(o.seed);
  std::size_t done = 0;
  for (int b : bodies) {
    const ParticleTemplate& t = templates.particle_template(b);
    TemplateForce tf;
    tf.name = t.name;
    tf.mass = t.mass;
    double svf = 0.0, svv = 0.0;
    for (double v : o.velocities) {
      if (progress) progress(t.name, done, bodies.size() * o.velocities.size());
      const double f = median(impact_peak_forces(templates.materials(), s.model, t, wall, v, s.time_step, o.impacts, rng, nullptr, o.threads));
      tf.median_force.push_back(f);
      svf += v * f;
      svv += v * v;
      ++done;
    }
    tf.a = svf / svv;  // eq. 10.3: the line through the origin
    double ss_res = 0.0, ss_tot = 0.0, mean = 0.0;
    for (double f : tf.median_force) mean += f / static_cast<double>(tf.median_force.size());
    for (std::size_t k = 0; k < o.velocities.size(); ++k) {
      ss_res += std::pow(tf.median_force[k] - tf.a * o.velocities[k], 2);
      ss_tot += std::pow(tf.median_force[k] - mean, 2);
    }
    tf.r2 = ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : 1.0;
    r.templates.push_back(tf);
  }
  // Figure 10.12: a over mass, a power law (log-log least squares)
  double mx = 0.0, my = 0.0;
  const double n = static_cast<double>(r.templates.size());
  for (const auto& t : r.templates) {
    mx += std::log(t.mass) / n;
    my += std::log(t.a) / n;
  }
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (const auto& t : r.templates) {
    sxx += std::pow(std::log(t.mass) - mx, 2);
    sxy += (std::log(t.mass) - mx) * (std::log(t.a) - my);
    syy += std::pow(std::log(t.a) - my, 2);
  }
  if (r.templates.size() >= 2 && sxx > 1e-6) {
    r.exponent = sxy / sxx;
    r.r2 = syy > 0.0 ? sxy * sxy / (sxx * syy) : 1.0;
  } else {
    r.exponent = 0.5;  // sqrt(k m): a linear spring's peak force over speed
    r.r2 = 1.0;
  }
  r.coefficient = std::exp(my - r.exponent * mx);
  return r;
}

void write_force_calibration(const std::string& path, const ForceCalibrationResult& r, const std::string& scenario) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "# Force-velocity correlation of the breakage model (eq. 10.3, maxCF = a v), written by\n"
      << "# `sintertwin calibrate-force`: per template the median peak compressive force of " << r.impacts << "\n"
      << "# random-orientation impacts at each speed, a by least squares through the origin; the power law\n"
      << "# a = coefficient (m / reference_mass)^exponent over the templates' masses (Figure 10.12) covers the rest.\n"
      << "# Reference it from a scenario: breakage: {calibration: THIS_FILE}.\n";
    o << fmt::format("scenario: \"{}\"\n", scenario);
    o << fmt::format("coefficient: {:.6g} N s/m\nexponent: {:.6g}\nreference_mass: 1 kg\n", r.coefficient, r.exponent);
    o << fmt::format("# log-log R^2 of the power law: {:.4f}\n", r.r2);
    o << "templates:\n";
    std::string vel;
    for (double v : r.velocities) vel += (vel.empty() ? "" : ", ") + fmt::format("{:g}", v);
    for (const auto& t : r.templates) {
      std::string f;
      for (double x : t.median_force) f += (f.empty() ? "" : ", ") + fmt::format("{:.5g}", x);
      o << fmt::format("  # median peak forces [N] at [{}] m/s: [{}]\n", vel, f);
      o << fmt::format("  - {{name: \"{}\", mass: {:.6g} g, a: {:.6g} N s/m, impacts: {}, velocities: [{}], r2: {:.5f}}}\n", t.name,
                       t.mass * 1e3, t.a, r.impacts, vel, t.r2);
    }
  });
}

RestitutionResult calibrate_restitution(const Scenario& s, const std::string& tmpl, double target, double speed, int impacts,
                                        const std::string& wall_material, std::uint32_t seed, const CalibrationProgress& progress) {
  const int t = s.template_index(tmpl);
  if (t < 0) throw std::invalid_argument("no template '" + tmpl + "' in the scenario");
  if (!(target > 0.0 && target < 1.0)) throw std::invalid_argument("the target restitution must lie in (0, 1)");
  const int wall = wall_material_of(s, wall_material);
  const ParticleTemplate& pt = s.templates[static_cast<std::size_t>(t)];
  const PairParameters base = s.materials.pair(pt.material, wall);
  RestitutionResult r;
  auto simulate = [&](double e) {
    MaterialTable m = s.materials;
    m.set_pair(pt.material, wall, e, base.static_friction, base.rolling_friction);
    std::mt19937 rng(seed);  // the same orientations for every e: a smooth, monotone function of e
    std::vector<double> reb;
    impact_peak_forces(m, s.model, pt, wall, speed, s.time_step, impacts, rng, &reb);
    double mean = 0.0;
    for (double x : reb) mean += x / static_cast<double>(reb.size());
    r.iterations.emplace_back(e, mean);
    if (progress) progress(fmt::format("law e = {:.4f}: rebound {:.4f}", e, mean), r.iterations.size(), 0);
    return mean;
  };
  double lo = 0.02, hi = 1.0;
  const double f_lo = simulate(lo), f_hi = simulate(hi);
  if (target < f_lo || target > f_hi)
    throw std::invalid_argument(fmt::format("a rebound of {:.3g} is out of reach: the polyhedra rebound with {:.3g} at law e = {:.2f} "
                                            "and {:.3g} at e = 1",
                                            target, f_lo, lo, f_hi));
  double f_mid = f_lo;
  for (int k = 0; k < 30 && hi - lo > 1e-4; ++k) {
    const double mid = 0.5 * (lo + hi);
    f_mid = simulate(mid);
    (f_mid < target ? lo : hi) = mid;
  }
  r.pair_restitution = 0.5 * (lo + hi);
  r.measured = simulate(r.pair_restitution);
  return r;
}

}  // namespace st::dem
