// DDS Security as operators deploy it (labels security, dds): a PKI from scripts/make-pki, real
// `dptune coordinator` / `dptune worker` processes with --security and their own identities on
// loopback. Each test has its own Discovery/Tag and DDS domain id (so that a capture filtered to
// the domain's UDP ports sees only this test's run).
//
// - a secured run equals `run --in-process` bit for bit (also `dptune run --security`);
// - participants without a certificate, or with one of another CA (same subject name as a real
//   worker), receive no Task, RunSpec or RunStatus and their forged results never reach the
//   coordinator (nothing dropped: nothing arrived), the result is unchanged;
// - a worker identity cannot create a Task writer, a client identity only reads RunStatus;
// - a loopback capture of an unsecured run holds a candidate's gains as IEEE doubles, that of a
//   secured run does not.

#include <sys/prctl.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <set>

#include "common/dds/config.hpp"
#include "common/dds/messages/result.hpp"
#include "common/dds/messages/run_spec.hpp"
#include "common/dds/messages/run_status.hpp"
#include "common/dds/messages/task.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/reader.hpp"
#include "common/dds/sample.hpp"
#include "common/dds/topic.hpp"
#include "common/dds/waitset.hpp"
#include "common/dds/writer.hpp"
#include "tests/cluster/cluster_support.hpp"
#include "tests/support/skip.hpp"

namespace dptune::testing {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

#if defined(DPTUNE_SANITIZED)  // set by CMake for -DDPTUNE_SANITIZE builds (g++ or clang)
constexpr bool kSanitized = true;  // episodes 5-15x slower
constexpr auto kRunPatience = 360s;
#else
constexpr bool kSanitized = false;
constexpr auto kRunPatience = 150s;
#endif

bool PluginsInstalled() {
  for (const char* dir : {"/usr/lib/x86_64-linux-gnu/libddsc0debian", "/usr/lib/aarch64-linux-gnu/libddsc0debian",
                          "/usr/lib/x86_64-linux-gnu", "/usr/lib/aarch64-linux-gnu", "/usr/local/lib"}) {
    if (fs::exists(fs::path(dir) / "libdds_security_auth.so") &&
        fs::exists(fs::path(dir) / "libdds_security_ac.so") &&
        fs::exists(fs::path(dir) / "libdds_security_crypto.so")) {
      return true;
    }
  }
  return false;
}

std::string Which(const std::string& tool) {
  for (const char* dir : {"/usr/bin", "/usr/sbin", "/bin", "/sbin", "/usr/local/bin"}) {
    const fs::path p = fs::path(dir) / tool;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

class SecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!PluginsInstalled()) {
      DPTUNE_SKIP_FOR_MISSING_TOOL("Cyclone DDS Security plugins (libdds_security_{auth,ac,crypto}"
                                   ".so, Debian package libddsc0debian) are not installed");
    }
    if (Which("openssl").empty()) {
      DPTUNE_SKIP_FOR_MISSING_TOOL("openssl is not installed (scripts/make-pki)");
    }
    dir_ = FreshDir("sec-" + CurrentTestName());
    tag_ = "dptune-sec-test-" + std::to_string(::getpid()) + "-" + CurrentTestName();
    // A domain of its own (1..200) besides the tag: the capture test filters on its ports.
    domain_ = 1 + static_cast<int>((static_cast<unsigned>(::getpid()) * 7u +
                                    std::hash<std::string>()(CurrentTestName())) % 200u);
    ::setenv("CYCLONEDDS_URI", dds::LoopbackConfigXml(tag_).c_str(), 1);
    pki_ = MakePki(Path("pki"), 3, 1);
    ASSERT_FALSE(pki_.empty()) << "scripts/make-pki failed";
  }
  void TearDown() override {
    children_.clear();
    if (!HasFailure() && !dir_.empty()) fs::remove_all(dir_);
  }

