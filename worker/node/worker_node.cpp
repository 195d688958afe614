#include "worker/node/worker_node.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "common/dds/messages/legacy.hpp"
#include "common/dds/messages/limits.hpp"
#include "common/dds/messages/result.hpp"
#include "common/dds/messages/run_spec.hpp"
#include "common/dds/messages/task.hpp"
#include "common/dds/messages/worker_status.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/waitset.hpp"
#include "common/field_error.hpp"
#include "common/logging.hpp"
#include "common/run_id.hpp"
#include "config/run_setup.hpp"
#include "worker/episode_pool.hpp"

namespace dptune {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
using messages::JobStatus;

/// A task whose RunSpec has not arrived yet waits this long before it is answered with an error.
constexpr auto kSpecPatience = 5s;
/// After LEAVING is announced, the worker stays until no task has arrived for this long.
constexpr auto kLeaveQuiet = 300ms;
/// ... but no longer than this in total.
constexpr auto kLeaveMax = 60s;
/// The Result writer's history per instance (run, worker): at least the coordinator's open tasks
/// per worker (coordinator/dds_evaluator.cpp), so KEEP_LAST never replaces an unacknowledged one.
constexpr int kResultDepth = dds::kTaskDepth;  // as many as the coordinator has open

int64_t UnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

JobStatus ToJobStatus(sim::EpisodeStatus s) {
  switch (s) {
    case sim::EpisodeStatus::kOk: return JobStatus::kOk;
    case sim::EpisodeStatus::kDiverged: return JobStatus::kDiverged;
    case sim::EpisodeStatus::kNonFinite: return JobStatus::kNonFinite;
    case sim::EpisodeStatus::kStepSizeUnderflow: return JobStatus::kStepSizeUnderflow;
    case sim::EpisodeStatus::kTooManySteps: return JobStatus::kTooManySteps;
    case sim::EpisodeStatus::kPruned: return JobStatus::kPruned;
  }
  return JobStatus::kError;
}

std::string Hostname() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) return "unknown";
  return host;
}

/// A run's episode spec as this worker understood it (or why it could not).
struct RunEpisodes {
  std::string run_id;
  uint64_t hash = 0;
  std::vector<sim::EpisodeSpec> episodes;  // one per scenario of the run
  std::vector<std::string> names;
  /// The integral a job's cost_bound applies to: the run's (first) objective.
  sim::CostIntegral bound_on = sim::CostIntegral::kSquaredError;
  std::string error;             // non-empty: the spec failed validation
  uint64_t session = 0;          // RunSpec.session of the newest coordinator process of the run
  int64_t created_unix_ms = 0;   // its RunSpec.created_unix_ms
};

/// A run's Result writer (publisher in the run's partition), shared by the tasks in hand: it lives
/// until the last of them is answered, even after the run's spec is gone. `session` is the run's
/// newest coordinator session: jobs of an older one are not run.
struct RunChannel {
  dds::Publisher publisher;
  messages::ResultWriter writer;
  std::atomic<uint64_t> session{0};
};

/// One Task in hand: its jobs run on the pool; the last to finish writes the Result.
struct Batch {
  std::shared_ptr<const RunEpisodes> spec;
  std::shared_ptr<RunChannel> channel;
  messages::TaskMessage task;
  messages::ResultMessage result;
  std::atomic<size_t> next{0};       // the next job a pool item takes
  std::atomic<size_t> remaining{0};  // jobs not finished
};

struct Parked {
  messages::TaskMessage task;
  Clock::time_point since;
};

struct Entities {
  messages::TopicOf<messages::TaskMessage> task_topic;
  messages::TopicOf<messages::ResultMessage> result_topic;
  messages::TopicOf<messages::WorkerStatusMessage> status_topic;
  messages::TopicOf<messages::RunSpecMessage> spec_topic;
  dds::Subscriber task_subscriber;
  dds::Subscriber default_subscriber;
  dds::Publisher default_publisher;
  messages::TaskReader task_reader;
  messages::RunSpecReader spec_reader;
  messages::WorkerStatusWriter status_writer;
  // Protocol-1 coordinators, only to say that this worker cannot serve them (absent when the
  // domain's access control does not grant the old topic).
  std::optional<messages::TopicOf<messages::LegacyRunSpecMessage>> legacy_topic;
  std::optional<messages::LegacyRunSpecReader> legacy_reader;
  dds::WaitSet waitset;

