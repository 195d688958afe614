#include "common/dds/messages/wire.hpp"

namespace dptune::messages {

std::string BoundedString(const char* s, size_t n) {
  size_t len = 0;
  while (len < n && s[len] != '\0') ++len;
  return std::string(s, len);
}

Status Malformed(const std::string& what, const std::string& detail) {
  return InvalidArgument(what + ": " + detail);
}

}  // namespace dptune::messages
