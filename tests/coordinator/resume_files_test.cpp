// A resume never continues a results directory whose CSVs disagree with its checkpoint (issue 12,
// class 3). Each checkpoint records the length and FNV-1a of history.csv and evaluations.csv; a
// resume cuts what an interrupted iteration left after them (an exact repair) and refuses, with
// InvalidArgument (exit 2) and the directory unchanged, a file that is missing, shorter or
// different. Checkpoints written before the digests existed are checked by header and cut back
// by iteration.
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/files.hpp"
#include "config/config_proto.hpp"
#include "coordinator/local_evaluator.hpp"
#include "coordinator/results/checkpoint_file.hpp"
#include "coordinator/results/results_dir.hpp"
#include "coordinator/tuning_run.hpp"
#include "tests/coordinator/stop_after.hpp"

namespace dptune {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string TempDir(const std::string& name) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() / ("dptune-resume-files-" + name + "-" +
                                                     std::to_string(::getpid()) + "-" +
                                                     std::to_string(counter++));
  fs::remove_all(dir);
  return dir.string();
}

// The paper's problem, 6 particles x 4 iterations (24 episodes, well under a second).
RunSetup SmallSetup(uint64_t seed) {
  pb::RunConfig config = PaperConfig();
  config.mutable_optimizer()->set_swarm_size(6);
  config.mutable_optimizer()->set_max_iterations(4);
  config.mutable_optimizer()->set_max_stall_iterations(100);
  auto setup = MakeRunSetup(config, "paper", seed);
  EXPECT_TRUE(setup.ok()) << setup.status().message();
  return *setup;
}

Expected<TuningResult> RunSmall(const RunSetup& setup, const std::string& dir, bool resume,
                                int stop_after = 0) {
  LocalEvaluator local(setup.episode, setup.names, 1);
  std::atomic<bool> stop{false};
  testing::StopAfter stopper(stop_after, stop);
  TuningRunOptions options;
  options.run_id = "files";
  options.output_dir = dir;
  options.resume = resume;
  options.final_metrics = false;
  options.stop_requested = &stop;
  return RunTuning(setup, local, options, stop_after > 0 ? &stopper : nullptr);
}

std::string Slurp(const std::string& path) {
  auto text = ReadFile(path);
  return text.ok() ? *text : "(missing)";
}

void Put(const std::string& path, const std::string& text) {
  ASSERT_TRUE(WriteFileAtomically(path, text).ok()) << path;
}

// Every file of dir by name, with its bytes: a refused resume must leave all of them as they were.
std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    files[entry.path().filename().string()] = Slurp(entry.path().string());
  }
  return files;
}

