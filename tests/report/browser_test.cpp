// A headless Chromium loads report.html as a reader would: no console errors, every chart has
// drawn series, and the screenshot shows them (CTest label "browser").
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/cli_runner.hpp"
#include "tests/report/png_image.hpp"
#include "tests/report/report_reader.hpp"
#include "tests/support/skip.hpp"

namespace dptune::testing {
namespace {

namespace fs = std::filesystem;

constexpr const char* kChromium = "/usr/bin/chromium";

struct BrowserResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs headless Chromium on `file` with `mode` (--dump-dom or --screenshot=...), logging the
/// page's console to stderr.
BrowserResult RunChromium(const std::string& file, const std::string& mode,
                          const std::string& work) {
  const std::string profile = work + "/profile";
  fs::create_directories(profile);
  const std::string out = work + "/out", err = work + "/err";
  const std::string cmd =
      std::string("timeout 120 ") + kChromium +
      " --headless --no-sandbox --disable-gpu --disable-background-networking"
      " --disable-component-update --disable-sync --no-first-run --hide-scrollbars"
      " --user-data-dir=" + profile + " --window-size=1280,2400 --enable-logging=stderr --v=0 " +
      mode + " file://" + file + " >" + out + " 2>" + err;
  BrowserResult r;
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

/// The page's console messages as Chromium logs them ("...:CONSOLE:12] "message", source: ...").
std::vector<std::string> ConsoleMessages(const std::string& log) {
  std::vector<std::string> lines;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find(":CONSOLE") != std::string::npos) lines.push_back(line);
  }
  return lines;
}

/// Drawn series per chart in a serialised DOM: svg id -> polylines and circles of class series.
std::map<std::string, int> SeriesPerChart(const std::string& dom) {
  std::map<std::string, int> out;
  static const std::regex kSvg(R"(<svg[^>]*class="chart"[^>]*>)");
  static const std::regex kId(R"(id="([^"]+)\")");
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), kSvg); it != std::sregex_iterator();
       ++it) {
    const std::string open = it->str();
    std::smatch id;
    if (!std::regex_search(open, id, kId)) continue;
    const size_t start = static_cast<size_t>(it->position());
    const size_t end = dom.find("</svg>", start);
    const std::string body = dom.substr(start, end - start);
    int drawn = 0;
    for (size_t at = body.find("<polyline class=\"series\""); at != std::string::npos;
         at = body.find("<polyline class=\"series\"", at + 1)) {
      if (body.find("points=\"", at) < body.find("/>", at) ||
          body.find("points=\"", at) < body.find(">", at)) {
        ++drawn;
      }
    }
    out[id[1]] = drawn;
  }
  return out;
}

struct ScreenshotStats {
  int width = 0, height = 0;
  size_t colours = 0;   ///< distinct colours
  double ink = 0;       ///< fraction of dark pixels (text, axes)
  size_t blue = 0;      ///< pixels close to the palette's blue (best / first series)
  size_t orange = 0;    ///< ... and its orange (baseline / mean cost)
};

ScreenshotStats Measure(const std::string& png) {
  std::string error;
  const Image img = DecodePng(ReadText(png), error);
  EXPECT_EQ(error, "");
  ScreenshotStats s;
  s.width = img.width;
  s.height = img.height;
  std::map<uint32_t, size_t> counts;
  size_t dark = 0;
  auto near = [](uint32_t c, int r, int g, int b) {
    return std::abs(static_cast<int>(c >> 16) - r) < 40 &&
           std::abs(static_cast<int>((c >> 8) & 0xFF) - g) < 40 &&
           std::abs(static_cast<int>(c & 0xFF) - b) < 40;
  };
  for (uint32_t c : img.rgb) {
    ++counts[c];
    const int lum = (299 * static_cast<int>(c >> 16) + 587 * static_cast<int>((c >> 8) & 0xFF) +
                     114 * static_cast<int>(c & 0xFF)) / 1000;
    dark += lum < 120;
    s.blue += near(c, 0x00, 0x72, 0xb2);
    s.orange += near(c, 0xe6, 0x9f, 0x00);
  }
  s.colours = counts.size();
  s.ink = img.rgb.empty() ? 0.0 : static_cast<double>(dark) / img.rgb.size();
  return s;
}

class BrowserTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kChromium)) {
      DPTUNE_SKIP_FOR_MISSING_TOOL(kChromium << " is missing: install Debian's chromium "
                                                "(scripts/bootstrap) to run the browser test");
    }
    work_ = FreshDir("browser");
  }
  void TearDown() override {
    if (!work_.empty()) fs::remove_all(work_);
  }
  std::string work_;
};

TEST_F(BrowserTest, DetectsConsoleErrorsAndBlankPages) {
  // The checks below must be able to fail: a page with a script error, and an empty page.
  const std::string bad = work_ + "/bad.html";
  std::ofstream(bad) << "<!DOCTYPE html><html><body><p>x</p><script>console.error('boom');"
                        "missingFunction();</script></body></html>";
  const BrowserResult r = RunChromium(bad, "--dump-dom", work_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ConsoleMessages(r.err).size(), 2u) << r.err;
  const std::string blank = work_ + "/blank.html";
  std::ofstream(blank) << "<!DOCTYPE html><html><body style=\"background:#f4f6f8\"></body></html>";
  ASSERT_EQ(RunChromium(blank, "--screenshot=" + work_ + "/blank.png", work_).exit_code, 0);
  const ScreenshotStats s = Measure(work_ + "/blank.png");
  EXPECT_LT(s.colours, 5u);
  EXPECT_LT(s.ink, 1e-4);
}

