#include "coordinator/dds_evaluator.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "common/field_error.hpp"
#include "common/dds/messages/legacy.hpp"
#include "common/dds/messages/limits.hpp"
#include "common/dds/messages/result.hpp"
#include "common/dds/messages/run_spec.hpp"
#include "common/dds/messages/task.hpp"
#include "common/dds/messages/worker_status.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/waitset.hpp"
#include "common/logging.hpp"
#include "coordinator/dds/worker_registry.hpp"

namespace dptune {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
using scheduling::RegistryEvent;

constexpr intptr_t kResultToken = 1;
constexpr intptr_t kWorkerToken = 2;
/// The Task writer's history per instance (run, worker): at least the scheduler's open tasks per
/// worker, so that KEEP_LAST never replaces a task the worker has not acknowledged.
constexpr int kTasksPerWorker = dds::kTaskDepth;  // open tasks per worker = the writer depth

int64_t UnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A random, non-zero id of this coordinator process (its incarnation of the run).
uint64_t NewSession() {
  std::random_device device;
  uint64_t s = 0;
  while (s == 0) s = (static_cast<uint64_t>(device()) << 32) ^ device();
  return s;
}

std::string Hex(uint64_t v) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(v));
  return hex;
}

/// One worker's task path: a publisher in its partition and a Task writer carrying the session.
struct WorkerChannel {
  dds::Publisher publisher;
  messages::TaskWriter writer;
};

/// The DDS entities of one coordinator session.
struct Entities {
  messages::TopicOf<messages::TaskMessage> task_topic;
  messages::TopicOf<messages::ResultMessage> result_topic;
  messages::TopicOf<messages::WorkerStatusMessage> worker_topic;
  messages::TopicOf<messages::RunSpecMessage> spec_topic;
  dds::Publisher spec_publisher;
  dds::Subscriber run_subscriber;      // RunPartition(run): results
  dds::Subscriber default_subscriber;  // worker status
  messages::RunSpecWriter spec_writer;
  messages::ResultReader result_reader;
  messages::WorkerStatusReader worker_reader;
  // Protocol-1 workers, only to say that they cannot serve this run (absent when the domain's
  // access control does not grant the old topic).
  std::optional<messages::TopicOf<messages::LegacyWorkerStatusMessage>> legacy_topic;
  std::optional<messages::LegacyWorkerStatusReader> legacy_reader;
  dds::WaitSet waitset;

  static Expected<Entities> Create(const dds::Participant& p, const std::string& run_id,
                                   uint64_t session);
};

#define DPTUNE_TRY_ASSIGN(var, expr)          \
  auto var##_or = (expr);                     \
  if (!var##_or.ok()) return var##_or.status(); \
  auto& var = *var##_or

Expected<Entities> Entities::Create(const dds::Participant& p, const std::string& run_id,
                                    uint64_t session) {
  DPTUNE_TRY_ASSIGN(task_topic, messages::CreateTopic<messages::TaskMessage>(p));
  DPTUNE_TRY_ASSIGN(result_topic, messages::CreateTopic<messages::ResultMessage>(p));
  DPTUNE_TRY_ASSIGN(worker_topic, messages::CreateTopic<messages::WorkerStatusMessage>(p));
  DPTUNE_TRY_ASSIGN(spec_topic, messages::CreateTopic<messages::RunSpecMessage>(p));
  DPTUNE_TRY_ASSIGN(spec_publisher, p.CreatePublisher());
  DPTUNE_TRY_ASSIGN(run_subscriber, p.CreateSubscriber({dds::RunPartition(run_id)}));
  DPTUNE_TRY_ASSIGN(default_subscriber, p.CreateSubscriber());
  DPTUNE_TRY_ASSIGN(spec_writer, messages::RunSpecWriter::Create(spec_publisher, spec_topic,
                                                                 dds::RunSpecQos()));
  // The session in the Result reader's user data: a worker confirms the session once its Result
  // writer has matched this reader (the Result path of the handshake).
  dds::Qos result_qos = dds::ResultReaderQos();
  if (Status s = dds::WithUserData(result_qos, dds::SessionUserData(session)); !s.ok()) return s;
  DPTUNE_TRY_ASSIGN(result_reader,
                    messages::ResultReader::Create(run_subscriber, result_topic, result_qos));
  DPTUNE_TRY_ASSIGN(worker_reader, messages::WorkerStatusReader::Create(
                                       default_subscriber, worker_topic,
                                       dds::WorkerStatusReaderQos()));
  DPTUNE_TRY_ASSIGN(waitset, dds::WaitSet::Create(p));
  Entities e{std::move(task_topic),       std::move(result_topic),  std::move(worker_topic),
             std::move(spec_topic),       std::move(spec_publisher), std::move(run_subscriber),
             std::move(default_subscriber), std::move(spec_writer), std::move(result_reader),
             std::move(worker_reader),    std::nullopt,             std::nullopt,
             std::move(waitset)};
  if (auto topic = messages::CreateTopic<messages::LegacyWorkerStatusMessage>(p); topic.ok()) {
    e.legacy_topic.emplace(std::move(*topic));
    auto reader = messages::LegacyWorkerStatusReader::Create(
        e.default_subscriber, *e.legacy_topic, dds::WorkerStatusReaderQos());
    if (reader.ok()) e.legacy_reader.emplace(std::move(*reader));
  }
  if (Status s = e.waitset.AttachReader(e.result_reader, kResultToken); !s.ok()) return s;
  if (Status s = e.waitset.AttachReader(e.worker_reader, kWorkerToken); !s.ok()) return s;
  if (e.legacy_reader) {
    if (Status s = e.waitset.AttachReader(*e.legacy_reader, kWorkerToken); !s.ok()) return s;
  }
  return e;
}

#undef DPTUNE_TRY_ASSIGN

}  // namespace

