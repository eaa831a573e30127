/// Running a scenario: the step loop with progress, series and snapshots, HDF5 results and ParaView
/// VTK files (legacy format, one file per snapshot and a .pvd collection that ParaView animates).
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <fstream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/hdf5.hpp"
#include "dem/scenario.hpp"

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

void write_particles_vtk(const std::string& path, const System& sys) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    const std::size_t n = sys.size();
    o << "# vtk DataFile Version 3.0\nsintertwin dem particles\nASCII\nDATASET POLYDATA\n";
    o << "POINTS " << n << " double\n";
    for (std::size_t i = 0; i < n; ++i) o << fmt::format("{:.9g} {:.9g} {:.9g}\n", sys.position(i).x(), sys.position(i).y(), sys.position(i).z());
    o << "VERTICES " << n << " " << 2 * n << "\n";
    for (std::size_t i = 0; i < n; ++i) o << "1 " << i << "\n";
    o << "POINT_DATA " << n << "\nSCALARS id double 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) o << sys.id(i) << "\n";
    o << "SCALARS template int 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) o << sys.template_of(i) << "\n";
    o << "SCALARS radius double 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) o << fmt::format("{:.6g}\n", sys.particle_template(sys.template_of(i)).shape.contact_radius());
    o << "SCALARS compressive_force double 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) o << fmt::format("{:.6g}\n", sys.compressive_force(i));
    o << "VECTORS velocity double\n";
    for (std::size_t i = 0; i < n; ++i) o << fmt::format("{:.6g} {:.6g} {:.6g}\n", sys.velocity(i).x(), sys.velocity(i).y(), sys.velocity(i).z());
  });
}

void write_mesh_vtk(const std::string& path, const std::vector<TriMesh>& meshes, const std::vector<double>& value,
                    const std::string& value_name) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    std::size_t nv = 0, nt = 0;
    for (const auto& m : meshes) {
      nv += m.vertices.size();
      nt += m.triangles.size();
    }
    o << "# vtk DataFile Version 3.0\nsintertwin dem surfaces\nASCII\nDATASET POLYDATA\nPOINTS " << nv << " double\n";
    for (const auto& m : meshes)
      for (const Vec3& v : m.vertices) o << fmt::format("{:.9g} {:.9g} {:.9g}\n", v.x(), v.y(), v.z());
    o << "POLYGONS " << nt << " " << 4 * nt << "\n";
    std::size_t off = 0;
    for (const auto& m : meshes) {
      for (const auto& t : m.triangles) o << "3 " << off + static_cast<std::size_t>(t[0]) << " " << off + static_cast<std::size_t>(t[1]) << " " << off + static_cast<std::size_t>(t[2]) << "\n";
      off += m.vertices.size();
    }
    o << "CELL_DATA " << nt << "\nSCALARS " << value_name << " double 1\nLOOKUP_TABLE default\n";
    for (std::size_t k = 0; k < meshes.size(); ++k)
      for (std::size_t t = 0; t < meshes[k].triangles.size(); ++t) o << value[k] << "\n";
  });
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

