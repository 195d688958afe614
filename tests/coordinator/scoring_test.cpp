// Numbers in the results files (coordinator/scoring.hpp): ExactNumber reads back as the very same
// double (resume refills the cache from evaluations.csv; the bit-for-bit comparisons of runs read
// these files), and is the shortest text that does.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "coordinator/scoring.hpp"

namespace dptune {
namespace {

TEST(ScoringTest, ExactNumberReadsBackBitForBit) {
  std::mt19937_64 rng(7);
  int checked = 0;
  for (int i = 0; i < 200000; ++i) {
    const uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string text = ExactNumber(v);
    const double back = std::strtod(text.c_str(), nullptr);
    ASSERT_EQ(std::memcmp(&back, &v, sizeof v), 0) << text;
    ++checked;
  }
  EXPECT_GT(checked, 190000);
  for (double v : {0.0, -0.0, 1e-300, 5e-324, 1.7976931348623157e308, 1003.284947, 0.1}) {
    const double back = std::strtod(ExactNumber(v).c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&back, &v, sizeof v), 0) << ExactNumber(v);
  }
}

TEST(ScoringTest, ExactNumberIsTheShortestAndNamesTheSpecialValues) {
  EXPECT_EQ(ExactNumber(0.1), "0.1");
  EXPECT_EQ(ExactNumber(10.0), "10");
  EXPECT_EQ(ExactNumber(-0.0), "-0");
  EXPECT_EQ(ExactNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(ExactNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(ExactNumber(std::nan("")), "nan");
  std::string appended = "x=";
  AppendExactNumber(appended, 2.5);
  EXPECT_EQ(appended, "x=2.5");
}

}  // namespace
}  // namespace dptune
