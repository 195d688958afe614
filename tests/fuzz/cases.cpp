#include "tests/fuzz/cases.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/messages/limits.hpp"
#include "common/dds/messages/result.hpp"
#include "common/dds/messages/task.hpp"
#include "common/dds/messages/traits.hpp"
#include "common/dds/messages/worker_status.hpp"
#include "common/dds/sample.hpp"
#include "config/config.hpp"
#include "config/config_proto.hpp"
#include "coordinator/results/checkpoint_file.hpp"
#include "coordinator/dds/task_scheduler.hpp"
#include "coordinator/dds/worker_registry.hpp"
#include "config/run_setup.hpp"
#include "coordinator/tuning_run.hpp"

namespace dptune::fuzz {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The input, consumed front to back; zeros once it runs out.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t U8() { return pos_ < size_ ? data_[pos_++] : 0; }
  template <typename T>
  T Raw() {
    static_assert(sizeof(T) <= sizeof(uint64_t));
    uint64_t bits = 0;
    for (size_t i = 0; i < sizeof(T); ++i) bits |= static_cast<uint64_t>(U8()) << (8 * i);
    T v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  size_t Below(size_t n) { return U8() % n; }
  bool Flip() { return (U8() & 1) != 0; }
  template <size_t N>
  void FillRaw(char (&dst)[N]) {
    for (size_t i = 0; i < N; ++i) dst[i] = static_cast<char>(U8());
  }
  /// A bounded string: the given text (NUL-padded) or raw bytes (maybe without a NUL).
  template <size_t N>
  void String(char (&dst)[N], const std::string& expected) {
    std::memset(dst, 0, N);
    if (Flip()) {
      std::memcpy(dst, expected.data(), std::min(expected.size(), N - 1));
    } else {
      FillRaw(dst);
    }
  }
  /// A double: often small and valid, sometimes any bit pattern or an infinity.
  double Value() {
    switch (Below(4)) {
      case 0: return Raw<double>();
      case 1: return kInf;
      default: return static_cast<double>(U8());
    }
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

void Check(bool ok) {
  if (!ok) std::abort();
}

/// An owned sequence buffer of exactly n elements (ASan sees one past the end), or none.
template <typename Seq, typename Elem>
void Buffer(Bytes& in, Seq& seq, std::unique_ptr<Elem[]>& storage, uint32_t n, uint32_t bound) {
  seq._length = n;
  seq._maximum = in.Flip() ? n : in.Raw<uint32_t>();
  seq._release = false;
  if (in.Below(8) == 0) {
    seq._buffer = nullptr;
    return;
  }
  (void)bound;
  storage.reset(new Elem[n]());
  seq._buffer = storage.get();
}

void CheckInvariants(const scheduling::SchedulerStats& s) {
  Check(s.tasks_issued == s.first_issues + s.reissued());
  Check(s.answered == s.results_accepted + s.duplicates + s.late + s.error_answers +
                          s.dropped_total());
}

}  // namespace

void ConfigCase(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto config = ParseConfigText(text, "fuzz");
  if (!config.ok()) {
    Check(!config.status().message().empty());
    return;
  }
  (void)SummariseConfig(text, "fuzz");  // the report's reading of any config that parses
  auto setup = MakeRunSetup(*config, "fuzz", std::nullopt);
  if (setup.ok()) {
    // What a worker makes of the RunSpec bytes is the coordinator's set-up (same hash, names).
    auto decoded = DecodeRunSetup(setup->config_bytes, "fuzz");
    Check(decoded.ok() && decoded->config_hash == setup->config_hash &&
          decoded->names == setup->names);
    (void)ValidateGains(setup->episode.controller, "fuzz");
  } else {
    Check(!setup.status().message().empty());
  }
}

void ResultCase(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  const std::string run_id = "run";
  const uint64_t spec_hash = 11, session = 22;
  const uint32_t dimension = static_cast<uint32_t>(1 + in.Below(messages::kMaxGains));
  scheduling::TaskScheduler scheduler({run_id, spec_hash, session, dimension}, {});
  const size_t workers = 1 + in.Below(3);
  for (size_t w = 0; w < workers; ++w) {
    scheduler.SetWorker("w" + std::to_string(w), static_cast<uint32_t>(1 + in.Below(4)),
                        static_cast<uint32_t>(1 + in.Below(200)));
  }
  const size_t n = in.Below(40);
  std::vector<scheduling::JobSpec> jobs(n);
  for (auto& j : jobs) {
    for (uint32_t d = 0; d < dimension; ++d) j.values.push_back(static_cast<double>(in.U8()));
  }
  scheduler.StartGeneration(std::move(jobs));
  std::vector<messages::TaskMessage> sent;
  (void)scheduler.Dispatch({}, [&](const messages::TaskMessage& m) {
    sent.push_back(m);
    return Status::Ok();
  });

  // The sample: each field raw or what a task sent asks for.
  const messages::TaskMessage* task = sent.empty() ? nullptr : &sent[in.Below(sent.size())];
  dds::Sample<dptune_v2_Result> r;
  in.String(r->run_id, run_id);
  in.String(r->worker_id, task ? task->worker_id : "w0");
  r->task_id = task && in.Flip() ? task->task_id : in.Raw<uint64_t>();
  r->spec_hash = in.Flip() ? spec_hash : in.Raw<uint64_t>();
  r->session = in.Flip() ? session : in.Raw<uint64_t>();
  in.FillRaw(r->detail);
  const uint32_t entries = static_cast<uint32_t>(
      task && in.Flip() ? task->jobs.size() : in.Below(messages::kMaxBatch + 3));
  std::unique_ptr<dptune_v2_JobResult[]> storage;
  Buffer(in, r->results, storage, entries, dptune_v2_MAX_BATCH);
  for (uint32_t i = 0; i < entries && r->results._buffer != nullptr; ++i) {
    dptune_v2_JobResult& e = r->results._buffer[i];
    const bool like_task = task != nullptr && i < task->jobs.size() && in.Flip();
    e.job_id = like_task ? task->jobs[i].job_id : in.Raw<uint64_t>();
    e.attempt = like_task ? task->jobs[i].attempt : in.Raw<uint32_t>();
    const int32_t status = in.Flip() ? static_cast<int32_t>(in.Below(8)) : in.Raw<int32_t>();
    std::memcpy(&e.status, &status, sizeof status);  // any value, as on the wire
    e.cost = in.Value();
    e.ise = in.Value();
    e.iae = in.Value();
    e.itae = in.Value();
    e.effort = in.Value();
    e.violation = in.Value();
    e.rhs_evaluations = in.Raw<uint64_t>();
    e.elapsed_us = in.Raw<uint32_t>();
    if (like_task && in.Flip()) {
      const auto g = task->GainsOf(i);
      e.gains_hash = messages::GainsHash(g.data(), g.size());
    } else {
      e.gains_hash = in.Raw<uint64_t>();
    }
  }
  auto decoded = messages::Decode(r.get());
  // The buffer is this function's: the sample's destructor must not see it (nor a _maximum the
  // input chose: Cyclone's free walks that many elements).
  const auto release = [&] {
    r->results._buffer = nullptr;
    r->results._length = r->results._maximum = 0;
  };
  if (!decoded.ok()) {
    Check(!decoded.status().message().empty());
    scheduler.OnUndecodable(messages::DecodeFailureReason(decoded.status()));
    CheckInvariants(scheduler.stats());
    release();
    return;
  }
  // What Decode lets through obeys the rules.
  for (const auto& e : decoded->results) {
    if (e.status == messages::JobStatus::kOk) Check(std::isfinite(e.cost) && e.cost >= 0);
    if (e.status != messages::JobStatus::kOk && e.status != messages::JobStatus::kPruned) {
      Check(std::isinf(e.cost) && e.cost > 0);
    }
  }
  for (const scheduling::Drop& d : scheduler.OnResult(*decoded, {})) Check(!d.reason.empty());
  CheckInvariants(scheduler.stats());
  // Whatever was accepted is what a well-behaved worker would have answered: finite or +inf.
  if (scheduler.GenerationDone()) {
    for (const EpisodeOutcome& c : scheduler.TakeResults()) Check(!std::isnan(c.cost));
  }
  release();
}

void WorkerStatusCase(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  const uint64_t session = 33;
  dds::Sample<dptune_v2_WorkerStatus> s;
  in.String(s->worker_id, "worker-1");
  s->protocol = in.Flip() ? messages::kProtocol : in.Raw<uint32_t>();
  in.FillRaw(s->host);
  s->pid = in.Raw<int32_t>();
  s->threads = in.Flip() ? static_cast<uint32_t>(in.Below(9)) : in.Raw<uint32_t>();
  s->slots = in.Flip() ? static_cast<uint32_t>(in.Below(300)) : in.Raw<uint32_t>();
  s->busy = in.Raw<uint32_t>();
  s->jobs_done = in.Raw<uint64_t>();
  const int32_t state = in.Flip() ? static_cast<int32_t>(in.Below(4)) : in.Raw<int32_t>();
  std::memcpy(&s->state, &state, sizeof state);
  const uint32_t n = static_cast<uint32_t>(in.Below(messages::kMaxReadySessions + 3));
  std::unique_ptr<uint64_t[]> storage;
  Buffer(in, s->ready_sessions, storage, n, dptune_v2_MAX_READY_SESSIONS);
  for (uint32_t i = 0; i < n && s->ready_sessions._buffer != nullptr; ++i) {
    s->ready_sessions._buffer[i] = in.Flip() ? session : in.Raw<uint64_t>() % 4;
  }
  auto decoded = messages::Decode(s.get());
  if (decoded.ok()) {
    Check(!decoded->worker_id.empty());
    Check(decoded->threads >= 1 && decoded->threads <= messages::kMaxThreads);
    Check(decoded->slots >= 1 && decoded->slots <= messages::kMaxSlots);
    Check(decoded->ready_sessions.size() <= messages::kMaxReadySessions);
    bool listed = false;
    for (uint64_t v : decoded->ready_sessions) {
      Check(v != 0);
      listed |= v == session;
    }
    Check(listed == decoded->Lists(session));
    scheduling::WorkerRegistry registry({session, "run"});
    const auto events = registry.OnStatus(*decoded, 1, {});
    Check(decoded->protocol == messages::kProtocol ? registry.KnownCount() == 1
                                                    : registry.KnownCount() == 0 && !events.empty());
  } else {
    Check(!decoded.status().message().empty());
  }
  s->ready_sessions._buffer = nullptr;
  s->ready_sessions._length = s->ready_sessions._maximum = 0;
}

void TaskCase(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  dds::Sample<dptune_v2_Task> t;
  in.String(t->run_id, "run");
  in.String(t->worker_id, "w");
  t->task_id = in.Raw<uint64_t>() % 4;
  t->spec_hash = in.Raw<uint64_t>();
  t->session = in.Raw<uint64_t>() % 4;
  t->dimension = in.Flip() ? static_cast<uint32_t>(in.Below(messages::kMaxGains + 2))
                           : in.Raw<uint32_t>();
  const uint32_t jobs = static_cast<uint32_t>(in.Below(messages::kMaxBatch + 3));
  std::unique_ptr<dptune_v2_Job[]> job_storage;
  Buffer(in, t->jobs, job_storage, jobs, dptune_v2_MAX_BATCH);
  for (uint32_t i = 0; i < jobs && t->jobs._buffer != nullptr; ++i) {
    dptune_v2_Job& j = t->jobs._buffer[i];
    j.job_id = in.Flip() ? i + 1 : in.Raw<uint64_t>() % 8;
    j.attempt = in.Raw<uint32_t>();
    j.scenario = in.Raw<uint32_t>();
    j.cost_bound = in.Value();
  }
  const uint32_t gains = in.Flip() ? jobs * t->dimension % (dptune_v2_MAX_BATCH_GAINS + 2)
                                   : static_cast<uint32_t>(in.Below(dptune_v2_MAX_BATCH_GAINS + 2));
  std::unique_ptr<double[]> gain_storage;
  Buffer(in, t->gains, gain_storage, gains, dptune_v2_MAX_BATCH_GAINS);
  for (uint32_t i = 0; i < gains && t->gains._buffer != nullptr; ++i) {
    t->gains._buffer[i] = in.Value();
  }
  auto decoded = messages::Decode(t.get());
  if (decoded.ok()) {
    Check(decoded->task_id != 0 && decoded->session != 0);
    Check(decoded->dimension >= 1 && decoded->dimension <= messages::kMaxGains);
    Check(!decoded->jobs.empty() && decoded->jobs.size() <= messages::kMaxBatch);
    Check(decoded->gains.size() == decoded->jobs.size() * decoded->dimension);
    for (double g : decoded->gains) Check(std::isfinite(g));
    for (size_t i = 0; i < decoded->jobs.size(); ++i) {
      Check(decoded->GainsOf(i).size() == decoded->dimension);
      Check(!std::isnan(decoded->jobs[i].cost_bound) && decoded->jobs[i].cost_bound >= 0);
    }
  } else {
    Check(!decoded.status().message().empty());
  }
  t->jobs._buffer = nullptr;
  t->jobs._length = t->jobs._maximum = 0;
  t->gains._buffer = nullptr;
  t->gains._length = t->gains._maximum = 0;
}

namespace {

RunSetup CheckpointSetup(bool multi_objective) {
  std::string text = "scenario { t_final_s: 300 }\n"
                     "search { name: \"kq1\" lower: 0.01 upper: 10 }\n"
                     "search { name: \"kq3\" lower: 0.01 upper: 10 }\n"
                     "optimizer { swarm_size: 4 max_iterations: 5 seed: 1 }\n";
  if (multi_objective) text += "cost { objectives: [ISE, EFFORT] }\n";
  auto config = ParseConfigText(text, "fuzz");
  Check(config.ok());
  auto setup = MakeRunSetup(*config, "fuzz", std::nullopt);
  Check(setup.ok());
  return *setup;
}

}  // namespace

void CheckpointCase(const uint8_t* data, size_t size) {
  static const RunSetup single = CheckpointSetup(false);
  static const RunSetup multi = CheckpointSetup(true);
  if (size == 0) return;
  const bool multi_objective = (data[0] & 1) != 0;
  const bool seal = (data[0] & 2) != 0;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::string file = seal ? SealCheckpoint(rest) : rest;
  const RunSetup& setup = multi_objective ? multi : single;
  const std::string path = "fuzz/checkpoint.textproto";
  auto checkpoint = CheckCheckpointFile(file, path, setup);
  if (!checkpoint.ok()) {
    Check(checkpoint.status().message().find(path) != std::string::npos);
    return;
  }
  // Accepted: sealed, of this run's kind and config, complete.
  Check(UnsealCheckpoint(file, path).ok());
  Check(checkpoint->has_mopso() == multi_objective);
  Check(checkpoint->config_hash() == setup.config_hash);
  Check(!checkpoint->written_by().empty());
}

}  // namespace dptune::fuzz
