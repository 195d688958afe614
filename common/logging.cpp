#include "common/logging.hpp"

#include <cstdio>
#include <memory>
#include <mutex>

#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

namespace dptune {
namespace {

// The terminal's live line and the lock that serialises writes to stderr around it.
std::mutex g_terminal;
std::string g_live;        // shown now (empty: none)
bool g_live_shown = false;

// stderr with the live line kept at the bottom: erase it, write the log line, draw it again.
class LiveLineSink final : public spdlog::sinks::sink {
 public:
  LiveLineSink() : inner_(std::make_shared<spdlog::sinks::stderr_color_sink_mt>()) {}
  void log(const spdlog::details::log_msg& msg) override {
    std::lock_guard lock(g_terminal);
    if (g_live_shown) std::fputs("\r\x1b[K", stderr);
    inner_->log(msg);
    inner_->flush();
    if (g_live_shown) {
      std::fprintf(stderr, "%s\x1b[K", g_live.c_str());
      std::fflush(stderr);
    }
  }
  void flush() override { inner_->flush(); }
  void set_pattern(const std::string& pattern) override { inner_->set_pattern(pattern); }
  void set_formatter(std::unique_ptr<spdlog::formatter> formatter) override {
    inner_->set_formatter(std::move(formatter));
  }

 private:
  std::shared_ptr<spdlog::sinks::stderr_color_sink_mt> inner_;
};

}  // namespace

bool SetUpLogging(const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") return false;
  auto logger = std::make_shared<spdlog::logger>("dptune", std::make_shared<LiveLineSink>());
  // Microseconds at debug and trace: what they are for is timing the protocol.
  logger->set_pattern(parsed <= spdlog::level::debug ? "[%H:%M:%S.%f] [%^%l%$] %v"
                                                     : "[%H:%M:%S.%e] [%^%l%$] %v");
  logger->set_level(parsed);
  spdlog::set_default_logger(logger);
  return true;
}

void LiveLine::Show(const std::string& text) {
  std::lock_guard lock(g_terminal);
  g_live = text;
  g_live_shown = true;
  std::fprintf(stderr, "\r%s\x1b[K", g_live.c_str());
  std::fflush(stderr);
}

void LiveLine::Release() {
  std::lock_guard lock(g_terminal);
  if (!g_live_shown) return;
  std::fputc('\n', stderr);
  std::fflush(stderr);
  g_live.clear();
  g_live_shown = false;
}

}  // namespace dptune
