#include "dem/peer_drop.hpp"

#include <fmt/format.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

namespace st::dem {

System peer_drop_system(const PeerDropOptions& o) {
  MaterialTable m;
  const double nu = 0.3;
  const int part = m.add("particle", 1455.0, 1e8 / (2 * (1 + nu)), nu);
  const int steel = m.add("steel", 7850.0, 2.1e11 / (2 * (1 + nu)), nu);
  m.set_pair(part, part, 0.5, 0.5, 0.0);
  m.set_pair(part, steel, 0.5, 0.5, 0.0);
  const bool sphere = o.shape == "sphere";
  const std::string law = !o.model.empty() ? o.model : sphere ? "hertz_mindlin" : "hooke";
  System sys(m, make_contact_model(law, "exact", "none"));
  Shape s;
  if (sphere) {
    s.sphere_radius = 0.02;
  } else if (o.shape == "poly200" || o.shape == "uv18") {
    // the volume of the 40 mm sphere (as the peers scale their polyhedra)
    const TriMesh mesh = o.shape == "poly200" ? uv_sphere(0.04, 10, 11) : uv_sphere(0.04, 18, 18);
    const double scale = std::cbrt((M_PI / 6 * std::pow(0.04, 3)) / mass_properties(mesh).volume);
    TriMesh scaled = mesh;
    for (auto& v : scaled.vertices) v *= scale;
    s.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(scaled));
  } else {
    throw std::invalid_argument("shape: sphere, poly200 or uv18, not '" + o.shape + "'");
  }
  const int t = sys.add_template(ParticleTemplate::make("40_particle", part, s, 0.0, sys.materials()));
  sys.add_wall(System::plane("plate", steel, Vec3::Zero(), Vec3::UnitZ()));
  sys.set_time_step(5e-6);
  sys.set_threads(o.threads);
  sys.set_sort_interval(o.sort_interval);
  const int side = static_cast<int>(std::ceil(std::sqrt(o.particles / 10.0)));
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> jitter(-0.0005, 0.0005);
  std::normal_distribution<double> g(0.0, 1.0);
  const double pitch = 1.25 * 0.04;
  for (int k = 0; k < o.particles; ++k) {
    const int ix = k % side, iy = (k / side) % side, iz = k / (side * side);
    const Vec3 x(ix * pitch + jitter(rng), iy * pitch + jitter(rng), 0.02 + 0.002 + iz * pitch + jitter(rng));
    sys.add_particle(t, x, Vec3(0, 0, -o.initial_speed), sphere ? Quat::Identity() : Quat(g(rng), g(rng), g(rng), g(rng)).normalized());
  }
  return sys;
}

