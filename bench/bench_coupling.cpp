// Cost of a DEM breakage matrix of a transfer point (the coupling): a 3 m free drop onto steel and a chute
// (0.8 m onto the baffle, 3 m in all) fed sinter A of the default plant's coarse classes; arguments: the
// particle count and the replicates (which run side by side, one per core), the stop rule; time step, pattern library and
// force calibration included (the work directory is fresh per run). The case: the chute with 3000
// particles in 4 replicates on 2 cores. Counters: breakable particles per second of wall time and the
// particle-steps per second inside the runs. Run: build/bench/sintertwin_bench --benchmark_filter=DemMatrix
#include <benchmark/benchmark.h>

#include <filesystem>

#include "coupling/dem_source.hpp"

namespace {
using namespace st;

void BM_DemMatrix(benchmark::State& state, const std::string& device, const std::string& device_yaml) {
  const pbm::SizeClasses classes = pbm::SizeClasses::standard();
  const pbm::Material material = pbm::Material::load(std::string(SINTERTWIN_SOURCE_DIR) + "/configs/materials/sinter_A.yaml");
  plant::TransferSpec x;
  x.node = "bench";
  x.flowsheet = (std::filesystem::temp_directory_path() / "sintertwin_bench_flowsheet.yaml").string();
  x.unit_node = core::load_yaml_string("{}", x.flowsheet);
  x.device = device;
  x.device_params = core::read_params(core::load_yaml_string(device_yaml, x.flowsheet), plant::transfer_devices().find(device)->schema,
                                      {"model"});
  x.geometry.drop_height = 3.0;
  x.geometry.feed_speed = 1.6;
  x.geometry.receiving_speed = 2.0;
  x.geometry.surface = device == "free_drop" ? "steel" : "conveyor_belt";
  x.classes = &classes;
  x.material = &material;
  x.material_file = material.file();
  x.inflow_psd = Eigen::VectorXd(7);
  x.inflow_psd << 0.09393, 0.06404, 0.17033, 0.14925, 0.17560, 0.22043, 0.12642;
  x.mass_flow = 300.0 / 3.6;
  coupling::DemOptions o;
  o.particles = static_cast<int>(state.range(0));
  o.replicates = static_cast<int>(state.range(1));
  o.parameters = std::string(SINTERTWIN_SOURCE_DIR) + "/configs/dem/thesis_ch11.yaml";
  o.bulk_material = "sinter_B";
  o.precision = static_cast<double>(state.range(2)) / 100.0;  // 0: a fixed count (one round)
  o.max_particles = static_cast<int>(state.range(3));
  double particles = 0.0, steps = 0.0, wall = 0.0, rounds = 0.0;
  for (auto _ : state) {
    const auto dir = std::filesystem::temp_directory_path() / "sintertwin_bench_dem_matrix";
    std::filesystem::remove_all(dir);
    const coupling::DemMatrix m = coupling::build_dem_matrix(x, o, dir.string());
    particles = static_cast<double>(m.report.particles);
    steps = m.report.particle_steps;
    wall = m.report.wall_seconds - m.report.setup_seconds;
    rounds = m.report.rounds;
    benchmark::DoNotOptimize(m.matrix.matrix().sum());
  }
  state.counters["particles"] = particles;
  state.counters["particle_steps_per_s"] = wall > 0.0 ? steps / wall : 0.0;
  state.counters["rounds"] = rounds;
  state.counters["run_s_per_1000_particles"] = particles > 0.0 ? 1000.0 * wall / particles : 0.0;
}
// arguments: particles of a round, replicates per round, the stop rule's precision in % (0: one round),
// max_particles. The cost of the stop rule against a fixed count: the 1 % target (unreachable) runs the cap's
// rounds (2 rounds of 2 replicates of 328 particles: the floor counts round 300 up), to compare with the
// one-round run of the same scenarios (1200 asked in 4 replicates, 1312 fed: the same seeds and counts, the same
// matrix): the difference is the wait at the end of each round
BENCHMARK_CAPTURE(BM_DemMatrix, free_drop, std::string("free_drop"), std::string("{}"))
    ->Args({300, 1, 0, 300})
    ->Args({3000, 4, 0, 3000})
    ->Args({600, 2, 1, 1800})
    ->Args({1200, 4, 0, 1200})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_DemMatrix, chute_baffle, std::string("chute_baffle"), std::string("{model: chute_baffle, baffle_drop: 0.8 m}"))
    ->Args({300, 1, 0, 300})
    ->Args({3000, 4, 0, 3000})
    ->Args({600, 2, 1, 1800})
    ->Args({1200, 4, 0, 1200})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
}  // namespace
