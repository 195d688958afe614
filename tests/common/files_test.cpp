#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <filesystem>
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

}  // namespace
}  // namespace dptune
