#include "tests/report/report_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

namespace dptune::testing {
namespace {

using nlohmann::json;

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

struct AxisMap {
  bool log = false;
  double d0 = 0, d1 = 1, r0 = 0, r1 = 1;
  double Map(double v) const {
    const double a = log ? std::log10(d0) : d0;
    const double b = log ? std::log10(d1) : d1;
    const double x = log ? std::log10(v) : v;
    return r0 + (x - a) / (b - a) * (r1 - r0);
  }
};

AxisMap ReadAxis(const XmlNode& svg, const std::string& axis) {
  AxisMap m;
  m.log = svg.Attr("data-" + axis + "-scale") == "log";
  std::istringstream d(svg.Attr("data-" + axis + "-domain"));
  std::istringstream r(svg.Attr("data-" + axis + "-range"));
  d >> m.d0 >> m.d1;
  r >> m.r0 >> m.r1;
  EXPECT_FALSE(d.fail() || r.fail()) << svg.Attr("id") << ": no " << axis << " axis mapping";
  return m;
}

bool Drawable(double x, double y, const AxisMap& mx, const AxisMap& my) {
  return std::isfinite(x) && std::isfinite(y) && (!mx.log || x > 0) && (!my.log || y > 0);
}

}  // namespace

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int Csv::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Csv ReadCsv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return csv;
  csv.header = Split(line, ',');
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    row.reserve(csv.header.size());
    const char* p = line.c_str();
    while (true) {
      char* end = nullptr;
      row.push_back(std::strtod(p, &end));
      p = std::strchr(end, ',');
      if (p == nullptr) break;
      ++p;
    }
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

ParsedReport ReadReport(const std::string& path) {
  ParsedReport r;
  r.html = ReadText(path);
  r.xml = ParseXml(r.html);
  EXPECT_TRUE(r.xml.root) << path << " is not well-formed: " << r.xml.error;
  if (!r.xml.root) return r;
  const XmlNode* script = r.xml.root->FindId("report-data");
  EXPECT_NE(script, nullptr) << "no embedded data";
  if (script == nullptr) return r;
  EXPECT_EQ(script->Attr("type"), "application/json");
  r.data = json::parse(script->InnerText(), nullptr, false);
  EXPECT_FALSE(r.data.is_discarded()) << "the embedded data is not JSON";
  return r;
}

double PrintedResolution(const std::string& text) {
  const size_t e = text.find_first_of("eE");
  const std::string mantissa = text.substr(0, e);
  const int exponent = e == std::string::npos ? 0 : std::atoi(text.c_str() + e + 1);
  const size_t dot = mantissa.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
  return 0.5 * std::pow(10.0, exponent - decimals) * (1.0 + 1e-9);
}

void ExpectChartsMatchFiles(const ParsedReport& report, const std::string& dir) {
  ASSERT_TRUE(report.xml.root);
  const json& charts = report.data.at("charts");
  int checked = 0;
  std::map<std::string, Csv> files;
  for (const XmlNode* svg : report.xml.root->FindAll("svg")) {
    if (!svg->HasClass("chart")) continue;
    const std::string id = svg->Attr("id");
    SCOPED_TRACE("chart " + id);
    ASSERT_TRUE(charts.contains(id)) << "no embedded data for the chart";
    const AxisMap mx = ReadAxis(*svg, "x");
    const AxisMap my = ReadAxis(*svg, "y");
    // The drawn vertices of each series, polyline by polyline, in document order.
    std::map<std::string, std::vector<std::pair<double, double>>> drawn;
    for (const XmlNode* line : svg->FindAll("polyline")) {
      if (!line->HasClass("series")) continue;
      auto& points = drawn[line->Attr("data-series")];
      for (const std::string& pair : Split(line->Attr("points"), ' ')) {
        if (pair.empty()) continue;
        const size_t comma = pair.find(',');
        points.emplace_back(std::strtod(pair.substr(0, comma).c_str(), nullptr),
                            std::strtod(pair.substr(comma + 1).c_str(), nullptr));
      }
    }
    // Point series (scatter, e.g. a Pareto front): one circle per point inside g.series.
    for (const XmlNode* group : svg->FindAll("g")) {
      if (!group->HasClass("series")) continue;
      auto& points = drawn[group->Attr("data-series")];
      for (const XmlNode* c : group->FindAll("circle")) {
        points.emplace_back(std::strtod(c->Attr("cx").c_str(), nullptr),
                            std::strtod(c->Attr("cy").c_str(), nullptr));
      }
    }
    for (const json& series : charts.at(id).at("series")) {
      const std::string name = series.at("name");
      SCOPED_TRACE("series " + name);
      const std::vector<double> x = series.at("x").get<std::vector<double>>();
      const std::vector<double> y = series.at("y").get<std::vector<double>>();
      ASSERT_EQ(x.size(), y.size());
      ASSERT_FALSE(x.empty());
      // 1. The polyline is the series mapped through the declared axes (points printed to
      //    0.01 px, so within 0.005 px plus rounding).
      std::vector<std::pair<double, double>> expected;
      for (size_t i = 0; i < x.size(); ++i) {
        if (Drawable(x[i], y[i], mx, my)) expected.emplace_back(mx.Map(x[i]), my.Map(y[i]));
      }
      const auto& got = drawn[name];
      ASSERT_EQ(got.size(), expected.size()) << "drawn vertices vs embedded points";
      for (size_t i = 0; i < got.size(); ++i) {
        ASSERT_NEAR(got[i].first, expected[i].first, 0.0051) << "vertex " << i;
        ASSERT_NEAR(got[i].second, expected[i].second, 0.0051) << "vertex " << i;
      }
      // 2. The embedded points are rows of the CSV file, in order, starting with its first row
      //    (y times the series' y_factor: a unit shown otherwise than stored, e.g. degrees).
      const double factor = series.value("y_factor", 1.0);
      const std::string source = series.at("source");
      const std::vector<std::string> columns = Split(series.at("columns"), ',');
      ASSERT_EQ(columns.size(), 2u);
      if (!files.count(source)) files[source] = ReadCsv(dir + "/" + source);
      const Csv& csv = files[source];
      const int cx = csv.Column(columns[0]), cy = csv.Column(columns[1]);
      ASSERT_GE(cx, 0) << source << " has no " << columns[0];
      ASSERT_GE(cy, 0) << source << " has no " << columns[1];
      ASSERT_FALSE(csv.rows.empty());
      EXPECT_EQ(x.front(), csv.rows.front()[static_cast<size_t>(cx)]);
      EXPECT_EQ(y.front(), csv.rows.front()[static_cast<size_t>(cy)] * factor);
      size_t row = 0;
      for (size_t i = 0; i < x.size(); ++i) {
        while (row < csv.rows.size() && !(csv.rows[row][static_cast<size_t>(cx)] == x[i] &&
                                           csv.rows[row][static_cast<size_t>(cy)] * factor == y[i])) {
          ++row;
        }
        ASSERT_LT(row, csv.rows.size())
            << "point " << i << " (" << x[i] << ", " << y[i] << ") is not a later row of "
            << source;
        ++row;
      }
      // 3. Time series keep the extremes of the window they draw.
      if (columns[0] == "t" || columns[0] == "iteration") {
        double lo = INFINITY, hi = -INFINITY;
        for (const auto& r : csv.rows) {
          if (r[static_cast<size_t>(cx)] > x.back()) break;
          const double v = r[static_cast<size_t>(cy)] * factor;
          if (!std::isfinite(v)) continue;
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
        EXPECT_EQ(*std::min_element(y.begin(), y.end()), lo) << "the minimum was thinned away";
        EXPECT_EQ(*std::max_element(y.begin(), y.end()), hi) << "the maximum was thinned away";
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 0) << "no chart series checked";
}

void ExpectTablesMatchData(const ParsedReport& report) {
  ASSERT_TRUE(report.xml.root);
  int checked = 0;
  for (const XmlNode* td : report.xml.root->FindAll("td")) {
    const std::string text = td->InnerText();
    if (const std::string key = td->Attr("data-key"); !key.empty()) {
      SCOPED_TRACE("cell " + key + " = '" + text + "'");
      const json::json_pointer p(key);
      if (text == "n/a") {
        EXPECT_TRUE(!report.data.contains(p) || !report.data.at(p).is_number());
      } else {
        ASSERT_TRUE(report.data.contains(p));
        const json& v = report.data.at(p);
        if (v.is_number()) {
          // data-factor: shown in another unit than stored (radians in degrees).
          const std::string factor = td->Attr("data-factor");
          EXPECT_NEAR(std::strtod(text.c_str(), nullptr),
                      v.get<double>() * (factor.empty() ? 1.0 : std::stod(factor)),
                      PrintedResolution(text));
        } else if (v.is_string()) {
          // Strings may be shown with a display name ("modified (dynamic IDA-PBC)").
          EXPECT_NE(text.find(v.get<std::string>()), std::string::npos);
        }
      }
      ++checked;
    }
    if (const std::string from = td->Attr("data-improvement-from"); !from.empty()) {
      const json::json_pointer pf(from), pt(td->Attr("data-improvement-to"));
      SCOPED_TRACE("improvement " + from + " = '" + text + "'");
      const json& a = report.data.at(pf);
      const json& b = report.data.at(pt);
      if (text != "\u2014") {
        ASSERT_TRUE(a.is_number() && b.is_number());
        const double expected = (a.get<double>() - b.get<double>()) / std::abs(a.get<double>()) * 100;
        EXPECT_NEAR(std::strtod(text.c_str(), nullptr), expected, PrintedResolution(text));
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 19) << "too few table cells carry data keys (15 step metrics, 4 costs)";
}

std::string VisibleText(const XmlNode& node) {
  if (node.IsText()) return node.text;
  if (node.name == "script" || node.name == "style" || node.name == "title") return " ";
  std::string out;
  for (const auto& c : node.children) out += VisibleText(*c) + (c->IsText() ? "" : " ");
  return out;
}

}  // namespace dptune::testing
