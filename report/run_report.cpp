#include "report/run_report.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/files.hpp"
#include "config/config.hpp"
#include "report/csv_table.hpp"
#include "report/html_page.hpp"
#include "report/svg_chart.hpp"
#include "worker/sim/controller.hpp"

namespace dptune::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::array<const char*, 3> kAxisKeys = {"q1", "q2", "q3"};
constexpr std::array<const char*, 3> kAxisNames = {"x", "y", "\u03c8"};
// Headings are shown in degrees, which a person reads (the files keep radians).
constexpr std::array<const char*, 3> kAxisUnits = {"m", "m", "deg"};
constexpr std::array<double, 3> kAxisScale = {1.0, 1.0, 180.0 / std::numbers::pi};
constexpr std::array<const char*, 3> kForceNames = {"surge force", "sway force", "yaw moment"};

struct Trajectory {
  std::vector<double> t;
  std::array<std::vector<double>, 3> q;
  std::array<std::vector<double>, 3> tau;
  std::array<std::vector<double>, 3> tau_cmd;  ///< empty: no thruster limits (no columns)
  std::array<std::vector<double>, 3> b;        ///< empty: a file written before b(t) was
};

/// One episode as the report shows it.
struct EpisodeView {
  std::string key;    ///< "baseline", "best", "episode", "compare"
  std::string label;  ///< legend text
  int colour = 0;
  bool dashed = false;
  json metrics;  ///< null when missing
  std::string trajectory_file;
  std::optional<Trajectory> trajectory;
  std::string trajectory_missing;  ///< why there is no trajectory
};

struct Context {
  fs::path dir;
  std::optional<sim::EpisodeSpec> spec;  ///< from config.textproto
  std::optional<ConfigSummary> config;
  std::string config_text;
  std::string config_problem;  ///< why there is no config
  json charts = json::object();
  json missing = json::array();

  /// An SI config (vessel.units): its files hold N and N m, shown in kN and kN m.
  bool si() const { return spec && spec->units.si(); }
  /// What a force column of the files is multiplied by to be shown: N -> kN for SI, else 1.
  double ForceFactor() const { return si() ? 1e-3 : 1.0; }
  /// A force of the spec (the model's units) as the report shows it.
  double ShownModelForce(double v) const {
    return si() ? v * spec->units.force_unit_n * ForceFactor() : v;
  }
  /// The unit of the report's force axes: kN, kN m for the yaw moment; "model units" otherwise.
  std::string ForceUnit(size_t axis) const {
    if (!si()) return "model units";
    return axis < 2 ? "kN" : "kN m";
  }
};

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

/// Costs and other wide-ranging numbers: 6 significant digits.
std::string Sig(double v) { return std::isfinite(v) ? Format("%.6g", v) : "n/a"; }

std::optional<double> NumberAt(const json& j, const json::json_pointer& p) {
  if (!j.contains(p)) return std::nullopt;
  const json& v = j.at(p);
  if (!v.is_number()) return std::nullopt;
  return v.get<double>();
}

std::string TextAt(const json& j, const std::string& key, const std::string& fallback = "") {
  if (!j.is_object() || !j.contains(key)) return fallback;
  const json& v = j.at(key);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return fallback;
  return v.dump();
}

/// The controller as it is named everywhere in the report (sim::ControllerTitle), from the word a
/// results file gives.
std::string ControllerDisplay(const std::string& kind) {
  if (const auto k = sim::ControllerKindNamed(kind)) return sim::ControllerTitle(*k);
  return kind.empty() ? "unknown" : kind;
}

/// A JSON file of the results directory, or why not (kNotFound: the file is missing).
Expected<json> LoadJson(const fs::path& path) {
  if (!fs::exists(path)) {
    return Status(StatusCode::kNotFound, path.filename().string() + " is missing");
  }
  auto text = ReadFile(path.string());
  if (!text.ok()) return IoError(text.status().message());  // there, but unreadable
  json j = json::parse(*text, nullptr, false);
  if (j.is_discarded()) return InvalidArgument(path.filename().string() + " is not valid JSON");
  return j;
}

/// A trajectory file (t, q1..q3, tau1..tau3; tau_cmd and b when written), or why not
/// (kNotFound: the file is missing).
Expected<Trajectory> LoadTrajectoryFile(const fs::path& path) {
  if (!fs::exists(path)) {
    return Status(StatusCode::kNotFound, path.filename().string() + " is missing");
  }
  auto table = CsvTable::Read(path.string());
  if (!table.ok()) return table.status();
  Trajectory tr;
  Status missing;
  auto column = [&](const std::string& name, std::vector<double>& out) {
    auto c = table->Numbers(name);
    if (!c.ok()) {
      missing = c.status();
      return false;
    }
    out = std::move(*c);
    return true;
  };
  if (!column("t", tr.t)) return missing;
  for (size_t i = 0; i < 3; ++i) {
    if (!column("q" + std::to_string(i + 1), tr.q[i])) return missing;
    if (!column("tau" + std::to_string(i + 1), tr.tau[i])) return missing;
  }
  // Optional columns: the commanded force (thruster limits) and b(t).
  for (size_t i = 0; i < 3; ++i) {
    if (auto c = table->Numbers("tau_cmd" + std::to_string(i + 1)); c.ok()) tr.tau_cmd[i] = *c;
    if (auto c = table->Numbers("b" + std::to_string(i + 1)); c.ok()) tr.b[i] = *c;
  }
  if (tr.t.empty()) return InvalidArgument(path.filename().string() + " has no rows");
  return tr;
}

void LoadConfig(Context& ctx) {
  const fs::path path = ctx.dir / "config.textproto";
  if (!fs::exists(path)) {
    ctx.config_problem = "config.textproto is missing";
    return;
  }
  auto text = ReadFile(path.string());
  if (!text.ok()) {
    ctx.config_problem = text.status().message();
    return;
  }
  ctx.config_text = *text;
  auto config = SummariseConfig(*text, path.string());
  if (!config.ok()) {
    ctx.config_problem = config.status().message();
    return;
  }
  ctx.spec = config->episode;
  ctx.config = std::move(*config);
}

void LoadTrajectory(Context& ctx, EpisodeView& e, const std::string& state) {
  auto loaded = LoadTrajectoryFile(ctx.dir / e.trajectory_file);
  if (loaded.ok()) {
    e.trajectory = std::move(*loaded);
    // Into the units the charts show: the heading in degrees, an SI run's forces in kN.
    // (Series say the factor as y_factor.)
    for (double& v : e.trajectory->q[2]) v *= kAxisScale[2];
    const double force = ctx.ForceFactor();
    for (size_t i = 0; i < 3; ++i) {
      for (auto* column : {&e.trajectory->tau[i], &e.trajectory->tau_cmd[i], &e.trajectory->b[i]}) {
        for (double& v : *column) v *= force;
      }
    }
  } else {
    std::string why = loaded.status().message();
    if (state == "interrupted") why += " (the run was interrupted: resume it to finish)";
    if (state == "running") why += " (the run was interrupted or has not finished)";
    e.trajectory_missing = why;
    ctx.missing.push_back(why);
  }
}

// ---------------------------------------------------------------------------------------------
// Charts

std::string Figure(const std::string& caption, const std::string& body,
                   const std::string& extra_class = "") {
  return "<figure" + (extra_class.empty() ? "" : " class=\"" + extra_class + "\"") +
         "><figcaption>" + caption + "</figcaption>\n" + body + "</figure>\n";
}

/// "best: trajectory_best.csv is missing" for the episodes that have no trajectory.
std::string MissingNote(const std::vector<EpisodeView>& episodes) {
  std::string note;
  for (const EpisodeView& e : episodes) {
    if (e.trajectory) continue;
    note += " <span class=\"ref\">(" + EscapeXml(e.label) + ": no data, " +
            EscapeXml(e.trajectory_missing) + ")</span>";
  }
  return note;
}

std::string Emit(Context& ctx, const SvgChart& chart, const std::string& id) {
  ctx.charts[id] = chart.DataJson();
  return chart.Render();
}

