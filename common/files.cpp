#include "common/files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include "common/process.hpp"

namespace dptune {
namespace {

Status Errno(const std::string& what, const std::string& path) {
  return IoError(path + ": " + what + ": " + std::strerror(errno));
}

}  // namespace

Status WriteFileAtomically(const std::string& path, const std::string& bytes,
                           Durability durability) {
  const bool sync = durability == Durability::kPowerLoss;
  const std::filesystem::path target(path);
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : ".";
  const std::string temp = (dir / ("." + target.filename().string() + ".tmp")).string();
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Errno("cannot create", temp);
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const Status status = Errno("write failed", temp);
      ::close(fd);
      ::unlink(temp.c_str());
      return status;
    }
    written += static_cast<size_t>(n);
  }
  if (sync && ::fsync(fd) != 0) {
    const Status status = Errno("fsync failed", temp);
    ::close(fd);
    ::unlink(temp.c_str());
    return status;
  }
  if (::close(fd) != 0) {
    ::unlink(temp.c_str());
    return Errno("close failed", temp);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const Status status = Errno("rename failed", path);
    ::unlink(temp.c_str());
    return status;
  }
  if (!sync) return Status::Ok();
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return Status::Ok();
}

Expected<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status(StatusCode::kNotFound, path + ": cannot open: " + std::strerror(errno));
  std::ostringstream out;
  out << in.rdbuf();
  if (in.bad()) return IoError(path + ": read error");
  return out.str();
}

Status EnsureWritableDirectory(const std::string& dir, uint64_t min_free_bytes) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoError(dir + ": cannot create results directory: " + ec.message());
  const std::string probe = (std::filesystem::path(dir) / ".dptune-write-test").string();
  const Status status = WriteFileAtomically(probe, std::string(4096, '\0'));
  if (!status.ok()) return IoError(dir + ": results directory is not writable: " + status.message());
  std::filesystem::remove(probe, ec);
  struct statvfs fs {};
  if (min_free_bytes > 0 && ::statvfs(dir.c_str(), &fs) == 0) {
    const uint64_t free_bytes = static_cast<uint64_t>(fs.f_bavail) * fs.f_frsize;
    if (free_bytes < min_free_bytes) {
      return IoError(dir + ": only " + std::to_string(free_bytes >> 20) + " MiB free, " +
                     std::to_string(min_free_bytes >> 20) +
                     " MiB needed for the results: free some space or choose another directory");
    }
  }
  return Status::Ok();
}

BackgroundWriter::BackgroundWriter(size_t max_pending)
    : max_pending_(max_pending < 1 ? 1 : max_pending), thread_([this] { Loop(); }) {}

BackgroundWriter::~BackgroundWriter() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

Status BackgroundWriter::Submit(std::function<Status()> write) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return queue_.size() < max_pending_ || !failure_.ok(); });
  if (!failure_.ok()) return failure_;
  queue_.push_back(std::move(write));
  changed_.notify_all();
  return Status::Ok();
}

Status BackgroundWriter::Flush() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return (queue_.empty() && !running_) || !failure_.ok(); });
  return failure_;
}

void BackgroundWriter::Loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and everything is written
    std::function<Status()> write = std::move(queue_.front());
    queue_.pop_front();
    if (!failure_.ok()) continue;  // skipped after a failure
    running_ = true;
    lock.unlock();
    Status status = write();
    lock.lock();
    running_ = false;
    if (!status.ok() && failure_.ok()) failure_ = std::move(status);
    changed_.notify_all();
  }
}

namespace {

// The lock files this process holds. A lock naming this process's own pid that is not among them
// was left by an earlier process that had the same pid: a container restarted after a crash runs
// its coordinator under the same pid and host name again.
std::mutex g_held_mutex;
std::set<std::string> g_held;

}  // namespace

Expected<DirectoryLock> DirectoryLock::Acquire(const std::string& dir) {
  // Canonical, so that two spellings of one directory are one lock in g_held.
  std::error_code error;
  std::filesystem::path where = std::filesystem::weakly_canonical(dir, error);
  if (error) where = dir;
  const std::string path = (where / "run.lock").string();
  const std::string me = std::to_string(::getpid()) + " " + ThisHost() + "\n";
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      const bool written = ::write(fd, me.data(), me.size()) == static_cast<ssize_t>(me.size());
      ::close(fd);
      if (!written) {
        ::unlink(path.c_str());
        return Internal(path + ": cannot write the lock file");
      }
      const std::lock_guard<std::mutex> guard(g_held_mutex);
      g_held.insert(path);
      return DirectoryLock(path);
    }
    if (errno != EEXIST) {
      return InvalidArgument(path + ": cannot create the lock file: " + std::strerror(errno));
    }
    // Who holds it? "pid host"; unreadable or malformed counts as held (never guess it away).
    auto text = ReadFile(path);
    long long pid = 0;
    std::string host;
    if (text.ok()) {
      std::istringstream in(*text);
      in >> pid >> host;
    }
    const bool ours = text.ok() && pid > 0 && host == ThisHost();
    bool stale = ours && ProcessGone(pid);
    if (ours && pid == ::getpid()) {
      const std::lock_guard<std::mutex> guard(g_held_mutex);
      stale = g_held.count(path) == 0;
    }
    if (stale) {
      ::unlink(path.c_str());  // its process is gone: a stale lock, taken over
      continue;
    }
    const std::string owner = text.ok() && pid > 0
                                  ? "process " + std::to_string(pid) + " on " + host
                                  : "another process";
    // (A pid can be reused by an unrelated process, and another host cannot be asked, so the
    // way out is always named.)
    return InvalidArgument(dir + ": results directory in use by " + owner + " (" + path +
                           "); wait for it to end, or remove the lock file if that process is "
                           "not a dptune run writing this directory");
  }
  return InvalidArgument(path + ": lock taken by another process while it was being checked");
}

DirectoryLock::DirectoryLock(DirectoryLock&& other) noexcept : path_(std::move(other.path_)) {
  other.path_.clear();
}

DirectoryLock::~DirectoryLock() {
  if (path_.empty()) return;
  const std::lock_guard<std::mutex> guard(g_held_mutex);
  g_held.erase(path_);
  ::unlink(path_.c_str());
}

}  // namespace dptune
