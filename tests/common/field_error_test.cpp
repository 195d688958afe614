// The one form of a refusal: "<field> = <value>: <rule>", exit code 2 (InvalidArgument).
#include "common/field_error.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

#include <gtest/gtest.h>

namespace dptune {
namespace {

TEST(FieldErrorTest, NumbersAreTheShortestTextThatReadsBack) {
  EXPECT_EQ(ExactNumber(5.0), "5");
  EXPECT_EQ(ExactNumber(0.729), "0.729");
  EXPECT_EQ(ExactNumber(-1e-6), "-1e-06");
  EXPECT_EQ(ExactNumber(0.1), "0.1");  // %.17g gave 0.10000000000000001
  EXPECT_EQ(ExactNumber(1e300), "1e+300");
  EXPECT_EQ(ExactNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(ExactNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(ExactNumber(std::nan("")), "nan");
  for (double v : {0.1, 1.0 / 3.0, 6.02214076e23, 5e-324}) {
    EXPECT_EQ(std::strtod(ExactNumber(v).c_str(), nullptr), v) << ExactNumber(v);
  }
}

TEST(FieldErrorTest, EveryMessageHasOneForm) {
  const Status s = FieldError("search[1] (kq2).lower", 5.0, "must be < upper = 3");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "search[1] (kq2).lower = 5: must be < upper = 3");
  EXPECT_EQ(FieldError("--name", "'a b'", "must not hold spaces").message(),
            "--name = 'a b': must not hold spaces");
}

TEST(FieldErrorTest, RangeChecksPassInsideAndNameTheRangeOutside) {
  EXPECT_TRUE(CheckFieldInRange("--threads", 1, 1, 1024).ok());
  EXPECT_TRUE(CheckFieldInRange("--threads", 1024, 1, 1024).ok());
  EXPECT_EQ(CheckFieldInRange("--threads", 0, 1, 1024).message(),
            "--threads = 0: must be in [1, 1024]");
  EXPECT_EQ(CheckFieldInRange("--slots", -1, 0, 65536, " (0: automatic)").message(),
            "--slots = -1: must be in [0, 65536] (0: automatic)");
  EXPECT_TRUE(CheckFieldAtLeast("--max-attempts", 1, 1).ok());
  EXPECT_EQ(CheckFieldAtLeast("--max-attempts", 0, 1).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(CheckFieldAtLeast("--max-attempts", 0, 1).message(), "--max-attempts = 0: must be >= 1");
}

}  // namespace
}  // namespace dptune
