#include "coordinator/dds/task_scheduler.hpp"

#include <algorithm>
#include <cmath>

#include "common/field_error.hpp"
#include "common/dds/messages/limits.hpp"

namespace dptune::scheduling {
namespace {

using messages::JobStatus;

sim::EpisodeStatus ToEpisodeStatus(JobStatus s) {
  switch (s) {
    case JobStatus::kDiverged: return sim::EpisodeStatus::kDiverged;
    case JobStatus::kNonFinite: return sim::EpisodeStatus::kNonFinite;
    case JobStatus::kStepSizeUnderflow: return sim::EpisodeStatus::kStepSizeUnderflow;
    case JobStatus::kTooManySteps: return sim::EpisodeStatus::kTooManySteps;
    case JobStatus::kPruned: return sim::EpisodeStatus::kPruned;
    default: return sim::EpisodeStatus::kOk;
  }
}

size_t CeilDiv(size_t a, size_t b) { return b == 0 ? a : (a + b - 1) / b; }

}  // namespace

int64_t SchedulerStats::dropped_total() const {
  int64_t n = 0;
  for (const auto& [reason, count] : dropped) n += count;
  return n;
}

Status TaskScheduler::Options::Validate() const {
  if (Status s = CheckFieldAtLeast("--max-attempts", max_attempts, 1); !s.ok()) return s;
  if (Status s = CheckFieldAtLeast("task timeout [ns]", task_timeout.count(), 0); !s.ok()) return s;
  if (Status s = CheckFieldInRange("max batch", static_cast<int64_t>(max_batch), 1,
                                   messages::kMaxBatch);
      !s.ok()) {
    return s;
  }
  if (!(uniform_dispersion >= 0)) {
    return InvalidArgument("uniform dispersion: must be >= 0, is " +
                           std::to_string(uniform_dispersion));
  }
  if (Status s = CheckFieldAtLeast("min dispersion samples", min_dispersion_samples, 1); !s.ok()) {
    return s;
  }
  if (Status s = CheckFieldAtLeast("max round time [ns]", max_round_time.count(), 0); !s.ok()) {
    return s;
  }
  return CheckFieldAtLeast("max tasks per worker", max_tasks_per_worker, 1);
}

TaskScheduler::TaskScheduler(Identity identity, Options options)
    : identity_(std::move(identity)), options_(options) {}

// ---- workers ----

void TaskScheduler::SetWorker(const std::string& id, uint32_t threads, uint32_t slots) {
  Worker& w = workers_[id];
  w.threads = std::max<uint32_t>(threads, 1);
  w.slots = std::max<uint32_t>(slots, 1);
  w.accepting = true;
}

void TaskScheduler::PauseWorker(const std::string& id) {
  auto it = workers_.find(id);
  if (it != workers_.end()) it->second.accepting = false;
}

size_t TaskScheduler::RemoveWorker(const std::string& id) {
  auto it = workers_.find(id);
  if (it == workers_.end()) return 0;
  const size_t held = it->second.jobs_in_flight;
  std::vector<uint64_t> open;
  for (uint64_t t : open_tasks_) {
    if (tasks_.at(t).worker == id) open.push_back(t);
  }
  for (uint64_t t : open) CloseTask(t, tasks_.at(t), Requeue::kLost);
  workers_.erase(id);
  return held;
}

int TaskScheduler::AcceptingWorkers() const {
  int n = 0;
  for (const auto& [id, w] : workers_) n += w.accepting ? 1 : 0;
  return n;
}

uint32_t TaskScheduler::TotalThreads() const {
  uint32_t n = 0;
  for (const auto& [id, w] : workers_) n += w.accepting ? w.threads : 0;
  return n;
}

size_t TaskScheduler::InFlight(const std::string& worker) const {
  auto it = workers_.find(worker);
  return it == workers_.end() ? 0 : it->second.jobs_in_flight;
}

// ---- batching ----

size_t TaskScheduler::BatchSize(uint32_t threads) const {
  // Unknown cost: singles, until the first answers say what a job takes.
  if (mean_job_s_ <= 0) return 1;
  // The work of target_batch_time per thread, so that the per-message cost stays a few per cent
  // of it; at least message_overhead of work; enough per message that max_tasks_per_worker
  // messages keep every thread busy.
  const double per_thread = std::chrono::duration<double>(options_.target_batch_time).count();
  const double overhead = std::chrono::duration<double>(options_.message_overhead).count();
  size_t k = static_cast<size_t>(std::ceil(threads * per_thread / mean_job_s_));
  k = std::max(k, static_cast<size_t>(std::ceil(overhead / mean_job_s_)));
  k = std::max(k, CeilDiv(2 * static_cast<size_t>(threads),
                          static_cast<size_t>(options_.max_tasks_per_worker)));
  return std::clamp<size_t>(k, 1, options_.max_batch);
}

size_t TaskScheduler::TargetInFlight(uint32_t threads, uint32_t slots) const {
  // Enough to keep every thread busy across a round trip: two jobs per thread, two batches, and
  // min_share_time of work per thread; never more than the worker's slots or its open tasks.
  size_t target = std::max<size_t>(2 * static_cast<size_t>(threads), 2 * BatchSize(threads));
  if (mean_job_s_ > 0) {
    const double share = std::chrono::duration<double>(options_.min_share_time).count();
    target = std::max(target, static_cast<size_t>(std::ceil(threads * share / mean_job_s_)));
  }
  target = std::min(target, options_.max_batch * static_cast<size_t>(options_.max_tasks_per_worker));
  return std::min<size_t>(target, slots);
}

uint32_t TaskScheduler::ThreadsNeeded(size_t queued, uint32_t available) const {
  if (mean_job_s_ <= 0 || available == 0) return available;
  // A thread that gets work should get min_share_time of it: cheap work goes to as few workers
  // as it keeps busy (every worker that takes part costs a wake-up and a round trip per task).
  const double share = std::chrono::duration<double>(options_.min_share_time).count();
  const double needed = std::ceil(static_cast<double>(queued) * mean_job_s_ / share);
  return static_cast<uint32_t>(std::clamp<double>(needed, 1.0, available));
}

bool TaskScheduler::JobsUniform() const {
  return job_samples_ >= options_.min_dispersion_samples && mean_job_s_ > 0 &&
         dev_job_s_ <= options_.uniform_dispersion * mean_job_s_;
}

bool TaskScheduler::OneRound(size_t queued, uint32_t threads) const {
  if (!JobsUniform() || threads == 0) return false;
  const double per_thread = static_cast<double>(CeilDiv(queued, threads)) * mean_job_s_;
  return per_thread <= std::chrono::duration<double>(options_.max_round_time).count();
}

// ---- generations ----

void TaskScheduler::StartGeneration(std::vector<JobSpec> specs) {
  // Tasks of earlier generations: the closed ones are forgotten (their late answers are counted
  // by id), the open ones keep their worker's capacity until answered, expired or lost.
  for (auto it = tasks_.begin(); it != tasks_.end();) {
    if (!it->second.open) {
      it = tasks_.erase(it);
    } else {
      it->second.current = false;
      ++it;
    }
  }
  jobs_.clear();
  jobs_.resize(specs.size());
  queue_.clear();
  generation_base_ = next_job_id_;
  next_job_id_ += specs.size();
  for (size_t i = 0; i < specs.size(); ++i) {
    Job& j = jobs_[i];
    j.gains_hash = messages::GainsHash(specs[i].values.data(), specs[i].values.size());
    j.spec = std::move(specs[i]);
    j.queued = true;
    queue_.push_back(i);
  }
  remaining_ = jobs_.size();
  failure_.reset();
}

TaskScheduler::Job* TaskScheduler::FindJob(uint64_t job_id) {
  if (job_id < generation_base_ || job_id - generation_base_ >= jobs_.size()) return nullptr;
  return &jobs_[job_id - generation_base_];
}

void TaskScheduler::RequeueJob(uint64_t job_id, Requeue why) {
  Job* j = FindJob(job_id);
  if (j == nullptr || j->done || j->queued || j->open_attempts > 0 || failure_) return;
  if (static_cast<int>(j->attempts.size()) >= options_.max_attempts) {
    const size_t index = job_id - generation_base_;
    failure_ = Unavailable("run " + identity_.run_id + ": job " + std::to_string(job_id) +
                           " (job " + std::to_string(index) + " of the iteration) failed " +
                           std::to_string(j->attempts.size()) + " attempts (--max-attempts)" +
                           (j->last_error.empty() ? "" : ": " + j->last_error));
    return;
  }
  j->queued = true;
  j->pending = why;
  queue_.push_back(job_id - generation_base_);
}

std::chrono::nanoseconds TaskScheduler::Timeout(const Worker& w, size_t jobs_after) const {
  if (options_.task_timeout.count() > 0) return options_.task_timeout;
  const double rounds = std::ceil(static_cast<double>(jobs_after) / w.threads);
  const auto adaptive = std::chrono::duration<double>(10.0 * slowest_job_s_ * std::max(rounds, 1.0));
  return std::max(options_.min_task_timeout,
                  std::chrono::duration_cast<std::chrono::nanoseconds>(adaptive));
}

size_t TaskScheduler::Dispatch(TimePoint now, const Send& send) {
  size_t sent = 0;
  if (failure_ || queue_.empty()) return 0;
  // Who takes part (docs/dds.md, "Batching"): the workers with room, in a stable order, until
  // their threads reach what the waiting work needs; each gets its share of the queue by threads
  // (capped by what it should hold), sent in batches.
  struct Pick {
    std::string id;
    size_t allowance = 0;
  };
  std::vector<Pick> picks;
  uint32_t available = 0;
  for (const auto& [id, w] : workers_) {
    if (w.accepting && w.tasks_open < options_.max_tasks_per_worker &&
        w.jobs_in_flight < TargetInFlight(w.threads, w.slots)) {
      available += w.threads;
    }
  }
  const uint32_t needed = ThreadsNeeded(queue_.size(), available);
  uint32_t picked_threads = 0;
  for (const auto& [id, w] : workers_) {
    if (picked_threads >= needed) break;
    const size_t target = TargetInFlight(w.threads, w.slots);
    if (!w.accepting || w.tasks_open >= options_.max_tasks_per_worker || w.jobs_in_flight >= target) {
      continue;
    }
    picks.push_back({id, target - w.jobs_in_flight});
    picked_threads += w.threads;
  }
  const size_t queued = queue_.size();
  // Uniform, cheap work goes out in one round: each worker its whole share, as few Tasks as
  // max_batch allows; otherwise in batches that follow the answers. The share is of all the
  // threads the queue needs, not only of those with room now: a worker that has room first does
  // not take the others' part.
  const uint32_t round_threads = std::max(ThreadsNeeded(queued, TotalThreads()), picked_threads);
  const bool one_round = !picks.empty() && OneRound(queued, round_threads);
  for (Pick& p : picks) {
    const Worker& w = workers_.at(p.id);
    const size_t share = std::max<size_t>(
        1, CeilDiv(queued * w.threads, std::max(one_round ? round_threads : picked_threads, 1u)));
    if (one_round) {
      const size_t cap = std::min<size_t>(
          w.slots, options_.max_batch * static_cast<size_t>(options_.max_tasks_per_worker));
      const size_t room = cap > w.jobs_in_flight ? cap - w.jobs_in_flight : 0;
      p.allowance = std::max(p.allowance, std::min(share, room));
    }
    p.allowance = std::min(p.allowance, share);
  }
  const int64_t batches_before = stats_.batches_issued;
  // Round by round, one task per picked worker, so that a short queue spreads over them.
  bool progress = true;
  while (!queue_.empty() && progress) {
    progress = false;
    for (Pick& p : picks) {
      if (queue_.empty()) break;
      Worker& w = workers_.at(p.id);
      if (p.allowance == 0 || w.tasks_open >= options_.max_tasks_per_worker) continue;
      const size_t k =
          std::min(one_round ? options_.max_batch : BatchSize(w.threads), p.allowance);
      messages::TaskMessage m;
      m.run_id = identity_.run_id;
      m.worker_id = p.id;
      m.task_id = next_task_id_;
      m.spec_hash = identity_.spec_hash;
      m.session = identity_.session;
      m.dimension = identity_.dimension;
      std::vector<size_t> taken;
      while (taken.size() < k && !queue_.empty()) {
        const size_t index = queue_.front();
        queue_.pop_front();
        Job& j = jobs_[index];
        j.queued = false;
        if (j.done) continue;
        taken.push_back(index);
        const uint64_t job_id = generation_base_ + index;
        m.jobs.push_back({job_id, static_cast<uint32_t>(j.attempts.size()), j.spec.scenario,
                          j.spec.cost_bound});
        m.gains.insert(m.gains.end(), j.spec.values.begin(), j.spec.values.end());
      }
      if (taken.empty()) continue;
      if (Status s = send(m); !s.ok()) {
        ++stats_.write_errors;
        p.allowance = 0;  // no more to this worker in this call
        for (auto it = taken.rbegin(); it != taken.rend(); ++it) {
          jobs_[*it].queued = true;
          queue_.push_front(*it);
        }
        continue;
      }
      ++next_task_id_;
      Task task;
      task.worker = p.id;
      task.deadline = now + Timeout(w, w.jobs_in_flight + taken.size());
      for (size_t n = 0; n < taken.size(); ++n) {
        Job& j = jobs_[taken[n]];
        const uint32_t attempt = m.jobs[n].attempt;
        task.jobs.emplace_back(m.jobs[n].job_id, attempt);
        j.attempts.push_back({m.task_id, p.id, true});
        ++j.open_attempts;
        ++stats_.tasks_issued;
        if (attempt == 0) {
          ++stats_.first_issues;
        } else {
          switch (j.pending.value_or(Requeue::kError)) {
            case Requeue::kLost: ++stats_.reissued_lost; break;
            case Requeue::kDeadline: ++stats_.reissued_deadline; break;
            case Requeue::kError: ++stats_.reissued_error; break;
          }
        }
        j.pending.reset();
      }
      ++stats_.batches_issued;
      w.jobs_in_flight += taken.size();
      ++w.tasks_open;
      p.allowance -= std::min(p.allowance, taken.size());
      open_tasks_.insert(m.task_id);
      tasks_.emplace(m.task_id, std::move(task));
      ++sent;
      progress = true;
    }
  }
  if (one_round && stats_.batches_issued > batches_before) ++stats_.one_round_dispatches;
  return sent;
}

void TaskScheduler::CloseTask(uint64_t task_id, Task& task, std::optional<Requeue> requeue_open) {
  if (!task.open) return;
  task.open = false;
  open_tasks_.erase(task_id);
  if (auto w = workers_.find(task.worker); w != workers_.end()) {
    w->second.jobs_in_flight -= std::min(w->second.jobs_in_flight, task.jobs.size());
    --w->second.tasks_open;
  }
  for (const auto& [job_id, attempt] : task.jobs) {
    Job* j = FindJob(job_id);
    if (j == nullptr || attempt >= j->attempts.size()) continue;
    Attempt& a = j->attempts[attempt];
    if (!a.open) continue;
    a.open = false;
    --j->open_attempts;
    if (requeue_open) RequeueJob(job_id, *requeue_open);
  }
  // A closed task of an earlier generation can no longer be answered usefully.
  if (!task.current) tasks_.erase(task_id);
}

void TaskScheduler::Count(const std::string& reason, int64_t entries) {
  stats_.dropped[reason] += entries;
}

void TaskScheduler::OnUndecodable(std::string_view reason) {
  ++stats_.results_received;
  ++stats_.answered;  // a refused sample counts as one answer, whatever it held
  Count(std::string(reason), 1);
}

std::vector<Drop> TaskScheduler::OnResult(const messages::ResultMessage& r, TimePoint) {
  std::vector<Drop> drops;
  const auto entries = static_cast<int64_t>(r.results.size());
  ++stats_.results_received;
  stats_.answered += entries;
  auto drop_all = [&](const char* reason, std::string detail) {
    Count(reason, entries);
    drops.push_back({reason, r.worker_id, std::move(detail)});
    return drops;
  };
  if (r.run_id != identity_.run_id) return drop_all("foreign_run", "run id '" + r.run_id + "'");
  if (r.spec_hash != identity_.spec_hash) {
    return drop_all("spec_hash", "spec hash " + std::to_string(r.spec_hash));
  }
  if (r.session != identity_.session) {
    return drop_all("session", "another coordinator process's session (a restarted run), task " +
                                   std::to_string(r.task_id));
  }
  auto it = tasks_.find(r.task_id);
  if (it == tasks_.end()) {
    if (r.task_id < next_task_id_) {  // a task of an earlier generation, closed and forgotten
      stats_.late += entries;
      return drops;
    }
    return drop_all("unknown_task", "task " + std::to_string(r.task_id) + " was never issued");
  }
  const uint64_t task_id = it->first;
  Task& task = it->second;
  if (r.worker_id != task.worker) {
    return drop_all("worker", "task " + std::to_string(task_id) + " went to '" + task.worker + "'");
  }
  std::set<std::pair<uint64_t, uint32_t>> answered;  // valid entries (attempts answered)
  for (const messages::ResultMessage::Entry& e : r.results) {
    const auto key = std::make_pair(e.job_id, e.attempt);
    // Entries come in the task's order: look there first, then search.
    const size_t n = static_cast<size_t>(&e - r.results.data());
    const bool in_task = (n < task.jobs.size() && task.jobs[n] == key) ||
                         std::find(task.jobs.begin(), task.jobs.end(), key) != task.jobs.end();
    if (!in_task) {
      Count("attempt", 1);
      drops.push_back({"attempt", r.worker_id,
                       "attempt " + std::to_string(e.attempt) + " of job " +
                           std::to_string(e.job_id) + " is not in task " + std::to_string(task_id)});
      continue;
    }
    Job* j = FindJob(e.job_id);
    if (j == nullptr) {
      ++stats_.late;
      answered.insert(key);
      continue;
    }
    if (e.gains_hash != j->gains_hash) {
      Count("gains_mismatch", 1);
      drops.push_back({"gains_mismatch", r.worker_id,
                       "job " + std::to_string(e.job_id) + " was simulated with other gains"});
      continue;
    }
    if (e.status == JobStatus::kPruned && std::isinf(j->spec.cost_bound)) {
      Count("status", 1);
      drops.push_back({"status", r.worker_id,
                       "job " + std::to_string(e.job_id) + " pruned, but it had no cost bound"});
      continue;
    }
    if (e.status == JobStatus::kPruned && IntegralValue(e, j->spec.bound_on) < j->spec.cost_bound) {
      Count("cost", 1);
      drops.push_back({"cost", r.worker_id,
                       "job " + std::to_string(e.job_id) + " pruned below its cost bound"});
      continue;
    }
    answered.insert(key);
    Attempt& a = j->attempts[e.attempt];
    if (a.open) {
      a.open = false;
      --j->open_attempts;
    }
    if (j->done) {
      ++stats_.duplicates;
      continue;
    }
    if (e.status == JobStatus::kError) {
      ++stats_.error_answers;
      j->last_error = r.worker_id + ": " + r.detail;
      RequeueJob(e.job_id, Requeue::kError);
      continue;
    }
    j->done = true;
    --remaining_;
    ++stats_.results_accepted;
    ++stats_.accepted_by_worker[r.worker_id];
    // A job takes at least the 1 us the worker's clock resolves (a zero-cost fake episode
    // reports 0): the mean never decays to "unknown".
    const double elapsed = std::max(static_cast<double>(e.elapsed_us), 1.0) * 1e-6;
    // The deviation from the mean so far, averaged over the first answers, then a slower running
    // mean than the job time's own (a dispersion needs more samples to mean anything).
    ++job_samples_;
    if (job_samples_ > 1) {
      const double w = std::max(0.05, 1.0 / static_cast<double>(job_samples_ - 1));
      dev_job_s_ = (1 - w) * dev_job_s_ + w * std::abs(elapsed - mean_job_s_);
    }
    mean_job_s_ = mean_job_s_ == 0 ? elapsed : 0.8 * mean_job_s_ + 0.2 * elapsed;
    slowest_job_s_ = std::max(slowest_job_s_, elapsed);
    EpisodeOutcome& c = j->result;
    c.cost = e.cost;
    c.status = ToEpisodeStatus(e.status);
    c.ise = e.ise;
    c.iae = e.iae;
    c.itae = e.itae;
    c.effort = e.effort;
    c.violation = e.violation;
    c.rhs_evaluations = static_cast<int64_t>(e.rhs_evaluations);
    c.worker = r.worker_id;
  }
  // The task is answered (by at least one valid entry: forged or broken entries alone change
  // nothing): its capacity is free; a job it held that the answer left out is re-issued.
  if (task.open && !answered.empty()) {
    for (const auto& key : task.jobs) {
      if (answered.count(key) != 0) continue;
      if (Job* j = FindJob(key.first); j != nullptr && !j->done) {
        j->last_error = r.worker_id + ": left job " + std::to_string(key.first) + " unanswered";
      }
    }
    CloseTask(task_id, task, Requeue::kError);
  }
  return drops;
}

std::vector<Expiry> TaskScheduler::Tick(TimePoint now) {
  std::vector<Expiry> expired;
  std::vector<uint64_t> ids;
  for (uint64_t t : open_tasks_) {
    if (now >= tasks_.at(t).deadline) ids.push_back(t);
  }
  for (uint64_t t : ids) {
    Task& task = tasks_.at(t);
    expired.push_back({t, task.worker, task.jobs.size()});
    CloseTask(t, task, Requeue::kDeadline);
  }
  return expired;
}

std::optional<TimePoint> TaskScheduler::NextDeadline() const {
  std::optional<TimePoint> next;
  for (uint64_t t : open_tasks_) {
    const TimePoint d = tasks_.at(t).deadline;
    if (!next || d < *next) next = d;
  }
  return next;
}

bool TaskScheduler::Stuck() const {
  if (queue_.empty()) return false;
  for (const auto& [id, w] : workers_) {
    if (w.accepting && w.tasks_open < options_.max_tasks_per_worker &&
        w.jobs_in_flight < w.slots) {
      return false;
    }
  }
  return true;
}

std::vector<EpisodeOutcome> TaskScheduler::TakeResults() {
  std::vector<EpisodeOutcome> out;
  out.reserve(jobs_.size());
  for (Job& j : jobs_) out.push_back(std::move(j.result));
  return out;
}

}  // namespace dptune::scheduling
