// Multi-host, really (label netns): three "hosts" are network namespaces, each with a veth link to
// a bridge in a fourth namespace (private 10.213.0.0/24 addresses that exist only inside these
// namespaces). `dptune coordinator` runs in one, `dptune worker` in the other two (`ip netns
// exec`), with the shipped docker/cyclonedds/unicast-peers.xml (DDS_PEER1 = the coordinator's
// address). A first run completes; in a second, longer run one worker's link is cut mid-run
// (`ip link set ... down`): its tasks are re-issued and the result equals `run --in-process`.
//
// The namespaces are removed by an RAII guard even when the test fails, and leftovers of earlier
// crashed runs (names dptune-cl-<pid>-*, pid no longer alive) are removed first. Skipped (not
// passed) where `ip netns add` is not permitted.

#include <signal.h>

#include <cerrno>
#include <cstdio>
#include <iostream>
#include <memory>
#include <set>

#include "tests/cluster/cluster_support.hpp"
#include "tests/support/skip.hpp"

namespace dptune::testing {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr const char* kPrefix = "dptune-cl-";
constexpr auto kRunPatience = 90s;

std::string Capture(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  ::pclose(pipe);
  return out;
}

/// Kills what still runs in a namespace, then deletes it.
void DeleteNamespace(const std::string& name) {
  const std::string pids = Capture("ip netns pids " + name + " 2>/dev/null");
  std::stringstream s(pids);
  for (pid_t pid; s >> pid;) ::kill(pid, SIGKILL);
  (void)Shell("ip netns del " + name + " >/dev/null 2>&1");
}

/// Namespaces dptune-cl-<pid>-* of processes that no longer exist (a crashed earlier run).
void CleanLeftovers() {
  std::stringstream s(Capture("ip netns list 2>/dev/null"));
  std::set<std::string> stale;
  for (std::string line; std::getline(s, line);) {
    const std::string name = line.substr(0, line.find(' '));
    if (name.rfind(kPrefix, 0) != 0) continue;
    const std::string rest = name.substr(std::string(kPrefix).size());
    const pid_t pid = static_cast<pid_t>(std::atol(rest.substr(0, rest.find('-')).c_str()));
    if (pid > 0 && pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH) stale.insert(name);
  }
  for (const auto& name : stale) DeleteNamespace(name);
}

/// br (bridge br0) and hosts h0..h(n-1), host K's eth0 = 10.213.0.(K+1)/24, linked to br0
/// through the veth "hK" in br. Deleted on destruction.
class Lab {
 public:
  explicit Lab(int hosts) : base_(std::string(kPrefix) + std::to_string(::getpid()) + "-") {
    CleanLeftovers();
    if (!Run("ip netns add " + Ns("br"))) {
      error_ = "ip netns add failed";
      return;
    }
    created_.push_back(Ns("br"));
    ok_ = Run("ip -n " + Ns("br") + " link add br0 type bridge") &&
          Run("ip -n " + Ns("br") + " link set br0 up") &&
          Run("ip -n " + Ns("br") + " link set lo up");
    for (int k = 0; k < hosts && ok_; ++k) {
      const std::string h = Host(k), veth = "h" + std::to_string(k);
      ok_ = Run("ip netns add " + h);
      if (ok_) created_.push_back(h);
      ok_ = ok_ && Run("ip -n " + Ns("br") + " link add " + veth + " type veth peer name eth0 netns " + h) &&
            Run("ip -n " + Ns("br") + " link set " + veth + " master br0 up") &&
            Run("ip -n " + h + " addr add " + Address(k) + "/24 dev eth0") &&
            Run("ip -n " + h + " link set eth0 up") && Run("ip -n " + h + " link set lo up");
    }
    if (!ok_ && error_.empty()) error_ = "setting up the links failed: " + last_command_;
  }
  ~Lab() {
    for (auto it = created_.rbegin(); it != created_.rend(); ++it) DeleteNamespace(*it);
  }
  Lab(const Lab&) = delete;
  Lab& operator=(const Lab&) = delete;

  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  std::string Ns(const std::string& what) const { return base_ + what; }
  std::string Host(int k) const { return Ns("h" + std::to_string(k)); }
  static std::string Address(int k) { return "10.213.0." + std::to_string(k + 1); }
  /// Cuts (or restores) host k's link at the bridge.
  bool SetLink(int k, bool up) {
    return Run("ip -n " + Ns("br") + " link set h" + std::to_string(k) + (up ? " up" : " down"));
  }