std::string NoTrajectories(const std::vector<EpisodeView>& episodes, const std::string& what) {
  std::string why;
  for (const EpisodeView& e : episodes) {
    why += (why.empty() ? "" : "; ") + e.trajectory_missing;
  }
  return MissingBlock(what, "no trajectory to draw (" + why + ")");
}

/// The end of the time window worth drawing: 1.3 x the last time any of `ys` is more than 2 % of
/// its excursion away from its final value, rounded up to a tick; the whole episode when that
/// is most of it or when a series does not end finite.
double ViewEnd(const std::vector<double>& t, const std::vector<const std::vector<double>*>& ys) {
  const double t_end = t.back();
  double last = 0.0;
  for (const std::vector<double>* y : ys) {
    const double final_value = y->back();
    if (!std::isfinite(final_value)) return t_end;
    double excursion = 0.0;
    for (double v : *y) excursion = std::max(excursion, std::abs(v - final_value));
    if (!std::isfinite(excursion)) return t_end;
    for (size_t k = y->size(); k-- > 0;) {
      if (std::abs((*y)[k] - final_value) > 0.02 * excursion) {
        last = std::max(last, t[std::min(k + 1, t.size() - 1)]);
        break;
      }
    }
  }
  const double end = NiceLinearTicks(t.front(), std::max(1.3 * last, t.front() + 1e-6)).hi;
  return end >= 0.7 * t_end ? t_end : end;
}

/// The rows of a trajectory with t <= t_max (a prefix: t is increasing).
size_t RowsUpTo(const std::vector<double>& t, double t_max) {
  size_t n = 0;
  while (n < t.size() && t[n] <= t_max + 1e-9) ++n;
  return n;
}

/// Adds one time series per episode (t, column) up to t_view; returns the caption's note.
std::string AddTimeSeries(SvgChart& chart, const std::vector<EpisodeView>& episodes,
                          const std::string& column, double t_view,
                          const std::vector<double>& (*pick)(const Trajectory&, size_t),
                          size_t axis, double y_factor) {
  double t_end = 0.0;
  // Last to first: the baseline (the dashed reference) is drawn over the tuned curve, not hidden
  // under it (issue 13, item 12).
  for (auto it = episodes.rbegin(); it != episodes.rend(); ++it) {
    const EpisodeView& e = *it;
    if (!e.trajectory) continue;
    const Trajectory& tr = *e.trajectory;
    t_end = std::max(t_end, tr.t.back());
    const size_t n = RowsUpTo(tr.t, t_view);
    const std::vector<double>& y = pick(tr, axis);
    Series s;
    s.name = e.label;
    s.x.assign(tr.t.begin(), tr.t.begin() + static_cast<long>(n));
    s.y.assign(y.begin(), y.begin() + static_cast<long>(n));
    s.colour = e.colour;
    s.dashed = e.dashed;
    s.thinning = Thinning::kMinMax;
    s.y_factor = y_factor;
    s.source = e.trajectory_file;
    s.columns = "t," + column;
    chart.AddSeries(std::move(s));
  }
  if (t_view >= t_end) return "";
  return " <span class=\"ref\">(t \u2264 " + Sig(t_view) + " s of " + Sig(t_end) +
         " s; later all within 2 % of the final value)</span>";
}

const std::vector<double>& PickQ(const Trajectory& tr, size_t i) { return tr.q[i]; }
const std::vector<double>& PickTau(const Trajectory& tr, size_t i) { return tr.tau[i]; }

/// ViewEnd over the episodes' column `axis` (q or tau).
double EpisodesViewEnd(const std::vector<EpisodeView>& episodes,
                       const std::vector<double>& (*pick)(const Trajectory&, size_t),
                       size_t axis) {
  double end = 0.0;
  for (const EpisodeView& e : episodes) {
    if (!e.trajectory) continue;
    end = std::max(end, ViewEnd(e.trajectory->t, {&pick(*e.trajectory, axis)}));
  }
  return end;
}

/// The start times of the disturbance's phases after the first (its step changes), of the
/// episodes' own scenario (a case has its own disturbance) from their metrics; from the config
/// for files written before the metrics held them.
std::vector<double> PhaseChanges(const Context& ctx, const std::vector<EpisodeView>& episodes) {
  std::vector<double> starts;
  for (const EpisodeView& e : episodes) {
    if (!e.metrics.is_object() || !e.metrics.contains("phase_starts_s")) continue;
    for (const json& t : e.metrics["phase_starts_s"]) {
      if (t.is_number() && t.get<double>() > 0.0) starts.push_back(t.get<double>());
    }
    return starts;
  }
  if (!ctx.spec) return starts;
  for (size_t k = 1; k < ctx.spec->disturbance.phases.size(); ++k) {
    starts.push_back(ctx.spec->disturbance.phases[k].start_time_s);
  }
  return starts;
}

/// The episodes' set-point (of their own scenario, as PhaseChanges), if known.
std::optional<std::array<double, 3>> SetpointOf(const Context& ctx,
                                                const std::vector<EpisodeView>& episodes) {
  for (const EpisodeView& e : episodes) {
    if (!e.metrics.is_object() || !e.metrics.contains("setpoint")) continue;
    const json& s = e.metrics["setpoint"];
    if (s.is_array() && s.size() == 3 && s[0].is_number() && s[1].is_number() &&
        s[2].is_number()) {
      return std::array<double, 3>{s[0].get<double>(), s[1].get<double>(), s[2].get<double>()};
    }
  }
  if (!ctx.spec) return std::nullopt;
  const auto& s = ctx.spec->scenario.setpoint;
  return std::array<double, 3>{s[0], s[1], s[2]};
}

/// A time window that also shows what follows the last phase change (issue 13, item 9: a change
/// at 1200 s must not fall beyond a window cut at 600 s): up to 10 % of the episode, at least
/// 60 s, past it.
double CoverPhases(const Context& ctx, const std::vector<EpisodeView>& episodes, double t_view) {
  const std::vector<double> starts = PhaseChanges(ctx, episodes);
  if (starts.empty()) return t_view;
  double t_end = 0.0;
  for (const EpisodeView& e : episodes) {
    if (e.trajectory) t_end = std::max(t_end, e.trajectory->t.back());
  }
  const double wanted = starts.back() + std::max(60.0, 0.1 * t_end);
  return std::max(t_view, std::min(t_end, wanted));
}

void MarkPhases(const Context& ctx, const std::vector<EpisodeView>& episodes, SvgChart& chart) {
  const std::vector<double> starts = PhaseChanges(ctx, episodes);
  for (size_t k = 0; k < starts.size(); ++k) {
    chart.AddVerticalLine({starts[k], "phase " + std::to_string(k + 2)});
  }
}

/// The figure of q_{axis+1} over time for the episodes (with the set-point); `size` gives its
/// width and height. any: some episode has a trajectory (otherwise the figure says why none).
std::string PositionFigure(Context& ctx, const std::vector<EpisodeView>& episodes, size_t axis,
                           const std::string& id, const std::string& caption, bool any,
                           const ChartOptions& size) {
  const std::string key = kAxisKeys[axis];
  if (!any) return Figure(EscapeXml(caption), NoTrajectories(episodes, "chart " + key));
  ChartOptions o = size;
  o.id = id;
  o.title = caption + " over time";
  o.x.label = "t [s]";
  o.y.label = std::string(kAxisNames[axis]) + " [" + kAxisUnits[axis] + "]";
  const double t_view = CoverPhases(ctx, episodes, EpisodesViewEnd(episodes, PickQ, axis));
  o.x.min = 0.0;
  o.x.max = t_view;
  SvgChart chart(o);
  const std::string note =
      AddTimeSeries(chart, episodes, key, t_view, PickQ, axis, kAxisScale[axis]);
  MarkPhases(ctx, episodes, chart);
  if (const auto setpoint = SetpointOf(ctx, episodes)) {
    chart.AddReferenceLine({(*setpoint)[axis] * kAxisScale[axis], "set-point"});
  }
  return Figure(EscapeXml(caption) + note + MissingNote(episodes), Emit(ctx, chart, o.id));
}

