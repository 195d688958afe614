#include "tests/support/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

extern char** environ;

namespace dptune::testing {

std::string CurrentTestName() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json ReadJson(const std::string& path) {
  return nlohmann::json::parse(Slurp(path), nullptr, false);
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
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

size_t ColumnOf(const std::vector<std::string>& header, const std::string& name) {
  return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
}

int IterationsDone(const std::string& dir) {
  const auto rows = ReadCsv(dir + "/history.csv");
  return rows.empty() ? 0 : static_cast<int>(rows.size()) - 1;
}

std::set<std::string> WorkersInEvaluations(const std::string& dir) {
  std::set<std::string> names;
  const auto rows = ReadCsv(dir + "/evaluations.csv");
  for (size_t i = 1; i < rows.size(); ++i) {
    if (!rows[i].empty()) names.insert(rows[i].back());
  }
  return names;
}

int CheckpointIterations(const std::string& dir) {
  const std::string text = Slurp(dir + "/checkpoint.textproto");
  const size_t at = text.find("iteration: ");
  if (at == std::string::npos) return -1;
  return std::atoi(text.c_str() + at + 11);
}

int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> DptuneArgv(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {DPTUNE_BIN};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

Process::Process(const std::vector<std::string>& argv_in, const std::string& log_prefix)
    : log_prefix_(log_prefix) {
  if (argv_in.empty()) return;
  std::vector<std::string> all = argv_in;
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, (log_prefix + ".out").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, (log_prefix + ".err").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (posix_spawnp(&pid_, all[0].c_str(), &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
  posix_spawn_file_actions_destroy(&actions);
}

Process::~Process() {
  if (pid_ > 0 && !exited_) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
}

void Process::Signal(int sig) const {
  if (pid_ > 0 && !exited_) ::kill(pid_, sig);
}

bool Process::Running() {
  if (exited_ || pid_ <= 0) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    exited_ = true;
    code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  return !exited_;
}

int Process::Wait(std::chrono::milliseconds patience) {
  const auto deadline = Clock::now() + patience;
  while (Running()) {
    if (Clock::now() > deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return code_;
}

int Process::Kill9() {
  Signal(SIGKILL);
  return Wait(std::chrono::seconds(10));
}

bool WaitForIterations(const std::string& dir, int n, Process& coordinator,
                       std::chrono::milliseconds patience) {
  const auto deadline = Clock::now() + patience;
  while (IterationsDone(dir) < n) {
    if (Clock::now() > deadline || !coordinator.Running()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

namespace {

// Two CSV files have the same rows and cells but in the column named `skipped` (found by name:
// where it is depends on the run's scenarios and objectives).
void ExpectSameCsvBut(const std::string& path, const std::string& reference_path,
                      const std::string& skipped) {
  const auto a = ReadCsv(path);
  const auto b = ReadCsv(reference_path);
  ASSERT_EQ(a.size(), b.size()) << path;
  ASSERT_FALSE(a.empty()) << path;
  const size_t skip = ColumnOf(a[0], skipped);
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size()) << path << " row " << i;
    for (size_t c = 0; c < a[i].size(); ++c) {
      if (c == skip) continue;
      EXPECT_EQ(a[i][c], b[i][c]) << path << " row " << i << " column " << c;
    }
  }
}

}  // namespace

void ExpectSameResult(const std::string& dir, const std::string& reference_dir) {
  const auto a = ReadJson(dir + "/best.json");
  const auto b = ReadJson(reference_dir + "/best.json");
  ASSERT_FALSE(a.is_discarded()) << dir;
  ASSERT_FALSE(b.is_discarded()) << reference_dir;
  EXPECT_EQ(a["cost"].get<double>(), b["cost"].get<double>());
  EXPECT_EQ(a["gains"], b["gains"]);
  for (const char* key : {"iterations", "evaluations", "cache_hits", "stop_reason", "seed"}) {
    EXPECT_EQ(a[key], b[key]) << key;
  }
  EXPECT_EQ(a["state"], "finished");
  ExpectSameCsvBut(dir + "/history.csv", reference_dir + "/history.csv", "elapsed_s");
  ExpectSameCsvBut(dir + "/evaluations.csv", reference_dir + "/evaluations.csv", "worker");
}

}  // namespace dptune::testing
