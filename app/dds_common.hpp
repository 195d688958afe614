#pragma once
/// Shared by the DDS subcommands (coordinator, worker, best, status, run): the --domain option,
/// the participant set-up, and the coordinator's whole run.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/run_common.hpp"
#include "common/dds/messages/run_status.hpp"
#include "common/dds/messages/worker_status.hpp"
#include "common/dds/participant.hpp"
#include "common/status.hpp"

namespace dptune::app {

/// --security DIR / --identity NAME: DDS Security with the identity NAME of a scripts/make-pki
/// directory. dir empty: no security.
struct SecurityOptions {
  std::string dir;
  std::string identity;
};

/// Adds --security DIR and --identity NAME (default default_identity; needs --security).
void AddSecurityOptions(CLI::App& cmd, SecurityOptions& o, const std::string& default_identity);

/// --security DIR / --identity NAME of `dptune run` (default identity coordinator; its worker
/// processes get worker-1..worker-N of DIR), stored for RunWithLocalWorkers.
void AddRunSecurityOptions(CLI::App& run_cmd);
const SecurityOptions& RunSecurity();

/// The Cyclone config fragment with Domain/Security for o (validated: every file exists and is
/// readable); "" when o.dir is empty.
Expected<std::string> SecurityConfigFragment(const SecurityOptions& o);

/// The participant of a command on `domain`. explicit_config non-empty: that configuration
/// (`dptune run`'s loopback one). Otherwise CYCLONEDDS_URI when set, else Cyclone's defaults.
/// coordinator: adds Internal/WriterLingerDuration 0 (it deletes the task writer of a lost
/// worker and must not wait for it). security.dir non-empty: adds the Domain/Security fragment
/// of SecurityConfigFragment after the rest (Cyclone merges a comma-separated list of
/// fragments, so CYCLONEDDS_URI keeps choosing interfaces and discovery; it must not hold a
/// Security section of its own).
Expected<dds::Participant> CreateCommandParticipant(int domain, bool coordinator,
                                                    const std::string& explicit_config = "",
                                                    const SecurityOptions& security = {});

/// The participant of `status` and `best`: CYCLONEDDS_URI when set; otherwise
/// dds::HostQueryConfigXml (the default interface and loopback, so that a `dptune run` of this
/// host is seen as well as a coordinator on the network), and loopback alone when that cannot be
/// created (a host whose only interface is lo).
Expected<dds::Participant> CreateQueryParticipant(int domain, const SecurityOptions& security);

struct CoordinatorParams {
  RunCommandOptions run;
  int min_workers = 1;
  int max_attempts = 5;
  double task_timeout_s = 0.0;  ///< 0: adaptive
  int max_batch = 64;           ///< jobs per Task at most
  std::string dds_config;       ///< explicit Cyclone config (dptune run), "" otherwise
  SecurityOptions security;     ///< --security / --identity (default identity coordinator)
  /// How long to look for another live coordinator of the run id on the domain before claiming
  /// it (scheduling::CheckRunIdFree). 0: no look (`dptune run`: its private discovery tag holds
  /// no other coordinator).
  std::chrono::milliseconds run_id_check{300};
  /// `dptune run --private`: its own discovery tag, so `status` and `best` cannot see it (the
  /// start says so instead of how to watch it).
  bool private_run = false;
  /// Stops waiting for workers (defaults to the stop signal flag).
  const std::atomic<bool>* give_up = nullptr;
};

/// Runs the tuning over DDS and writes the results directory (plus dds_stats.json). Returns the
/// exit code.
int RunCoordinator(const CoordinatorParams& params);

/// What `best` and `status` read from the domain: the messages as decoded (one record each).
struct DomainSnapshot {
  std::vector<messages::RunStatusMessage> runs;        ///< by run id
  std::vector<messages::WorkerStatusMessage> workers;  ///< by name
  /// Workers were asked for, but DDS Security does not let this identity read WorkerStatus
  /// (query clients may read RunStatus only).
  bool workers_not_permitted = false;
};

/// Reads RunStatus (and WorkerStatus when with_workers) from the domain. Returns as soon as every
/// matched writer has delivered its sample (after a short settling time for discovery), when
/// want_run is seen, or at the timeout with what arrived.
Expected<DomainSnapshot> ReadDomain(const dds::Participant& participant, double timeout_s,
                                    const std::string& want_run, bool with_workers);

}  // namespace dptune::app