/// b(t), the environmental load (issue 13, item 9); it does not depend on the gains, so one
/// episode's columns are drawn. Nothing when b is zero throughout (calm water).
void DisturbanceChart(HtmlPage& page, Context& ctx, const std::vector<EpisodeView>& episodes) {
  const EpisodeView* from = nullptr;
  for (const EpisodeView& e : episodes) {
    if (e.trajectory && !e.trajectory->b[0].empty()) from = &e;
  }
  if (from == nullptr) return;
  const Trajectory& tr = *from->trajectory;
  bool loaded = false;
  for (const auto& column : tr.b) {
    for (double v : column) loaded = loaded || v != 0.0;
  }
  if (!loaded) return;
  page.Raw("<h2>Disturbance b(t) <span class=\"ref\">earth frame, the environmental load on the "
           "vessel (paper Eq. 1), the same for every gain set</span></h2>\n");
  ChartOptions o;
  o.id = "chart-disturbance";
  o.title = "The disturbance b(t) over time";
  o.x.label = "t [s]";
  o.y.label = ctx.si() ? "b [kN, kN m]" : "b [model units]";
  o.width = 1180;
  o.height = 300;
  o.x.min = 0.0;
  o.x.max = tr.t.back();
  SvgChart chart(o);
  const char* names[3] = {"b1 (x force)", "b2 (y force)", "b3 (yaw moment)"};
  for (size_t i = 0; i < 3; ++i) {
    Series s;
    s.name = names[i];
    s.x = tr.t;
    s.y = tr.b[i];
    s.colour = static_cast<int>(i) + 2;
    s.thinning = Thinning::kMinMax;
    s.source = from->trajectory_file;
    s.columns = "t,b" + std::to_string(i + 1);
    s.y_factor = ctx.ForceFactor();
    chart.AddSeries(std::move(s));
  }
  MarkPhases(ctx, episodes, chart);
  page.Raw(Figure("b(t) = (b<sub>1</sub>, b<sub>2</sub>, b<sub>3</sub>)", Emit(ctx, chart, o.id),
                  "wide"));
}

void TimeHistoryCharts(HtmlPage& page, Context& ctx, const std::vector<EpisodeView>& episodes,
                       const std::string& figures_ref) {
  bool any = false;
  for (const EpisodeView& e : episodes) any = any || e.trajectory.has_value();
  page.Raw("<h2>Time histories <span class=\"ref\">" + EscapeXml(figures_ref) + "</span></h2>\n");
  page.Raw("<div class=\"grid2\">\n");
  for (size_t i = 0; i < 3; ++i) {
    const std::string key = kAxisKeys[i];
    const std::string caption = std::string(key) + ": " +
                                (i < 2 ? std::string("position ") + kAxisNames[i]
                                       : std::string("heading \u03c8 (yaw angle)"));
    page.Raw(PositionFigure(ctx, episodes, i, "chart-" + key, caption, any, ChartOptions{}));
  }

  // The x-y path (Fig. 11).
  const std::string path_caption = "Path in the x-y plane (q1-q2)";
  if (!any) {
    page.Raw(Figure(EscapeXml(path_caption), NoTrajectories(episodes, "chart path")));
  } else {
    ChartOptions o;
    o.id = "chart-path";
    o.title = "The ship's path in the x-y plane";
    o.x.label = "x [m]";
    o.y.label = "y [m]";
    o.equal_aspect = true;
    SvgChart chart(o);
    std::optional<std::pair<double, double>> start;
    for (auto it = episodes.rbegin(); it != episodes.rend(); ++it) {
      const EpisodeView& e = *it;
      if (!e.trajectory) continue;
      Series s;
      s.name = e.label;
      s.x = e.trajectory->q[0];
      s.y = e.trajectory->q[1];
      s.colour = e.colour;
      s.dashed = e.dashed;
      s.thinning = Thinning::kPath;
      s.source = e.trajectory_file;
      s.columns = "q1,q2";
      if (!start) start = std::pair{s.x.front(), s.y.front()};
      chart.AddSeries(std::move(s));
    }
    if (start) chart.AddMarker({start->first, start->second, "start", MarkerShape::kCircle});
    if (const auto setpoint = SetpointOf(ctx, episodes)) {
      chart.AddMarker({(*setpoint)[0], (*setpoint)[1], "set-point", MarkerShape::kCross});
    }
    page.Raw(Figure(EscapeXml(path_caption) + " <span class=\"ref\">(equal scales)</span>" +
                        MissingNote(episodes),
                    Emit(ctx, chart, o.id)));
  }
  page.Raw("</div>\n");

  // Control forces.
  page.Raw(
      "<h2>Control forces \u03c4 <span class=\"ref\">body frame, " +
      std::string(ctx.si() ? "in kN and kN m" : "in the model's scaled units") +
      "</span></h2>\n<div class=\"grid3\">\n");
  for (size_t i = 0; i < 3; ++i) {
    const std::string key = "tau" + std::to_string(i + 1);
    const std::string caption =
        "\u03c4" + std::to_string(i + 1) + ": " + kForceNames[i];
    if (!any) {
      page.Raw(Figure(EscapeXml(caption), NoTrajectories(episodes, "chart " + key)));
      continue;
    }
    ChartOptions o;
    o.id = "chart-" + key;
    o.title = caption + " over time";
    o.x.label = "t [s]";
    o.y.label = "\u03c4" + std::to_string(i + 1) + " [" + ctx.ForceUnit(i) + "]";
    o.width = 400;
    o.height = 300;
    const double t_view = CoverPhases(ctx, episodes, EpisodesViewEnd(episodes, PickTau, i));
    o.x.min = 0.0;
    o.x.max = t_view;
    SvgChart chart(o);
    const std::string note =
        AddTimeSeries(chart, episodes, key, t_view, PickTau, i, ctx.ForceFactor());
    // Thruster limits (issue 13, item 9): the limit, and what the controller asked for where it
    // differs from what the thrusters gave (the last episode's: the best or the compared one).
    const double limit =
        ctx.spec ? ctx.ShownModelForce(ctx.spec->thrusters.max_force[static_cast<int>(i)]) : 0.0;
    if (limit > 0.0) {
      chart.AddReferenceLine({limit, "thruster limit"});
      chart.AddReferenceLine({-limit, ""});
      for (auto e = episodes.rbegin(); e != episodes.rend(); ++e) {
        if (!e->trajectory || e->trajectory->tau_cmd[i].empty()) continue;
        const Trajectory& tr = *e->trajectory;
        const size_t n = RowsUpTo(tr.t, t_view);
        Series s;
        s.name = e->label + " commanded";
        s.x.assign(tr.t.begin(), tr.t.begin() + static_cast<long>(n));
        s.y.assign(tr.tau_cmd[i].begin(), tr.tau_cmd[i].begin() + static_cast<long>(n));
        s.colour = 2;
        s.dashed = true;
        s.thinning = Thinning::kMinMax;
        s.source = e->trajectory_file;
        s.columns = "t,tau_cmd" + std::to_string(i + 1);
        s.y_factor = ctx.ForceFactor();
        chart.AddSeries(std::move(s));
        break;
      }
    }
    MarkPhases(ctx, episodes, chart);
    page.Raw(Figure(EscapeXml(caption) + note + MissingNote(episodes), Emit(ctx, chart, o.id)));
  }
  page.Raw("</div>\n<p class=\"subtitle\">\u03c4 = (\u03c4<sub>1</sub>, \u03c4<sub>2</sub>, "
           "\u03c4<sub>3</sub>): the surge force, sway force and yaw moment the controller "
           "commands, in the body frame and " +
           std::string(ctx.si() ? "kN (kN m for the moment)"
                                : "the units of the paper's scaled vessel model") +
           ". Long "
           "series are thinned to the lowest and highest value of each pixel column, so no peak "
           "is lost; the effort \u222b\u03c4<sup>T</sup>\u03c4 dt is in the step-metrics table."
           "</p>\n");
  DisturbanceChart(page, ctx, episodes);
}

// ---------------------------------------------------------------------------------------------
// Tables

struct MetricRow {
  std::string label;
  std::string pointer;  ///< inside an episode's metrics object
  const char* format;
  bool lower_is_better;
  double scale = 1.0;  ///< shown = stored x scale (radians shown in degrees)
};

