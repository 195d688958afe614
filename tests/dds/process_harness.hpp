#pragma once
// Shared by the DDS process tests (service, resume, chaos, handshake): real `dptune` processes
// on loopback with a Discovery/Tag of the test's own (CYCLONEDDS_URI, inherited by the processes
// it starts), the in-process twin run, and the bit-for-bit comparison.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/dds/config.hpp"
#include "tests/app/cli_runner.hpp"

extern char** environ;

namespace dptune::testing::harness {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

/// Generous bound for a whole run on a loaded 2-core machine; three times that under a sanitizer
/// (ASan/TSan episodes are 5-15x slower: a 200-iteration run on one worker took > 120 s under
/// ASan on a loaded machine). A bound, never a measurement: a passing run takes a fraction.
#if defined(DPTUNE_SANITIZED)  // set by CMake for -DDPTUNE_SANITIZE builds (g++ or clang)
inline constexpr auto kRunPatience = std::chrono::seconds(360);
#else
inline constexpr auto kRunPatience = std::chrono::seconds(120);
#endif

inline std::string TestName() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A started `dptune` process with stdout/stderr in files; SIGKILLed if still running at the end.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& log_prefix)
      : log_prefix_(log_prefix) {
    std::vector<std::string> all = {DPTUNE_BIN};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, (log_prefix + ".out").c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, (log_prefix + ".err").c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, DPTUNE_BIN, &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  void Signal(int sig) const {
    if (pid_ > 0 && !exited_) ::kill(pid_, sig);
  }
  bool Running() {
    if (exited_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    return !exited_;
  }
  /// Exit code (128 + signal when killed), or -1 when still running after patience.
  int Wait(std::chrono::milliseconds patience) {
    const auto deadline = Clock::now() + patience;
    while (Running()) {
      if (Clock::now() > deadline) return -1;
      std::this_thread::sleep_for(5ms);
    }
    return code_;
  }
  /// SIGKILL and reap: the process is certainly gone when this returns.
  int Kill9() {
    Signal(SIGKILL);
    return Wait(10s);
  }
  std::string Err() const { return Slurp(log_prefix_ + ".err"); }
  std::string Out() const { return Slurp(log_prefix_ + ".out"); }

 private:
  std::string log_prefix_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
};

inline nlohmann::json ReadJson(const std::string& path) {
  return nlohmann::json::parse(Slurp(path), nullptr, false);
}

inline std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

/// Iterations recorded so far in dir/history.csv.
inline int IterationsDone(const std::string& dir) {
  const auto rows = ReadCsv(dir + "/history.csv");
  return rows.empty() ? 0 : static_cast<int>(rows.size()) - 1;
}

/// The workers named in evaluations.csv (last column).
inline std::set<std::string> WorkersInEvaluations(const std::string& dir) {
  std::set<std::string> names;
  const auto rows = ReadCsv(dir + "/evaluations.csv");
  for (size_t i = 1; i < rows.size(); ++i) {
    if (!rows[i].empty()) names.insert(rows[i].back());
  }
  return names;
}

/// The checkpoint's iteration count (the `iteration:` field of its swarm), -1 without one.
inline int CheckpointIterations(const std::string& dir) {
  const std::string text = Slurp(dir + "/checkpoint.pb");
  const size_t at = text.find("iteration: ");
  if (at == std::string::npos) return -1;
  return std::atoi(text.c_str() + at + 11);
}

/// Waits until dir/history.csv has n iterations (false: timeout or the process ended).
inline bool WaitForIterations(const std::string& dir, int n, Child& coordinator,
                              std::chrono::milliseconds patience = kRunPatience) {
  const auto deadline = Clock::now() + patience;
  while (IterationsDone(dir) < n) {
    if (Clock::now() > deadline || !coordinator.Running()) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

/// The index of the column named `name` in a CSV header row (the row's size if there is none).
inline size_t ColumnOf(const std::vector<std::string>& header, const std::string& name) {
  return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
}

/// best.json cost, gains and iterations (and evaluations, stop reason, seed), history.csv
/// without the elapsed column, evaluations.csv without the worker column: bit for bit.
inline void ExpectSameResult(const std::string& dds_dir, const std::string& twin_dir) {
  const auto a = ReadJson(dds_dir + "/best.json");
  const auto b = ReadJson(twin_dir + "/best.json");
  ASSERT_FALSE(a.is_discarded()) << dds_dir;
  ASSERT_FALSE(b.is_discarded()) << twin_dir;
  EXPECT_EQ(a["cost"].get<double>(), b["cost"].get<double>());
  EXPECT_EQ(a["gains"], b["gains"]);
  EXPECT_EQ(a["iterations"], b["iterations"]);
  EXPECT_EQ(a["evaluations"], b["evaluations"]);
  EXPECT_EQ(a["cache_hits"], b["cache_hits"]);
  EXPECT_EQ(a["stop_reason"], b["stop_reason"]);
  EXPECT_EQ(a["state"], "finished");
  EXPECT_EQ(a["seed"], b["seed"]);
  const auto ha = ReadCsv(dds_dir + "/history.csv");
  const auto hb = ReadCsv(twin_dir + "/history.csv");
  ASSERT_EQ(ha.size(), hb.size());
  ASSERT_FALSE(ha.empty());
  // All columns but elapsed_s (the last but for a multi-objective run's front_size).
  const size_t elapsed = ColumnOf(ha[0], "elapsed_s");
  for (size_t i = 0; i < ha.size(); ++i) {
    ASSERT_EQ(ha[i].size(), hb[i].size()) << "history row " << i;
    for (size_t c = 0; c < ha[i].size(); ++c) {
      if (c == elapsed) continue;
      EXPECT_EQ(ha[i][c], hb[i][c]) << "history row " << i << " column " << c;
    }
  }
  const auto ea = ReadCsv(dds_dir + "/evaluations.csv");
  const auto eb = ReadCsv(twin_dir + "/evaluations.csv");
  ASSERT_EQ(ea.size(), eb.size());
  ASSERT_FALSE(ea.empty());
  // All columns but worker (the last but for per-scenario and per-objective columns).
  const size_t worker = ColumnOf(ea[0], "worker");
  for (size_t i = 0; i < ea.size(); ++i) {
    ASSERT_EQ(ea[i].size(), eb[i].size());
    for (size_t c = 0; c < ea[i].size(); ++c) {
      if (c == worker) continue;
      EXPECT_EQ(ea[i][c], eb[i][c]) << "evaluations row " << i << " column " << c;
    }
  }
}

class DdsProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir("dds-" + TestName());
    tag_ = "dptune-dds-test-" + std::to_string(::getpid()) + "-" + TestName();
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

  Child& Start(const std::vector<std::string>& args, const std::string& log) {
    children_.push_back(std::make_unique<Child>(args, Path(log)));
    EXPECT_GT(children_.back()->pid(), 0);
    return *children_.back();
  }
  Child& StartWorker(const std::string& name, int threads = 1, int slots = 2) {
    return Start({"worker", "--threads", std::to_string(threads), "--slots", std::to_string(slots),
                  "--name", name},
                 "worker-" + name);
  }
  /// `dptune coordinator` with args (and -q); its log is coordinator-<log>.err.
  Child& StartCoordinator(std::vector<std::string> args, const std::string& log) {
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

  std::vector<std::unique_ptr<Child>> children_;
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

}  // namespace dptune::testing::harness
