// `dptune run` without --in-process: a coordinator in this process and N `dptune worker --run-id`
// child processes on a loopback-only Cyclone configuration. `dptune status` and `best` of this
// host see it (their default configuration includes loopback); concurrent runs stay apart by run
// id (each run's workers serve only their run; a second coordinator of a live run id is refused).
// --private adds a Discovery/Tag of its own, so that nothing else on the host sees the run.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "app/commands.hpp"
#include "app/dds_common.hpp"
#include "app/run_common.hpp"
#include "common/dds/config.hpp"
#include "common/logging.hpp"
#include "config/run_setup.hpp"
#include "coordinator/tuning_run.hpp"

namespace dptune::app {
namespace {

using namespace std::chrono_literals;

std::string UniqueTag() {
  std::random_device device;
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "%08x", device());
  return "dptune-run-" + std::to_string(::getpid()) + "-" + suffix;
}

// Starts `dptune worker` with CYCLONEDDS_URI = config; -1 on failure.
pid_t SpawnWorker(const std::string& config, int domain, const std::string& name,
                  const std::string& run_id) {
  // One thread per process; the coordinator sizes the batches it sends (docs/dds.md).
  // The workers log warnings, or what the coordinator logs when that is more (--log-level debug).
  const std::string level = spdlog::get_level() < spdlog::level::warn
                                ? std::string(spdlog::level::to_string_view(spdlog::get_level()).data())
                                : "warn";
  const std::vector<std::string> args = {"dptune", "--log-level", level, "worker", "--threads",
                                         "1",      "--name",      name,   "--domain",
                                         std::to_string(domain), "--run-id", run_id};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  // Child: its own process group (a terminal ^C reaches only the coordinator, which then stops
  // the workers after the current iteration), and it dies with the coordinator.
  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(1);
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  ::setenv("CYCLONEDDS_URI", config.c_str(), 1);
  ::execv("/proc/self/exe", argv.data());
  ::_exit(127);
}

// Waits up to `patience` for the children to exit; SIGKILLs the rest.
void Reap(std::vector<pid_t>& children, std::chrono::milliseconds patience) {
  const auto deadline = std::chrono::steady_clock::now() + patience;
  while (!children.empty()) {
    for (auto it = children.begin(); it != children.end();) {
      int status = 0;
      const pid_t r = ::waitpid(*it, &status, WNOHANG);
      if (r == *it || r < 0) {
        if (r == *it && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
          spdlog::warn("worker process {} ended with status {}", *it, status);
        }
        it = children.erase(it);
      } else {
        ++it;
      }
    }
    if (children.empty()) break;
    if (std::chrono::steady_clock::now() >= deadline) {
      for (pid_t pid : children) ::kill(pid, SIGKILL);
      for (pid_t pid : children) ::waitpid(pid, nullptr, 0);
      children.clear();
      break;
    }
    std::this_thread::sleep_for(10ms);
  }
}

SecurityOptions& MutableRunSecurity() {
  static SecurityOptions options;
  return options;
}

}  // namespace

void AddRunSecurityOptions(CLI::App& run_cmd) {
  AddSecurityOptions(run_cmd, MutableRunSecurity(), "coordinator");
  // DDS Security secures the DDS run; --in-process has no DDS to secure.
  if (CLI::Option* in_process = run_cmd.get_option_no_throw("--in-process")) {
    run_cmd.get_option("--security")->excludes(in_process);
  }
}

const SecurityOptions& RunSecurity() { return MutableRunSecurity(); }

