#include "common/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace dptune {

bool SetUpLogging(const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") return false;
  auto logger = spdlog::stderr_color_mt("dptune");
  // Microseconds at debug and trace: what they are for is timing the protocol.
  logger->set_pattern(parsed <= spdlog::level::debug ? "[%H:%M:%S.%f] [%^%l%$] %v"
                                                     : "[%H:%M:%S.%e] [%^%l%$] %v");
  logger->set_level(parsed);
  spdlog::set_default_logger(logger);
  return true;
}

}  // namespace dptune