 private:
  bool Run(const std::string& command) {
    last_command_ = command;
    return Shell(command + " >/dev/null 2>&1") == 0;
  }

  std::string base_;
  std::vector<std::string> created_;
  bool ok_ = false;
  std::string error_, last_command_;
};

class NetnsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Shell("command -v ip >/dev/null 2>&1") != 0) {
      DPTUNE_SKIP_FOR_MISSING_TOOL("iproute2 (ip) is missing");
    }
    // Probe first: creating a namespace needs CAP_SYS_ADMIN (root, or a privileged container).
    const std::string probe = std::string(kPrefix) + std::to_string(::getpid()) + "-probe";
    if (Shell("ip netns add " + probe + " >/dev/null 2>&1") != 0) {
      GTEST_SKIP() << "`ip netns add` is not permitted here (needs CAP_SYS_ADMIN): no "
                      "multi-host test";
    }
    DeleteNamespace(probe);
    dir_ = FreshDir("netns-" + CurrentTestName());
    lab_ = std::make_unique<Lab>(3);
    ASSERT_TRUE(lab_->ok()) << lab_->error();
    // Every process: the shipped unicast-peers config, the coordinator's address as peer, a
    // tag of its own.
    ::setenv("CYCLONEDDS_URI",
             ("file://" + std::string(DPTUNE_SOURCE_DIR) + "/docker/cyclonedds/unicast-peers.xml")
                 .c_str(),
             1);
    ::setenv("DDS_PEER1", Lab::Address(0).c_str(), 1);
    ::setenv("DPTUNE_DDS_TAG", ("dptune-netns-" + std::to_string(::getpid())).c_str(), 1);
  }
  void TearDown() override {
    children_.clear();  // before the namespaces go
    lab_.reset();
    if (!HasFailure() && !dir_.empty()) fs::remove_all(dir_);
  }

  std::string Path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

  Process& StartIn(int host, std::vector<std::string> args, const std::string& log) {
    std::vector<std::string> argv = {"ip", "netns", "exec", lab_->Host(host), DPTUNE_BIN};
    argv.insert(argv.end(), args.begin(), args.end());
    children_.push_back(std::make_unique<Process>(argv, Path(log)));
    EXPECT_GT(children_.back()->pid(), 0);
    return *children_.back();
  }
  void StartWorkers(const std::string& run) {
    for (int k = 1; k <= 2; ++k) {
      StartIn(k, {"worker", "--threads", "1", "--slots", "2", "--name", Name(run, k)},
              "worker-" + Name(run, k));
    }
  }
  static std::string Name(const std::string& run, int k) { return run + "-w" + std::to_string(k); }

  std::vector<std::unique_ptr<Process>> children_;
  std::unique_ptr<Lab> lab_;
  std::string dir_;
};

