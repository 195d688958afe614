#include "report/svg_chart.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace dptune::report {
namespace {

constexpr double kMarginLeft = 70.0;
constexpr double kMarginRight = 18.0;
constexpr double kMarginTop = 34.0;
constexpr double kMarginBottom = 50.0;
constexpr double kLegendRowHeight = 17.0;
constexpr const char* kFontFamily =
    "system-ui, -apple-system, 'Segoe UI', Roboto, 'Liberation Sans', 'DejaVu Sans', sans-serif";
constexpr const char* kAxisColour = "#5b6470";
constexpr const char* kTextColour = "#1f2933";
constexpr const char* kGridColour = "#e4e7eb";
constexpr const char* kMinorGridColour = "#f2f4f6";

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  // "-0.00" -> "0.00": the coordinate is the same, the text should be too.
  if (std::string(buf) == "-0.00") return "0.00";
  return buf;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool Usable(double v, AxisScale scale) {
  return std::isfinite(v) && (scale == AxisScale::kLinear || v > 0.0);
}

double Transform(double v, AxisScale scale) { return scale == AxisScale::kLog ? std::log10(v) : v; }

/// Ticks at multiples of `step` inside [lo, hi] (no widening).
std::vector<double> MultiplesWithin(double lo, double hi, double step) {
  std::vector<double> out;
  const double eps = step * 1e-9;
  for (double k = std::ceil((lo - eps) / step); k * step <= hi + eps; k += 1.0) {
    const double v = k * step;
    out.push_back(std::abs(v) < eps ? 0.0 : v);
  }
  return out;
}

double NiceStep(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  for (double m : {1.0, 2.0, 2.5, 5.0}) {
    if (norm <= m * (1.0 + 1e-9)) return m * mag;
  }
  return 10.0 * mag;
}

struct AxisFrame {
  AxisScale scale = AxisScale::kLinear;
  double lo = 0.0;  ///< domain (data units)
  double hi = 1.0;
  double p0 = 0.0;  ///< pixel of lo
  double p1 = 1.0;  ///< pixel of hi
  Ticks ticks;
  double step = 1.0;  ///< linear tick step (for labels)

  double Map(double v) const {
    const double a = Transform(lo, scale);
    const double b = Transform(hi, scale);
    return p0 + (Transform(v, scale) - a) / (b - a) * (p1 - p0);
  }
};

std::pair<double, double> DataRange(const std::vector<Series>& series, bool use_x,
                                    AxisScale scale, const std::vector<double>& extra) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  auto take = [&](double v) {
    if (!Usable(v, scale)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const Series& s : series) {
    for (double v : use_x ? s.x : s.y) take(v);
  }
  for (double v : extra) take(v);
  if (!std::isfinite(lo)) {  // nothing drawable: a unit domain
    return scale == AxisScale::kLog ? std::pair{1.0, 10.0} : std::pair{0.0, 1.0};
  }
  return {lo, hi};
}

AxisFrame MakeAxis(const AxisSpec& spec, std::pair<double, double> range, double pad_fraction) {
  AxisFrame a;
  a.scale = spec.scale;
  double lo = spec.min.value_or(range.first);
  double hi = spec.max.value_or(range.second);
  if (spec.scale == AxisScale::kLog) {
    a.ticks = NiceLogTicks(lo, hi);
    a.lo = spec.min.value_or(a.ticks.lo);
    a.hi = spec.max.value_or(a.ticks.hi);
    return a;
  }
  const double pad = (hi - lo) * pad_fraction;
  if (!spec.min) lo -= pad;
  if (!spec.max) hi += pad;
  a.ticks = NiceLinearTicks(lo, hi);
  a.step = a.ticks.major.size() > 1 ? a.ticks.major[1] - a.ticks.major[0] : 1.0;
  a.lo = spec.min.value_or(a.ticks.lo);
  a.hi = spec.max.value_or(a.ticks.hi);
  if (spec.min || spec.max) a.ticks.major = MultiplesWithin(a.lo, a.hi, a.step);
  return a;
}

/// Widens a linear axis about its centre to `span`, keeping the tick step sensible.
void WidenTo(AxisFrame& a, double span) {
  const double centre = 0.5 * (a.lo + a.hi);
  a.lo = centre - 0.5 * span;
  a.hi = centre + 0.5 * span;
  a.step = NiceStep(span, 6);
  a.ticks.major = MultiplesWithin(a.lo, a.hi, a.step);
}

std::string TickLabelSvg(double v, const AxisFrame& a) {
  if (a.scale == AxisScale::kLinear) return EscapeXml(FormatTick(v, a.step));
  const double e = std::floor(std::log10(v) + 1e-9);
  const double mantissa = v / std::pow(10.0, e);
  if (e >= -3 && e <= 4) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }
  char buf[64];
  const long m = std::lround(mantissa);
  if (m == 1) {
    std::snprintf(buf, sizeof buf, "10<tspan dy=\"-5\" font-size=\"9\">%.0f</tspan>", e);
  } else {
    std::snprintf(buf, sizeof buf, "%ld\u00b710<tspan dy=\"-5\" font-size=\"9\">%.0f</tspan>", m,
                  e);
  }
  return buf;
}