std::string Cell(const json& data, const std::string& pointer, const char* format,
                 double scale = 1.0) {
  auto v = NumberAt(data, json::json_pointer(pointer));
  if (v) *v *= scale;
  const std::string text = v ? (std::string(format) == "sig" ? Sig(*v) : Format(format, *v))
                             : std::string("n/a");
  // data-factor: the cell shows the data's value times it (radians in degrees).
  const std::string factor = scale == 1.0 ? "" : " data-factor=\"" + Format("%.17g", scale) + "\"";
  return "<td class=\"num\" data-key=\"" + EscapeXml(pointer) + "\"" + factor + ">" + text +
         "</td>";
}

void StepMetricsTable(HtmlPage& page, const json& data, const std::vector<EpisodeView>& episodes,
                      const std::string& table_ref) {
  page.Raw("<h2>Step metrics <span class=\"ref\">" + EscapeXml(table_ref) + "</span></h2>\n");
  bool any = false;
  for (const EpisodeView& e : episodes) any = any || e.metrics.is_object();
  if (!any) {
    page.Raw(MissingBlock("step metrics", "metrics.json is missing or holds no episode"));
    return;
  }
  const bool compare = episodes.size() == 2;
  page.Raw("<table class=\"metrics\" id=\"step-metrics\">\n<thead><tr><th>axis</th><th>metric</th>");
  for (const EpisodeView& e : episodes) {
    page.Raw("<th class=\"num\"><span class=\"swatch\" style=\"background:" +
             PaletteColour(e.colour) + "\"></span>" + EscapeXml(e.label) + "</th>");
  }
  if (compare) page.Raw("<th class=\"num\">improvement [%]</th>");
  page.Raw("</tr></thead>\n<tbody>\n");

  auto row = [&](const std::string& group, const MetricRow& m) {
    page.Raw("<tr><th>" + group + "</th><td>" + EscapeXml(m.label) + "</td>");
    for (const EpisodeView& e : episodes) {
      page.Raw(Cell(data, "/episodes/" + e.key + m.pointer, m.format, m.scale));
    }
    if (compare) {
      const std::string from = "/episodes/" + episodes[0].key + m.pointer;
      const std::string to = "/episodes/" + episodes[1].key + m.pointer;
      const auto a = NumberAt(data, json::json_pointer(from));
      const auto b = NumberAt(data, json::json_pointer(to));
      std::string text = "\u2014";
      std::string cls = "num";
      if (m.lower_is_better && a && b && *a != 0.0) {
        const double improvement = (*a - *b) / std::abs(*a) * 100.0;
        text = Format("%+.1f", improvement);
        if (improvement > 0.05) cls += " better";
        if (improvement < -0.05) cls += " worse";
      }
      page.Raw("<td class=\"" + cls + "\" data-improvement-from=\"" + EscapeXml(from) +
               "\" data-improvement-to=\"" + EscapeXml(to) + "\">" + text + "</td>");
    }
    page.Raw("</tr>\n");
  };
  for (size_t i = 0; i < 3; ++i) {
    const std::string axis = kAxisKeys[i];
    const std::string group = axis + " <span class=\"ref\">" + kAxisNames[i] + " [" +
                              kAxisUnits[i] + "]</span>";
    const std::string p = "/axes/" + axis;
    row(group, {"rise time [s]", p + "/rise_time_s", "%.2f", true});
    row("", {"settling time (2 %) [s]", p + "/settling_time_s", "%.2f", true});
    row("", {"overshoot [%]", p + "/overshoot_pct", "%.2f", true});
    row("", {"undershoot [%]", p + "/undershoot_pct", "%.2f", true});
    row("", {"final value [" + std::string(kAxisUnits[i]) + "]", p + "/final_value", "%.3g",
             false, kAxisScale[i]});
  }
  // The DP footprint once settled (issue 13, item 8): what station keeping is judged by.
  row("footprint <span class=\"ref\">after settling</span>",
      {"from t [s]", "/footprint/from_s", "%.1f", false});
  row("", {"mean position error [m]", "/footprint/mean_position_error_m", "%.3g", true});
  row("", {"max position error [m]", "/footprint/max_position_error_m", "%.3g", true});
  row("", {"95 % radius [m]", "/footprint/radius95_m", "%.3g", true});
  row("", {"mean heading error [deg]", "/footprint/mean_heading_error_rad", "%.3g", true,
           kAxisScale[2]});
  row("", {"max heading error [deg]", "/footprint/max_heading_error_rad", "%.3g", true,
           kAxisScale[2]});
  row("cost", {"ISE \u222be\u1d40e dt", "/ise", "sig", true});
  row("", {"IAE", "/iae", "sig", true});
  row("", {"ITAE", "/itae", "sig", true});
  row("", {"effort \u222b\u03c4\u1d40\u03c4 dt", "/effort", "sig", true});
  // The config's constraints (issue 16): each measure against its max, and the total violation
  // (0 = feasible; Deb's rules rank by it).
  // (metrics.json is a file a person may have edited: every part is checked before it is read.)
  for (const EpisodeView& e : episodes) {
    if (!e.metrics.is_object() || !e.metrics.contains("constraints")) continue;
    const json& constraints = e.metrics.at("constraints");
    if (!constraints.is_object() || !constraints.contains("measures") ||
        !constraints.at("measures").is_array()) {
      continue;
    }
    const json& measures = constraints.at("measures");
    for (size_t k = 0; k < measures.size(); ++k) {
      const json& m = measures[k];
      std::string label = TextAt(m, "kind", "?");
      if (m.is_object() && m.contains("axis")) label += " " + TextAt(m, "axis");
      const auto max = NumberAt(m, "/max"_json_pointer);
      label += " \u2264 " + (max ? Sig(*max) : std::string("?"));
      row(k == 0 ? "constraints <span class=\"ref\">binding: within 1 % or over</span>" : "",
          {label, "/constraints/measures/" + std::to_string(k) + "/value", "%.4g", true});
    }
    row("", {"total violation (0 = feasible)", "/constraints/violation", "%.4g", true});
    break;
  }
  page.Raw("</tbody>\n</table>\n");
  if (compare) {
    page.Raw("<p class=\"subtitle\">Improvement = (" + EscapeXml(episodes[0].label) + " \u2212 " +
             EscapeXml(episodes[1].label) + ") / |" + EscapeXml(episodes[0].label) +
             "| \u00d7 100: positive means lower (better) with " + EscapeXml(episodes[1].label) +
             "; a higher effort shows as negative. n/a: the metric is undefined (never settled, "
             "or no step: an axis that starts within 0.1 m / 0.01 rad of its set-point has no "
             "step response, and its footprint is what counts).</p>\n");
  }
}

// A run's two episodes, the baseline (the config's gains) and the best, of the case whose
// trajectory files end in `suffix` ("" for the first case, "_case<k>" for case k).
std::vector<EpisodeView> BaselineAndBest(const std::string& suffix) {
  std::vector<EpisodeView> episodes(2);
  episodes[0].key = "baseline";
  episodes[0].label = "baseline (config gains)";
  episodes[0].colour = 1;
  episodes[0].dashed = true;
  episodes[0].trajectory_file = "trajectory_baseline" + suffix + ".csv";
  episodes[1].key = "best";
  episodes[1].label = "PSO best";
  episodes[1].colour = 0;
  episodes[1].trajectory_file = "trajectory_best" + suffix + ".csv";
  return episodes;
}

