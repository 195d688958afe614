// Fuzzes the edge that reads user configs: text-format parsing, then every validation rule of the
// episode, the search space and the optimiser. Any input must give a config or a Status, never a
// crash, a hang or undefined behaviour (the build adds ASan + UBSan).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <google/protobuf/stubs/logging.h>

#include "common/config.hpp"
#include "coordinator/run_setup.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // protobuf logs every string field with invalid UTF-8 it serialises: thousands of lines a
  // second here, none of them a finding.
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto config = dptune::ParseConfigText(text, "fuzz");
  if (!config.ok()) return 0;
  auto setup = dptune::MakeRunSetup(*config, "fuzz", std::nullopt);
  if (setup.ok()) {
    // A valid set-up must also survive its own hash and gain checks.
    (void)dptune::ConfigHash(setup->config);
    (void)dptune::ValidateGains(setup->episode.controller, "fuzz");
  }
  return 0;
}
