/// Running a scenario: the in-memory step loop (Simulation) and `sintertwin dem`'s observer that writes
/// series and snapshots, HDF5 results and ParaView files (VTK XML PolyData, three .vtp files per snapshot
/// and a .pvd collection that ParaView animates).
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <fstream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/hdf5.hpp"
#include "dem/simulation.hpp"
#include "dem/vtk_xml.hpp"

namespace st::dem {

namespace {

struct Snapshot {
  double time = 0.0;
  std::vector<std::uint64_t> id;
  std::vector<std::int64_t> tmpl;
  std::vector<double> x, v, q, w, cf;
};

/// Writes one snapshot group straight into the open results file (nothing is kept in memory).
void write_snapshot(core::Hdf5Writer& h5, std::size_t k, const Snapshot& s) {
  const std::string g = fmt::format("/snapshots/{:06d}", k);
  const auto n = static_cast<std::uint64_t>(s.id.size());
  h5.group(g);
  h5.write(g + "/time", std::vector<double>{s.time}, {1}, "s");
  h5.write(g + "/id", s.id, {n});
  h5.write(g + "/template", s.tmpl, {n});
  h5.write(g + "/position", s.x, {n, 3}, "m");
  h5.write(g + "/velocity", s.v, {n, 3}, "m/s");
  h5.write(g + "/orientation", s.q, {n, 4}, "quaternion w x y z");
  h5.write(g + "/angular_velocity", s.w, {n, 3}, "1/s");
  h5.write(g + "/compressive_force", s.cf, {n}, "N");
}

Snapshot take(const System& sys) {
  Snapshot s;
  s.time = sys.time();
  for (std::size_t i = 0; i < sys.size(); ++i) {
    s.id.push_back(sys.id(i));
    s.tmpl.push_back(sys.template_of(i));
    const Vec3 &x = sys.position(i), &v = sys.velocity(i), w = sys.angular_velocity(i);
    const Quat& q = sys.orientation(i);
    s.x.insert(s.x.end(), {x.x(), x.y(), x.z()});
    s.v.insert(s.v.end(), {v.x(), v.y(), v.z()});
    s.w.insert(s.w.end(), {w.x(), w.y(), w.z()});
    s.q.insert(s.q.end(), {q.w(), q.x(), q.y(), q.z()});
    s.cf.push_back(sys.compressive_force(i));
  }
  return s;
}

void write_particles_vtp(const std::string& path, const System& sys) {
  VtpPiece p;
  const std::size_t n = sys.size();
  std::vector<double> id(n), tmpl(n), radius(n), cf(n), v(3 * n), w(3 * n);
  p.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    p.points[i] = sys.position(i);
    id[i] = static_cast<double>(sys.id(i));
    tmpl[i] = sys.template_of(i);
    radius[i] = sys.particle_template(sys.template_of(i)).shape.contact_radius();
    cf[i] = sys.compressive_force(i);
    for (int k = 0; k < 3; ++k) {
      v[3 * i + static_cast<std::size_t>(k)] = sys.velocity(i)[k];
      w[3 * i + static_cast<std::size_t>(k)] = sys.angular_velocity(i)[k];
    }
  }
  p.add_point_array("id", 1, std::move(id));
  p.add_point_array("template", 1, std::move(tmpl));
  p.add_point_array("radius", 1, std::move(radius));
  p.add_point_array("compressive_force", 1, std::move(cf));
  p.add_point_array("velocity", 3, std::move(v));
  p.add_point_array("angular_velocity", 3, std::move(w));
  p.write(path);
}

void write_mesh_vtp(const std::string& path, const std::vector<TriMesh>& meshes, const std::vector<double>& value,
                    const std::string& value_name) {
  VtpPiece p;
  std::vector<double> cell;
  for (std::size_t k = 0; k < meshes.size(); ++k) {
    const auto off = static_cast<std::int64_t>(p.points.size());
    p.points.insert(p.points.end(), meshes[k].vertices.begin(), meshes[k].vertices.end());
    for (const auto& t : meshes[k].triangles) {
      p.triangles.push_back({off + t[0], off + t[1], off + t[2]});
      cell.push_back(value[k]);
    }
  }
  p.add_cell_array(value_name, 1, std::move(cell));
  p.write(path);
}

std::vector<TriMesh> particle_surfaces(const System& sys, std::vector<double>& ids) {
  std::vector<TriMesh> out;
  for (std::size_t i = 0; i < sys.size(); ++i) {
    const Shape& s = sys.particle_template(sys.template_of(i)).shape;
    if (s.is_sphere()) continue;
    TriMesh m;
    m.triangles = s.polyhedron->mesh().triangles;
    m.vertices = sys.world_vertices(i);
    out.push_back(std::move(m));
    ids.push_back(static_cast<double>(sys.id(i)));
  }
  return out;
}

std::vector<TriMesh> wall_surfaces(const System& sys, std::vector<double>& index) {
  std::vector<TriMesh> out;
  for (std::size_t w = 0; w < sys.wall_count(); ++w) {
    const Wall& wall = sys.wall(static_cast<int>(w));
    if (wall.is_plane) {
      // a 1 m square patch of the plane around its closest point to the origin, for display
      const Vec3 c = wall.plane_offset * wall.plane_normal, a = wall.plane_normal.unitOrthogonal(), b = wall.plane_normal.cross(a);
      TriMesh m;
      m.vertices = {c - 0.5 * a - 0.5 * b, c + 0.5 * a - 0.5 * b, c + 0.5 * a + 0.5 * b, c - 0.5 * a + 0.5 * b};
      m.triangles = {{0, 1, 2}, {0, 2, 3}};
      out.push_back(m);
    } else {
      out.push_back(wall.mesh);
    }
    index.push_back(static_cast<double>(w));
  }
  return out;
}

}  // namespace

