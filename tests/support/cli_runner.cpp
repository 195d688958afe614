#include "tests/support/cli_runner.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace dptune::testing {

CliResult RunDptune(const std::string& args) {
  const std::string dir = FreshDir("cli-capture");
  const std::string out_path = dir + "/out", err_path = dir + "/err";
  const std::string command =
      std::string(DPTUNE_BIN) + " " + args + " >" + out_path + " 2>" + err_path;
  CliResult result;
  const int status = std::system(command.c_str());
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream out(out_path), err(err_path);
  std::stringstream o, e;
  o << out.rdbuf();
  e << err.rdbuf();
  result.out = o.str();
  result.err = e.str();
  std::filesystem::remove_all(dir);
  return result;
}

std::string FreshDir(const std::string& name) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("dptune-test-" + name + "-" + std::to_string(::getpid()) + "-" +
                    std::to_string(counter++));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace dptune::testing
