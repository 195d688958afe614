#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "report/run_report.hpp"

namespace dptune::app {
namespace {

struct ReportOptions {
  std::string dir;
  std::string output;
};

/// Where the report goes: DIR/report.html by default; -o FILE; -o EXISTINGDIR puts report.html
/// in that directory (as cp does). A missing parent directory is named, not left to rename(2).
Expected<std::string> ReportPath(const ReportOptions& o) {
  namespace fs = std::filesystem;
  if (o.output.empty()) return (fs::path(o.dir) / "report.html").string();
  std::error_code ec;
  if (fs::is_directory(o.output, ec)) return (fs::path(o.output) / "report.html").string();
  const fs::path parent = fs::path(o.output).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    return InvalidArgument("-o " + o.output + ": directory " + parent.string() +
                           " does not exist");
  }
  return o.output;
}

int RunReport(const ReportOptions& o) {
  auto path = ReportPath(o);
  if (!path.ok()) return Fail(path.status());
  const std::string& output = *path;
  if (Status s = report::WriteReport(o.dir, output); !s.ok()) return Fail(s);
  std::printf("wrote %s\n", output.c_str());
  return 0;
}

}  // namespace

void AddReportCommand(CLI::App& app, Action& run) {
  auto options = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Write report.html (charts and tables, one self-contained file) for the results directory "
      "of a run or of `simulate -o`.");
  cmd->add_option("dir", options->dir, "Results directory")->required()->check(
      CLI::ExistingDirectory);
  cmd->add_option("-o,--output", options->output, "Report file, or a directory to hold report.html (default: DIR/report.html)");
  cmd->callback([&run, options] { run = [options] { return RunReport(*options); }; });
}

}  // namespace dptune::app
