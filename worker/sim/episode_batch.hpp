#pragma once
/// Many episodes at once: the adaptive (Dormand-Prince, DOP853) episodes of a batch run
/// EpisodeLanes() at a time in SIMD lanes, those of one state layout and method together. One
/// vector operation advances every lane's trial step; each lane keeps its own step sizes,
/// rejections, phases, bound and end, so each result is the bits RunEpisode gives for it alone,
/// whatever else is in the batch
/// (docs/benchmarks.md, "Episodes in lanes").

#include <span>
#include <vector>

#include "worker/sim/episode.hpp"

namespace dptune::sim {

/// Episodes in flight at once in RunEpisodes: 4 where the CPU has AVX2 (one 256-bit register),
/// else 2 (one SSE2 register, x86-64's baseline): the fastest widths measured
/// (docs/benchmarks.md, "Episodes in lanes").
int EpisodeLanes();

struct EpisodeJob {
  const EpisodeSpec* spec = nullptr;  ///< not null; outlives the call
  EpisodeOptions options;
};

/// Whether RunEpisodes takes such an episode into lanes: Dormand-Prince or DOP853, and no
/// trajectory. The others (RK4, recorded) run one by one (RunEpisode), with the same results
/// either way.
bool RunsInLanes(const EpisodeSpec& spec, const EpisodeOptions& options);

/// results[i] == RunEpisode(*jobs[i].spec, jobs[i].options), bit for bit.
std::vector<EpisodeResult> RunEpisodes(std::span<const EpisodeJob> jobs);

namespace internal {

/// A Dormand-Prince or DOP853 episode (with its trajectory when options ask): the one-lane form
/// of RunEpisodes' arithmetic, what RunEpisode runs.
EpisodeResult RunAdaptive(const EpisodeSpec& spec, const EpisodeOptions& options);
/// RunEpisodes' lanes at another width (1, 2, 4 or 8), for tests and benchmarks; the same bits.
/// Width 4 takes the AVX2 form where the CPU has it and allow_avx2, the baseline one elsewhere.
std::vector<EpisodeResult> RunEpisodesInLanes(std::span<const EpisodeJob> jobs, int width,
                                              bool allow_avx2 = true);
/// Whether this CPU runs width 4 in its AVX2 form.
bool HasAvx2Lanes();
}  // namespace internal

}  // namespace dptune::sim