double TextWidth(const std::string& text, double font_px) {
  size_t glyphs = 0;
  for (unsigned char ch : text) glyphs += (ch & 0xC0) != 0x80;  // UTF-8 lead bytes
  return 0.56 * font_px * static_cast<double>(glyphs);
}

}  // namespace

const std::string& PaletteColour(int index) {
  static const std::array<std::string, 6> kPalette = {"#0072b2", "#e69f00", "#009e73",
                                                      "#cc79a7", "#56b4e9", "#d55e00"};
  const int n = static_cast<int>(kPalette.size());
  return kPalette[static_cast<size_t>(((index % n) + n) % n)];
}

Ticks NiceLinearTicks(double lo, double hi, int target) {
  if (!(hi > lo)) {
    const double w = lo == 0.0 ? 1.0 : std::abs(lo) * 0.1;
    lo -= w;
    hi += w;
  }
  const double step = NiceStep(hi - lo, target);
  Ticks t;
  t.lo = std::floor(lo / step + 1e-9) * step;
  t.hi = std::ceil(hi / step - 1e-9) * step;
  t.major = MultiplesWithin(t.lo, t.hi, step);
  return t;
}

Ticks NiceLogTicks(double lo, double hi) {
  if (!(lo > 0.0)) lo = hi > 0.0 ? hi / 10.0 : 1.0;
  if (!(hi > lo)) hi = lo * 10.0;
  const double e0 = std::floor(std::log10(lo) + 1e-9);
  double e1 = std::ceil(std::log10(hi) - 1e-9);
  if (e1 <= e0) e1 = e0 + 1.0;
  Ticks t;
  t.lo = std::pow(10.0, e0);
  t.hi = std::pow(10.0, e1);
  const bool few = e1 - e0 < 3.0;
  const int every = e1 - e0 > 8.0 ? 2 : 1;
  for (double e = e0; e <= e1; e += 1.0) {
    const double decade = std::pow(10.0, e);
    if (static_cast<long>(e - e0) % every == 0) t.major.push_back(decade);
    if (e == e1) break;
    for (int m = 2; m <= 9; ++m) {
      if (few && (m == 2 || m == 5)) {
        t.major.push_back(m * decade);
      } else {
        t.minor.push_back(m * decade);
      }
    }
  }
  std::sort(t.major.begin(), t.major.end());
  return t;
}

