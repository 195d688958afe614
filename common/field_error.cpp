#include "common/field_error.hpp"

#include <charconv>
#include <cmath>

namespace dptune {

void AppendExactNumber(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "nan";
    return;
  }
  if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
    return;
  }
  // std::to_chars without a format: the shortest text that reads back as the same double.
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, ec == std::errc() ? end : buffer);
}

std::string ExactNumber(double v) {
  std::string s;
  AppendExactNumber(s, v);
  return s;
}

Status FieldError(std::string_view field, std::string_view value, std::string_view rule) {
  std::string message(field);
  message += " = ";
  message += value;
  message += ": ";
  message += rule;
  return InvalidArgument(std::move(message));
}

Status FieldError(std::string_view field, double value, std::string_view rule) {
  return FieldError(field, ExactNumber(value), rule);
}

Status CheckFieldInRange(std::string_view field, int64_t value, int64_t lo, int64_t hi,
                         std::string_view note) {
  if (value >= lo && value <= hi) return Status::Ok();
  return FieldError(field, std::to_string(value),
                    "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" +
                        std::string(note));
}

Status CheckFieldAtLeast(std::string_view field, int64_t value, int64_t lo, std::string_view note) {
  if (value >= lo) return Status::Ok();
  return FieldError(field, std::to_string(value),
                    "must be >= " + std::to_string(lo) + std::string(note));
}

}  // namespace dptune
