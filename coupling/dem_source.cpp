#include "coupling/dem_source.hpp"
#include "coupling/replicate_checkpointer.hpp"

#include <fmt/format.h>
#include <hdf5.h>
#include <sched.h>

#include <atomic>
#include <deque>
#include <chrono>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>
#include <unordered_set>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/hdf5.hpp"
#include "dem/force_calibration.hpp"
#include "dem/simulation.hpp"
#include "plant/matrix_grid.hpp"

namespace st::coupling {

const char* const kDemEngineVersion =
    "sintertwin-dem 8 (Coulomb limit on the applied normal force, passive tangential spring, Hertz contact time 3.218, "
    "polyhedron pairs: the axis without a preferred side and every vertex in the depth's smooth maximum, "
    "smooth maximum polyhedron depth, coplanar mesh triangles once, hill-climbing GJK/EPA support, "
    "particle pairs in the body frames (distinct face planes, the contact's vertices by a walk over the cap), "
    "mesh walls in the body frame (the vertices below a triangle by a walk over the cap), "
    "velocity Verlet + free-rotor splitting, exact rotation of isotropic bodies, "
    "damping numbers by regula falsi (round-off differs from the bisection's), "
    "pattern library 1, "
    "section 10.8 replacement, automatic step 1/16 of the shortest contact time)";

namespace {
namespace fs = std::filesystem;
using dem::Vec3;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The fed particles' outcomes: serial -> class and mass, and the mass collected per class.
struct Outcomes {
  std::vector<std::size_t> cls;
  std::vector<double> mass;
  std::vector<std::vector<double>> collected;  // [serial][class]
};

/// Feeds the stream, collects what has settled on the receiving surface, and keeps the books.
class TransferRun final : public dem::StepObserver {
 public:
  /// `classes`: the flowsheet's size classes (the breakage library's are the same grid).
  TransferRun(const TransferScenario& t, const dem::System& sys, const pbm::SizeClasses& classes, std::uint32_t seed, double hold_time,
              Outcomes& out)
      : m_t(t), m_rng(seed), m_grid(classes), m_classes(classes.size()), m_hold(hold_time), m_out(out) {
    for (const auto& f : t.feed) {
      m_tmpl.push_back(sys.find_template(f.tmpl));
      if (m_tmpl.back() < 0) throw std::logic_error("transfer run: template '" + f.tmpl + "' missing");
      for (int k = 0; k < f.count; ++k) m_order.push_back(m_tmpl.size() - 1);
    }
    std::shuffle(m_order.begin(), m_order.end(), m_rng);
  }

  void after_step(dem::Simulation& run) override {
    dem::System& sys = run.system();
    if (m_class_of.size() != sys.template_count()) classify_templates(sys, run.breakage());
    watch(sys);
    feed(sys);
    collect(sys);
    fast_forward(sys);
    m_particle_steps += static_cast<double>(sys.size());
    record_rotors(sys);
  }

  bool fed_all() const { return m_next == m_order.size(); }
  bool done(const dem::System& sys) const { return fed_all() && sys.size() == 0; }
  /// Held: everything fed, and particles still in the scene `hold_time` after the last one.
  bool held(const dem::System& sys) const { return fed_all() && sys.size() > 0 && sys.time() > m_last_feed + m_hold; }
  std::size_t fed() const { return m_next; }
  std::size_t to_feed() const { return m_order.size(); }
  std::size_t collected() const { return m_done; }
  double particle_steps() const { return m_particle_steps; }
  /// Collects every particle left in the scene as it is (retained material at the end of a run).
  void collect_all(dem::Simulation& run) {
    dem::System& sys = run.system();
    if (m_class_of.size() != sys.template_count()) classify_templates(sys, run.breakage());
    collect(sys, true);
  }
  /// Writes the run's books under `g`: the feed stream's state and counters, every fed particle's outcome
  /// so far, the rotors' torque records (with the simulation's checkpoint, a replicate resumes from them).
  void save(core::Hdf5Writer& h5, const std::string& g) const {
    h5.group(g);
    std::ostringstream rng;
    rng << m_rng;
    h5.write_strings(g + "/rng", {rng.str()});
    h5.write(g + "/counters", std::vector<std::uint64_t>{m_next, m_done, m_rotors_found ? 1u : 0u}, {3});
    h5.write(g + "/sums", std::vector<double>{m_owed, m_last_feed, m_particle_steps}, {3}, "kg, s, particle-steps");
    std::vector<std::uint64_t> cls(m_out.cls.begin(), m_out.cls.end());
    h5.write(g + "/class", cls, {cls.size()});
    h5.write(g + "/mass", m_out.mass, {m_out.mass.size()}, "kg");
    std::vector<double> collected;
    for (const auto& c : m_out.collected) collected.insert(collected.end(), c.begin(), c.end());
    h5.write(g + "/collected", collected, {m_out.collected.size(), m_classes}, "kg");
    h5.write(g + "/rotor_wall", std::vector<std::int64_t>(m_rotor_wall.begin(), m_rotor_wall.end()), {m_rotor_wall.size()});
    for (std::size_t k = 0; k < m_rotors.size(); ++k) {
      const RotorRecord& r = m_rotors[k];
      const std::string q = fmt::format("{}/rotor_{}", g, k);
      h5.group(q);
      h5.write_strings(q + "/wall", {r.wall});
      h5.write(q + "/omega_bin", std::vector<double>{r.omega, r.bin}, {2}, "rad/s, s");
      h5.write(q + "/torque_impulse", r.torque, {r.torque.size()}, "N m s per bin");
    }
  }
  /// Reads what save wrote (into a run made for the same scenario and seed).
  void load(const core::Hdf5Reader& in, const std::string& g) {
    std::istringstream rng(in.strings(g + "/rng").at(0));
    rng >> m_rng;
    m_candidate.reset();
    const std::vector<std::uint64_t> counters = in.u64(g + "/counters");
    const std::vector<double> sums = in.doubles(g + "/sums");
    if (counters.size() != 3 || sums.size() != 3 || counters[0] > m_order.size())
      throw std::runtime_error("a replicate checkpoint of another transfer run (" + g + ")");
    m_next = static_cast<std::size_t>(counters[0]);
    m_done = static_cast<std::size_t>(counters[1]);
    m_rotors_found = counters[2] != 0;
    m_owed = sums[0];
    m_last_feed = sums[1];
    m_particle_steps = sums[2];
    const std::vector<std::uint64_t> cls = in.u64(g + "/class");
    m_out.cls.assign(cls.begin(), cls.end());
    m_out.mass = in.doubles(g + "/mass");
    const std::vector<double> collected = in.doubles(g + "/collected");
    if (m_out.mass.size() != m_out.cls.size() || collected.size() != m_out.cls.size() * m_classes)
      throw std::runtime_error("a replicate checkpoint of another class grid (" + g + ")");
    m_out.collected.assign(m_out.cls.size(), std::vector<double>(m_classes, 0.0));
    for (std::size_t p = 0; p < m_out.cls.size(); ++p)
      std::copy_n(collected.begin() + static_cast<std::ptrdiff_t>(p * m_classes), m_classes, m_out.collected[p].begin());
    const std::vector<std::int64_t> walls = in.i64(g + "/rotor_wall");
    m_rotor_wall.assign(walls.begin(), walls.end());
    m_rotors.assign(m_rotor_wall.size(), RotorRecord{});
    for (std::size_t k = 0; k < m_rotors.size(); ++k) {
      RotorRecord& r = m_rotors[k];
      const std::string q = fmt::format("{}/rotor_{}", g, k);
      r.wall = in.strings(q + "/wall").at(0);
      const std::vector<double> ob = in.doubles(q + "/omega_bin");
      r.omega = ob.at(0);
      r.bin = ob.at(1);
      r.torque = in.doubles(q + "/torque_impulse");
    }
  }
  /// The rotating walls' torque records, with their work and the run's duration (from the walls' own
  /// integrals).
  std::vector<RotorRecord> rotors(const dem::System& sys) const {
    std::vector<RotorRecord> out = m_rotors;
    for (std::size_t k = 0; k < out.size(); ++k) {
      RotorRecord& r = out[k];
      r.work = -sys.wall(m_rotor_wall[k]).energy;
      r.duration = sys.time();
      for (double& t : r.torque) t /= r.bin;  // impulse per bin -> mean torque
    }
    return out;
  }

 private:
  static constexpr double kTorqueBin = 0.01;  // [s]
  void record_rotors(const dem::System& sys) {
    if (!m_rotors_found) {
      m_rotors_found = true;
      for (std::size_t w = 0; w < sys.wall_count(); ++w)
        if (sys.wall(static_cast<int>(w)).motion.kind == dem::WallMotion::Kind::rotation) {
          const dem::Wall& wall = sys.wall(static_cast<int>(w));
          m_rotor_wall.push_back(static_cast<int>(w));
          RotorRecord r;
          r.wall = wall.name;
          r.omega = wall.motion.omega;
          r.bin = kTorqueBin;
          m_rotors.push_back(r);
        }
    }
    const double t = sys.time();
    const auto bin = static_cast<std::size_t>(std::max(0.0, (t - 0.5 * sys.time_step())) / kTorqueBin);
    for (std::size_t k = 0; k < m_rotor_wall.size(); ++k) {
      const dem::Wall& w = sys.wall(m_rotor_wall[k]);
      std::vector<double>& series = m_rotors[k].torque;
      if (series.size() <= bin) series.resize(bin + 1, 0.0);
      series[bin] += w.torque.dot(w.motion.axis) * sys.time_step();
    }
  }