DemRunSummary run_scenario(const Scenario& sc, const std::string& out_dir, const DemProgress& progress, const std::string& restart) {
  namespace fs = std::filesystem;
  fs::create_directories(out_dir);
  System sys = sc.build();
  DemRunSummary sum;
  // the breakage model's fragment templates join before the time-step check and the checkpoint
  std::optional<BreakageModel> breakage;
  if (sc.breakage) breakage.emplace(sc.breakage->build(sys, &sum.notes));
  try {
    const auto w = sys.set_time_step(sc.time_step, sc.max_speed);
    sum.warnings.insert(sum.warnings.end(), w.begin(), w.end());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + (sc.breakage ? " (with the breakage fragments: fewer 'max_seeds' or a smaller time step)" : ""));
  }
  if (!restart.empty()) {
    core::Hdf5Reader in(restart);
    sys.load_state(in, "/checkpoint");
    if (breakage) breakage->load_state(in, "/checkpoint/breakage");
  }
  const auto n_steps = static_cast<std::uint64_t>(std::llround(sc.duration / sc.time_step));
  const std::uint64_t first = sys.steps();
  const std::uint64_t last = first + n_steps;
  const std::uint64_t every = sc.output_interval > 0.0
                                  ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(sc.output_interval / sc.time_step)))
                                  : std::max<std::uint64_t>(1, n_steps);
  // series
  std::vector<double> t_s, kin, rot, pot, el, diss, work, cf_max, contacts;
  std::vector<std::vector<double>> wall_f(sys.wall_count()), wall_t(sys.wall_count()), wall_p(sys.wall_count());
  // results.h5 is open (under a temporary name) for the whole run: snapshots go to disk as they are
  // taken, so memory does not grow with the run's length; the file is renamed into place at the end
  // and removed if the run fails
  core::Hdf5Writer h5((fs::path(out_dir) / "results.h5").string());
  std::size_t snapshots = 0;
  std::vector<std::pair<double, std::vector<PsdResult>>> psd;
  std::vector<std::pair<double, std::string>> pvd;
  auto record = [&](bool snapshot) {
    const Energies e = sys.energies();
    t_s.push_back(sys.time());
    kin.push_back(e.kinetic);
    rot.push_back(e.rotational);
    pot.push_back(e.potential);
    el.push_back(e.elastic);
    diss.push_back(e.dissipated);
    work.push_back(e.wall_work);
    double m = 0.0;
    for (std::size_t i = 0; i < sys.size(); ++i) m = std::max(m, sys.compressive_force(i));
    cf_max.push_back(m);
    contacts.push_back(static_cast<double>(sys.contact_count()));
    for (std::size_t w = 0; w < sys.wall_count(); ++w) {
      const Wall& wall = sys.wall(static_cast<int>(w));
      wall_f[w].insert(wall_f[w].end(), {wall.force.x(), wall.force.y(), wall.force.z()});
      wall_t[w].insert(wall_t[w].end(), {wall.torque.x(), wall.torque.y(), wall.torque.z()});
      wall_p[w].push_back(wall.power);
    }
    if (!snapshot) return;
    write_snapshot(h5, snapshots++, take(sys));
    std::vector<PsdResult> ps;
    for (const auto& b : sc.psd_boxes) ps.push_back(measure_psd(sys, b));
    psd.emplace_back(sys.time(), ps);
    if (sc.vtk) {
      const std::size_t k = snapshots - 1;
      const std::string pf = fmt::format("particles_{:04d}.vtk", k), sf = fmt::format("shapes_{:04d}.vtk", k),
                        wf = fmt::format("walls_{:04d}.vtk", k);
      write_particles_vtk((fs::path(out_dir) / pf).string(), sys);
      std::vector<double> ids, widx;
      write_mesh_vtk((fs::path(out_dir) / sf).string(), particle_surfaces(sys, ids), ids, "id");
      write_mesh_vtk((fs::path(out_dir) / wf).string(), wall_surfaces(sys, widx), widx, "wall");
      pvd.emplace_back(sys.time(), pf);
      pvd.emplace_back(sys.time(), sf);
      pvd.emplace_back(sys.time(), wf);
    }
  };
  // continuous factories: their own stream (seed + 1) and mass balances, restored on restart
  std::mt19937 feed_rng(sc.seed + 1);
  std::vector<double> owed(sc.factories.size(), 0.0);
  sum.fed_mass.assign(sys.template_count(), 0.0);
  sum.outflow_mass.assign(sys.template_count(), 0.0);
  if (!restart.empty()) {
    core::Hdf5Reader in(restart);
    if (in.exists("/checkpoint/feed_rng")) {
      std::istringstream ss(in.strings("/checkpoint/feed_rng").at(0));
      ss >> feed_rng;
      owed = in.doubles("/checkpoint/feed_owed");
      owed.resize(sc.factories.size(), 0.0);
    }
  }
  const auto w0 = std::chrono::steady_clock::now();
  auto last_report = w0;
  record(true);
  for (std::uint64_t k = first; k < last; ++k) {
    const std::size_t before = sys.size();
    for (std::size_t f = 0; f < sc.factories.size(); ++f) sc.factories[f]->feed(sys, feed_rng, sc.time_step, owed[f]);
    for (std::size_t i = before; i < sys.size(); ++i)
      sum.fed_mass[static_cast<std::size_t>(sys.template_of(i))] += sys.particle_template(sys.template_of(i)).mass;
    sys.step();
    if (breakage) breakage->after_step(sys);
    if (sc.has_domain)
      for (std::size_t i = sys.size(); i-- > 0;) {
        const Vec3& x = sys.position(i);
        if ((x - sc.domain_lo).minCoeff() < 0.0 || (sc.domain_hi - x).minCoeff() < 0.0) {
          sum.outflow_mass[static_cast<std::size_t>(sys.template_of(i))] += sys.particle_template(sys.template_of(i)).mass;
          sys.remove_particle(sys.id(i));
        }
      }
    for (std::size_t i = 0; i < sys.size(); ++i) sum.max_compressive_force = std::max(sum.max_compressive_force, sys.compressive_force(i));
    const bool snap = (sys.steps() - first) % every == 0 || sys.steps() == last;
    if (snap || (sys.steps() - first) % std::max<std::uint64_t>(1, every / 10) == 0) record(snap);
    const auto now = std::chrono::steady_clock::now();
    if (progress && std::chrono::duration<double>(now - last_report).count() > 0.5) {
      last_report = now;
      progress(sys.time(), sc.duration + first * sc.time_step, sys.steps() - first, sys.size(), sys.contact_count());
    }
  }
  sum.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  sum.steps = n_steps;
  sum.particles = sys.size();
  sum.snapshots = snapshots;
  sum.energies = sys.energies();
  for (std::size_t b = 0; b < sc.psd_boxes.size(); ++b) sum.psd.emplace_back(sc.psd_boxes[b].name, psd.back().second[b]);
  // results.h5
  h5.group("/series");
  const std::uint64_t ns = t_s.size();
  h5.write("/series/time", t_s, {ns}, "s");
  h5.write("/series/kinetic_energy", kin, {ns}, "J");
  h5.write("/series/rotational_energy", rot, {ns}, "J");
  h5.write("/series/potential_energy", pot, {ns}, "J");
  h5.write("/series/elastic_energy", el, {ns}, "J");
  h5.write("/series/dissipated_energy", diss, {ns}, "J");
  h5.write("/series/wall_work", work, {ns}, "J");
  h5.write("/series/max_compressive_force", cf_max, {ns}, "N");
  h5.write("/series/contacts", contacts, {ns}, "");
  for (std::size_t w = 0; w < sys.wall_count(); ++w) {
    const std::string g = "/walls/" + sys.wall(static_cast<int>(w)).name;
    h5.group(g);
    h5.write(g + "/force", wall_f[w], {ns, 3}, "N (on the wall)");
    h5.write(g + "/torque", wall_t[w], {ns, 3}, "N m (about the motion's axis point)");
    h5.write(g + "/power", wall_p[w], {ns}, "W (delivered to the particles)");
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
    for (const auto& [time, r] : psd) {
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
  sys.save_state(h5, "/checkpoint");
  if (breakage) {
    breakage->save_state(h5, "/checkpoint/breakage");
    breakage->write_events(h5, "/breakage");
    sum.breakage_events = breakage->events().size();
    sum.breakages = breakage->breakages();
    for (const auto& e : breakage->events()) {
      sum.worst_mass_error = std::max(sum.worst_mass_error, e.mass_error);
      sum.worst_momentum_error = std::max({sum.worst_momentum_error, e.momentum_error, e.angular_momentum_error});
    }
  }
  {
    std::ostringstream ss;
    ss << feed_rng;
    h5.write_strings("/checkpoint/feed_rng", {ss.str()});
    h5.write("/checkpoint/feed_owed", owed, {owed.size()}, "kg");
    h5.group("/outflow");
    h5.write("/outflow/mass_by_template", sum.outflow_mass, {sum.outflow_mass.size()}, "kg (deleted outside the domain)");
    h5.write("/outflow/fed_by_template", sum.fed_mass, {sum.fed_mass.size()}, "kg (inserted after t = 0)");
  }
  h5.attribute("/", "scenario", sc.name);
  h5.commit();
  if (sc.vtk)
    core::write_file_atomically((fs::path(out_dir) / "run.pvd").string(), [&](std::ostream& o) {
      o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
      int part = 0;
      for (const auto& [t, f] : pvd)
        o << fmt::format("  <DataSet timestep=\"{:.9g}\" part=\"{}\" file=\"{}\"/>\n", t, part++ % 3, f);
      o << "</Collection>\n</VTKFile>\n";
    });
  return sum;
}

}  // namespace st::dem
