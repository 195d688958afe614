#pragma once
/// Result (worker -> coordinator, in the run's partition): the answer to one Task, every job.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/dds/messages/wire.hpp"
#include "common/status.hpp"

namespace dptune::messages {

enum class JobStatus {
  kOk,
  kDiverged,
  kNonFinite,
  kStepSizeUnderflow,
  kTooManySteps,
  kError,   ///< the worker could not run the job (ResultMessage::detail says why)
  kPruned,  ///< stopped at the job's cost bound: cost is the running cost there, a lower bound
};

/// "ok", "diverged", "non_finite", "step_underflow", "too_many_steps", "error", "pruned".
std::string_view ToString(JobStatus status);

struct ResultMessage {
  struct Key {
    std::string run_id;
    std::string worker_id;
  };
  struct Entry {
    uint64_t job_id = 0;
    uint32_t attempt = 0;
    JobStatus status = JobStatus::kOk;
    double cost = 0;  ///< kOk, kPruned: finite >= 0; failures (kError too): +inf
    double ise = 0;
    double iae = 0;
    double itae = 0;
    double effort = 0;
    double violation = 0;  ///< constraint violation, finite >= 0 (0 = feasible)
    uint64_t rhs_evaluations = 0;
    uint64_t elapsed_us = 0;
    uint64_t gains_hash = 0;  ///< GainsHash of the gains simulated
  };

  std::string run_id;
  std::string worker_id;
  uint64_t task_id = 0;
  uint64_t spec_hash = 0;
  uint64_t session = 0;
  std::string detail;  ///< why, when an entry is kError (at most kMaxText characters)
  std::vector<Entry> results;  ///< 1..kMaxBatch, distinct job ids
};

Status Encode(const ResultMessage& m, dptune_v2_Result& out);
Status EncodeKey(const ResultMessage::Key& key, dptune_v2_Result& out);
/// Checks what a result can be checked for alone: ids bounded and not empty, task id and session
/// not 0, 1..kMaxBatch entries with distinct non-zero job ids, each status in the enum (read as
/// its integer) and consistent with its values: kOk and kPruned with a finite non-negative cost
/// and finite non-negative ISE, IAE, ITAE, effort and constraint violation; every other
/// status with cost +inf. Whether it answers a task this coordinator issued is the scheduler's
/// to check (coordinator/dds/task_scheduler.hpp).
Expected<ResultMessage> Decode(const dptune_v2_Result& s);
ResultMessage::Key DecodeKey(const dptune_v2_Result& s);

/// Why Decode refused a Result: "status" (a status outside the enum), "cost" (a value that does
/// not fit its status) or "malformed" (anything else). The keys of dds_stats.json's "dropped".
std::string_view DecodeFailureReason(const Status& decode_status);

template <>
struct Wire<ResultMessage> {
  using Type = dptune_v2_Result;
};
using ResultWriter = MessageWriter<ResultMessage>;
using ResultReader = MessageReader<ResultMessage>;

}  // namespace dptune::messages