  std::string Path(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  std::string Domain() const { return std::to_string(domain_); }

  Process& Start(std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), DPTUNE_BIN);
    children_.push_back(std::make_unique<Process>(args, Path(log)));
    EXPECT_GT(children_.back()->pid(), 0);
    return *children_.back();
  }
  /// A worker with identity worker-<k> of pki (none: pki empty).
  Process& StartWorker(const std::string& name, const std::string& pki, int k) {
    std::vector<std::string> args = {"worker", "--threads", "1", "--slots", "2", "--name", name,
                                     "--domain", Domain()};
    if (!pki.empty()) {
      args.insert(args.end(), {"--security", pki, "--identity", "worker-" + std::to_string(k)});
    }
    return Start(args, "worker-" + name);
  }
  Process& StartCoordinator(const std::string& run_id, const std::string& config,
                            const std::string& out, int min_workers, const std::string& pki) {
    std::vector<std::string> args = {"coordinator", "-q", "--run-id", run_id, "-o", out,
                                     "--min-workers", std::to_string(min_workers), "--domain",
                                     Domain()};
    if (!config.empty()) args.insert(args.end(), {"-c", config});
    if (!pki.empty()) args.insert(args.end(), {"--security", pki});
    return Start(args, "coordinator-" + run_id);
  }

  /// The coordinator's dds_stats.json in out shows no task re-issued (for its deadline or
  /// otherwise): with the handshake no first task of a slot, nor its result, is written while a
  /// secured match of its path is incomplete (it used to cost the adaptive deadline, 10 s, per
  /// run; docs/cluster.md).
  static void ExpectNoDeadlineReissue(const std::string& out) {
    const auto stats = ReadJson(out + "/dds_stats.json");
    ASSERT_FALSE(stats.is_discarded()) << out;
    EXPECT_EQ(stats["reissued_deadline"], 0) << stats.dump();
    EXPECT_EQ(stats["reissued"], 0) << stats.dump();
  }

  std::vector<std::unique_ptr<Process>> children_;
  std::string dir_, tag_, pki_;
  int domain_ = 0;
};

/// Config fragment list for an in-test participant: loopback + tag, then security (if any).
std::string ParticipantConfig(const std::string& tag, const std::optional<dds::SecurityFiles>& f) {
  std::string config = dds::LoopbackConfigXml(tag);
  if (f) {
    auto fragment = dds::SecurityConfigXml(*f);
    EXPECT_TRUE(fragment.ok()) << fragment.status().message();
    if (fragment.ok()) config += "," + *fragment;
  }
  return config;
}

/// What a rogue participant saw and did.
struct RogueReport {
  bool created = false;
  std::string error;
  std::vector<std::string> entities;  ///< what it could create
  int64_t tasks = 0, specs = 0, run_status = 0, sent = 0;
  uint32_t result_readers_matched = 0;
};

