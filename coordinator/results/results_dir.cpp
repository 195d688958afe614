#include "coordinator/results/results_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <utility>

#include "common/files.hpp"
#include "common/hash.hpp"
#include "common/logging.hpp"
#include "coordinator/results/checkpoint_file.hpp"

namespace dptune::results {
namespace {

namespace fs = std::filesystem;

// The length and FNV-1a of a CSV's bytes so far. The run's thread keeps it as it hands rows to
// the writer, and each checkpoint records it (Checkpoint.history_csv / evaluations_csv), so that
// a resume can prove the files are the ones the run wrote up to that checkpoint.
struct CsvDigest {
  uint64_t bytes = 0;
  uint64_t hash = kFnv1a64Offset;
  void Add(std::string_view text) {
    bytes += text.size();
    hash = Fnv1a64(text, hash);
  }
  void ToProto(pb::CsvDigest* out) const {
    out->set_bytes(bytes);
    out->set_fnv1a64(hash);
  }
};

// Appends rows to a CSV file; the header is written when the file is new. Open and digest()
// belong to the run's thread, Write to the background writer's: Account(rows) on the run's
// thread, then Write(rows) on the writer's, keeps the digest equal to the file once written.
class CsvAppender {
 public:
  /// `start`: the digest of the file as it is (a resumed run's, checked); ignored when fresh.
  Status Open(const std::string& path, const std::string& header, bool append,
              const CsvDigest& start = {}) {
    const bool fresh = !append || !fs::exists(path);
    out_.open(path, fresh ? std::ios::trunc : std::ios::app);
    if (!out_) return IoError(path + ": cannot open for writing");
    digest_ = fresh ? CsvDigest{} : start;
    if (fresh) {
      out_ << header << '\n';
      digest_.Add(header + '\n');
    }
    path_ = path;
    return Status::Ok();
  }
  void Account(std::string_view rows) { digest_.Add(rows); }
  const CsvDigest& digest() const { return digest_; }
  Status Write(const std::string& rows) {
    out_ << rows;
    out_.flush();
    if (!out_) return IoError(path_ + ": write failed (disk full?)");
    return Status::Ok();
  }

 private:
  std::ofstream out_;
  std::string path_;
  CsvDigest digest_;
};

// What a resumed run keeps of one CSV: its first bytes, those the checkpoint vouches for.
struct KeptCsv {
  std::string path;
  std::string kept;        ///< the file's bytes up to the checkpoint's iteration
  uint64_t file_bytes = 0;  ///< the file's length now

  CsvDigest digest() const {
    CsvDigest d;
    d.Add(kept);
    return d;
  }
  /// Drops what follows `kept` (rows of an iteration after the checkpoint, perhaps torn).
  Status Apply(int last_iteration) const {
    if (kept.size() == file_bytes) return Status::Ok();
    spdlog::info("{}: {} bytes after the checkpoint's iteration {} dropped (they are redone)",
                 path, file_bytes - kept.size(), last_iteration);
    return WriteFileAtomically(path, kept);
  }
};

// Checks a resumed run's CSV against its checkpoint; refuses (exit 2) what cannot agree. With
// the checkpoint's digest (every checkpoint since 2026-12-17) the file's first `bytes` must hash
// to it, so a missing, shorter or different file (cut, edited, or copied in from another run)
// is refused: its lost rows cannot be rebuilt from the checkpoint. Without one (an older
// checkpoint) the first line must be `header`; rows after `last_iteration` or torn are dropped.
Expected<KeptCsv> CheckCsv(const std::string& path, const std::string& header,
                           const pb::CsvDigest* recorded, int last_iteration) {
  const std::string iteration = std::to_string(last_iteration);
  auto text = ReadFile(path);
  if (!text.ok()) {
    return InvalidArgument(path + ": missing, but the checkpoint of iteration " + iteration +
                           " continues it; restore the file or start a new run");
  }
  KeptCsv result{path, std::string(), text->size()};
  if (recorded != nullptr) {
    const uint64_t bytes = recorded->bytes();
    const auto refuse = [&](const std::string& what) {
      return InvalidArgument(path + ": " + what + " the checkpoint of iteration " + iteration +
                             " recorded (" + std::to_string(bytes) + " bytes, fnv1a64 " +
                             std::to_string(recorded->fnv1a64()) +
                             "): it was cut, edited or copied from another run; restore it or "
                             "start a new run");
    };
    if (text->size() < bytes) {
      return refuse("has " + std::to_string(text->size()) + " bytes, fewer than");
    }
    result.kept = text->substr(0, bytes);
    if (Fnv1a64(result.kept) != recorded->fnv1a64()) {
      return refuse("its first " + std::to_string(bytes) + " bytes differ from those");
    }
    return result;
  }
  if (text->compare(0, header.size() + 1, header + '\n') != 0) {
    return InvalidArgument(path + ": its first line is not this run's header (" + header +
                           "); restore the file or start a new run");
  }
  for (size_t start = 0; start < text->size();) {
    const size_t end = text->find('\n', start);
    if (end == std::string::npos) break;  // a torn last line is dropped
    const std::string_view line(text->data() + start, end - start + 1);
    if (start == 0 || std::atoi(line.data()) <= last_iteration) result.kept += line;
    start = end + 1;
  }
  return result;
}

}  // namespace

struct ResultsDir::Impl {
  Impl(std::string dir_in, DirectoryLock lock_in) : dir(std::move(dir_in)), lock(std::move(lock_in)) {}

  std::string Path(std::string_view file) const { return (fs::path(dir) / file).string(); }

