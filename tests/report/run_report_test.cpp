// report.html as `run`, `simulate` and `report` write it: the numbers are the files' numbers, the
// document is well-formed and self-contained, missing files are reported in place.
#include "report/run_report.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/report/report_reader.hpp"

namespace dptune::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

json ReadJsonFile(const std::string& path) { return json::parse(ReadText(path)); }

/// One tuning run of the paper's config (a fraction of a second), shared by the tests here.
class RunReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(FreshDir("report-run"));
    const CliResult r = RunDptune("run --in-process --threads 2 -q -o " + *dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "") << "--quiet prints nothing";
    // --quiet prints nothing but warnings and errors: here the one warning that the paper's
    // gains end on the upper bounds of the box.
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("[warning] run"));
    EXPECT_THAT(r.err, HasSubstr("3 gain(s) ended on a bound of the search box: kq1 (upper), kq2 "
                                 "(upper), kq3 (upper)"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string* dir_;
};
std::string* RunReportTest::dir_ = nullptr;

TEST_F(RunReportTest, RunWritesTheReport) {
  ASSERT_TRUE(fs::exists(*dir_ + "/report.html"));
  EXPECT_GT(fs::file_size(*dir_ + "/report.html"), 10'000u);
}

// Gains on the bounds of the box are said up front (issue 13, item 7), and only then.
TEST_F(RunReportTest, GainsOnTheBoundsAreWarnedOf) {
  const ParsedReport r = ReadReport(*dir_ + "/report.html");
  ASSERT_TRUE(r.xml.root) << r.xml.error;
  const XmlNode* warning = r.xml.root->FindId("at-bounds");
  ASSERT_NE(warning, nullptr);
  EXPECT_THAT(warning->InnerText(), HasSubstr("kq1 (upper), kq2 (upper), kq3 (upper)"));
  EXPECT_THAT(warning->InnerText(), HasSubstr("widen"));

  const std::string dir = FreshDir("report-no-bounds");
  for (const char* f : {"best.json", "history.csv", "config.textproto", "evaluations.csv"}) {
    fs::copy_file(*dir_ + "/" + f, dir + "/" + f);
  }
  json best = ReadJsonFile(dir + "/best.json");
  best["at_bounds"] = json::object();
  std::ofstream(dir + "/best.json") << best.dump(2);
  ASSERT_EQ(RunDptune("report " + dir).exit_code, 0);
  const ParsedReport inside = ReadReport(dir + "/report.html");
  ASSERT_TRUE(inside.xml.root) << inside.xml.error;
  EXPECT_EQ(inside.xml.root->FindId("at-bounds"), nullptr);
  fs::remove_all(dir);
}

TEST_F(RunReportTest, IsWellFormedXhtml) {
  const ParsedReport r = ReadReport(*dir_ + "/report.html");
  ASSERT_TRUE(r.xml.root) << r.xml.error;
  EXPECT_EQ(r.xml.root->name, "html");
  EXPECT_EQ(r.xml.root->Attr("xmlns"), "http://www.w3.org/1999/xhtml");
  EXPECT_THAT(r.html.substr(0, 15), HasSubstr("<!DOCTYPE html>"));
}

TEST_F(RunReportTest, XmllintAgrees) {
  ASSERT_TRUE(fs::exists("/usr/bin/xmllint"))
      << "xmllint (Debian libxml2-utils) is missing: run scripts/bootstrap";
  const std::string cmd = "/usr/bin/xmllint --noout " + *dir_ + "/report.html 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[256];
  while (fgets(buf, sizeof buf, p) != nullptr) out += buf;
  EXPECT_EQ(pclose(p), 0) << out;
  EXPECT_EQ(out, "");
}

TEST_F(RunReportTest, IsSelfContained) {
  const ParsedReport r = ReadReport(*dir_ + "/report.html");
  ASSERT_TRUE(r.xml.root);
  for (const XmlNode* n : r.xml.root->FindAll("")) {
    for (const char* attr : {"src", "href", "xlink:href"}) {
      const std::string v = n->Attr(attr);
      EXPECT_TRUE(v.empty() || v.rfind("data:", 0) == 0 || v.rfind("#", 0) == 0)
          << "<" << n->name << " " << attr << "=\"" << v << "\"> loads something";
    }
    if (n->name == "script") {
      EXPECT_EQ(n->Attr("type"), "application/json") << "a script that runs";
    }
    EXPECT_NE(n->name, "img");
    EXPECT_NE(n->name, "iframe");
  }
  EXPECT_THAT(r.html, Not(HasSubstr("@import")));
  EXPECT_THAT(r.html, Not(HasSubstr("url(http")));
}

TEST_F(RunReportTest, EmbeddedDataIsTheFiles) {
  const ParsedReport r = ReadReport(*dir_ + "/report.html");
  EXPECT_EQ(r.data.at("kind"), "run");
  EXPECT_EQ(r.data.at("best"), ReadJsonFile(*dir_ + "/best.json"));
  const json metrics = ReadJsonFile(*dir_ + "/metrics.json");
  EXPECT_EQ(r.data.at("metrics"), metrics);
  EXPECT_EQ(r.data.at("episodes").at("baseline"), metrics.at("baseline"));
  EXPECT_EQ(r.data.at("episodes").at("best"), metrics.at("best"));
  const Csv history = ReadCsv(*dir_ + "/history.csv");
  ASSERT_FALSE(history.rows.empty());
  for (size_t c = 0; c < history.header.size(); ++c) {
    const auto column = r.data.at("history").at(history.header[c]).get<std::vector<double>>();
    ASSERT_EQ(column.size(), history.rows.size()) << history.header[c];
    for (size_t i = 0; i < column.size(); ++i) {
      EXPECT_EQ(column[i], history.rows[i][c]) << history.header[c] << " row " << i;
    }
  }
  EXPECT_TRUE(r.data.at("missing").empty()) << r.data.at("missing").dump();
}

TEST_F(RunReportTest, ChartsDrawTheCsvValues) {
  const ParsedReport r = ReadReport(*dir_ + "/report.html");
  for (const char* id : {"chart-cost-linear", "chart-cost-log", "chart-q1", "chart-q2", "chart-q3",
                         "chart-path", "chart-tau1", "chart-tau2", "chart-tau3"}) {
    EXPECT_NE(r.xml.root->FindId(id), nullptr) << id;
  }
  ExpectChartsMatchFiles(r, *dir_);
}

TEST_F(RunReportTest, TablesShowTheJsonValues) {
  const ParsedReport r = ReadReport(*dir_ + "/report.html");
  ExpectTablesMatchData(r);
  // Spot checks against the files themselves, not only the embedded copy.
  const json metrics = ReadJsonFile(*dir_ + "/metrics.json");
  const XmlNode* table = r.xml.root->FindId("step-metrics");
  ASSERT_NE(table, nullptr);
  int rise_cells = 0;
  for (const XmlNode* td : table->FindAll("td")) {
    if (td->Attr("data-key") == "/episodes/best/axes/q1/rise_time_s") {
      EXPECT_NEAR(std::stod(td->InnerText()),
                  metrics["best"]["axes"]["q1"]["rise_time_s"].get<double>(), 0.005);
      ++rise_cells;
    }
  }
  EXPECT_EQ(rise_cells, 1);
  const json best = ReadJsonFile(*dir_ + "/best.json");
  const XmlNode* evaluations = r.xml.root->FindId("card-evaluations");
  ASSERT_NE(evaluations, nullptr);
  EXPECT_THAT(evaluations->InnerText(),
              HasSubstr(std::to_string(best["evaluations"].get<int64_t>())));
  EXPECT_THAT(evaluations->InnerText(),
              HasSubstr(std::to_string(best["cache_hits"].get<int64_t>()) + " from the cache"));
  const XmlNode* config = r.xml.root->FindId("config-text");
  ASSERT_NE(config, nullptr);
  EXPECT_EQ(config->InnerText(), ReadText(*dir_ + "/config.textproto"));
  // The mean drawn is history.csv's: over the candidates that ran to the end, and it says so
  // (a pruned candidate's cost is a lower bound; issue 14).
  EXPECT_THAT(ReadText(*dir_ + "/report.html"),
              HasSubstr("mean cost of the candidates that ran to the end"));
}

TEST_F(RunReportTest, MissingFilesAreReportedInPlace) {
  // An interrupted run: no metrics.json, no trajectories, best.json "interrupted".
  const std::string dir = FreshDir("report-interrupted");
  for (const char* f : {"best.json", "history.csv", "config.textproto", "evaluations.csv"}) {
    fs::copy_file(*dir_ + "/" + f, dir + "/" + f);
  }
  json best = ReadJsonFile(dir + "/best.json");
  best["state"] = "interrupted";
  std::ofstream(dir + "/best.json") << best.dump(2);
  const CliResult rep = RunDptune("report " + dir);
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const ParsedReport r = ReadReport(dir + "/report.html");
  ASSERT_TRUE(r.xml.root) << r.xml.error;
  int missing = 0;
  for (const XmlNode* div : r.xml.root->FindAll("div")) missing += div->HasClass("missing");
  EXPECT_GE(missing, 7) << "q1..q3, path, tau1..3 and the step metrics";
  EXPECT_THAT(VisibleText(*r.xml.root), HasSubstr("trajectory_best.csv is missing"));
  EXPECT_THAT(VisibleText(*r.xml.root), HasSubstr("interrupted"));
  EXPECT_NE(r.xml.root->FindId("chart-cost-log"), nullptr) << "the history is still there";
  EXPECT_EQ(r.xml.root->FindId("chart-q1"), nullptr);
  ExpectChartsMatchFiles(r, dir);

  // Not even a history: still a report.
  fs::remove(dir + "/history.csv");
  fs::remove(dir + "/config.textproto");
  ASSERT_EQ(RunDptune("report " + dir).exit_code, 0);
  const ParsedReport bare = ReadReport(dir + "/report.html");
  ASSERT_TRUE(bare.xml.root) << bare.xml.error;
  EXPECT_THAT(VisibleText(*bare.xml.root), HasSubstr("history.csv is missing"));
  EXPECT_THAT(VisibleText(*bare.xml.root), HasSubstr("config.textproto is missing"));
  fs::remove_all(dir);
}

TEST_F(RunReportTest, ReportCommandWritesWhereAsked) {
  const std::string out = FreshDir("report-out") + "/elsewhere.html";
  const CliResult r = RunDptune("report " + *dir_ + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr(out));
  EXPECT_EQ(ReadText(out), ReadText(*dir_ + "/report.html"));
  fs::remove_all(fs::path(out).parent_path());
}

TEST(ReportCommandTest, RejectsWhatIsNotAResultsDirectory) {
  const std::string empty = FreshDir("report-empty");
  const CliResult r = RunDptune("report " + empty);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("not a dptune results directory"));
  EXPECT_FALSE(fs::exists(empty + "/report.html"));
  const CliResult missing = RunDptune("report " + empty + "/nope");
  EXPECT_EQ(missing.exit_code, 2) << "a directory that does not exist is bad input";
  std::ofstream(empty + "/best.json") << "{ not json";
  const CliResult bad = RunDptune("report " + empty);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("best.json is not valid JSON"));
  fs::remove_all(empty);
}

