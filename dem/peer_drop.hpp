#pragma once
/// The drop scenario of ../shared/peers (Yade polyhedra, LIGGGHTS spheres) for side-by-side timing:
/// N particles of 40 mm (spheres, or polyhedra of the same volume), density 1455 kg/m3, E = 1e8 Pa,
/// nu = 0.3, e = 0.5, mu = 0.5, on a simple cubic lattice of 10 layers (nx = ny = ceil(sqrt(N/10)),
/// filled row by row from the bottom) at pitch 50 mm, the lowest layer 2 mm above an infinite steel
/// plane z = 0, seeded +-0.5 mm jitter, dt = 5e-6 s. Window A: 6000 steps (free fall and the first
/// impact); window B: 20000 steps (layers landing on each other); window C: 300000 steps (1.5 s: the
/// lattice ends as a settled pile, about 1100 contacts at N = 1000).
#include <cstdint>
#include <string>

#include "dem/system.hpp"

namespace st::dem {

struct PeerDropOptions {
  int particles = 1000;
  std::uint64_t steps = 6000;
  std::string shape = "poly200";  ///< sphere, poly200 (the peers' 200-face polyhedron) or uv18 (the thesis's mesh)
  std::string model = "";          ///< hooke or hertz_mindlin; default hertz for spheres, hooke for polyhedra
  int threads = 1;
  std::uint64_t sort_interval = 1000;  ///< steps between spatial sorts (System::set_sort_interval; 0: never) [-]
  double initial_speed = 0.0;     ///< downward speed of every particle at the start (the breakage benchmark) [m/s]
  bool timing = false;            ///< time the phases of the steps (PeerDropResult::phases, table)
};

struct PeerDropResult {
  double wall_seconds = 0.0;
  double particle_steps_per_second = 0.0;
  std::size_t contacts_end = 0, contacts_max = 0;
  double contacts_mean = 0.0;  ///< sampled every steps/12 steps, as the peers do
  std::size_t faces = 0;
  double peak_rss_mb = 0.0;
  std::string line;            ///< the peers' summary line
  System::PhaseTimes phases;   ///< with `timing`: the steps' time by phase
  std::string table;           ///< with `timing`: the phases as a table (seconds, share, one thread or many)
  /// With `timing`: the census (System::census) averaged over samples every 100 steps [-].
  double listed_pairs_mean = 0.0, pair_contacts_mean = 0.0, wall_contacts_mean = 0.0;
};

/// The phases as a table: seconds, share of the steps' time, and whether a phase runs on the threads.
std::string phase_table(const System::PhaseTimes& p);

System peer_drop_system(const PeerDropOptions& o);
PeerDropResult run_peer_drop(const PeerDropOptions& o);

}  // namespace st::dem