// A row's last columns (cached, worker, and elapsed_s in history.csv) hold no result.
std::string WithoutLastColumn(const std::string& text) {
  std::stringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

// A checkpoint under the name older versions gave it (checkpoint.pb: the same text).
void UseTheOldName(const std::string& dir) {
  fs::rename(dir + "/checkpoint.textproto", dir + "/checkpoint.pb");
}

// The checkpoint as dptune wrote it before 2026-12-17: no CSV digests, sealed again, and under
// the name it had then.
void DropTheDigests(const std::string& dir) {
  auto file = ReadFile(dir + "/checkpoint.textproto");
  ASSERT_TRUE(file.ok());
  auto body = UnsealCheckpoint(*file, "checkpoint.textproto");
  ASSERT_TRUE(body.ok()) << body.status().message();
  std::stringstream in{std::string(*body)};
  std::string line, kept;
  bool in_digest = false;
  while (std::getline(in, line)) {
    if (line == "history_csv {" || line == "evaluations_csv {") in_digest = true;
    if (!in_digest) kept += line + "\n";
    if (in_digest && line == "}") in_digest = false;
  }
  ASSERT_THAT(kept, ::testing::Not(HasSubstr("fnv1a64")));
  Put(dir + "/checkpoint.textproto", SealCheckpoint(kept));
  UseTheOldName(dir);
}

struct Tamper {
  const char* name;
  std::function<void(const std::string& dir)> change;
  const char* message;  ///< what the refusal must say
};

const std::vector<Tamper>& Tampers() {
  static const std::vector<Tamper> cases = {
      {"evaluations_cut",
       [](const std::string& d) {
         const std::string text = Slurp(d + "/evaluations.csv");
         Put(d + "/evaluations.csv", text.substr(0, text.size() / 2));
       },
       "evaluations.csv: has "},
      {"evaluations_empty", [](const std::string& d) { Put(d + "/evaluations.csv", ""); },
       "evaluations.csv: has 0 bytes, fewer than the checkpoint of iteration 4 recorded"},
      {"history_missing", [](const std::string& d) { fs::remove(d + "/history.csv"); },
       "history.csv: missing, but the checkpoint of iteration 4 continues it"},
      {"one_digit_of_a_cost",
       [](const std::string& d) {
         std::string text = Slurp(d + "/evaluations.csv");
         const size_t row = text.find("\n2,");  // a row of iteration 2
         const size_t digit = text.find_first_of("123456789", row + 3);
         text[digit] = text[digit] == '9' ? '8' : static_cast<char>(text[digit] + 1);
         Put(d + "/evaluations.csv", text);
       },
       "evaluations.csv: its first "},
      {"history_header",
       [](const std::string& d) {  // same length, other bytes
         std::string text = Slurp(d + "/history.csv");
         text.replace(text.find("best_cost"), 9, "BEST_COST");
         Put(d + "/history.csv", text);
       },
       "differ from those the checkpoint of iteration 4 recorded"},
      {"legacy_checkpoint_history_header",
       [](const std::string& d) {
         DropTheDigests(d);
         std::string text = Slurp(d + "/history.csv");
         Put(d + "/history.csv", "it,best" + text.substr(text.find('\n')));
       },
       "history.csv: its first line is not this run's header (iteration,best_cost,"},
  };
  return cases;
}

class TamperedResumeTest : public ::testing::TestWithParam<Tamper> {};

TEST_P(TamperedResumeTest, IsRefusedAndChangesNothing) {
  const RunSetup setup = SmallSetup(3);
  const std::string dir = TempDir(GetParam().name);
  ASSERT_TRUE(RunSmall(setup, dir, false).ok());
  GetParam().change(dir);
  const auto before = Snapshot(dir);
  auto resumed = RunSmall(setup, dir, true);
  ASSERT_FALSE(resumed.ok());
  EXPECT_EQ(resumed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(resumed.status().message(), HasSubstr(GetParam().message));
  EXPECT_THAT(resumed.status().message(), HasSubstr("restore"));
  EXPECT_EQ(Snapshot(dir), before) << "a refused resume changes nothing";
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Cases, TamperedResumeTest, ::testing::ValuesIn(Tampers()),
                         [](const auto& param) { return std::string(param.param.name); });

// The checkpoint and config of one run copied over another's: the CSVs are not the checkpoint's.
TEST(ResumeFilesTest, ACheckpointCopiedFromAnotherRunIsRefused) {
  const RunSetup a = SmallSetup(1), b = SmallSetup(2);
  const std::string dir_a = TempDir("copied-a"), dir_b = TempDir("copied-b");
  ASSERT_TRUE(RunSmall(a, dir_a, false).ok());
  ASSERT_TRUE(RunSmall(b, dir_b, false).ok());
  for (const char* name : {"checkpoint.textproto", "config.textproto"}) {
    fs::copy_file(dir_a + "/" + name, dir_b + "/" + name, fs::copy_options::overwrite_existing);
  }
  auto resumed = RunSmall(a, dir_b, true);
  ASSERT_FALSE(resumed.ok());
  EXPECT_EQ(resumed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(resumed.status().message(), HasSubstr("cut, edited or copied from another run"));
  fs::remove_all(dir_a);
  fs::remove_all(dir_b);
}

// The checkpoint a resume starts from: this version's; an older version's under its old name;
// an older one still, without the CSV digests (and under the old name).
enum class Checkpoint { kCurrent, kOldName, kNoDigests };

// What an interrupted iteration leaves after the checkpoint (its rows written, the checkpoint
// not yet; a torn last line) is cut, and the resumed run equals one uninterrupted run, from
// each kind of checkpoint. One under the old name is continued as checkpoint.textproto.
void ExpectRowsAfterTheCheckpointAreRedone(Checkpoint kind) {
  const RunSetup setup = SmallSetup(5);
  const std::string whole = TempDir("whole"), parts = TempDir("parts");
  ASSERT_TRUE(RunSmall(setup, whole, false).ok());
  auto first = RunSmall(setup, parts, false, /*stop_after=*/2);
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first->iterations, 2);
  if (kind == Checkpoint::kOldName) UseTheOldName(parts);
  if (kind == Checkpoint::kNoDigests) DropTheDigests(parts);
  EXPECT_EQ(results::ResultsDir::HasCheckpoint(parts), true);
  std::ofstream(parts + "/evaluations.csv", std::ios::app) << "3,0,1,2,3,4,ok,0,w\n3,1,5";
  std::ofstream(parts + "/history.csv", std::ios::app) << "3,1,2,3,4,5\n";
  auto resumed = RunSmall(setup, parts, true);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  EXPECT_EQ(resumed->iterations, 4);
  EXPECT_EQ(WithoutLastColumn(Slurp(parts + "/history.csv")),
            WithoutLastColumn(Slurp(whole + "/history.csv")));
  EXPECT_EQ(WithoutLastColumn(WithoutLastColumn(Slurp(parts + "/evaluations.csv"))),
            WithoutLastColumn(WithoutLastColumn(Slurp(whole + "/evaluations.csv"))));
  EXPECT_TRUE(fs::exists(parts + "/checkpoint.textproto"));
  EXPECT_FALSE(fs::exists(parts + "/checkpoint.pb")) << "the old name is gone after a resume";
  // The resumed run's own checkpoint vouches for the repaired files: a second resume accepts them.
  EXPECT_TRUE(RunSmall(setup, parts, true).ok());
  fs::remove_all(whole);
  fs::remove_all(parts);
}

TEST(ResumeFilesTest, RowsAfterTheCheckpointAreCutAndRedone) {
  ExpectRowsAfterTheCheckpointAreRedone(Checkpoint::kCurrent);
}

TEST(ResumeFilesTest, ACheckpointUnderItsOldNameIsResumedAndRenamed) {
  ExpectRowsAfterTheCheckpointAreRedone(Checkpoint::kOldName);
}

TEST(ResumeFilesTest, RowsAfterAnOlderCheckpointAreCutAndRedone) {
  ExpectRowsAfterTheCheckpointAreRedone(Checkpoint::kNoDigests);
}

// Both names present (a crash between writing the new one and removing the old): the new one is
// the checkpoint; the old one is left alone.
TEST(ResumeFilesTest, TheNewNameWinsOverTheOld) {
  const std::string dir = TempDir("both-names");
  fs::create_directories(dir);
  EXPECT_EQ(results::ResultsDir::CheckpointPathIn(dir), dir + "/checkpoint.textproto");
  EXPECT_FALSE(results::ResultsDir::HasCheckpoint(dir));
  Put(dir + "/checkpoint.pb", "x");
  EXPECT_EQ(results::ResultsDir::CheckpointPathIn(dir), dir + "/checkpoint.pb");
  EXPECT_TRUE(results::ResultsDir::HasCheckpoint(dir));
  Put(dir + "/checkpoint.textproto", "y");
  EXPECT_EQ(results::ResultsDir::CheckpointPathIn(dir), dir + "/checkpoint.textproto");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dptune
