#pragma once
/// A small SVG chart writer for the results report: line charts (linear or log axes) and scatter
/// plots, with nice ticks, axis labels with units, a legend, reference lines and point markers.
///
/// The output is plain SVG 1.1 (presentation attributes, no CSS, no script), so a chart reads the
/// same inline in the report, printed, or saved on its own. Every drawn series carries its data
/// provenance (data-series, data-source, data-columns) and the root carries the axis mapping
/// (data-x-domain, data-x-range, ...), so tests can map the drawn points back to the data.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dptune::report {

enum class AxisScale { kLinear, kLog };

struct AxisSpec {
  std::string label;  ///< with the unit, e.g. "t [s]"
  AxisScale scale = AxisScale::kLinear;
  std::optional<double> min;  ///< fixed domain ends; otherwise from the data, rounded to ticks
  std::optional<double> max;
};

/// Ticks of one axis: the rounded domain and the values to label.
struct Ticks {
  double lo = 0.0;
  double hi = 1.0;
  std::vector<double> major;
  std::vector<double> minor;  ///< log axes only: 2..9 x 10^k
};

/// Linear ticks at 1, 2 or 5 x 10^k with about `target` intervals; the domain is widened to the
/// outer ticks. lo == hi is widened to a unit interval around the value.
Ticks NiceLinearTicks(double lo, double hi, int target = 6);

/// Log ticks at the decades covering [lo, hi] (lo > 0), with 2 and 5 added when fewer than three
/// decades are covered.
Ticks NiceLogTicks(double lo, double hi);

/// The label of a tick value: as few decimals as the tick step needs, never "-0".
std::string FormatTick(double value, double step);

enum class SeriesKind { kLine, kPoints };

/// How a long series is thinned before drawing; the kept points are always rows of the input.
enum class Thinning {
  kNone,
  kMinMax,  ///< per bucket of consecutive points keep the lowest and highest y (time series)
  kPath,    ///< keep a point once it is half a pixel away from the last kept one (x-y paths)
};

struct Series {
  std::string name;  ///< legend text
  std::vector<double> x;
  std::vector<double> y;
  SeriesKind kind = SeriesKind::kLine;
  int colour = 0;  ///< index into the palette
  bool dashed = false;
  Thinning thinning = Thinning::kNone;
  std::string source;   ///< data file, e.g. "trajectory_best.csv"
  std::string columns;  ///< x and y column names in that file, e.g. "t,q1"
  /// y = the file's column times this (a unit shown otherwise than stored: radians in degrees,
  /// N in kN); the embedded data says it as "y_factor".
  double y_factor = 1.0;
};

enum class MarkerShape { kCircle, kCross };

struct Marker {
  double x = 0.0;
  double y = 0.0;
  std::string label;
  MarkerShape shape = MarkerShape::kCircle;
};

/// A dashed horizontal line across the plot, e.g. the set-point.
struct ReferenceLine {
  double y = 0.0;
  std::string label;
};

/// A dashed vertical line across the plot with a label at its top, e.g. a disturbance phase change.
struct VerticalLine {
  double x = 0.0;
  std::string label;
};

struct ChartOptions {
  std::string id;     ///< the svg element's id; also the key of the chart in the report's data
  std::string title;  ///< accessible title (<title>); the visible caption belongs to the page
  int width = 580;
  int height = 330;
  AxisSpec x;
  AxisSpec y;
  /// One unit on x is as long as one unit on y (x-y paths).
  bool equal_aspect = false;
};

/// The palette (Okabe-Ito, colour-blind safe): blue, orange, green, purple, sky, vermilion.
const std::string& PaletteColour(int index);

class SvgChart {
 public:
  explicit SvgChart(ChartOptions options);

  /// Adds a series; thins it as its `thinning` says. Non-finite points (and points <= 0 on a
  /// log axis) are left out of the drawing.
  void AddSeries(Series series);
  void AddMarker(Marker marker) { markers_.push_back(std::move(marker)); }
  void AddReferenceLine(ReferenceLine line) { reference_lines_.push_back(std::move(line)); }
  void AddVerticalLine(VerticalLine line) { vertical_lines_.push_back(std::move(line)); }

  /// The <svg> element.
  std::string Render() const;

  /// The drawn data in data units: {"x_scale", "y_scale", "series": [{name, source, columns,
  /// x, y}]}, for the report's embedded JSON.
  nlohmann::json DataJson() const;

  const std::vector<Series>& series() const { return series_; }

 private:
  struct Frame;
  Frame ComputeFrame() const;
  // The parts of Render, in drawing order; each appends its SVG to `out`.
  void RenderOpening(const Frame& f, std::string& out) const;  ///< <svg>, title, clip, background
  void RenderGrid(const Frame& f, std::string& out) const;
  void RenderAxes(const Frame& f, std::string& out) const;  ///< frame, ticks, labels
  void RenderGuides(const Frame& f, std::string& out) const;  ///< reference and vertical lines
  void RenderSeries(const Frame& f, std::string& out) const;
  void RenderMarkers(const Frame& f, std::string& out) const;
  void RenderLegend(const Frame& f, std::string& out) const;
  /// Widths of the legend's items (series, reference lines, markers) and the rows they fill.
  std::vector<double> LegendWidths() const;
  int LegendRows() const;

  ChartOptions options_;
  std::vector<Series> series_;
  std::vector<Marker> markers_;
  std::vector<ReferenceLine> reference_lines_;
  std::vector<VerticalLine> vertical_lines_;
};

/// Indices of the points a Thinning keeps (in order; first and last always kept). `buckets` is
/// the number of pixel columns for kMinMax; `min_step_x`/`min_step_y` the half-pixel distances in
/// data units for kPath.
std::vector<size_t> ThinIndices(const std::vector<double>& x, const std::vector<double>& y,
                                Thinning thinning, int buckets, double min_step_x,
                                double min_step_y);

/// Escapes &, <, >, " and ' for XML text and attribute values.
std::string EscapeXml(const std::string& text);

}  // namespace dptune::report
