#pragma once
// The fuzz cases of the DDS decoders (common/dds/messages) and what consumes their output (the
// scheduler, the registry), as plain functions: the libFuzzer targets (*_fuzz.cpp) call them,
// and tests/fuzz/replay_test.cpp replays every kept input (corpus/, regressions/) through them
// in the ordinary unit-test build. Each returns nothing and aborts on a finding (so that
// libFuzzer records the input); ASan + UBSan catch the rest.

#include <cstddef>
#include <cstdint>

namespace dptune::fuzz {

/// A user config from the bytes: text-format parsing, then every validation rule of the episode,
/// the search space and the optimiser; a valid set-up must survive its own hash and gain checks.
void ConfigCase(const uint8_t* data, size_t size);
/// A received Result sample built from the bytes (every field raw or, to reach deeper checks,
/// the value a coordinator expects), decoded, and the decoded message given to a scheduler that
/// has issued tasks: the decoded message obeys the codec's rules, and the scheduler's counters
/// their invariants.
void ResultCase(const uint8_t* data, size_t size);
/// A received WorkerStatus sample, decoded and given to a registry.
void WorkerStatusCase(const uint8_t* data, size_t size);
/// A received Task sample, decoded as a worker does.
void TaskCase(const uint8_t* data, size_t size);
/// A checkpoint.textproto read back for a resume (CheckCheckpointFile): the first byte picks the
/// run's kind (single- or multi-objective set-up) and whether the rest is sealed first (to reach
/// the parser and the restore) or taken as the whole file (to test the seal). A refusal names
/// the file; an accepted checkpoint restores the swarm it describes.
void CheckpointCase(const uint8_t* data, size_t size);

}  // namespace dptune::fuzz
