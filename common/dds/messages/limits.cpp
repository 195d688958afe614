#include "common/dds/messages/limits.hpp"

#include <cstring>

#include "dptune.h"

namespace dptune::messages {

static_assert(kProtocol == dptune_v2_PROTOCOL);
static_assert(kMaxGains == dptune_v2_MAX_GAINS);
static_assert(kMaxId == dptune_v2_MAX_ID);
static_assert(kMaxGainName == dptune_v2_MAX_GAIN_NAME);
static_assert(kMaxText == dptune_v2_MAX_TEXT);
static_assert(kMaxPath == dptune_v2_MAX_PATH);
static_assert(kMaxConfig == dptune_v2_MAX_CONFIG);
static_assert(kMaxReadySessions == dptune_v2_MAX_READY_SESSIONS);
static_assert(kMaxBatch == dptune_v2_MAX_BATCH);
static_assert(dptune_v2_MAX_BATCH_GAINS == dptune_v2_MAX_BATCH * dptune_v2_MAX_GAINS);

uint64_t GainsHash(const double* values, size_t n) {
  uint64_t h = 14695981039346656037ull;
  for (size_t i = 0; i < n; ++i) {
    unsigned char bytes[sizeof(double)];
    std::memcpy(bytes, &values[i], sizeof bytes);
    for (unsigned char b : bytes) {
      h ^= b;
      h *= 1099511628211ull;
    }
  }
  return h;
}

}  // namespace dptune::messages
