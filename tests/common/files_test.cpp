#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/files.hpp"

namespace dptune {
namespace {

std::filesystem::path TempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("dptune-files-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(FilesTest, AtomicWriteReplacesAndLeavesNoTemporary) {
  const auto dir = TempDir("atomic");
  const std::string path = (dir / "x.txt").string();
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "second").ok());
  auto text = ReadFile(path);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(*text, "second");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
  std::filesystem::remove_all(dir);
}

TEST(FilesTest, UnwritableDirectoryIsAClearError) {
  if (::geteuid() == 0) {
    // root writes through permission bits; use a path below a regular file instead.
    const auto dir = TempDir("unwritable");
    ASSERT_TRUE(WriteFileAtomically((dir / "file").string(), "x").ok());
    const Status s = EnsureWritableDirectory((dir / "file" / "results").string());
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("cannot create results directory"), std::string::npos) << s.message();
    std::filesystem::remove_all(dir);
    return;
  }
  const auto dir = TempDir("readonly");
  ::chmod(dir.c_str(), 0500);
  const Status s = EnsureWritableDirectory(dir.string());
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not writable"), std::string::npos) << s.message();
  ::chmod(dir.c_str(), 0700);
  std::filesystem::remove_all(dir);
}

TEST(FilesTest, ReadMissingFile) {
  auto text = ReadFile("/nonexistent/file");
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.status().code(), StatusCode::kNotFound);
}

TEST(FilesTest, WithoutFsyncTheWriteIsStillAtomic) {
  const auto dir = TempDir("nofsync");
  const std::string path = (dir / "stats.json").string();
  ASSERT_TRUE(WriteFileAtomically(path, "one", Durability::kProcessCrash).ok());
  ASSERT_TRUE(WriteFileAtomically(path, "two", Durability::kProcessCrash).ok());
  EXPECT_EQ(*ReadFile(path), "two");
  size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) entries += e.is_regular_file();
  EXPECT_EQ(entries, 1u) << "a temporary file was left";
  std::filesystem::remove_all(dir);
}

TEST(BackgroundWriterTest, WritesRunInOrderOffTheCallersThread) {
  std::vector<int> order;
  std::vector<std::thread::id> threads;
  {
    BackgroundWriter writer(2);
    for (int i = 0; i < 50; ++i) {
      ASSERT_TRUE(writer.Submit([&, i] {
                          order.push_back(i);
                          threads.push_back(std::this_thread::get_id());
                          return Status::Ok();
                        })
                      .ok());
    }
    ASSERT_TRUE(writer.Flush().ok());
    EXPECT_EQ(order.size(), 50u);  // Flush waited for all
  }
  for (int i = 0; i < 50; ++i) EXPECT_EQ(order[static_cast<size_t>(i)], i);
  for (const auto& id : threads) EXPECT_NE(id, std::this_thread::get_id());
}

TEST(BackgroundWriterTest, TheFirstFailureIsKeptAndStopsLaterWrites) {
  BackgroundWriter writer;
  std::atomic<int> ran{0};
  ASSERT_TRUE(writer.Submit([&] {
                      ++ran;
                      return Status::Ok();
                    })
                  .ok());
  (void)writer.Submit([&] {
    ++ran;
    return IoError("results/evaluations.csv: write failed (disk full?)");
  });
  (void)writer.Submit([&] {
    ++ran;  // after the failure: skipped
    return Status::Ok();
  });
  const Status flushed = writer.Flush();
  EXPECT_EQ(flushed.code(), StatusCode::kIoError);
  EXPECT_EQ(flushed.message(), "results/evaluations.csv: write failed (disk full?)");
  EXPECT_EQ(ran.load(), 2);
  EXPECT_EQ(writer.Submit([] { return Status::Ok(); }).message(), flushed.message());
}

TEST(BackgroundWriterTest, TheDestructorFinishesWhatIsQueued) {
  std::atomic<int> ran{0};
  {
    BackgroundWriter writer(100);
    for (int i = 0; i < 20; ++i) {
      ASSERT_TRUE(writer.Submit([&] {
                          std::this_thread::sleep_for(std::chrono::milliseconds(1));
                          ++ran;
                          return Status::Ok();
                        })
                      .ok());
    }
  }
  EXPECT_EQ(ran.load(), 20);
}