// A run with several cases (issue 13, item 5): each case's cost with the baseline and the best
// gains, the aggregate both are scored by, and each further case's positions over time (the
// first case has the full time histories below).
void CasesSection(HtmlPage& page, Context& ctx, const json& metrics, const std::string& state) {
  const json& cases = metrics["cases"];
  page.Raw("<h2>Cases <span class=\"ref\">each candidate is scored over all of them</span></h2>\n"
           "<table id=\"cases\"><thead><tr><th>case</th><th class=\"num\">weight</th>"
           "<th class=\"num\">baseline ISE</th><th class=\"num\">PSO best ISE</th>"
           "<th class=\"num\">improvement</th></tr></thead><tbody>\n");
  // As the step-metrics table and the card: positive means lower (better) than the baseline.
  auto change = [](std::optional<double> base, std::optional<double> best) {
    return base && best && *base != 0.0
               ? Format("%+.1f %%", (*base - *best) / std::abs(*base) * 100.0)
               : std::string("n/a");
  };
  for (size_t k = 0; k < cases.size(); ++k) {
    const std::string at = "/metrics/cases/" + std::to_string(k);
    const json& c = cases[k];
    page.Raw("<tr><th>" + EscapeXml(TextAt(c, "name")) + "</th><td class=\"num\">" +
             Sig(NumberAt(c, "/weight"_json_pointer).value_or(1.0)) + "</td>" +
             "<td class=\"num\" data-key=\"" + at + "/baseline/cost\">" +
             Sig(NumberAt(c, "/baseline/cost"_json_pointer).value_or(NAN)) + "</td>" +
             "<td class=\"num\" data-key=\"" + at + "/best/cost\">" +
             Sig(NumberAt(c, "/best/cost"_json_pointer).value_or(NAN)) + "</td><td class=\"num\">" +
             change(NumberAt(c, "/baseline/cost"_json_pointer),
                    NumberAt(c, "/best/cost"_json_pointer)) +
             "</td></tr>\n");
  }
  const auto base = NumberAt(metrics, "/aggregate/baseline"_json_pointer);
  const auto best = NumberAt(metrics, "/aggregate/best"_json_pointer);
  page.Raw("<tr class=\"aggregate\"><th>" + EscapeXml(TextAt(metrics["aggregate"], "aggregation")) +
           " (the cost)</th><td></td>"
           "<td class=\"num\" data-key=\"/metrics/aggregate/baseline\">" +
           Sig(base.value_or(NAN)) +
           "</td><td class=\"num\" data-key=\"/metrics/aggregate/best\">" +
           Sig(best.value_or(NAN)) + "</td><td class=\"num\">" + change(base, best) +
           "</td></tr>\n</tbody></table>\n");
  for (size_t k = 1; k < cases.size(); ++k) {
    std::vector<EpisodeView> episodes = BaselineAndBest("_case" + std::to_string(k));
    for (EpisodeView& e : episodes) {
      e.metrics = cases[k][e.key];
      LoadTrajectory(ctx, e, state);
    }
    const std::string name = TextAt(cases[k], "name");
    page.Raw("<h3>Case " + EscapeXml(name) + "</h3>\n<div class=\"grid3\">\n");
    ChartOptions small;
    small.width = 400;
    small.height = 300;
    const bool any = episodes[0].trajectory || episodes[1].trajectory;
    for (size_t i = 0; i < 3; ++i) {
      const std::string key = kAxisKeys[i];
      page.Raw(PositionFigure(ctx, episodes, i, "chart-case" + std::to_string(k) + "-" + key,
                              name + ": " + key, any, small));
    }
    page.Raw("</div>\n");
  }
}

std::string Row(const std::string& key, const std::string& value_html) {
  return "<tr><th>" + EscapeXml(key) + "</th><td>" + value_html + "</td></tr>\n";
}

void ConfigSection(HtmlPage& page, const Context& ctx) {
  page.Raw("<h2>Configuration <span class=\"ref\">config.textproto</span></h2>\n");
  if (ctx.config_text.empty()) {
    page.Raw(MissingBlock("config", ctx.config_problem));
    return;
  }
  if (!ctx.config_problem.empty()) {
    page.Raw("<p class=\"subtitle\">" + EscapeXml(ctx.config_problem) + "</p>\n");
  }
  page.Raw("<pre class=\"config\" id=\"config-text\">" + EscapeXml(ctx.config_text) + "</pre>\n");
}

std::string Card(const std::string& label, const std::string& value, const std::string& detail,
                 const std::string& id) {
  return "<div class=\"card\" id=\"" + id + "\"><div class=\"label\">" + EscapeXml(label) +
         "</div><div class=\"value\">" + EscapeXml(value) + "</div><div class=\"detail\">" +
         EscapeXml(detail) + "</div></div>\n";
}

// ---------------------------------------------------------------------------------------------
// A tuning run

// What a run report is drawn from: best.json (an empty object when it is missing), metrics.json
// (written when the run finishes) and the baseline and best episodes of the first case.
struct RunFiles {
  const json& best;
  std::optional<json> metrics;
  std::string metrics_problem;  ///< why there is no metrics.json
  std::string state;            ///< best.json "state"
  int cases = 1;                ///< the run's cases (metrics.json "cases"; 1 before it had them)
  std::vector<EpisodeView> episodes;
};

RunFiles LoadRunFiles(Context& ctx, const json& best) {
  RunFiles run{best, std::nullopt, "", TextAt(best, "state"), 1, BaselineAndBest("")};
  if (auto metrics = LoadJson(ctx.dir / "metrics.json"); metrics.ok()) {
    run.metrics = std::move(*metrics);
  } else {
    run.metrics_problem = metrics.status().message();
    ctx.missing.push_back(run.metrics_problem);
  }
  const json* metrics = run.metrics ? &*run.metrics : nullptr;
  if (metrics != nullptr && metrics->contains("cases") && (*metrics)["cases"].is_array()) {
    run.cases = static_cast<int>((*metrics)["cases"].size());
  }
  for (EpisodeView& e : run.episodes) {
    if (metrics != nullptr && metrics->contains(e.key)) e.metrics = metrics->at(e.key);
    LoadTrajectory(ctx, e, run.state);
  }
  return run;
}

// The title bar: the controller, the run id and the directory; the best.json problem if any.
void RunHeader(HtmlPage& page, const Context& ctx, const RunFiles& run,
               const std::string& best_problem) {
  const std::string run_id = TextAt(run.best, "run_id", ctx.dir.filename().string());
  std::string controller_kind = TextAt(run.best, "controller");
  if (controller_kind.empty() && run.episodes[1].metrics.is_object()) {
    controller_kind = TextAt(run.episodes[1].metrics, "controller");
  }
  page.Raw("<header class=\"top\"><div><h1>PSO tuning of the DP controller</h1>"
           "<div class=\"subtitle\">Controller: <strong id=\"controller\">" +
           EscapeXml(ControllerDisplay(controller_kind)) + "</strong> \u00b7 " +
           EscapeXml(std::to_string(static_cast<int>(run.episodes.size()))) +
           " episodes: the config's gains (baseline) and the best gains found</div></div>"
           "<div class=\"run-id\">run " + EscapeXml(run_id) + "<br/>" +
           EscapeXml(ctx.dir.string()) + "</div></header>\n");
  if (controller_kind == "original") {
    const std::string note = ControllerDisplay(controller_kind) + ": " +
                             sim::ControllerDescription(sim::ControllerKind::kOriginal, true);
    page.Raw("<p class=\"subtitle\">" + EscapeXml(note) + "</p>\n");
  }
  if (!best_problem.empty()) page.Raw(MissingBlock("best.json", best_problem));
}

