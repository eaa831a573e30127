// Speed of the flowsheet solver: the default steady-state forecast and a one-week dynamic run.
// Run: make bench   (or build/bench/sintertwin_bench). Compare ratios within one run; machines are shared.
#include <benchmark/benchmark.h>

#include "plant/dynamic.hpp"
#include "plant/forecast.hpp"

namespace {
const std::string kDefault = std::string(SINTERTWIN_SOURCE_DIR) + "/configs/plant/default.yaml";
const std::string kWeek = std::string(SINTERTWIN_SOURCE_DIR) + "/configs/plant/bunker_week.yaml";

/// Baseline: reading and building the flowsheet (YAML, materials, graph), no solving.
void BM_LoadDefault(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(st::plant::Flowsheet::load(kDefault));
}
BENCHMARK(BM_LoadDefault)->Unit(benchmark::kMillisecond);

/// The default steady-state forecast, load included (what `sintertwin run` does before writing files).
void BM_SteadyDefault(benchmark::State& state) {
  for (auto _ : state) {
    st::plant::Flowsheet fs = st::plant::Flowsheet::load(kDefault);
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
}  // namespace

BENCHMARK_MAIN();