PeerDropResult run_peer_drop(const PeerDropOptions& o) {
  System sys = peer_drop_system(o);
  PeerDropResult r;
  const std::uint64_t every = std::max<std::uint64_t>(1, o.steps / 12);
  std::size_t samples = 0;
  double sum = 0.0;
  sys.set_timing(o.timing);
  constexpr std::uint64_t census_every = 100;  // (a pass over the contacts; only with `timing`, inside the timed loop)
  double census_samples = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t k = 1; k <= o.steps; ++k) {
    sys.step();
    r.contacts_max = std::max(r.contacts_max, sys.contact_count());
    if (k % every == 0) {
      sum += static_cast<double>(sys.contact_count());
      ++samples;
    }
    if (o.timing && k % census_every == 0) {
      const System::ContactCensus c = sys.census();
      r.listed_pairs_mean += static_cast<double>(c.listed_pairs);
      r.pair_contacts_mean += static_cast<double>(c.pair_contacts);
      r.wall_contacts_mean += static_cast<double>(c.wall_contacts);
      census_samples += 1.0;
    }
  }
  if (census_samples > 0.0) {
    r.listed_pairs_mean /= census_samples;
    r.pair_contacts_mean /= census_samples;
    r.wall_contacts_mean /= census_samples;
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.contacts_end = sys.contact_count();
  r.contacts_mean = samples ? sum / static_cast<double>(samples) : 0.0;
  r.particle_steps_per_second = static_cast<double>(o.particles) * static_cast<double>(o.steps) / r.wall_seconds;
  const auto& shape = sys.particle_template(0).shape;
  r.faces = shape.polyhedron ? shape.polyhedron->mesh().triangles.size() : 0;
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  r.peak_rss_mb = static_cast<double>(u.ru_maxrss) / 1024.0;
  const std::string what = shape.polyhedron ? fmt::format("polyhedra N={} faces={}", o.particles, r.faces)
                                            : fmt::format("spheres model={} N={}", o.model.empty() ? "hertz" : o.model, o.particles);
  r.line = fmt::format("sintertwin {} steps={} threads={} wall_s={:.3f} particle_steps_per_s={:.4g} contacts_end={} "
                       "contacts_mean={:.1f} contacts_max={} peak_rss_mb={:.0f}",
                       what, o.steps, o.threads, r.wall_seconds, r.particle_steps_per_second, r.contacts_end, r.contacts_mean,
                       r.contacts_max, r.peak_rss_mb);
  if (o.timing) {
    r.phases = sys.phase_times();
    r.table = phase_table(r.phases);
    // the narrow phases' cost per item and step: constant in N when the cost is linear in the contacts
    const double steps = static_cast<double>(o.steps);
    auto per = [&](double seconds, double items) { return items > 0.0 ? 1e9 * seconds / (items * steps) : 0.0; };
    r.table += fmt::format(
        "census (every {} steps): {:.1f} listed pairs, {:.1f} pair contacts, {:.1f} wall contacts; pair narrow phase {:.0f} ns "
        "per listed pair and step, {:.0f} ns per pair contact; wall narrow phase {:.0f} ns per wall contact\n",
        census_every, r.listed_pairs_mean, r.pair_contacts_mean, r.wall_contacts_mean, per(r.phases.pair_contacts, r.listed_pairs_mean),
        per(r.phases.pair_contacts, r.pair_contacts_mean), per(r.phases.wall_contacts, r.wall_contacts_mean));
    if (o.threads > 1) {
      // where the narrow phases' shares ended (a spatial sort makes them slabs of about equal count)
      std::string cuts;
      for (double f : sys.owner_fractions()) cuts += fmt::format("{}{:.3f}", cuts.empty() ? "" : " ", f);
      r.table += fmt::format("owner shares of the particles at the end (cuts as fractions of the index range): {}\n", cuts);
    }
  }
  return r;
}

std::string phase_table(const System::PhaseTimes& p) {
  struct Row {
    const char* name;
    double seconds;
    const char* threads;  // "yes": runs on the threads (above the parallel threshold), "no", or "partly"
  };
  const Row rows[] = {{"pair list (skin test, rebuilds)", p.pair_list, "partly"},
                      {"poses (who may touch, rotations)", p.poses, "partly"},
                      {"pair narrow phase + continuing laws", p.pair_contacts, "yes"},
                      {"open new pair contacts, overlap guard", p.open_pairs, "no"},
                      {"wall narrow phase + continuing laws", p.wall_contacts, "yes"},
                      {"open wall contacts", p.open_walls, "no"},
                      {"laws of new contacts", p.laws, "yes"},
                      {"loads reset and summed (by owner)", p.sums, "yes"},
                      {"erase ended contacts", p.end_contacts, "no"},
                      {"integration and wall motion", p.integration, "yes"},
                      {"guards (finite state counted when integrated)", p.guards, "partly"}};
  const double total = p.total();
  std::string out = fmt::format("{:<42} {:>10} {:>7}  {}\n", "phase", "seconds", "share", "on threads");
  double serial = 0.0;
  for (const Row& r : rows) {
    out += fmt::format("{:<42} {:>10.3f} {:>6.1f}%  {}\n", r.name, r.seconds, total > 0.0 ? 100.0 * r.seconds / total : 0.0,
                       r.threads);
    if (std::string(r.threads) == "no") serial += r.seconds;
  }
  out += fmt::format("{:<42} {:>10.3f} {:>6.1f}%\n", "total (share: the phases on one thread)", total, total > 0.0 ? 100.0 * serial / total : 0.0);
  return out;
}

}  // namespace st::dem
