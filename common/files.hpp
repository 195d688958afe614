#pragma once
/// File helpers for results and checkpoints: nothing half-written is ever left under the final name.

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "common/status.hpp"

namespace dptune {

/// How much a write survives.
enum class Durability {
  kPowerLoss,     ///< fsync of the file and of its directory: survives a lost host
  kProcessCrash,  ///< no fsync (the page cache survives kill -9): for statistics and the like
};

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, (fsync,) rename,
/// (then fsync of the directory).
Status WriteFileAtomically(const std::string& path, const std::string& bytes,
                           Durability durability = Durability::kPowerLoss);

/// Runs writes on a thread of its own, one after another in the order submitted, so that the
/// caller (the run loop) does not wait for the disk: an fsync takes ~1.5 ms here, a fifth of an
/// iteration of the paper's problem over DDS. At most `max_pending` writes wait; Submit blocks
/// beyond that. The first failed write's Status is kept: every later Submit and Flush returns it,
/// and later writes are skipped (nothing is written after a failure, so files never get ahead of
/// one another).
class BackgroundWriter {
 public:
  explicit BackgroundWriter(size_t max_pending = 8);
  /// Finishes what is queued.
  ~BackgroundWriter();
  BackgroundWriter(const BackgroundWriter&) = delete;
  BackgroundWriter& operator=(const BackgroundWriter&) = delete;

  Status Submit(std::function<Status()> write);
  /// Waits until every submitted write is done.
  Status Flush();

 private:
  void Loop();

  const size_t max_pending_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::function<Status()>> queue_;
  bool running_ = false;  // a write is in progress
  bool stopping_ = false;
  Status failure_;
  std::thread thread_;
};

/// Reads a whole file.
Expected<std::string> ReadFile(const std::string& path);

/// Creates `dir` (and parents), checks that a file can be written there and that at least
/// `min_free_bytes` are free on its file system: fails early, with a clear message, instead of
/// losing work later.
Status EnsureWritableDirectory(const std::string& dir, uint64_t min_free_bytes = 0);

/// A results directory's writer lock: DIR/run.lock, created atomically (O_CREAT | O_EXCL) with
/// "pid host" of its owner, removed when the lock is destroyed. Two processes never write one
/// results directory: a second run, or a second --resume, is refused naming the owner. A lock left
/// by a process that died (kill -9, a crash) is recognised when its host is this host and its pid
/// is gone (or a zombie), and taken over; so is one naming this process's own pid that this
/// process does not hold (a restarted container reuses pid and host name). A lock of another host
/// is never taken (remove it by hand if that process is gone).
class DirectoryLock {
 public:
  static Expected<DirectoryLock> Acquire(const std::string& dir);
  DirectoryLock(DirectoryLock&& other) noexcept;
  DirectoryLock& operator=(DirectoryLock&&) = delete;
  DirectoryLock(const DirectoryLock&) = delete;
  ~DirectoryLock();

  const std::string& path() const { return path_; }

 private:
  explicit DirectoryLock(std::string path) : path_(std::move(path)) {}
  std::string path_;  ///< empty once moved from
};

}  // namespace dptune