std::string DdsStats::ToJson() const {
  const scheduling::SchedulerStats& s = scheduler;
  nlohmann::json j;
  j["session"] = Hex(session);
  j["tasks_issued"] = s.tasks_issued;
  j["first_issues"] = s.first_issues;
  j["batches_issued"] = s.batches_issued;
  j["jobs_per_batch"] =
      s.batches_issued > 0 ? static_cast<double>(s.tasks_issued) / s.batches_issued : 0.0;
  j["reissued_lost"] = s.reissued_lost;
  j["reissued_deadline"] = s.reissued_deadline;
  j["reissued_error"] = s.reissued_error;
  j["reissued"] = s.reissued();
  j["write_errors"] = s.write_errors;
  j["results_received"] = s.results_received;
  j["answered"] = s.answered;
  j["results_accepted"] = s.results_accepted;
  j["duplicates"] = s.duplicates;
  j["late"] = s.late;
  j["error_answers"] = s.error_answers;
  j["workers_seen"] = workers_seen;
  j["workers_lost"] = workers_lost;
  j["worker_status_dropped"] = worker_status_dropped;
  j["mean_job_ms"] = mean_job_s * 1e3;
  j["job_time_dispersion"] = job_time_dispersion;
  j["one_round_dispatches"] = s.one_round_dispatches;
  j["dropped_total"] = s.dropped_total();
  j["dropped"] = nlohmann::json::object();
  for (const auto& [reason, count] : s.dropped) j["dropped"][reason] = count;
  j["accepted_by_worker"] = nlohmann::json::object();
  for (const auto& [worker, count] : s.accepted_by_worker) j["accepted_by_worker"][worker] = count;
  return j.dump(2) + "\n";
}

Status DdsEvaluatorOptions::Validate() const {
  if (Status s = CheckFieldAtLeast("--min-workers", min_workers, 0); !s.ok()) return s;
  if (Status s = CheckFieldAtLeast("--max-attempts", max_attempts, 1); !s.ok()) return s;
  if (Status s = CheckFieldAtLeast("--task-timeout [ms]", task_timeout.count(), 0); !s.ok()) {
    return s;
  }
  if (Status s = CheckFieldInRange("--max-batch", max_batch, 1, messages::kMaxBatch); !s.ok()) {
    return s;
  }
  if (run_id.empty() || run_id.size() > messages::kMaxId) {
    return InvalidArgument("run id '" + run_id + "': must have 1.." +
                           std::to_string(messages::kMaxId) + " characters");
  }
  if (Status s = dds::ValidatePartitionName(dds::RunPartition(run_id)); !s.ok()) {
    return InvalidArgument("run id '" + run_id + "': " + s.message());
  }
  return Status::Ok();
}

