#include "coordinator/pso/options.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

namespace dptune::pso {
namespace {

using ::testing::HasSubstr;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const Bounds kBox = {{0.0, -1.0}, {2.0, 1.0}};
const std::vector<std::string> kNames = {"kq1", "kq2"};

// The message of an invalid configuration; fails the test if it is accepted or not InvalidArgument.
std::string Error(const SwarmOptions& options, const Bounds& bounds = kBox) {
  const Status status = options.Validate(bounds, kNames);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  return status.message();
}

TEST(SwarmOptionsValidate, DefaultsAreValid) {
  EXPECT_TRUE(SwarmOptions{}.Validate(kBox).ok());
  EXPECT_TRUE(SwarmOptions{}.Validate(kBox, kNames).ok());
  SwarmOptions options;
  options.target_cost = 0.5;
  options.max_wall_time_s = 60.0;
  options.initial_points = {{0.0, 1.0}, {2.0, -1.0}};  // on the bounds is inside
  options.min_neighbors_fraction = 1.0;
  options.inertia_min = options.inertia_max = 0.5;
  EXPECT_TRUE(options.Validate(kBox).ok());
}

TEST(SwarmOptionsValidate, EmptySearch) {
  EXPECT_THAT(Error(SwarmOptions{}, Bounds{}), HasSubstr("search: no parameter"));
}

TEST(SwarmOptionsValidate, BoundSizesDiffer) {
  EXPECT_THAT(Error(SwarmOptions{}, Bounds{{0.0, 1.0}, {2.0}}),
              HasSubstr("search: 2 lower bounds but 1 upper bounds"));
}

TEST(SwarmOptionsValidate, NonFiniteBound) {
  EXPECT_THAT(Error(SwarmOptions{}, Bounds{{0.0, -kInf}, {1.0, 1.0}}),
              HasSubstr("search[1] (kq2).lower = -inf: must be finite"));
  EXPECT_THAT(Error(SwarmOptions{}, Bounds{{kNaN, 0.0}, {1.0, 1.0}}), HasSubstr("search[0] (kq1)"));
}

TEST(SwarmOptionsValidate, LowerNotBelowUpper) {
  EXPECT_THAT(Error(SwarmOptions{}, Bounds{{0.0, 5.0}, {1.0, 3.0}}),
              HasSubstr("search[1] (kq2).lower = 5: must be < upper = 3"));
  EXPECT_THAT(Error(SwarmOptions{}, Bounds{{1.0, 0.0}, {1.0, 3.0}}),
              HasSubstr("search[0] (kq1).lower = 1: must be < upper = 1"));
}

TEST(SwarmOptionsValidate, WithoutNamesUsesIndexOnly) {
  const Status status = SwarmOptions{}.Validate(Bounds{{0.0, 5.0}, {1.0, 3.0}});
  EXPECT_EQ(status.message(), "search[1].lower = 5: must be < upper = 3");
}

TEST(SwarmOptionsValidate, SwarmSize) {
  SwarmOptions options;
  options.swarm_size = 1;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.swarm_size = 1: must be in [2, 65536]"));
  options.swarm_size = 1000000000;  // aborted in allocation before the limit (issue 12)
  EXPECT_THAT(Error(options), HasSubstr("optimizer.swarm_size = 1000000000: must be in [2, 65536]"));
}

TEST(SwarmOptionsValidate, Inertia) {
  SwarmOptions options;
  options.inertia = kNaN;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.inertia = nan: must be in [-10, 10]"));
  options.inertia = -1e300;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.inertia = -1e+300: must be in [-10, 10]"));
}

TEST(SwarmOptionsValidate, C1) {
  SwarmOptions options;
  options.c1 = kInf;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.c1 = inf: must be in [0, 10]"));
  options.c1 = -1e300;  // was accepted (issue 12)
  EXPECT_THAT(Error(options), HasSubstr("optimizer.c1 = -1e+300: must be in [0, 10]"));
  options.c1 = 0.0;  // no self term: allowed
  EXPECT_TRUE(options.Validate(kBox, kNames).ok());
}

TEST(SwarmOptionsValidate, C2) {
  SwarmOptions options;
  options.c2 = -kInf;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.c2 = -inf: must be in [0, 10]"));
  options.c2 = 10.5;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.c2 = 10.5: must be in [0, 10]"));
}

TEST(SwarmOptionsValidate, MaxIterations) {
  SwarmOptions options;
  options.max_iterations = 0;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.max_iterations = 0: must be in [1, 10000000]"));
  options.max_iterations = 10000001;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.max_iterations = 10000001: must be in"));
}

TEST(SwarmOptionsValidate, FunctionTolerance) {
  SwarmOptions options;
  options.function_tolerance = -1e-6;
  EXPECT_THAT(Error(options),
              HasSubstr("optimizer.function_tolerance = -1e-06: must be finite and >= 0"));
  options.function_tolerance = kNaN;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.function_tolerance = nan"));
}

TEST(SwarmOptionsValidate, MaxStallIterations) {
  SwarmOptions options;
  options.max_stall_iterations = 0;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.max_stall_iterations = 0: must be >= 1"));
}

TEST(SwarmOptionsValidate, MaxWallTime) {
  SwarmOptions options;
  options.max_wall_time_s = -1.0;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.max_wall_time_s = -1: must be finite and >= 0"));
}

TEST(SwarmOptionsValidate, TargetCost) {
  SwarmOptions options;
  options.target_cost = kNaN;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.target_cost = nan: must be finite"));
}

TEST(SwarmOptionsValidate, InitialPointDimension) {
  SwarmOptions options;
  options.initial_points = {{0.0, 0.0}, {1.0, 0.0, 0.0}};
  EXPECT_THAT(Error(options), HasSubstr("optimizer.initial_point[1]: has 3 values: must have one "
                                        "per search parameter (2)"));
}

TEST(SwarmOptionsValidate, InitialPointOutsideBounds) {
  SwarmOptions options;
  options.initial_points = {{0.5, 1.5}};
  EXPECT_THAT(Error(options), HasSubstr("optimizer.initial_point[0].value[1] = 1.5: must be inside "
                                        "search[1] (kq2) [-1, 1]"));
  options.initial_points = {{kNaN, 0.0}};
  EXPECT_THAT(Error(options), HasSubstr("optimizer.initial_point[0].value[0] = nan"));
}

TEST(SwarmOptionsValidate, TooManyInitialPoints) {
  SwarmOptions options;
  options.swarm_size = 2;
  options.initial_points = {{0.0, 0.0}, {1.0, 0.0}, {2.0, 0.0}};
  EXPECT_THAT(Error(options), HasSubstr("optimizer.initial_point: 3 points given: must be at most "
                                        "optimizer.swarm_size = 2"));
}

TEST(SwarmOptionsValidate, MinNeighborsFraction) {
  SwarmOptions options;
  options.min_neighbors_fraction = 0.0;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.min_neighbors_fraction = 0: must be in (0, 1]"));
  options.min_neighbors_fraction = 1.5;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.min_neighbors_fraction = 1.5"));
}

TEST(SwarmOptionsValidate, InertiaRangeOrder) {
  SwarmOptions options;
  options.inertia_min = 1.2;
  EXPECT_THAT(Error(options),
              HasSubstr("optimizer.inertia_min = 1.2: must be <= optimizer.inertia_max = 1.1"));
}

TEST(SwarmOptionsValidate, InertiaRangeFinite) {
  SwarmOptions options;
  options.inertia_max = kInf;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.inertia_max = inf: must be in [-10, 10]"));
  options.inertia_max = 1.1;
  options.inertia_min = kNaN;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.inertia_min = nan: must be in [-10, 10]"));
}

TEST(SwarmOptionsValidate, InertiaRangeMixedSigns) {
  SwarmOptions options;
  options.inertia_min = -0.5;
  EXPECT_THAT(Error(options), HasSubstr("optimizer.inertia_min = -0.5: must have the sign of "
                                        "optimizer.inertia_max = 1.1"));
}

}  // namespace
}  // namespace dptune::pso
