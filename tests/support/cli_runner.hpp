#pragma once
// Runs the real dptune binary and captures its output and exit code.
#include <string>

namespace dptune::testing {

struct CliResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `dptune <args>` through /bin/sh (args are passed as written).
CliResult RunDptune(const std::string& args);

/// A fresh empty directory under /tmp, unique to this process and name.
std::string FreshDir(const std::string& name);

}  // namespace dptune::testing
