// Fuzzes what a worker does with a received Task sample: the codec's Decode
// (common/dds/messages/task.hpp). The input builds the sample (tests/fuzz/cases.cpp: 0..MAX_BATCH
// + 2 jobs and any number of gains, each with an exactly sized or a null buffer, any dimension,
// cost bounds of any bit pattern).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/cases.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dptune::fuzz::TaskCase(data, size);
  return 0;
}