TEST(LogLevelTest, GlobalOptionWorksAfterTheSubcommand) {
  const std::string dir = FreshDir("report-loglevel");
  const CliResult r = RunDptune("simulate --json --log-level warn");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const CliResult bad = RunDptune("simulate --log-level loud");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("unknown level"));
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// dptune simulate -o DIR

TEST(SimulateReportTest, OneEpisode) {
  const std::string dir = FreshDir("report-simulate");
  const CliResult r = RunDptune("simulate -o " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("report.html"));
  const json metrics = ReadJsonFile(dir + "/metrics.json");
  EXPECT_FALSE(metrics.contains("compare")) << "the plain JSON stays as it was";
  EXPECT_TRUE(metrics.contains("axes"));
  const ParsedReport rep = ReadReport(dir + "/report.html");
  ASSERT_TRUE(rep.xml.root) << rep.xml.error;
  EXPECT_EQ(rep.data.at("kind"), "episode");
  EXPECT_EQ(rep.data.at("metrics"), metrics);
  ExpectChartsMatchFiles(rep, dir);
  ExpectTablesMatchData(rep);
  // One series per time chart.
  const XmlNode* q1 = rep.xml.root->FindId("chart-q1");
  ASSERT_NE(q1, nullptr);
  std::set<std::string> series;
  for (const XmlNode* p : q1->FindAll("polyline")) series.insert(p->Attr("data-series"));
  EXPECT_EQ(series.size(), 1u);
  fs::remove_all(dir);
}