/// A participant in a forked process (one config per domain and process) that listens for
/// tasks, specs and run status and blindly forges results for the run until `stop_file` exists.
class RogueProcess {
 public:
  RogueProcess(const std::string& config, int domain, const std::string& run_id,
               const std::vector<std::string>& workers, const std::string& report_path,
               const std::string& stop_file)
      : report_path_(report_path), stop_file_(stop_file) {
    pid_ = ::fork();
    if (pid_ != 0) return;
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    RogueReport r = Run(config, domain, run_id, workers);
    nlohmann::json j = {{"created", r.created},       {"error", r.error},
                        {"tasks", r.tasks},           {"specs", r.specs},
                        {"run_status", r.run_status}, {"sent", r.sent},
                        {"result_readers_matched", r.result_readers_matched},
                        {"entities", r.entities}};
    std::ofstream(report_path) << j.dump();
    ::_exit(0);
  }
  ~RogueProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  /// Stops the rogue and reads its report.
  nlohmann::json Finish() {
    std::ofstream(stop_file_) << "stop";
    int status = 0;
    const auto deadline = Clock::now() + 20s;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (Clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
        break;
      }
      std::this_thread::sleep_for(10ms);
    }
    pid_ = -1;
    return ReadJson(report_path_);
  }

 private:
  RogueReport Run(const std::string& config, int domain, const std::string& run_id,
                  const std::vector<std::string>& workers) {
    RogueReport r;
    dds::ParticipantOptions o;
    o.domain_id = static_cast<uint32_t>(domain);
    o.config = config;
    auto p = dds::Participant::Create(o);
    if (!p.ok()) {
      r.error = p.status().message();
      return r;
    }
    // Best effort: an impersonated worker identity may create what a worker may (task reader,
    // result writer, spec reader), not the RunStatus reader.
    auto task_topic = messages::CreateTopic<messages::TaskMessage>(*p);
    auto result_topic = messages::CreateTopic<messages::ResultMessage>(*p);
    auto spec_topic = messages::CreateTopic<messages::RunSpecMessage>(*p);
    auto status_topic = messages::CreateTopic<messages::RunStatusMessage>(*p);
    std::vector<std::string> partitions;
    for (const auto& w : workers) partitions.push_back(dds::WorkerPartition(w));
    auto task_sub = p->CreateSubscriber(partitions);
    auto default_sub = p->CreateSubscriber();
    auto result_pub = p->CreatePublisher({dds::RunPartition(run_id)});
    if (!task_sub.ok() || !default_sub.ok() || !result_pub.ok()) {
      r.error = "publisher/subscriber creation failed";
      return r;
    }
    std::optional<messages::TaskReader> tasks;
    std::optional<messages::RunSpecReader> specs;
    std::optional<messages::RunStatusReader> status;
    std::optional<messages::ResultWriter> results;
    if (task_topic.ok()) {
      if (auto e = messages::TaskReader::Create(*task_sub, *task_topic, dds::TaskReaderQos()); e.ok()) {
        tasks.emplace(std::move(*e));
        r.entities.push_back("task_reader");
      }
    }
    if (spec_topic.ok()) {
      if (auto e = messages::RunSpecReader::Create(*default_sub, *spec_topic, dds::RunSpecQos()); e.ok()) {
        specs.emplace(std::move(*e));
        r.entities.push_back("spec_reader");
      }
    }
    if (status_topic.ok()) {
      if (auto e = messages::RunStatusReader::Create(*default_sub, *status_topic, dds::RunStatusQos()); e.ok()) {
        status.emplace(std::move(*e));
        r.entities.push_back("run_status_reader");
      }
    }
    if (result_topic.ok()) {
      if (auto e = messages::ResultWriter::Create(*result_pub, *result_topic, dds::ResultWriterQos()); e.ok()) {
        results.emplace(std::move(*e));
        r.entities.push_back("result_writer");
      }
    }
    r.created = true;
    uint64_t task_id = 1;
    while (!fs::exists(stop_file_)) {
      if (tasks) {
        (void)tasks->Take([&](Expected<messages::TaskMessage>, const dds::SampleMeta&) { ++r.tasks; },
                          [](const messages::TaskMessage::Key&, const dds::SampleMeta&) {});
      }
      if (specs) {
        (void)specs->Take([&](Expected<messages::RunSpecMessage>, const dds::SampleMeta&) { ++r.specs; },
                          [](const messages::RunSpecMessage::Key&, const dds::SampleMeta&) {});
      }
      if (status) {
        (void)status->Take(
            [&](Expected<messages::RunStatusMessage>, const dds::SampleMeta&) { ++r.run_status; },
            [](const messages::RunStatusMessage::Key&, const dds::SampleMeta&) {});
      }
      if (!results) {
        std::this_thread::sleep_for(5ms);
        continue;
      }
      // Blind forgeries: task and job ids the coordinator issues (consecutive from 1), every
      // worker name, any session, a cost of 0 (better than any real one).
      for (int i = 0; i < 8; ++i, ++task_id) {
        messages::ResultMessage m;
        m.run_id = run_id;
        m.worker_id = workers[task_id % workers.size()];
        m.task_id = 1 + task_id % 2000;
        m.session = 1 + task_id;
        messages::ResultMessage::Entry e;
        e.job_id = 1 + task_id % 2000;
        e.cost = e.ise = 0.0;
        m.results.push_back(e);
        if (results->Write(m).ok()) ++r.sent;
      }
      if (auto m = results->MatchedReaders(); m.ok()) {
        r.result_readers_matched = std::max(r.result_readers_matched, *m);
      }
      std::this_thread::sleep_for(5ms);
    }
    return r;
  }

  std::string report_path_, stop_file_;
  pid_t pid_ = -1;
};