// ------------------------------------------------------------------------------------------ the loop

Simulation::Simulation(const Scenario& sc, const PlacingProgress& placing)
    : m_scenario(sc), m_system(sc.build(placing)), m_feed_rng(sc.seed + 1) {
  // the breakage model's fragment templates join before the time-step check and the checkpoint
  if (sc.breakage) m_breakage.emplace(sc.breakage->build(m_system, &m_summary.notes));
  try {
    const auto w = m_system.set_time_step(sc.time_step, sc.max_speed);
    m_summary.warnings.insert(m_summary.warnings.end(), w.begin(), w.end());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + (sc.breakage ? " (with the breakage fragments: fewer 'max_seeds' or a smaller time step)" : ""));
  }
  // continuous factories: their own stream (seed + 1) and mass balances, restored on restart
  m_owed.assign(sc.factories.size(), 0.0);
  m_summary.fed_mass.assign(m_system.template_count(), 0.0);
  m_summary.outflow_mass.assign(m_system.template_count(), 0.0);
  m_first = m_system.steps();
  m_last = m_first + static_cast<std::uint64_t>(std::llround(sc.duration / sc.time_step));
}

void Simulation::restart(const std::string& file) {
  core::Hdf5Reader in(file);
  m_system.load_state(in, "/checkpoint");
  if (m_breakage) {
    m_breakage->load_state(in, "/checkpoint/breakage");
    m_breakage->load_events(in, "/breakage");
  }
  if (in.exists("/checkpoint/feed_rng")) {
    std::istringstream ss(in.strings("/checkpoint/feed_rng").at(0));
    ss >> m_feed_rng;
    m_owed = in.doubles("/checkpoint/feed_owed");
    m_owed.resize(m_scenario.factories.size(), 0.0);
  }
  if (in.exists("/outflow/mass_by_template")) {
    m_summary.outflow_mass = in.doubles("/outflow/mass_by_template");
    m_summary.fed_mass = in.doubles("/outflow/fed_by_template");
    m_summary.outflow_mass.resize(m_system.template_count(), 0.0);
    m_summary.fed_mass.resize(m_system.template_count(), 0.0);
  }
  m_first = m_system.steps();
  // an unfinished run (a periodic or interrupted checkpoint) continues to the end it aimed at; a finished
  // one is extended by the scenario's duration
  const std::uint64_t end = in.exists("/checkpoint/end_step") ? in.u64("/checkpoint/end_step").at(0) : 0;
  m_resumed_unfinished = end > m_first;
  m_last = m_resumed_unfinished ? end : m_first + static_cast<std::uint64_t>(std::llround(m_scenario.duration / m_scenario.time_step));
  m_summary.notes.push_back(m_resumed_unfinished
                                ? fmt::format("restart: continues an unfinished run from t = {:.6g} s to its end, t = {:.6g} s",
                                              m_system.time(), static_cast<double>(m_last) * m_scenario.time_step)
                                : fmt::format("restart: extends a finished run from t = {:.6g} s by {:.6g} s", m_system.time(),
                                              m_scenario.duration));
}

