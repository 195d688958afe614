// One episode with its outputs (worker/episode_summary): the summary's episode is the one the
// search scores (the same ISE, bit for bit), its JSON says what the result says, a scenario that
// starts at its set-point on one axis has no step there, trajectory.csv holds every sample and
// column, and the thinning and null helpers do what they say.

#include "worker/episode_summary.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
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

// trajectory*.csv's numbers are written by std::to_chars, and must be the text printf's "%.2f" (t)
// and "%.9g" (every other column) gave before, byte for byte: users' scripts read these files.
// Values over the whole range of doubles, both signs and zeros, the ties of the last digit,
// subnormals, the largest double, infinities and NaN.
TEST(EpisodeSummaryTest, TrajectoryCsvNumbersAreWhatPrintfWrites) {
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> exponent(-310.0, 308.0), mantissa(-10.0, 10.0);
  std::vector<double> values = {0.0, -0.0, 0.1, -0.5, 1e-5, 1e-4, 123456789.5, 1234567895.0,
                                0.0000123456785, 5e-324, 2.2250738585072014e-308,
                                std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::quiet_NaN(),
                                -std::numeric_limits<double>::quiet_NaN()};
  for (int i = 0; i < 3000; ++i) values.push_back(mantissa(rng) * std::pow(10.0, exponent(rng)));
  std::vector<double> times = {0.0, 0.005, 0.015, 0.125, 1499.995, 1500.0, 1e20, 1e300, -0.0};
  std::uniform_real_distribution<double> time(0.0, 2000.0);
  while (times.size() * 18 < values.size()) times.push_back(time(rng));
  sim::Trajectory tr;
  size_t next = 0;
  auto draw = [&] {
    const double x = values[next % values.size()], y = values[(next + 1) % values.size()],
                 z = values[(next + 2) % values.size()];
    next += 3;
    return sim::Vec3(x, y, z);
  };
  for (double t : times) {
    tr.t.push_back(t);
    tr.q.push_back(draw());
    tr.p.push_back(draw());
    tr.tau.push_back(draw());
    tr.z3.push_back(draw());
    tr.tau_commanded.push_back(draw());
    tr.disturbance.push_back(draw());
  }
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("printf-" + std::to_string(::getpid()) + ".csv")).string();
  ASSERT_TRUE(WriteTrajectoryCsv(path, tr).ok());
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // the header
  auto g9 = [](std::string& out, const sim::Vec3& v) {
    char buffer[64];
    for (int k = 0; k < 3; ++k) {
      std::snprintf(buffer, sizeof buffer, ",%.9g", v[k]);
      out += buffer;
    }
  };
  for (size_t i = 0; i < tr.t.size(); ++i) {
    ASSERT_TRUE(std::getline(in, line)) << "row " << i;
    std::vector<char> t(static_cast<size_t>(std::snprintf(nullptr, 0, "%.2f", tr.t[i])) + 1);
    std::snprintf(t.data(), t.size(), "%.2f", tr.t[i]);
    std::string want = t.data();
    for (const auto* column : {&tr.q, &tr.p, &tr.tau, &tr.z3, &tr.tau_commanded, &tr.disturbance}) {
      g9(want, (*column)[i]);
    }
    EXPECT_EQ(line, want) << "row " << i;
  }
  EXPECT_FALSE(std::getline(in, line));
  std::filesystem::remove(path);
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