  void classify_templates(const dem::System& sys, const dem::BreakageModel* model) {
    // a template counts in the class of its size_class (section 10.6); the flowsheet's upper edges
    m_class_of.assign(sys.template_count(), -1);
    // the slowest impact that can break a body of the template: maxCF = a v reaches a sqrt(2 E_min);
    // -1: not breakable (the last level's fragments): collected as soon as the model holds nothing for it
    m_breaking_speed.assign(sys.template_count(), -1.0);
    if (model)
      for (std::size_t b = 0; b < model->library().bodies().size(); ++b) {
        const dem::BodyLaw& law = model->laws()[b];
        m_breaking_speed[static_cast<std::size_t>(model->library().bodies()[b].tmpl)] = law.a > 0.0 ? law.min_force / law.a : 0.0;
      }
    // a template's size_class is the upper edge of the class it was made for: the grid's rule must give
    // exactly that class (anything else is a template of another grid, refused below when it is collected)
    for (std::size_t t = 0; t < sys.template_count(); ++t) {
      const double upper = sys.particle_template(static_cast<int>(t)).size_class;
      const std::size_t i = m_grid.index_of(upper);
      if (i < m_grid.size() && std::abs(m_grid.upper(i) - upper) <= 1e-9 * m_grid.upper(i)) m_class_of[t] = static_cast<int>(i);
    }
  }
  void feed(dem::System& sys) {
    if (fed_all()) return;
    m_owed += m_t.mass_flow * sys.time_step();
    const Vec3 lo = m_t.scene.release - m_t.scene.release_half, hi = m_t.scene.release + m_t.scene.release_half;
    for (int guard = 0; guard < 64 && !fed_all(); ++guard) {
      const std::size_t k = m_order[m_next];
      const dem::ParticleTemplate& tp = sys.particle_template(m_tmpl[k]);
      if (m_owed < tp.mass) return;
      // the next body's place and orientation are drawn once from a copy of the stream and kept while the
      // place is taken (the stream moves on only with an insertion: the same draws step after step)
      if (!m_candidate) {
        Candidate c{m_rng, Vec3::Zero(), dem::Quat::Identity()};
        std::uniform_real_distribution<double> u(0.0, 1.0);
        c.x = Vec3(lo.x() + u(c.rng) * (hi.x() - lo.x()), lo.y() + u(c.rng) * (hi.y() - lo.y()), lo.z() + u(c.rng) * (hi.z() - lo.z()));
        c.q = dem::random_orientation(c.rng);
        m_candidate = std::move(c);
      }
      const Vec3 x = m_candidate->x;
      const double r = tp.shape.bounding_radius();
      for (std::size_t i = 0; i < sys.size(); ++i) {
        const double reach = r + sys.particle_template(sys.template_of(i)).shape.bounding_radius();
        const Vec3 d = sys.position(i) - x;
        if (std::abs(d.z()) < reach && d.norm() < reach) return;  // (|dz| >= reach: the norm is too)
      }
      const dem::Quat q = m_candidate->q;
      m_rng = m_candidate->rng;
      m_candidate.reset();
      const std::size_t serial = m_out.cls.size();
      m_out.cls.push_back(m_t.feed[k].cls);
      m_out.mass.push_back(tp.mass);
      m_out.collected.emplace_back(m_classes, 0.0);
      sys.add_particle(m_tmpl[k], x, m_t.scene.velocity, q, Vec3::Zero(), static_cast<std::int64_t>(serial) * 256 + static_cast<std::int64_t>(m_t.feed[k].cls));
      m_owed -= tp.mass;
      ++m_next;
      m_last_feed = sys.time();
    }
  }
  /// Below the device, the flight of a particle that touches nothing is a parabola: it is moved straight
  /// to just above the receiving surface (exact in position and velocity; only its spin's effect on its
  /// orientation is skipped, and orientations are random anyway). Rebounds cost no steps.
  void fast_forward(dem::System& sys) {
    // looked for every 8 steps: a flight shorter than 20 steps is not skipped anyway, and each candidate's
    // landing spot is checked against every particle
    if (sys.steps() % 8 != 0) return;
    const Vec3& a = m_t.scene.gravity;
    const double g = -a.z(), dt = sys.time_step();
    for (std::size_t i = 0; i < sys.size(); ++i) {
      if (sys.compressive_force(i) != 0.0 || sys.state_slot(i) >= 0) continue;
      const Vec3& x = sys.position(i);
      const Vec3& v = sys.velocity(i);
      const double r = sys.particle_template(sys.template_of(i)).shape.bounding_radius();
      const double land = r + 0.005;
      const double below = m_t.scene.fast_forward_below();
      if (!(x.z() > land + 0.01) || x.z() >= below) continue;
      if (v.z() > 0.0 && x.z() + v.z() * v.z() / (2.0 * g) >= below) continue;
      const double t = (v.z() + std::sqrt(v.z() * v.z() + 2.0 * g * (x.z() - land))) / g;
      if (t < 20.0 * dt) continue;
      const Vec3 to(x.x() + v.x() * t + 0.5 * a.x() * t * t, x.y() + v.y() * t + 0.5 * a.y() * t * t, land);
      bool free = true;
      for (std::size_t k = 0; k < sys.size() && free; ++k)
        if (k != i && (sys.position(k) - to).norm() < r + sys.particle_template(sys.template_of(k)).shape.bounding_radius() + 0.005)
          free = false;
      if (!free) continue;
      try {
        sys.move_free_particle(i, to, v + a * t);
      } catch (const std::logic_error&) {
      }
    }
  }
  /// The particles collect() may take, flagged by the step's threads: lost, not breakable, or below the
  /// collection height (collect checks each again).
  struct CollectWatch final : dem::ParticleWatch {
    std::vector<double> breaking_speed;  // per template [m/s] (TransferRun::m_breaking_speed)
    double collect_below = 0.0;          // [m]
    void flag(const dem::System& sys, std::size_t lo, std::size_t hi, std::vector<std::size_t>& flagged) const override {
      for (std::size_t i = lo; i < hi; ++i) {
        const Vec3& x = sys.position(i);
        const auto t = static_cast<std::size_t>(sys.template_of(i));
        if (lost(x) || t >= breaking_speed.size() || breaking_speed[t] < 0.0 || x.z() < collect_below) flagged.push_back(i);
      }
    }
  };
  static bool lost(const Vec3& x) { return std::abs(x.x()) > 30.0 || std::abs(x.y()) > 10.0 || x.z() < -1.0 || x.z() > 50.0; }
  void watch(dem::System& sys) {
    if (m_watch && m_watched == &sys && m_watch->breaking_speed.size() == m_breaking_speed.size()) return;
    auto w = std::make_shared<CollectWatch>();
    w->breaking_speed = m_breaking_speed;
    w->collect_below = m_t.scene.collect_below;
    m_watch = std::move(w);
    m_watch_number = sys.add_watch(m_watch);
    m_watched = &sys;
  }
  void collect(dem::System& sys, bool all = false) {
    // the particles the step's threads flagged (CollectWatch) and those fed since, else every particle; from
    // the last index down either way (a removal moves the last particle into the hole)
    const std::vector<std::size_t>* flagged = all || m_watched != &sys ? nullptr : sys.watched(m_watch_number);
    if (!flagged) {
      for (std::size_t i = sys.size(); i-- > 0;) collect_one(sys, i, all);
      return;
    }
    for (std::size_t i = sys.size(); i-- > sys.watched_size();) collect_one(sys, i, all);
    for (std::size_t k = flagged->size(); k-- > 0;) collect_one(sys, (*flagged)[k], all);
  }
  void collect_one(dem::System& sys, std::size_t i, bool all) {
    // (the template is looked up only for a particle that may leave)
    const Vec3& x = sys.position(i);
    const bool lost = TransferRun::lost(x);
    bool through = false;
    if (sys.state_slot(i) < 0) {
      const double v_break = m_breaking_speed[static_cast<std::size_t>(sys.template_of(i))];
      if (v_break < 0.0) {
        through = true;
      } else if (x.z() < m_t.scene.collect_below) {
        // its speed relative to the receiving surface and what falling onto it (normal gravity) adds
        const double rb = sys.particle_template(sys.template_of(i)).shape.bounding_radius();
        const double v2 = (sys.velocity(i) - m_t.scene.receiving_velocity).squaredNorm() +
                          2.0 * -m_t.scene.gravity.z() * std::max(0.0, x.z() - rb);
        through = v2 < v_break * v_break;
      }
    }
    if (!lost && !through && !all) return;
    const dem::ParticleTemplate& tp = sys.particle_template(sys.template_of(i));
    const std::int64_t tag = sys.tag(i);
    const auto serial = static_cast<std::size_t>(tag / 256);
    const int cls = m_class_of[static_cast<std::size_t>(sys.template_of(i))];
    if (tag < 0 || serial >= m_out.cls.size() || cls < 0)
      throw std::logic_error("transfer run: a particle without a feed class or size class ('" + tp.name + "')");
    m_out.collected[serial][static_cast<std::size_t>(cls)] += tp.mass;
    sys.remove_particle(sys.id(i));
    if (std::abs(std::accumulate(m_out.collected[serial].begin(), m_out.collected[serial].end(), 0.0) - m_out.mass[serial]) <=
        1e-9 * m_out.mass[serial])
      ++m_done;
  }

 private:
  const TransferScenario& m_t;
  std::mt19937 m_rng;
  /// The next insertion's draws, made from a copy of m_rng (a function of it: not part of a checkpoint).
  struct Candidate {
    std::mt19937 rng;  // the stream after the draws
    Vec3 x;            // place [m]
    dem::Quat q;       // orientation
  };
  std::optional<Candidate> m_candidate;
  pbm::SizeClasses m_grid;
  std::size_t m_classes;
  double m_hold;
  Outcomes& m_out;
  std::vector<int> m_tmpl;
  std::vector<std::size_t> m_order;
  std::vector<int> m_class_of;
  std::vector<double> m_breaking_speed;  // per template [m/s]
  std::size_t m_next = 0, m_done = 0;
  double m_owed = 0.0, m_last_feed = 0.0, m_particle_steps = 0.0;
  bool m_rotors_found = false;
  std::shared_ptr<CollectWatch> m_watch;  // registered with m_watched (watch)
  const dem::System* m_watched = nullptr;
  std::size_t m_watch_number = 0;
  std::vector<int> m_rotor_wall;
  std::vector<RotorRecord> m_rotors;
};


/// An empty spectrum of a scenario's judged impacts: its walls by name, other particles, other; E_cs from
/// 0.1 to 1000 J/kg in 16 log bins (4 per decade; the thesis's sinter breaks from about 1 J/kg up).
plant::ImpactSpectrum impact_spectrum(const dem::System& sys, std::size_t classes) {
  std::vector<std::string> parts;
  for (std::size_t w = 0; w < sys.wall_count(); ++w) parts.push_back(sys.wall(static_cast<int>(w)).name);
  parts.push_back("particles");
  parts.push_back("other");
  return plant::ImpactSpectrum::log_bins(parts, classes, 0.1, 1000.0, 16);
}

/// One replicate's books (the matrix's assembly reads them in replicate order).
struct Replicate {
  Outcomes out;
  Eigen::MatrixXd decided, decided_var;  // see DemMatrix::decided_expectation
  std::vector<std::size_t> decisions, firsts;
  std::vector<double> energy_sum, first_sum;
  std::size_t fed = 0, collected = 0, in_scene = 0, breakages = 0, retained_particles = 0;
  double simulated = 0.0, particle_steps = 0.0, retained_mass = 0.0;
  bool running = false, finished = false;
  plant::ImpactSpectrum spectrum;  // judged impacts on the feed bodies
  std::vector<RotorRecord> rotors;  // the scene's rotating walls
  std::exception_ptr error;       // a local failure
  std::string error_text;         // its message (a failure on another rank: only this)
  std::string expected, found;  // a failure of the node's input, raised at its YAML node by the calling thread
};
/// Binary books of replicates for the farm's exchange (same machine type on every rank: raw doubles).
void put(std::string& b, std::uint64_t v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); }
void put(std::string& b, double v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); }
void put(std::string& b, const std::string& t) {
  put(b, static_cast<std::uint64_t>(t.size()));
  b += t;
}
void put(std::string& b, const std::vector<double>& v) {
  put(b, static_cast<std::uint64_t>(v.size()));
  for (double d : v) put(b, d);
}
void put(std::string& b, const std::vector<std::size_t>& v) {
  put(b, static_cast<std::uint64_t>(v.size()));
  for (std::size_t d : v) put(b, static_cast<std::uint64_t>(d));
}
void put(std::string& b, const Eigen::MatrixXd& m) {
  put(b, static_cast<std::uint64_t>(m.rows()));
  put(b, static_cast<std::uint64_t>(m.cols()));
  for (Eigen::Index k = 0; k < m.size(); ++k) put(b, m.data()[k]);
}

