#include "report/csv_table.hpp"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dptune::report {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(CsvTableTest, ReadsColumnsAsNumbersAndText) {
  auto t = CsvTable::Parse("iteration,cost,status\r\n1,0.5,ok\n2,1e-3,diverged\n\n", "h.csv");
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->rows(), 2u);
  EXPECT_THAT(t->header(), ElementsAre("iteration", "cost", "status"));
  EXPECT_THAT(*t->Numbers("cost"), ElementsAre(0.5, 1e-3));
  EXPECT_THAT(*t->Strings("status"), ElementsAre("ok", "diverged"));
  const auto status = *t->Numbers("status");
  EXPECT_TRUE(std::isnan(status[0])) << "text is not a number";
  EXPECT_FALSE(t->Numbers("nope").ok());
  EXPECT_THAT(t->Numbers("nope").status().message(), HasSubstr("h.csv: no column 'nope'"));
}

TEST(CsvTableTest, RoundTripsSeventeenDigits) {
  auto t = CsvTable::Parse("x\n0.024006383999999999\n1003.2849468893545\n", "x.csv");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ((*t->Numbers("x"))[0], 0.024006383999999999);
  EXPECT_EQ((*t->Numbers("x"))[1], 1003.2849468893545);
}

TEST(CsvTableTest, RejectsRaggedRowsNamingTheLine) {
  auto t = CsvTable::Parse("a,b\n1,2\n3\n", "r.csv");
  ASSERT_FALSE(t.ok());
  EXPECT_THAT(t.status().message(), HasSubstr("r.csv:3: 1 fields, the header has 2"));
  EXPECT_FALSE(CsvTable::Parse("", "e.csv").ok());
  EXPECT_EQ(CsvTable::Read("/nonexistent/x.csv").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace dptune::report
