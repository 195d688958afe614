#include "common/dds/messages/run_status.hpp"

#include <algorithm>

#include "common/dds/messages/endpoint_impl.hpp"
#include "common/dds/messages/limits.hpp"

namespace dptune::messages {
namespace {

Status Check(const RunStatusMessage& m) {
  if (m.run_id.empty()) return Malformed("run_status run_id", "empty");
  if (m.best_gains.size() > kMaxGains) {
    return Malformed("run_status best_gains", std::to_string(m.best_gains.size()) +
                                                  " values exceed the bound of " +
                                                  std::to_string(kMaxGains));
  }
  if (!m.best_gains.empty() && m.gain_names.size() != m.best_gains.size()) {
    return Malformed("run_status gain_names", std::to_string(m.gain_names.size()) + " names for " +
                                                  std::to_string(m.best_gains.size()) + " gains");
  }
  if (m.gain_names.size() > kMaxGains) {
    return Malformed("run_status gain_names", "more than " + std::to_string(kMaxGains));
  }
  for (const WorkerJobs& w : m.workers) {
    if (w.worker_id.empty()) return Malformed("run_status workers", "an empty worker id");
    if (w.worker_id.size() > kMaxId) {
      return Malformed("run_status workers", "a worker id of " + std::to_string(w.worker_id.size()) +
                                                 " characters, allowed " + std::to_string(kMaxId));
    }
  }
  return Status::Ok();
}

}  // namespace

std::string_view ToString(RunState state) {
  switch (state) {
    case RunState::kStarting: return "starting";
    case RunState::kRunning: return "running";
    case RunState::kFinished: return "finished";
    case RunState::kFailed: return "failed";
    case RunState::kInterrupted: return "interrupted";
  }
  return "unknown";
}

Status EncodeKey(const RunStatusMessage::Key& key, dptune_v2_RunStatus& out) {
  return dds::CopyString(out.run_id, key.run_id, "run_status run_id");
}

Status Encode(const RunStatusMessage& m, dptune_v2_RunStatus& out) {
  if (Status s = Check(m); !s.ok()) return s;
  if (Status s = EncodeKey({m.run_id}, out); !s.ok()) return s;
  out.protocol = m.protocol;
  out.spec_hash = m.spec_hash;
  out.iteration = m.iteration;
  out.max_iterations = m.max_iterations;
  out.evaluations = m.evaluations;
  out.episodes = m.episodes;
  out.cache_hits = m.cache_hits;
  out.best_cost = m.best_cost;
  if (Status s = dds::AssignSequence(out.best_gains, std::span<const double>(m.best_gains),
                                     dptune_v2_MAX_GAINS, "run_status best_gains");
      !s.ok()) {
    return s;
  }
  if (Status s = dds::AssignStrings(out.gain_names, m.gain_names, dptune_v2_MAX_GAINS,
                                    "run_status gain_names");
      !s.ok()) {
    return s;
  }
  switch (m.state) {
    case RunState::kStarting: out.state = dptune_v2_RUN_STARTING; break;
    case RunState::kRunning: out.state = dptune_v2_RUN_RUNNING; break;
    case RunState::kFinished: out.state = dptune_v2_RUN_FINISHED; break;
    case RunState::kFailed: out.state = dptune_v2_RUN_FAILED; break;
    case RunState::kInterrupted: out.state = dptune_v2_RUN_INTERRUPTED; break;
  }
  if (Status s = dds::CopyString(out.stop_reason, std::string_view(m.stop_reason).substr(0, kMaxText),
                                 "run_status stop_reason");
      !s.ok()) {
    return s;
  }
  out.workers_alive = m.workers_alive;
  out.elapsed_s = m.elapsed_s;
  out.updated_unix_ms = m.updated_unix_ms;
  out.seed = m.seed;
  if (Status s = dds::CopyString(out.host, std::string_view(m.host).substr(0, kMaxId),
                                 "run_status host");
      !s.ok()) {
    return s;
  }
  out.pid = m.pid;
  if (Status s = dds::CopyString(out.results_dir,
                                 std::string_view(m.results_dir).substr(0, kMaxPath),
                                 "run_status results_dir");
      !s.ok()) {
    return s;
  }
  std::vector<dptune_v2_WorkerJobs> workers(std::min(m.workers.size(), kMaxRunWorkers));
  for (size_t i = 0; i < workers.size(); ++i) {
    if (Status s = dds::CopyString(workers[i].worker_id, m.workers[i].worker_id,
                                   "run_status workers");
        !s.ok()) {
      return s;
    }
    workers[i].jobs_done = m.workers[i].jobs_done;
  }
  return dds::AssignSequence(out.workers, std::span<const dptune_v2_WorkerJobs>(workers),
                             dptune_v2_MAX_RUN_WORKERS, "run_status workers");
}

RunStatusMessage::Key DecodeKey(const dptune_v2_RunStatus& s) {
  return {BoundedString(s.run_id, sizeof s.run_id)};
}

Expected<RunStatusMessage> Decode(const dptune_v2_RunStatus& s) {
  RunStatusMessage m;
  auto id = ReceivedString(s.run_id, "run_status run_id", true);
  if (!id.ok()) return id.status();
  auto reason = ReceivedString(s.stop_reason, "run_status stop_reason", false);
  if (!reason.ok()) return reason.status();
  auto host = ReceivedString(s.host, "run_status host", false);
  if (!host.ok()) return host.status();
  auto dir = ReceivedString(s.results_dir, "run_status results_dir", false);
  if (!dir.ok()) return dir.status();
  m.run_id = std::move(*id);
  m.stop_reason = std::move(*reason);
  m.host = std::move(*host);
  m.results_dir = std::move(*dir);
  m.protocol = s.protocol;
  m.spec_hash = s.spec_hash;
  m.iteration = s.iteration;
  m.max_iterations = s.max_iterations;
  m.evaluations = s.evaluations;
  m.episodes = s.episodes;
  m.cache_hits = s.cache_hits;
  m.best_cost = s.best_cost;
  auto gains = ReceivedSequence(s.best_gains, dptune_v2_MAX_GAINS, "run_status best_gains");
  if (!gains.ok()) return gains.status();
  m.best_gains = std::move(*gains);
  auto names = ReceivedSpan(s.gain_names, dptune_v2_MAX_GAINS, "run_status gain_names");
  if (!names.ok()) return names.status();
  for (const auto& n : *names) {
    auto name = ReceivedString(n, "run_status gain_names", true);
    if (!name.ok()) return name.status();
    m.gain_names.push_back(std::move(*name));
  }
  switch (RawEnum(s.state)) {
    case dptune_v2_RUN_STARTING: m.state = RunState::kStarting; break;
    case dptune_v2_RUN_RUNNING: m.state = RunState::kRunning; break;
    case dptune_v2_RUN_FINISHED: m.state = RunState::kFinished; break;
    case dptune_v2_RUN_FAILED: m.state = RunState::kFailed; break;
    case dptune_v2_RUN_INTERRUPTED: m.state = RunState::kInterrupted; break;
    default:
      return Malformed("run_status state",
                       std::to_string(RawEnum(s.state)) + " is outside the RunState enum");
  }
  m.workers_alive = s.workers_alive;
  m.elapsed_s = s.elapsed_s;
  m.updated_unix_ms = s.updated_unix_ms;
  m.seed = s.seed;
  m.pid = s.pid;
  auto workers = ReceivedSpan(s.workers, dptune_v2_MAX_RUN_WORKERS, "run_status workers");
  if (!workers.ok()) return workers.status();
  m.workers.reserve(workers->size());
  for (const dptune_v2_WorkerJobs& w : *workers) {
    auto worker = ReceivedString(w.worker_id, "run_status workers", true);
    if (!worker.ok()) return worker.status();
    m.workers.push_back({std::move(*worker), w.jobs_done});
  }
  if (Status st = Check(m); !st.ok()) return st;
  return m;
}

DPTUNE_INSTANTIATE_MESSAGE(RunStatusMessage)

}  // namespace dptune::messages
