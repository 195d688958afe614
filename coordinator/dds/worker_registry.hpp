#pragma once
/// The coordinator's view of the workers on the domain (docs/dds.md, "Workers"): who joined, who
/// completed the handshake, who left, died or was restarted under the same name. Pure: no DDS, no
/// clock of its own. The DDS evaluator feeds it the WorkerStatus samples it takes (and what it
/// polls of the matches) with the current time, and applies the events it returns: a Task writer
/// per joined worker, the scheduler's capacity, the logs.

#include <chrono>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/dds/messages/worker_status.hpp"

namespace dptune::scheduling {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;

/// Why a worker's tasks are lost.
enum class LossReason {
  kGone,       ///< its WorkerStatus instance was disposed: it left, or its liveliness lapsed
  kNoWriters,  ///< its WorkerStatus instance has no writer left
  kRestarted,  ///< a second process under its name writes on while the first fell silent
};
const char* ToString(LossReason reason);

struct RegistryEvent {
  enum class Kind {
    kJoined,    ///< a new worker: create its Task writer (then report SetTaskPathMatched)
    kReady,     ///< the handshake is complete: it may get tasks (threads, slots below)
    kCapacity,  ///< a ready worker announced other threads or slots
    kPaused,    ///< it may get no new tasks (leaving, or it no longer lists the session)
    kLost,      ///< gone with whatever it holds: re-issue its tasks, delete its writer
    kInfo,      ///< a line for the log (text)
    kWarning,   ///< a warning for the log (text)
  };
  Kind kind = Kind::kInfo;
  std::string worker;
  uint32_t threads = 0;
  uint32_t slots = 0;
  LossReason loss = LossReason::kGone;
  bool was_leaving = false;  ///< kLost: it had announced that it was leaving
  std::string text;
};

class WorkerRegistry {
 public:
  struct Options {
    uint64_t session = 0;  ///< this coordinator process's session (the handshake)
    std::string run_id;    ///< for the log lines
    /// A worker not ready this long after it joined is reported once.
    std::chrono::nanoseconds confirm_patience = std::chrono::seconds(5);
    /// A WorkerStatus writer silent this long is gone (3 status periods of 0.5 s).
    std::chrono::nanoseconds silent_writer = std::chrono::milliseconds(1500);
  };
  explicit WorkerRegistry(Options options);

  /// A decoded WorkerStatus sample of an alive instance, from the writer `publication`.
  std::vector<RegistryEvent> OnStatus(const messages::WorkerStatusMessage& status,
                                      uint64_t publication, TimePoint now);
  /// The worker's WorkerStatus instance is no longer alive.
  std::vector<RegistryEvent> OnGone(const std::string& worker, LossReason reason);
  /// A protocol-1 worker announced itself (messages/legacy.hpp): reported once per id.
  std::vector<RegistryEvent> OnLegacyWorker(const std::string& worker, const std::string& host,
                                            int32_t pid);
  /// The worker's Task writer has matched a reader (the Task side of the handshake).
  std::vector<RegistryEvent> OnTaskPathMatched(const std::string& worker, TimePoint now);
  /// The worker ids in the user data of the Result writers our Result reader has matched (the
  /// Result side of the handshake).
  std::vector<RegistryEvent> OnResultWriters(const std::set<std::string>& workers, TimePoint now);
  /// Silent writers (restarts) and handshakes past their patience.
  std::vector<RegistryEvent> Tick(TimePoint now);

  /// Workers that get tasks (ready and not leaving).
  int ReadyCount() const;
  /// Workers known (joined and not lost).
  int KnownCount() const;
  /// Some worker has confirmed the session but its Result path is not matched yet (poll
  /// OnResultWriters), or its Task path is not matched yet (poll OnTaskPathMatched).
  bool AwaitingResultPath() const;
  std::vector<std::string> AwaitingTaskPath() const;
  /// Workers that joined but are not ready yet (and were not reported as stuck): the loop polls
  /// the matches more often meanwhile.
  bool AnyHandshakeInProgress() const;
  /// Known workers that list another session (they serve another coordinator), for the log.
  int ServingOthers() const;

  int64_t workers_seen() const { return workers_seen_; }

 private:
  struct Worker {
    std::string host;
    int32_t pid = 0;
    uint32_t threads = 1;
    uint32_t slots = 1;
    bool leaving = false;
    bool task_path = false;
    bool confirmed = false;
    bool result_path = false;
    bool ready_reported = false;  // kReady sent (and not paused since)
    bool warned_unconfirmed = false;
    bool lists_other_session = false;
    TimePoint joined{};
    uint64_t publication = 0;  // the WorkerStatus writer it was first seen with
    TimePoint last_status{};
    uint64_t other_publication = 0;  // a second writer under the same id
    TimePoint other_since{}, last_other_status{};
    bool warned_twin = false;
    bool ready() const { return task_path && confirmed && result_path && !leaving; }
  };
  void Update(const std::string& id, Worker& w, std::vector<RegistryEvent>& events);
  std::vector<RegistryEvent> Lose(const std::string& id, LossReason reason);
  std::string Prefix() const;

  Options options_;
  std::map<std::string, Worker> workers_;
  std::set<std::string> warned_protocol_;
  int64_t workers_seen_ = 0;
};

}  // namespace dptune::scheduling
