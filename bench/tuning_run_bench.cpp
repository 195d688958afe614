// A whole tuning run of the paper's problem in one process (2 threads by default, the machine's
// two cores), without the final metrics/trajectory files: the figure issue 3 asks for.
#include <filesystem>

#include <benchmark/benchmark.h>

#include "coordinator/local_evaluator.hpp"
#include "coordinator/tuning_run.hpp"

namespace {

void BM_PaperTuningRunInProcess(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const bool cache = state.range(1) != 0;
  auto setup = dptune::LoadRunSetup("", 1);  // the paper's config, seed 1
  if (!setup.ok()) {
    state.SkipWithError(setup.status().message().c_str());
    return;
  }
  setup->cache = cache;
  const auto dir = std::filesystem::temp_directory_path() / "dptune-bench-run";
  dptune::TuningResult last;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    dptune::LocalEvaluator local(setup->episode, setup->names, threads);
    dptune::TuningRunOptions options;
    options.run_id = "bench";
    options.output_dir = dir.string();
    options.final_metrics = false;
    auto result = dptune::RunTuning(*setup, local, options, nullptr);
    if (!result.ok()) {
      state.SkipWithError(result.status().message().c_str());
      return;
    }
    last = *result;
  }
  state.counters["iterations"] = last.iterations;
  state.counters["evaluations"] = static_cast<double>(last.evaluations);
  state.counters["cache_hits"] = static_cast<double>(last.cache_hits);
  state.counters["episodes"] = static_cast<double>(last.evaluations - last.cache_hits);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_PaperTuningRunInProcess)
    ->ArgsProduct({{1, 2}, {1, 0}})
    ->ArgNames({"threads", "cache"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