  static Expected<Entities> Create(const dds::Participant& p, const std::string& name);
};

#define DPTUNE_TRY_ASSIGN(var, expr)            \
  auto var##_or = (expr);                       \
  if (!var##_or.ok()) return var##_or.status(); \
  auto& var = *var##_or

Expected<Entities> Entities::Create(const dds::Participant& p, const std::string& name) {
  DPTUNE_TRY_ASSIGN(task_topic, messages::CreateTopic<messages::TaskMessage>(p));
  DPTUNE_TRY_ASSIGN(result_topic, messages::CreateTopic<messages::ResultMessage>(p));
  DPTUNE_TRY_ASSIGN(status_topic, messages::CreateTopic<messages::WorkerStatusMessage>(p));
  DPTUNE_TRY_ASSIGN(spec_topic, messages::CreateTopic<messages::RunSpecMessage>(p));
  DPTUNE_TRY_ASSIGN(task_subscriber, p.CreateSubscriber({dds::WorkerPartition(name)}));
  DPTUNE_TRY_ASSIGN(default_subscriber, p.CreateSubscriber());
  DPTUNE_TRY_ASSIGN(default_publisher, p.CreatePublisher());
  DPTUNE_TRY_ASSIGN(task_reader, messages::TaskReader::Create(task_subscriber, task_topic,
                                                              dds::TaskReaderQos()));
  DPTUNE_TRY_ASSIGN(spec_reader, messages::RunSpecReader::Create(default_subscriber, spec_topic,
                                                                 dds::RunSpecQos()));
  DPTUNE_TRY_ASSIGN(status_writer, messages::WorkerStatusWriter::Create(
                                       default_publisher, status_topic,
                                       dds::WorkerStatusWriterQos()));
  DPTUNE_TRY_ASSIGN(waitset, dds::WaitSet::Create(p));
  Entities e{std::move(task_topic),        std::move(result_topic),     std::move(status_topic),
             std::move(spec_topic),        std::move(task_subscriber),  std::move(default_subscriber),
             std::move(default_publisher), std::move(task_reader),      std::move(spec_reader),
             std::move(status_writer),     std::nullopt,                std::nullopt,
             std::move(waitset)};
  if (auto topic = messages::CreateTopic<messages::LegacyRunSpecMessage>(p); topic.ok()) {
    e.legacy_topic.emplace(std::move(*topic));
    auto reader = messages::LegacyRunSpecReader::Create(e.default_subscriber, *e.legacy_topic,
                                                        dds::RunSpecQos());
    if (reader.ok()) e.legacy_reader.emplace(std::move(*reader));
  }
  if (Status s = e.waitset.AttachReader(e.task_reader, 1); !s.ok()) return s;
  if (Status s = e.waitset.AttachReader(e.spec_reader, 2); !s.ok()) return s;
  // A change of the Task writers matched wakes the loop: the handshake (ready_sessions).
  if (Status s = e.waitset.AttachMatched(e.task_reader, 3); !s.ok()) return s;
  if (e.legacy_reader) {
    if (Status s = e.waitset.AttachReader(*e.legacy_reader, 4); !s.ok()) return s;
  }
  return e;
}

#undef DPTUNE_TRY_ASSIGN

uint32_t DefaultSlots(int threads) {
  return static_cast<uint32_t>(16 * std::max<int>(threads, static_cast<int>(messages::kMaxBatch)));
}

}  // namespace

Status WorkerNodeOptions::Validate() const {
  if (Status s = CheckFieldInRange("--threads", threads, 1, messages::kMaxThreads); !s.ok()) {
    return s;
  }
  if (Status s = CheckFieldInRange("--slots", slots, 0, messages::kMaxSlots, " (0: automatic)");
      !s.ok()) {
    return s;
  }
  if (name.size() > messages::kMaxId) {
    return InvalidArgument("--name '" + name + "': more than " + std::to_string(messages::kMaxId) +
                           " characters");
  }
  if (!name.empty()) {
    if (Status s = dds::ValidatePartitionName(dds::WorkerPartition(name)); !s.ok()) {
      return InvalidArgument("--name '" + name + "': " + s.message());
    }
  }
  if (!run_id.empty()) {
    if (Status s = CheckRunId(run_id); !s.ok()) return s;
  }
  if (status_period <= 0ms) return InvalidArgument("status period must be > 0");
  return Status::Ok();
}

