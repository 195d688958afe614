#include "common/dds/messages/result.hpp"

#include <cmath>
#include <limits>
#include <unordered_set>

#include "common/dds/messages/endpoint_impl.hpp"
#include "common/dds/messages/limits.hpp"

namespace dptune::messages {
namespace {

constexpr const char* kStatusField = "result status";
constexpr const char* kCostField = "result cost";

bool NonNegativeFinite(double v) { return std::isfinite(v) && v >= 0; }

Status CheckEntry(const ResultMessage::Entry& e) {
  const std::string job = "job " + std::to_string(e.job_id) + ": ";
  switch (e.status) {
    case JobStatus::kOk:
      if (!NonNegativeFinite(e.cost)) {
        return Malformed(kCostField, job + "ok with cost " + std::to_string(e.cost));
      }
      if (!NonNegativeFinite(e.ise) || !NonNegativeFinite(e.iae) || !NonNegativeFinite(e.itae) ||
          !NonNegativeFinite(e.effort) || !NonNegativeFinite(e.violation)) {
        return Malformed(kCostField, job + "ok with a metric that is negative or not finite");
      }
      return Status::Ok();
    case JobStatus::kPruned:
      if (!NonNegativeFinite(e.cost)) {
        return Malformed(kCostField, job + "pruned with cost " + std::to_string(e.cost));
      }
      if (!NonNegativeFinite(e.ise) || !NonNegativeFinite(e.iae) || !NonNegativeFinite(e.itae) ||
          !NonNegativeFinite(e.effort) || !NonNegativeFinite(e.violation)) {
        return Malformed(kCostField, job + "pruned with a metric that is negative or not finite");
      }
      return Status::Ok();
    default:
      if (!(std::isinf(e.cost) && e.cost > 0)) {
        return Malformed(kCostField, job + std::string(ToString(e.status)) + " with cost " +
                                         std::to_string(e.cost) + " (a failure costs +inf)");
      }
      return Status::Ok();
  }
}

Status Check(const ResultMessage& m) {
  if (m.run_id.empty()) return Malformed("result run_id", "empty");
  if (m.worker_id.empty()) return Malformed("result worker_id", "empty");
  if (m.task_id == 0) return Malformed("result task_id", "0");
  if (m.session == 0) return Malformed("result session", "0");
  if (m.results.empty() || m.results.size() > kMaxBatch) {
    return Malformed("result results", std::to_string(m.results.size()) +
                                           " entries, allowed 1.." + std::to_string(kMaxBatch));
  }
  std::unordered_set<uint64_t> ids;
  for (const ResultMessage::Entry& e : m.results) {
    if (e.job_id == 0) return Malformed("result job_id", "0");
    if (!ids.insert(e.job_id).second) {
      return Malformed("result job_id", std::to_string(e.job_id) + " appears twice");
    }
    if (Status s = CheckEntry(e); !s.ok()) return s;
  }
  return Status::Ok();
}

dptune_v2_ResultStatus ToWire(JobStatus s) {
  switch (s) {
    case JobStatus::kOk: return dptune_v2_RESULT_OK;
    case JobStatus::kDiverged: return dptune_v2_RESULT_DIVERGED;
    case JobStatus::kNonFinite: return dptune_v2_RESULT_NON_FINITE;
    case JobStatus::kStepSizeUnderflow: return dptune_v2_RESULT_STEP_UNDERFLOW;
    case JobStatus::kTooManySteps: return dptune_v2_RESULT_TOO_MANY_STEPS;
    case JobStatus::kError: return dptune_v2_RESULT_ERROR;
    case JobStatus::kPruned: return dptune_v2_RESULT_PRUNED;
  }
  return dptune_v2_RESULT_ERROR;
}

Expected<JobStatus> FromWire(int32_t raw) {
  switch (raw) {
    case dptune_v2_RESULT_OK: return JobStatus::kOk;
    case dptune_v2_RESULT_DIVERGED: return JobStatus::kDiverged;
    case dptune_v2_RESULT_NON_FINITE: return JobStatus::kNonFinite;
    case dptune_v2_RESULT_STEP_UNDERFLOW: return JobStatus::kStepSizeUnderflow;
    case dptune_v2_RESULT_TOO_MANY_STEPS: return JobStatus::kTooManySteps;
    case dptune_v2_RESULT_ERROR: return JobStatus::kError;
    case dptune_v2_RESULT_PRUNED: return JobStatus::kPruned;
    default: return Malformed(kStatusField, std::to_string(raw) + " is outside the ResultStatus enum");
  }
}

}  // namespace

std::string_view ToString(JobStatus status) {
  switch (status) {
    case JobStatus::kOk: return "ok";
    case JobStatus::kDiverged: return "diverged";
    case JobStatus::kNonFinite: return "non_finite";
    case JobStatus::kStepSizeUnderflow: return "step_underflow";
    case JobStatus::kTooManySteps: return "too_many_steps";
    case JobStatus::kError: return "error";
    case JobStatus::kPruned: return "pruned";
  }
  return "unknown";
}

std::string_view DecodeFailureReason(const Status& decode_status) {
  const std::string& m = decode_status.message();
  if (m.rfind(kStatusField, 0) == 0) return "status";
  if (m.rfind(kCostField, 0) == 0) return "cost";
  return "malformed";
}

Status EncodeKey(const ResultMessage::Key& key, dptune_v2_Result& out) {
  if (Status s = dds::CopyString(out.run_id, key.run_id, "result run_id"); !s.ok()) return s;
  return dds::CopyString(out.worker_id, key.worker_id, "result worker_id");
}

Status Encode(const ResultMessage& m, dptune_v2_Result& out) {
  if (Status s = Check(m); !s.ok()) return s;
  if (Status s = EncodeKey({m.run_id, m.worker_id}, out); !s.ok()) return s;
  out.task_id = m.task_id;
  out.spec_hash = m.spec_hash;
  out.session = m.session;
  // Details longer than the bound are cut: they are for people to read.
  if (Status s = dds::CopyString(out.detail, std::string_view(m.detail).substr(0, kMaxText),
                                 "result detail");
      !s.ok()) {
    return s;
  }
  std::vector<dptune_v2_JobResult> entries(m.results.size());
  for (size_t i = 0; i < entries.size(); ++i) {
    const ResultMessage::Entry& e = m.results[i];
    dptune_v2_JobResult& w = entries[i];
    w.job_id = e.job_id;
    w.attempt = e.attempt;
    w.status = ToWire(e.status);
    w.cost = e.cost;
    w.ise = e.ise;
    w.iae = e.iae;
    w.itae = e.itae;
    w.effort = e.effort;
    w.violation = e.violation;
    w.rhs_evaluations = e.rhs_evaluations;
    w.elapsed_us = e.elapsed_us;
    w.gains_hash = e.gains_hash;
  }
  return dds::AssignSequence(out.results, std::span<const dptune_v2_JobResult>(entries),
                             dptune_v2_MAX_BATCH, "result results");
}

ResultMessage::Key DecodeKey(const dptune_v2_Result& s) {
  return {BoundedString(s.run_id, sizeof s.run_id), BoundedString(s.worker_id, sizeof s.worker_id)};
}

Expected<ResultMessage> Decode(const dptune_v2_Result& s) {
  ResultMessage m;
  auto run = ReceivedString(s.run_id, "result run_id", true);
  if (!run.ok()) return run.status();
  auto worker = ReceivedString(s.worker_id, "result worker_id", true);
  if (!worker.ok()) return worker.status();
  auto detail = ReceivedString(s.detail, "result detail", false);
  if (!detail.ok()) return detail.status();
  m.run_id = std::move(*run);
  m.worker_id = std::move(*worker);
  m.detail = std::move(*detail);
  m.task_id = s.task_id;
  m.spec_hash = s.spec_hash;
  m.session = s.session;
  auto entries = ReceivedSpan(s.results, dptune_v2_MAX_BATCH, "result results");
  if (!entries.ok()) return entries.status();
  m.results.reserve(entries->size());
  for (const dptune_v2_JobResult& w : *entries) {
    auto status = FromWire(RawEnum(w.status));
    if (!status.ok()) return status.status();
    ResultMessage::Entry e;
    e.job_id = w.job_id;
    e.attempt = w.attempt;
    e.status = *status;
    e.cost = w.cost;
    e.ise = w.ise;
    e.iae = w.iae;
    e.itae = w.itae;
    e.effort = w.effort;
    e.violation = w.violation;
    e.rhs_evaluations = w.rhs_evaluations;
    e.elapsed_us = w.elapsed_us;
    e.gains_hash = w.gains_hash;
    m.results.push_back(e);
  }
  if (Status st = Check(m); !st.ok()) return st;
  return m;
}

DPTUNE_INSTANTIATE_MESSAGE(ResultMessage)

}  // namespace dptune::messages
