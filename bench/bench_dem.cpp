// Speed of the DEM engine on the peers' drop scenario (../shared/peers: 40 mm particles, density
// 1455 kg/m3, E = 1e8 Pa, nu = 0.3, e = 0.5, mu = 0.5, simple cubic lattice of 10 layers at pitch 50 mm,
// 2 mm above an infinite steel plate, dt = 5e-6 s, 6000 steps: free fall and the first impact).
// Counter particle_steps_per_s as the peers report it; the free-fall run (no contacts) is the baseline
// of the same run. Compare ratios; machines are shared.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "dem/system.hpp"

namespace {

using namespace st::dem;

System drop(int n, bool poly, const std::string& law, double pitch_factor = 1.25) {
  MaterialTable m;
  const int part = m.add("particle", 1455.0, 1e8 / (2 * 1.3), 0.3);
  const int steel = m.add("steel", 7850.0, 2.1e11 / (2 * 1.3), 0.3);
  m.set_pair(part, part, 0.5, 0.5, 0.0);
  m.set_pair(part, steel, 0.5, 0.5, 0.0);
  System sys(m, make_contact_model(law, "exact", "none"));
  Shape s;
  if (poly) {
    // 200 triangular faces, the volume of the 40 mm sphere
    const TriMesh mesh = uv_sphere(0.04, 10, 11);
    const double scale = std::cbrt((M_PI / 6 * std::pow(0.04, 3)) / mass_properties(mesh).volume);
    TriMesh scaled = mesh;
    for (auto& v : scaled.vertices) v *= scale;
    s.polyhedron = std::make_shared<ConvexPolyhedron>(ConvexPolyhedron::from_mesh(scaled));
  } else {
    s.sphere_radius = 0.02;
  }
  const int t = sys.add_template(ParticleTemplate::make("40_particle", part, s, 0.0, sys.materials()));
  sys.add_wall(System::plane("plate", steel, Vec3::Zero(), Vec3::UnitZ()));
  sys.set_time_step(5e-6);
  const int side = static_cast<int>(std::ceil(std::sqrt(n / 10.0)));
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> jitter(-0.0005, 0.0005);
  std::normal_distribution<double> g(0.0, 1.0);
  const double pitch = pitch_factor * 0.04;
  for (int k = 0; k < n; ++k) {
    const int ix = k % side, iy = (k / side) % side, iz = k / (side * side);
    const Vec3 x(ix * pitch + jitter(rng), iy * pitch + jitter(rng), 0.02 + s.bounding_radius() - 0.02 + 0.002 + iz * pitch + jitter(rng));
    sys.add_particle(t, x, Vec3::Zero(), Quat(g(rng), g(rng), g(rng), g(rng)).normalized());
  }
  return sys;
}

void report(benchmark::State& state, std::size_t n, std::uint64_t steps) {
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(steps) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_DemFreeFallBaseline(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    System sys = drop(n, false, "hertz_mindlin", 3.0);  // spaced so that nothing touches
    sys.set_gravity(Vec3::Zero());
    state.ResumeTiming();
    sys.run(6000);
  }
  report(state, static_cast<std::size_t>(n), 6000);
}
BENCHMARK(BM_DemFreeFallBaseline)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);

void BM_DemDropSpheresHertz(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    System sys = drop(n, false, "hertz_mindlin");
    state.ResumeTiming();
    std::size_t most = 0;
    for (int k = 0; k < 6000; ++k) {
      sys.step();
      most = std::max(most, sys.contact_count());
    }
    state.counters["contacts_max"] = static_cast<double>(most);
  }
  report(state, static_cast<std::size_t>(n), 6000);
}
BENCHMARK(BM_DemDropSpheresHertz)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);

void BM_DemDropPolyhedraHooke(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    System sys = drop(n, true, "hooke");
    state.ResumeTiming();
    std::size_t most = 0;
    for (int k = 0; k < 6000; ++k) {
      sys.step();
      most = std::max(most, sys.contact_count());
    }
    state.counters["contacts_max"] = static_cast<double>(most);
  }
  report(state, static_cast<std::size_t>(n), 6000);
}
BENCHMARK(BM_DemDropPolyhedraHooke)->Arg(250)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