std::string DefaultWorkerName() {
  std::string host;
  for (const char c : Hostname()) {
    const auto u = static_cast<unsigned char>(c);
    const bool ok = u > 0x20 && u < 0x7f && c != '*' && c != '?' && c != '[' && c != ']' &&
                    c != '\\';
    host += ok ? c : '_';
  }
  const std::string pid = "-" + std::to_string(::getpid());
  const size_t room = messages::kMaxId - pid.size();
  if (host.size() > room) host.resize(room);
  return host + pid;
}

struct WorkerNode::Impl {
  Impl(const dds::Participant& p, WorkerNodeOptions o, Entities e)
      : participant(p),
        options(std::move(o)),
        entities(std::move(e)),
        pool(options.threads, EpisodePool::Priority::kBackground) {}

  const dds::Participant& participant;
  WorkerNodeOptions options;
  Entities entities;
  std::string host;
  uint32_t slots = 1;

  // Main thread only.
  std::map<std::string, std::shared_ptr<const RunEpisodes>> specs;  // by run id, the newest
  std::map<std::string, std::shared_ptr<RunChannel>> channels;      // by run id
  std::deque<Parked> parked;
  std::set<std::string> warned_legacy;
  int64_t tasks_dropped = 0;
  int64_t tasks_received = 0;
  int64_t specs_loaded = 0;
  int64_t specs_rejected = 0;
  int64_t stale_logged = 0;
  bool logged_foreign_task = false;
  // The handshake: the sessions of the runs' coordinators (RunSpec.session) whose Task writer the
  // task reader has matched and whose run's Result writer has matched a reader (sorted), as
  // published in WorkerStatus.ready_sessions, with the match count they were read at.
  // specs_changed: a RunSpec came or went; awaiting_results: a matched session waits for its
  // Result writer's match (polled in the loop).
  std::vector<uint64_t> ready_sessions;
  dds::MatchCount ready_count;
  bool specs_changed = false;
  bool awaiting_results = false;
  bool logged_ready_overflow = false;

  // Shared with the pool threads.
  std::atomic<uint32_t> busy{0};  // jobs in hand
  std::atomic<int64_t> jobs_done{0};
  std::atomic<int64_t> jobs_failed{0};
  std::atomic<int64_t> jobs_stale{0};

  EpisodePool pool;  // last: its threads are joined first, while the rest is still there

  ~Impl() = default;

  // ---- status ----

  Status WriteStatus(messages::WorkerState state) {
    messages::WorkerStatusMessage s;
    s.worker_id = options.name;
    s.protocol = messages::kProtocol;
    s.host = host;
    s.pid = static_cast<int32_t>(::getpid());
    s.threads = static_cast<uint32_t>(options.threads);
    s.slots = slots;
    s.busy = busy.load();
    s.jobs_done = static_cast<uint64_t>(jobs_done.load() + jobs_failed.load());
    s.state = state;
    s.updated_unix_ms = UnixMs();
    s.ready_sessions = ready_sessions;
    return entities.status_writer.Write(s);
  }

