#include "coordinator/checkpoint_file.hpp"

#include <cstdio>

#include "common/hash.hpp"

namespace dptune {
namespace {

constexpr std::string_view kSealPrefix = "# dptune checkpoint format ";

std::string Hex16(uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

std::string SealLine(uint64_t hash) {
  return std::string(kSealPrefix) + std::to_string(kCheckpointFormat) + ", fnv1a64 " +
         Hex16(hash) + "\n";
}

Status Refused(const std::string& path, const std::string& why) {
  return InvalidArgument(path + ": corrupt or truncated checkpoint (" + why +
                         "); refusing to resume from it");
}

}  // namespace

std::string SealCheckpoint(std::string body) {
  const uint64_t hash = Fnv1a64(body);
  body += SealLine(hash);
  return body;
}

Expected<std::string_view> UnsealCheckpoint(std::string_view file, const std::string& path) {
  // The seal is the last line: find where it starts (after the body's last newline).
  if (file.empty() || file.back() != '\n') {
    return Refused(path, file.empty() ? "empty file" : "it does not end with its seal line");
  }
  const size_t cut = file.rfind('\n', file.size() - 2);
  const size_t start = cut == std::string_view::npos ? 0 : cut + 1;
  const std::string_view body = file.substr(0, start);
  const std::string_view seal = file.substr(start);
  if (seal.substr(0, kSealPrefix.size()) != kSealPrefix) {
    return Refused(path, "no seal line \"" + std::string(kSealPrefix) +
                             "...\" at its end: cut short, edited, or written by a dptune "
                             "older than checkpoint format 2");
  }
  const std::string expected = SealLine(Fnv1a64(body));
  if (seal != expected) {
    const std::string_view got = seal.substr(0, seal.size() - 1);
    if (got.substr(kSealPrefix.size(), 2) != std::to_string(kCheckpointFormat) + ",") {
      return Refused(path, "seal \"" + std::string(got) + "\": this dptune reads format " +
                               std::to_string(kCheckpointFormat));
    }
    return Refused(path, "checksum mismatch: sealed \"" + std::string(got) +
                             "\", the content hashes to " + Hex16(Fnv1a64(body)) +
                             ": the file was changed after it was written");
  }
  return body;
}

}  // namespace dptune