struct DdsEvaluator::Impl {
  Impl(const dds::Participant& p, DdsEvaluatorOptions o, Entities e, uint64_t s,
       scheduling::TaskScheduler::Identity identity, scheduling::TaskScheduler::Options so)
      : participant(p),
        options(std::move(o)),
        entities(std::move(e)),
        session(s),
        registry({s, options.run_id}),
        scheduler(std::move(identity), so) {}

  const dds::Participant& participant;
  DdsEvaluatorOptions options;
  Entities entities;
  uint64_t session;
  scheduling::WorkerRegistry registry;
  scheduling::TaskScheduler scheduler;
  std::map<std::string, WorkerChannel> channels;  // by worker id
  std::set<uint64_t> logged_senders;  // writers already logged for a bad sample
  int64_t workers_lost = 0;
  int64_t worker_status_dropped = 0;
  bool started = false;
  Clock::time_point last_tick{};
  messages::RunSpecMessage spec;  // as written at Create
  Clock::time_point last_announce{};

  // The RunSpec again, while no worker takes this session's tasks. A second coordinator of the
  // run id (one that could not see this one when it started, or a forged writer) replaces the
  // spec at the workers and withdraws it (dispose) when it ends, which leaves them without the
  // run: writing it again brings them back. Workers ignore it while they hold a newer spec of
  // the run (RunSpec.created_unix_ms), so two live coordinators do not take turns.
  void ReannounceSpec(Clock::time_point now) {
    if (now - last_announce < options.reannounce_interval) return;
    last_announce = now;
    if (Status s = entities.spec_writer.Write(spec); !s.ok()) {
      spdlog::warn("run {}: RunSpec: {}", options.run_id, s.message());
      return;
    }
    spdlog::debug("run {}: RunSpec written again (no worker takes this session's tasks)",
                  options.run_id);
  }

  // ---- workers ----

  void Apply(const std::vector<RegistryEvent>& events) {
    for (const RegistryEvent& e : events) {
      switch (e.kind) {
        case RegistryEvent::Kind::kJoined: OpenChannel(e.worker); break;
        case RegistryEvent::Kind::kReady:
          spdlog::debug("run {}: worker {} is ready", options.run_id, e.worker);
          scheduler.SetWorker(e.worker, e.threads, e.slots);
          break;
        case RegistryEvent::Kind::kCapacity: scheduler.SetWorker(e.worker, e.threads, e.slots); break;
        case RegistryEvent::Kind::kPaused: scheduler.PauseWorker(e.worker); break;
        case RegistryEvent::Kind::kLost: {
          const size_t held = scheduler.RemoveWorker(e.worker);
          spdlog::info("run {}: worker {} {} with {} job(s) in hand", options.run_id, e.worker,
                       scheduling::ToString(e.loss), held);
          if (held > 0 || !e.was_leaving) ++workers_lost;
          channels.erase(e.worker);  // deletes its writer (WriterLingerDuration 0 here)
          break;
        }
        case RegistryEvent::Kind::kInfo: spdlog::info("{}", e.text); break;
        case RegistryEvent::Kind::kWarning: spdlog::warn("{}", e.text); break;
      }
    }
  }

  void OpenChannel(const std::string& id) {
    if (channels.count(id) != 0) return;
    auto publisher = participant.CreatePublisher({dds::WorkerPartition(id)});
    if (!publisher.ok()) {
      spdlog::warn("run {}: worker {}: {}", options.run_id, id, publisher.status().message());
      return;
    }
    // The session in the writer's user data: the worker confirms it (ready_sessions) once its
    // Task reader has matched this writer.
    dds::Qos qos = dds::TaskWriterQos(kTasksPerWorker);
    if (Status s = dds::WithUserData(qos, dds::SessionUserData(session)); !s.ok()) {
      spdlog::warn("run {}: {}", options.run_id, s.message());
      return;
    }
    auto writer = messages::TaskWriter::Create(*publisher, entities.task_topic, qos);
    if (!writer.ok()) {
      spdlog::warn("run {}: worker {}: {}", options.run_id, id, writer.status().message());
      return;
    }
    channels.emplace(id, WorkerChannel{std::move(*publisher), std::move(*writer)});
  }