  /// Re-reads the sessions of the matched Task writers (their QoS user_data) when the reader's
  /// match count changed or a RunSpec came or went, while a session waits for its Result
  /// writer's match, or always with force. A session is ready when its Task writer is matched
  /// and the Result writer of its run (the run whose RunSpec names it) has matched a reader.
  /// True when the ready set changed: the status must be rewritten at once, for a coordinator
  /// waits for its session before it sends a task.
  bool RefreshReadySessions(bool force) {
    auto count = entities.task_reader.MatchedWriterCount();  // also re-arms the waitset's condition
    if (!count.ok()) {
      spdlog::warn("worker {}: {}", options.name, count.status().message());
      return false;
    }
    if (!force && !specs_changed && !awaiting_results && *count == ready_count) return false;
    specs_changed = false;
    awaiting_results = false;
    auto data = entities.task_reader.MatchedWriterUserData();
    if (!data.ok()) {
      spdlog::warn("worker {}: {}", options.name, data.status().message());
      return false;
    }
    ready_count = *count;
    std::set<uint64_t> matched;
    for (const std::string& d : *data) {
      // Writers without a session (not a dptune coordinator's) are ignored.
      if (auto session = dds::ParseSessionUserData(d); session.ok()) matched.insert(*session);
    }
    std::vector<uint64_t> sessions;
    for (const auto& [run_id, spec] : specs) {
      if (matched.count(spec->session) == 0) continue;
      // Results written before the run's Result writer has matched the coordinator's reader
      // are lost (volatile); the reader carries its session (user data): a dead coordinator's
      // reader, matched until its lease expires, does not count for the new one.
      std::string error;
      const std::shared_ptr<RunChannel> channel = ChannelFor(run_id, &error);
      bool result_path = false;
      if (channel) {
        auto readers = channel->writer.MatchedReaderUserData();
        if (readers.ok()) {
          const std::string want = dds::SessionUserData(spec->session);
          result_path = std::find(readers->begin(), readers->end(), want) != readers->end();
        }
      } else {
        spdlog::debug("worker {}: run {}: {}", options.name, run_id, error);
      }
      if (result_path) {
        sessions.push_back(spec->session);
      } else {
        awaiting_results = true;
      }
    }
    std::sort(sessions.begin(), sessions.end());
    sessions.erase(std::unique(sessions.begin(), sessions.end()), sessions.end());
    if (sessions.size() > messages::kMaxReadySessions) {
      if (!logged_ready_overflow) {
        spdlog::warn("worker {}: {} coordinators' task writers matched; WorkerStatus confirms "
                     "only {} (the others send no task here)",
                     options.name, sessions.size(), messages::kMaxReadySessions);
        logged_ready_overflow = true;
      }
      sessions.resize(messages::kMaxReadySessions);
    }
    if (sessions == ready_sessions) return false;
    ready_sessions = std::move(sessions);
    spdlog::debug("worker {}: {} coordinator session(s) matched", options.name,
                  ready_sessions.size());
    return true;
  }

  // ---- specs ----

  std::shared_ptr<RunChannel> ChannelFor(const std::string& run_id, std::string* error) {
    auto it = channels.find(run_id);
    if (it != channels.end()) return it->second;
    auto publisher = participant.CreatePublisher({dds::RunPartition(run_id)});
    if (!publisher.ok()) {
      *error = publisher.status().message();
      return nullptr;
    }
    // The worker's name in the writer's user data: the coordinator finds it on the writers its
    // Result reader has matched (the Result side of the handshake, docs/dds.md "Handshake").
    dds::Qos qos = dds::ResultWriterQos(kResultDepth);
    if (Status s = dds::WithUserData(qos, options.name); !s.ok()) {
      *error = s.message();
      return nullptr;
    }
    auto writer = messages::ResultWriter::Create(*publisher, entities.result_topic, qos);
    if (!writer.ok()) {
      *error = writer.status().message();
      return nullptr;
    }
    auto channel = std::shared_ptr<RunChannel>(
        new RunChannel{std::move(*publisher), std::move(*writer), {}});
    if (auto spec = specs.find(run_id); spec != specs.end()) channel->session = spec->second->session;
    channels.emplace(run_id, channel);
    return channel;
  }

  std::shared_ptr<RunEpisodes> Load(const messages::RunSpecMessage& s) {
    auto spec = std::make_shared<RunEpisodes>();
    spec->run_id = s.run_id;
    spec->hash = s.spec_hash;
    spec->session = s.session;
    spec->created_unix_ms = s.created_unix_ms;
    const std::string source = "run " + s.run_id;
    if (s.protocol != messages::kProtocol) {
      spec->error = source + ": " + messages::VersionMismatch("its coordinator", s.protocol);
      return spec;
    }
    auto setup = DecodeRunSetup(s.config, source);
    if (!setup.ok()) {
      spec->error = setup.status().message();
    } else if (setup->config_hash != s.spec_hash) {
      spec->error = source + ": RunSpec config hash " + std::to_string(setup->config_hash) +
                    " differs from its spec_hash " + std::to_string(s.spec_hash);
    } else if (setup->search.size() > messages::kMaxGains) {
      spec->error = source + ": " + std::to_string(setup->search.size()) +
                    " search parameters; a task carries 1.." + std::to_string(messages::kMaxGains);
    } else {
      spec->episodes = setup->ScenarioEpisodes();
      spec->bound_on = setup->bound_on();
      spec->names = std::move(setup->names);
    }
    return spec;
  }

  bool Serves(const std::string& run_id) const {
    return options.run_id.empty() || run_id == options.run_id;
  }

