// Log lines and the live progress line share a terminal without sharing a line (issue 13, item
// 3): each log line erases the live line first and draws it again after itself.
#include "common/logging.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace dptune {
namespace {

// stderr into a file for the test's duration.
class StderrCapture {
 public:
  StderrCapture()
      : path_(std::filesystem::temp_directory_path() /
              ("dptune-logging-" + std::to_string(::getpid()))) {
    std::fflush(stderr);
    saved_ = ::dup(2);
    EXPECT_NE(std::freopen(path_.c_str(), "w", stderr), nullptr);
  }
  ~StderrCapture() { Restore(); }
  std::string Text() {
    Restore();
    std::ifstream in(path_);
    std::stringstream s;
    s << in.rdbuf();
    std::filesystem::remove(path_);
    return s.str();
  }

 private:
  void Restore() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
  }
  std::filesystem::path path_;
  int saved_ = -1;
};

TEST(LiveLineTest, LogLinesEraseTheLiveLineAndDrawItAgainBelow) {
  ASSERT_TRUE(SetUpLogging("info"));
  spdlog::set_pattern("%v");  // the message alone, so the bytes can be compared whole
  StderrCapture capture;
  spdlog::info("before");
  LiveLine::Show("iter 1");
  spdlog::warn("worker lost");
  LiveLine::Show("iter 2");
  LiveLine::Release();
  spdlog::info("after");
  EXPECT_EQ(capture.Text(),
            "before\n"
            "\riter 1\x1b[K"
            "\r\x1b[Kworker lost\niter 1\x1b[K"
            "\riter 2\x1b[K"
            "\n"
            "after\n");
}

TEST(LiveLineTest, ReleaseWithoutALineWritesNothing) {
  ASSERT_TRUE(SetUpLogging("info"));
  spdlog::set_pattern("%v");
  StderrCapture capture;
  LiveLine::Release();
  spdlog::info("plain");
  EXPECT_EQ(capture.Text(), "plain\n");
}

}  // namespace
}  // namespace dptune