TEST_F(NetnsTest, ThreeHostsCompleteARunAndSurviveALinkCut) {
  // Run 1: the paper's tuning on two worker hosts.
  const std::string twin1 = InProcessTwin(Path("twin1"), "");
  StartWorkers("a");
  const std::string out1 = Path("run1");
  const auto start1 = Clock::now();
  Process& c1 = StartIn(0, {"coordinator", "-q", "--run-id", "netns-a", "-o", out1,
                            "--min-workers", "2"},
                        "coordinator-a");
  ASSERT_EQ(c1.Wait(kRunPatience), 0) << c1.Err();
  const double run1_s = std::chrono::duration<double>(Clock::now() - start1).count();
  ExpectSameResult(out1, twin1);
  const auto stats1 = ReadJson(out1 + "/dds_stats.json");
  EXPECT_EQ(stats1["workers_seen"], 2) << stats1.dump();
  EXPECT_EQ(stats1["workers_lost"], 0) << stats1.dump();
  for (auto& c : children_) c->Signal(SIGTERM);
  for (auto& c : children_) EXPECT_EQ(c->Wait(15s), 0) << c->Err();
  children_.clear();

  // Run 2: long enough that the cut lands mid-run.
  const std::string config = WriteSlowConfig(Path("long.textproto"), 60);
  const std::string twin2 = InProcessTwin(Path("twin2"), config);
  StartWorkers("b");
  const std::string out2 = Path("run2");
  Process& c2 = StartIn(0, {"coordinator", "-c", config, "--run-id", "netns-b", "-o", out2,
                            "--min-workers", "2"},
                        "coordinator-b");
  ASSERT_TRUE(WaitForIterations(out2, 10, c2, kRunPatience)) << c2.Err();
  ASSERT_TRUE(lab_->SetLink(2, false));
  const auto cut = Clock::now();
  const int cut_at = IterationsDone(out2);
  double detected_s = -1;
  // docs/dds.md: liveliness lost -> "worker W left or was lost with N task(s) in hand".
  const std::string lost_line = "worker " + Name("b", 2) + " left or was lost";
  while (c2.Running() && Clock::now() - cut < 30s) {
    if (c2.Err().find(lost_line) != std::string::npos) {
      detected_s = std::chrono::duration<double>(Clock::now() - cut).count();
      break;
    }
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_EQ(c2.Wait(kRunPatience), 0) << c2.Err();
  EXPECT_LT(cut_at, 60) << "the cut came after the run";
  EXPECT_GE(detected_s, 0.0) << "no '" << lost_line << "' in the coordinator's log:\n" << c2.Err();
  ExpectSameResult(out2, twin2);
  const auto stats2 = ReadJson(out2 + "/dds_stats.json");
  EXPECT_EQ(stats2["workers_lost"], 1) << stats2.dump();
  EXPECT_GE(stats2["reissued_lost"].get<int>() + stats2["reissued_deadline"].get<int>(), 1)
      << stats2.dump();
  EXPECT_EQ(stats2["dropped_total"], 0) << stats2.dump();
  const double run2_s = std::chrono::duration<double>(Clock::now() - cut).count();
  std::cout << "netns: run 1 " << run1_s << " s; run 2 cut at iteration " << cut_at
            << ", loss detected after " << detected_s << " s, run ended " << run2_s
            << " s after the cut; reissued_lost " << stats2["reissued_lost"] << "\n";
  RecordProperty("link_cut_detected_s", std::to_string(detected_s));
}

TEST(NetnsLab, CleansUpEvenWhenTheTestFails) {
  if (Shell("ip netns add " + std::string(kPrefix) + std::to_string(::getpid()) +
            "-probe >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "`ip netns add` is not permitted here";
  }
  DeleteNamespace(std::string(kPrefix) + std::to_string(::getpid()) + "-probe");
  // A leftover of a "crashed" run: a pid that cannot exist.
  const std::string stale = std::string(kPrefix) + "999999999-br";
  ASSERT_EQ(Shell("ip netns add " + stale), 0);
  std::string names;
  {
    Lab lab(2);
    ASSERT_TRUE(lab.ok()) << lab.error();
    names = Capture("ip netns list");
    EXPECT_EQ(names.find(stale), std::string::npos) << "leftover not removed: " << names;
    EXPECT_NE(names.find(lab.Host(1)), std::string::npos) << names;
    // The hosts reach each other over the bridge (when ping is installed).
    if (Shell("command -v ping >/dev/null 2>&1") == 0) {
      EXPECT_EQ(Shell("ip netns exec " + lab.Host(1) + " ping -c 1 -W 2 " + Lab::Address(0) +
                      " >/dev/null 2>&1"),
                0);
    }
  }
  names = Capture("ip netns list");
  EXPECT_EQ(names.find(std::string(kPrefix) + std::to_string(::getpid())), std::string::npos)
      << names;
}

}  // namespace
}  // namespace dptune::testing