  void OnSpec(const messages::RunSpecMessage& s) {
    specs_changed = true;  // a session to confirm (ready_sessions), or a new one of the run
    if (auto known = specs.find(s.run_id);
        known != specs.end() && known->second->hash == s.spec_hash) {
      // The same spec (same hash, so the same config) from a new coordinator process of the run
      // (restarted with --resume): the parsed spec serves its tasks as well. When it is newer
      // than the one known, the old process is gone: its work that has not started is dropped
      // (the new one refuses results of another session). A late joiner may get the dead
      // process's transient-local sample after the new one's: older samples change nothing.
      if (known->second->session == s.session ||
          s.created_unix_ms < known->second->created_unix_ms) {
        return;
      }
      const uint64_t old_session = known->second->session;
      auto renewed = std::make_shared<RunEpisodes>(*known->second);
      renewed->session = s.session;
      renewed->created_unix_ms = s.created_unix_ms;
      known->second = std::move(renewed);
      DropStaleWork(s.run_id, old_session, s.session);
      return;
    }
    auto spec = Load(s);
    if (spec->error.empty()) {
      ++specs_loaded;
      spdlog::info("worker {}: run {} (spec {:016x}, {} gains)", options.name, s.run_id,
                   s.spec_hash, spec->names.size());
    } else {
      ++specs_rejected;
      spdlog::warn("worker {}: rejected the spec of run {}: {}", options.name, s.run_id,
                   spec->error);
    }
    // Only the latest spec of a run is kept (a restarted coordinator may change it).
    specs[s.run_id] = std::move(spec);
    if (auto c = channels.find(s.run_id); c != channels.end()) c->second->session = s.session;
  }

  /// Drops the parked tasks of run_id that `old_session` issued and marks the run's channel with
  /// the new session, so that queued jobs of the old one are not run (Batch): a newer coordinator
  /// process of the run took over, the one that sent them is gone.
  void DropStaleWork(const std::string& run_id, uint64_t old_session, uint64_t new_session) {
    if (auto c = channels.find(run_id); c != channels.end()) c->second->session = new_session;
    size_t dropped = 0;
    for (auto it = parked.begin(); it != parked.end();) {
      if (it->task.run_id == run_id && it->task.session == old_session) {
        dropped += it->task.jobs.size();
        it = parked.erase(it);
      } else {
        ++it;
      }
    }
    jobs_stale += static_cast<int64_t>(dropped);
    LogStale();
  }

  void LogStale() {
    const int64_t stale = jobs_stale.load();
    if (stale == stale_logged) return;
    spdlog::info("worker {}: a run has a new coordinator; dropped {} job(s) of the old one so far",
                 options.name, stale);
    stale_logged = stale;
  }

  void OnSpecGone(const std::string& run_id) {
    specs_changed = true;
    specs.erase(run_id);
    channels.erase(run_id);  // tasks in hand keep their channel alive
    spdlog::info("worker {}: run {} ended", options.name, run_id);
  }

  void OnLegacySpec(const std::string& run_id) {
    if (!warned_legacy.insert(run_id).second) return;
    spdlog::warn("worker {}: run {}: {}; this worker does not serve it", options.name, run_id,
                 messages::VersionMismatch("its coordinator", 1));
  }

  // ---- tasks ----

  /// Answers every job of t with RESULT_ERROR and why, without running any.
  void AnswerWithError(const messages::TaskMessage& t, const std::shared_ptr<RunChannel>& channel,
                       const std::string& error) {
    messages::ResultMessage r = ResultFor(t);
    r.detail = error;
    for (size_t i = 0; i < t.jobs.size(); ++i) r.results.push_back(ErrorEntry(t, i));
    jobs_failed.fetch_add(static_cast<int64_t>(t.jobs.size()));
    if (Status s = channel->writer.Write(r); !s.ok()) {
      spdlog::warn("worker {}: result of task {}: {}", options.name, t.task_id, s.message());
    }
  }

  messages::ResultMessage ResultFor(const messages::TaskMessage& t) const {
    messages::ResultMessage r;
    r.run_id = t.run_id;
    r.worker_id = options.name;
    r.task_id = t.task_id;
    r.spec_hash = t.spec_hash;
    r.session = t.session;
    return r;
  }

