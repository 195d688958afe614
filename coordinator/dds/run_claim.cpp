#include "coordinator/dds/run_claim.hpp"

namespace dptune::scheduling {

Status CheckRunIdFree(const std::vector<messages::RunStatusMessage>& seen, const Claimant& me) {
  for (const messages::RunStatusMessage& other : seen) {
    if (other.run_id != me.run_id) continue;
    if (other.state != messages::RunState::kStarting &&
        other.state != messages::RunState::kRunning) {
      continue;
    }
    const bool local = other.host == me.host;
    if (local && other.pid == me.pid) continue;
    if (local && me.local_process_gone && me.local_process_gone(other.pid)) continue;
    std::string progress = std::string(messages::ToString(other.state));
    if (other.state == messages::RunState::kRunning) {
      progress += ", iteration " + std::to_string(other.iteration) + " of " +
                  std::to_string(other.max_iterations);
    }
    return InvalidArgument(
        "run " + me.run_id + " is live on DDS domain " + std::to_string(me.domain) +
        ": its coordinator is pid " + std::to_string(other.pid) + " on host " + other.host + " (" +
        progress + (other.results_dir.empty() ? "" : ", results in " + other.results_dir) +
        "). Choose another --run-id, or stop that coordinator first" +
        (local ? std::string()
               : " (one killed on another host is forgotten once its DDS participant lease "
                 "ends: Discovery/LeaseDuration, 10 s by default)"));
  }
  return Status::Ok();
}

}  // namespace dptune::scheduling
