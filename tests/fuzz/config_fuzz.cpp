// Fuzzes the edge that reads user configs (tests/fuzz/cases.cpp ConfigCase): text-format parsing,
// then every validation rule of the episode, the search space and the optimiser. Any input must
// give a config or a Status, never a crash, a hang or undefined behaviour (ASan + UBSan).
#include <cstddef>
#include <cstdint>

#include <google/protobuf/stubs/logging.h>

#include "tests/fuzz/cases.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // protobuf logs every string field with invalid UTF-8 it serialises: thousands of lines a
  // second here, none of them a finding.
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dptune::fuzz::ConfigCase(data, size);
  return 0;
}
