// Fuzzes what a coordinator does with a received WorkerStatus sample: the codec's Decode
// (common/dds/messages/worker_status.hpp) and the registry's OnStatus (coordinator/dds). The
// input builds the sample (tests/fuzz/cases.cpp: an id possibly without NUL, any protocol, state
// and capacity, 0..MAX_READY_SESSIONS + 2 ready sessions with an exactly sized or a null buffer).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/cases.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dptune::fuzz::WorkerStatusCase(data, size);
  return 0;
}
