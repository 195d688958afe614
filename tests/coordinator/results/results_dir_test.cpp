// The results directory as the run loop writes it (coordinator/results/results_dir): a fresh
// start, iterations written in order with checkpoints that vouch for both CSVs, a resume that
// cuts what came after the checkpoint and refuses files it cannot vouch for (changing nothing),
// and one writer per directory. Real files in a temp directory.

#include "coordinator/results/results_dir.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/files.hpp"
#include "common/hash.hpp"
#include "coordinator/results/checkpoint_file.hpp"
#include "tests/support/temp_dir.hpp"

namespace dptune::results {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr uint64_t kNoSpaceNeeded = 0;
const std::string kHistoryHeader = "iteration,best_cost";
const std::string kEvaluationsHeader = "iteration,particle,cost";

std::string Slurp(const std::string& path) {
  auto text = ReadFile(path);
  return text.ok() ? *text : "<missing>";
}

void Spill(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// A checkpoint as the run loop makes one (a swarm state and written_by: ParseCheckpointFile
// takes it as complete); `iteration` is kept in its evaluation count to tell checkpoints apart.
pb::Checkpoint CheckpointOf(int iteration) {
  pb::Checkpoint checkpoint;
  checkpoint.mutable_swarm();
  checkpoint.set_evaluations(iteration);
  checkpoint.set_written_by("dptune test");
  checkpoint.set_format(kCheckpointFormat);
  return checkpoint;
}

pb::Checkpoint ReadCheckpoint(const ResultsDir& dir) {
  const std::string path = dir.PathOf(ResultsDir::kCheckpointFile);
  auto parsed = ParseCheckpointFile(Slurp(path), path);
  EXPECT_TRUE(parsed.ok()) << parsed.status().message();
  return parsed.ok() ? *parsed : pb::Checkpoint();
}

// Iteration i's rows: one evaluations row per particle (two) and one history row.
void AppendIteration(ResultsDir& dir, int i) {
  const std::string n = std::to_string(i);
  ASSERT_TRUE(dir.AppendIteration(n + ",0,1.5\n" + n + ",1,2.5\n", n + ",1.5\n", CheckpointOf(i))
                  .ok());
}

class ResultsDirTest : public ::testing::Test {
 protected:
  std::string path_ = dptune::testing::TempDir("results-dir", "test");
  void TearDown() override { fs::remove_all(path_); }

  ResultsDir Locked() {
    auto dir = ResultsDir::Lock(path_, kNoSpaceNeeded);
    EXPECT_TRUE(dir.ok()) << dir.status().message();
    return std::move(*dir);
  }
  // A run of two iterations, written and flushed; the directory unlocked again.
  void TwoIterations() {
    ResultsDir dir = Locked();
    ASSERT_TRUE(dir.StartFresh("seed: 1\n", kHistoryHeader, kEvaluationsHeader).ok());
    AppendIteration(dir, 1);
    AppendIteration(dir, 2);
    ASSERT_TRUE(dir.Flush().ok());
  }
  std::string File(std::string_view name) const { return Slurp((fs::path(path_) / name).string()); }
};

TEST_F(ResultsDirTest, AFreshRunWritesItsConfigHeadersAndIterationsInOrder) {
  TwoIterations();
  EXPECT_EQ(File(ResultsDir::kConfigFile), "seed: 1\n");
  EXPECT_EQ(File(ResultsDir::kHistoryFile), kHistoryHeader + "\n1,1.5\n2,1.5\n");
  EXPECT_EQ(File(ResultsDir::kEvaluationsFile),
            kEvaluationsHeader + "\n1,0,1.5\n1,1,2.5\n2,0,1.5\n2,1,2.5\n");
}

TEST_F(ResultsDirTest, EachCheckpointRecordsTheLengthAndHashOfBothFilesAsWritten) {
  TwoIterations();
  ResultsDir dir = Locked();
  const pb::Checkpoint checkpoint = ReadCheckpoint(dir);
  EXPECT_EQ(checkpoint.evaluations(), 2);  // the last iteration's
  const std::string history = File(ResultsDir::kHistoryFile);
  const std::string evaluations = File(ResultsDir::kEvaluationsFile);
  EXPECT_EQ(checkpoint.history_csv().bytes(), history.size());
  EXPECT_EQ(checkpoint.history_csv().fnv1a64(), Fnv1a64(history));
  EXPECT_EQ(checkpoint.evaluations_csv().bytes(), evaluations.size());
  EXPECT_EQ(checkpoint.evaluations_csv().fnv1a64(), Fnv1a64(evaluations));
}

TEST_F(ResultsDirTest, ADirectoryHasOneWriter) {
  ResultsDir first = Locked();
  auto second = ResultsDir::Lock(path_, kNoSpaceNeeded);
  ASSERT_FALSE(second.ok());
  EXPECT_THAT(second.status().message(), HasSubstr("run.lock"));
}

TEST_F(ResultsDirTest, TooLittleFreeSpaceIsRefusedBeforeAnythingIsWritten) {
  auto dir = ResultsDir::Lock(path_, uint64_t{1} << 62);  // 4 EiB
  ASSERT_FALSE(dir.ok());
  EXPECT_FALSE(fs::exists(fs::path(path_) / "run.lock"));
}

TEST_F(ResultsDirTest, AResumeCutsTheRowsAfterTheCheckpointAndAppendsAfterIt) {
  TwoIterations();
  // A crash after iteration 3's rows reached the files, before its checkpoint did (the third
  // history row torn).
  const std::string history_path = (fs::path(path_) / ResultsDir::kHistoryFile).string();
  const std::string evaluations_path = (fs::path(path_) / ResultsDir::kEvaluationsFile).string();
  const std::string history = File(ResultsDir::kHistoryFile);
  const std::string evaluations = File(ResultsDir::kEvaluationsFile);
  Spill(history_path, history + "3,1.");
  Spill(evaluations_path, evaluations + "3,0,1.5\n3,1,2.5\n");

  ResultsDir dir = Locked();
  const pb::Checkpoint checkpoint = ReadCheckpoint(dir);
  ASSERT_TRUE(dir.Resume(checkpoint, 2, kHistoryHeader, kEvaluationsHeader).ok());
  EXPECT_EQ(File(ResultsDir::kHistoryFile), history);
  EXPECT_EQ(File(ResultsDir::kEvaluationsFile), evaluations);
  AppendIteration(dir, 3);
  ASSERT_TRUE(dir.Flush().ok());
  EXPECT_EQ(File(ResultsDir::kHistoryFile), history + "3,1.5\n");
  // The new checkpoint vouches for the continued files, as a fresh run's would.
  const pb::Checkpoint next = ReadCheckpoint(dir);
  EXPECT_EQ(next.history_csv().fnv1a64(), Fnv1a64(File(ResultsDir::kHistoryFile)));
  EXPECT_EQ(next.evaluations_csv().fnv1a64(), Fnv1a64(File(ResultsDir::kEvaluationsFile)));
}

TEST_F(ResultsDirTest, AResumeRefusesAFileItCannotVouchForAndChangesNothing) {
  struct Case {
    const char* what;
    std::string_view file;
    std::function<std::string(std::string)> change;  // empty result: the file is removed
    const char* says;
  };
  const Case cases[] = {
      {"a row edited", ResultsDir::kEvaluationsFile,
       [](std::string t) { return t.replace(t.find("2,1,2.5"), 7, "2,1,0.5"); }, "differ"},
      {"cut short", ResultsDir::kHistoryFile, [](std::string t) { return t.substr(0, t.size() - 3); },
       "fewer than"},
      {"missing", ResultsDir::kHistoryFile, [](std::string) { return std::string(); }, "missing"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    TwoIterations();
    const std::string path = (fs::path(path_) / c.file).string();
    const std::string changed = c.change(File(c.file));
    if (changed.empty()) {
      fs::remove(path);
    } else {
      Spill(path, changed);
    }
    // The other file has a row after the checkpoint: a refused resume must not cut it either.
    const std::string_view other = c.file == ResultsDir::kHistoryFile
                                       ? ResultsDir::kEvaluationsFile
                                       : ResultsDir::kHistoryFile;
    const std::string other_path = (fs::path(path_) / other).string();
    const std::string other_text = File(other) + "3,9\n";
    Spill(other_path, other_text);

    ResultsDir dir = Locked();
    const Status s = dir.Resume(ReadCheckpoint(dir), 2, kHistoryHeader, kEvaluationsHeader);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(s.message(), HasSubstr(path));
    EXPECT_THAT(s.message(), HasSubstr(c.says));
    EXPECT_EQ(File(other), other_text);
  }
}

TEST_F(ResultsDirTest, AnOlderCheckpointWithoutDigestsKeepsTheHeaderAndRowsUpToItsIteration) {
  TwoIterations();
  const std::string history_path = (fs::path(path_) / ResultsDir::kHistoryFile).string();
  Spill(history_path, File(ResultsDir::kHistoryFile) + "3,1.5\n");
  ResultsDir dir = Locked();
  pb::Checkpoint old = ReadCheckpoint(dir);
  old.clear_history_csv();
  old.clear_evaluations_csv();
  ASSERT_TRUE(dir.Resume(old, 2, kHistoryHeader, kEvaluationsHeader).ok());
  EXPECT_EQ(File(ResultsDir::kHistoryFile), kHistoryHeader + "\n1,1.5\n2,1.5\n");
}

TEST_F(ResultsDirTest, AnOlderCheckpointRefusesAFileWithAnotherHeader) {
  TwoIterations();
  ResultsDir dir = Locked();
  pb::Checkpoint old = ReadCheckpoint(dir);
  old.clear_history_csv();
  old.clear_evaluations_csv();
  const Status s = dir.Resume(old, 2, "iteration,best_cost,front_size", kEvaluationsHeader);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("not this run's header"));
}

TEST_F(ResultsDirTest, ACheckpointWrittenAtOnceVouchesForTheFilesAsTheyStand) {
  TwoIterations();
  ResultsDir dir = Locked();
  pb::Checkpoint old = ReadCheckpoint(dir);
  old.clear_history_csv();  // e.g. an older checkpoint, renewed by a resume with new criteria
  ASSERT_TRUE(dir.Resume(old, 2, kHistoryHeader, kEvaluationsHeader).ok());
  old.set_config_hash(42);
  ASSERT_TRUE(dir.WriteCheckpoint(old).ok());
  const pb::Checkpoint renewed = ReadCheckpoint(dir);
  EXPECT_EQ(renewed.config_hash(), 42u);
  EXPECT_EQ(renewed.history_csv().fnv1a64(), Fnv1a64(File(ResultsDir::kHistoryFile)));
}

TEST_F(ResultsDirTest, BestJsonReadsBackAsWritten) {
  TwoIterations();
  ResultsDir dir = Locked();
  BestRecord best;
  best.run_id = "r1";
  best.cost = 0.1 + 0.2;
  best.gains = {{"kq1", 10.0}};
  best.iterations = 2;
  best.stop_reason = "max_iterations";
  best.state = "finished";
  ASSERT_TRUE(dir.WriteBest(best).ok());
  auto read = ReadBestRecord(dir.PathOf(ResultsDir::kBestFile));
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read->cost, best.cost);
  EXPECT_EQ(read->gains, best.gains);
  EXPECT_EQ(read->iterations, 2);
}

}  // namespace
}  // namespace dptune::results