// vessel.units = SI (issue 16): the files hold N and N m, the charts show kN and kN m and say so,
// and every report shows headings in degrees; what is drawn is still the files' values (times
// the factor each series states).
TEST(SimulateReportTest, AnSiVesselIsShownInKilonewtonsAndHeadingsInDegrees) {
  const std::string dir = FreshDir("report-si");
  fs::create_directories(dir);
  const std::string config = dir + "/si.textproto";
  {
    std::ofstream out(config);
    out << ReadText(DPTUNE_SOURCE_DIR "/configs/vessels/supply-vessel-si.textproto")
        << "\nthrusters { max_force: [2e7, 2e7, 1e9] }\n"
           "disturbance { phase { sea_state { code: 4 wave_direction_deg: 90 } } }\n";
  }
  const CliResult r = RunDptune("simulate -o " + dir + "/out -c " + config);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json metrics = ReadJsonFile(dir + "/out/metrics.json");
  EXPECT_EQ(metrics["units"]["system"], "SI");
  EXPECT_EQ(metrics["trajectory_units"]["tau1"], "N");
  EXPECT_EQ(metrics["thrusters"]["max_force"][0].get<double>(), 2e7);
  const ParsedReport rep = ReadReport(dir + "/out/report.html");
  ASSERT_TRUE(rep.xml.root) << rep.xml.error;
  ExpectChartsMatchFiles(rep, dir + "/out");
  ExpectTablesMatchData(rep);
  const json& charts = rep.data.at("charts");
  EXPECT_EQ(charts.at("chart-tau1")["y_label"], "\u03c41 [kN]");
  EXPECT_EQ(charts.at("chart-tau3")["y_label"], "\u03c43 [kN m]");
  EXPECT_EQ(charts.at("chart-tau1")["series"][0]["y_factor"].get<double>(), 1e-3);
  EXPECT_EQ(charts.at("chart-disturbance")["y_label"], "b [kN, kN m]");
  EXPECT_EQ(charts.at("chart-q3")["y_label"], "\u03c8 [deg]");
  EXPECT_NEAR(charts.at("chart-q3")["series"][0]["y"][0].get<double>(), 4.0 * 180.0 / std::numbers::pi, 1e-9);
  const std::string html = ReadText(dir + "/out/report.html");
  EXPECT_THAT(html, HasSubstr("in kN and kN m"));
  EXPECT_THAT(html, HasSubstr("thruster limit"));
  EXPECT_THAT(html, HasSubstr("max heading error [deg]"));
  fs::remove_all(dir);
}

