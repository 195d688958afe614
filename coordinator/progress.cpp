#include "coordinator/progress.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cinttypes>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "common/logging.hpp"

namespace dptune {
namespace {

bool IsTerminal(std::FILE* out) {
  if (out == nullptr || ::isatty(::fileno(out)) == 0) return false;
  const char* term = std::getenv("TERM");
  return term == nullptr || std::strcmp(term, "dumb") != 0;
}

int TerminalColumns(std::FILE* out) {
  winsize ws{};
  if (out != nullptr && ::ioctl(::fileno(out), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) {
    return ws.ws_col;
  }
  return 80;
}

}  // namespace

std::string FormatDuration(double seconds) {
  char buf[48];
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60.0) {
    std::snprintf(buf, sizeof buf, "%.1f s", seconds);
  } else if (seconds < 3600.0) {
    const long s = std::lround(seconds);
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", s / 60, s % 60);
  } else {
    const long m = std::lround(seconds / 60.0);
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", m / 60, m % 60);
  }
  return buf;
}

TerminalProgress::TerminalProgress(TerminalProgressOptions options)
    : options_(std::move(options)) {
  terminal_ = options_.terminal.value_or(IsTerminal(options_.out));
}

TerminalProgress::~TerminalProgress() { Finish(); }

void TerminalProgress::Finish() {
  if (line_open_ && options_.out == stderr) {
    LiveLine::Release();
  } else if (line_open_ && options_.out != nullptr) {
    std::fputc('\n', options_.out);
    std::fflush(options_.out);
  }
  line_open_ = false;
}

int TerminalProgress::WorkersAlive() const {
  return options_.workers_alive ? options_.workers_alive() : options_.workers;
}

std::optional<double> TerminalProgress::EtaSeconds(const IterationReport& r) const {
  if (!first_iteration_ || r.max_iterations <= 0) return std::nullopt;
  // The first report of this process may come after a resume: measure the pace from there.
  const int done = r.iteration - *first_iteration_;
  const double spent = r.elapsed_s - first_elapsed_s_;
  double per_iteration = 0.0;
  if (done > 0 && spent > 0.0) {
    per_iteration = spent / done;
  } else if (r.iteration > 0 && r.elapsed_s > 0.0) {
    per_iteration = r.elapsed_s / r.iteration;
  } else {
    return std::nullopt;
  }
  return std::max(0, r.max_iterations - r.iteration) * per_iteration;
}

std::string TerminalProgress::StatusLine(const IterationReport& r) {
  if (!first_iteration_) {
    first_iteration_ = r.iteration;
    first_elapsed_s_ = r.elapsed_s;
  }
  // The closing report carries no rate: keep showing the last one.
  const double rate = r.finished && r.simulated_per_s == 0.0 ? last_rate_ : r.simulated_per_s;
  last_rate_ = rate;
  char buf[512];
  const std::optional<double> eta = EtaSeconds(r);
  const std::string eta_text = r.finished ? "done" : (eta ? "\u2264 " + FormatDuration(*eta) : "?");
  std::snprintf(buf, sizeof buf,
                "iter %d/%d \u2502 %s %.8g \u2502 simulated %.0f/s \u2502 %s %d \u2502 %s \u2502 "
                "ETA %s",
                r.iteration, r.max_iterations, r.cost_label.c_str(), r.best_cost, rate,
                options_.workers_label.c_str(), WorkersAlive(), FormatDuration(r.elapsed_s).c_str(),
                eta_text.c_str());
  return buf;
}

void TerminalProgress::OnIteration(const IterationReport& r) {
  if (options_.quiet || options_.out == nullptr) return;
  if (!terminal_) {
    if (r.finished) return;  // the command prints its summary
    if (!first_iteration_) {
      first_iteration_ = r.iteration;
      first_elapsed_s_ = r.elapsed_s;
    }
    std::string gains;
    for (size_t i = 0; r.names != nullptr && i < r.best_position.size() && i < r.names->size();
         ++i) {
      char item[64];
      std::snprintf(item, sizeof item, "%s%s=%.6g", i ? " " : "", (*r.names)[i].c_str(),
                    r.best_position[i]);
      gains += item;
    }
    if (!gains.empty()) gains = "  [" + gains + "]";
    // Periodic: the first line, then at most one per min_plain_interval_s (a log file of a long
    // run stays readable), each with the ETA.
    if (plain_lines_ > 0 && r.elapsed_s - last_draw_s_ < options_.min_plain_interval_s) return;
    ++plain_lines_;
    last_draw_s_ = r.elapsed_s;
    const std::optional<double> eta = EtaSeconds(r);
    const std::string eta_text = eta ? "\u2264 " + FormatDuration(*eta) : "?";
    std::fprintf(options_.out,
                 "iter %4d/%d  %s %.8g%s  candidates %" PRId64 "  episodes %" PRId64
                 " (%" PRId64 " from the cache)  simulated %.0f/s  %s %d  %.2f s  ETA %s\n",
                 r.iteration, r.max_iterations, r.cost_label.c_str(), r.best_cost, gains.c_str(),
                 r.evaluations, r.episodes, r.cache_hits, r.simulated_per_s,
                 options_.workers_label.c_str(),
                 WorkersAlive(), r.elapsed_s, eta_text.c_str());
    std::fflush(options_.out);
    return;
  }
  std::string line = StatusLine(r);
  if (!r.finished && line_open_ && r.elapsed_s - last_draw_s_ < options_.min_redraw_interval_s) {
    return;
  }
  last_draw_s_ = r.elapsed_s;
  // Keep the line shorter than the terminal: a wrapped line cannot be rewritten with '\r'.
  const int columns = options_.columns > 0 ? options_.columns : TerminalColumns(options_.out);
  size_t cut = 0, glyphs = 0;
  while (cut < line.size() && glyphs + 1 < static_cast<size_t>(columns)) {
    ++glyphs;
    ++cut;
    while (cut < line.size() && (static_cast<unsigned char>(line[cut]) & 0xC0) == 0x80) ++cut;
  }
  line.resize(cut);
  if (options_.out == stderr) {
    LiveLine::Show(line);  // log lines written meanwhile erase it and draw it again below them
  } else {
    std::fprintf(options_.out, "\r%s\x1b[K", line.c_str());
    std::fflush(options_.out);
  }
  line_open_ = true;
  if (r.finished) Finish();
}

}  // namespace dptune