int RunWithLocalWorkers(const RunCommandOptions& options) {
  // Bad input is reported before any process starts.
  auto setup = LoadRunSetup(ConfigPathOf(options), options.seed);
  if (!setup.ok()) return Fail(setup.status());
  // The workers serve only this run: its id is settled before they start (RunCoordinator takes it
  // as if given with --run-id).
  RunCommandOptions o = options;
  if (auto tuning = MakeTuningRunOptions(o); !tuning.ok()) {
    return Fail(tuning.status());
  } else if (tuning->resume && o.run_id.empty()) {
    auto checkpoint = LoadCheckpoint(tuning->output_dir, *setup);
    if (!checkpoint.ok()) return Fail(checkpoint.status());
    o.run_id = checkpoint->run_id().empty() ? NewRunId() : checkpoint->run_id();
  } else if (!tuning->resume) {
    o.run_id = tuning->run_id;
  }
  const int workers = o.workers > 0 ? o.workers : DefaultThreads();
  const std::string tag = o.private_run ? UniqueTag() : std::string();
  // The workers announce themselves to nobody: the coordinator finds them, they never find each
  // other (their idle traffic grows with their number, not its square; docs/dds.md).
  const std::string worker_config = dds::LocalWorkerConfigXml(tag);
  const std::string coordinator_config = dds::LocalCoordinatorConfigXml(tag);
  // --security: the coordinator has --identity (default coordinator), worker process K has
  // worker-K of the same directory. Every file is checked before any process starts.
  const SecurityOptions& security = RunSecurity();
  std::vector<std::string> worker_configs;
  for (int i = 0; i < workers; ++i) {
    SecurityOptions w = security;
    w.identity = "worker-" + std::to_string(i + 1);
    auto fragment = SecurityConfigFragment(w);
    if (!fragment.ok()) {
      return Fail(InvalidArgument(fragment.status().message() + " (dptune run -w " +
                                  std::to_string(workers) + " --security needs worker-1..worker-" +
                                  std::to_string(workers) + ")"));
    }
    worker_configs.push_back(fragment->empty() ? worker_config : worker_config + "," + *fragment);
  }
  if (auto fragment = SecurityConfigFragment(security); !fragment.ok()) {
    return Fail(fragment.status());
  }
  InstallStopSignalHandlers();

  std::vector<pid_t> children;
  for (int i = 0; i < workers; ++i) {
    const std::string name = "local-" + std::to_string(::getpid()) + "-" + std::to_string(i);
    const pid_t pid = SpawnWorker(worker_configs[static_cast<size_t>(i)], o.domain, name, o.run_id);
    if (pid < 0) {
      for (pid_t c : children) ::kill(c, SIGKILL);
      Reap(children, 0ms);
      return Fail(Internal("cannot start worker process: fork failed"));
    }
    children.push_back(pid);
  }

  // Stop waiting for workers when the user interrupts or a worker process has died (the run
  // goes on with the others; only a wait for workers that cannot come is abandoned).
  std::atomic<bool> give_up{false};
  std::atomic<bool> done{false};
  std::thread monitor([&] {
    while (!done.load()) {
      int alive = 0;
      for (pid_t pid : children) alive += ::kill(pid, 0) == 0 && ::waitpid(pid, nullptr, WNOHANG) == 0;
      if (StopRequested().load() || alive < workers) {
        if (!give_up.exchange(true) && alive < workers) {
          spdlog::warn("{} of {} worker processes have exited", workers - alive, workers);
        }
      }
      std::this_thread::sleep_for(100ms);
    }
  });

  CoordinatorParams params;
  params.run = o;
  params.min_workers = workers;
  params.dds_config = coordinator_config;
  // A private run's tag holds no other coordinator; on the shared loopback a live run of the same
  // id is refused (`run --run-id X` twice).
  if (o.private_run) params.run_id_check = std::chrono::milliseconds(0);
  params.private_run = o.private_run;
  params.security = security;
  params.give_up = &give_up;
  const int code = RunCoordinator(params);

  done.store(true);
  monitor.join();
  if (code == 0 || (StopRequested().load() && code == InterruptedExitCode())) {
    for (pid_t pid : children) ::kill(pid, SIGTERM);
    Reap(children, 5000ms);
  } else {
    for (pid_t pid : children) ::kill(pid, SIGKILL);
    Reap(children, 1000ms);
  }
  return code;
}

}  // namespace dptune::app
