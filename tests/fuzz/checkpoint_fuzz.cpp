// Fuzzes the resume's checkpoint loader (coordinator/tuning_run.hpp, CheckCheckpointFile): the
// seal, the text-format parser, the checks and the swarm's restore (tests/fuzz/cases.cpp).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/cases.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dptune::fuzz::CheckpointCase(data, size);
  return 0;
}