// Constraints (issue 16): the step-metrics table shows each measure against its max and the total
// violation, from metrics.json's "constraints".
TEST(SimulateReportTest, ConstraintsAreShownWithTheirMeasures) {
  const std::string dir = FreshDir("report-constraints");
  fs::create_directories(dir);
  std::ofstream(dir + "/c.textproto") << "scenario { t_final_s: 300 }\n"
                                         "thrusters { max_force: [0.5, 0.5, 0.1] }\n"
                                         "constraint { kind: THRUSTER_USAGE axis: X max: 0.5 }\n"
                                         "constraint { kind: FOOTPRINT max: 0.2 }\n";
  const CliResult r = RunDptune("simulate -o " + dir + "/out -c " + dir + "/c.textproto");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json metrics = ReadJsonFile(dir + "/out/metrics.json");
  ASSERT_EQ(metrics["constraints"]["measures"].size(), 2u);
  const ParsedReport rep = ReadReport(dir + "/out/report.html");
  ASSERT_TRUE(rep.xml.root) << rep.xml.error;
  ExpectTablesMatchData(rep);
  int cells = 0;
  for (const XmlNode* td : rep.xml.root->FindAll("td")) {
    const std::string key = td->Attr("data-key");
    if (key.find("/constraints/") != std::string::npos) ++cells;
  }
  EXPECT_EQ(cells, 3) << "two measures and the total violation";
  const std::string html = ReadText(dir + "/out/report.html");
  EXPECT_THAT(html, HasSubstr("thruster_usage x \u2264 0.5"));
  EXPECT_THAT(html, HasSubstr("footprint \u2264 0.2"));
  // A hand-edited metrics.json with constraints of the wrong shape: the report is still written.
  json edited = metrics;
  edited["constraints"] = {{"measures", {1, {{"kind", 2}, {"max", "x"}}, nullptr}}};
  std::ofstream(dir + "/out/metrics.json") << edited.dump();
  const CliResult again = RunDptune("report " + dir + "/out");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  edited["constraints"] = "none";
  std::ofstream(dir + "/out/metrics.json") << edited.dump();
  EXPECT_EQ(RunDptune("report " + dir + "/out").exit_code, 0);
  fs::remove_all(dir);
}

