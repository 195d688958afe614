#include "report/svg_chart.hpp"

#include <cmath>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/report/xml_dom.hpp"

namespace dptune::report {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(NiceTicksTest, LinearTicksAreRoundAndCoverTheData) {
  const Ticks t = NiceLinearTicks(0.0, 1500.0);
  EXPECT_EQ(t.lo, 0.0);
  EXPECT_EQ(t.hi, 1500.0);
  EXPECT_THAT(t.major, ElementsAre(0, 250, 500, 750, 1000, 1250, 1500));
  const Ticks q = NiceLinearTicks(-10.4, 3.7);
  EXPECT_LE(q.lo, -10.4);
  EXPECT_GE(q.hi, 3.7);
  EXPECT_GE(q.major.size(), 4u);
  EXPECT_LE(q.major.size(), 8u);
  EXPECT_THAT(q.major, ::testing::Contains(0.0)) << "zero is a tick when the range spans it";
  const Ticks flat = NiceLinearTicks(2.0, 2.0);
  EXPECT_LT(flat.lo, 2.0);
  EXPECT_GT(flat.hi, 2.0);
}

TEST(NiceTicksTest, LogTicksAtDecadesWithTwoAndFiveForShortRanges) {
  const Ticks t = NiceLogTicks(1003.0, 3344.0);
  EXPECT_EQ(t.lo, 1000.0);
  EXPECT_EQ(t.hi, 10000.0);
  EXPECT_THAT(t.major, ElementsAre(1000, 2000, 5000, 10000));
  const Ticks wide = NiceLogTicks(0.5, 2e6);
  EXPECT_THAT(wide.major, ElementsAre(0.1, 1, 10, 100, 1e3, 1e4, 1e5, 1e6, 1e7));
  EXPECT_FALSE(wide.minor.empty());
}

TEST(NiceTicksTest, LabelsUseTheDecimalsTheStepNeeds) {
  EXPECT_EQ(FormatTick(2.5, 2.5), "2.5");
  EXPECT_EQ(FormatTick(-10.0, 2.5), "-10.0");
  EXPECT_EQ(FormatTick(500.0, 250.0), "500");
  EXPECT_EQ(FormatTick(0.25, 0.25), "0.25");
  EXPECT_EQ(FormatTick(-0.0, 0.5), "0.0") << "never -0";
  EXPECT_EQ(FormatTick(-1e-17, 0.5), "0.0");
}

TEST(ThinningTest, MinMaxKeepsEndsAndExtremesAndOnlyInputRows) {
  std::vector<double> x, y;
  for (int i = 0; i < 15001; ++i) {
    x.push_back(0.1 * i);
    y.push_back(std::sin(0.01 * i) * std::exp(-0.0003 * i));
  }
  y[7777] = 5.0;  // a one-sample spike must survive
  const std::vector<size_t> keep = ThinIndices(x, y, Thinning::kMinMax, 500, 0, 0);
  EXPECT_LE(keep.size(), 1002u);
  EXPECT_EQ(keep.front(), 0u);
  EXPECT_EQ(keep.back(), 15000u);
  EXPECT_TRUE(std::is_sorted(keep.begin(), keep.end()));
  EXPECT_THAT(keep, ::testing::Contains(7777u));
  const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
  EXPECT_THAT(keep, ::testing::Contains(static_cast<size_t>(lo - y.begin())));
  EXPECT_THAT(keep, ::testing::Contains(static_cast<size_t>(hi - y.begin())));
  // Short series are left alone.
  EXPECT_EQ(ThinIndices({1, 2, 3}, {1, 2, 3}, Thinning::kMinMax, 500, 0, 0).size(), 3u);
}

TEST(ThinningTest, PathKeepsPointsHalfAPixelApart) {
  std::vector<double> x, y;
  for (int i = 0; i <= 10000; ++i) {
    x.push_back(std::cos(i * 1e-3));
    y.push_back(std::sin(i * 1e-3));
  }
  const double step = 0.01;
  const std::vector<size_t> keep = ThinIndices(x, y, Thinning::kPath, 0, step, step);
  EXPECT_LT(keep.size(), 2000u);
  EXPECT_EQ(keep.front(), 0u);
  EXPECT_EQ(keep.back(), 10000u);
  for (size_t k = 1; k + 1 < keep.size(); ++k) {
    // No dropped point is more than one step from the kept point before it.
    for (size_t i = keep[k - 1] + 1; i < keep[k]; ++i) {
      EXPECT_LE(std::abs(x[i] - x[keep[k - 1]]), step);
      EXPECT_LE(std::abs(y[i] - y[keep[k - 1]]), step);
    }
  }
}

TEST(SvgChartTest, RendersWellFormedSvgWithAxesLegendAndMarkers) {
  ChartOptions o;
  o.id = "c1";
  o.title = "a <test> & more";
  o.x.label = "t [s]";
  o.y.label = "\u03c8 [rad]";
  SvgChart chart(o);
  chart.AddSeries({"best & co", {0, 1, 2, 3}, {4, 1, NAN, 0}, SeriesKind::kLine, 0, false,
                   Thinning::kNone, "f.csv", "t,q3"});
  chart.AddSeries({"front", {1, 2}, {2, 3}, SeriesKind::kPoints, 2, false, Thinning::kNone, "", ""});
  chart.AddMarker({0, 4, "start", MarkerShape::kCircle});
  chart.AddReferenceLine({0.0, "set-point"});
  const std::string svg = chart.Render();
  const auto xml = testing::ParseXml(svg);
  ASSERT_TRUE(xml.root) << xml.error << "\n" << svg;
  EXPECT_EQ(xml.root->name, "svg");
  EXPECT_THAT(svg, HasSubstr("t [s]"));
  EXPECT_THAT(svg, HasSubstr("best &amp; co"));
  EXPECT_THAT(svg, HasSubstr("a &lt;test&gt; &amp; more"));
  // The NaN splits the line in two polylines; the points series draws circles.
  int polylines = 0;
  for (const auto* p : xml.root->FindAll("polyline")) polylines += p->HasClass("series");
  EXPECT_EQ(polylines, 2);
  EXPECT_GE(xml.root->FindAll("circle").size(), 3u);
  EXPECT_EQ(chart.DataJson()["series"][0]["x"].size(), 4u);
}

TEST(SvgChartTest, LogAxisLeavesOutNonPositiveValues) {
  ChartOptions o;
  o.id = "log";
  o.y.scale = AxisScale::kLog;
  SvgChart chart(o);
  chart.AddSeries({"cost", {1, 2, 3}, {100, 0, 10}, SeriesKind::kLine, 0, false, Thinning::kNone,
                   "h.csv", "iteration,best_cost"});
  const auto xml = testing::ParseXml(chart.Render());
  ASSERT_TRUE(xml.root) << xml.error;
  EXPECT_EQ(xml.root->Attr("data-y-scale"), "log");
  EXPECT_EQ(xml.root->Attr("data-y-domain"), "10 100");
}

TEST(SvgChartTest, EqualAspectGivesBothAxesTheSameScale) {
  ChartOptions o;
  o.id = "path";
  o.equal_aspect = true;
  SvgChart chart(o);
  chart.AddSeries({"p", {-10, 0, 3}, {-10, 0, 2}, SeriesKind::kLine, 0, false, Thinning::kPath,
                   "t.csv", "q1,q2"});
  const auto xml = testing::ParseXml(chart.Render());
  ASSERT_TRUE(xml.root);
  double d0, d1, r0, r1, e0, e1, s0, s1;
  std::sscanf(xml.root->Attr("data-x-domain").c_str(), "%lf %lf", &d0, &d1);
  std::sscanf(xml.root->Attr("data-x-range").c_str(), "%lf %lf", &r0, &r1);
  std::sscanf(xml.root->Attr("data-y-domain").c_str(), "%lf %lf", &e0, &e1);
  std::sscanf(xml.root->Attr("data-y-range").c_str(), "%lf %lf", &s0, &s1);
  EXPECT_NEAR((d1 - d0) / (r1 - r0), (e1 - e0) / (s0 - s1), 1e-9);
}

TEST(EscapeXmlTest, EscapesTheFiveCharacters) {
  EXPECT_EQ(EscapeXml("<a href=\"x\">&'</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
}

}  // namespace
}  // namespace dptune::report