class BlobReader {
 public:
  explicit BlobReader(const std::string& b) : m_b(b) {}
  bool done() const { return m_at == m_b.size(); }
  std::uint64_t u64() { return raw<std::uint64_t>(); }
  double real() { return raw<double>(); }
  std::string text() {
    const std::uint64_t n = u64();
    need(n);
    std::string t = m_b.substr(m_at, n);
    m_at += n;
    return t;
  }
  std::vector<double> reals() {
    std::vector<double> v(u64());
    for (double& d : v) d = real();
    return v;
  }
  std::vector<std::size_t> sizes() {
    std::vector<std::size_t> v(u64());
    for (std::size_t& d : v) d = static_cast<std::size_t>(u64());
    return v;
  }
  Eigen::MatrixXd matrix() {
    const auto r = static_cast<Eigen::Index>(u64()), c = static_cast<Eigen::Index>(u64());
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = real();
    return m;
  }

 private:
  template <class T>
  T raw() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, m_b.data() + m_at, sizeof(T));
    m_at += sizeof(T);
    return v;
  }
  void need(std::size_t k) const {
    if (m_b.size() - m_at < k) throw std::runtime_error("the farm's exchange: a truncated replicate record");
  }
  const std::string& m_b;
  std::size_t m_at = 0;
};

void append_replicate(std::string& b, int id, const Replicate& q) {
  put(b, static_cast<std::uint64_t>(id));
  put(b, q.out.cls);
  put(b, q.out.mass);
  put(b, static_cast<std::uint64_t>(q.out.collected.size()));
  for (const auto& c : q.out.collected) put(b, c);
  put(b, q.decided);
  put(b, q.decided_var);
  put(b, q.decisions);
  put(b, q.firsts);
  put(b, q.energy_sum);
  put(b, q.first_sum);
  for (std::size_t v : {q.fed, q.collected, q.breakages, q.retained_particles}) put(b, static_cast<std::uint64_t>(v));
  put(b, q.particle_steps);
  put(b, q.retained_mass);
  put(b, q.spectrum.edges);
  put(b, static_cast<std::uint64_t>(q.spectrum.parts.size()));
  for (const auto& p : q.spectrum.parts) put(b, p);
  put(b, static_cast<std::uint64_t>(q.spectrum.classes));
  put(b, q.spectrum.counts);
  put(b, q.spectrum.particles);
  put(b, static_cast<std::uint64_t>(q.rotors.size()));
  for (const RotorRecord& r : q.rotors) {
    put(b, r.wall);
    put(b, r.omega);
    put(b, r.bin);
    put(b, r.torque);
    put(b, r.work);
    put(b, r.duration);
  }
  put(b, q.error_text);
  put(b, q.expected);
  put(b, q.found);
}

void read_replicates(const std::string& b, std::deque<Replicate>& reps, std::size_t classes) {
  BlobReader in(b);
  while (!in.done()) {
    const auto id = static_cast<std::size_t>(in.u64());
    if (id >= reps.size()) throw std::runtime_error("the farm's exchange: a replicate of another round");
    Replicate& q = reps[id];
    q.out.cls = in.sizes();
    q.out.mass = in.reals();
    q.out.collected.assign(in.u64(), {});
    for (auto& c : q.out.collected) {
      c = in.reals();
      if (c.size() != classes) throw std::runtime_error("the farm's exchange: a replicate of another class grid");
    }
    q.decided = in.matrix();
    q.decided_var = in.matrix();
    q.decisions = in.sizes();
    q.firsts = in.sizes();
    q.energy_sum = in.reals();
    q.first_sum = in.reals();
    q.fed = static_cast<std::size_t>(in.u64());
    q.collected = static_cast<std::size_t>(in.u64());
    q.breakages = static_cast<std::size_t>(in.u64());
    q.retained_particles = static_cast<std::size_t>(in.u64());
    q.particle_steps = in.real();
    q.retained_mass = in.real();
    q.spectrum.edges = in.reals();
    q.spectrum.parts.assign(in.u64(), {});
    for (auto& p : q.spectrum.parts) p = in.text();
    q.spectrum.classes = static_cast<std::size_t>(in.u64());
    q.spectrum.counts = in.reals();
    q.spectrum.particles = in.reals();
    q.rotors.assign(in.u64(), {});
    for (RotorRecord& r : q.rotors) {
      r.wall = in.text();
      r.omega = in.real();
      r.bin = in.real();
      r.torque = in.reals();
      r.work = in.real();
      r.duration = in.real();
    }
    q.error_text = in.text();
    q.expected = in.text();
    q.found = in.text();
    q.finished = q.error_text.empty() && q.expected.empty();
  }
}

/// The feed as a `mass_flow` factory, for the scenario files `--write-scenarios` writes: `sintertwin dem`
/// then runs the same stream (its mass shares by class, rate, release slab and velocity), fed for the whole
/// duration rather than the replicate's particle count, and without the builder's collector.
std::string feed_factory(const TransferScenario& t) {
  double total = 0.0;
  for (const auto& f : t.feed) total += f.count * f.body_mass;
  std::string psd;
  for (const auto& f : t.feed) psd += fmt::format("{}{}: {:.9g}", psd.empty() ? "" : ", ", f.tmpl, f.count * f.body_mass / total);
  const Vec3 lo = t.scene.release - t.scene.release_half, hi = t.scene.release + t.scene.release_half;
  return fmt::format("# the matrix builder feeds the stream itself; for 'sintertwin dem' the same stream as a factory:\n"
                     "factories:\n  - {{type: mass_flow, rate: {:.9g} t/h, psd: {{{}}}, min: [{:.9g}, {:.9g}, {:.9g}], "
                     "max: [{:.9g}, {:.9g}, {:.9g}], velocity: [{:.9g}, {:.9g}, {:.9g}]}}\n",
                     t.mass_flow * 3.6, psd, lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), t.scene.velocity.x(), t.scene.velocity.y(),
                     t.scene.velocity.z());
}

/// The cores this process may run on (its affinity mask: `taskset`, cpusets), at least one.
int available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Steps per shortest contact time of an automatic time step [-].
constexpr double kStepsPerContact = 2.0 * dem::System::kMinStepsPerContact;

dem::Scenario load_scenario(const TransferScenario& t, const std::string& label) {
  return dem::Scenario::from_node(core::load_yaml_string(t.yaml, label));
}

/// The time step: the shortest contact time of the bodies, their fragments and the walls at the scene's
/// highest impact speed, resolved by kStepsPerContact steps (twice what the engine demands, so a peak
/// force is sampled within 2 %), and at most 5e-5 s.
double choose_time_step(const plant::TransferSpec& x, const DemOptions& o, const std::string& patterns) {
  if (o.time_step > 0.0) return o.time_step;
  const TransferScenario t = make_transfer_scenario(x, o, 0, 1e-9, "", patterns);
  const dem::Scenario sc = load_scenario(t, x.node + " (time-step probe)");
  const dem::Simulation sim(sc);
  const dem::TimeStepLimits lim = sim.system().time_step_limits(sc.max_speed);
  if (!std::isfinite(lim.contact_time)) return 5e-5;
  if (!(lim.contact_time > 0.0)) throw std::runtime_error("node '" + x.node + "': the contact " + lim.stiffest + " has no positive contact time");
  return std::min(5e-5, lim.contact_time / kStepsPerContact);
}

std::string replace_all(std::string s, const std::string& what, const std::string& with) {
  if (what.empty()) return s;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + with.size())) s.replace(p, what.size(), with);
  return s;
}

constexpr const char* kMatrixFormat = "sintertwin dem breakage matrix 2";

std::vector<double> flat(const Eigen::MatrixXd& m) {
  std::vector<double> v;
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v.push_back(m(i, j));
  return v;
}
Eigen::MatrixXd square(const std::vector<double>& v, std::size_t n, const std::string& what, const std::string& path) {
  if (v.size() != n * n) throw std::runtime_error(fmt::format("{}: '{}' holds {} numbers, expected {} x {}", path, what, v.size(), n, n));
  Eigen::MatrixXd m(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v[i * n + j];
  return m;
}

DemOptions read_options(const core::Params& p, const plant::TransferSpec& x) {
  DemOptions o;
  o.particles = static_cast<int>(p.integer("particles"));
  o.replicates = static_cast<int>(p.integer("replicates"));
  o.seed = static_cast<std::uint32_t>(p.integer("seed"));
  o.parameters = p.text("parameters").empty() ? std::string(SINTERTWIN_CONFIG_DIR) + "/dem/thesis_ch11.yaml"
                                              : core::resolve_path(x.flowsheet, p.text("parameters"));
  o.bulk_material = p.text("bulk_material");
  o.mesh = static_cast<int>(p.integer("mesh"));
  o.smallest_breakable = p.number("smallest_breakable");
  o.levels = static_cast<int>(p.integer("levels"));
  o.max_seeds = static_cast<int>(p.integer("max_seeds"));
  o.min_volume_fraction = p.number("min_volume_fraction");
  o.delay = static_cast<int>(p.integer("delay"));
  o.time_step = p.number("time_step");
  o.stream_width = p.number("stream_width");
  o.mass_flow = p.number("mass_flow");
  o.hold_time = p.number("hold_time");
  o.retained_limit = p.number("retained_limit");
  o.calibration_impacts = static_cast<int>(p.integer("calibration_impacts"));
  o.calibration_bodies = static_cast<int>(p.integer("calibration_bodies"));
  o.threads = static_cast<int>(p.integer("threads"));
  o.precision = p.number("precision");
  o.precision_floor = p.number("precision_floor");
  o.max_particles = static_cast<int>(p.integer("max_particles"));
  o.rebuild_drift = p.number("rebuild_drift");
  o.range_points = static_cast<int>(p.integer("range_points"));
  for (const char* key : {"feed_speed_range", "receiving_speed_range", "mass_flow_range"}) {
    if (!p.given(key)) continue;
    const std::string k(key);
    if (!o.range_parameter.empty()) p.node(key).fail("one operating range", "'" + k + "' beside '" + o.range_parameter + "_range'");
    const std::vector<double>& r = p.number_list(key);
    if (r.size() != 2 || !(r[1] > r[0])) p.node(key).fail("[lowest, highest], increasing", fmt::format("{} values", r.size()));
    o.range_parameter = k.substr(0, k.size() - 6);
    o.range_lo = r[0];
    o.range_hi = r[1];
  }
  if (o.max_particles == 0) o.max_particles = 4 * o.particles;
  if (o.max_particles < o.particles)
    p.node("max_particles").fail(fmt::format("at least 'particles' ({}): the cap of all rounds", o.particles), std::to_string(o.max_particles));
  if (o.replicates > o.particles) p.node("replicates").fail(fmt::format("at most 'particles' ({}) replicates", o.particles));
  if (!fs::is_regular_file(o.parameters))
    (p.given("parameters") ? p.node("parameters") : x.unit_node).fail("a readable DEM parameter file", "'" + o.parameters + "'");
  return o;
}
}  // namespace

