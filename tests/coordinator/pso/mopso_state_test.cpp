// The multi-objective swarm's checkpoint: State() -> protobuf -> Restore continues bit for bit,
// and a state that does not fit is refused with the field named.
#include <gmock/gmock.h>
#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "coordinator/pso/pareto.hpp"
#include "coordinator/pso/swarm_state_proto.hpp"
#include "tests/coordinator/pso/same_bits.hpp"

namespace dptune::pso {
namespace {

using ::testing::HasSubstr;
using Point = std::vector<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ZDT1 on [0, 1]^d, except particle 1 always fails (+inf), so the checkpoint carries a particle
// without a personal best.
std::vector<Point> Objectives(const std::vector<Point>& xs) {
  std::vector<Point> out;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    double sum = 0;
    for (std::size_t k = 1; k < xs[i].size(); ++k) sum += xs[i][k];
    const double g = 1 + 9 * sum / static_cast<double>(xs[i].size() - 1);
    out.push_back(i == 1 ? Point{kInf, kInf} : Point{xs[i][0], g * (1 - std::sqrt(xs[i][0] / g))});
  }
  return out;
}

Bounds Box() { return {Point(4, 0.0), Point(4, 1.0)}; }

MopsoOptions Options() {
  MopsoOptions options;
  options.swarm_size = 14;
  options.max_iterations = 40;
  options.archive_size = 12;  // small: the archive fills and crowding decides what is dropped
  options.seed = 11;
  return options;
}

// Every generation asked, and the final archive, of one run.
struct Trace {
  std::vector<std::vector<Point>> asked;
  std::vector<ParetoPoint> archive;
};

void Finish(MultiObjectiveSwarm& swarm, Trace* trace) {
  while (!swarm.Done()) {
    trace->asked.push_back(swarm.Ask());
    swarm.Tell(Objectives(swarm.Ask()));
  }
  trace->archive = swarm.archive().points();
}

// Through the protobuf text format (what checkpoint.textproto holds) and back.
MopsoState ThroughProto(const MopsoState& state) {
  pb::MopsoState proto;
  ToProto(state, &proto);
  std::string text;
  EXPECT_TRUE(google::protobuf::TextFormat::PrintToString(proto, &text));
  pb::MopsoState parsed;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &parsed));
  auto restored = FromProto(parsed);
  EXPECT_TRUE(restored.ok()) << restored.status().message();
  return std::move(restored).value();
}

// Stop after k generations, checkpoint through protobuf, restore into a fresh swarm, finish:
// every later Ask() and the final archive (positions and objectives, in order) are bit-identical
// to one uninterrupted run.
TEST(MopsoStateTest, RestoreContinuesBitIdentically) {
  auto whole = MultiObjectiveSwarm::Create(Box(), Options(), 2);
  ASSERT_TRUE(whole.ok()) << whole.status().message();
  Trace uninterrupted;
  Finish(*whole, &uninterrupted);
  ASSERT_EQ(uninterrupted.archive.size(), 12u) << "the archive should be full (crowding in play)";

  for (int k : {0, 1, 2, 17, 39, 40}) {
    auto first = MultiObjectiveSwarm::Create(Box(), Options(), 2);
    ASSERT_TRUE(first.ok());
    Trace resumed;
    for (int i = 0; i < k; ++i) {
      resumed.asked.push_back(first->Ask());
      first->Tell(Objectives(first->Ask()));
    }
    auto second = MultiObjectiveSwarm::Restore(Box(), Options(), 2, ThroughProto(first->State()));
    ASSERT_TRUE(second.ok()) << second.status().message();
    EXPECT_EQ(second->iteration(), k);
    Finish(*second, &resumed);

    ASSERT_EQ(resumed.asked.size(), uninterrupted.asked.size()) << "k = " << k;
    for (std::size_t g = 0; g < resumed.asked.size(); ++g) {
      for (std::size_t i = 0; i < resumed.asked[g].size(); ++i) {
        ASSERT_TRUE(SameBits(resumed.asked[g][i], uninterrupted.asked[g][i]))
            << "k = " << k << ", generation " << g << ", particle " << i;
      }
    }
    ASSERT_EQ(resumed.archive.size(), uninterrupted.archive.size()) << "k = " << k;
    for (std::size_t i = 0; i < resumed.archive.size(); ++i) {
      EXPECT_TRUE(SameBits(resumed.archive[i].position, uninterrupted.archive[i].position))
          << "k = " << k << ", archive point " << i;
      EXPECT_TRUE(SameBits(resumed.archive[i].objectives, uninterrupted.archive[i].objectives))
          << "k = " << k << ", archive point " << i;
    }
  }
}

