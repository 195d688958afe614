#pragma once
/// A fresh, empty directory path under the system's temp directory for one test's files:
/// dptune-<prefix>-<name>-<pid>-<n> (the pid keeps parallel test processes apart, n the calls).

#include <unistd.h>

#include <filesystem>
#include <string>

namespace dptune::testing {

inline std::string TempDir(const std::string& prefix, const std::string& name) {
  static int counter = 0;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("dptune-" + prefix + "-" + name + "-" + std::to_string(::getpid()) + "-" +
       std::to_string(counter++));
  std::filesystem::remove_all(dir);
  return dir.string();
}

}  // namespace dptune::testing