void Simulation::run(const DemProgress& progress, const std::function<bool(const Simulation&)>& stop) {
  const Scenario& sc = m_scenario;
  System& sys = m_system;
  const auto w0 = std::chrono::steady_clock::now();
  auto last_report = w0;
  while (sys.steps() < m_last) {
    const std::size_t before = sys.size();
    for (std::size_t f = 0; f < sc.factories.size(); ++f) sc.factories[f]->feed(sys, m_feed_rng, sc.time_step, m_owed[f]);
    for (std::size_t i = before; i < sys.size(); ++i)
      m_summary.fed_mass[static_cast<std::size_t>(sys.template_of(i))] += sys.particle_template(sys.template_of(i)).mass;
    sys.step();
    const std::size_t stepped = sys.size(), events = m_breakage ? m_breakage->events().size() : 0;
    if (m_breakage) m_breakage->after_step(sys);
    if (sc.has_domain)
      for (std::size_t i = sys.size(); i-- > 0;) {
        const Vec3& x = sys.position(i);
        if ((x - sc.domain_lo).minCoeff() < 0.0 || (sc.domain_hi - x).minCoeff() < 0.0) {
          m_summary.outflow_mass[static_cast<std::size_t>(sys.template_of(i))] += sys.particle_template(sys.template_of(i)).mass;
          sys.remove_particle(sys.id(i));
        }
      }
    // the largest force on the particles that stay: the step's own maximum (its threads found it where they
    // summed the forces) when none was replaced or removed, else a pass over the particles
    if (sys.size() == stepped && (!m_breakage || m_breakage->events().size() == events))
      m_summary.max_compressive_force = std::max(m_summary.max_compressive_force, sys.max_compressive_force());
    else
      for (std::size_t i = 0; i < sys.size(); ++i)
        m_summary.max_compressive_force = std::max(m_summary.max_compressive_force, sys.compressive_force(i));
    for (StepObserver* o : m_observers) o->after_step(*this);
    const auto now = std::chrono::steady_clock::now();
    if (progress && std::chrono::duration<double>(now - last_report).count() > 0.5) {
      last_report = now;
      progress(sys.time(), m_last * sc.time_step, sys.steps() - m_first, sys.size(), sys.contact_count());
    }
    if (stop && stop(*this)) break;
  }
  m_summary.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  finish_summary();
}

void Simulation::finish_summary() {
  m_summary.steps = m_system.steps() - m_first;
  m_summary.particles = m_system.size();
  m_summary.end_time = m_system.time();
  m_summary.energies = m_system.energies();
  if (m_breakage) {
    m_summary.breakage_events = m_breakage->events().size();
    m_summary.breakages = m_breakage->breakages();
    m_summary.worst_mass_error = m_summary.worst_momentum_error = 0.0;
    for (const auto& e : m_breakage->events()) {
      m_summary.worst_mass_error = std::max(m_summary.worst_mass_error, e.mass_error);
      m_summary.worst_momentum_error = std::max({m_summary.worst_momentum_error, e.momentum_error, e.angular_momentum_error});
    }
  }
}

