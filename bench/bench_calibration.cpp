// Speed of the material calibration (issue 5): fitting a series of 10,000 shots must take under a
// second. Baseline in the same run: the evaluation alone (validity, levels, PSDs), without the fits.
#include <benchmark/benchmark.h>

#include "calibration/calibrate.hpp"
#include "calibration/generator.hpp"
#include "core/config.hpp"

namespace {

const std::string kMaterial = std::string(SINTERTWIN_SOURCE_DIR) + "/configs/materials/sinter_A.yaml";

/// 3 fractions x 12 levels x about 280 shots = 10,000 shots (1D sorter, 3 % with a lost fragment).
const st::calibration::ImpactSeries& series_10k() {
  static const st::calibration::ImpactSeries s = [] {
    const std::string y =
        "name: bench\nseed: 1\nmaterial: " + kMaterial +
        "\nsorting: 1d\nshots_per_level: 270\nfractions:\n"
        "  - {fraction: 10-16 mm, mean_mass: 2.9 g, velocities: [4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26]}\n"
        "  - {fraction: 16-25 mm, mean_mass: 10.4 g, velocities: [4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26]}\n"
        "  - {fraction: 25-40 mm, mean_mass: 36.4 g, velocities: [4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26]}\n";
    const auto spec = st::calibration::GeneratorSpec::from_node(st::core::load_yaml_string(y, "bench.yaml"));
    return st::calibration::generate_impact_tests(spec, st::pbm::Material::load(kMaterial)).series;
  }();
  return s;
}

void BM_EvaluateOnly10k(benchmark::State& state) {
  const auto& s = series_10k();
  const auto boxes = st::calibration::SorterBoxes::standard();
  st::calibration::EvaluationOptions o;
  o.to_sieve = true;
  const auto conv = st::calibration::SorterConversion::table_6_6(boxes);
  for (auto _ : state) benchmark::DoNotOptimize(st::calibration::evaluate(s, boxes, o, conv));
  state.counters["shots"] = static_cast<double>(s.shots.size());
}
BENCHMARK(BM_EvaluateOnly10k)->Unit(benchmark::kMillisecond);

void BM_FitMaterial10k(benchmark::State& state) {
  const auto& s = series_10k();
  const auto boxes = st::calibration::SorterBoxes::standard();
  st::calibration::CalibrationOptions o;
  o.evaluation.to_sieve = true;
  const auto conv = st::calibration::SorterConversion::table_6_6(boxes);
  const auto base = st::pbm::Material::load(kMaterial);
  for (auto _ : state) benchmark::DoNotOptimize(st::calibration::calibrate(s, boxes, o, conv, base));
  state.counters["shots"] = static_cast<double>(s.shots.size());
}
BENCHMARK(BM_FitMaterial10k)->Unit(benchmark::kMillisecond);

}  // namespace
