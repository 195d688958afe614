#pragma once
/// The one rule for run ids, checked at every edge that takes one (run, coordinator, best,
/// status): it names a results directory (results/<run-id>) and a DDS partition, so it may not
/// climb out of a directory or carry characters a partition or a file name would mangle.

#include <string>
#include <string_view>

#include "common/status.hpp"

namespace dptune {

inline constexpr std::size_t kMaxRunIdLength = 63;

/// OK if `id` has 1..63 characters from [A-Za-z0-9._-] and is not "." or "..".
inline Status CheckRunId(std::string_view id) {
  const std::string shown = "--run-id '" + std::string(id.substr(0, 80)) +
                            (id.size() > 80 ? "...'" : "'");
  if (id.empty() || id.size() > kMaxRunIdLength) {
    return InvalidArgument(shown + ": must have 1 to 63 characters (it has " +
                           std::to_string(id.size()) + ")");
  }
  if (id == "." || id == "..") return InvalidArgument(shown + ": may not be '.' or '..'");
  for (char c : id) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) {
      return InvalidArgument(shown + ": may contain only letters, digits, '.', '_' and '-'");
    }
  }
  return Status::Ok();
}

}  // namespace dptune