void Simulation::save(core::Hdf5Writer& h5) const {
  m_system.save_state(h5, "/checkpoint");
  if (m_breakage) {
    m_breakage->save_state(h5, "/checkpoint/breakage");
    m_breakage->write_events(h5, "/breakage");
  }
  std::ostringstream ss;
  ss << m_feed_rng;
  h5.write_strings("/checkpoint/feed_rng", {ss.str()});
  h5.write("/checkpoint/feed_owed", m_owed, {m_owed.size()}, "kg");
  h5.write("/checkpoint/end_step", std::vector<std::uint64_t>{m_last}, {1});
  h5.group("/outflow");
  h5.write("/outflow/mass_by_template", m_summary.outflow_mass, {m_summary.outflow_mass.size()}, "kg (deleted outside the domain)");
  h5.write("/outflow/fed_by_template", m_summary.fed_mass, {m_summary.fed_mass.size()}, "kg (inserted after t = 0)");
}

// ------------------------------------------------------------------------------------------ the files

namespace {
/// `sintertwin dem`'s output: series ten times per output interval, snapshots (HDF5, and for ParaView .vtp
/// files and a .pvd collection) every output interval, PSD sensors at the snapshots; written as the run goes.
///
/// Snapshots stream into a work file (results.h5's temporary). A checkpoint closes it, copies it and adds the
/// tables (series, walls, PSDs, checkpoint) to the copy, which is renamed onto results.h5: whatever moment
/// the process dies at, results.h5 is the last complete checkpoint. Output times are multiples of the
/// interval in absolute steps, so a resumed run writes exactly the series and snapshots of an uninterrupted one.
class ResultsWriter final : public StepObserver {
 public:
  /// A fresh results file, or (with `history`, a restart's results file) one that carries its history on.
  ResultsWriter(const Simulation& run, const std::string& out_dir, const std::string& history)
      : m_dir(out_dir),
        m_path((std::filesystem::path(out_dir) / "results.h5").string()),
        m_h5(history.empty() ? core::Hdf5Writer(m_path) : core::Hdf5Writer(m_path, history)) {
    const Scenario& sc = run.scenario();
    const std::uint64_t n_steps = run.last_step() - run.first_step();
    m_every = sc.output_interval > 0.0
                  ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(sc.output_interval / sc.time_step)))
                  : std::max<std::uint64_t>(1, n_steps);
    const std::size_t nw = run.system().wall_count();
    m_wall_f.resize(nw);
    m_wall_t.resize(nw);
    m_wall_p.resize(nw);
    m_wall_i.resize(nw);
    m_wall_ai.resize(nw);
    m_wall_e.resize(nw);
    m_last_checkpoint = std::chrono::steady_clock::now();
    if (history.empty())
      record(run, true);
    else
      carry_history(run, history);
  }
  void after_step(Simulation& run) override {
    const std::uint64_t s = run.system().steps();
    const bool snap = s % m_every == 0 || s == run.last_step();
    if (snap || s % std::max<std::uint64_t>(1, m_every / 10) == 0) record(run, snap);
    const double every = run.scenario().checkpoint_interval;
    if (every > 0.0 && s % 16 == 0 && s != run.last_step()) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - m_last_checkpoint).count() >= every) {
        m_h5.commit_copy(m_path, [&](core::Hdf5Writer& h) { write_tables(h, run, "checkpoint"); });
        ++m_checkpoints;
        m_last_checkpoint = std::chrono::steady_clock::now();
      }
    }
  }
  /// The tables and the checkpoint; the file renamed into place. `status`: "complete" or "interrupted".
  void finish(const Simulation& run, DemRunSummary& sum, const std::string& status) {
    const Scenario& sc = run.scenario();
    sum.snapshots = m_snapshots;
    sum.checkpoints = m_checkpoints;
    if (!m_psd.empty())
      for (std::size_t b = 0; b < sc.psd_boxes.size(); ++b) sum.psd.emplace_back(sc.psd_boxes[b].name, m_psd.back().second[b]);
    write_tables(m_h5, run, status);
    m_h5.commit();
  }

 private:
  static constexpr const char* kTables[] = {"/series", "/walls", "/psd", "/checkpoint", "/outflow", "/breakage", "/template_names"};

  void write_tables(core::Hdf5Writer& h5, const Simulation& run, const std::string& status) const {
    const Scenario& sc = run.scenario();
    const System& sys = run.system();
    h5.group("/series");
    const std::uint64_t ns = m_t.size();
    h5.write("/series/time", m_t, {ns}, "s");
    h5.write("/series/kinetic_energy", m_kin, {ns}, "J");
    h5.write("/series/rotational_energy", m_rot, {ns}, "J");
    h5.write("/series/potential_energy", m_pot, {ns}, "J");
    h5.write("/series/elastic_energy", m_el, {ns}, "J");
    h5.write("/series/dissipated_energy", m_diss, {ns}, "J");
    h5.write("/series/wall_work", m_work, {ns}, "J");
    h5.write("/series/max_compressive_force", m_cf_max, {ns}, "N");
    h5.write("/series/contacts", m_contacts, {ns}, "");
    for (std::size_t w = 0; w < sys.wall_count(); ++w) {
      const std::string g = "/walls/" + sys.wall(static_cast<int>(w)).name;
      h5.group(g);
      h5.write(g + "/force", m_wall_f[w], {ns, 3}, "N (on the wall)");
      h5.write(g + "/torque", m_wall_t[w], {ns, 3}, "N m (about the motion's axis point)");
      h5.write(g + "/power", m_wall_p[w], {ns}, "W (delivered to the particles)");
      h5.write(g + "/impulse", m_wall_i[w], {ns, 3}, "N s (time integral of the force since the start)");
      h5.write(g + "/angular_impulse", m_wall_ai[w], {ns, 3}, "N m s (time integral of the torque)");
      h5.write(g + "/energy", m_wall_e[w], {ns}, "J (time integral of the power: work done on the particles)");
      // the means over each series interval, from the integrals: what a force sensor or a torque meter reads,
      // and in a resting pile of polyhedra, whose contacts chatter, the weight (a sample is not)
      std::vector<double> mf(3 * ns), mt(3 * ns), mp(ns);
      for (std::size_t k = 0; k < ns; ++k) {
        const double dt = k > 0 ? m_t[k] - m_t[k - 1] : 0.0;
        for (std::size_t c = 0; c < 3; ++c) {
          mf[3 * k + c] = dt > 0.0 ? (m_wall_i[w][3 * k + c] - m_wall_i[w][3 * (k - 1) + c]) / dt : m_wall_f[w][3 * k + c];
          mt[3 * k + c] = dt > 0.0 ? (m_wall_ai[w][3 * k + c] - m_wall_ai[w][3 * (k - 1) + c]) / dt : m_wall_t[w][3 * k + c];
        }
        mp[k] = dt > 0.0 ? (m_wall_e[w][k] - m_wall_e[w][k - 1]) / dt : m_wall_p[w][k];
      }
      h5.write(g + "/mean_force", mf, {ns, 3}, "N (on the wall, mean over the interval since the previous sample)");
      h5.write(g + "/mean_torque", mt, {ns, 3}, "N m (mean over the interval since the previous sample)");
      h5.write(g + "/mean_power", mp, {ns}, "W (mean over the interval since the previous sample)");
    }
    std::vector<std::string> names;
    for (std::size_t t = 0; t < sys.template_count(); ++t) names.push_back(sys.particle_template(static_cast<int>(t)).name);
    h5.write_strings("/template_names", names);
    for (std::size_t b = 0; b < sc.psd_boxes.size(); ++b) {
      const PsdBox& box = sc.psd_boxes[b];
      const std::string g = "/psd/" + box.name;
      h5.group(g);
      h5.write(g + "/upper_edges", box.edges, {box.edges.size()}, "m (one more class above the last)");
      std::vector<double> t, byn, b1, b2;
      for (const auto& [time, r] : m_psd) {
        t.push_back(time);
        byn.insert(byn.end(), r[b].by_name.begin(), r[b].by_name.end());
        b1.insert(b1.end(), r[b].by_1d.begin(), r[b].by_1d.end());
        b2.insert(b2.end(), r[b].by_2d.begin(), r[b].by_2d.end());
      }
      const std::uint64_t nc = box.edges.size() + 1;
      h5.write(g + "/time", t, {t.size()}, "s");
      h5.write(g + "/by_name", byn, {t.size(), nc}, "kg");
      h5.write(g + "/by_1d_passing", b1, {t.size(), nc}, "kg");
      h5.write(g + "/by_2d_passing", b2, {t.size(), nc}, "kg");
    }
    run.save(h5);
    h5.attribute("/", "scenario", sc.name);
    h5.attribute("/", "status", status);
  }

  /// Restart: the earlier file's series, PSDs and ParaView collection become this run's first part; its
  /// tables are dropped from the copy (they are rewritten with the continuation at every checkpoint).
  void carry_history(const Simulation& run, const std::string& history) {
    namespace fs = std::filesystem;
    const Scenario& sc = run.scenario();
    const System& sys = run.system();
    const core::Hdf5Reader in(history);
    const auto fail = [&](const std::string& what) {
      throw std::invalid_argument("restart file '" + history + "' does not fit the scenario: " + what);
    };
    if (!in.exists("/series/time") || !in.exists("/snapshots")) fail("it has no /series or /snapshots (not a sintertwin dem results file)");
    m_t = in.doubles("/series/time");
    m_kin = in.doubles("/series/kinetic_energy");
    m_rot = in.doubles("/series/rotational_energy");
    m_pot = in.doubles("/series/potential_energy");
    m_el = in.doubles("/series/elastic_energy");
    m_diss = in.doubles("/series/dissipated_energy");
    m_work = in.doubles("/series/wall_work");
    m_cf_max = in.doubles("/series/max_compressive_force");
    m_contacts = in.doubles("/series/contacts");
    for (std::size_t w = 0; w < sys.wall_count(); ++w) {
      const std::string g = "/walls/" + sys.wall(static_cast<int>(w)).name;
      if (!in.exists(g + "/force")) fail("it has no wall '" + sys.wall(static_cast<int>(w)).name + "'");
      m_wall_f[w] = in.doubles(g + "/force");
      m_wall_t[w] = in.doubles(g + "/torque");
      m_wall_p[w] = in.doubles(g + "/power");
      if (!in.exists(g + "/impulse")) fail("its wall '" + sys.wall(static_cast<int>(w)).name + "' has no impulse (an older version wrote it)");
      m_wall_i[w] = in.doubles(g + "/impulse");
      m_wall_ai[w] = in.doubles(g + "/angular_impulse");
      m_wall_e[w] = in.doubles(g + "/energy");
    }
    for (std::size_t b = 0; b < sc.psd_boxes.size(); ++b) {
      const std::string g = "/psd/" + sc.psd_boxes[b].name;
      if (!in.exists(g + "/time")) fail("it has no psd_box '" + sc.psd_boxes[b].name + "'");
      const std::vector<double> t = in.doubles(g + "/time"), byn = in.doubles(g + "/by_name"), b1 = in.doubles(g + "/by_1d_passing"),
                                b2 = in.doubles(g + "/by_2d_passing");
      const std::size_t nc = sc.psd_boxes[b].edges.size() + 1;
      if (byn.size() != t.size() * nc) fail("psd_box '" + sc.psd_boxes[b].name + "' has other classes");
      if (m_psd.empty()) m_psd.resize(t.size());
      if (m_psd.size() != t.size()) fail("its psd_box series differ in length");
      for (std::size_t k = 0; k < t.size(); ++k) {
        PsdResult r;
        r.by_name.assign(byn.begin() + static_cast<std::ptrdiff_t>(k * nc), byn.begin() + static_cast<std::ptrdiff_t>((k + 1) * nc));
        r.by_1d.assign(b1.begin() + static_cast<std::ptrdiff_t>(k * nc), b1.begin() + static_cast<std::ptrdiff_t>((k + 1) * nc));
        r.by_2d.assign(b2.begin() + static_cast<std::ptrdiff_t>(k * nc), b2.begin() + static_cast<std::ptrdiff_t>((k + 1) * nc));
        for (double m : r.by_name) r.mass += m;
        m_psd[k].first = t[k];
        m_psd[k].second.push_back(std::move(r));
      }
    }
    const std::vector<std::string> snaps = in.children("/snapshots");
    m_snapshots = snaps.size();
    for (std::size_t k = 0; k < m_snapshots; ++k)
      if (snaps[k] != fmt::format("{:06d}", k)) fail("its snapshots are not numbered 000000.." + fmt::format("{:06d}", m_snapshots - 1));
    for (const char* t : kTables) m_h5.remove(t);
    if (!sc.vtk) return;
    // the collection's first part: the earlier run's files (copied when it ran in another directory)
    const fs::path from = fs::path(history).parent_path();
    std::error_code ec;
    const bool elsewhere = !fs::equivalent(from.empty() ? fs::path(".") : from, m_dir, ec);
    for (std::size_t k = 0; k < m_snapshots; ++k) {
      const double t = in.doubles(fmt::format("/snapshots/{:06d}/time", k)).at(0);
      int part = 0;
      for (const char* kind : {"particles", "shapes", "walls"}) {
        const std::string f = fmt::format("{}_{:04d}.vtp", kind, k);
        if (elsewhere && fs::exists(from / f)) fs::copy_file(from / f, fs::path(m_dir) / f, fs::copy_options::overwrite_existing);
        if (fs::exists(fs::path(m_dir) / f)) m_pvd.push_back({t, part, f});
        ++part;
      }
    }
  }

  void record(const Simulation& run, bool snapshot) {
    namespace fs = std::filesystem;
    const System& sys = run.system();
    const Scenario& sc = run.scenario();
    const Energies e = sys.energies();
    m_t.push_back(sys.time());
    m_kin.push_back(e.kinetic);
    m_rot.push_back(e.rotational);
    m_pot.push_back(e.potential);
    m_el.push_back(e.elastic);
    m_diss.push_back(e.dissipated);
    m_work.push_back(e.wall_work);
    double m = 0.0;
    for (std::size_t i = 0; i < sys.size(); ++i) m = std::max(m, sys.compressive_force(i));
    m_cf_max.push_back(m);
    m_contacts.push_back(static_cast<double>(sys.contact_count()));
    for (std::size_t w = 0; w < sys.wall_count(); ++w) {
      const Wall& wall = sys.wall(static_cast<int>(w));
      m_wall_f[w].insert(m_wall_f[w].end(), {wall.force.x(), wall.force.y(), wall.force.z()});
      m_wall_t[w].insert(m_wall_t[w].end(), {wall.torque.x(), wall.torque.y(), wall.torque.z()});
      m_wall_p[w].push_back(wall.power);
      m_wall_i[w].insert(m_wall_i[w].end(), {wall.impulse.x(), wall.impulse.y(), wall.impulse.z()});
      m_wall_ai[w].insert(m_wall_ai[w].end(), {wall.angular_impulse.x(), wall.angular_impulse.y(), wall.angular_impulse.z()});
      m_wall_e[w].push_back(wall.energy);
    }
    if (!snapshot) return;
    write_snapshot(m_h5, m_snapshots++, take(sys));
    std::vector<PsdResult> ps;
    for (const auto& b : sc.psd_boxes) ps.push_back(measure_psd(sys, b));
    m_psd.emplace_back(sys.time(), ps);
    if (sc.vtk) {
      // the collection is rewritten after every snapshot, so it always lists exactly the files on disk
      const std::size_t k = m_snapshots - 1;
      const std::string pf = fmt::format("particles_{:04d}.vtp", k), sf = fmt::format("shapes_{:04d}.vtp", k),
                        wf = fmt::format("walls_{:04d}.vtp", k);
      write_particles_vtp((fs::path(m_dir) / pf).string(), sys);
      std::vector<double> ids, widx;
      write_mesh_vtp((fs::path(m_dir) / sf).string(), particle_surfaces(sys, ids), ids, "id");
      write_mesh_vtp((fs::path(m_dir) / wf).string(), wall_surfaces(sys, widx), widx, "wall");
      m_pvd.push_back({sys.time(), 0, pf});
      m_pvd.push_back({sys.time(), 1, sf});
      m_pvd.push_back({sys.time(), 2, wf});
      write_pvd((fs::path(m_dir) / "run.pvd").string(), m_pvd);
    }
  }

  std::string m_dir, m_path;
  // results.h5's work file is open for the whole run: snapshots go to disk as they are taken, so memory does
  // not grow with the run's length; renamed into place at the end, removed if the run fails
  core::Hdf5Writer m_h5;
  std::uint64_t m_every = 1;
  std::size_t m_snapshots = 0, m_checkpoints = 0;
  std::chrono::steady_clock::time_point m_last_checkpoint;
  std::vector<double> m_t, m_kin, m_rot, m_pot, m_el, m_diss, m_work, m_cf_max, m_contacts;
  std::vector<std::vector<double>> m_wall_f, m_wall_t, m_wall_p, m_wall_i, m_wall_ai, m_wall_e;
  std::vector<std::pair<double, std::vector<PsdResult>>> m_psd;
  std::vector<PvdEntry> m_pvd;
};
}  // namespace

