#include <cmath>
#include <cstdio>
#include <string>

#include "app/commands.hpp"
#include "common/status.hpp"

namespace dptune::app {

CLI::Validator SecondsIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value)) {
          return "not a number of seconds: " + text;
        }
        if (value < lo || value > hi) {
          return text + " s is outside [" + CLI::detail::to_string(lo) + ", " +
                 CLI::detail::to_string(hi) + "] s";
        }
        return std::string();
      },
      "SECONDS in [" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]");
}

int Fail(const Status& status) {
  std::fprintf(stderr, "dptune: %s\n", status.message().c_str());
  return ExitCodeFor(status);
}

}  // namespace dptune::app