const core::Schema& dem_source_schema() {
  static const core::Schema s =
      core::Schema("dem", "short polyhedral-breakage DEM runs of the transfer point (chapter 10), cached")
          .integer("particles", 3000, 1, 10000000, "breakable particles per matrix, over all replicates (section 11.1: 3000)")
          .integer("replicates", 4, 1, 1000, "independent runs (seeds) per matrix; they run side by side, one per core")
          .integer("seed", 1, 0, 4294967295L, "seed of the first replicate (replicate r: seed + r)")
          .text("parameters", "", "DEM materials and pairs (default configs/dem/thesis_ch11.yaml: Tables 11.3/11.4)")
          .text("bulk_material", "sinter_B", "the particles' material in the parameter file")
          .integer("mesh", 8, 3, 64, "UV-sphere segments of a feed body (n_phi = n_theta)")
          .number("smallest_breakable", "length", "mm", 16.0, 0.001, 1e4,
                  "upper edge of the finest class fed as breakable bodies; finer classes are not simulated (identity "
                  "columns), as the thesis's non-breakable classes (section 12.4.2)")
          .integer("levels", 1, 0, 6,
                   "breakage levels L (section 10.7); 0: fragments of smallest_breakable or coarser break again, as the "
                   "thesis's 16/25/40 mm bodies with L = 1/2/3 (section 12.4.2; slower, and exposed to the contact's "
                   "energy jumps when fragments rest on the belt: see the README)")
          .integer("max_seeds", 6, 1, 200, "most seeds of a direct pattern")
          .number("min_volume_fraction", "fraction", "", 0.3, 0.0, 0.9,
                  "tessellation slivers below this share of the mean fragment are merged (small fragments set the time step)")
          .integer("delay", 50, 1, 100000, "breakage delay in steps (section 10.8.2)")
          .number("time_step", "time", "s", 0.0, 0.0, 1e-2, "0: 16 steps per shortest contact time of bodies, fragments and walls (at most 5e-5 s)")
          .number("stream_width", "length", "m", 0.6, 0.01, 10.0, "width of the stream across the belt")
          .number("mass_flow", "mass_flow", "t/h", 0.0, 0.0, 1e5, "simulated flow of the breakable classes; 0: the inflow's")
          .number("hold_time", "time", "s", 3.0, 0.01, 1e4, "after the last feed: particles still held then are retained or a blockage")
          .number("retained_limit", "fraction", "", 0.02, 0.0, 1.0, "held mass up to this share of the fed mass is retained (collected "
                                                                    "as it is, reported); more is a blockage")
          .integer("calibration_impacts", 200, 1, 1000000, "impacts per speed of the bodies' force calibration (eq. 10.3)")
          .integer("calibration_bodies", 1, 0, 1000000,
                   "breakable fragments per class and level that are impact-tested (the feed bodies always); the others take "
                   "the power law a(m) of the tested ones (Figure 10.12); 0: every body")
          .number("precision", "fraction", "%", 10.0, 0.0, 100.0,
                  "stop rule: rounds of 'replicates' new replicates until the fines fraction of every fed breakable class has a "
                  "95 % interval within +- this (relative) or +- precision_floor, or max_particles; 0: one round")
          .number("precision_floor", "fraction", "%", 0.2, 0.0, 100.0,
                  "absolute half width of the 95 % interval that suffices (classes that make almost no fines)")
          .integer("max_particles", 0, 0, 100000000, "cap of breakable particles over all rounds of the stop rule; 0: 4 x particles")
          .number("rebuild_drift", "fraction", "%", 2.0, 0.0, 100.0,
                  "two-way coupling: the matrix is rebuilt for the converged inflow when its PSD differs from the one the "
                  "matrix was built with by more than this in any class (mass fraction); 100 %: never. A node not cached "
                  "for its inflow reads a matrix of the same node and options built for an inflow within this (PSD, and "
                  "mass flow relative); 0: never")
          .number_list("feed_speed_range", "speed", "m/s", false, 0.0, 100.0,
                       "operating range: matrices at feed belt speeds from the first to the second value, refined where "
                       "the interpolation misses by more than the matrices' standard errors, interpolated at the point's speed")
          .number_list("receiving_speed_range", "speed", "m/s", false, 0.0, 100.0, "the same over the receiving belt's speed")
          .number_list("mass_flow_range", "mass_flow", "t/h", false, 0.0, 1e5, "the same over the point's mass flow (a schedule moves it)")
          .integer("range_points", 5, 2, 33, "operating range: most grid points (each a DEM matrix)")
          .integer("threads", 0, 0, 1024, "threads (0: all cores): replicates run side by side, each on its share; the matrix does not depend on it");
  return s;
}

std::string content_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

std::string cache_key(const plant::TransferSpec& x, const DemOptions& o, double time_step) {
  std::string key = std::string("engine: ") + kDemEngineVersion + "\n";
  key += fmt::format("options: particles {} replicates {} seed {} mesh {} smallest_breakable {:.17g} levels {} max_seeds {} delay {} time_step {:.17g} "
                     "stream_width {:.17g} mass_flow {:.17g} hold_time {:.17g} retained_limit {:.17g} calibration_impacts {} calibration_bodies {} bulk {} "
                     "precision {:.17g} precision_floor {:.17g} max_particles {} cache format 2\n",
                     o.particles, o.replicates, o.seed, o.mesh, o.smallest_breakable, o.levels, o.max_seeds, o.delay, time_step, o.stream_width,
                     o.mass_flow, o.hold_time, o.retained_limit, o.calibration_impacts, o.calibration_bodies, o.bulk_material, o.precision,
                     o.precision_floor, o.max_particles);
  for (int r = 0; r < o.replicates; ++r) {
    const TransferScenario t = make_transfer_scenario(x, o, r, time_step, "", "");
    std::string y = t.yaml;
    y = replace_all(replace_all(y, x.material_file, "<material file>"), o.parameters, "<DEM parameter file>");
    y = replace_all(y, x.flowsheet, "<flowsheet>");
    y = replace_all(y, fmt::format("threads: {}\n", o.threads), "");  // the matrix does not depend on it
    key += "--- replicate " + std::to_string(r) + "\n" + y;
    // what the run itself reads of the scene
    key += fmt::format("collect_below {:.17g} fast_forward_below {:.17g} retains_all {}\n", t.scene.collect_below, t.scene.fast_forward_below(),
                       t.scene.retains_all);
  }
  if (x.device == "stl_geometry")
    key += "--- device mesh\n" + read_text(stl_path(x));  // the geometry itself, not only its name
  key += "--- material file\n" + read_text(x.material_file);
  key += "--- DEM parameter file\n" + read_text(o.parameters);
  return key;
}

std::string cache_family(const plant::TransferSpec& x, const DemOptions& o, double time_step) {
  plant::TransferSpec y = x;
  y.inflow_psd = Eigen::VectorXd::Constant(x.inflow_psd.size(), 1.0 / static_cast<double>(std::max<Eigen::Index>(1, x.inflow_psd.size())));
  y.mass_flow = 1.0;
  DemOptions p = o;
  p.mass_flow = 0.0;
  return content_hash("family of inflows\n" + cache_key(y, p, time_step));
}

std::string find_reusable_matrix(const std::string& dir, const std::string& node, const std::string& family, const plant::TransferSpec& x,
                                 double tolerance, double* within) {
  std::string best;
  double best_d = std::numeric_limits<double>::infinity();
  std::error_code ec;
  if (family.empty() || !(tolerance > 0.0) || !fs::is_directory(dir, ec)) return best;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".h5" && name.rfind(node + "-", 0) == 0 && name.size() == node.size() + 1 + 16 + 3) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());  // the same choice on every machine and rank
  H5E_auto2_t old_fn = nullptr;
  void* old_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &old_fn, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  for (const std::string& f : files) {
    try {
      core::Hdf5Reader in(f);
      if (!in.exists("/design/family") || in.strings("/design/family").at(0) != family) continue;
      const std::vector<double> psd = in.doubles("/design/inflow_psd");
      const std::vector<double> flow = in.doubles("/design/mass_flow");
      if (psd.size() != static_cast<std::size_t>(x.inflow_psd.size()) || flow.size() != 1) continue;
      double d = std::abs(flow[0] - x.mass_flow) / std::max(1e-300, x.mass_flow);
      for (std::size_t k = 0; k < psd.size(); ++k) d = std::max(d, std::abs(psd[k] - x.inflow_psd(static_cast<Eigen::Index>(k))));
      if (d <= tolerance && d < best_d) best_d = d, best = f;
    } catch (const std::exception&) {
      // not a readable matrix file: not a candidate (reading it for its own key reports what is wrong)
    }
  }
  H5Eset_auto2(H5E_DEFAULT, old_fn, old_data);
  if (within) *within = best.empty() ? -1.0 : best_d;
  return best;
}

