// Speed of the DEM engine on the peers' drop scenario (../shared/peers: 40 mm particles, density
// 1455 kg/m3, E = 1e8 Pa, nu = 0.3, e = 0.5, mu = 0.5, simple cubic lattice of 10 layers at pitch 50 mm,
// 2 mm above an infinite steel plate, dt = 5e-6 s, 6000 steps: free fall and the first impact).
// Counter particle_steps_per_s as the peers report it; the free-fall run (no contacts) is the baseline
// of the same run. Compare ratios; machines are shared.
#include <benchmark/benchmark.h>

#include <cmath>
#include <optional>
#include <random>

#include "dem/breakage_setup.hpp"
#include "dem/peer_drop.hpp"
#include "dem/tessellation.hpp"

namespace {

using namespace st::dem;

System drop(int n, bool poly, const std::string& law, double speed = 0.0) {
  PeerDropOptions o;
  o.initial_speed = speed;
  o.particles = n;
  o.shape = poly ? "poly200" : "sphere";
  o.model = law;
  return peer_drop_system(o);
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
    System sys = drop(n, false, "hertz_mindlin");
    sys.set_gravity(Vec3::Zero());  // nothing moves, nothing touches: the fixed cost per particle-step
    state.ResumeTiming();
    sys.run(6000);
  }
  report(state, static_cast<std::size_t>(n), 6000);
}
BENCHMARK(BM_DemFreeFallBaseline)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);

/// The drop with contacts: spheres (Hertz-Mindlin) or 200-face polyhedra (Hooke).
void BM_DemDrop(benchmark::State& state, bool poly, const std::string& law) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    System sys = drop(n, poly, law);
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
BENCHMARK_CAPTURE(BM_DemDrop, SpheresHertz, false, std::string("hertz_mindlin"))->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_DemDrop, PolyhedraHooke, true, std::string("hooke"))->Arg(250)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);

/// The cost of breakage (issue 4): the drop of BM_DemDrop/PolyhedraHooke with the breakage model
/// off, replacing (fragments join the run) and label-only (particles keep their shape). Counted
/// particle-steps are the particles actually present at every step. The lattice starts at 10 m/s
/// downwards so that the layers break on the plate and on each other within the 6000 steps.
void BM_DropBreakage(benchmark::State& state, const std::string& mode) {
  for (auto _ : state) {
    state.PauseTiming();
    System sys = drop(static_cast<int>(state.range(0)), true, "hooke", 10.0);
    std::optional<BreakageModel> model;
    if (mode != "off") {
      std::vector<ParticleTemplate> templates{sys.particle_template(0)};
      const auto setup = BreakageSetup::from_node(
          st::core::load_yaml_string(std::string("{material: ") + SINTERTWIN_SOURCE_DIR + "/configs/materials/sinter_C.yaml, " +
                                         "classes: [40 mm, 25 mm, 16 mm, 10 mm, 6.3 mm], breakable: [{template: 40_particle}], " +
                                         "max_seeds: 4, force_velocity: {coefficient: 1673 N s/m, exponent: 0.495}, mode: " +
                                         (mode == "label" ? "label" : "replace") + "}",
                                     "<bench>"),
          "<bench>", templates);
      model.emplace(setup->build(sys));
    }
    state.ResumeTiming();
    double particle_steps = 0.0;
    for (int k = 0; k < 6000; ++k) {
      sys.step();
      if (model) model->after_step(sys);
      particle_steps += static_cast<double>(sys.size());
    }
    state.counters["particle_steps_per_s"] = benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
    state.counters["breakages"] = model ? static_cast<double>(model->breakages()) : 0.0;
    state.counters["particles_end"] = static_cast<double>(sys.size());
  }
}
BENCHMARK_CAPTURE(BM_DropBreakage, off, std::string("off"))->Arg(250)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_DropBreakage, replace, std::string("replace"))->Arg(250)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_DropBreakage, label, std::string("label"))->Arg(250)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

/// Cost of one breakage pattern: Voronoi tessellation of the thesis's 40 mm UV sphere (18 x 18) into
/// `s` fragments (what the pattern library pays once per pattern, never at breakage time).
void BM_TessellateUvSphere(benchmark::State& state) {
  const st::dem::TriMesh parent = st::dem::uv_sphere(0.040, 18, 18);
  std::uint32_t seed = 1;
  std::size_t fragments = 0;
  for (auto _ : state) {
    const auto f = st::dem::tessellate(parent, {static_cast<int>(state.range(0)), seed++, 0.1});
    fragments += f.size();
    benchmark::DoNotOptimize(f.data());
  }
  state.counters["fragments"] = benchmark::Counter(static_cast<double>(fragments), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TessellateUvSphere)->Arg(2)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);
