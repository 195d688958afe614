// One episode with its outputs (worker/episode_summary): the summary's episode is the one the
// search scores (the same ISE, bit for bit), its JSON says what the result says, a scenario that
// starts at its set-point on one axis has no step there, trajectory.csv holds every sample and
// column, and the thinning and null helpers do what they say.

#include "worker/episode_summary.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/support/config_text.hpp"

namespace dptune {
namespace {

// The paper's vessel and controller, 200 s; heading starts at its set-point (no step on q3).
sim::EpisodeSpec Spec() {
  return testing::SpecFromText(
      "scenario { t_final_s: 200 initial_q: [-10, -10, 0] setpoint: [0, 0, 0] }\n"
      "search { name: \"kq1\" lower: 0.1 upper: 10 }\n",
      "summary.textproto");
}

TEST(EpisodeSummaryTest, TheSummarysEpisodeIsTheOneTheSearchScores) {
  const sim::EpisodeSpec spec = Spec();
  const EpisodeSummary s = SimulateWithMetrics(spec);
  const sim::EpisodeResult scored = sim::RunEpisode(spec);
  ASSERT_TRUE(s.result.ok());
  // Recording the trajectory does not change the integration: the same bits.
  EXPECT_EQ(s.result.ise, scored.ise);
  EXPECT_EQ(s.result.effort, scored.effort);
  EXPECT_EQ(s.result.rhs_evaluations, scored.rhs_evaluations);
  ASSERT_GE(s.result.trajectory.t.size(), 2u);
  EXPECT_EQ(s.result.trajectory.t.front(), 0.0);
  EXPECT_NEAR(s.result.trajectory.t.back(), 200.0, 1e-9);
  // No disturbance: b(t) is recorded as zero at every sample.
  ASSERT_EQ(s.result.trajectory.disturbance.size(), s.result.trajectory.t.size());
  EXPECT_EQ(s.result.trajectory.disturbance.back(), sim::Vec3::Zero());
}

TEST(EpisodeSummaryTest, TheJsonSaysWhatTheResultSays) {
  const EpisodeSummary s = SimulateWithMetrics(Spec());
  const nlohmann::json j = SummaryToJson(s);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["ise"].get<double>(), s.result.ise);
  EXPECT_EQ(j["effort"].get<double>(), s.result.effort);
  EXPECT_EQ(j["rhs_evaluations"].get<int64_t>(), s.result.rhs_evaluations);
  EXPECT_TRUE(s.step[0] && s.step[1]);
  EXPECT_FALSE(s.step[2]) << "the heading starts at its set-point";
  EXPECT_EQ(j["axes"]["q1"]["step"], true);
  EXPECT_EQ(j["axes"]["q3"]["step"], false);
  // An axis without a step has no step metrics: null, not a number.
  EXPECT_TRUE(j["axes"]["q3"]["overshoot_pct"].is_null());
  EXPECT_TRUE(j["axes"]["q1"]["rise_time_s"].is_number());
  EXPECT_TRUE(j.contains("units") && j["units"].is_object());
}

TEST(EpisodeSummaryTest, TrajectoryCsvHoldsEverySampleAndColumn) {
  const EpisodeSummary s = SimulateWithMetrics(Spec());
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("summary-" + std::to_string(::getpid()) + ".csv")).string();
  ASSERT_TRUE(WriteTrajectoryCsv(path, s.result.trajectory).ok());
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,q1,q2,q3,p1,p2,p3,tau1,tau2,tau3,z3_1,z3_2,z3_3", 0), 0u) << header;
  EXPECT_NE(header.find(",b1,b2,b3"), std::string::npos) << "the disturbance is recorded";
  EXPECT_EQ(header.find("tau_cmd1"), std::string::npos) << "no thruster limits configured";
  size_t rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, s.result.trajectory.t.size());
  std::filesystem::remove(path);
}

TEST(EpisodeSummaryTest, EverySampleKeepsTheFirstAndEveryNth) {
  const EpisodeSummary s = SimulateWithMetrics(Spec());
  const sim::Trajectory& full = s.result.trajectory;
  const sim::Trajectory thin = EverySample(full, 10);
  ASSERT_EQ(thin.t.size(), (full.t.size() + 9) / 10);
  for (size_t i = 0; i < thin.t.size(); ++i) {
    EXPECT_EQ(thin.t[i], full.t[10 * i]);
    EXPECT_EQ(thin.q[i], full.q[10 * i]);
    EXPECT_EQ(thin.disturbance[i], full.disturbance[10 * i]);
  }
  EXPECT_EQ(EverySample(full, 1).t, full.t);
}

TEST(EpisodeSummaryTest, NonFiniteNumbersAreNull) {
  EXPECT_TRUE(NumberOrNull(std::numeric_limits<double>::infinity()).is_null());
  EXPECT_TRUE(NumberOrNull(std::nan("")).is_null());
  EXPECT_EQ(NumberOrNull(1.5).get<double>(), 1.5);
}

}  // namespace
}  // namespace dptune
