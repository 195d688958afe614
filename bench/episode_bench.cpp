// One closed-loop episode of the paper (1500 s, Eq. 24 gains, Dormand-Prince rtol 1e-6): the unit
// of work of every PSO evaluation.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "config/run_setup.hpp"
#include "worker/sim/episode.hpp"
#include "worker/sim/episode_batch.hpp"

namespace {

using dptune::sim::EpisodeSpec;
using dptune::sim::RunEpisode;

void BM_PaperEpisodeDormandPrince(benchmark::State& state) {
  const EpisodeSpec spec;  // paper defaults
  int64_t rhs = 0;
  for (auto _ : state) {
    const auto result = RunEpisode(spec);
    benchmark::DoNotOptimize(result.ise);
    rhs = result.rhs_evaluations;
  }
  state.counters["rhs_evaluations"] = static_cast<double>(rhs);
  state.counters["ns_per_rhs"] = benchmark::Counter(
      static_cast<double>(rhs) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PaperEpisodeDormandPrince)->Unit(benchmark::kMicrosecond);

void BM_PaperEpisodeTunedGains(benchmark::State& state) {
  EpisodeSpec spec;
  spec.controller.gains.kq = {10.0, 10.0, 10.0};
  for (auto _ : state) benchmark::DoNotOptimize(RunEpisode(spec).ise);
}
BENCHMARK(BM_PaperEpisodeTunedGains)->Unit(benchmark::kMicrosecond);

void BM_PaperEpisodeRk4(benchmark::State& state) {
  EpisodeSpec spec;
  spec.integrator.kind = dptune::sim::IntegratorKind::kRk4;
  spec.integrator.dt = 0.05;
  for (auto _ : state) benchmark::DoNotOptimize(RunEpisode(spec).ise);
}
BENCHMARK(BM_PaperEpisodeRk4)->Unit(benchmark::kMicrosecond);

void BM_PaperEpisodeWithTrajectory(benchmark::State& state) {
  const EpisodeSpec spec;
  dptune::sim::EpisodeOptions options;
  options.record_trajectory = true;
  for (auto _ : state) benchmark::DoNotOptimize(RunEpisode(spec, options).ise);
}
BENCHMARK(BM_PaperEpisodeWithTrajectory)->Unit(benchmark::kMillisecond);

// configs/sea-states.textproto's cases ("calm", "sea3", "sea4"): the episodes a robust tuning
// runs. "Direct" evaluates b(t) as the sum of its sines at every right-hand side (as before the
// disturbance tables), the others look it up in the table ToEpisodeSpec builds.
// Each case is taken at the paper's Dormand-Prince defaults (rtol 1e-6, atol 1e-9, I control),
// whatever integrator the config ships (it ships AtSea's, below), so that these cases measure
// what docs/benchmarks.md recorded under their names.
dptune::sim::EpisodeSpec SeaStatesCase(const std::string& name, bool direct) {
  const std::string path = std::string(DPTUNE_SOURCE_DIR) + "/configs/sea-states.textproto";
  auto scoring = dptune::LoadScoring(path);
  if (!scoring.ok()) std::abort();
  for (auto& s : scoring->scenarios) {
    if (s.name != name) continue;
    s.episode.integrator.kind = dptune::sim::IntegratorKind::kDormandPrince;
    s.episode.integrator.rtol = 1e-6;
    s.episode.integrator.atol = 1e-9;
    s.episode.integrator.step_control = dptune::sim::StepControl::kIntegral;
    if (direct) {
      for (auto& phase : s.episode.disturbance.phases) phase.sampled = nullptr;
    }
    return s.episode;
  }
  std::abort();
}

void RunCase(benchmark::State& state, const dptune::sim::EpisodeSpec& spec) {
  int64_t rhs = 0, steps = 0;
  for (auto _ : state) {
    const auto result = RunEpisode(spec);
    benchmark::DoNotOptimize(result.ise);
    rhs = result.rhs_evaluations;
    steps = result.steps;
  }
  state.counters["rhs_evaluations"] = static_cast<double>(rhs);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["ns_per_rhs"] = benchmark::Counter(
      static_cast<double>(rhs) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_SeaStatesCalm(benchmark::State& state) { RunCase(state, SeaStatesCase("calm", false)); }
BENCHMARK(BM_SeaStatesCalm)->Unit(benchmark::kMicrosecond);
void BM_SeaStatesSea3(benchmark::State& state) { RunCase(state, SeaStatesCase("sea3", false)); }
BENCHMARK(BM_SeaStatesSea3)->Unit(benchmark::kMicrosecond);
void BM_SeaStatesSea4(benchmark::State& state) { RunCase(state, SeaStatesCase("sea4", false)); }
BENCHMARK(BM_SeaStatesSea4)->Unit(benchmark::kMicrosecond);
// PI step control (integrator { step_control: PI_CONTROL }, docs/sea-states.md, "Step control"):
// the paper's episode and the sea4 case with it, at the same tolerances.
dptune::sim::EpisodeSpec WithPiControl(dptune::sim::EpisodeSpec spec) {
  spec.integrator.step_control = dptune::sim::StepControl::kProportionalIntegral;
  return spec;
}
void BM_PaperEpisodePiControl(benchmark::State& state) {
  RunCase(state, WithPiControl(dptune::sim::EpisodeSpec{}));  // the paper's defaults but one
}
BENCHMARK(BM_PaperEpisodePiControl)->Unit(benchmark::kMicrosecond);
void BM_SeaStatesSea4PiControl(benchmark::State& state) {
  RunCase(state, WithPiControl(SeaStatesCase("sea4", false)));
}
BENCHMARK(BM_SeaStatesSea4PiControl)->Unit(benchmark::kMicrosecond);
void BM_SeaStatesSea4Direct(benchmark::State& state) {
  RunCase(state, SeaStatesCase("sea4", true));
}
BENCHMARK(BM_SeaStatesSea4Direct)->Unit(benchmark::kMicrosecond);

// Building the sea4 case's table (once per scenario and process).
void BM_SeaStatesSea4TableBuild(benchmark::State& state) {
  const dptune::sim::EpisodeSpec spec = SeaStatesCase("sea4", true);
  for (auto _ : state) {
    dptune::sim::Disturbance d = spec.disturbance;
    d.Sample(spec.scenario.t_final_s);
    benchmark::DoNotOptimize(d.phases[0].sampled.get());
  }
}
BENCHMARK(BM_SeaStatesSea4TableBuild)->Unit(benchmark::kMillisecond);

// Episodes in lanes (worker/sim/episode_batch.hpp): a batch of 16 episodes per iteration, as a
// worker runs a Task's jobs; the time is per episode (the batch's / 16). "Swarm": the paper's
// episode at 16 K_q drawn over the paper's search box [0.001, 10]^3 (fixed seed), so the lanes'
// step sizes differ as a PSO generation's do; "Same": 16 copies of the paper's episode.
// Argument: the lane width (1 = one episode at a time through the same code).
void RunBatch(benchmark::State& state, const std::vector<dptune::sim::EpisodeSpec>& specs) {
  std::vector<dptune::sim::EpisodeJob> jobs;
  for (const auto& spec : specs) jobs.push_back({&spec, {}});
  const int width = static_cast<int>(state.range(0));
  int64_t rhs = 0;
  for (auto _ : state) {
    const auto results = dptune::sim::internal::RunEpisodesInLanes(jobs, width);
    benchmark::DoNotOptimize(results.back().ise);
    rhs = 0;
    for (const auto& r : results) rhs += r.rhs_evaluations;
  }
  state.counters["rhs_per_episode"] = static_cast<double>(rhs) / static_cast<double>(jobs.size());
  state.counters["episodes_per_s"] = benchmark::Counter(
      static_cast<double>(jobs.size()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["us_per_episode"] = benchmark::Counter(
      static_cast<double>(jobs.size()) * static_cast<double>(state.iterations()) * 1e-6,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
std::vector<dptune::sim::EpisodeSpec> SwarmOfPaperEpisodes() {
  std::vector<dptune::sim::EpisodeSpec> specs(16);
  uint64_t state = 20261222;
  auto uniform = [&] {  // splitmix64: the same draws on every machine
    state += 0x9e3779b97f4a7c15ull;
    uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  for (auto& spec : specs) {
    for (int i = 0; i < 3; ++i) spec.controller.gains.kq[i] = 0.001 + (10.0 - 0.001) * uniform();
  }
  return specs;
}
void BM_PaperSwarmInLanes(benchmark::State& state) { RunBatch(state, SwarmOfPaperEpisodes()); }
BENCHMARK(BM_PaperSwarmInLanes)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);
void BM_PaperSameInLanes(benchmark::State& state) {
  RunBatch(state, std::vector<dptune::sim::EpisodeSpec>(16));
}
BENCHMARK(BM_PaperSameInLanes)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);
void BM_SeaStatesSea4InLanes(benchmark::State& state) {
  RunBatch(state, std::vector<dptune::sim::EpisodeSpec>(16, SeaStatesCase("sea4", false)));
}
BENCHMARK(BM_SeaStatesSea4InLanes)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);
void BM_SeaStatesCalmInLanes(benchmark::State& state) {
  RunBatch(state, std::vector<dptune::sim::EpisodeSpec>(16, SeaStatesCase("calm", false)));
}
BENCHMARK(BM_SeaStatesCalmInLanes)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

// DOP853 (integrator { kind: DOP853 }, docs/sea-states.md, "DOP853"). "AtSea": the setting
// given there for sea states, DOP853 with PI control at atol 1e-7 (as accurate as
// Dormand-Prince's defaults, tests/worker/sim/episode_batch_test.cpp), on every case of the
// config, calm included; "Dop853": DOP853 at the paper's own tolerances.
dptune::sim::EpisodeSpec AtSea(dptune::sim::EpisodeSpec spec) {
  spec.integrator.kind = dptune::sim::IntegratorKind::kDop853;
  spec.integrator.atol = 1e-7;
  spec.integrator.step_control = dptune::sim::StepControl::kProportionalIntegral;
  return spec;
}
void RunCaseAtSeaInLanes(benchmark::State& state, const std::string& name) {
  RunBatch(state, std::vector<dptune::sim::EpisodeSpec>(16, AtSea(SeaStatesCase(name, false))));
}
void BM_SeaStatesCalmAtSeaInLanes(benchmark::State& state) { RunCaseAtSeaInLanes(state, "calm"); }
BENCHMARK(BM_SeaStatesCalmAtSeaInLanes)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
void BM_SeaStatesSea3AtSeaInLanes(benchmark::State& state) { RunCaseAtSeaInLanes(state, "sea3"); }
BENCHMARK(BM_SeaStatesSea3AtSeaInLanes)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
void BM_SeaStatesSea4AtSeaInLanes(benchmark::State& state) { RunCaseAtSeaInLanes(state, "sea4"); }
BENCHMARK(BM_SeaStatesSea4AtSeaInLanes)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
void BM_PaperSwarmDop853InLanes(benchmark::State& state) {
  std::vector<dptune::sim::EpisodeSpec> specs = SwarmOfPaperEpisodes();
  for (auto& spec : specs) spec.integrator.kind = dptune::sim::IntegratorKind::kDop853;
  RunBatch(state, specs);
}
BENCHMARK(BM_PaperSwarmDop853InLanes)->Arg(4)->Unit(benchmark::kMillisecond);
// One at a time, with its counters: from the table and evaluated directly (the same steps: the
// table's spline, whose second derivative jumps at its nodes, does not cost DOP853 steps).
void BM_SeaStatesSea4AtSea(benchmark::State& state) {
  RunCase(state, AtSea(SeaStatesCase("sea4", false)));
}
BENCHMARK(BM_SeaStatesSea4AtSea)->Unit(benchmark::kMicrosecond);
void BM_SeaStatesSea4AtSeaDirect(benchmark::State& state) {
  RunCase(state, AtSea(SeaStatesCase("sea4", true)));
}
BENCHMARK(BM_SeaStatesSea4AtSeaDirect)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
