// Replays every kept fuzz input (tests/fuzz/corpus/<target>/ and tests/fuzz/regressions/<target>/)
// through its case (tests/fuzz/cases.cpp) in the ordinary build: a regression found by a fuzzer
// stays a test that needs no libFuzzer. A case aborts on a finding, so each input runs in a
// death-test-free way: the test fails by crashing, which ctest reports with the input's name in
// the log above.

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/fuzz/cases.hpp"

namespace dptune::fuzz {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::function<void(const uint8_t*, size_t)>>& Cases() {
  static const std::map<std::string, std::function<void(const uint8_t*, size_t)>> cases = {
      {"config", ConfigCase},
      {"sample", ResultCase},
      {"worker_status", WorkerStatusCase},
      {"task", TaskCase},
      {"checkpoint", CheckpointCase},
  };
  return cases;
}

int Replay(const std::string& folder, const std::string& target) {
  const fs::path dir = fs::path(DPTUNE_SOURCE_DIR) / "tests" / "fuzz" / folder / target;
  if (!fs::is_directory(dir)) return 0;
  int n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    std::printf("replay %s\n", entry.path().string().c_str());
    Cases().at(target)(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    ++n;
  }
  return n;
}

TEST(FuzzReplayTest, EveryTargetHasACorpusAndItsInputsPass) {
  for (const auto& [target, run] : Cases()) {
    EXPECT_GT(Replay("corpus", target), 0) << target << " has no corpus";
    Replay("regressions", target);
  }
}

TEST(FuzzReplayTest, EmptyAndShortInputsPass) {
  for (const auto& [target, run] : Cases()) {
    run(nullptr, 0);
    const uint8_t one[] = {0xff};
    run(one, 1);
  }
}

}  // namespace
}  // namespace dptune::fuzz