TEST_F(SecurityTest, SecuredRunWithOwnWorkerIdentitiesMatchesInProcess) {
  // The coordinator must still be there while `best` and `status` query it below: 300
  // iterations (a few seconds over secured DDS, then ~1.5 s of report) in a plain build, 60 under
  // a sanitizer (as slow as that already: 200 took ~3 min under ASan on a loaded machine). 40
  // were enough only while every secured run lost 10 s to the first-task stall.
  const std::string config = WriteSlowConfig(Path("slow.textproto"), kSanitized ? 60 : 300);
  const std::string twin = InProcessTwin(Path("twin"), config);
  const std::string out = Path("dds");
  const std::string run_id = "secure-" + std::to_string(::getpid());
  StartWorker("sw1", pki_, 1);
  StartWorker("sw2", pki_, 2);
  Process& coordinator = StartCoordinator(run_id, config, out, 2, pki_);
  ASSERT_TRUE(WaitForIterations(out, 5, coordinator, kRunPatience)) << coordinator.Err();

  // A query client reads the run status (its grant), but not the workers.
  const CliResult best = RunDptune("best --json --timeout 20 --domain " + Domain() +
                                   " --run-id " + run_id + " --security " + pki_ +
                                   " --identity client-1");
  ASSERT_EQ(best.exit_code, 0) << best.err;
  EXPECT_EQ(nlohmann::json::parse(best.out)["run_id"], run_id);
  // `status` answers once every writer it has matched has spoken, and a secured match takes a
  // while (under ASan or a loaded machine one query saw one worker, or no run yet): each query
  // is asked again, up to 5 times, until it sees what it should.
  auto status_until = [&](const std::string& identity, auto&& complete) {
    nlohmann::json j;
    for (int attempt = 0; attempt < 5; ++attempt) {
      const CliResult r = RunDptune("status --json --timeout 5 --domain " + Domain() +
                                    " --security " + pki_ + identity);
      EXPECT_EQ(r.exit_code, 0) << r.err;
      j = nlohmann::json::parse(r.out, nullptr, false);
      if (!j.is_discarded() && complete(j)) break;
    }
    return j;
  };
  const auto s = status_until("", [](const nlohmann::json& j) { return j["runs"].size() >= 1; });
  EXPECT_EQ(s.value("workers_not_permitted", false), true) << s.dump();
  EXPECT_EQ(s["runs"].size(), 1u) << s.dump();
  // The coordinator's identity may read WorkerStatus: both workers.
  const auto c = status_until(" --identity coordinator", [](const nlohmann::json& j) {
    return j["workers"].size() >= 2;
  });
  EXPECT_EQ(c["workers"].size(), 2u) << c.dump();
  // Without security nobody answers.
  const CliResult plain = RunDptune("best --json --timeout 1 --domain " + Domain() +
                                    " --run-id " + run_id);
  EXPECT_EQ(plain.exit_code, 1) << plain.out;

  ASSERT_EQ(coordinator.Wait(kRunPatience), 0) << coordinator.Err();
  ExpectSameResult(out, twin);
  const auto stats = ReadJson(out + "/dds_stats.json");
  EXPECT_EQ(stats["workers_seen"], 2) << stats.dump();
  EXPECT_EQ(stats["dropped_total"], 0) << stats.dump();
  ExpectNoDeadlineReissue(out);
}

