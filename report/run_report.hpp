#pragma once
/// report.html for a results directory: the paper's figures and tables from the files a run or a
/// `dptune simulate -o` wrote (docs/report.md).
///
/// A tuning run's directory (best.json present): convergence of the best and mean cost (Fig. 7,
/// linear/log), q1..q3 over time for the baseline and best gains (Figs. 8-10), the x-y path
/// (Fig. 11), the control forces, the step-metrics table (Table 3), the gains, the run's facts
/// (best.json) and its config.textproto.
/// A simulate directory (metrics.json with "axes", trajectory.csv): the same charts and table for
/// one episode, or two when metrics.json holds a "compare" episode (trajectory_compare.csv).
///
/// Every number shown comes from those files; the data behind the charts and tables is embedded
/// as JSON (<script type="application/json" id="report-data">). A missing optional file (e.g. no
/// trajectories after an interrupted run) is reported in place of its chart.

#include <string>

#include "common/status.hpp"

namespace dptune::report {

/// The report's HTML for DIR (a run's or a simulate's results directory). Fails only when DIR
/// holds neither best.json nor metrics.json, or one of them is not JSON.
Expected<std::string> BuildReportHtml(const std::string& dir);

/// Writes the report atomically to `output` (default: DIR/report.html); what `report` does, and
/// what `run` and `coordinator` do when the run ends.
Status WriteReport(const std::string& dir, const std::string& output = "");

}  // namespace dptune::report
