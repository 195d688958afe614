#include "coordinator/dds/worker_registry.hpp"

#include "common/dds/messages/legacy.hpp"
#include "common/dds/messages/limits.hpp"

namespace dptune::scheduling {
namespace {

RegistryEvent Event(RegistryEvent::Kind kind, const std::string& worker, std::string text = {}) {
  RegistryEvent e;
  e.kind = kind;
  e.worker = worker;
  e.text = std::move(text);
  return e;
}

}  // namespace

const char* ToString(LossReason reason) {
  switch (reason) {
    case LossReason::kGone: return "left or was lost";
    case LossReason::kNoWriters: return "has no writer";
    case LossReason::kRestarted: return "was restarted (its old process fell silent)";
  }
  return "was lost";
}

WorkerRegistry::WorkerRegistry(Options options) : options_(std::move(options)) {}

std::string WorkerRegistry::Prefix() const { return "run " + options_.run_id + ": "; }

std::vector<RegistryEvent> WorkerRegistry::OnStatus(const messages::WorkerStatusMessage& s,
                                                    uint64_t publication, TimePoint now) {
  std::vector<RegistryEvent> events;
  if (s.protocol != messages::kProtocol) {
    if (warned_protocol_.insert(s.worker_id).second) {
      events.push_back(Event(RegistryEvent::Kind::kWarning, s.worker_id,
                             Prefix() + messages::VersionMismatch(
                                            "worker " + s.worker_id + " on " + s.host +
                                                " (pid " + std::to_string(s.pid) + ")",
                                            s.protocol) +
                                 "; it gets no task"));
    }
    return events;
  }
  auto it = workers_.find(s.worker_id);
  if (it == workers_.end()) {
    Worker w;
    w.host = s.host;
    w.pid = s.pid;
    w.threads = s.threads;
    w.slots = s.slots;
    w.joined = now;
    w.publication = publication;
    w.last_status = now;
    it = workers_.emplace(s.worker_id, w).first;
    ++workers_seen_;
    events.push_back(Event(RegistryEvent::Kind::kJoined, s.worker_id));
    events.push_back(Event(RegistryEvent::Kind::kInfo, s.worker_id,
                           Prefix() + "worker " + s.worker_id + " on " + s.host + " joined (" +
                               std::to_string(s.threads) + " threads, " +
                               std::to_string(s.slots) + " slots)"));
  }
  Worker& w = it->second;
  if (w.publication == publication) {
    w.last_status = now;
  } else {
    if (w.other_publication != publication) w.other_since = now;
    w.other_publication = publication;
    w.last_other_status = now;
  }
  if ((s.threads != w.threads || s.slots != w.slots) && w.ready_reported) {
    RegistryEvent e = Event(RegistryEvent::Kind::kCapacity, s.worker_id);
    e.threads = s.threads;
    e.slots = s.slots;
    events.push_back(e);
  }
  w.threads = s.threads;
  w.slots = s.slots;
  w.confirmed = s.Lists(options_.session);
  w.lists_other_session = !w.confirmed && !s.ready_sessions.empty();
  if (s.state == messages::WorkerState::kLeaving && !w.leaving) {
    w.leaving = true;
    events.push_back(Event(RegistryEvent::Kind::kInfo, s.worker_id,
                           Prefix() + "worker " + s.worker_id + " is leaving"));
  }
  Update(s.worker_id, w, events);
  return events;
}

void WorkerRegistry::Update(const std::string& id, Worker& w, std::vector<RegistryEvent>& events) {
  if (w.ready() && !w.ready_reported) {
    w.ready_reported = true;
    RegistryEvent e = Event(RegistryEvent::Kind::kReady, id);
    e.threads = w.threads;
    e.slots = w.slots;
    events.push_back(e);
  } else if (!w.ready() && w.ready_reported) {
    w.ready_reported = false;
    events.push_back(Event(RegistryEvent::Kind::kPaused, id));
  }
}

std::vector<RegistryEvent> WorkerRegistry::OnGone(const std::string& worker, LossReason reason) {
  return Lose(worker, reason);
}

std::vector<RegistryEvent> WorkerRegistry::Lose(const std::string& id, LossReason reason) {
  std::vector<RegistryEvent> events;
  auto it = workers_.find(id);
  if (it == workers_.end()) return events;
  RegistryEvent e = Event(RegistryEvent::Kind::kLost, id);
  e.loss = reason;
  e.was_leaving = it->second.leaving;
  workers_.erase(it);
  events.push_back(e);
  return events;
}

std::vector<RegistryEvent> WorkerRegistry::OnLegacyWorker(const std::string& worker,
                                                          const std::string& host, int32_t pid) {
  std::vector<RegistryEvent> events;
  if (warned_protocol_.insert(worker).second) {
    events.push_back(Event(RegistryEvent::Kind::kWarning, worker,
                           Prefix() + messages::VersionMismatch("worker " + worker + " on " +
                                                                    host + " (pid " +
                                                                    std::to_string(pid) + ")",
                                                                1) +
                               "; it gets no task"));
  }
  return events;
}

std::vector<RegistryEvent> WorkerRegistry::OnTaskPathMatched(const std::string& worker,
                                                             TimePoint) {
  std::vector<RegistryEvent> events;
  auto it = workers_.find(worker);
  if (it == workers_.end() || it->second.task_path) return events;
  it->second.task_path = true;
  Update(worker, it->second, events);
  return events;
}

std::vector<RegistryEvent> WorkerRegistry::OnResultWriters(const std::set<std::string>& workers,
                                                           TimePoint) {
  std::vector<RegistryEvent> events;
  for (auto& [id, w] : workers_) {
    if (w.result_path || workers.count(id) == 0) continue;
    w.result_path = true;
    Update(id, w, events);
  }
  return events;
}

std::vector<RegistryEvent> WorkerRegistry::Tick(TimePoint now) {
  std::vector<RegistryEvent> events;
  // A second WorkerStatus writer under one id: when the first falls silent while the second
  // writes on, the first process is gone with its tasks (a worker restarted under the same --name
  // within its 1 s lease keeps the instance alive, so no loss is signalled, and Cyclone keeps the
  // dead writer matched for the 10 s participant lease). The new process joins afresh with its
  // next status. While both write on, two processes share the name (warned once).
  std::vector<std::string> restarted;
  for (auto& [id, w] : workers_) {
    if (w.other_publication != 0) {
      if (now - w.last_other_status > options_.silent_writer) {
        w.other_publication = 0;  // the second one is gone (or was a single stray sample)
      } else if (now - w.last_status > options_.silent_writer) {
        restarted.push_back(id);
        continue;
      } else if (!w.warned_twin && w.last_status > w.other_since) {
        events.push_back(Event(RegistryEvent::Kind::kWarning, id,
                               Prefix() + "two worker processes call themselves '" + id +
                                   "': they share one task partition and will duplicate work "
                                   "(give each a unique --name)"));
        w.warned_twin = true;
      }
    }
    if (!w.ready() && !w.leaving && !w.warned_unconfirmed &&
        now - w.joined >= options_.confirm_patience) {
      const char* missing = !w.task_path ? "its Task writer has matched no reader"
                            : !w.confirmed
                                ? (w.lists_other_session
                                       ? "its WorkerStatus lists other coordinators' sessions, "
                                         "not this one"
                                       : "its WorkerStatus does not list this session")
                                : "its Result writer has not matched our reader";
      events.push_back(Event(
          RegistryEvent::Kind::kWarning, id,
          Prefix() + "worker " + id + " has not completed the handshake " +
              std::to_string(std::chrono::duration_cast<std::chrono::seconds>(now - w.joined)
                                 .count()) +
              " s after it joined (" + missing + "); no task goes to it until it does"));
      w.warned_unconfirmed = true;
    }
  }
  for (const std::string& id : restarted) {
    auto lost = Lose(id, LossReason::kRestarted);
    events.insert(events.end(), lost.begin(), lost.end());
  }
  return events;
}

int WorkerRegistry::ReadyCount() const {
  int n = 0;
  for (const auto& [id, w] : workers_) n += w.ready() ? 1 : 0;
  return n;
}

int WorkerRegistry::KnownCount() const { return static_cast<int>(workers_.size()); }

bool WorkerRegistry::AwaitingResultPath() const {
  for (const auto& [id, w] : workers_) {
    if (w.confirmed && !w.result_path && !w.leaving) return true;
  }
  return false;
}

std::vector<std::string> WorkerRegistry::AwaitingTaskPath() const {
  std::vector<std::string> ids;
  for (const auto& [id, w] : workers_) {
    if (!w.task_path && !w.leaving) ids.push_back(id);
  }
  return ids;
}

bool WorkerRegistry::AnyHandshakeInProgress() const {
  for (const auto& [id, w] : workers_) {
    if (!w.ready() && !w.leaving && !w.warned_unconfirmed) return true;
  }
  return false;
}

int WorkerRegistry::ServingOthers() const {
  int n = 0;
  for (const auto& [id, w] : workers_) n += w.lists_other_session ? 1 : 0;
  return n;
}

}  // namespace dptune::scheduling