  std::string dir;
  DirectoryLock lock;
  CsvAppender history;
  CsvAppender evaluations;
  // Declared after the files it writes: destroyed (and so finished) first.
  BackgroundWriter writer;
};

Expected<ResultsDir> ResultsDir::Lock(const std::string& dir, uint64_t min_free_bytes) {
  if (Status s = EnsureWritableDirectory(dir, min_free_bytes); !s.ok()) return s;
  auto lock = DirectoryLock::Acquire(dir);
  if (!lock.ok()) return lock.status();
  return ResultsDir(std::make_unique<Impl>(dir, std::move(*lock)));
}

ResultsDir::ResultsDir(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ResultsDir::ResultsDir(ResultsDir&&) noexcept = default;
ResultsDir::~ResultsDir() = default;

const std::string& ResultsDir::dir() const { return impl_->dir; }

std::string ResultsDir::PathOf(std::string_view file) const { return impl_->Path(file); }

Status ResultsDir::StartFresh(const std::string& config_text, const std::string& history_header,
                              const std::string& evaluations_header) {
  if (Status s = WriteConfig(config_text); !s.ok()) return s;
  if (Status s = impl_->history.Open(impl_->Path(kHistoryFile), history_header, false); !s.ok()) {
    return s;
  }
  return impl_->evaluations.Open(impl_->Path(kEvaluationsFile), evaluations_header, false);
}

std::string ResultsDir::CheckpointPathIn(const std::string& dir) {
  const fs::path current = fs::path(dir) / kCheckpointFile;
  const fs::path legacy = fs::path(dir) / kLegacyCheckpointFile;
  std::error_code error;
  if (!fs::exists(current, error) && fs::exists(legacy, error)) return legacy.string();
  return current.string();
}

bool ResultsDir::HasCheckpoint(const std::string& dir) {
  std::error_code error;
  return fs::exists(CheckpointPathIn(dir), error);
}

Status ResultsDir::Resume(const pb::Checkpoint& checkpoint, int iteration,
                          const std::string& history_header,
                          const std::string& evaluations_header) {
  // Both files are checked before either is changed: a refused resume leaves DIR as it was.
  const std::string history_path = impl_->Path(kHistoryFile);
  const std::string evaluations_path = impl_->Path(kEvaluationsFile);
  auto history_kept =
      CheckCsv(history_path, history_header,
               checkpoint.has_history_csv() ? &checkpoint.history_csv() : nullptr, iteration);
  if (!history_kept.ok()) return history_kept.status();
  auto evaluations_kept = CheckCsv(
      evaluations_path, evaluations_header,
      checkpoint.has_evaluations_csv() ? &checkpoint.evaluations_csv() : nullptr, iteration);
  if (!evaluations_kept.ok()) return evaluations_kept.status();
  for (const auto* kept : {&*history_kept, &*evaluations_kept}) {
    if (Status s = kept->Apply(iteration); !s.ok()) return s;
  }
  if (Status s = impl_->history.Open(history_path, history_header, true, history_kept->digest());
      !s.ok()) {
    return s;
  }
  if (Status s = impl_->evaluations.Open(evaluations_path, evaluations_header, true,
                                         evaluations_kept->digest());
      !s.ok()) {
    return s;
  }
  const std::string legacy = impl_->Path(kLegacyCheckpointFile);
  if (CheckpointPathIn(impl_->dir) != legacy) return Status::Ok();
  // Read under the old name: the same checkpoint under the new one first, then the old file
  // goes (a crash between the two leaves both; the new one is read).
  if (Status s = WriteCheckpoint(checkpoint); !s.ok()) return s;
  std::error_code error;
  fs::remove(legacy, error);
  if (error) return IoError(legacy + ": cannot remove: " + error.message());
  spdlog::info("{}: continued as {} (the checkpoint's name now; the text format is the same)",
               legacy, kCheckpointFile);
  return Status::Ok();
}

Status ResultsDir::WriteConfig(const std::string& config_text) {
  return WriteFileAtomically(impl_->Path(kConfigFile), config_text);
}

Status ResultsDir::WriteCheckpoint(pb::Checkpoint checkpoint) {
  impl_->evaluations.digest().ToProto(checkpoint.mutable_evaluations_csv());
  impl_->history.digest().ToProto(checkpoint.mutable_history_csv());
  return WriteFileAtomically(impl_->Path(kCheckpointFile), CheckpointFileText(checkpoint));
}

Status ResultsDir::AppendIteration(std::string evaluation_rows, std::string history_row,
                                   pb::Checkpoint checkpoint) {
  Impl& d = *impl_;
  d.evaluations.Account(evaluation_rows);
  d.history.Account(history_row);
  d.evaluations.digest().ToProto(checkpoint.mutable_evaluations_csv());
  d.history.digest().ToProto(checkpoint.mutable_history_csv());
  if (Status s = d.writer.Submit([&d, rows = std::move(evaluation_rows)] {
        return d.evaluations.Write(rows);
      });
      !s.ok()) {
    return s;
  }
  if (Status s = d.writer.Submit([&d, row = std::move(history_row)] { return d.history.Write(row); });
      !s.ok()) {
    return s;
  }
  return d.writer.Submit([path = d.Path(kCheckpointFile), checkpoint = std::move(checkpoint)] {
    return WriteFileAtomically(path, CheckpointFileText(checkpoint));
  });
}

Status ResultsDir::Flush() { return impl_->writer.Flush(); }

Status ResultsDir::WriteBest(const BestRecord& best) {
  if (Status s = Flush(); !s.ok()) return s;
  return WriteBestRecord(impl_->Path(kBestFile), best);
}

Status ResultsDir::WriteFile(std::string_view file, const std::string& bytes) {
  return WriteFileAtomically(impl_->Path(file), bytes);
}

}  // namespace dptune::results
