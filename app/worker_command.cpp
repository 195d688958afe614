#include <chrono>
#include <memory>

#include "app/commands.hpp"
#include "app/dds_common.hpp"
#include "app/run_common.hpp"
#include "common/logging.hpp"
#include "worker/node/worker_node.hpp"

namespace dptune::app {
namespace {

struct WorkerCommandOptions {
  WorkerNodeOptions node;
  int domain = 0;
  SecurityOptions security;
  int64_t fake_episode_us = -1;
};

// Benchmarks of the coordinator and the transport (bench/dds_bench.sh): instead of an episode, a
// busy wait of `us` microseconds and a synthetic cost (the squared distance of the gains from 1).
// It never prunes (the cost bound is ignored: the whole cost is known at once).
EpisodeFunction FakeEpisode(int64_t us) {
  return [us](const sim::EpisodeSpec&, std::span<const std::string>, std::span<const double> gains,
              const CostBound&) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(us);
    while (std::chrono::steady_clock::now() < until) {
    }
    EpisodeOutcome e;
    for (double v : gains) e.cost += (v - 1.0) * (v - 1.0);
    e.ise = e.cost;
    return e;
  };
}

int RunWorker(WorkerCommandOptions o) {
  if (Status s = o.node.Validate(); !s.ok()) return Fail(s);
  if (o.fake_episode_us >= 0) o.node.episode = FakeEpisode(o.fake_episode_us);
  InstallStopSignalHandlers();
  o.node.stop_requested = &StopRequested();
  auto participant = CreateCommandParticipant(o.domain, false, "", o.security);
  if (!participant.ok()) return Fail(participant.status());
  auto node = WorkerNode::Create(*participant, o.node);
  if (!node.ok()) return Fail(node.status());
  if (Status s = (*node)->Run(); !s.ok()) return Fail(s);
  const WorkerNodeStats stats = (*node)->stats();
  spdlog::info("worker {}: {} episodes, {} errors answered, {} tasks dropped, {} stale jobs "
               "skipped",
               (*node)->name(), stats.jobs_done, stats.jobs_failed, stats.tasks_dropped,
               stats.jobs_stale);
  return 0;
}

}  // namespace

void AddWorkerCommand(CLI::App& app, Action& run) {
  auto o = std::make_shared<WorkerCommandOptions>();
  o->node.threads = DefaultThreads();
  CLI::App* cmd = app.add_subcommand(
      "worker",
      "Serve the tuning runs on the DDS domain: simulate the episodes the coordinators send, "
      "until SIGINT/SIGTERM (the tasks in hand are finished first).");
  cmd->add_option("--threads", o->node.threads, "Episode threads (default: number of cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--slots", o->node.slots,
                  "Jobs (episodes) it accepts in hand, queued and running (default: "
                  "16 x max(--threads, 64)); the coordinator decides how many it sends")
      ->check(CLI::Range(1, 65536));
  cmd->add_option("--name", o->node.name, "Worker id (default: <hostname>-<pid>)");
  cmd->add_option("--run-id", o->node.run_id,
                  "Serve only this run (default: every run on the domain)");
  AddDomainOption(*cmd, o->domain);
  // Each worker process should get its own identity (worker-1, worker-2, ...): a shared one
  // works, but cannot be revoked or told apart per process.
  AddSecurityOptions(*cmd, o->security, "worker-1");
  cmd->add_option("--fake-episode-us", o->fake_episode_us,
                  "Benchmarks: replace each episode by a busy wait of this many microseconds")
      ->check(CLI::Range(int64_t{0}, int64_t{60000000}))
      ->group("");
  cmd->callback([&run, o] { run = [o] { return RunWorker(*o); }; });
}

}  // namespace dptune::app
