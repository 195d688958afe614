// Fuzzes what a coordinator does with a received Result sample: the codec's Decode
// (common/dds/messages/result.hpp) and the scheduler's OnResult (coordinator/dds). The input
// builds the sample (tests/fuzz/cases.cpp: every field, strings possibly without NUL, any status
// value, 0..MAX_BATCH + 2 entries with an exactly sized or a null buffer) and the scheduler's
// issued tasks. Any input must be decoded or refused with a reason, without a crash or undefined
// behaviour (the build adds ASan + UBSan), and the counters must keep their invariants.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/cases.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dptune::fuzz::ResultCase(data, size);
  return 0;
}