  static messages::ResultMessage::Entry ErrorEntry(const messages::TaskMessage& t, size_t i) {
    messages::ResultMessage::Entry e;
    e.job_id = t.jobs[i].job_id;
    e.attempt = t.jobs[i].attempt;
    e.status = JobStatus::kError;
    e.cost = e.ise = e.iae = e.itae = e.effort = std::numeric_limits<double>::infinity();
    const auto gains = t.GainsOf(i);
    e.gains_hash = messages::GainsHash(gains.data(), gains.size());
    return e;
  }

  /// Takes the task into the pool; false when its spec is not known yet.
  bool Accept(const messages::TaskMessage& t) {
    auto spec_it = specs.find(t.run_id);
    if (spec_it == specs.end() || spec_it->second->hash != t.spec_hash) return false;
    const std::shared_ptr<const RunEpisodes> spec = spec_it->second;
    // (t.session is not checked against the spec's: the hash fixes the config, and the
    // coordinator refuses results of another session; the worker only echoes it.)
    std::string error;
    std::shared_ptr<RunChannel> channel = ChannelFor(t.run_id, &error);
    if (!channel) {
      spdlog::error("worker {}: run {}: {}", options.name, t.run_id, error);
      ++tasks_dropped;
      return true;
    }
    if (!spec->error.empty()) {
      AnswerWithError(t, channel, spec->error);
      return true;
    }
    if (t.dimension != spec->names.size()) {
      AnswerWithError(t, channel, "task " + std::to_string(t.task_id) + ": " +
                                      std::to_string(t.dimension) + " gains, the run's search "
                                      "space has " + std::to_string(spec->names.size()));
      return true;
    }
    for (const messages::TaskMessage::Job& j : t.jobs) {
      if (j.scenario >= spec->episodes.size()) {
        AnswerWithError(t, channel, "task " + std::to_string(t.task_id) + ": scenario " +
                                        std::to_string(j.scenario) + ", the run has " +
                                        std::to_string(spec->episodes.size()));
        return true;
      }
    }
    auto batch = std::make_shared<Batch>();
    batch->spec = spec;
    batch->channel = std::move(channel);
    batch->result = ResultFor(t);
    batch->result.results.resize(t.jobs.size());
    batch->remaining = t.jobs.size();
    batch->task = t;
    busy.fetch_add(static_cast<uint32_t>(t.jobs.size()));
    // One pool item per thread the batch can use, each taking the next group of jobs until none
    // is left: a batch of 64 cheap jobs costs a few hand-offs, not 64, and a group's episodes
    // run in SIMD lanes (EvaluateCandidates).
    const size_t jobs = t.jobs.size();
    const size_t group = CandidateGroupSize(jobs, static_cast<size_t>(pool.threads()));
    const size_t items = std::min<size_t>((jobs + group - 1) / group,
                                          static_cast<size_t>(pool.threads()));
    for (size_t n = 0; n < items; ++n) {
      pool.Submit([this, batch, group, jobs] {
        for (size_t i = batch->next.fetch_add(group); i < jobs; i = batch->next.fetch_add(group)) {
          RunJobs(*batch, i, std::min(jobs, i + group));
        }
      });
    }
    return true;
  }

  void OnTask(Expected<messages::TaskMessage> task) {
    ++tasks_received;
    if (task.ok()) spdlog::trace("worker {}: task {} arrived", options.name, task->task_id);
    if (!task.ok()) {
      ++tasks_dropped;
      spdlog::warn("worker {}: dropped a malformed task: {}", options.name,
                   task.status().message());
      return;
    }
    const messages::TaskMessage& t = *task;
    if (t.worker_id != options.name) {
      ++tasks_dropped;
      if (!logged_foreign_task) {
        spdlog::warn("worker {}: dropped a task addressed to '{}'", options.name, t.worker_id);
        logged_foreign_task = true;
      }
      return;
    }
    if (Accept(t)) return;
    parked.push_back({std::move(*task), Clock::now()});
  }

  void RetryParked() {
    const auto now = Clock::now();
    for (auto it = parked.begin(); it != parked.end();) {
      if (Accept(it->task)) {
        it = parked.erase(it);
        continue;
      }
      if (now - it->since > kSpecPatience) {
        std::string error;
        auto channel = ChannelFor(it->task.run_id, &error);
        if (channel) {
          AnswerWithError(it->task, channel,
                          "no RunSpec for run " + it->task.run_id + " with spec hash " +
                              std::to_string(it->task.spec_hash));
        } else {
          ++tasks_dropped;
        }
        it = parked.erase(it);
        continue;
      }
      ++it;
    }
  }

