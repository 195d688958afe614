// checkpoint.textproto's seal (coordinator/results/checkpoint_file.hpp): every change of a sealed
// file is refused, naming the file and the reason; the seal round-trips.
#include "coordinator/results/checkpoint_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace dptune {
namespace {

using ::testing::HasSubstr;

// A checkpoint-like body: what protobuf's text printer writes (the content does not matter to
// the seal).
constexpr char kBody[] =
    "run_id: \"r\"\nconfig_hash: 123\nseed: 1\nswarm {\n  position: [1, 2.5]\n"
    "  rng_state: \"5489 1 2 3\"\n}\nevaluations: 60\nwritten_by: \"dptune 0.1.0\"\nformat: 2\n";

TEST(CheckpointFileTest, SealRoundTripsAndIsOneCommentLine) {
  const std::string sealed = SealCheckpoint(kBody);
  ASSERT_EQ(sealed.substr(0, sizeof kBody - 1), kBody);
  const std::string seal = sealed.substr(sizeof kBody - 1);
  EXPECT_THAT(seal, ::testing::MatchesRegex("# dptune checkpoint format 2, fnv1a64 [0-9a-f]{16}\n"));
  auto body = UnsealCheckpoint(sealed, "dir/checkpoint.textproto");
  ASSERT_TRUE(body.ok()) << body.status().message();
  EXPECT_EQ(*body, kBody);
}

// Every single-byte change anywhere (body or seal) is refused: FNV-1a changes with any byte, and
// a change in the seal no longer matches the body's hash.
TEST(CheckpointFileTest, EveryByteChangeIsRefused) {
  const std::string sealed = SealCheckpoint(kBody);
  for (size_t i = 0; i < sealed.size(); ++i) {
    for (const char delta : {1, 2, 0x20}) {
      std::string changed = sealed;
      changed[i] = static_cast<char>(changed[i] ^ delta);
      auto r = UnsealCheckpoint(changed, "dir/checkpoint.textproto");
      ASSERT_FALSE(r.ok()) << "byte " << i << " ^ " << int{delta};
      EXPECT_THAT(r.status().message(),
                  HasSubstr("dir/checkpoint.textproto: corrupt or truncated checkpoint"));
    }
  }
}

TEST(CheckpointFileTest, EveryCutIsRefused) {
  const std::string sealed = SealCheckpoint(kBody);
  for (size_t n = 0; n < sealed.size(); ++n) {
    auto r = UnsealCheckpoint(std::string_view(sealed).substr(0, n), "c.pb");
    ASSERT_FALSE(r.ok()) << "cut at " << n;
    EXPECT_THAT(r.status().message(), HasSubstr("c.pb: corrupt or truncated checkpoint"));
  }
}

TEST(CheckpointFileTest, ReasonsNameWhatIsWrong) {
  const std::string sealed = SealCheckpoint(kBody);
  EXPECT_THAT(UnsealCheckpoint("", "c.pb").status().message(), HasSubstr("empty file"));
  // Format 1: the body alone, as dptune wrote it before the seal.
  EXPECT_THAT(UnsealCheckpoint(kBody, "c.pb").status().message(),
              HasSubstr("older than checkpoint format 2"));
  // Anything after the seal.
  EXPECT_THAT(UnsealCheckpoint(sealed + "x\n", "c.pb").status().message(),
              HasSubstr("no seal line"));
  // A seal of another format.
  std::string other = sealed;
  other.replace(other.find("format 2,"), 9, "format 3,");
  EXPECT_THAT(UnsealCheckpoint(other, "c.pb").status().message(),
              HasSubstr("this dptune reads format 2"));
  // A changed digit in the body.
  std::string flipped = sealed;
  flipped[flipped.find("5489")] = '6';
  EXPECT_THAT(UnsealCheckpoint(flipped, "c.pb").status().message(),
              HasSubstr("checksum mismatch"));
}

}  // namespace
}  // namespace dptune