DemRunSummary run_scenario(const Scenario& sc, const std::string& out_dir, const DemProgress& progress, const std::string& restart,
                           const std::function<bool()>& interrupted, const PlacingProgress& placing) {
  Simulation run(sc, placing);  // every set-up check (overlaps, time step, breakage library) before anything is written
  if (!restart.empty()) run.restart(restart);
  // the output must fit on the disk it goes to (estimated before the first step)
  namespace fs = std::filesystem;
  fs::path existing = fs::absolute(out_dir);
  while (!existing.empty() && !fs::exists(existing) && existing != existing.parent_path()) existing = existing.parent_path();
  std::error_code ec;
  const fs::space_info disk = fs::space(existing, ec);
  const Scenario::SizeEstimate size = sc.estimate();
  if (!ec && size.output > static_cast<double>(disk.available))
    throw std::runtime_error(fmt::format("scenario '{}': the output would not fit: {}, and {:.3g} MB are free on the disk of '{}' "
                                         "(a longer output 'interval', 'vtk: false' or another --out)",
                                         sc.name, size.str(), static_cast<double>(disk.available) / 1e6, existing.string()));
  fs::create_directories(out_dir);
  core::remove_stale_temporaries((fs::path(out_dir) / "results.h5").string());
  ResultsWriter writer(run, out_dir, restart);
  run.add_observer(writer);
  run.run(progress, [&](const Simulation&) { return interrupted && interrupted(); });
  DemRunSummary sum = run.summary();
  sum.interrupted = run.system().steps() < run.last_step();
  writer.finish(run, sum, sum.interrupted ? "interrupted" : "complete");
  return sum;
}

}  // namespace st::dem