  // ---- the pool's threads ----

  // Jobs [begin, end) of a batch; the last group to finish answers the task.
  void RunJobs(Batch& b, size_t begin, size_t end) {
    std::vector<std::span<const double>> gains(end - begin);
    std::vector<size_t> live;  // the jobs someone still wants
    for (size_t i = begin; i < end; ++i) {
      const messages::TaskMessage::Job& job = b.task.jobs[i];
      gains[i - begin] = b.task.GainsOf(i);
      messages::ResultMessage::Entry& e = b.result.results[i];
      e.job_id = job.job_id;
      e.attempt = job.attempt;
      e.gains_hash = messages::GainsHash(gains[i - begin].data(), gains[i - begin].size());
      if (b.channel->session.load() != b.task.session) {
        // A newer coordinator of the run took over: nobody wants this job any more.
        jobs_stale.fetch_add(1);
        e = ErrorEntry(b.task, i);
      } else {
        live.push_back(i);
      }
    }
    const auto start = Clock::now();
    std::vector<EpisodeOutcome> outcomes;
    if (options.episode) {
      for (size_t i : live) {
        const CostBound bound{b.task.jobs[i].cost_bound, b.spec->bound_on};
        outcomes.push_back(options.episode(b.spec->episodes[b.task.jobs[i].scenario],
                                           b.spec->names, gains[i - begin], bound));
      }
    } else {
      std::vector<CandidateJob> candidates;
      for (size_t i : live) {
        const messages::TaskMessage::Job& job = b.task.jobs[i];
        candidates.push_back({&b.spec->episodes[job.scenario], gains[i - begin],
                              {job.cost_bound, b.spec->bound_on}});
      }
      outcomes = EvaluateCandidates(b.spec->names, candidates);
    }
    // The group's time, shared by its jobs (they ran together in lanes).
    const auto elapsed_us =
        std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count();
    const auto per_job_us = static_cast<uint64_t>(
        std::max<int64_t>(elapsed_us, 0) / std::max<int64_t>(1, static_cast<int64_t>(live.size())));
    for (size_t k = 0; k < live.size(); ++k) {
      const EpisodeOutcome& c = outcomes[k];
      messages::ResultMessage::Entry& e = b.result.results[live[k]];
      e.status = ToJobStatus(c.status);
      e.cost = c.cost;
      e.ise = c.ise;
      e.iae = c.iae;
      e.itae = c.itae;
      e.effort = c.effort;
      e.violation = c.violation;
      e.rhs_evaluations = static_cast<uint64_t>(std::max<int64_t>(c.rhs_evaluations, 0));
      e.elapsed_us = per_job_us;
      jobs_done.fetch_add(1);
    }
    const size_t count = end - begin;
    if (b.remaining.fetch_sub(count) != count) return;
    // The last job of the task: answer it whole (unless all of it is stale).
    busy.fetch_sub(static_cast<uint32_t>(b.task.jobs.size()));
    if (b.channel->session.load() != b.task.session) return;
    // Result instances (run, worker) are not unregistered: they go with the run's writer when its
    // RunSpec is disposed.
    if (Status s = b.channel->writer.Write(b.result); !s.ok()) {
      spdlog::warn("worker {}: result of task {}: {}", options.name, b.task.task_id, s.message());
    }
    spdlog::trace("worker {}: answered task {}", options.name, b.task.task_id);
  }

  // ---- main loop ----