TEST_F(BrowserTest, RunReportLoadsDrawsAndIsNotBlank) {
  const std::string dir = work_ + "/run";
  const CliResult run = RunDptune("run --in-process --threads 2 -q -o " + dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string file = dir + "/report.html";

  const BrowserResult dom = RunChromium(file, "--dump-dom", work_);
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  EXPECT_THAT(ConsoleMessages(dom.err), ::testing::IsEmpty()) << dom.err;
  const std::map<std::string, int> series = SeriesPerChart(dom.out);
  const std::vector<std::string> expected = {"chart-cost-linear", "chart-cost-log", "chart-q1",
                                             "chart-q2", "chart-q3", "chart-path", "chart-tau1",
                                             "chart-tau2", "chart-tau3"};
  EXPECT_EQ(series.size(), expected.size());
  for (const std::string& id : expected) {
    ASSERT_TRUE(series.count(id)) << id << " is not in the loaded page";
    EXPECT_GE(series.at(id), 2) << id << ": two series drawn (baseline and best, or best and mean)";
  }

  const std::string png = work_ + "/report.png";
  const BrowserResult shot = RunChromium(file, "--screenshot=" + png, work_);
  ASSERT_EQ(shot.exit_code, 0) << shot.err;
  EXPECT_THAT(ConsoleMessages(shot.err), ::testing::IsEmpty()) << shot.err;
  const ScreenshotStats s = Measure(png);
  EXPECT_EQ(s.width, 1280);
  EXPECT_EQ(s.height, 2400);
  EXPECT_GT(s.colours, 500u) << "text, lines and anti-aliasing give many colours";
  EXPECT_GT(s.ink, 0.002) << "text and axes";
  EXPECT_GT(s.blue, 2000u) << "the best gains' curves";
  EXPECT_GT(s.orange, 1200u) << "the baseline's curves (its legend swatches alone are ~300 px)";
  std::printf("screenshot %dx%d: %zu colours, %.2f %% dark, %zu blue, %zu orange pixels\n",
              s.width, s.height, s.colours, 100 * s.ink, s.blue, s.orange);
  if (const char* keep = std::getenv("DPTUNE_KEEP_SCREENSHOT")) fs::copy_file(png, keep,
      fs::copy_options::overwrite_existing);
}

// Issue 13, item 5: the report of a run over cases loads, and draws each further case's positions
// with both gain sets.
TEST_F(BrowserTest, ACasesReportLoadsAndDrawsEachCase) {
  const std::string config = work_ + "/cases.textproto";
  std::ofstream(config) << R"(
scenario { t_final_s: 300 }
search { name: "kq1" lower: 0.01 upper: 10 }
cases { name: "start" }
cases { name: "offset" scenario { initial_q: [5, -5, 1] } }
optimizer { swarm_size: 6 max_iterations: 3 }
)";
  const std::string dir = work_ + "/run";
  const CliResult run = RunDptune("run --in-process -q -c " + config + " -o " + dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const BrowserResult dom = RunChromium(dir + "/report.html", "--dump-dom", work_);
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  EXPECT_THAT(ConsoleMessages(dom.err), ::testing::IsEmpty()) << dom.err;
  const std::map<std::string, int> series = SeriesPerChart(dom.out);
  for (const char* id : {"chart-case1-q1", "chart-case1-q2", "chart-case1-q3", "chart-q1"}) {
    ASSERT_TRUE(series.count(id)) << id << " is not in the loaded page";
    EXPECT_EQ(series.at(id), 2) << id << ": baseline and best";
  }
  EXPECT_THAT(dom.out, ::testing::HasSubstr("id=\"cases\""));

  // Issue 13, item 9: a scenario whose sea state changes draws b(t) with its phase change.
  const std::string s53 = work_ + "/s53";
  const CliResult simulate = RunDptune("simulate -o " + s53 + " -c " DPTUNE_SOURCE_DIR
                                       "/configs/section53-scenario2.textproto");
  ASSERT_EQ(simulate.exit_code, 0) << simulate.err;
  const BrowserResult loaded = RunChromium(s53 + "/report.html", "--dump-dom", work_);
  ASSERT_EQ(loaded.exit_code, 0) << loaded.err;
  EXPECT_THAT(ConsoleMessages(loaded.err), ::testing::IsEmpty()) << loaded.err;
  const std::map<std::string, int> drawn = SeriesPerChart(loaded.out);
  ASSERT_TRUE(drawn.count("chart-disturbance")) << "b(t) is not in the loaded page";
  EXPECT_EQ(drawn.at("chart-disturbance"), 3);
  EXPECT_THAT(loaded.out, ::testing::HasSubstr("phase 2"));
}

}  // namespace
}  // namespace dptune::testing
