#pragma once
/// The one logging header: spdlog is used only from .cpp files through this.

#include <string>

#include <spdlog/spdlog.h>

namespace dptune {

/// Configures the default logger: stderr, "[time] [level] message". level is one of
/// trace, debug, info, warn, error, critical, off. Returns false for an unknown level.
bool SetUpLogging(const std::string& level);

/// The live line at the bottom of a terminal (a run's progress line, issue 13, item 3). While
/// one is shown, every log line that the default logger writes to stderr first erases it and then
/// draws it again below itself, so that a log line and the progress line never share a line.
/// Shown only through here: the terminal's writes are serialised by one mutex.
class LiveLine {
 public:
  /// Draws `text` (no newline) over the current live line on stderr and keeps it for redraws.
  static void Show(const std::string& text);
  /// Ends the live line: what is shown stays, followed by a newline; nothing is redrawn after.
  static void Release();
};

}  // namespace dptune