  Status Take() {
    auto specs_taken = entities.spec_reader.Take(
        [&](Expected<messages::RunSpecMessage> s, const dds::SampleMeta& meta) {
          if (meta.instance_state != dds::InstanceState::kAlive) return;
          if (s.ok() && !Serves(s->run_id)) return;
          if (!s.ok()) {
            ++specs_rejected;
            spdlog::warn("worker {}: dropped a malformed RunSpec: {}", options.name,
                         s.status().message());
            return;
          }
          OnSpec(*s);
        },
        [&](const messages::RunSpecMessage::Key& key, const dds::SampleMeta&) {
          if (Serves(key.run_id)) OnSpecGone(key.run_id);
        });
    if (!specs_taken.ok()) return specs_taken.status();
    if (entities.legacy_reader) {
      (void)entities.legacy_reader->Take(
          [&](Expected<messages::LegacyRunSpecMessage> s, const dds::SampleMeta& meta) {
            if (s.ok() && meta.instance_state == dds::InstanceState::kAlive && Serves(s->run_id)) {
              OnLegacySpec(s->run_id);
            }
          },
          [](const messages::LegacyRunSpecMessage::Key&, const dds::SampleMeta&) {});
    }
    if (!parked.empty()) RetryParked();
    auto tasks_taken = entities.task_reader.Take(
        [&](Expected<messages::TaskMessage> t, const dds::SampleMeta&) { OnTask(std::move(t)); },
        [](const messages::TaskMessage::Key&, const dds::SampleMeta&) {});
    if (!tasks_taken.ok()) return tasks_taken.status();
    return Status::Ok();
  }

  Status Run() {
    auto last_status = Clock::now() - options.status_period;
    bool leaving = false;
    Clock::time_point leave_start, last_task = Clock::now();
    spdlog::info("worker {} on {}: {} thread(s), {} slot(s)", options.name, host, options.threads,
                 slots);
    for (;;) {
      const int64_t before = tasks_received;
      if (Status s = Take(); !s.ok()) return s;
      if (tasks_received != before || !parked.empty()) last_task = Clock::now();
      LogStale();
      const auto now = Clock::now();
      if (!leaving && options.stop_requested != nullptr && options.stop_requested->load()) {
        leaving = true;
        leave_start = now;
        last_task = now;
        spdlog::info("worker {}: leaving after {} job(s) in hand", options.name, busy.load());
        last_status = now - options.status_period;  // announce LEAVING at once
      }
      // A new (or lost) coordinator's Task writer: announce it now, not at the next heartbeat.
      const bool heartbeat = now - last_status >= options.status_period;
      if (RefreshReadySessions(heartbeat) || heartbeat) {
        const auto state = leaving ? messages::WorkerState::kLeaving
                                   : (busy.load() > 0 ? messages::WorkerState::kBusy
                                                      : messages::WorkerState::kIdle);
        if (Status s = WriteStatus(state); !s.ok()) {
          spdlog::warn("worker {}: status: {}", options.name, s.message());
        }
        last_status = now;
      }
      if (leaving && busy.load() == 0 && parked.empty() &&
          (now - last_task >= kLeaveQuiet || now - leave_start >= kLeaveMax)) {
        break;
      }
      if (leaving && now - leave_start >= kLeaveMax) break;
      auto fired = entities.waitset.Wait(leaving ? 20ms : 50ms);
      if (!fired.ok()) return fired.status();
    }
    if (Status s = entities.status_writer.Dispose({options.name}); !s.ok()) {
      spdlog::warn("worker {}: dispose status: {}", options.name, s.message());
    }
    spdlog::info("worker {}: left after {} job(s)", options.name,
                 jobs_done.load() + jobs_failed.load());
    return Status::Ok();
  }
};

Expected<std::unique_ptr<WorkerNode>> WorkerNode::Create(const dds::Participant& participant,
                                                         WorkerNodeOptions options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (options.name.empty()) options.name = DefaultWorkerName();
  auto entities = Entities::Create(participant, options.name);
  if (!entities.ok()) return entities.status();
  auto impl = std::make_unique<Impl>(participant, std::move(options), std::move(*entities));
  impl->host = Hostname();
  impl->slots = impl->options.slots > 0 ? static_cast<uint32_t>(impl->options.slots)
                                        : DefaultSlots(impl->options.threads);
  return std::unique_ptr<WorkerNode>(new WorkerNode(std::move(impl)));
}

WorkerNode::WorkerNode(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WorkerNode::~WorkerNode() = default;

Status WorkerNode::Run() { return impl_->Run(); }

const std::string& WorkerNode::name() const { return impl_->options.name; }

WorkerNodeStats WorkerNode::stats() const {
  WorkerNodeStats s;
  s.jobs_done = impl_->jobs_done.load();
  s.jobs_failed = impl_->jobs_failed.load();
  s.tasks_dropped = impl_->tasks_dropped;
  s.jobs_stale = impl_->jobs_stale.load();
  s.specs_loaded = impl_->specs_loaded;
  s.specs_rejected = impl_->specs_rejected;
  return s;
}

}  // namespace dptune
