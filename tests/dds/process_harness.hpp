#pragma once
// Shared by the DDS process tests (service, resume, chaos, handshake): real `dptune` processes
// on loopback with a Discovery/Tag of the test's own (CYCLONEDDS_URI, inherited by the processes
// it starts) and the in-process twin run; tests/support/process.hpp has the processes, the
// result files and the bit-for-bit comparison.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/dds/config.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/process.hpp"

namespace dptune::testing {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

class DdsProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir("dds-" + CurrentTestName());
    tag_ = "dptune-dds-test-" + std::to_string(::getpid()) + "-" + CurrentTestName();
    ::setenv("CYCLONEDDS_URI", dds::LoopbackConfigXml(tag_).c_str(), 1);
  }
  void TearDown() override {
    children_.clear();
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::string Path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

  /// The paper's config with its optimizer block replaced by `optimizer` (its other fields are
  /// the defaults).
  std::string ConfigWith(const std::string& optimizer, const std::string& name) {
    std::string text = Slurp(std::string(DPTUNE_SOURCE_DIR) + "/configs/paper.textproto");
    const size_t at = text.find("\noptimizer {");
    EXPECT_NE(at, std::string::npos);
    text = text.substr(0, at) + "\n" + optimizer + "\n";
    const std::string path = Path(name + ".textproto");
    std::ofstream(path) << text;
    return path;
  }

  /// `dptune args...`; its output is <log>.out and <log>.err in the test's directory.
  Process& Start(const std::vector<std::string>& args, const std::string& log) {
    children_.push_back(std::make_unique<Process>(DptuneArgv(args), Path(log)));
    EXPECT_GT(children_.back()->pid(), 0);
    return *children_.back();
  }
  Process& StartWorker(const std::string& name, int threads = 1, int slots = 2) {
    return Start({"worker", "--threads", std::to_string(threads), "--slots", std::to_string(slots),
                  "--name", name},
                 "worker-" + name);
  }
  /// `dptune coordinator` with args (and -q); its log is coordinator-<log>.err.
  Process& StartCoordinator(std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), "coordinator");
    args.push_back("-q");
    return Start(args, "coordinator-" + log);
  }

  /// `dptune run --in-process` with the same config: the reference.
  std::string InProcessTwin(const std::string& config, const std::string& name) {
    const std::string out = Path("twin-" + name);
    const CliResult r = RunDptune("run --in-process --threads 2 -q -o " + out + " -c " + config);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }

  std::vector<std::unique_ptr<Process>> children_;
  std::string dir_;
  std::string tag_;
};

/// dds_stats.json counters in one line: this coordinator's and its earlier incarnations'.
inline std::string StatsLine(const nlohmann::json& s) {
  std::string line;
  auto one = [](const nlohmann::json& j) {
    std::string t = "session " + j.value("session", std::string("?")) + ": issued " +
                    std::to_string(j.value("tasks_issued", 0)) + ", re-issued " +
                    std::to_string(j.value("reissued", 0)) + " (lost " +
                    std::to_string(j.value("reissued_lost", 0)) + ", deadline " +
                    std::to_string(j.value("reissued_deadline", 0)) + ", error " +
                    std::to_string(j.value("reissued_error", 0)) + "), accepted " +
                    std::to_string(j.value("results_accepted", 0)) + ", duplicates " +
                    std::to_string(j.value("duplicates", 0)) + ", late " +
                    std::to_string(j.value("late", 0)) + ", workers seen " +
                    std::to_string(j.value("workers_seen", 0)) + ", lost " +
                    std::to_string(j.value("workers_lost", 0)) + ", dropped " +
                    std::to_string(j.value("dropped_total", 0));
    if (j.contains("dropped") && !j["dropped"].empty()) t += " " + j["dropped"].dump();
    return t;
  };
  if (s.contains("earlier")) {
    for (const auto& e : s["earlier"]) line += "  earlier " + one(e) + "\n";
  }
  line += "  last    " + one(s) + "\n";
  return line;
}

}  // namespace dptune::testing