void write_matrix_file(const std::string& path, const std::string& key, const DemMatrix& m) {
  fs::create_directories(fs::path(path).parent_path());
  core::Hdf5Writer h5(path);
  const auto n = static_cast<std::uint64_t>(m.matrix.size());
  h5.write_strings("/format", {kMatrixFormat});
  h5.write_strings("/key", {key});
  h5.write("/matrix", flat(m.matrix.matrix()), {n, n}, "mass fraction: row = class collected, column = feed class");
  h5.write("/standard_error", flat(*m.matrix.standard_errors()), {n, n}, "standard error of each entry");
  h5.write("/fed_mass", std::vector<double>(m.fed.data(), m.fed.data() + m.fed.size()), {n}, "kg per feed class");
  h5.write("/collected_mass", flat(m.collected), {n, n}, "kg per (class, feed class)");
  h5.write("/particles", std::vector<std::uint64_t>(m.particles.begin(), m.particles.end()), {n});
  h5.write("/run", {static_cast<double>(m.report.breakages), static_cast<double>(m.report.replicates), m.report.wall_seconds,
                    m.report.time_step, m.report.particle_steps, m.report.setup_seconds},
           {6}, "breakages, replicates, wall time s, time step s, particle steps, set-up wall time s");
  h5.write("/particle_class", m.outcomes.feed_classes(), {static_cast<std::uint64_t>(m.outcomes.size())});
  h5.write("/particle_mass", m.outcomes.masses(), {static_cast<std::uint64_t>(m.outcomes.size())}, "kg");
  h5.write("/particle_outcome", m.outcomes.outcomes(), {static_cast<std::uint64_t>(m.outcomes.size()), n},
           "kg of each fed particle collected per class (bootstrap draws resample these)");
  if (!m.replicate_particles.empty())
    h5.write("/replicate_particles", std::vector<std::uint64_t>(m.replicate_particles.begin(), m.replicate_particles.end()),
             {static_cast<std::uint64_t>(m.replicate_particles.size())});  // fed particles of each replicate, in the order of particle_class
  if (!m.rotors.empty() && !m.rotors.front().empty()) {
    // per (replicate, rotor): its torque series, concatenated in that order
    const std::size_t nr = m.rotors.front().size();
    std::vector<std::string> names;
    std::vector<double> omega, bin, work, duration, torque;
    std::vector<std::uint64_t> length;
    for (const RotorRecord& r : m.rotors.front()) names.push_back(r.wall), omega.push_back(r.omega), bin.push_back(r.bin);
    for (const auto& rep : m.rotors) {
      if (rep.size() != nr) throw std::logic_error("write_matrix_file: replicates with different rotating walls");
      for (const RotorRecord& r : rep) {
        work.push_back(r.work);
        duration.push_back(r.duration);
        length.push_back(r.torque.size());
        torque.insert(torque.end(), r.torque.begin(), r.torque.end());
      }
    }
    const std::vector<std::uint64_t> shape{static_cast<std::uint64_t>(m.rotors.size()), static_cast<std::uint64_t>(nr)};
    h5.group("/rotors");
    h5.write_strings("/rotors/wall", names);
    h5.write("/rotors/omega", omega, {nr}, "rad/s about the wall's axis");
    h5.write("/rotors/bin", bin, {nr}, "s: width of a torque bin");
    h5.write("/rotors/work", work, shape, "J per (replicate, rotor): work of the particles on the wall");
    h5.write("/rotors/duration", duration, shape, "s per (replicate, rotor): simulated time of the run");
    h5.write("/rotors/length", length, shape);  // torque bins per (replicate, rotor)
    h5.write("/rotors/torque", torque, {static_cast<std::uint64_t>(torque.size())},
             "N m: mean torque of the particles about the axis per bin, the series of (replicate, rotor) concatenated");
  }
  h5.write("/stop_rule", {static_cast<double>(m.report.rounds), m.report.precision, m.report.precise ? 1.0 : 0.0}, {3},
           "rounds of replicates, relative precision target, 1 if every fed class reached it");
  if (!m.spectrum.edges.empty()) {
    const plant::ImpactSpectrum& sp = m.spectrum;
    h5.group("/spectrum");
    h5.write("/spectrum/edges", sp.edges, {static_cast<std::uint64_t>(sp.edges.size())}, "J/kg: E_cs bin edges (the end bins take what lies beyond)");
    h5.write_strings("/spectrum/parts", sp.parts);
    h5.write("/spectrum/counts", sp.counts,
             {static_cast<std::uint64_t>(sp.parts.size()), static_cast<std::uint64_t>(sp.classes), static_cast<std::uint64_t>(sp.bins())},
             "judged impacts on the feed bodies per (part that gave the peak force, feed class, E_cs bin)");
    h5.write("/spectrum/particles", sp.particles, {static_cast<std::uint64_t>(sp.particles.size())}, "fed particles per class");
  }
  if (!m.family.empty()) {
    h5.group("/design");
    h5.write_strings("/design/family", {m.family});
    h5.write("/design/inflow_psd", std::vector<double>(m.design_psd.data(), m.design_psd.data() + m.design_psd.size()),
             {static_cast<std::uint64_t>(m.design_psd.size())}, "mass fraction per class of the inflow the matrix was built for");
    h5.write("/design/mass_flow", {m.design_mass_flow}, {1}, "kg/s of that inflow");
  }
  h5.attribute("/", "node", m.report.node);
  h5.attribute("/", "device", m.report.device);
  h5.commit();
}

DemMatrix read_matrix_file(const std::string& path, const std::string& key, std::size_t n) {
  // HDF5's own error stack stays quiet: the message below says what is wrong
  H5E_auto2_t old_fn = nullptr;
  void* old_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &old_fn, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  struct Restore {
    H5E_auto2_t fn;
    void* data;
    ~Restore() { H5Eset_auto2(H5E_DEFAULT, fn, data); }
  } restore{old_fn, old_data};
  std::unique_ptr<core::Hdf5Reader> in;
  try {
    in = std::make_unique<core::Hdf5Reader>(path);
  } catch (const std::exception&) {
    throw std::runtime_error(path + ": not a readable HDF5 file (corrupt or truncated); delete it to rebuild the matrix");
  }
  DemMatrix m;
  try {
    if (!in->exists("/format") || in->strings("/format").at(0) != kMatrixFormat)
      throw std::runtime_error("not a DEM breakage matrix of this program");
    if (!in->exists("/key") || in->strings("/key").at(0) != key)
      throw std::runtime_error("made for other inputs (its content key differs: a hash collision or a foreign file)");
    const Eigen::MatrixXd b = square(in->doubles("/matrix"), n, "matrix", path);
    const std::string err = pbm::check_breakage_matrix(b, 1e-12);
    if (!err.empty()) throw std::runtime_error("its matrix is invalid: " + err);
    m.matrix = pbm::BreakageMatrix(b, 1e-12);
    m.matrix.set_standard_errors(square(in->doubles("/standard_error"), n, "standard_error", path));
    const std::vector<double> fed = in->doubles("/fed_mass");
    if (fed.size() != n) throw std::runtime_error("fed_mass does not match the classes");
    m.fed = Eigen::Map<const Eigen::VectorXd>(fed.data(), static_cast<Eigen::Index>(n));
    m.collected = square(in->doubles("/collected_mass"), n, "collected_mass", path);
    const std::vector<std::uint64_t> parts = in->u64("/particles");
    m.particles.assign(parts.begin(), parts.end());
    m.report.particles = std::accumulate(m.particles.begin(), m.particles.end(), std::size_t{0});
    const std::vector<double> run = in->doubles("/run");
    if (run.size() != 6) throw std::runtime_error("'run' has the wrong size");
    m.report.breakages = static_cast<std::size_t>(run[0]);
    m.report.replicates = static_cast<int>(run[1]);
    m.report.wall_seconds = run[2];
    m.report.time_step = run[3];
    m.report.particle_steps = run[4];
    m.report.setup_seconds = run[5];
    m.outcomes = pbm::ParticleOutcomes::from_arrays(n, in->u64("/particle_class"), in->doubles("/particle_mass"), in->doubles("/particle_outcome"));
    if ((m.outcomes.matrix().matrix() - b).cwiseAbs().maxCoeff() > 1e-9) throw std::runtime_error("its particle outcomes do not give its matrix");
    if (in->exists("/replicate_particles")) {
      const std::vector<std::uint64_t> rp = in->u64("/replicate_particles");
      m.replicate_particles.assign(rp.begin(), rp.end());
      if (std::accumulate(m.replicate_particles.begin(), m.replicate_particles.end(), std::size_t{0}) != m.outcomes.size())
        throw std::runtime_error("its replicates' particle counts do not add up to its particles");
    }
    if (in->exists("/rotors/wall")) {
      const std::vector<std::string> names = in->strings("/rotors/wall");
      const std::vector<double> omega = in->doubles("/rotors/omega"), bin = in->doubles("/rotors/bin"), work = in->doubles("/rotors/work"),
                                duration = in->doubles("/rotors/duration"), torque = in->doubles("/rotors/torque");
      const std::vector<std::uint64_t> length = in->u64("/rotors/length");
      const std::size_t nr = names.size(), reps = nr == 0 ? 0 : work.size() / nr;
      if (nr == 0 || omega.size() != nr || bin.size() != nr || work.size() != reps * nr || duration.size() != work.size() ||
          length.size() != work.size() || std::accumulate(length.begin(), length.end(), std::uint64_t{0}) != torque.size())
        throw std::runtime_error("its rotor records do not match one another");
      std::size_t at = 0;
      m.rotors.assign(reps, std::vector<RotorRecord>(nr));
      for (std::size_t q = 0; q < reps; ++q)
        for (std::size_t k = 0; k < nr; ++k) {
          RotorRecord& r = m.rotors[q][k];
          r.wall = names[k];
          r.omega = omega[k];
          r.bin = bin[k];
          r.work = work[q * nr + k];
          r.duration = duration[q * nr + k];
          r.torque.assign(torque.begin() + static_cast<std::ptrdiff_t>(at), torque.begin() + static_cast<std::ptrdiff_t>(at + length[q * nr + k]));
          at += length[q * nr + k];
        }
    }
    if (in->exists("/spectrum/edges")) {
      plant::ImpactSpectrum& sp = m.spectrum;
      sp.edges = in->doubles("/spectrum/edges");
      sp.parts = in->strings("/spectrum/parts");
      sp.classes = n;
      sp.counts = in->doubles("/spectrum/counts");
      sp.particles = in->doubles("/spectrum/particles");
      if (sp.edges.size() < 2 || sp.counts.size() != sp.parts.size() * n * sp.bins() || sp.particles.size() != n)
        throw std::runtime_error("its impact spectrum does not match its classes");
    }
    if (in->exists("/design/family")) {
      m.family = in->strings("/design/family").at(0);
      const std::vector<double> psd = in->doubles("/design/inflow_psd");
      if (psd.size() != n || in->doubles("/design/mass_flow").size() != 1) throw std::runtime_error("its design inflow does not match its classes");
      m.design_psd = Eigen::Map<const Eigen::VectorXd>(psd.data(), static_cast<Eigen::Index>(n));
      m.design_mass_flow = in->doubles("/design/mass_flow").at(0);
    }
    const std::vector<double> stop = in->doubles("/stop_rule");
    if (stop.size() != 3) throw std::runtime_error("'stop_rule' has the wrong size");
    m.report.rounds = static_cast<int>(stop[0]);
    m.report.precision = stop[1];
    m.report.precise = stop[2] != 0.0;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw std::runtime_error(what.rfind(path, 0) == 0 ? what : path + ": " + what + "; delete it to rebuild the matrix");
  }
  return m;
}