// The summary cards: the best cost against the baseline, iterations, stop, counters, time, seed.
void SummaryCards(HtmlPage& page, const Context& ctx, const RunFiles& run) {
  const json& best = run.best;
  // The baseline is scored as the best is (every case, the run's aggregation): metrics.json
  // "aggregate"; a run written before it had one case, whose cost it is.
  const auto best_cost = NumberAt(best, "/cost"_json_pointer);
  const bool has_aggregate = run.metrics && run.metrics->contains("aggregate");
  const auto baseline_cost = has_aggregate
                                 ? NumberAt(*run.metrics, "/aggregate/baseline"_json_pointer)
                                 : NumberAt(run.episodes[0].metrics, "/cost"_json_pointer);
  const std::string cost_label =
      run.cases > 1 ? "best " + TextAt(best, "aggregation", "mean") + " ISE of " +
                          std::to_string(run.cases) + " cases"
                    : std::string("best ISE");
  std::string improvement;
  if (best_cost && baseline_cost && *baseline_cost != 0.0) {
    // The sign of the step-metrics table's improvement column (issue 13, item 12): positive
    // means lower (better) than the baseline.
    improvement = Format("improvement %+.1f %% vs baseline ",
                         (*baseline_cost - *best_cost) / std::abs(*baseline_cost) * 100.0) +
                  Sig(*baseline_cost);
  }
  int max_iterations = 0;
  if (ctx.config) max_iterations = ctx.config->max_iterations;
  const std::string iterations = TextAt(best, "iterations", "?");
  const std::string stop = TextAt(best, "stop_detail", TextAt(best, "stop_reason", "?"));
  page.Raw("<div class=\"cards\">\n");
  page.Raw(Card(cost_label, best_cost ? Sig(*best_cost) : "n/a", improvement, "card-cost"));
  page.Raw(Card("iterations", iterations,
                max_iterations > 0 ? "of at most " + std::to_string(max_iterations) : "",
                "card-iterations"));
  page.Raw(Card("stop reason", stop, "state: " + TextAt(best, "state", "?"), "card-stop"));
  // The README's counters: candidate evaluations; episodes (x cases), from the cache, simulated.
  page.Raw(Card("candidate evaluations", TextAt(best, "evaluations", "?"),
                TextAt(best, "episodes", "?") + " episodes: " + TextAt(best, "cache_hits", "?") +
                    " from the cache, " + TextAt(best, "simulated", "?") + " simulated",
                "card-evaluations"));
  const auto elapsed = NumberAt(best, "/elapsed_s"_json_pointer);
  page.Raw(Card("elapsed", elapsed ? Format("%.2f s", *elapsed) : "n/a",
                TextAt(best, "evaluator"), "card-elapsed"));
  page.Raw(Card("seed", TextAt(best, "seed", "?"), "", "card-seed"));
  page.Raw("</div>\n");
}

// Gains on a bound of the search box (issue 13, item 7): the box chose them, say so up front.
void AtBoundsWarning(HtmlPage& page, const json& best) {
  if (!best.contains("at_bounds") || !best["at_bounds"].is_object() || best["at_bounds"].empty()) {
    return;
  }
  std::string which;
  for (const auto& [name, side] : best["at_bounds"].items()) {
    which += (which.empty() ? "" : ", ") + EscapeXml(name) + " (" +
             EscapeXml(side.is_string() ? side.get<std::string>() : "?") + ")";
  }
  page.Raw("<p class=\"warning\" id=\"at-bounds\"><b>Gains on the search bounds:</b> " + which +
           ". The box, not the physics, chose them: widen <code>search[].lower/upper</code>, "
           "or make large gains cost something (an effort objective, thruster limits, "
           "constraints). See "
           "docs/optimizer.md, \u201cGains on the bounds\u201d.</p>\n");
}

// A CSV of the results directory, or why not (kNotFound: the file is missing).
Expected<CsvTable> LoadCsv(const fs::path& path) {
  if (!fs::exists(path)) {
    return Status(StatusCode::kNotFound, path.filename().string() + " is missing");
  }
  return CsvTable::Read(path.string());
}

// history.csv's columns as the convergence chart draws them.
struct History {
  std::vector<double> iteration, best_cost, mean_cost;
  /// optimizer.islands > 1: each island's best (columns island<j>_best_cost), by column name.
  std::vector<std::pair<std::string, std::vector<double>>> island_best;
};

Expected<History> HistoryOf(const CsvTable& table) {
  auto iteration = table.Numbers("iteration");
  auto best = table.Numbers("best_cost");
  auto mean = table.Numbers("mean_cost");
  if (!iteration.ok()) return iteration.status();
  if (!best.ok()) return best.status();
  if (!mean.ok()) return mean.status();
  if (iteration->empty()) return Status(StatusCode::kNotFound, "history.csv has no iterations yet");
  History history{std::move(*iteration), std::move(*best), std::move(*mean), {}};
  for (const std::string& col : table.header()) {
    if (col.rfind("island", 0) != 0 || col.size() < 16 ||
        col.compare(col.size() - 10, 10, "_best_cost") != 0) {
      continue;
    }
    if (auto column = table.Numbers(col); column.ok()) {
      history.island_best.emplace_back(col, *column);
    }
  }
  return history;
}

// Convergence (Fig. 7): best and mean cost per iteration, linear and log views; with islands each
// island's best. Every column of history.csv goes into the embedded data.
void ConvergenceSection(HtmlPage& page, Context& ctx, json& data) {
  page.Raw("<h2>Convergence <span class=\"ref\">(paper Fig. 7)</span></h2>\n");
  const auto table = LoadCsv(ctx.dir / "history.csv");
  if (table.ok()) {
    json columns = json::object();
    for (const std::string& col : table->header()) columns[col] = *table->Numbers(col);
    data["history"] = columns;
  }
  const auto history = table.ok() ? HistoryOf(*table) : Expected<History>(table.status());
  if (!history.ok()) {
    const std::string& problem = history.status().message();
    ctx.missing.push_back(problem);
    page.Raw(Figure("Best and mean cost per iteration",
                    MissingBlock("convergence chart", problem)));
    return;
  }
  const History& h = *history;
  std::string views;
  for (const AxisScale scale : {AxisScale::kLinear, AxisScale::kLog}) {
    const bool log = scale == AxisScale::kLog;
    ChartOptions o;
    o.id = log ? "chart-cost-log" : "chart-cost-linear";
    o.title = std::string("Best and mean cost per iteration") + (log ? " (log scale)" : "");
    o.width = 1160;
    o.height = 360;
    o.x.label = "iteration";
    o.y.label = "cost: ISE \u222be\u1d40e dt [m\u00b2 s]";
    o.y.scale = scale;
    o.x.min = 0.0;
    SvgChart chart(o);
    chart.AddSeries({.name = "best cost (global best)",
                     .x = h.iteration,
                     .y = h.best_cost,
                     .colour = 0,
                     .source = "history.csv",
                     .columns = "iteration,best_cost"});
    // history.csv's mean_cost: over the candidates that ran to the end (a pruned or failed
    // candidate's cost is a bound or inf, not a cost; docs/pruning.md).
    chart.AddSeries(
        {.name = h.island_best.empty()
                     ? "mean cost of the candidates that ran to the end"
                     : "mean cost (the islands' means of their candidates that ran to the end)",
         .x = h.iteration,
         .y = h.mean_cost,
         .colour = 1,
         .dashed = true,
         .source = "history.csv",
         .columns = "iteration,mean_cost"});
    for (std::size_t j = 0; j < h.island_best.size(); ++j) {
      const std::string& col = h.island_best[j].first;
      chart.AddSeries({.name = "best of " + col.substr(0, col.size() - 10),
                       .x = h.iteration,
                       .y = h.island_best[j].second,
                       .colour = 2 + static_cast<int>(j),
                       .source = "history.csv",
                       .columns = "iteration," + col});
    }
    views += "<div class=\"view-" + std::string(log ? "log" : "linear") + "\">" +
             Emit(ctx, chart, o.id) + "</div>\n";
  }
  page.Raw("<figure class=\"wide\"><input type=\"checkbox\" class=\"logtoggle\" id=\"cost-log\""
           " checked=\"checked\"/><label class=\"toggle-control\" for=\"cost-log\">log scale"
           "</label><figcaption>Best and mean cost per iteration</figcaption>\n" +
           views + "</figure>\n");
}

// An objective's axis label, with its unit.
std::string ObjectiveAxisLabel(const std::string& objective, bool si) {
  if (objective == "ise") return "ISE \u222be\u1d40e dt [m\u00b2 s]";
  if (objective == "iae") return "IAE \u222b\u03a3|e\u1d62| dt [m s]";
  if (objective == "itae") return "ITAE \u222bt\u03a3|e\u1d62| dt [m s\u00b2]";
  if (objective == "effort") {
    return std::string("effort \u222b\u03c4\u1d40\u03c4 dt [") + (si ? "N\u00b2 s" : "model units") +
           "]";
  }
  return objective;
}

