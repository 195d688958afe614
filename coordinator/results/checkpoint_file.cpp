#include "coordinator/results/checkpoint_file.hpp"

#include <cstdio>

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include "common/hash.hpp"
#include "common/field_error.hpp"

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

// Doubles as the shortest text that reads back exactly (AppendExactNumber) instead of protobuf's
// %.17g: the checkpoint of a 2000-particle swarm, written after every iteration, took most of a
// zero-cost-episode run's time in printf.
class ShortestDoublePrinter final : public google::protobuf::TextFormat::FastFieldValuePrinter {
 public:
  void PrintDouble(double value,
                   google::protobuf::TextFormat::BaseTextGenerator* generator) const override {
    std::string text;
    AppendExactNumber(text, value);
    generator->PrintString(text);
  }
};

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

std::string CheckpointFileText(const pb::Checkpoint& checkpoint) {
  std::string text;
  google::protobuf::TextFormat::Printer printer;
  printer.SetDefaultFieldValuePrinter(new ShortestDoublePrinter());
  printer.PrintToString(checkpoint, &text);  // fails only for a message missing required fields
  return SealCheckpoint(std::move(text));
}

Expected<pb::Checkpoint> ParseCheckpointFile(std::string_view file, const std::string& path) {
  // The seal first: a changed digit parses, but it does not hash the same.
  auto text = UnsealCheckpoint(file, path);
  if (!text.ok()) return text.status();
  pb::Checkpoint checkpoint;
  google::protobuf::TextFormat::Parser parser;
  class Silent : public google::protobuf::io::ErrorCollector {
   public:
    void AddError(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
  } silent;
  parser.RecordErrorsTo(&silent);
  if (!parser.ParseFromString(std::string(*text), &checkpoint) ||
      checkpoint.state_case() == pb::Checkpoint::STATE_NOT_SET || checkpoint.written_by().empty()) {
    return InvalidArgument(path + ": corrupt or truncated checkpoint (not a complete "
                           "dptune.pb.Checkpoint); refusing to resume from it");
  }
  if (checkpoint.format() != kCheckpointFormat) {
    return InvalidArgument(path + ": checkpoint of format " + std::to_string(checkpoint.format()) +
                           " (this dptune reads " + std::to_string(kCheckpointFormat) +
                           "); refusing to resume from it");
  }
  return checkpoint;
}

}  // namespace dptune