TEST(MopsoStateTest, ProtoRoundTripKeepsEveryField) {
  auto swarm = MultiObjectiveSwarm::Create(Box(), Options(), 2);
  ASSERT_TRUE(swarm.ok());
  for (int i = 0; i < 6; ++i) swarm->Tell(Objectives(swarm->Ask()));
  const MopsoState a = swarm->State();
  const MopsoState b = ThroughProto(a);
  EXPECT_EQ(b.objectives, 2);
  EXPECT_EQ(b.positions, a.positions);
  EXPECT_EQ(b.velocities, a.velocities);
  EXPECT_EQ(b.personal_best_positions, a.personal_best_positions);
  EXPECT_EQ(b.personal_best_objectives, a.personal_best_objectives);
  EXPECT_EQ(b.personal_best_objectives[1], (Point{kInf, kInf}));
  ASSERT_EQ(b.archive.size(), a.archive.size());
  ASSERT_FALSE(b.archive.empty());
  for (std::size_t i = 0; i < a.archive.size(); ++i) {
    EXPECT_EQ(b.archive[i].position, a.archive[i].position);
    EXPECT_EQ(b.archive[i].objectives, a.archive[i].objectives);
  }
  EXPECT_EQ(b.iteration, 6);
  EXPECT_EQ(b.rng_state, a.rng_state);
}

TEST(MopsoStateTest, FromProtoNamesTheInconsistentField) {
  auto swarm = MultiObjectiveSwarm::Create(Box(), Options(), 2);
  ASSERT_TRUE(swarm.ok());
  swarm->Tell(Objectives(swarm->Ask()));
  pb::MopsoState proto;
  ToProto(swarm->State(), &proto);
  pb::MopsoState short_archive = proto;
  short_archive.mutable_archive_objectives()->RemoveLast();
  EXPECT_THAT(FromProto(short_archive).status().message(),
              HasSubstr("MopsoState.archive_objectives has"));
  pb::MopsoState no_rng = proto;
  no_rng.clear_rng_state();
  EXPECT_THAT(FromProto(no_rng).status().message(), HasSubstr("MopsoState.rng_state is empty"));
}

class MopsoRestoreRefuses : public ::testing::Test {
 protected:
  void SetUp() override {
    auto swarm = MultiObjectiveSwarm::Create(Box(), Options(), 2);
    ASSERT_TRUE(swarm.ok());
    for (int i = 0; i < 5; ++i) swarm->Tell(Objectives(swarm->Ask()));
    state_ = swarm->State();
    ASSERT_GE(state_.archive.size(), 2u);
  }
  std::string Refusal(const Bounds& bounds, const MopsoOptions& options, int objectives,
                      const MopsoState& state) const {
    auto restored = MultiObjectiveSwarm::Restore(bounds, options, objectives, state);
    EXPECT_FALSE(restored.ok());
    EXPECT_EQ(restored.status().code(), StatusCode::kInvalidArgument);
    return restored.status().message();
  }
  MopsoState state_;
};

TEST_F(MopsoRestoreRefuses, WrongShape) {
  MopsoOptions bigger = Options();
  bigger.swarm_size = 20;
  EXPECT_THAT(Refusal(Box(), bigger, 2, state_),
              HasSubstr("MOPSO checkpoint: swarm size 14 does not match optimizer.swarm_size = 20"));
  EXPECT_THAT(Refusal({Point(3, 0.0), Point(3, 1.0)}, Options(), 2, state_),
              HasSubstr("MOPSO checkpoint: dimension 4 does not match the 3 search parameters"));
  EXPECT_THAT(Refusal(Box(), Options(), 3, state_),
              HasSubstr("MOPSO checkpoint: 2 objectives do not match the 3 of cost.objectives"));
}

TEST_F(MopsoRestoreRefuses, ArchiveThatInsertCouldNotHaveLeft) {
  MopsoState dominated = state_;
  dominated.archive[1].objectives = dominated.archive[0].objectives;
  EXPECT_THAT(Refusal(Box(), Options(), 2, dominated),
              HasSubstr("MOPSO checkpoint: archive points 0 and 1 are not mutually non-dominated"));
  MopsoOptions smaller = Options();
  smaller.archive_size = 1;
  EXPECT_THAT(Refusal(Box(), smaller, 2, state_), HasSubstr("more than its capacity 1"));
}

TEST_F(MopsoRestoreRefuses, PositionsOutsideTheBoxAndBadBests) {
  MopsoState outside = state_;
  outside.positions[3][2] = 1.5;
  EXPECT_THAT(Refusal(Box(), Options(), 2, outside),
              HasSubstr("MOPSO checkpoint: positions[3][2] lies outside the search box"));
  MopsoState half_best = state_;
  half_best.personal_best_objectives[0][1] = kInf;
  EXPECT_THAT(Refusal(Box(), Options(), 2, half_best),
              HasSubstr("personal_best_objectives[0] must be 2 finite values, or all +inf"));
  MopsoState late = state_;
  late.iteration = 41;
  EXPECT_THAT(Refusal(Box(), Options(), 2, late), HasSubstr("iteration 41 must be in [0,"));
  MopsoState garbage = state_;
  garbage.rng_state = "not an engine";
  EXPECT_THAT(Refusal(Box(), Options(), 2, garbage), HasSubstr("unreadable random-engine state"));
}

}  // namespace
}  // namespace dptune::pso