  void PumpWorkers(Clock::time_point now) {
    auto n = entities.worker_reader.Take(
        [&](Expected<messages::WorkerStatusMessage> s, const dds::SampleMeta& meta) {
          if (meta.instance_state != dds::InstanceState::kAlive) return;
          if (!s.ok()) {
            ++worker_status_dropped;
            LogDrop("worker_status", "?", meta.publication_handle, s.status().message());
            return;
          }
          Apply(registry.OnStatus(*s, meta.publication_handle, now));
        },
        [&](const messages::WorkerStatusMessage::Key& key, const dds::SampleMeta& meta) {
          Apply(registry.OnGone(key.worker_id, meta.instance_state == dds::InstanceState::kDisposed
                                                   ? scheduling::LossReason::kGone
                                                   : scheduling::LossReason::kNoWriters));
        });
    if (!n.ok()) spdlog::warn("run {}: {}", options.run_id, n.status().message());
    if (entities.legacy_reader) {
      (void)entities.legacy_reader->Take(
          [&](Expected<messages::LegacyWorkerStatusMessage> s, const dds::SampleMeta&) {
            if (s.ok()) Apply(registry.OnLegacyWorker(s->worker_id, s->host, s->pid));
          },
          [](const messages::LegacyWorkerStatusMessage::Key&, const dds::SampleMeta&) {});
    }
    // The handshake: matches are polled only while some worker waits for one.
    for (const std::string& id : registry.AwaitingTaskPath()) {
      auto it = channels.find(id);
      if (it == channels.end()) continue;
      auto m = it->second.writer.MatchedReaders();
      if (m.ok() && *m > 0) Apply(registry.OnTaskPathMatched(id, now));
    }
    if (registry.AwaitingResultPath()) {
      auto data = entities.result_reader.MatchedWriterUserData();
      if (data.ok()) {
        Apply(registry.OnResultWriters(std::set<std::string>(data->begin(), data->end()), now));
      } else {
        spdlog::warn("run {}: {}", options.run_id, data.status().message());
      }
    }
    Apply(registry.Tick(now));
  }

  // ---- results ----

  void LogDrop(const std::string& reason, const std::string& sender, uint64_t publication,
               const std::string& what) {
    if (logged_senders.insert(publication).second) {
      spdlog::warn("run {}: dropped an invalid sample from '{}' ({}: {}); further bad samples "
                   "from this writer are counted, not logged",
                   options.run_id, sender, reason, what);
    }
  }

  void PumpResults(Clock::time_point now) {
    auto n = entities.result_reader.Take(
        [&](Expected<messages::ResultMessage> r, const dds::SampleMeta& meta) {
          if (!r.ok()) {
            const std::string_view reason = messages::DecodeFailureReason(r.status());
            scheduler.OnUndecodable(reason);
            LogDrop(std::string(reason), "?", meta.publication_handle, r.status().message());
            return;
          }
          spdlog::trace("run {}: result of task {} from {} ({} jobs)", options.run_id, r->task_id,
                        r->worker_id, r->results.size());
          for (const scheduling::Drop& d : scheduler.OnResult(*r, now)) {
            LogDrop(d.reason, d.worker, meta.publication_handle, d.detail);
          }
        },
        [](const messages::ResultMessage::Key&, const dds::SampleMeta&) {});
    if (!n.ok()) spdlog::warn("run {}: {}", options.run_id, n.status().message());
  }

  void CheckDeadlines(Clock::time_point now) {
    // Deadlines are seconds long: a scan every 20 ms is plenty.
    if (now - last_tick < 20ms) return;
    last_tick = now;
    for (const scheduling::Expiry& x : scheduler.Tick(now)) {
      spdlog::warn("run {}: task {} ({} job(s)) on worker {} passed its deadline", options.run_id,
                   x.task_id, x.jobs, x.worker);
    }
  }

  void Dispatch(Clock::time_point now) {
    scheduler.Dispatch(now, [&](const messages::TaskMessage& m) -> Status {
      auto it = channels.find(m.worker_id);
      if (it == channels.end()) return Unavailable("no task writer for worker " + m.worker_id);
      Status s = it->second.writer.Write(m);
      spdlog::trace("run {}: task {} to {} ({} jobs)", options.run_id, m.task_id, m.worker_id,
                    m.jobs.size());
      if (!s.ok()) {
        spdlog::warn("run {}: task {} to worker {}: {}", options.run_id, m.task_id, m.worker_id,
                     s.message());
      }
      return s;
    });
  }

