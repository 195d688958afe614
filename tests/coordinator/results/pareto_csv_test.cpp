// pareto.csv (coordinator/results/pareto_csv): the front reads back bit for bit; a file that is
// not this run's front is refused naming the line and the column.

#include "coordinator/results/pareto_csv.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/files.hpp"

namespace dptune::results {
namespace {

using ::testing::HasSubstr;

class ParetoCsvTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("pareto-csv-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "pareto.csv").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void Write(const std::string& text) { std::ofstream(path_) << text; }

  std::filesystem::path dir_;
  std::string path_;
};

TEST_F(ParetoCsvTest, TheFrontReadsBackBitForBit) {
  const ParetoFront front{{"kq1", "kp1"},
                          {"ise", "effort"},
                          {{{0.1 + 0.2, 10.0}, {1003.2849468893545, 1e-310}},
                           {{2.0, 1.0 / 3.0}, {1100.5, 0.0}}}};
  const std::string text = ParetoCsvText(front);
  EXPECT_EQ(text.substr(0, text.find('\n')), "index,kq1,kp1,ise,effort");
  ASSERT_TRUE(WriteFileAtomically(path_, text).ok());
  auto back = ReadParetoCsv(path_, {"ise", "effort"});
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->gain_names, front.gain_names);
  ASSERT_EQ(back->members.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back->members[i].gains, front.members[i].gains) << i;
    EXPECT_EQ(back->members[i].objectives, front.members[i].objectives) << i;
  }
  EXPECT_EQ(ParetoCsvText(*back), text);
}

TEST_F(ParetoCsvTest, RefusesAFileThatIsNotTheRunsFront) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"index,kq1,ise,effort\n0,1,2\n", ":2: 3 fields, the header has 4"},
      {"index,kq1,ise,effort\n0,1,2,x\n", ":2: effort = 'x': not a number"},
      {"index,kq1,ise,iae\n0,1,2,3\n", ":1: its objective columns are not best.json's objectives"},
      {"kq1,ise,effort\n", ":1: not the header of a front of 2 objectives"},
      {"index,ise\n", ":1: not the header of a front of 2 objectives"},
  };
  for (const auto& [text, message] : cases) {
    Write(text);
    auto r = ReadParetoCsv(path_, {"ise", "effort"});
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_THAT(r.status().message(), HasSubstr(path_ + message)) << text;
  }
  std::filesystem::remove(path_);
  EXPECT_THAT(ReadParetoCsv(path_, {"ise", "effort"}).status().message(),
              HasSubstr(path_ + ": cannot read"));
}

}  // namespace
}  // namespace dptune::results