DemMatrix build_dem_matrix(const plant::TransferSpec& x, const DemOptions& o, const std::string& work_dir,
                           const std::function<void(const BuildProgress&)>& progress, const std::string& scenario_dir, ReplicateFarm* farm,
                           const ReplicateCheckpoints& checkpoints) {
  const auto w0 = std::chrono::steady_clock::now();
  fs::create_directories(work_dir);
  const pbm::SizeClasses& c = *x.classes;
  const std::size_t n = c.size();
  // the bodies' pattern library and force calibration depend on the bodies and the contact parameters only
  const TransferScenario probe = make_transfer_scenario(x, o, 0, 1e-5, "", "");
  const std::string bodies = content_hash(std::string(kDemEngineVersion) + probe.yaml.substr(probe.yaml.find("templates:")) +
                                          read_text(o.parameters) + read_text(x.material_file) +
                                          std::to_string(o.calibration_impacts) + " " + std::to_string(o.calibration_bodies));
  const std::string patterns = (fs::path(work_dir) / ("patterns-" + bodies + ".h5")).string();
  double dt = 0.0;
  std::string calibration;
  // the time step, the pattern library and the force calibration (files in work_dir, reused when present)
  auto set_up = [&]() {
    dt = choose_time_step(x, o, patterns);
    calibration = (fs::path(work_dir) / ("force-" + bodies + content_hash(fmt::format("{:.17g}", dt)) + ".yaml")).string();
    if (!fs::is_regular_file(calibration)) {
      const dem::Scenario sc = load_scenario(make_transfer_scenario(x, o, 0, dt, "", patterns), x.node + " (force calibration)");
      dem::ImpactOptions io;
      io.velocities = {3.0, 6.0, 12.0, 18.0};
      io.impacts = o.calibration_impacts;
      io.wall_material = "steel";
      io.per_class_level = o.calibration_bodies;
      io.threads = o.threads > 0 ? o.threads : available_cores();  // (the node's threads, before the replicates start)
      dem::write_force_calibration(calibration, dem::calibrate_force(sc, io), "transfer point " + x.node);
    }
  };
  const bool farmed = farm && farm->size() > 1;
  if (farmed) {
    // rank 0 makes the files, the others read them (one writer per file of a shared work directory)
    std::string error;
    if (farm->rank() == 0) {
      try {
        set_up();
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
    const std::vector<std::string> errors = farm->all_gather(error);
    if (!errors.at(0).empty()) throw std::runtime_error("rank 0: " + errors[0]);
    if (farm->rank() != 0) set_up();
  } else {
    set_up();
  }

  DemMatrix m;
  m.report.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  m.report.node = x.node;
  m.report.device = x.device;
  m.report.replicates = o.replicates;
  m.report.time_step = dt;

  // Replicates are independent runs: they run side by side, each on its share of the threads (a dilute
  // stream of a few hundred bodies gains little from threads inside one run). Each keeps its own books;
  // they are joined in replicate order, so the matrix does not depend on the number of threads.

  std::deque<Replicate> reps;  // grows by a round between rounds only (no worker holds a reference then)
  std::size_t per_round = 0;
  for (const auto& f : probe.feed) per_round += static_cast<std::size_t>(f.count) * static_cast<std::size_t>(o.replicates);
  std::size_t total = per_round;
  // the stop rule's rounds: at least one, more while the cap allows another whole round
  const std::size_t cap = static_cast<std::size_t>(o.max_particles > 0 ? o.max_particles : 4 * o.particles);
  const int max_rounds = o.precision > 0.0 ? std::max<int>(1, static_cast<int>(cap / std::max<std::size_t>(1, per_round))) : 1;
  int end = 0;  // replicates [0, end) are this round's and the earlier ones
  const int hardware = available_cores();
  const int threads = o.threads > 0 ? o.threads : hardware;
  int threads_per_run = 1;  // set per round
  std::mutex books;       // the replicates' progress slots and the progress callback
  std::mutex setup;       // scenario loading reads the pattern library (HDF5 is not thread-safe)
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::atomic<bool> interrupted{false};  // a replicate stopped at a checkpoint (checkpoints.interrupt)

  auto report = [&](std::size_t r, const dem::Simulation& sim, const TransferRun& run, std::size_t particles) {
    std::lock_guard<std::mutex> lock(books);
    Replicate& me = reps[r];
    me.fed = run.fed();
    me.collected = run.collected();
    me.in_scene = particles;
    me.breakages = sim.breakage() ? sim.breakage()->breakages() : 0;
    me.simulated = sim.system().time();
    me.particle_steps = run.particle_steps();
    if (!progress) return;
    BuildProgress p;
    p.node = x.node;
    p.replicates = end;
    p.to_feed = total;
    double steps = 0.0;
    for (const Replicate& q : reps) {
      p.fed += q.fed;
      p.collected += q.collected;
      p.breakages += q.breakages;
      steps += q.particle_steps;
      p.replicates_done += q.finished ? 1 : 0;
      if (q.running) {
        ++p.replicates_running;
        p.in_scene += q.in_scene;
        p.simulated = std::max(p.simulated, q.simulated);
      }
    }
    p.replicate = static_cast<int>(r);
    p.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    p.particle_steps_per_second = p.wall > 0 ? steps / p.wall : 0.0;
    progress(p);
  };

  auto run_replicate = [&](std::size_t r) {
    Replicate& me = reps[r];
    if (!checkpoints.stem.empty()) {
      const std::string done = fmt::format("{}.r{}.done", checkpoints.stem, r);
      if (fs::is_regular_file(done)) {
        std::lock_guard<std::mutex> lock(books);
        try {
          read_replicates(read_text(done), reps, n);
        } catch (const std::exception& e) {
          throw std::runtime_error(fmt::format("{}: the books of finished replicate {} cannot be read ({}); delete the file to run it again",
                                               done, r, e.what()));
        }
        me.finished = true;
        return;
      }
    }
    // what reads the flowsheet's YAML or the pattern library's HDF5 runs one replicate at a time
    TransferScenario t;
    std::unique_ptr<dem::Simulation> sim_ptr;
    {
      std::lock_guard<std::mutex> lock(setup);
      t = make_transfer_scenario(x, o, static_cast<int>(r), dt, calibration, patterns);
      if (!scenario_dir.empty()) {
        fs::create_directories(scenario_dir);
        core::write_file_atomically((fs::path(scenario_dir) / fmt::format("{}_r{}.yaml", x.node, r)).string(),
                                    [&](std::ostream& os) { os << t.yaml << feed_factory(t); });
      }
      const dem::Scenario sc = load_scenario(t, fmt::format("{} replicate {}", x.node, r));
      sim_ptr = std::make_unique<dem::Simulation>(sc);
    }
    dem::Simulation& sim = *sim_ptr;
    if (sim.breakage() && !(sim.breakage()->library().options().classes == c))
      throw std::logic_error(x.node + ": the DEM breakage library's size classes differ from the flowsheet's");
    TransferRun run(t, sim.system(), c, sim.scenario().seed * 2654435761u + 7u, o.hold_time, me.out);
    // a checkpoint of this replicate from an interrupted build: the run goes on from it, bit for bit
    const std::string part = checkpoints.stem.empty() ? std::string() : fmt::format("{}.r{}.part.h5", checkpoints.stem, r);
    if (!part.empty() && fs::is_regular_file(part)) {
      std::lock_guard<std::mutex> lock(setup);
      try {
        sim.restart(part);
        run.load(core::Hdf5Reader(part), "/transfer");
      } catch (const std::exception& e) {
        throw std::runtime_error(fmt::format("{}: the checkpoint of replicate {} cannot be resumed ({}); delete it to start the replicate afresh",
                                             part, r, e.what()));
      }
    }
    sim.system().set_threads(threads_per_run);
    sim.add_observer(run);
    // (a farm's ranks would not stop at the same replicate: there only the timer's checkpoints are written)
    ReplicateCheckpointer keeper(checkpoints.interval, farmed ? std::function<bool()>() : checkpoints.interrupt, [&] {
      if (part.empty()) return;
      std::lock_guard<std::mutex> lock(setup);
      core::Hdf5Writer h5(part);
      sim.save(h5);
      run.save(h5, "/transfer");
      h5.commit();
    });
    sim.add_observer(keeper);
    {
      std::lock_guard<std::mutex> lock(books);
      me.running = true;
    }
    try {
      if (!(run.done(sim.system()) || run.held(sim.system())))  // (a checkpoint taken at the run's last step)
        sim.run([&](double, double, std::uint64_t, std::size_t particles, std::size_t) { report(r, sim, run, particles); },
                [&](const dem::Simulation& s) { return failed.load() || keeper.interrupted() || run.done(s.system()) || run.held(s.system()); });
      if (keeper.interrupted()) {
        interrupted = true;
        return;
      }
    } catch (const dem::SimulationError& e) {
      me.expected = fmt::format("a DEM run of the transfer point that stays stable (matrix: dem, replicate {})", r);
      me.found = std::string("a guard fired: ") + e.what();
      failed = true;
      return;
    }
    if (failed.load()) return;
    const dem::System& sys = sim.system();
    if (!run.done(sys)) {
      double held = 0.0, fed = 0.0;
      Vec3 where = Vec3::Zero();
      for (std::size_t i = 0; i < sys.size(); ++i) {
        held += sys.particle_template(sys.template_of(i)).mass;
        where += sys.position(i) / static_cast<double>(sys.size());
      }
      for (const auto& f : t.feed) fed += f.count * f.body_mass;
      if (run.fed_all() && (held <= o.retained_limit * fed || t.scene.retains_all)) {
        // a few particles at rest in the device (on a rock box's bed, a chute's corner): collected as they are
        me.retained_particles = sys.size();
        me.retained_mass = held;
        run.collect_all(sim);
      } else {
        me.expected = fmt::format("a device that passes its flow (matrix: dem, replicate {})", r);
        me.found = fmt::format("a blockage: {} of {} particles fed, {} particles ({:.3g} kg) still held {:.3g} s after the last "
                               "one, around [{:.2f}, {:.2f}, {:.2f}] m",
                               run.fed(), run.to_feed(), sys.size(), held, o.hold_time, where.x(), where.y(), where.z());
        failed = true;
        return;
      }
    }
    // the decisions on the feed bodies: what the replacement tables expected at the judged energies
    me.decided = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    me.decided_var = me.decided;
    me.decisions.assign(n, 0);
    me.energy_sum.assign(n, 0.0);
    me.firsts.assign(n, 0);
    me.first_sum.assign(n, 0.0);
    me.spectrum = impact_spectrum(sys, n);
    me.rotors = run.rotors(sys);
    for (std::size_t cls : me.out.cls) me.spectrum.particles[cls] += 1.0;
    if (const dem::BreakageModel* model = sim.breakage()) {
      std::vector<int> feed_class(sys.template_count(), -1);
      std::unordered_set<std::uint64_t> judged;  // bodies with a decision so far
      for (const auto& f : t.feed) feed_class[static_cast<std::size_t>(sys.find_template(f.tmpl))] = static_cast<int>(f.cls);
      const std::size_t particles_part = sys.wall_count(), other_part = particles_part + 1;
      for (const dem::BreakageEvent& ev : model->events()) {
        const int j = ev.parent_template >= 0 && static_cast<std::size_t>(ev.parent_template) < feed_class.size()
                          ? feed_class[static_cast<std::size_t>(ev.parent_template)]
                          : -1;
        if (j < 0) continue;
        // the judged impact by what gave its peak force (eq. 10.3: E_cs from maxCF)
        const std::size_t part = ev.partner >= 0 ? static_cast<std::size_t>(ev.partner)
                                 : ev.partner == dem::System::kParticleContact ? particles_part
                                                                                : other_part;
        me.spectrum.add(part, static_cast<std::size_t>(j), ev.e_cs);
        if (model->settings().damage) continue;  // the expectation below holds for the undamaged model only
        const int body = model->library().body_of_template()[static_cast<std::size_t>(ev.parent_template)];
        const dem::BodyLaw& law = model->laws()[static_cast<std::size_t>(body)];
        const Eigen::VectorXd p = law.table.at(ev.e_cs);
        const double mass = sys.particle_template(ev.parent_template).mass;
        for (Eigen::Index q = 0; q < p.size(); ++q) {
          const auto i = static_cast<Eigen::Index>(law.table_class[static_cast<std::size_t>(q)]);
          if (i == j) continue;
          me.decided(i, j) += mass * p(q);
          me.decided_var(i, j) += mass * mass * p(q) * (1.0 - p(q));
        }
        ++me.decisions[static_cast<std::size_t>(j)];
        me.energy_sum[static_cast<std::size_t>(j)] += ev.e_cs;
        if (judged.insert(ev.parent).second) {
          ++me.firsts[static_cast<std::size_t>(j)];
          me.first_sum[static_cast<std::size_t>(j)] += ev.e_cs;
        }
      }
    }
    std::lock_guard<std::mutex> lock(books);
    me.breakages = sim.breakage() ? sim.breakage()->breakages() : 0;
    me.particle_steps = run.particle_steps();
    me.collected = run.collected();
    me.fed = run.fed();
    me.running = false;
    me.finished = true;
    if (!part.empty()) {
      // the finished replicate's books: a resumed build reads them instead of running it again
      std::string blob;
      append_replicate(blob, static_cast<int>(r), me);
      core::write_file_atomically(fmt::format("{}.r{}.done", checkpoints.stem, r), [&](std::ostream& os) { os << blob; });
      std::error_code ec;
      fs::remove(part, ec);
    }
  };

  std::vector<int> mine;  // this round's replicates of this rank (all of them without a farm)
  auto worker = [&]() {
    for (int k = next++; k < static_cast<int>(mine.size()) && !interrupted.load(); k = next++) {
      const auto r = static_cast<std::size_t>(mine[static_cast<std::size_t>(k)]);
      try {
        run_replicate(r);
      } catch (const std::exception& e) {
        reps[r].error = std::current_exception();
        reps[r].error_text = e.what();
        failed = true;
        return;
      } catch (...) {
        reps[r].error = std::current_exception();
        reps[r].error_text = "an unknown exception";
        failed = true;
        return;
      }
    }
  };
  // the fed particles' outcomes of the replicates so far, in replicate order
  auto outcomes_so_far = [&]() {
    pbm::ParticleOutcomes all(n);
    for (const Replicate& q : reps)
      for (std::size_t p = 0; p < q.out.cls.size(); ++p) {
        try {
          all.add(q.out.cls[p], q.out.mass[p], q.out.collected[p]);
        } catch (const std::invalid_argument& e) {
          throw std::logic_error("node '" + x.node + "': the DEM run does not conserve a particle's mass: " + e.what());
        }
      }
    return all;
  };
  // the stop rule: is every fed breakable class's fines fraction known to the target?
  auto precise = [&](const pbm::ParticleOutcomes& all) {
    if (!(o.precision > 0.0)) return true;
    for (std::size_t j = 0; j < c.n_coarse(); ++j) {
      if (all.count(j) == 0) continue;
      const pbm::ShareEstimate f = all.share(j, c.first_fines());
      if (f.half_width95() > std::max(o.precision * f.mean, o.precision_floor)) return false;
    }
    return true;
  };
  pbm::ParticleOutcomes all(n);
  for (int round = 0; round < max_rounds; ++round) {
    end = (round + 1) * o.replicates;
    total = per_round * static_cast<std::size_t>(round + 1);
    reps.resize(static_cast<std::size_t>(end));
    mine.clear();
    for (int r = round * o.replicates; r < end; ++r)
      if (!farmed || r % farm->size() == farm->rank()) mine.push_back(r);
    next = 0;
    const int workers = std::max(1, std::min(threads, static_cast<int>(mine.size())));
    const int threads_per_run_round = std::max(1, threads / workers);
    threads_per_run = threads_per_run_round;
    std::vector<std::thread> pool;
    for (int k = 1; k < workers; ++k) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
    if (interrupted.load())
      throw BuildInterrupted(fmt::format("node '{}': interrupted; the running replicates were checkpointed ({}.r*.part.h5) and the "
                                         "finished ones kept ({}.r*.done): the same command resumes them",
                                         x.node, checkpoints.stem, checkpoints.stem));
    if (farmed) {
      // every rank gets every replicate's books, so every rank assembles the same matrix
      std::string blob;
      for (int r : mine) append_replicate(blob, r, reps[static_cast<std::size_t>(r)]);
      const std::vector<std::string> all_blobs = farm->all_gather(blob);
      for (int k = 0; k < farm->size(); ++k)
        if (k != farm->rank()) read_replicates(all_blobs[static_cast<std::size_t>(k)], reps, n);
    }
    for (const Replicate& q : reps) {  // the first failing replicate in order, the same on every rank
      if (q.error) std::rethrow_exception(q.error);
      if (!q.error_text.empty()) throw std::runtime_error(q.error_text);
      if (!q.expected.empty()) x.unit_node.fail(q.expected, q.found);
    }
    all = outcomes_so_far();
    m.replicate_particles.clear();
    m.rotors.clear();
    for (const Replicate& q : reps) {
      m.replicate_particles.push_back(q.out.cls.size());
      m.rotors.push_back(q.rotors);
    }
    m.report.rounds = round + 1;
    m.report.precise = precise(all);
    if (m.report.precise) break;
  }
  m.report.replicates = end;
  m.report.precision = o.precision;

  m.decided_expectation = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  m.decided_variance = m.decided_expectation;
  m.decisions.assign(n, 0);
  m.mean_decided_energy.assign(n, 0.0);
  m.mean_first_energy.assign(n, 0.0);
  std::vector<std::size_t> firsts(n, 0);
  for (Replicate& q : reps) {
    if (m.spectrum.edges.empty())
      m.spectrum = q.spectrum;
    else
      m.spectrum.merge(q.spectrum);
    if (q.decided.size() > 0) {
      m.decided_expectation += q.decided;
      m.decided_variance += q.decided_var;
      for (std::size_t j = 0; j < n; ++j) {
        m.decisions[j] += q.decisions[j];
        m.mean_decided_energy[j] += q.energy_sum[j];
        m.mean_first_energy[j] += q.first_sum[j];
        firsts[j] += q.firsts[j];
      }
    }
    m.report.breakages += q.breakages;
    m.report.particle_steps += q.particle_steps;
    m.report.retained_particles += q.retained_particles;
    m.report.retained_mass += q.retained_mass;
  }
  // the matrix: per feed class the mass-weighted mean outcome of its particles, and its standard error
  m.outcomes = std::move(all);
  m.fed = m.outcomes.fed();
  m.collected = m.outcomes.collected();
  m.particles.assign(n, 0);
  for (std::size_t j = 0; j < n; ++j) m.particles[j] = m.outcomes.count(j);
  for (std::size_t j = 0; j < n; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    if (m.decisions[j] > 0) m.mean_decided_energy[j] /= static_cast<double>(m.decisions[j]);
    if (firsts[j] > 0) m.mean_first_energy[j] /= static_cast<double>(firsts[j]);
    if (m.fed(jj) > 0.0) m.decided_expectation(jj, jj) = m.fed(jj) - (m.decided_expectation.col(jj).sum() - m.decided_expectation(jj, jj));
  }
  m.matrix = m.outcomes.matrix();
  const std::string err = pbm::check_breakage_matrix(m.matrix.matrix(), 1e-12);
  if (!err.empty()) throw std::logic_error("node '" + x.node + "': the DEM matrix does not conserve mass: " + err);
  m.report.particles = m.outcomes.size();
  m.report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  if (!checkpoints.stem.empty())
    for (int r = 0; r < end; ++r) {  // the replicates' checkpoints and books have served
      std::error_code ec;
      fs::remove(fmt::format("{}.r{}.part.h5", checkpoints.stem, r), ec);
      fs::remove(fmt::format("{}.r{}.done", checkpoints.stem, r), ec);
    }
  return m;
}

namespace {
class DemSource final : public plant::MatrixSource {
 public:
  DemSource(const core::Params& p, const plant::TransferSpec& x, std::shared_ptr<DemContext> ctx)
      : m_options(read_options(p, x)), m_ctx(std::move(ctx)), m_where(p.source().defined() ? p.source() : x.unit_node) {
    if (!find_scene_builder(x.device)) {
      std::string known;
      for (const auto& e : scene_builders()) known += (known.empty() ? "" : ", ") + e.device;
      m_where.fail("a device with a DEM scenario (" + known + ")", "'" + x.device + "'");
    }
    try {
      dem_material_of_surface(x.geometry.surface, m_options);
      const core::Schema& device = plant::transfer_devices().find(x.device)->schema;
      for (const char* key : {"plate_surface", "bed_surface", "chain_surface", "blade_surface", "mesh_surface"})
        if (device.find(key)) dem_material_of_surface(x.device_params.text(key), m_options);
    } catch (const std::invalid_argument& e) {
      m_where.fail("surfaces the DEM can model", e.what());
    }
  }

  const pbm::BreakageMatrix& matrix(const plant::TransferSpec& x) override {
    if (!drawing()) m_last = x;  // the inflow the flowsheet asks with (two-way coupling compares it)
    if (!m_built) resolve(x, 0.0);
    if (m_grid) {  // an operating range: the matrix at the point's value of the parameter
      m_current = (m_draw_grid ? *m_draw_grid : *m_grid).at(parameter(x));
      return m_current;
    }
    return m_draw ? *m_draw : m_result.matrix;
  }

  bool depends_on_inflow() const override { return m_built && !drawing(); }
  double drift() const override {
    if (!m_built || drawing() || m_last.inflow_psd.size() != m_design_psd.size()) return 0.0;
    return (m_last.inflow_psd - m_design_psd).cwiseAbs().maxCoeff();
  }
  double drift_tolerance() const override { return m_options.rebuild_drift; }
  void rebuild() override {
    if (m_built) resolve(m_last, drift());
  }

 private:
  bool drawing() const { return m_draw.has_value() || m_draw_grid.has_value(); }
  double parameter(const plant::TransferSpec& x) const {
    if (m_options.range_parameter == "feed_speed") return x.geometry.feed_speed;
    if (m_options.range_parameter == "receiving_speed") return x.geometry.receiving_speed;
    return x.mass_flow;
  }
  static void set_parameter(plant::TransferSpec& x, const std::string& which, double v) {
    if (which == "feed_speed") x.geometry.feed_speed = v;
    else if (which == "receiving_speed") x.geometry.receiving_speed = v;
    else x.mass_flow = v;
  }

  /// The matrix (or, over an operating range, the grid of matrices) for the inflow of `x`; `drift`: the
  /// inflow drift that made it a rebuild (0: the first).
  void resolve(const plant::TransferSpec& x, double drift) {
    if (m_options.range_parameter.empty()) {
      resolve_one(x, drift);
      return;
    }
    m_points.clear();
    m_grid = plant::MatrixGrid::refine(
        [&](double v) {
          plant::TransferSpec y = x;
          set_parameter(y, m_options.range_parameter, v);
          resolve_one(y, drift);
          m_points.emplace_back(v, m_result);
          return m_result.matrix;
        },
        m_options.range_lo, m_options.range_hi, x.classes->first_fines(), static_cast<std::size_t>(m_options.range_points));
  }

  /// One matrix for `x`: read from the cache or built (and written).
  void resolve_one(const plant::TransferSpec& x, double drift) {
    std::string key;
    try {
      key = cache_key(x, m_options, m_options.time_step);
    } catch (const std::invalid_argument& e) {
      x.unit_node.fail("a transfer point the DEM can simulate (matrix: dem)", e.what());
    }
    const std::string dir = cache_directory(*m_ctx, x.flowsheet);
    m_file = (fs::path(dir) / (x.node + "-" + content_hash(key) + ".h5")).string();
    const std::string family = cache_family(x, m_options, m_options.time_step);
    // not cached for this inflow: a matrix of the same family built for an inflow within rebuild_drift is
    // as valid here as the two-way coupling holds it for its own inflow (rank 0 decides for the farm)
    std::string reuse;
    double within = -1.0;
    if (!fs::exists(m_file) && drift == 0.0) {
      reuse = find_reusable_matrix(dir, x.node, family, x, m_options.rebuild_drift, &within);
      if (m_ctx->farm) {
        const std::vector<std::string> all =
            m_ctx->farm->all_gather(m_ctx->farm->rank() == 0 ? fmt::format("{:.17g} {}", within, reuse) : std::string());
        const std::string& first = all.at(0);
        const std::size_t at = first.find(' ');
        within = std::stod(first.substr(0, at));
        reuse = first.substr(at + 1);
      }
    }
    if (!reuse.empty()) {
      m_file = reuse;
      std::string stored;
      try {
        stored = core::Hdf5Reader(reuse).strings("/key").at(0);
      } catch (const std::exception&) {
        stored.clear();
      }
      m_result = read_matrix_file(m_file, stored, x.classes->size());
      m_result.report.from_cache = true;
    } else if (fs::exists(m_file)) {
      m_result = read_matrix_file(m_file, key, x.classes->size());
      m_result.report.from_cache = true;
    } else {
      if (m_ctx->read_only)
        throw std::runtime_error("node '" + x.node + "': no DEM matrix in the cache (" + m_file + "); build it with 'sintertwin matrices'");
      ReplicateCheckpoints checkpoints;
      checkpoints.stem = m_file.substr(0, m_file.size() - 3);  // (m_file ends in ".h5")
      checkpoints.interval = m_ctx->checkpoint_interval;
      checkpoints.interrupt = m_ctx->interrupt;
      m_result = build_dem_matrix(x, m_options, dir, m_ctx->progress, m_ctx->scenario_dir, m_ctx->farm.get(), checkpoints);
      m_result.family = family;
      m_result.design_psd = x.inflow_psd;
      m_result.design_mass_flow = x.mass_flow;
      if (!m_ctx->farm || m_ctx->farm->rank() == 0) write_matrix_file(m_file, key, m_result);  // one writer
    }
    m_result.report.node = x.node;
    m_result.report.device = x.device;
    m_result.report.cache_file = m_file;
    m_result.report.fines_per_class.clear();
    for (std::size_t j = 0; j < x.classes->n_coarse(); ++j)
      if (m_result.outcomes.count(j) > 0) {
        const pbm::ShareEstimate f = m_result.outcomes.share(j, x.classes->first_fines());
        m_result.report.fines_per_class.push_back({x.classes->label(j), f.mean, f.half_width95(), f.particles});
      }
    m_result.report.rebuilt_for_drift = drift;
    m_result.report.reused_within = within;
    m_result.report.impacts_by_part.clear();
    m_result.report.impacts_per_particle = 0.0;
    if (const plant::ImpactSpectrum& sp = m_result.spectrum; !sp.edges.empty()) {
      double fed = 0.0, all = 0.0;
      for (double p : sp.particles) fed += p;
      for (std::size_t p = 0; p < sp.parts.size(); ++p) all += sp.total(p);
      m_result.report.impacts_per_particle = fed > 0.0 ? all / fed : 0.0;
      for (std::size_t p = 0; p < sp.parts.size(); ++p)
        if (sp.total(p) > 0.0) m_result.report.impacts_by_part.emplace_back(sp.parts[p], sp.total(p) / all);
    }
    m_ctx->reports.push_back(m_result.report);
    if (m_ctx->on_matrix) m_ctx->on_matrix(x, m_result);
    m_design_psd = reuse.empty() ? x.inflow_psd : m_result.design_psd;  // the two-way coupling measures drift from what it was built for
    m_built = true;
  }

 public:

  bool uncertain() const override { return m_built && m_result.outcomes.size() > 0; }
  const plant::ImpactSpectrum* spectrum() const override { return m_built && !m_result.spectrum.edges.empty() ? &m_result.spectrum : nullptr; }
  void draw(std::mt19937* rng) override {
    m_draw.reset();
    m_draw_grid.reset();
    if (!rng || !uncertain()) return;
    if (m_grid) {  // every grid point drawn, then interpolated
      plant::MatrixGrid g;
      for (const auto& [v, point] : m_points) g.add(v, point.outcomes.resample(*rng));
      m_draw_grid = std::move(g);
    } else {
      m_draw = m_result.outcomes.resample(*rng);
    }
  }

  std::vector<std::pair<std::string, std::string>> details(const plant::TransferSpec& x) const override {
    std::vector<std::pair<std::string, std::string>> d;
    if (!m_built) return d;
    if (m_grid) {
      const bool speed = m_options.range_parameter != "mass_flow";
      const double unit = speed ? 1.0 : 3.6;  // m/s, t/h
      std::string pts;
      for (double v : m_grid->points()) pts += fmt::format("{}{:.3g}", pts.empty() ? "" : ", ", v * unit);
      d.emplace_back("operating range", fmt::format("{} from {:.3g} to {:.3g} {}: DEM matrices at {} ({} points, refined where the "
                                                    "interpolation missed by more than 2 standard errors); here {:.3g} {}, interpolated",
                                                    m_options.range_parameter, m_options.range_lo * unit, m_options.range_hi * unit,
                                                    speed ? "m/s" : "t/h", pts, m_grid->size(), parameter(x) * unit, speed ? "m/s" : "t/h"));
    }
    const NodeReport& r = m_result.report;
    d.emplace_back("DEM matrix", fmt::format("{} breakable particles in {} replicates, {} breakages, time step {:.3g} s, {}", r.particles,
                                             r.replicates, r.breakages, r.time_step,
                                             r.from_cache ? "read from the cache" : fmt::format("built in {:.1f} s", r.wall_seconds)));
    d.emplace_back("DEM cache", m_file);
    std::string fines;
    for (const FinesShare& f : r.fines_per_class)
      fines += fmt::format("{}{} {:.3f} +- {:.3f} %", fines.empty() ? "" : ", ", f.label, 100.0 * f.fraction, 100.0 * f.half_width);
    d.emplace_back("fines made per feed class (95 % interval)", fines);
    if (r.precision > 0.0)
      d.emplace_back("stop rule", fmt::format("{} round{} of replicates: {}", r.rounds, r.rounds == 1 ? "" : "s",
                                              r.precise ? fmt::format("every interval within +- {:.3g} % relative", 100.0 * r.precision)
                                                        : fmt::format("stopped by the particle cap before +- {:.3g} % relative", 100.0 * r.precision)));
    if (r.reused_within >= 0.0)
      d.emplace_back("reused", fmt::format("the matrix of an inflow within {:.3g} % of this one (rebuild_drift {:.3g} %)", 100.0 * r.reused_within,
                                           100.0 * m_options.rebuild_drift));
    if (r.rebuilt_for_drift > 0.0)
      d.emplace_back("two-way coupling", fmt::format("rebuilt for the converged inflow (it had drifted {:.3g} % from the first)", 100.0 * r.rebuilt_for_drift));
    if (x.inflow_psd.size() == m_design_psd.size() && m_design_psd.size() > 0)
      d.emplace_back("inflow drift since built", fmt::format("{:.3g} % (largest class)", 100.0 * (x.inflow_psd - m_design_psd).cwiseAbs().maxCoeff()));
    return d;
  }

 private:
  DemOptions m_options;
  std::shared_ptr<DemContext> m_ctx;
  core::ConfigNode m_where;
  bool m_built = false;
  DemMatrix m_result;
  std::optional<pbm::BreakageMatrix> m_draw;  // a bootstrap draw in place of the estimate
  plant::TransferSpec m_last;                 // the spec of the last matrix() call outside draws
  // an operating range: the grid points' matrices, their grid, a draw of it, the matrix of the last call
  std::vector<std::pair<double, DemMatrix>> m_points;
  std::optional<plant::MatrixGrid> m_grid, m_draw_grid;
  pbm::BreakageMatrix m_current;
  std::string m_file;
  Eigen::VectorXd m_design_psd;
};

}  // namespace

std::string cache_directory(const DemContext& context, const std::string& flowsheet) {
  const fs::path f(flowsheet);
  return fs::absolute(context.cache_dir.empty() ? f.parent_path() / (f.stem().string() + ".dem-cache") : fs::path(context.cache_dir))
      .lexically_normal()
      .string();
}

void register_dem_source(plant::MatrixSourceRegistry& registry, std::shared_ptr<DemContext> context) {
  registry.add_or_replace("dem", dem_source_schema(),
                          [context](const core::Params& p, const core::ConfigNode&, const plant::TransferSpec& x) {
                            return std::make_unique<DemSource>(p, x, context);
                          });
}

}  // namespace st::coupling