  Status Wait(std::chrono::nanoseconds timeout) {
    auto fired = entities.waitset.Wait(timeout);
    return fired.ok() ? Status::Ok() : fired.status();
  }

  bool Interrupted() const {
    return options.stop_requested != nullptr && options.stop_requested->load();
  }

  Status WaitForMinWorkers() {
    auto last_log = Clock::now();
    last_announce = last_log;
    spdlog::info("run {}: waiting for {} worker(s)", options.run_id, options.min_workers);
    for (;;) {
      PumpWorkers(Clock::now());
      ReannounceSpec(Clock::now());
      if (registry.ReadyCount() >= options.min_workers) return Status::Ok();
      if (Interrupted()) {
        return Unavailable("run " + options.run_id + ": interrupted while waiting for workers");
      }
      if (Clock::now() - last_log >= options.idle_log_interval) {
        spdlog::info("run {}: {} of {} worker(s) so far, waiting{}", options.run_id,
                     registry.ReadyCount(), options.min_workers, WaitingNote());
        last_log = Clock::now();
      }
      if (Status s = Wait(20ms); !s.ok()) return s;
    }
  }

  // Why known workers take no task, for the waiting lines: "no live worker" alone misled while
  // a worker was alive but served another coordinator of the run id.
  std::string WaitingNote() const {
    const int others = registry.ServingOthers();
    const int not_ready = registry.KnownCount() - registry.ReadyCount() - others;
    std::string note;
    if (others > 0) {
      note = std::to_string(others) +
             " worker(s) on the domain serve other coordinators' sessions, not this one";
    }
    if (not_ready > 0) {
      note += (note.empty() ? "" : "; ") + std::to_string(not_ready) +
              fmt::format(" worker(s) on the domain are not ready for this session (its RunSpec "
                          "is written again every {:g} s)",
                          options.reannounce_interval.count() / 1e3);
    }
    return note.empty() ? note : " (" + note + ")";
  }

  Expected<std::vector<EpisodeOutcome>> Evaluate(std::span<const EvaluationJob> batch) {
    if (batch.empty()) return std::vector<EpisodeOutcome>();
    std::vector<scheduling::JobSpec> jobs;
    jobs.reserve(batch.size());
    for (const EvaluationJob& c : batch) {
      if (c.values.size() != scheduler_dimension) {
        return Internal("candidate with " + std::to_string(c.values.size()) +
                        " gains, expected " + std::to_string(scheduler_dimension));
      }
      jobs.push_back({c.values, static_cast<uint32_t>(c.scenario), c.cost_bound, c.bound_on});
    }
    if (!started) {
      if (Status s = WaitForMinWorkers(); !s.ok()) return s;
      started = true;
    }
    scheduler.StartGeneration(std::move(jobs));
    spdlog::trace("run {}: a generation of {} jobs", options.run_id, batch.size());
    auto idle_since = Clock::now();
    auto last_log = Clock::now() - options.idle_log_interval;
    for (;;) {
      const auto now = Clock::now();
      PumpWorkers(now);
      PumpResults(now);
      CheckDeadlines(now);
      if (scheduler.failure()) return *scheduler.failure();
      if (scheduler.GenerationDone()) break;
      Dispatch(now);
      const bool stuck = scheduler.Stuck();
      if (stuck && scheduler.AcceptingWorkers() == 0) {
        if (now - last_log >= options.idle_log_interval && now - idle_since >= 500ms) {
          spdlog::warn("run {}: no live worker; {} job(s) waiting{}", options.run_id,
                       scheduler.queued(), WaitingNote());
          last_log = now;
        }
        if (Interrupted()) {
          return Unavailable("run " + options.run_id +
                             ": interrupted while no worker was available");
        }
        if (now - idle_since >= options.reannounce_interval) ReannounceSpec(now);
      } else {
        idle_since = now;
      }
      // Short waits while a worker's handshake is in progress (its matches are polled) or the
      // queue is stuck; otherwise the waitset wakes on the next sample.
      const auto timeout = registry.AnyHandshakeInProgress() || stuck ? 10ms : 100ms;
      if (Status s = Wait(timeout); !s.ok()) return s;
    }
    spdlog::trace("run {}: generation done", options.run_id);
    return scheduler.TakeResults();
  }

