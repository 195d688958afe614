// A run's set-up (coordinator/run_setup): the seed override, the names/bounds/search in one
// order, the defaults of an unset optimizer, what a resume may change (stop criteria only, each
// named with its old and new value), which gains lie on a bound and the advice about them.

#include "coordinator/run_setup.hpp"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/must.hpp"

namespace dptune {
namespace {

using ::testing::HasSubstr;

// Two free gains; `optimizer` is the optimizer block's fields.
RunSetup MakeSetup(const std::string& optimizer = "swarm_size: 6 max_iterations: 40 seed: 3",
                   std::optional<uint64_t> seed = std::nullopt) {
  const std::string text = R"(
search { name: "kq1" lower: 0.5 upper: 10 }
search { name: "kp2" lower: 0.001 upper: 2 }
optimizer { )" + optimizer + " }\n";
  return testing::Must(MakeRunSetup(testing::Must(ParseConfigText(text, "setup.textproto")),
                                    "setup.textproto", seed));
}

TEST(RunSetupTest, NamesBoundsAndTheSeedOverride) {
  const RunSetup s = MakeSetup();
  EXPECT_EQ(s.names, (std::vector<std::string>{"kq1", "kp2"}));
  EXPECT_EQ(s.bounds.lower, (std::vector<double>{0.5, 0.001}));
  EXPECT_EQ(s.bounds.upper, (std::vector<double>{10.0, 2.0}));
  EXPECT_EQ(s.swarm.swarm_size, 6);
  EXPECT_EQ(s.swarm.seed, 3u);
  EXPECT_EQ(s.scenarios.size(), 1u);
  EXPECT_FALSE(s.multi_objective());
  EXPECT_TRUE(s.cache);
  EXPECT_TRUE(s.prune) << "exact pruning is the default";
  EXPECT_EQ(SwarmLabel(s), "6");
  const RunSetup seeded = MakeSetup("swarm_size: 6 max_iterations: 40 seed: 3", 99);
  EXPECT_EQ(seeded.swarm.seed, 99u) << "--seed overrides optimizer.seed";
  EXPECT_EQ(seeded.config.optimizer().seed(), 99u) << "and the config the run records says so";
  EXPECT_NE(seeded.config_hash, s.config_hash);
  EXPECT_EQ(MakeSetup().config_hash, s.config_hash) << "the hash is a function of the config";
}

TEST(RunSetupTest, AResumeMayChangeTheStopCriteriaOnlyAndEachIsNamed) {
  const RunSetup before = MakeSetup();
  const RunSetup after = MakeSetup("swarm_size: 6 max_iterations: 60 seed: 3 target_cost: 900");
  auto changes = StopCriteriaChanges(before, after);
  ASSERT_TRUE(changes.ok()) << changes.status().message();
  ASSERT_EQ(changes->size(), 2u);
  EXPECT_EQ((*changes)[0].field, "optimizer.max_iterations");
  EXPECT_EQ((*changes)[0].from, "40");
  EXPECT_EQ((*changes)[0].to, "60");
  EXPECT_EQ((*changes)[1].field, "optimizer.target_cost");
  EXPECT_EQ((*changes)[1].from, "none");
  EXPECT_EQ((*changes)[1].to, "900");
  EXPECT_TRUE(StopCriteriaChanges(before, MakeSetup())->empty());

  auto swarm = StopCriteriaChanges(before, MakeSetup("swarm_size: 8 max_iterations: 40 seed: 3"));
  ASSERT_FALSE(swarm.ok());
  EXPECT_THAT(swarm.status().message(),
              HasSubstr("setup.textproto differs from the run's own config in more than its stop "
                        "criteria"));
}

TEST(RunSetupTest, GainsOnABoundAreFoundWithinAFractionOfTheBox) {
  const RunSetup s = MakeSetup();
  // kq1 exactly on its upper bound, kp2 within 1e-9 of its box above the lower one.
  auto on = GainsAtBounds(s, {10.0, 0.001 + 1e-10});
  ASSERT_EQ(on.size(), 2u);
  EXPECT_EQ(on[0].name, "kq1");
  EXPECT_STREQ(on[0].side, "upper");
  EXPECT_EQ(on[1].name, "kp2");
  EXPECT_STREQ(on[1].side, "lower");
  EXPECT_TRUE(GainsAtBounds(s, {5.0, 0.001 + 1e-6}).empty()) << "inside the box: none";
  EXPECT_EQ(AtBoundsAdvice({}), "");
  const std::string advice = AtBoundsAdvice(on);
  EXPECT_THAT(advice, HasSubstr("2 gain(s) ended on a bound of the search box: kq1 (upper), "
                                "kp2 (lower)"));
  EXPECT_THAT(advice, HasSubstr("widen search[].lower/upper"));
}

}  // namespace
}  // namespace dptune