TEST(SimulateReportTest, CompareTwoGainSets) {
  const std::string dir = FreshDir("report-compare");
  const CliResult r = RunDptune("simulate -o " + dir + " --compare kq1=10,kq2=10,kq3=4.125");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json metrics = ReadJsonFile(dir + "/metrics.json");
  ASSERT_TRUE(metrics.contains("compare"));
  EXPECT_EQ(metrics["compare"]["gains"]["kq3"], 4.125);
  EXPECT_EQ(metrics["gains"]["kq3"], 1.0) << "the first episode keeps the config's gains";
  EXPECT_LT(metrics["compare"]["ise"].get<double>(), metrics["ise"].get<double>());
  ASSERT_TRUE(fs::exists(dir + "/trajectory_compare.csv"));
  const ParsedReport rep = ReadReport(dir + "/report.html");
  ASSERT_TRUE(rep.xml.root) << rep.xml.error;
  EXPECT_EQ(rep.data.at("episodes").at("compare"), metrics.at("compare"));
  ExpectChartsMatchFiles(rep, dir);
  ExpectTablesMatchData(rep);
  const XmlNode* q1 = rep.xml.root->FindId("chart-q1");
  ASSERT_NE(q1, nullptr);
  std::set<std::string> series;
  for (const XmlNode* p : q1->FindAll("polyline")) series.insert(p->Attr("data-series"));
  EXPECT_EQ(series, (std::set<std::string>{"kq1=1 kq2=1 kq3=1", "kq1=10 kq2=10 kq3=4.125"}));

  // The same directory used again without --compare: no stale second episode.
  ASSERT_EQ(RunDptune("simulate -o " + dir).exit_code, 0);
  EXPECT_FALSE(fs::exists(dir + "/trajectory_compare.csv"));
  EXPECT_FALSE(ReadJsonFile(dir + "/metrics.json").contains("compare"));
  fs::remove_all(dir);
}