TEST_F(SecurityTest, RunCommandWithSecurityMatchesInProcess) {
  const std::string config = WriteSlowConfig(Path("slow.textproto"), 10);
  const std::string twin = InProcessTwin(Path("twin"), config, "5");
  const std::string out = Path("run");
  const CliResult r = RunDptune("run -q -w 2 --seed 5 -c " + config + " -o " + out +
                                " --security " + pki_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectSameResult(out, twin);
  // More workers than identities: refused before any process starts, naming the file.
  const CliResult many = RunDptune("run -q -w 5 -c " + config + " -o " + Path("many") +
                                   " --security " + pki_);
  EXPECT_EQ(many.exit_code, 2);
  EXPECT_NE(many.err.find("worker-4.pem"), std::string::npos) << many.err;
}

TEST_F(SecurityTest, BadSecurityInputIsRefusedWithTheFileNamed) {
  CliResult r = RunDptune("worker --security " + Path("nowhere") + " --domain " + Domain());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nowhere/ca.pem"), std::string::npos) << r.err;
  r = RunDptune("worker --security " + pki_ + " --identity worker-9 --domain " + Domain());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("worker-9.pem"), std::string::npos) << r.err;
  r = RunDptune("best --security " + pki_ + " --identity ../x --timeout 0.1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("identity"), std::string::npos) << r.err;
  r = RunDptune("status --identity client-1");  // --identity needs --security
  EXPECT_EQ(r.exit_code, 2);
  fs::permissions(pki_ + "/governance.p7s", fs::perms::none);
  if (::access((pki_ + "/governance.p7s").c_str(), R_OK) != 0) {  // root reads anything
    r = RunDptune("coordinator --security " + pki_ + " --domain " + Domain());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("governance.p7s"), std::string::npos) << r.err;
  }
  for (const char* cmd : {"coordinator", "worker", "best", "status", "run"}) {
    const CliResult help = RunDptune(std::string(cmd) + " --help");
    EXPECT_NE(help.out.find("--security"), std::string::npos) << cmd;
    EXPECT_NE(help.out.find("--identity"), std::string::npos) << cmd;
  }
}

TEST_F(SecurityTest, UncertifiedAndForeignCaParticipantsSeeNothingAndInjectNothing) {
  const std::string other_ca = MakePki(Path("other-pki"), 1, 0);
  ASSERT_FALSE(other_ca.empty());
  const std::string config = WriteSlowConfig(Path("slow.textproto"), 60);
  const std::string twin = InProcessTwin(Path("twin"), config);
  const std::string out = Path("dds");
  const std::string run_id = "guarded-" + std::to_string(::getpid());
  const std::vector<std::string> workers = {"gw1", "gw2"};
  // The rogues are there before the run starts, so they would see everything from the start.
  auto foreign = dds::SecurityFiles::FromDirectory(other_ca, "worker-1");  // same subject name
  ASSERT_TRUE(foreign.ok());
  RogueProcess plain(ParticipantConfig(tag_, std::nullopt), domain_, run_id, workers,
                     Path("plain.json"), Path("stop"));
  RogueProcess stranger(ParticipantConfig(tag_, *foreign), domain_, run_id, workers,
                        Path("stranger.json"), Path("stop"));
  StartWorker("gw1", pki_, 1);
  StartWorker("gw2", pki_, 2);
  Process& coordinator = StartCoordinator(run_id, config, out, 2, pki_);
  ASSERT_EQ(coordinator.Wait(kRunPatience), 0) << coordinator.Err();
  const auto p = plain.Finish();
  const auto f = stranger.Finish();
  for (const auto& [name, report] : {std::pair{"no certificate", p}, std::pair{"other CA", f}}) {
    ASSERT_FALSE(report.is_discarded()) << name;
    ASSERT_TRUE(report["created"].get<bool>()) << name << ": " << report.dump();
    const auto entities = report["entities"].get<std::set<std::string>>();
    EXPECT_TRUE(entities.count("task_reader") && entities.count("result_writer"))
        << name << ": " << report.dump();
    EXPECT_EQ(report["tasks"], 0) << name << ": " << report.dump();
    EXPECT_EQ(report["specs"], 0) << name << ": " << report.dump();
    EXPECT_EQ(report["run_status"], 0) << name << ": " << report.dump();
    EXPECT_EQ(report["result_readers_matched"], 0) << name << ": " << report.dump();
    EXPECT_GT(report["sent"].get<int64_t>(), 100) << name << ": it tried";
  }
  ExpectSameResult(out, twin);
  const auto stats = ReadJson(out + "/dds_stats.json");
  // Not even dropped by validation: no forged sample reached the coordinator's reader.
  EXPECT_EQ(stats["dropped_total"], 0) << stats.dump();
  EXPECT_EQ(stats["late"], 0) << stats.dump();
  EXPECT_EQ(stats["workers_seen"], 2) << stats.dump();
  ExpectNoDeadlineReissue(out);
}

