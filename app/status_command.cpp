#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/dds_common.hpp"
#include "common/dds/messages/run_status.hpp"
#include "common/dds/messages/worker_status.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/waitset.hpp"
#include "coordinator/progress.hpp"

namespace dptune::app {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

/// Discovery of writers that exist takes a few ms on loopback; give it this long before deciding
/// that all matched writers have delivered.
constexpr auto kSettle = 250ms;

struct StatusCommandOptions {
  int domain = 0;
  double timeout_s = 2.0;
  bool json = false;
  SecurityOptions security;
};

// What an operator asks of a run (issue 13, item 2), from its RunStatus: rates over the run's
// elapsed time, the counters of the README ("Counters"), an ETA to max_iterations at the pace so
// far (an upper bound: the stall rule usually stops sooner).
struct RunView {
  uint64_t simulated = 0;
  double simulated_per_s = 0.0;
  double cache_hits_per_s = 0.0;
  std::optional<double> eta_s;
  std::string gains;  ///< "kq1=10 kq2=..." or ""
};

RunView ViewOf(const messages::RunStatusMessage& r) {
  RunView v;
  v.simulated = r.episodes >= r.cache_hits ? r.episodes - r.cache_hits : 0;
  if (r.elapsed_s > 0.0) {
    v.simulated_per_s = static_cast<double>(v.simulated) / r.elapsed_s;
    v.cache_hits_per_s = static_cast<double>(r.cache_hits) / r.elapsed_s;
  }
  const bool going = r.state == messages::RunState::kRunning;
  if (going && r.iteration > 0 && r.max_iterations >= r.iteration) {
    v.eta_s = r.elapsed_s / r.iteration * (r.max_iterations - r.iteration);
  }
  for (size_t i = 0; i < r.gain_names.size() && i < r.best_gains.size(); ++i) {
    char item[64];
    std::snprintf(item, sizeof item, "%s%s=%.6g", i ? " " : "", r.gain_names[i].c_str(),
                  r.best_gains[i]);
    v.gains += item;
  }
  return v;
}

// Each worker's share of the runs it served: (run id, jobs whose first valid answer was its), from
// the runs' RunStatus (a coordinator counts them; after a resume from its new session on).
std::map<std::string, std::vector<std::pair<std::string, uint64_t>>> JobsByWorker(
    const std::vector<messages::RunStatusMessage>& runs) {
  std::map<std::string, std::vector<std::pair<std::string, uint64_t>>> out;
  for (const messages::RunStatusMessage& r : runs) {
    for (const messages::WorkerJobs& w : r.workers) out[w.worker_id].emplace_back(r.run_id, w.jobs_done);
  }
  return out;
}

std::string RunJobsText(const std::vector<std::pair<std::string, uint64_t>>& shares) {
  std::string text;
  for (const auto& [run, jobs] : shares) {
    if (!text.empty()) text += ", ";
    text += run + ": " + std::to_string(jobs);
  }
  return text.empty() ? "-" : text;
}

int RunStatusCommand(const StatusCommandOptions& o) {
  auto participant = CreateQueryParticipant(o.domain, o.security);
  if (!participant.ok()) return Fail(participant.status());
  auto snapshot = ReadDomain(*participant, o.timeout_s, "", true);
  if (!snapshot.ok()) return Fail(snapshot.status());
  const auto jobs_by_worker = JobsByWorker(snapshot->runs);
  if (o.json) {
    nlohmann::json j;
    j["runs"] = nlohmann::json::array();
    for (const messages::RunStatusMessage& r : snapshot->runs) {
      const RunView v = ViewOf(r);
      nlohmann::json gains = nlohmann::json::object();
      for (size_t i = 0; i < r.gain_names.size() && i < r.best_gains.size(); ++i) {
        gains[r.gain_names[i]] = r.best_gains[i];
      }
      nlohmann::json served = nlohmann::json::array();
      for (const messages::WorkerJobs& w : r.workers) {
        served.push_back({{"name", w.worker_id}, {"jobs_done", w.jobs_done}});
      }
      j["runs"].push_back({{"run_id", r.run_id},
                           {"iteration", r.iteration},
                           {"max_iterations", r.max_iterations},
                           {"best_cost", std::isfinite(r.best_cost) ? nlohmann::json(r.best_cost)
                                                                    : nlohmann::json(nullptr)},
                           {"best_gains", gains},
                           {"state", messages::ToString(r.state)},
                           {"stop_reason", r.stop_reason},
                           {"evaluations", r.evaluations},
                           {"episodes", r.episodes},
                           {"cache_hits", r.cache_hits},
                           {"simulated", v.simulated},
                           {"elapsed_s", r.elapsed_s},
                           {"simulated_per_s", v.simulated_per_s},
                           {"cache_hits_per_s", v.cache_hits_per_s},
                           {"eta_s", v.eta_s ? nlohmann::json(*v.eta_s) : nlohmann::json()},
                           {"workers_alive", r.workers_alive},
                           {"workers", served},
                           {"results_dir", r.results_dir},
                           {"host", r.host},
                           {"pid", r.pid},
                           {"seed", r.seed}});
    }
    if (snapshot->workers_not_permitted) j["workers_not_permitted"] = true;
    j["workers"] = nlohmann::json::array();
    for (const messages::WorkerStatusMessage& w : snapshot->workers) {
      nlohmann::json runs = nlohmann::json::array();
      if (auto it = jobs_by_worker.find(w.worker_id); it != jobs_by_worker.end()) {
        for (const auto& [run, jobs] : it->second) runs.push_back({{"run_id", run}, {"jobs_done", jobs}});
      }
      j["workers"].push_back({{"name", w.worker_id},
                              {"host", w.host},
                              {"pid", w.pid},
                              {"threads", w.threads},
                              {"slots", w.slots},
                              {"busy", w.busy},  // jobs in hand (queued and running)
                              {"in_hand", w.busy},
                              {"running", std::min(w.busy, w.threads)},
                              {"jobs_done", w.jobs_done},
                              {"tasks_done", w.jobs_done},  // its protocol-1 name, kept for scripts
                              {"runs", runs},  // its jobs for each run listed above
                              {"state", messages::ToString(w.state)}});
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("runs on domain %d: %zu\n", o.domain, snapshot->runs.size());
  if (!snapshot->runs.empty()) {
    std::printf("  %-24s %13s %14s %-11s %9s %11s %9s %10s %7s\n", "ID", "ITERATION", "BEST",
                "STATE", "ELAPSED", "SIMULATED/S", "CACHED/S", "ETA", "WORKERS");
  }
  for (const messages::RunStatusMessage& r : snapshot->runs) {
    const RunView v = ViewOf(r);
    char iteration[32], best[32];
    std::snprintf(iteration, sizeof iteration, "%u/%u", r.iteration, r.max_iterations);
    if (std::isfinite(r.best_cost)) {
      std::snprintf(best, sizeof best, "%.10g", r.best_cost);
    } else {
      std::snprintf(best, sizeof best, "n/a");
    }
    std::printf("  %-24s %13s %14s %-11s %9s %11.0f %9.0f %10s %7u\n", r.run_id.c_str(), iteration,
                best, std::string(messages::ToString(r.state)).c_str(),
                FormatDuration(r.elapsed_s).c_str(), v.simulated_per_s, v.cache_hits_per_s,
                v.eta_s ? ("\u2264 " + FormatDuration(*v.eta_s)).c_str() : "-", r.workers_alive);
    if (!v.gains.empty()) std::printf("    best gains: %s\n", v.gains.c_str());
    std::printf("    %llu candidate evaluations, %llu episodes (%llu from the cache, %llu "
                "simulated); results in %s (coordinator pid %d on %s)\n",
                static_cast<unsigned long long>(r.evaluations),
                static_cast<unsigned long long>(r.episodes),
                static_cast<unsigned long long>(r.cache_hits),
                static_cast<unsigned long long>(v.simulated), r.results_dir.c_str(), r.pid,
                r.host.c_str());
  }
  if (snapshot->workers_not_permitted) {
    std::printf("workers on domain %d: not readable with identity %s (its grant has RunStatus "
                "only; use an identity that may subscribe WorkerStatus, e.g. coordinator)\n",
                o.domain, o.security.identity.c_str());
    return 0;
  }
  std::printf("workers on domain %d: %zu\n", o.domain, snapshot->workers.size());
  if (!snapshot->workers.empty()) {
    // RUNNING: episodes on its threads now; IN HAND: jobs it holds, queued and running (at
    // most SLOTS unless a coordinator overcommits); DONE: jobs since it started, for any run;
    // FOR RUNS: its jobs for each run listed above.
    std::printf("  %-28s %-20s %7s %7s %5s %7s %10s %-8s %s\n", "NAME", "HOST", "THREADS",
                "RUNNING", "SLOTS", "IN HAND", "DONE", "STATE", "FOR RUNS");
  }
  for (const messages::WorkerStatusMessage& w : snapshot->workers) {
    const auto it = jobs_by_worker.find(w.worker_id);
    std::printf("  %-28s %-20s %7u %7u %5u %7u %10llu %-8s %s\n", w.worker_id.c_str(),
                w.host.c_str(), w.threads, std::min(w.busy, w.threads), w.slots, w.busy,
                static_cast<unsigned long long>(w.jobs_done),
                std::string(messages::ToString(w.state)).c_str(),
                RunJobsText(it == jobs_by_worker.end() ? decltype(it->second){} : it->second).c_str());
  }
  return 0;
}

}  // namespace

Expected<DomainSnapshot> ReadDomain(const dds::Participant& participant, double timeout_s,
                                    const std::string& want_run, bool with_workers) {
  auto run_topic = messages::CreateTopic<messages::RunStatusMessage>(participant);
  if (!run_topic.ok()) return run_topic.status();
  auto subscriber = participant.CreateSubscriber();
  if (!subscriber.ok()) return subscriber.status();
  auto run_reader =
      messages::RunStatusReader::Create(*subscriber, *run_topic, dds::RunStatusQos());
  if (!run_reader.ok()) return run_reader.status();
  DomainSnapshot snapshot;
  // DDS Security refuses the WorkerStatus topic or reader to an identity without the grant
  // (query clients read RunStatus only): then the runs are shown without the workers.
  auto not_permitted = [](const Status& s) {
    return s.message().find(dds_strretcode(DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)) !=
           std::string::npos;
  };
  std::optional<messages::TopicOf<messages::WorkerStatusMessage>> worker_topic;
  std::optional<messages::WorkerStatusReader> worker_reader;
  if (with_workers) {
    auto t = messages::CreateTopic<messages::WorkerStatusMessage>(participant);
    if (!t.ok() && !not_permitted(t.status())) return t.status();
    if (t.ok()) {
      worker_topic.emplace(std::move(*t));
      auto r = messages::WorkerStatusReader::Create(*subscriber, *worker_topic,
                                                    dds::WorkerStatusReaderQos());
      if (!r.ok() && !not_permitted(r.status())) return r.status();
      if (r.ok()) worker_reader.emplace(std::move(*r));
    }
    snapshot.workers_not_permitted = !worker_reader.has_value();
  }
  auto waitset = dds::WaitSet::Create(participant);
  if (!waitset.ok()) return waitset.status();
  if (Status s = waitset->AttachReader(*run_reader, 1); !s.ok()) return s;
  if (worker_reader) {
    if (Status s = waitset->AttachReader(*worker_reader, 2); !s.ok()) return s;
  }

  std::map<std::string, messages::RunStatusMessage> runs;
  std::map<std::string, messages::WorkerStatusMessage> workers;
  std::set<uint64_t> run_writers, worker_writers;
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(timeout_s));
  for (;;) {
    // A sample its codec refuses is left out (and its writer counted as delivered).
    auto taken = run_reader->Take(
        [&](Expected<messages::RunStatusMessage> s, const dds::SampleMeta& meta) {
          if (meta.instance_state != dds::InstanceState::kAlive) return;
          run_writers.insert(meta.publication_handle);
          if (!s.ok()) return;
          const std::string id = s->run_id;
          runs[id] = std::move(*s);
        },
        [&](const messages::RunStatusMessage::Key& key, const dds::SampleMeta&) {
          runs.erase(key.run_id);
        });
    if (!taken.ok()) return taken.status();
    if (worker_reader) {
      auto wt = worker_reader->Take(
          [&](Expected<messages::WorkerStatusMessage> s, const dds::SampleMeta& meta) {
            if (meta.instance_state != dds::InstanceState::kAlive) return;
            worker_writers.insert(meta.publication_handle);
            if (!s.ok()) return;
            const std::string id = s->worker_id;
            workers[id] = std::move(*s);
          },
          [&](const messages::WorkerStatusMessage::Key& key, const dds::SampleMeta&) {
            workers.erase(key.worker_id);
          });
      if (!wt.ok()) return wt.status();
    }
    const auto now = Clock::now();
    if (!want_run.empty() && runs.count(want_run) != 0) break;
    if (want_run.empty() && now - start >= kSettle) {
      auto rm = run_reader->MatchedWriters();
      bool complete = rm.ok() && run_writers.size() >= *rm;
      if (worker_reader) {
        auto wm = worker_reader->MatchedWriters();
        complete = complete && wm.ok() && worker_writers.size() >= *wm;
      }
      // Without --run-id, `best` only needs one run; `status` waits for all matched writers.
      if (complete && (with_workers || !runs.empty())) break;
    }
    if (now >= deadline) break;
    auto fired = waitset->Wait(20ms);
    if (!fired.ok()) return fired.status();
  }
  for (auto& [id, r] : runs) snapshot.runs.push_back(std::move(r));
  for (auto& [name, w] : workers) snapshot.workers.push_back(std::move(w));
  return snapshot;
}

void AddStatusCommand(CLI::App& app, Action& run) {
  auto o = std::make_shared<StatusCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "status", "List the runs (id, iteration, best, state) and workers on the DDS domain");
  AddDomainOption(*cmd, o->domain);
  cmd->add_option("--timeout", o->timeout_s, "Longest wait for discovery, in seconds")
      ->check(SecondsIn(0.0, 3600.0))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "Print JSON");
  AddSecurityOptions(*cmd, o->security, "client-1");
  cmd->callback([&run, o] { run = [o] { return RunStatusCommand(*o); }; });
}

}  // namespace dptune::app
