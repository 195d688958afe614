#pragma once
/// A run's results directory, as the run loop writes it (the files: coordinator/tuning_run.hpp).
/// One place knows how its files are started, continued after a resume, written after every
/// iteration and in what order:
///
///   auto dir = ResultsDir::Lock(path);                 // one writer per directory
///   dir->StartFresh(config_text, history_header, evaluations_header);
///     or dir->Resume(checkpoint, iteration, history_header, evaluations_header);
///   dir->AppendIteration(evaluation_rows, history_row, checkpoint);   // every iteration
///   dir->Flush();  dir->WriteBest(best);                             // at the end
///
/// AppendIteration hands the files to a background thread (an fsync costs a fifth of a DDS
/// iteration of the paper's problem) in the order evaluations.csv rows, history.csv row,
/// checkpoint: a crash leaves rows of at most one iteration beyond the checkpoint, and each
/// checkpoint records the length and FNV-1a of both CSVs with its iteration counted, so that a
/// resume proves the files are those the run wrote (and cuts off the rows after it).

#include <memory>
#include <string>
#include <string_view>

#include "checkpoint.pb.h"
#include "common/status.hpp"
#include "coordinator/results/best_record.hpp"

namespace dptune::results {

class ResultsDir {
 public:
  static constexpr std::string_view kConfigFile = "config.textproto";
  static constexpr std::string_view kCheckpointFile = "checkpoint.textproto";
  /// The checkpoint's name in results directories of older dptune versions (the same protobuf
  /// text): a resume reads it when kCheckpointFile is absent, and Resume renames it.
  static constexpr std::string_view kLegacyCheckpointFile = "checkpoint.pb";
  static constexpr std::string_view kHistoryFile = "history.csv";
  static constexpr std::string_view kEvaluationsFile = "evaluations.csv";
  static constexpr std::string_view kBestFile = "best.json";

  /// The checkpoint a resume of `dir` reads: dir/checkpoint.textproto, else dir/checkpoint.pb
  /// when only that one (an older dptune's) is there; dir/checkpoint.textproto when neither is.
  static std::string CheckpointPathIn(const std::string& dir);
  /// Whether `dir` holds a checkpoint, under either name.
  static bool HasCheckpoint(const std::string& dir);

  /// Creates `dir` if need be, checks that it is writable with `min_free_bytes` free, and takes
  /// its writer lock (DirectoryLock: a second run or --resume of it is refused, naming the
  /// owner). Nothing is written yet.
  static Expected<ResultsDir> Lock(const std::string& dir, uint64_t min_free_bytes);

  ResultsDir(ResultsDir&&) noexcept;
  ResultsDir& operator=(ResultsDir&&) = delete;
  /// Finishes the writes queued (their failure is Flush's to report), then unlocks.
  ~ResultsDir();

  const std::string& dir() const;
  /// dir/file.
  std::string PathOf(std::string_view file) const;

  /// A fresh run: config.textproto, and history.csv and evaluations.csv with their headers
  /// only (what was there is replaced).
  Status StartFresh(const std::string& config_text, const std::string& history_header,
                    const std::string& evaluations_header);

  /// A resumed run at `checkpoint` (its swarm at `iteration`): both CSVs are checked against
  /// the checkpoint before either changes (a refused resume leaves the directory as it was),
  /// then cut back to it and opened for appending. With the checkpoint's digests a missing,
  /// shorter or different file is refused (its lost rows cannot be rebuilt); an older
  /// checkpoint without them needs the header and keeps the rows up to `iteration`. Refusals
  /// are InvalidArgument (exit 2) naming the file and the way out. A checkpoint read under its
  /// old name is written as checkpoint.textproto and the old file removed.
  Status Resume(const pb::Checkpoint& checkpoint, int iteration,
                const std::string& history_header, const std::string& evaluations_header);

  /// config.textproto, now (atomically): a resume with new stop criteria takes the new config.
  Status WriteConfig(const std::string& config_text);
  /// checkpoint.textproto, now (atomically, sealed), with both CSVs' digests as they stand.
  Status WriteCheckpoint(pb::Checkpoint checkpoint);

  /// One iteration: `evaluation_rows` (whole lines) appended to evaluations.csv, `history_row`
  /// to history.csv, then `checkpoint` (its CSV digests set here) replaces checkpoint.textproto, in
  /// that order on the writer's thread. Returns the first failed write's Status (the disk
  /// full...): once one failed, nothing more is written.
  Status AppendIteration(std::string evaluation_rows, std::string history_row,
                         pb::Checkpoint checkpoint);
  /// Waits for every queued write; the first failure's Status.
  Status Flush();

  /// best.json, atomically (after Flush: best.json never gets ahead of the checkpoint).
  Status WriteBest(const BestRecord& best);
  /// Any other file of the directory (pareto.csv, ...), atomically.
  Status WriteFile(std::string_view file, const std::string& bytes);

 private:
  struct Impl;
  explicit ResultsDir(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dptune::results