TEST_F(SecurityTest, WorkerIdentityCannotPublishTasksClientOnlyReadsRunStatus) {
  // The client identity first, in a process of its own (one config per domain and process;
  // forked before this process has any DDS thread).
  const pid_t child = ::fork();
  if (child == 0) {
    auto client = dds::SecurityFiles::FromDirectory(pki_, "client-1");
    dds::ParticipantOptions co;
    co.domain_id = static_cast<uint32_t>(domain_);
    co.config = ParticipantConfig(tag_, *client);
    auto cp = dds::Participant::Create(co);
    if (!cp.ok()) ::_exit(10);
    auto st = messages::CreateTopic<messages::RunStatusMessage>(*cp);
    auto sub = cp->CreateSubscriber();
    auto dpub = cp->CreatePublisher();
    if (!st.ok() || !sub.ok() || !dpub.ok()) ::_exit(11);
    if (!messages::RunStatusReader::Create(*sub, *st, dds::RunStatusQos()).ok()) ::_exit(12);
    if (messages::RunStatusWriter::Create(*dpub, *st, dds::RunStatusQos()).ok()) ::_exit(13);
    // Topics outside its grant cannot even be created.
    if (messages::CreateTopic<messages::TaskMessage>(*cp).ok()) ::_exit(14);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10: no participant, 11: no topic, 12: no RunStatus "
                                       "reader, 13: a RunStatus writer, 14: a Task topic";

  auto worker = dds::SecurityFiles::FromDirectory(pki_, "worker-1");
  ASSERT_TRUE(worker.ok());
  dds::ParticipantOptions o;
  o.domain_id = static_cast<uint32_t>(domain_);
  o.config = ParticipantConfig(tag_, *worker);
  auto p = dds::Participant::Create(o);
  ASSERT_TRUE(p.ok()) << p.status().message();
  auto task_topic = messages::CreateTopic<messages::TaskMessage>(*p);
  ASSERT_TRUE(task_topic.ok()) << "a worker may subscribe tasks: " << task_topic.status().message();
  auto pub = p->CreatePublisher({dds::WorkerPartition("w1")});
  ASSERT_TRUE(pub.ok());
  // Observed with Cyclone 0.10.2's access-control plugin: the writer is refused locally.
  auto writer = messages::TaskWriter::Create(*pub, *task_topic, dds::TaskWriterQos());
  ASSERT_FALSE(writer.ok()) << "a worker identity created a Task writer";
  EXPECT_NE(writer.status().message().find("Not Allowed By Security"), std::string::npos)
      << writer.status().message();
  // Nor RunSpec / RunStatus (coordinator only); its own topics work.
  auto spec_topic = messages::CreateTopic<messages::RunSpecMessage>(*p);
  ASSERT_TRUE(spec_topic.ok());
  auto default_pub = p->CreatePublisher();
  ASSERT_TRUE(default_pub.ok());
  EXPECT_FALSE(messages::RunSpecWriter::Create(*default_pub, *spec_topic, dds::RunSpecQos()).ok());
  auto result_topic = messages::CreateTopic<messages::ResultMessage>(*p);
  ASSERT_TRUE(result_topic.ok());
  auto run_pub = p->CreatePublisher({dds::RunPartition("r1")});
  ASSERT_TRUE(run_pub.ok());
  EXPECT_TRUE(messages::ResultWriter::Create(*run_pub, *result_topic, dds::ResultWriterQos()).ok());
  // Results only in run partitions: the default partition is not in the grant.
  EXPECT_FALSE(messages::ResultWriter::Create(*default_pub, *result_topic, dds::ResultWriterQos()).ok());

}

/// The 8 bytes of v as Cyclone serialises it on x86/ARM (little-endian CDR).
std::string DoubleBytes(double v) {
  std::string b(sizeof v, '\0');
  std::memcpy(b.data(), &v, sizeof v);
  return b;
}

/// The UDP payloads of a pcap file written by tcpdump on this host (native byte order, link type
/// Ethernet as Linux gives lo, IPv4). Searching the payloads, not the file, matters: a record
/// header holds the capture time, whose bytes once read "kq1".
std::vector<std::string> UdpPayloads(const std::string& pcap) {
  const std::string d = Slurp(pcap);
  auto u32 = [&](size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, d.data() + at, sizeof v);
    return v;
  };
  std::vector<std::string> out;
  if (d.size() < 24 || u32(0) != 0xa1b2c3d4u || u32(20) != 1u) {
    ADD_FAILURE() << pcap << ": not a little-endian Ethernet pcap file";
    return out;
  }
  for (size_t at = 24; at + 16 <= d.size();) {
    const size_t len = u32(at + 8);
    const size_t frame = at + 16;
    at = frame + len;
    if (at > d.size()) break;  // a record cut by the end of the capture
    if (len < 14 + 20 + 8 || d[frame + 12] != '\x08' || d[frame + 13] != '\x00') continue;
    const size_t ip = frame + 14;
    const size_t udp = ip + 4 * (static_cast<unsigned char>(d[ip]) & 0x0fu);
    if (d[ip + 9] != 17 || udp + 8 > at) continue;
    out.push_back(d.substr(udp + 8, at - udp - 8));
  }
  return out;
}