TEST(SimulateReportTest, OriginalControllerIsLabelledAReconstruction) {
  const std::string dir = FreshDir("report-second-controller");
  const CliResult r = RunDptune("simulate -o " + dir + " --compare-controller original");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json metrics = ReadJsonFile(dir + "/metrics.json");
  EXPECT_EQ(metrics["compare"]["controller"], "original");
  const ParsedReport rep = ReadReport(dir + "/report.html");
  ASSERT_TRUE(rep.xml.root) << rep.xml.error;
  ExpectChartsMatchFiles(rep, dir);
  const std::string text = VisibleText(*rep.xml.root);
  // Every mention of the original controller in the visible text and the chart legends.
  std::string all = text;
  for (const XmlNode* svg : rep.xml.root->FindAll("svg")) all += " " + svg->InnerText();
  size_t count = 0;
  for (size_t at = all.find("original"); at != std::string::npos;
       at = all.find("original", at + 1)) {
    EXPECT_EQ(all.compare(at, 25, "original (reconstruction)"), 0)
        << "...'" << all.substr(at, 40) << "'";
    ++count;
  }
  EXPECT_GE(count, 3u) << "legend, table header, facts";
  EXPECT_THAT(text, HasSubstr("reconstruction of ref. [27]"));
  const CliResult bad = RunDptune("simulate --compare kq1=-1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--compare"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dptune::testing

namespace dptune::testing {
namespace {

// A multi-objective run's report draws its front from pareto.csv, point for point.
TEST(ParetoReportTest, FrontChartDrawsParetoCsv) {
  const std::string dir = FreshDir("report-pareto");
  std::ofstream(dir + "/mo.textproto") << R"(
scenario { t_final_s: 600 }
cost { objectives: [ISE, EFFORT] }
search { name: "kq1" lower: 0.01 upper: 10 }
search { name: "kq2" lower: 0.01 upper: 10 }
optimizer { swarm_size: 12 max_iterations: 10 seed: 3 archive_size: 20 }
)";
  const CliResult r = RunDptune("run --in-process -q -c " + dir + "/mo.textproto -o " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ParsedReport report = ReadReport(dir + "/out/report.html");
  ASSERT_NE(report.xml.root->FindId("chart-pareto"), nullptr);
  ExpectChartsMatchFiles(report, dir + "/out");
  EXPECT_TRUE(report.data.at("missing").empty()) << report.data.at("missing").dump();
  fs::remove_all(dir);
}

// Issue 13, item 5: a run over several cases compares like with like. The baseline is scored as
// the best is (every case, the run's aggregation), the card compares the two aggregates, a table
// gives each case's pair, each further case's positions are drawn from its own trajectory files,
// and best.json carries the best's cost per case.
TEST(CasesReportTest, TheBaselineIsScoredLikeTheBestOverEveryCase) {
  const std::string dir = FreshDir("report-cases");
  std::ofstream(dir + "/cases.textproto") << R"(
scenario { t_final_s: 300 }
search { name: "kq1" lower: 0.01 upper: 10 }
search { name: "kq2" lower: 0.01 upper: 10 }
cases { name: "start" }
cases {
  name: "offset"
  scenario { initial_q: [5, -5, 1] }
  disturbance {
    phase { start_time_s: 0 }
    phase { start_time_s: 200 constant: [0.01, 0, 0] }
  }
}
cost { aggregation: MAX }
optimizer { swarm_size: 8 max_iterations: 4 seed: 3 }
)";
  const CliResult r =
      RunDptune("run --in-process -q -c " + dir + "/cases.textproto -o " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json metrics = ReadJsonFile(dir + "/out/metrics.json");
  const json best = ReadJsonFile(dir + "/out/best.json");
  ASSERT_EQ(metrics["cases"].size(), 2u);
  const double base0 = metrics["cases"][0]["baseline"]["cost"].get<double>();
  const double base1 = metrics["cases"][1]["baseline"]["cost"].get<double>();
  EXPECT_EQ(metrics["aggregate"]["baseline"].get<double>(), std::max(base0, base1));
  EXPECT_EQ(metrics["aggregate"]["best"], best["cost"]);
  EXPECT_EQ(metrics["aggregate"]["aggregation"], "max");
  ASSERT_EQ(best["cases"].size(), 2u);
  EXPECT_EQ(best["cases"][1]["name"], "offset");
  EXPECT_EQ(best["cases"][1]["cost"], metrics["cases"][1]["best"]["cost"]);
  // The first case stays where single-case readers look for it.
  EXPECT_EQ(metrics["baseline"]["ise"], metrics["cases"][0]["baseline"]["ise"]);

  const ParsedReport report = ReadReport(dir + "/out/report.html");
  ExpectChartsMatchFiles(report, dir + "/out");
  ExpectTablesMatchData(report);
  EXPECT_TRUE(report.data.at("missing").empty()) << report.data.at("missing").dump();
  const XmlNode* table = report.xml.root->FindId("cases");
  ASSERT_NE(table, nullptr);
  EXPECT_EQ(table->FindAll("tr").size(), 4u) << "header, two cases, the aggregate";
  // Each case's charts mark its own disturbance's phase change (at 200 s), not the first case's.
  auto phase_lines = [&](const char* id) {
    const XmlNode* chart = report.xml.root->FindId(id);
    EXPECT_NE(chart, nullptr) << id;
    int lines = 0;
    if (chart == nullptr) return lines;
    for (const XmlNode* line : chart->FindAll("line")) lines += line->Attr("class") == "vertical";
    return lines;
  };
  for (const char* id : {"chart-case1-q1", "chart-case1-q2", "chart-case1-q3"}) {
    EXPECT_EQ(phase_lines(id), 1) << id;
  }
  EXPECT_EQ(phase_lines("chart-q1"), 0) << "the first case has no phase change";
  const XmlNode* card = report.xml.root->FindId("card-cost");
  ASSERT_NE(card, nullptr);
  EXPECT_THAT(card->InnerText(), HasSubstr("best max ISE of 2 cases"));
  char baseline[64];
  std::snprintf(baseline, sizeof baseline, "vs baseline %.6g", std::max(base0, base1));
  EXPECT_THAT(card->InnerText(), HasSubstr(baseline));
  fs::remove_all(dir);
}

// Issue 13, item 9: the window shows every disturbance phase change (marked), b(t) is drawn, and
// so are the thruster limits with what the controller commanded (its own trajectory columns).
TEST(SimulateReportTest, PhasesTheDisturbanceAndThrusterLimitsAreDrawn) {
  const std::string dir = FreshDir("report-phases");
  const CliResult r = RunDptune("simulate -o " + dir + "/s53 -c " DPTUNE_SOURCE_DIR
                                "/configs/section53-scenario2.textproto");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ParsedReport s53 = ReadReport(dir + "/s53/report.html");
  ExpectChartsMatchFiles(s53, dir + "/s53");
  for (const char* id : {"chart-q1", "chart-q2", "chart-q3", "chart-tau1"}) {
    const json& chart = s53.data.at("charts").at(id);
    EXPECT_GT(chart["series"][0]["x"].back().get<double>(), 1200.0)
        << id << ": the sea state changes at 1200 s";
  }
  const std::string html = ReadText(dir + "/s53/report.html");
  EXPECT_THAT(html, HasSubstr(">phase 2</text>"));
  const json& b = s53.data.at("charts").at("chart-disturbance");
  ASSERT_EQ(b["series"].size(), 3u);
  EXPECT_EQ(b["series"][1]["columns"], "t,b2");

  const CliResult limited = RunDptune("simulate -o " + dir + "/sea4 --case sea4 -c "
                                      DPTUNE_SOURCE_DIR "/configs/sea-states.textproto");
  ASSERT_EQ(limited.exit_code, 0) << limited.err;
  const ParsedReport sea4 = ReadReport(dir + "/sea4/report.html");
  ExpectChartsMatchFiles(sea4, dir + "/sea4");
  for (const char* id : {"chart-tau1", "chart-tau2", "chart-tau3"}) {
    const json& series = sea4.data.at("charts").at(id)["series"];
    ASSERT_EQ(series.size(), 2u) << id;
    EXPECT_THAT(series[1]["columns"].get<std::string>(), HasSubstr("tau_cmd")) << id;
  }
  EXPECT_THAT(ReadText(dir + "/sea4/report.html"), HasSubstr("thruster limit"));
  fs::remove_all(dir);
}

// A run with islands draws each island's best from its history.csv column, point for point.
TEST(IslandsReportTest, EachIslandsConvergenceIsDrawn) {
  const std::string dir = FreshDir("report-islands");
  std::ofstream(dir + "/isl.textproto") << R"(
scenario { t_final_s: 600 }
search { name: "kq1" lower: 0.01 upper: 10 }
search { name: "kq2" lower: 0.01 upper: 10 }
optimizer { swarm_size: 8 max_iterations: 8 seed: 3 islands: 3 migration_interval: 2 }
)";
  const CliResult r = RunDptune("run --in-process -q -c " + dir + "/isl.textproto -o " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = ReadText(dir + "/out/report.html");
  for (int j = 0; j < 3; ++j) {
    const std::string col = "island" + std::to_string(j) + "_best_cost";
    EXPECT_THAT(html, HasSubstr("data-columns=\"iteration," + col + "\"")) << col;
  }
  EXPECT_THAT(html, HasSubstr("means of their candidates that ran to the end"));
  const ParsedReport report = ReadReport(dir + "/out/report.html");
  ExpectChartsMatchFiles(report, dir + "/out");
  EXPECT_TRUE(report.data.at("missing").empty()) << report.data.at("missing").dump();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dptune::testing