// ---- DirectoryLock: one writer per results directory ----

std::string LockText(const std::string& dir) {
  auto text = ReadFile(dir + "/run.lock");
  return text.ok() ? *text : "";
}

std::string Host() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  return name;
}

TEST(DirectoryLockTest, OneHolderAtATimeReleasedWhenDestroyed) {
  const std::string dir = TempDir("lock").string();
  {
    auto first = DirectoryLock::Acquire(dir);
    ASSERT_TRUE(first.ok()) << first.status().message();
    EXPECT_EQ(LockText(dir), std::to_string(::getpid()) + " " + Host() + "\n");
    auto second = DirectoryLock::Acquire(dir);
    ASSERT_FALSE(second.ok());
    EXPECT_NE(second.status().message().find("results directory in use by process " +
                                             std::to_string(::getpid()) + " on " + Host()),
              std::string::npos)
        << second.status().message();
    const DirectoryLock moved = std::move(*first);  // the moved-from lock releases nothing
    EXPECT_TRUE(std::filesystem::exists(dir + "/run.lock"));
    EXPECT_FALSE(DirectoryLock::Acquire(dir + "/./").ok());  // another spelling, the same lock
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/run.lock"));
  EXPECT_TRUE(DirectoryLock::Acquire(dir).ok());
  std::filesystem::remove_all(dir);
}

// A lock left by a process that is gone (kill -9) is taken over; one of another host, or one that
// cannot be read, never is.
TEST(DirectoryLockTest, StaleLocalLocksAreTakenOverOthersNot) {
  const std::string dir = TempDir("lock-stale").string();
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // reaped: the pid is free
  ASSERT_TRUE(WriteFileAtomically(dir + "/run.lock", std::to_string(child) + " " + Host() + "\n").ok());
  {
    auto taken = DirectoryLock::Acquire(dir);
    ASSERT_TRUE(taken.ok()) << taken.status().message();
    EXPECT_EQ(LockText(dir), std::to_string(::getpid()) + " " + Host() + "\n");
  }
  // A killed owner nobody has reaped yet is a zombie: gone as well.
  const pid_t zombie = ::fork();
  if (zombie == 0) ::_exit(0);
  ASSERT_GT(zombie, 0);
  for (int i = 0; i < 500; ++i) {  // until it has exited (its /proc state is Z)
    std::ifstream stat("/proc/" + std::to_string(zombie) + "/stat");
    std::string line;
    std::getline(stat, line);
    if (line.find(") Z") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(WriteFileAtomically(dir + "/run.lock", std::to_string(zombie) + " " + Host() + "\n").ok());
  EXPECT_TRUE(DirectoryLock::Acquire(dir).ok());
  ASSERT_EQ(::waitpid(zombie, nullptr, 0), zombie);
  // This process's own pid, in a lock it does not hold: left by an earlier process with the same
  // pid (a restarted container), so stale.
  ASSERT_TRUE(
      WriteFileAtomically(dir + "/run.lock", std::to_string(::getpid()) + " " + Host() + "\n").ok());
  EXPECT_TRUE(DirectoryLock::Acquire(dir).ok());
  ASSERT_TRUE(WriteFileAtomically(dir + "/run.lock", "4242 other-host\n").ok());
  auto foreign = DirectoryLock::Acquire(dir);
  ASSERT_FALSE(foreign.ok());
  EXPECT_NE(foreign.status().message().find("process 4242 on other-host"), std::string::npos);
  EXPECT_NE(foreign.status().message().find("or remove the lock file if that process is not"),
            std::string::npos);
  ASSERT_TRUE(WriteFileAtomically(dir + "/run.lock", "garbage").ok());
  auto garbled = DirectoryLock::Acquire(dir);
  ASSERT_FALSE(garbled.ok());
  EXPECT_NE(garbled.status().message().find("in use by another process"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dptune
