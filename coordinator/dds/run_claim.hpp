#pragma once
/// Whether a coordinator may start serving a run id (issue 12, class 1): one live coordinator per
/// run id on a domain. Pure: the caller reads the RunStatus samples of the domain and says which
/// local processes are gone.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/dds/messages/run_status.hpp"
#include "common/status.hpp"

namespace dptune::scheduling {

struct Claimant {
  std::string run_id;
  int domain = 0;
  std::string host;  ///< this process's host name
  int64_t pid = 0;   ///< this process
  /// Whether a process of this host is gone (ProcessGone in common/process.hpp).
  std::function<bool(int64_t pid)> local_process_gone;
};

/// Ok, or InvalidArgument (exit 2) naming the coordinator that serves me.run_id: a RunStatus of
/// the run in state starting or running from another process. A finished, failed or interrupted
/// run's status does not count, nor does one of a coordinator of this host whose pid is gone
/// (killed with -9: its status outlives it until its DDS lease ends).
Status CheckRunIdFree(const std::vector<messages::RunStatusMessage>& seen, const Claimant& me);

}  // namespace dptune::scheduling