  uint32_t scheduler_dimension = 0;
};

Expected<std::unique_ptr<DdsEvaluator>> DdsEvaluator::Create(const dds::Participant& participant,
                                                             const RunSetup& setup,
                                                             DdsEvaluatorOptions options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (setup.names.empty() || setup.names.size() > messages::kMaxGains) {
    return InvalidArgument(setup.source + ": " + std::to_string(setup.names.size()) +
                           " search parameters; DDS tasks carry 1.." +
                           std::to_string(messages::kMaxGains));
  }
  messages::RunSpecMessage spec;
  spec.run_id = options.run_id;
  spec.protocol = messages::kProtocol;
  spec.spec_hash = setup.config_hash;
  spec.config = setup.config_bytes;
  spec.created_unix_ms = UnixMs();
  if (spec.config.size() > messages::kMaxConfig) {
    return InvalidArgument(setup.source + ": the serialised config has " +
                           std::to_string(spec.config.size()) + " bytes; RunSpec carries at most " +
                           std::to_string(messages::kMaxConfig));
  }
  const uint64_t session = NewSession();
  spec.session = session;
  auto entities = Entities::Create(participant, options.run_id, session);
  if (!entities.ok()) return entities.status();

  scheduling::TaskScheduler::Identity identity;
  identity.run_id = options.run_id;
  identity.spec_hash = setup.config_hash;
  identity.session = session;
  identity.dimension = static_cast<uint32_t>(setup.names.size());
  scheduling::TaskScheduler::Options so;
  so.max_attempts = options.max_attempts;
  so.task_timeout = options.task_timeout;
  so.max_batch = static_cast<size_t>(options.max_batch);
  so.max_tasks_per_worker = kTasksPerWorker;
  if (Status s = so.Validate(); !s.ok()) return s;

  auto impl = std::make_unique<Impl>(participant, std::move(options), std::move(*entities),
                                     session, std::move(identity), so);
  impl->scheduler_dimension = static_cast<uint32_t>(setup.names.size());
  if (Status s = impl->entities.spec_writer.Write(spec); !s.ok()) return s;
  impl->spec = std::move(spec);
  spdlog::debug("run {}: session {}", impl->options.run_id, Hex(session));
  return std::unique_ptr<DdsEvaluator>(new DdsEvaluator(std::move(impl)));
}

DdsEvaluator::DdsEvaluator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

DdsEvaluator::~DdsEvaluator() {
  if (!impl_) return;
  // Dispose the RunSpec: workers drop the run's spec and result writer.
  (void)impl_->entities.spec_writer.Dispose({impl_->options.run_id});
}

Expected<std::vector<EpisodeOutcome>> DdsEvaluator::Evaluate(
    std::span<const EvaluationJob> jobs) {
  return impl_->Evaluate(jobs);
}

std::string DdsEvaluator::Describe() const {
  return "dds, domain " + std::to_string(impl_->participant.domain_id());
}

int DdsEvaluator::workers_alive() const { return impl_->registry.ReadyCount(); }

std::vector<messages::WorkerJobs> DdsEvaluator::jobs_by_worker() const {
  std::vector<messages::WorkerJobs> out;
  for (const auto& [worker, count] : impl_->scheduler.stats().accepted_by_worker) {
    out.push_back({worker, static_cast<uint64_t>(count)});
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.jobs_done > b.jobs_done;
  });
  return out;
}

DdsStats DdsEvaluator::stats() const {
  DdsStats s;
  s.session = impl_->session;
  s.scheduler = impl_->scheduler.stats();
  s.workers_seen = impl_->registry.workers_seen();
  s.workers_lost = impl_->workers_lost;
  s.worker_status_dropped = impl_->worker_status_dropped;
  s.mean_job_s = impl_->scheduler.mean_job_seconds();
  s.job_time_dispersion = impl_->scheduler.job_time_dispersion();
  return s;
}

}  // namespace dptune