bool AnyHolds(const std::vector<std::string>& payloads, const std::string& needle) {
  for (const auto& p : payloads) {
    if (p.find(needle) != std::string::npos) return true;
  }
  return false;
}

TEST_F(SecurityTest, NoGainValueTravelsInClearText) {
  const std::string tcpdump = Which("tcpdump");
  if (tcpdump.empty()) {
    DPTUNE_SKIP_FOR_MISSING_TOOL("tcpdump is not installed (scripts/bootstrap installs it)");
  }
  // A known candidate: the first particle starts at these gains.
  const std::vector<double> known = {1.2345678, 2.3456789, 3.4567891};
  const std::string config = WriteSlowConfig(
      Path("known.textproto"), 3, "  initial_point { value: [1.2345678, 2.3456789, 3.4567891] }\n");
  // Cyclone's ports for domain d: 7400 + 250 d + {0, 1, 10 + 2i, 11 + 2i}.
  const int base = 7400 + 250 * domain_;
  std::map<std::string, double> best_costs;
  auto capture_run = [&](const std::string& name,
                         const std::string& pki) -> std::optional<std::vector<std::string>> {
    const std::string pcap = Path(name + ".pcap");
    // --immediate-mode: without it libpcap hands packets over in blocks that are retired only
    // when full or after a 1 s timeout, and SIGINT discards the block being filled, that is, the
    // last results of the run (the best cost is often among them: CI lost it once).
    Process dump({tcpdump, "-i", "lo", "-n", "-U", "--immediate-mode", "-B", "65536", "-s", "0", "-w", pcap,
                  "udp", "and",
                  "portrange", std::to_string(base) + "-" + std::to_string(base + 249)},
                 Path("tcpdump-" + name));
    const auto ready_by = Clock::now() + 10s;
    while (dump.Err().find("listening on") == std::string::npos) {
      if (!dump.Running()) {
        ADD_FAILURE() << "tcpdump: " << dump.Err();
        return std::vector<std::string>{};
      }
      if (Clock::now() > ready_by) break;
      std::this_thread::sleep_for(10ms);
    }
    if (dump.Err().find("Operation not permitted") != std::string::npos) return std::nullopt;
    const std::string out = Path("out-" + name);
    StartWorker(name + "-w1", pki, 1);
    StartWorker(name + "-w2", pki, 2);
    Process& coordinator = StartCoordinator(name + "-" + std::to_string(::getpid()), config, out,
                                            2, pki);
    EXPECT_EQ(coordinator.Wait(kRunPatience), 0) << coordinator.Err();
    ExpectNoDeadlineReissue(out);
    for (auto& c : children_) c->Signal(SIGTERM);
    for (auto& c : children_) (void)c->Wait(10s);
    children_.clear();
    std::this_thread::sleep_for(1s);
    dump.Signal(SIGINT);
    EXPECT_EQ(dump.Wait(10s), 0) << dump.Err();
    // A capture that lost packets proves nothing either way.
    // (-B 65536: a 64 MiB ring; the default 2 MiB one overflowed here on a run's bursts.)
    EXPECT_NE(("\n" + dump.Err()).find("\n0 packets dropped by kernel"), std::string::npos)
        << dump.Err();
    const auto best = ReadJson(out + "/best.json");
    EXPECT_FALSE(best.is_discarded());
    best_costs[name] = best.is_discarded() ? 0.0 : best["cost"].get<double>();
    return UdpPayloads(pcap);
  };
  const auto clear_run = capture_run("plain", "");
  const auto secured_run = capture_run("secured", pki_);
  if (!clear_run || !secured_run) {
    GTEST_SKIP() << "tcpdump may not capture on lo here (needs CAP_NET_RAW)";
  }
  const std::vector<std::string>& clear = *clear_run;
  const std::vector<std::string>& secured = *secured_run;
  ASSERT_GT(clear.size(), 100u) << "the control capture is (nearly) empty";
  ASSERT_GT(secured.size(), 100u) << "the secured capture is (nearly) empty";
  // Needles of 8 bytes or more: the secured payloads are ~0.5 MB of ciphertext, in which a given
  // 3-byte string turns up by chance a few times in a hundred runs, an 8-byte one practically never.
  for (double g : known) {
    EXPECT_TRUE(AnyHolds(clear, DoubleBytes(g)))
        << g << " not in the unsecured capture: the control does not work";
    EXPECT_FALSE(AnyHolds(secured, DoubleBytes(g)))
        << g << " travels in clear text in the secured run";
  }
  // The run's best cost travels in its Result sample (often one of the last of the run).
  EXPECT_TRUE(AnyHolds(clear, DoubleBytes(best_costs["plain"])));
  EXPECT_FALSE(AnyHolds(secured, DoubleBytes(best_costs["secured"])));
  // Nor the run id or the spec: the RunSpec carries the vessel's M (Eq. 23) as doubles.
  EXPECT_TRUE(AnyHolds(clear, "plain-" + std::to_string(::getpid())));
  EXPECT_FALSE(AnyHolds(secured, "secured-" + std::to_string(::getpid())));
  EXPECT_TRUE(AnyHolds(clear, DoubleBytes(1.8902)));
  EXPECT_FALSE(AnyHolds(secured, DoubleBytes(1.8902)));
}

}  // namespace
}  // namespace dptune::testing
