#include "coordinator/progress.hpp"

#include <cstdio>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dptune {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

/// Captures what a TerminalProgress writes.
class Capture {
 public:
  Capture() : file_(std::tmpfile()) {}
  ~Capture() { std::fclose(file_); }
  std::FILE* file() { return file_; }
  std::string Text() {
    std::fflush(file_);
    std::rewind(file_);
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, file_)) > 0) out.append(buf, n);
    return out;
  }

 private:
  std::FILE* file_;
};

IterationReport Report(int iteration, double elapsed, bool finished = false) {
  IterationReport r;
  r.iteration = iteration;
  r.max_iterations = 100;
  r.best_cost = 1003.2849468893545;
  r.evaluations = 30 * iteration;
  r.cache_hits = 3 * iteration;
  r.elapsed_s = elapsed;
  r.evaluations_per_s = 30 * iteration / elapsed;
  r.episodes = r.evaluations;
  r.simulated = r.episodes - r.cache_hits;
  r.simulated_per_s = 27 * iteration / elapsed;
  r.finished = finished;
  return r;
}

TEST(TerminalProgressTest, TerminalRewritesOneLineInPlace) {
  Capture c;
  TerminalProgressOptions o;
  o.out = c.file();
  o.terminal = true;
  o.workers = 4;
  o.min_redraw_interval_s = 0.0;
  o.columns = 200;
  TerminalProgress p(o);
  for (int i = 1; i <= 3; ++i) p.OnIteration(Report(i, 2.0 * i));
  const std::string live = c.Text();
  EXPECT_EQ(std::count(live.begin(), live.end(), '\r'), 3);
  EXPECT_EQ(live.find('\n'), std::string::npos) << "no newline while running";
  EXPECT_THAT(live, HasSubstr("iter 3/100"));
  EXPECT_THAT(live, HasSubstr("best 1003.2849"));
  EXPECT_THAT(live, HasSubstr("threads 4"));
  EXPECT_THAT(live, HasSubstr("simulated 14/s")) << "27 x 3 / 6 = 13.5: episodes simulated";
  EXPECT_THAT(live, HasSubstr("ETA \u2264 3 min 14 s")) << "97 iterations at 2 s";
  p.OnIteration(Report(3, 6.0, /*finished=*/true));
  const std::string done = c.Text();
  EXPECT_EQ(done.back(), '\n') << "the line is ended when the run ends";
  EXPECT_THAT(done, HasSubstr("ETA done"));
}

TEST(TerminalProgressTest, RedrawsAreThrottledButTheLastLineIsDrawn) {
  Capture c;
  TerminalProgressOptions o;
  o.out = c.file();
  o.terminal = true;
  o.min_redraw_interval_s = 1.0;
  TerminalProgress p(o);
  for (int i = 1; i <= 50; ++i) p.OnIteration(Report(i, 0.01 * i));
  p.OnIteration(Report(50, 0.5, true));
  const std::string out = c.Text();
  EXPECT_EQ(std::count(out.begin(), out.end(), '\r'), 2);
  EXPECT_THAT(out, HasSubstr("iter 50/100"));
}

TEST(TerminalProgressTest, LineFitsTheTerminal) {
  Capture c;
  TerminalProgressOptions o;
  o.out = c.file();
  o.terminal = true;
  o.columns = 30;
  TerminalProgress p(o);
  p.OnIteration(Report(1, 1.0));
  std::string out = c.Text();
  out = out.substr(1, out.find("\x1b[K") - 1);
  size_t glyphs = 0;
  for (unsigned char ch : out) glyphs += (ch & 0xC0) != 0x80;
  EXPECT_LT(glyphs, 30u);
}

TEST(TerminalProgressTest, PlainLinesWhenNotATerminal) {
  Capture c;
  TerminalProgressOptions o;
  o.out = c.file();
  o.terminal = false;
  o.workers_label = "workers";
  o.workers_alive = [] { return 7; };
  o.min_plain_interval_s = 0.0;
  TerminalProgress p(o);
  for (int i = 1; i <= 3; ++i) p.OnIteration(Report(i, 1.0 * i));
  p.OnIteration(Report(3, 3.0, true));
  const std::string out = c.Text();
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 3) << out;
  EXPECT_THAT(out, Not(HasSubstr("\r")));
  EXPECT_THAT(out, Not(HasSubstr("\x1b")));
  EXPECT_THAT(out, HasSubstr("iter    2/100  best 1003.2849"));
  EXPECT_THAT(out, HasSubstr("workers 7"));
  EXPECT_THAT(out, HasSubstr("ETA \u2264 1 min 38 s")) << "98 iterations at 1 s";
}

// A log file of a long run gets the first line, then one every min_plain_interval_s (issue 13,
// item 3): 100 iterations over 99 s at 10 s give the first and nine more.
TEST(TerminalProgressTest, PlainLinesArePeriodic) {
  Capture c;
  TerminalProgressOptions o;
  o.out = c.file();
  o.terminal = false;
  o.min_plain_interval_s = 10.0;
  TerminalProgress p(o);
  for (int i = 1; i <= 100; ++i) p.OnIteration(Report(i, 1.0 * i - 1.0));
  const std::string out = c.Text();
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 10) << out;
  EXPECT_THAT(out, HasSubstr("iter    1/100"));
  EXPECT_THAT(out, HasSubstr("iter   11/100"));
  EXPECT_THAT(out, Not(HasSubstr("iter    2/100")));
}

TEST(TerminalProgressTest, QuietPrintsNothing) {
  Capture c;
  TerminalProgressOptions o;
  o.out = c.file();
  o.quiet = true;
  for (bool terminal : {true, false}) {
    o.terminal = terminal;
    TerminalProgress p(o);
    p.OnIteration(Report(1, 1.0));
    p.OnIteration(Report(1, 1.0, true));
  }
  EXPECT_EQ(c.Text(), "");
}

TEST(TerminalProgressTest, EtaFromThePaceSinceTheFirstReportSeen) {
  TerminalProgressOptions o;
  o.out = nullptr;
  TerminalProgress p(o);
  // A resumed run: iteration 40 after 100 s of earlier sessions, then 1 s per iteration.
  (void)p.StatusLine(Report(40, 100.0));
  const auto eta = p.EtaSeconds(Report(50, 110.0));
  ASSERT_TRUE(eta.has_value());
  EXPECT_DOUBLE_EQ(*eta, 50.0);
}

TEST(FormatDurationTest, Readable) {
  EXPECT_EQ(FormatDuration(0.24), "0.2 s");
  EXPECT_EQ(FormatDuration(194.0), "3 min 14 s");
  EXPECT_EQ(FormatDuration(7620.0), "2 h 07 min");
  EXPECT_EQ(FormatDuration(NAN), "?");
}

}  // namespace
}  // namespace dptune
