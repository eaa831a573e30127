// Speed of the flowsheet solver: the default steady-state forecast and a one-week dynamic run.
// Run: make bench   (or build/bench/sintertwin_bench). Compare ratios within one run; machines are shared.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include "plant/dynamic.hpp"
#include "plant/forecast.hpp"

namespace {
const std::string kDefault = std::string(SINTERTWIN_SOURCE_DIR) + "/configs/plant/default.yaml";
const std::string kWeek = std::string(SINTERTWIN_SOURCE_DIR) + "/configs/plant/bunker_week.yaml";

/// Baseline: reading and building the flowsheet (YAML, materials, graph), no solving.
void BM_LoadDefault(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(st::plant::Flowsheet::load(kDefault, {"transfer_matrix=analytic"}));
}
BENCHMARK(BM_LoadDefault)->Unit(benchmark::kMillisecond);

/// The default steady-state forecast, load included (what `sintertwin run` does before writing files).
void BM_SteadyDefault(benchmark::State& state) {
  for (auto _ : state) {
    st::plant::Flowsheet fs = st::plant::Flowsheet::load(kDefault, {"transfer_matrix=analytic"});
    const auto s = fs.solve_steady();
    benchmark::DoNotOptimize(st::plant::make_forecast(fs, s));
  }
}
BENCHMARK(BM_SteadyDefault)->Unit(benchmark::kMillisecond);

/// One simulated week of the bunker flowsheet with feed and demand schedules (bunker events included).
void BM_DynamicWeek(benchmark::State& state) {
  long steps = 0;
  for (auto _ : state) {
    st::plant::Flowsheet fs = st::plant::Flowsheet::load(kWeek);
    const auto r = st::plant::run_dynamic(fs, 7 * 24 * 3600.0);
    steps = r.steps;
    benchmark::DoNotOptimize(r.time.size());
  }
  state.counters["cvode_steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_DynamicWeek)->Unit(benchmark::kSecond)->Iterations(1);

/// A high-recycle plant: 98 % of a belt's flow back to the drop before it (a loop that breaks and degrades,
/// so every class depends on the coarser ones), solved to the default tolerance by each tear-stream method.
std::string high_recycle_file(const std::string& method) {
  const auto path = std::filesystem::temp_directory_path() / ("sintertwin_bench_recycle_" + method + ".yaml");
  std::ofstream(path) << "name: high recycle\nmaterials: {sinter_A: " << SINTERTWIN_SOURCE_DIR << "/configs/materials/sinter_A.yaml}\n"
                      << "steady: {max_iterations: 100000, method: " << method << "}\nunits:\n"
                      << "  - {name: src, type: sinter_plant, mass_flow: 300 t/h, psd: {100 mm: 9.393 %, 50 mm: 6.404 %, 40 mm: 17.033 %,"
                         " 25 mm: 14.925 %, 16 mm: 17.560 %, 10 mm: 22.043 %, 6.3 mm: 12.642 %}}\n"
                         "  - {name: mix, type: mixer, feed: [src, split.back]}\n"
                         "  - {name: drop, type: transfer, feed: mix, device: free_drop, drop_height: 2 m}\n"
                         "  - {name: belt, type: belt, feed: drop, length: 100 m}\n"
                         "  - {name: split, type: splitter, feed: belt, outlets: [on, back], fractions: [0.02, 0.98]}\n"
                         "  - {name: scr, type: screen, feed: split.on, aperture: 6.3 mm}\n"
                         "  - {name: bf, type: blast_furnace, feed: scr.oversize, aperture: 6.3 mm}\n"
                         "  - {name: rf, type: return_fines, feed: [scr.undersize, bf.undersize]}\n";
  return path.string();
}
void BM_HighRecycle(benchmark::State& state, const std::string& method) {
  const std::string file = high_recycle_file(method);
  int sweeps = 0;
  for (auto _ : state) {
    st::plant::Flowsheet fs = st::plant::Flowsheet::load(file);
    const auto s = fs.solve_steady();
    sweeps = s.iterations;
    benchmark::DoNotOptimize(s.residual);
  }
  state.counters["sweeps"] = sweeps;
}
BENCHMARK_CAPTURE(BM_HighRecycle, substitution, std::string("substitution"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HighRecycle, wegstein, std::string("wegstein"))->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