std::string FormatTick(double value, double step) {
  int decimals = 0;
  if (step > 0.0 && std::isfinite(step)) {
    // Enough decimals that consecutive ticks differ: 2.5 needs one, 0.25 two.
    for (decimals = 0; decimals < 10; ++decimals) {
      const double scaled = step * std::pow(10.0, decimals);
      if (std::abs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) break;
    }
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

std::string EscapeXml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::vector<size_t> ThinIndices(const std::vector<double>& x, const std::vector<double>& y,
                                Thinning thinning, int buckets, double min_step_x,
                                double min_step_y) {
  const size_t n = std::min(x.size(), y.size());
  std::vector<size_t> keep;
  if (n == 0) return keep;
  if (thinning == Thinning::kNone ||
      (thinning == Thinning::kMinMax && n <= 2 * static_cast<size_t>(std::max(buckets, 1)))) {
    keep.resize(n);
    for (size_t i = 0; i < n; ++i) keep[i] = i;
    return keep;
  }
  auto finite = [&](size_t i) { return std::isfinite(x[i]) && std::isfinite(y[i]); };
  if (thinning == Thinning::kMinMax) {
    const size_t b = static_cast<size_t>(std::max(buckets, 1));
    keep.push_back(0);
    for (size_t k = 0; k < b; ++k) {
      const size_t begin = k * n / b;
      const size_t end = (k + 1) * n / b;
      size_t lo = end, hi = end, gap = end;
      for (size_t i = begin; i < end; ++i) {
        if (!finite(i)) {
          if (gap == end) gap = i;
          continue;
        }
        if (lo == end || y[i] < y[lo]) lo = i;
        if (hi == end || y[i] > y[hi]) hi = i;
      }
      for (size_t i : {std::min(lo, hi), std::max(lo, hi), gap}) {
        if (i != end && i != keep.back()) keep.push_back(i);
      }
    }
    if (keep.back() != n - 1) keep.push_back(n - 1);
    std::sort(keep.begin(), keep.end());
    keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
    return keep;
  }
  // kPath
  keep.push_back(0);
  for (size_t i = 1; i + 1 < n; ++i) {
    const size_t last = keep.back();
    if (!finite(i) || !finite(last) || std::abs(x[i] - x[last]) > min_step_x ||
        std::abs(y[i] - y[last]) > min_step_y) {
      keep.push_back(i);
    }
  }
  if (n > 1) keep.push_back(n - 1);
  return keep;
}

SvgChart::SvgChart(ChartOptions options) : options_(std::move(options)) {}

void SvgChart::AddSeries(Series s) {
  const double plot_w = options_.width - kMarginLeft - kMarginRight;
  const double plot_h = options_.height - kMarginTop - kMarginBottom;
  double step_x = 0.0, step_y = 0.0;
  if (s.thinning == Thinning::kPath) {
    auto [xlo, xhi] = DataRange({s}, true, AxisScale::kLinear, {});
    auto [ylo, yhi] = DataRange({s}, false, AxisScale::kLinear, {});
    step_x = 0.5 * (xhi - xlo) / plot_w;
    step_y = 0.5 * (yhi - ylo) / plot_h;
    if (options_.equal_aspect) step_x = step_y = std::min(step_x, step_y);
  }
  const std::vector<size_t> keep =
      ThinIndices(s.x, s.y, s.thinning, static_cast<int>(plot_w), step_x, step_y);
  if (keep.size() != std::min(s.x.size(), s.y.size())) {
    std::vector<double> x, y;
    x.reserve(keep.size());
    y.reserve(keep.size());
    for (size_t i : keep) {
      x.push_back(s.x[i]);
      y.push_back(s.y[i]);
    }
    s.x = std::move(x);
    s.y = std::move(y);
  }
  series_.push_back(std::move(s));
}

struct SvgChart::Frame {
  AxisFrame x;
  AxisFrame y;
  double left = 0, right = 0, top = 0, bottom = 0;
};

std::vector<double> SvgChart::LegendWidths() const {
  std::vector<double> widths;
  for (const Series& s : series_) {
    if (!s.name.empty()) widths.push_back(30 + TextWidth(s.name, 12) + 18);
  }
  for (const ReferenceLine& r : reference_lines_) {
    if (!r.label.empty()) widths.push_back(30 + TextWidth(r.label, 12) + 18);
  }
  for (const Marker& m : markers_) {
    if (!m.label.empty()) widths.push_back(20 + TextWidth(m.label, 12) + 18);
  }
  return widths;
}

int SvgChart::LegendRows() const {
  int rows = 1;
  double x = kMarginLeft;
  for (double w : LegendWidths()) {
    if (x > kMarginLeft && x + w - 18 > options_.width - kMarginRight) {
      ++rows;
      x = kMarginLeft;
    }
    x += w;
  }
  return rows;
}

SvgChart::Frame SvgChart::ComputeFrame() const {
  Frame f;
  f.left = kMarginLeft;
  f.right = options_.width - kMarginRight;
  f.top = kMarginTop + kLegendRowHeight * (LegendRows() - 1);
  f.bottom = options_.height - kMarginBottom;
  std::vector<double> extra_x, extra_y;
  for (const Marker& m : markers_) {
    extra_x.push_back(m.x);
    extra_y.push_back(m.y);
  }
  for (const ReferenceLine& r : reference_lines_) extra_y.push_back(r.y);
  f.x = MakeAxis(options_.x, DataRange(series_, true, options_.x.scale, extra_x), 0.0);
  f.y = MakeAxis(options_.y, DataRange(series_, false, options_.y.scale, extra_y),
                 options_.y.scale == AxisScale::kLinear ? 0.03 : 0.0);
  // Room for the widest y tick label (ending 8 px left of the axis) beside the rotated axis label
  // (centred at x = 16): small-magnitude ticks such as "-0.0002" overlapped it at the fixed margin.
  double widest = 0.0;
  for (double v : f.y.ticks.major) {
    if (f.y.scale != AxisScale::kLinear) continue;
    widest = std::max(widest, TextWidth(FormatTick(v, f.y.step), 12));
  }
  f.left = std::max(kMarginLeft, 8.0 + widest + 34.0);
  if (options_.equal_aspect && f.x.scale == AxisScale::kLinear &&
      f.y.scale == AxisScale::kLinear) {
    const double ux = (f.x.hi - f.x.lo) / (f.right - f.left);
    const double uy = (f.y.hi - f.y.lo) / (f.bottom - f.top);
    if (ux > uy) {
      WidenTo(f.y, ux * (f.bottom - f.top));
    } else {
      WidenTo(f.x, uy * (f.right - f.left));
    }
  }
  f.x.p0 = f.left;
  f.x.p1 = f.right;
  f.y.p0 = f.bottom;
  f.y.p1 = f.top;
  return f;
}

namespace {

const char* ScaleName(AxisScale s) { return s == AxisScale::kLog ? "log" : "linear"; }

// Whether a tick at v lies on the axis (within rounding).
bool InDomain(const AxisFrame& a, double v) {
  const double lo = std::min(a.lo, a.hi), hi = std::max(a.lo, a.hi);
  const double eps = (hi - lo) * 1e-9;
  return v >= lo - eps && v <= hi + eps;
}

// A marker's shape at (x, y) in pixels: a ringed circle or a red cross.
std::string MarkerSvg(MarkerShape shape, double x, double y) {
  if (shape == MarkerShape::kCircle) {
    return "<circle cx=\"" + Fmt(x) + "\" cy=\"" + Fmt(y) +
           "\" r=\"5\" fill=\"#ffffff\" stroke=\"#1f2933\" stroke-width=\"2\"/>";
  }
  return "<path d=\"M" + Fmt(x - 6) + "," + Fmt(y) + "H" + Fmt(x + 6) + "M" + Fmt(x) + "," +
         Fmt(y - 6) + "V" + Fmt(y + 6) + "\" stroke=\"#c81e1e\" stroke-width=\"2.5\"/>";
}

}  // namespace

std::string SvgChart::Render() const {
  const Frame f = ComputeFrame();
  std::string out;
  out.reserve(64 * 1024);
  RenderOpening(f, out);
  RenderGrid(f, out);
  RenderAxes(f, out);
  RenderGuides(f, out);
  RenderSeries(f, out);
  RenderMarkers(f, out);
  RenderLegend(f, out);
  out += "</svg>\n";
  return out;
}

void SvgChart::RenderOpening(const Frame& f, std::string& out) const {
  const std::string& id = options_.id;
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"chart\" id=\"" + EscapeXml(id) +
         "\" viewBox=\"0 0 " + std::to_string(options_.width) + " " +
         std::to_string(options_.height) + "\" width=\"" + std::to_string(options_.width) +
         "\" height=\"" + std::to_string(options_.height) + "\" role=\"img\" aria-labelledby=\"" +
         EscapeXml(id) + "-title\" font-family=\"" + kFontFamily + "\" font-size=\"12\"" +
         " data-x-scale=\"" + ScaleName(f.x.scale) + "\" data-x-domain=\"" + Num(f.x.lo) + " " +
         Num(f.x.hi) + "\" data-x-range=\"" + Num(f.x.p0) + " " + Num(f.x.p1) + "\"" +
         " data-y-scale=\"" + ScaleName(f.y.scale) + "\" data-y-domain=\"" + Num(f.y.lo) + " " +
         Num(f.y.hi) + "\" data-y-range=\"" + Num(f.y.p0) + " " + Num(f.y.p1) + "\">\n";
  out += "<title id=\"" + EscapeXml(id) + "-title\">" + EscapeXml(options_.title) + "</title>\n";
  out += "<defs><clipPath id=\"" + EscapeXml(id) + "-clip\"><rect x=\"" + Fmt(f.left) + "\" y=\"" +
         Fmt(f.top) + "\" width=\"" + Fmt(f.right - f.left) + "\" height=\"" +
         Fmt(f.bottom - f.top) + "\"/></clipPath></defs>\n";
  out += "<rect x=\"0\" y=\"0\" width=\"" + std::to_string(options_.width) + "\" height=\"" +
         std::to_string(options_.height) + "\" fill=\"#ffffff\"/>\n";
}

void SvgChart::RenderGrid(const Frame& f, std::string& out) const {
  out += "<g class=\"grid\" stroke-width=\"1\" shape-rendering=\"crispEdges\">\n";
  for (double v : f.x.ticks.minor) {
    if (!InDomain(f.x, v)) continue;
    const std::string px = Fmt(f.x.Map(v));
    out += "<line x1=\"" + px + "\" y1=\"" + Fmt(f.top) + "\" x2=\"" + px + "\" y2=\"" +
           Fmt(f.bottom) + "\" stroke=\"" + kMinorGridColour + "\"/>\n";
  }
  for (double v : f.y.ticks.minor) {
    if (!InDomain(f.y, v)) continue;
    const std::string py = Fmt(f.y.Map(v));
    out += "<line x1=\"" + Fmt(f.left) + "\" y1=\"" + py + "\" x2=\"" + Fmt(f.right) + "\" y2=\"" +
           py + "\" stroke=\"" + kMinorGridColour + "\"/>\n";
  }
  for (double v : f.x.ticks.major) {
    if (!InDomain(f.x, v)) continue;
    const std::string px = Fmt(f.x.Map(v));
    out += "<line x1=\"" + px + "\" y1=\"" + Fmt(f.top) + "\" x2=\"" + px + "\" y2=\"" +
           Fmt(f.bottom) + "\" stroke=\"" + kGridColour + "\"/>\n";
  }
  for (double v : f.y.ticks.major) {
    if (!InDomain(f.y, v)) continue;
    const std::string py = Fmt(f.y.Map(v));
    out += "<line x1=\"" + Fmt(f.left) + "\" y1=\"" + py + "\" x2=\"" + Fmt(f.right) + "\" y2=\"" +
           py + "\" stroke=\"" + kGridColour + "\"/>\n";
  }
  out += "</g>\n";
}

void SvgChart::RenderAxes(const Frame& f, std::string& out) const {
  // Axes: frame, ticks, tick labels, axis labels.
  out += "<g class=\"axes\" fill=\"" + std::string(kTextColour) + "\">\n";
  out += "<rect x=\"" + Fmt(f.left) + "\" y=\"" + Fmt(f.top) + "\" width=\"" +
         Fmt(f.right - f.left) + "\" height=\"" + Fmt(f.bottom - f.top) +
         "\" fill=\"none\" stroke=\"" + kAxisColour + "\" shape-rendering=\"crispEdges\"/>\n";
  for (double v : f.x.ticks.major) {
    if (!InDomain(f.x, v)) continue;
    const std::string px = Fmt(f.x.Map(v));
    out += "<line x1=\"" + px + "\" y1=\"" + Fmt(f.bottom) + "\" x2=\"" + px + "\" y2=\"" +
           Fmt(f.bottom + 5) + "\" stroke=\"" + kAxisColour + "\"/>";
    out += "<text class=\"tick\" x=\"" + px + "\" y=\"" + Fmt(f.bottom + 19) +
           "\" text-anchor=\"middle\">" + TickLabelSvg(v, f.x) + "</text>\n";
  }
  for (double v : f.y.ticks.major) {
    if (!InDomain(f.y, v)) continue;
    const std::string py = Fmt(f.y.Map(v));
    out += "<line x1=\"" + Fmt(f.left - 5) + "\" y1=\"" + py + "\" x2=\"" + Fmt(f.left) +
           "\" y2=\"" + py + "\" stroke=\"" + kAxisColour + "\"/>";
    out += "<text class=\"tick\" x=\"" + Fmt(f.left - 8) + "\" y=\"" + Fmt(f.y.Map(v) + 4) +
           "\" text-anchor=\"end\">" + TickLabelSvg(v, f.y) + "</text>\n";
  }
  out += "<text class=\"axis-label\" x=\"" + Fmt(0.5 * (f.left + f.right)) + "\" y=\"" +
         Fmt(options_.height - 10.0) + "\" text-anchor=\"middle\" font-size=\"13\">" +
         EscapeXml(options_.x.label) + "</text>\n";
  const double cy = 0.5 * (f.top + f.bottom);
  out += "<text class=\"axis-label\" x=\"16\" y=\"" + Fmt(cy) +
         "\" text-anchor=\"middle\" font-size=\"13\" transform=\"rotate(-90 16 " + Fmt(cy) +
         ")\">" + EscapeXml(options_.y.label) + "</text>\n";
  out += "</g>\n";
}

void SvgChart::RenderGuides(const Frame& f, std::string& out) const {
  // Reference lines.
  for (const ReferenceLine& r : reference_lines_) {
    if (!Usable(r.y, f.y.scale)) continue;
    const std::string py = Fmt(f.y.Map(r.y));
    out += "<line class=\"reference\" x1=\"" + Fmt(f.left) + "\" y1=\"" + py + "\" x2=\"" +
           Fmt(f.right) + "\" y2=\"" + py + "\" stroke=\"#3e4c59\" stroke-width=\"1\"" +
           " stroke-dasharray=\"2 3\"/>\n";
  }

  // Vertical lines (within the x range), labelled at the top.
  for (const VerticalLine& v : vertical_lines_) {
    if (!Usable(v.x, f.x.scale) || v.x < f.x.lo || v.x > f.x.hi) continue;
    const std::string px = Fmt(f.x.Map(v.x));
    out += "<line class=\"vertical\" x1=\"" + px + "\" y1=\"" + Fmt(f.top) + "\" x2=\"" + px +
           "\" y2=\"" + Fmt(f.bottom) + "\" stroke=\"#7b8794\" stroke-width=\"1\"" +
           " stroke-dasharray=\"4 3\"/>\n";
    if (!v.label.empty()) {
      out += "<text class=\"vertical-label\" x=\"" + Fmt(f.x.Map(v.x) + 3) + "\" y=\"" +
             Fmt(f.top + 11) + "\" font-size=\"10\" fill=\"#52606d\">" + EscapeXml(v.label) +
             "</text>\n";
    }
  }
}

void SvgChart::RenderSeries(const Frame& f, std::string& out) const {
  const std::string& id = options_.id;
  // Lines and points, clipped to the plot.
  out += "<g class=\"data\" clip-path=\"url(#" + EscapeXml(id) + "-clip)\">\n";
  for (const Series& s : series_) {
    const std::string attrs = " data-series=\"" + EscapeXml(s.name) + "\" data-source=\"" +
                              EscapeXml(s.source) + "\" data-columns=\"" + EscapeXml(s.columns) +
                              "\"";
    const size_t n = std::min(s.x.size(), s.y.size());
    if (s.kind == SeriesKind::kPoints) {
      out += "<g class=\"series\"" + attrs + " fill=\"" + PaletteColour(s.colour) +
             "\" fill-opacity=\"0.8\">\n";
      for (size_t i = 0; i < n; ++i) {
        if (!Usable(s.x[i], f.x.scale) || !Usable(s.y[i], f.y.scale)) continue;
        out += "<circle cx=\"" + Fmt(f.x.Map(s.x[i])) + "\" cy=\"" + Fmt(f.y.Map(s.y[i])) +
               "\" r=\"3\"/>";
      }
      out += "\n</g>\n";
      continue;
    }
    std::string points;
    auto flush = [&] {
      if (points.empty()) return;
      out += "<polyline class=\"series\"" + attrs + " fill=\"none\" stroke=\"" +
             PaletteColour(s.colour) + "\" stroke-width=\"1.8\" stroke-linejoin=\"round\"" +
             " stroke-linecap=\"round\"" + (s.dashed ? " stroke-dasharray=\"7 4\"" : "") +
             " points=\"" + points + "\"/>\n";
      points.clear();
    };
    for (size_t i = 0; i < n; ++i) {
      if (!Usable(s.x[i], f.x.scale) || !Usable(s.y[i], f.y.scale)) {
        flush();
        continue;
      }
      if (!points.empty()) points += ' ';
      points += Fmt(f.x.Map(s.x[i]));
      points += ',';
      points += Fmt(f.y.Map(s.y[i]));
    }
    flush();
  }
  out += "</g>\n";
}

void SvgChart::RenderMarkers(const Frame& f, std::string& out) const {
  out += "<g class=\"markers\">\n";
  for (const Marker& m : markers_) {
    if (!Usable(m.x, f.x.scale) || !Usable(m.y, f.y.scale)) continue;
    out += "<g class=\"marker\" data-label=\"" + EscapeXml(m.label) + "\">" +
           MarkerSvg(m.shape, f.x.Map(m.x), f.y.Map(m.y)) + "</g>\n";
  }
  out += "</g>\n";
}

// One row above the plot, wrapped to more when it does not fit: series, reference lines, markers.
void SvgChart::RenderLegend(const Frame& f, std::string& out) const {
  out += "<g class=\"legend\" fill=\"" + std::string(kTextColour) + "\">\n";
  const std::vector<double> widths = LegendWidths();
  size_t item = 0;
  double lx = f.left;
  double ly = 17.0;
  // Wraps to the next row when the item would pass the plot's right edge (as LegendRows counts).
  auto place = [&] {
    const double w = widths[item++];
    if (lx > f.left && lx + w - 18 > f.right) {
      lx = f.left;
      ly += kLegendRowHeight;
    }
    return w;
  };
  for (const Series& s : series_) {
    if (s.name.empty()) continue;
    const double w = place();
    if (s.kind == SeriesKind::kPoints) {
      out += "<circle cx=\"" + Fmt(lx + 11) + "\" cy=\"" + Fmt(ly - 4) + "\" r=\"3.5\" fill=\"" +
             PaletteColour(s.colour) + "\"/>";
    } else {
      out += "<line x1=\"" + Fmt(lx) + "\" y1=\"" + Fmt(ly - 4) + "\" x2=\"" + Fmt(lx + 24) +
             "\" y2=\"" + Fmt(ly - 4) + "\" stroke=\"" + PaletteColour(s.colour) +
             "\" stroke-width=\"2.2\"" + (s.dashed ? " stroke-dasharray=\"7 4\"" : "") + "/>";
    }
    out +=
        "<text x=\"" + Fmt(lx + 30) + "\" y=\"" + Fmt(ly) + "\">" + EscapeXml(s.name) + "</text>\n";
    lx += w;
  }
  for (const ReferenceLine& r : reference_lines_) {
    if (r.label.empty()) continue;
    const double w = place();
    out += "<line x1=\"" + Fmt(lx) + "\" y1=\"" + Fmt(ly - 4) + "\" x2=\"" + Fmt(lx + 24) +
           "\" y2=\"" + Fmt(ly - 4) + "\" stroke=\"#3e4c59\" stroke-dasharray=\"2 3\"/>";
    out += "<text x=\"" + Fmt(lx + 30) + "\" y=\"" + Fmt(ly) + "\">" + EscapeXml(r.label) +
           "</text>\n";
    lx += w;
  }
  for (const Marker& m : markers_) {
    if (m.label.empty()) continue;
    const double w = place();
    out += MarkerSvg(m.shape, lx + 8, ly - 4);
    out += "<text x=\"" + Fmt(lx + 20) + "\" y=\"" + Fmt(ly) + "\">" + EscapeXml(m.label) +
           "</text>\n";
    lx += w;
  }
  out += "</g>\n";
}

nlohmann::json SvgChart::DataJson() const {
  nlohmann::json j;
  j["x_scale"] = ScaleName(options_.x.scale);
  j["y_scale"] = ScaleName(options_.y.scale);
  j["x_label"] = options_.x.label;
  j["y_label"] = options_.y.label;
  j["series"] = nlohmann::json::array();
  for (const Series& s : series_) {
    j["series"].push_back({{"name", s.name},
                           {"source", s.source},
                           {"columns", s.columns},
                           {"y_factor", s.y_factor},
                           {"x", s.x},
                           {"y", s.y}});
  }
  return j;
}

}  // namespace dptune::report
