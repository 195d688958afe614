#pragma once
/// checkpoint.textproto on disk: the protobuf text of a dptune.pb.Checkpoint (readable,
/// diffable), then one line that seals it:
///
///   # dptune checkpoint format 2, fnv1a64 0123456789abcdef
///
/// the FNV-1a 64 hash (common/hash.hpp) of every byte before that line, in 16 lowercase hex
/// digits. Text format alone let a flipped digit parse (a flip in rng_state resumed with exit 0
/// and another result); with the seal, any change of the content is refused before use. The
/// line is a comment to the text-format parser, so `protoc --decode`-style tools still read the
/// file. Format 1 (no seal) was written before this; it is refused with that reason.

#include <cstdint>
#include <string>
#include <string_view>

#include "checkpoint.pb.h"
#include "common/status.hpp"

namespace dptune {

inline constexpr uint32_t kCheckpointFormat = 2;

/// body + the seal line. body should end with a newline (protobuf's printer's text does).
std::string SealCheckpoint(std::string body);

/// The body of a sealed checkpoint file, checked: it ends with exactly one seal line of this
/// format whose hash is the body's. Otherwise InvalidArgument naming path and what is wrong
/// ("corrupt or truncated checkpoint (...)"; every refusal says that, then the reason).
Expected<std::string_view> UnsealCheckpoint(std::string_view file, const std::string& path);

/// The whole file of `checkpoint`: its text (doubles as the shortest text that reads back
/// exactly), then the seal.
std::string CheckpointFileText(const pb::Checkpoint& checkpoint);

/// A checkpoint file's bytes read back: unsealed (UnsealCheckpoint), parsed, complete (a swarm
/// state and written_by) and of this format. Otherwise InvalidArgument naming path and what is
/// wrong. Whether it fits a run (its kind, config, swarm) is the run's to check.
Expected<pb::Checkpoint> ParseCheckpointFile(std::string_view file, const std::string& path);

}  // namespace dptune
