// A run's set-up (config/run_setup): the entry points (text, file, the bytes RunSpec carries, the
// scoring `simulate` takes, the report's summary) and what each refuses, the seed override, the names/bounds/search in one
// order, the defaults of an unset optimizer, what a resume may change (stop criteria only, each
// named with its old and new value), which gains lie on a bound and the advice about them.

#include "config/config_proto.hpp"
#include "config/run_setup.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/must.hpp"

namespace dptune {
namespace {

using ::testing::HasSubstr;
using testing::Must;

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
  EXPECT_THAT(seeded.config_text, HasSubstr("seed: 99"))
      << "and the config the run records says so";
  EXPECT_EQ(Must(ParseRunSetup(seeded.config_text, "config.textproto")).swarm.seed, 99u)
      << "config.textproto (what --resume reads) gives the seed the run used";
  EXPECT_NE(seeded.config_hash, s.config_hash);
  EXPECT_EQ(MakeSetup().config_hash, s.config_hash) << "the hash is a function of the config";
}

constexpr const char* kTwoGains = R"(
search { name: "kq1" lower: 0.5 upper: 10 }
search { name: "kp2" lower: 0.001 upper: 2 }
optimizer { swarm_size: 6 max_iterations: 40 seed: 3 }
)";

// The set-up a worker makes of its coordinator's RunSpec bytes is the coordinator's: the same
// hash (the worker compares it with spec_hash), names, scenarios and cost bound.
TEST(RunSetupTest, TheBytesARunSpecCarriesGiveTheSameSetUp) {
  const RunSetup sent = Must(ParseRunSetup(kTwoGains, "a.textproto"));
  const RunSetup got = Must(DecodeRunSetup(sent.config_bytes, "run r"));
  EXPECT_EQ(got.config_hash, sent.config_hash);
  EXPECT_EQ(got.names, sent.names);
  EXPECT_EQ(got.scenarios.size(), sent.scenarios.size());
  EXPECT_EQ(got.bound_on(), sim::CostIntegral::kSquaredError) << "ISE unless objectives say";
  EXPECT_EQ(got.config_text, sent.config_text);

  const Status garbage = DecodeRunSetup("\xff\xff\xff", "run r").status();
  EXPECT_EQ(garbage.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(garbage.message(), HasSubstr("run r: RunSpec config is not a serialised"));
  // Bytes that parse but hold no search block are refused with the set-up's own reason.
  const RunSetup none = Must(ParseRunSetup(kTwoGains, "a.textproto"));
  pb::RunConfig empty;
  ASSERT_TRUE(empty.ParseFromString(none.config_bytes));
  empty.clear_search();
  EXPECT_THAT(DecodeRunSetup(empty.SerializeAsString(), "run r").status().message(),
              HasSubstr("run r: search: no free gains"));
}

TEST(RunSetupTest, ObjectivesChooseTheCostBoundsIntegral) {
  const RunSetup s = Must(ParseRunSetup(std::string(kTwoGains) +
                                            "cost { objectives: [EFFORT, ISE] }\n",
                                        "mo.textproto"));
  EXPECT_EQ(s.bound_on(), sim::CostIntegral::kControlEffort);
}

// `simulate` takes a config without a search block; a run does not.
TEST(RunSetupTest, ScoringNeedsNoSearchBlockAndNamesItsFile) {
  const auto dir = std::filesystem::temp_directory_path() / "dptune-run-setup-test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "episode.textproto").string();
  std::ofstream(path) << "cost { aggregation: MAX }\n";
  std::string source;
  const Scoring scoring = Must(LoadScoring(path, &source));
  EXPECT_EQ(source, path);
  EXPECT_EQ(scoring.aggregation, Aggregation::kMax);
  EXPECT_EQ(scoring.scenarios.size(), 1u);
  EXPECT_THAT(LoadRunSetup(path, std::nullopt).status().message(),
              HasSubstr(path + ": search: no free gains"));
  EXPECT_EQ(Must(LoadScoring("", &source)).scenarios.size(), 1u);
  EXPECT_EQ(source, "configs/paper.textproto") << "no path: the paper's config";
  EXPECT_THAT(LoadScoring((dir / "missing.textproto").string()).status().message(),
              HasSubstr("missing.textproto"));
  std::filesystem::remove_all(dir);
}

// What the report reads of a results directory's config.textproto: the ranges and the iteration
// limit as written, the episode when it is valid, the parser's reason when the text is not a
// config.
TEST(RunSetupTest, TheReportsSummaryTakesWhatTheFileSays) {
  const ConfigSummary s = Must(SummariseConfig(kTwoGains, "config.textproto"));
  ASSERT_EQ(s.search.size(), 2u);
  EXPECT_EQ(s.search[1].name, "kp2");
  EXPECT_EQ(s.search[1].lower, 0.001);
  EXPECT_EQ(s.search[1].upper, 2.0);
  EXPECT_EQ(s.max_iterations, 40);
  EXPECT_TRUE(s.episode.has_value());
  const ConfigSummary bad_episode =
      Must(SummariseConfig("scenario { t_final_s: -1 }", "config.textproto"));
  EXPECT_FALSE(bad_episode.episode.has_value()) << "an episode rule broken: no episode facts";
  EXPECT_EQ(bad_episode.max_iterations, 0) << "unset";
  EXPECT_THAT(SummariseConfig("search {", "config.textproto").status().message(),
              HasSubstr("config.textproto:"));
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