// A multi-objective run's front (pareto.csv): the first objective against the second, with
// best.json's pick marked. Nothing for a single-objective run (no pareto.csv).
void ParetoSection(HtmlPage& page, Context& ctx, const json& best) {
  const fs::path pareto_path = ctx.dir / "pareto.csv";
  if (!fs::exists(pareto_path)) return;
  page.Raw("<h2>Pareto front <span class=\"ref\">(multi-objective run; the paper's "
           "future work)</span></h2>\n");
  auto pareto = CsvTable::Read(pareto_path.string());
  const std::vector<std::string> header =
      pareto.ok() ? pareto->header() : std::vector<std::string>{};
  if (!pareto.ok() || header.size() < 3) {
    const std::string problem =
        pareto.ok() ? "pareto.csv has fewer than two objectives" : pareto.status().message();
    ctx.missing.push_back(problem);
    page.Raw(Figure("Pareto front", MissingBlock("Pareto front", problem)));
    return;
  }
  // The objectives are the last columns: as many as best.json's "objectives" lists (2 here).
  const std::string fx = header[header.size() - 2], fy = header[header.size() - 1];
  auto xs = pareto->Numbers(fx);
  auto ys = pareto->Numbers(fy);
  ChartOptions o;
  o.id = "chart-pareto";
  o.title = "Pareto front: " + fx + " against " + fy;
  o.width = 1160;
  o.height = 380;
  o.x.label = ObjectiveAxisLabel(fx, ctx.si());
  o.y.label = ObjectiveAxisLabel(fy, ctx.si());
  o.y.scale = AxisScale::kLog;
  SvgChart chart(o);
  if (xs.ok() && ys.ok()) {
    chart.AddSeries({.name = "non-dominated gain sets",
                     .x = *xs,
                     .y = *ys,
                     .kind = SeriesKind::kPoints,
                     .colour = 2,
                     .source = "pareto.csv",
                     .columns = fx + "," + fy});
    if (const auto pick_x = NumberAt(best, "/cost"_json_pointer)) {
      for (size_t i = 0; i < xs->size(); ++i) {
        if ((*xs)[i] == *pick_x) {
          chart.AddMarker({(*xs)[i], (*ys)[i], "best.json's pick", MarkerShape::kCross});
          break;
        }
      }
    }
  }
  page.Raw(Figure(std::to_string(pareto->rows()) + " non-dominated gain sets (pareto.csv); "
                  "`dptune best --dir DIR --weights w1,w2` picks one by weight",
                  Emit(ctx, chart, o.id), "wide"));
}

// The gains: each one's search range, the baseline's value and the best's.
void GainsTable(HtmlPage& page, const Context& ctx, const RunFiles& run) {
  const json& best = run.best;
  page.Raw("<h2>Gains</h2>\n");
  std::vector<std::string> names;
  if (best.contains("gains") && best.at("gains").is_object()) {
    for (auto& [name, value] : best.at("gains").items()) names.push_back(name);
  }
  if (names.empty()) {
    page.Raw(MissingBlock("gains", "best.json holds no gains"));
    return;
  }
  page.Raw("<table id=\"gains\"><thead><tr><th>gain</th><th class=\"num\">search range</th>"
           "<th class=\"num\">baseline</th><th class=\"num\">PSO best</th></tr></thead><tbody>\n");
  for (const std::string& name : names) {
    std::string range = "\u2014";
    if (ctx.config) {
      for (const SearchParameter& s : ctx.config->search) {
        if (s.name == name) range = "[" + Sig(s.lower) + ", " + Sig(s.upper) + "]";
      }
    }
    const auto base = NumberAt(run.episodes[0].metrics, json::json_pointer("/gains/" + name));
    const auto b = NumberAt(best, json::json_pointer("/gains/" + name));
    page.Raw("<tr><th>" + EscapeXml(name) + "</th><td class=\"num\">" + range +
             "</td><td class=\"num\" data-key=\"/episodes/baseline/gains/" + EscapeXml(name) +
             "\">" + (base ? Format("%.6g", *base) : "n/a") +
             "</td><td class=\"num\" data-key=\"/best/gains/" + EscapeXml(name) + "\">" +
             (b ? Format("%.6g", *b) : "n/a") + "</td></tr>\n");
  }
  page.Raw("</tbody></table>\n");
}

// The run's facts, from best.json: the known keys first, named for a reader, then every other key
// as the file has it.
void RunFactsTable(HtmlPage& page, const json& best) {
  page.Raw("<h2>Run</h2>\n<table id=\"run-facts\"><tbody>\n");
  const std::vector<std::pair<std::string, std::string>> known = {
      {"run_id", "run id"},         {"state", "state"},
      {"controller", "controller"}, {"stop_reason", "stop reason"},
      {"stop_detail", "stop detail"}, {"seed", "seed"},
      {"iterations", "iterations"}, {"evaluations", "candidate evaluations"},
      {"episodes", "episodes"},     {"cache_hits", "cache hits (episodes)"},
      {"simulated", "episodes simulated"},
      {"evaluator", "evaluator / workers"}, {"elapsed_s", "elapsed [s]"},
      {"cost", "best cost (ISE)"},  {"config_hash", "config hash"}};
  std::set<std::string> shown = {"gains"};
  for (const auto& [key, label] : known) {
    if (!best.contains(key)) continue;
    shown.insert(key);
    std::string value = TextAt(best, key);
    if (key == "controller") value = ControllerDisplay(value);
    if (key == "elapsed_s") value = Format("%.3f", best.at(key).get<double>());
    page.Raw("<tr><th>" + EscapeXml(label) + "</th><td data-key=\"/best/" + key + "\">" +
             EscapeXml(value) + "</td></tr>\n");
  }
  if (best.is_object()) {
    for (auto& [key, value] : best.items()) {
      if (shown.count(key)) continue;
      page.Raw(Row(key, EscapeXml(value.is_string() ? value.get<std::string>() : value.dump())));
    }
  }
  page.Raw("</tbody></table>\n");
}

std::string RunReport(Context& ctx, const json& best, const std::string& best_problem) {
  const RunFiles run = LoadRunFiles(ctx, best);
  json data;
  data["kind"] = "run";
  data["best"] = best;
  data["metrics"] = run.metrics ? *run.metrics : json();
  data["episodes"] = json::object();
  for (const EpisodeView& e : run.episodes) data["episodes"][e.key] = e.metrics;

  HtmlPage page("dptune report: run " + TextAt(best, "run_id", ctx.dir.filename().string()));
  RunHeader(page, ctx, run, best_problem);
  SummaryCards(page, ctx, run);
  AtBoundsWarning(page, best);
  ConvergenceSection(page, ctx, data);
  ParetoSection(page, ctx, best);
  if (run.cases > 1) CasesSection(page, ctx, *run.metrics, run.state);
  TimeHistoryCharts(page, ctx, run.episodes,
                    run.cases > 1 ? "case " + TextAt((*run.metrics)["cases"][0], "name") +
                                        " (the first; the others are under Cases)"
                                  : std::string("(paper Figs. 8\u201310 and 11)"));
  StepMetricsTable(page, data, run.episodes, "(paper Table 3)");
  page.Raw("<div class=\"tables\"><div>\n");
  GainsTable(page, ctx, run);
  page.Raw("</div><div>\n");
  RunFactsTable(page, best);
  page.Raw("</div></div>\n");
  if (!run.metrics_problem.empty()) {
    page.Raw(MissingBlock("metrics.json", run.metrics_problem +
                                              " (written when the run finishes)"));
  }
  ConfigSection(page, ctx);
  page.Raw("<footer>Written by <code>dptune report</code> from the files in " +
           EscapeXml(ctx.dir.string()) +
           ": best.json, history.csv, metrics.json, trajectory_baseline.csv, "
           "trajectory_best.csv (0.1 s grid), config.textproto. The data behind every chart and "
           "table is embedded in this file (script#report-data).</footer>\n");
  data["charts"] = ctx.charts;
  data["missing"] = ctx.missing;
  page.SetData(std::move(data));
  return page.Render();
}

// ---------------------------------------------------------------------------------------------
// One or two simulated episodes

/// Legend labels for two episodes: what differs between them (controller, gains).
std::pair<std::string, std::string> CompareLabels(const json& a, const json& b) {
  std::string la, lb;
  const std::string ca = TextAt(a, "controller"), cb = TextAt(b, "controller");
  if (ca != cb) {
    la = ControllerDisplay(ca);
    lb = ControllerDisplay(cb);
  }
  if (a.contains("gains") && b.contains("gains")) {
    std::string ga, gb;
    for (auto& [name, value] : a.at("gains").items()) {
      if (!b.at("gains").contains(name) || b.at("gains").at(name) == value) continue;
      ga += (ga.empty() ? "" : " ") + name + "=" + Format("%.6g", value.get<double>());
      gb += (gb.empty() ? "" : " ") + name + "=" +
            Format("%.6g", b.at("gains").at(name).get<double>());
    }
    if (!ga.empty()) {
      la += (la.empty() ? "" : ", ") + ga;
      lb += (lb.empty() ? "" : ", ") + gb;
    }
  }
  if (la.empty()) {
    la = "A";
    lb = "B";
  }
  return {la, lb};
}

// The episodes of `dptune simulate -o`: one, or with --compare the config's (as a run's
// baseline: orange, dashed) and the compared gain set (blue), each with its trajectory loaded.
std::vector<EpisodeView> SimulatedEpisodes(Context& ctx, const json& metrics) {
  const bool compare = metrics.contains("compare") && metrics.at("compare").is_object();
  std::vector<EpisodeView> episodes(compare ? 2 : 1);
  episodes[0].key = "episode";
  episodes[0].metrics = metrics;
  episodes[0].colour = 0;
  episodes[0].trajectory_file = "trajectory.csv";
  if (compare) {
    // The colours of a run's report (issue 13, item 12): the reference (the config's gains, as a
    // run's baseline) orange and dashed, the compared gain set blue.
    episodes[0].colour = 1;
    episodes[0].dashed = true;
    episodes[1].key = "compare";
    episodes[1].metrics = metrics.at("compare");
    episodes[1].colour = 0;
    episodes[1].trajectory_file = "trajectory_compare.csv";
    std::tie(episodes[0].label, episodes[1].label) =
        CompareLabels(episodes[0].metrics, episodes[1].metrics);
  } else {
    episodes[0].label = ControllerDisplay(TextAt(metrics, "controller"));
  }
  for (EpisodeView& e : episodes) LoadTrajectory(ctx, e, "");
  return episodes;
}

// The title bar of an episode report, and the note on the original controller when one shows it.
void EpisodeHeader(HtmlPage& page, const Context& ctx, const std::vector<EpisodeView>& episodes) {
  const bool compare = episodes.size() > 1;
  page.Raw("<header class=\"top\"><div><h1>" +
           std::string(compare ? "Closed-loop episodes compared" : "Closed-loop episode") +
           "</h1><div class=\"subtitle\">" +
           EscapeXml(compare ? episodes[0].label + "  vs  " + episodes[1].label
                             : "controller: " + episodes[0].label) +
           "</div></div><div class=\"run-id\">dptune simulate<br/>" +
           EscapeXml(ctx.dir.string()) + "</div></header>\n");
  for (const EpisodeView& e : episodes) {
    if (TextAt(e.metrics, "controller") == "original") {
      page.Raw("<p class=\"subtitle\">" + EscapeXml(ControllerDisplay("original")) + ": " +
               EscapeXml(sim::ControllerDescription(sim::ControllerKind::kOriginal, true)) +
               "</p>\n");
      break;
    }
  }
}

// The episodes' facts side by side: controller, gains, status, integrator, steps.
void EpisodeFactsTable(HtmlPage& page, const std::vector<EpisodeView>& episodes) {
  page.Raw("<table id=\"episode-facts\"><thead><tr><th></th>");
  for (const EpisodeView& e : episodes) {
    page.Raw("<th><span class=\"swatch\" style=\"background:" + PaletteColour(e.colour) +
             "\"></span>" + EscapeXml(e.label) + "</th>");
  }
  page.Raw("</tr></thead><tbody>\n");
  auto fact = [&](const std::string& label, auto&& value_of) {
    page.Raw("<tr><th>" + EscapeXml(label) + "</th>");
    for (const EpisodeView& e : episodes) page.Raw("<td>" + EscapeXml(value_of(e.metrics)) + "</td>");
    page.Raw("</tr>\n");
  };
  fact("controller", [](const json& m) { return ControllerDisplay(TextAt(m, "controller")); });
  fact("gains", [](const json& m) {
    std::string s;
    if (m.contains("gains")) {
      for (auto& [name, value] : m.at("gains").items()) {
        s += (s.empty() ? "" : "  ") + name + "=" + Format("%.6g", value.get<double>());
      }
    }
    return s;
  });
  fact("status", [](const json& m) {
    return TextAt(m, "status") + " at t = " + Format("%.2f s", m.value("t_end_s", 0.0));
  });
  fact("integrator", [](const json& m) {
    if (!m.contains("integrator")) return std::string("?");
    const json& i = m.at("integrator");
    return TextAt(i, "kind") + " (rtol " + Sig(i.value("rtol", 0.0)) + ", atol " +
           Sig(i.value("atol", 0.0)) + ")";
  });
  fact("steps", [](const json& m) {
    return TextAt(m, "steps") + " (" + TextAt(m, "rejected_steps", "0") + " rejected), " +
           TextAt(m, "rhs_evaluations") + " rhs evaluations";
  });
  page.Raw("</tbody></table>\n");
}

std::string EpisodeReport(Context& ctx, const json& metrics) {
  const std::vector<EpisodeView> episodes = SimulatedEpisodes(ctx, metrics);
  const bool compare = episodes.size() > 1;
  json data;
  data["kind"] = "episode";
  data["metrics"] = metrics;
  data["episodes"] = json::object();
  for (const EpisodeView& e : episodes) data["episodes"][e.key] = e.metrics;

  HtmlPage page(std::string("dptune report: ") + (compare ? "two episodes" : "one episode"));
  EpisodeHeader(page, ctx, episodes);
  EpisodeFactsTable(page, episodes);
  TimeHistoryCharts(page, ctx, episodes, compare ? "(cf. paper Figs. 4\u20136 and 11)"
                                                 : "(cf. paper Figs. 4\u20136)");
  StepMetricsTable(page, data, episodes, "(cf. paper Tables 1 and 3)");
  if (!ctx.config_text.empty()) {
    ConfigSection(page, ctx);
    page.Raw("<p class=\"subtitle\">The config the episodes started from: the controller and gains "
             "used (after --controller, --gains and --compare) are those in the table at the "
             "top.</p>\n");
  }
  page.Raw("<footer>Written by <code>dptune report</code> from the files in " +
           EscapeXml(ctx.dir.string()) +
           ": metrics.json, trajectory.csv" + (compare ? ", trajectory_compare.csv" : "") +
           " (0.01 s grid). The data behind every chart and table is embedded in this file "
           "(script#report-data).</footer>\n");
  data["charts"] = ctx.charts;
  data["missing"] = ctx.missing;
  page.SetData(std::move(data));
  return page.Render();
}

}  // namespace

Expected<std::string> BuildReportHtml(const std::string& dir) {
  Context ctx;
  ctx.dir = dir;
  if (!fs::is_directory(ctx.dir)) {
    return Status(StatusCode::kNotFound, dir + ": no such directory");
  }
  LoadConfig(ctx);
  if (fs::exists(ctx.dir / "best.json")) {
    const auto best = LoadJson(ctx.dir / "best.json");
    if (!best.ok()) return InvalidArgument(dir + ": " + best.status().message());
    return RunReport(ctx, *best, "");
  }
  const auto metrics = LoadJson(ctx.dir / "metrics.json");
  if (!metrics.ok()) {
    if (metrics.status().code() != StatusCode::kNotFound) {
      return InvalidArgument(dir + ": " + metrics.status().message());
    }
    return Status(StatusCode::kNotFound,
                  dir + ": neither best.json nor metrics.json: not a dptune results directory");
  }
  if (metrics->contains("baseline") || metrics->contains("best")) {
    return RunReport(ctx, json::object(), "best.json is missing");
  }
  return EpisodeReport(ctx, *metrics);
}

Status WriteReport(const std::string& dir, const std::string& output) {
  auto html = BuildReportHtml(dir);
  if (!html.ok()) return html.status();
  const std::string path =
      output.empty() ? (fs::path(dir) / "report.html").string() : output;
  return WriteFileAtomically(path, *html);
}

}  // namespace dptune::report
