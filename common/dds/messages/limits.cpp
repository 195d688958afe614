#include "common/dds/messages/limits.hpp"

#include <cstring>

#include "common/hash.hpp"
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
static_assert(kMaxRunWorkers == dptune_v2_MAX_RUN_WORKERS);
static_assert(dptune_v2_MAX_BATCH_GAINS == dptune_v2_MAX_BATCH * dptune_v2_MAX_GAINS);

uint64_t GainsHash(const double* values, size_t n) {
  uint64_t h = kFnv1a64Offset;
  for (size_t i = 0; i < n; ++i) {
    char bytes[sizeof(double)];
    std::memcpy(bytes, &values[i], sizeof bytes);
    h = Fnv1a64(std::string_view(bytes, sizeof bytes), h);
  }
  return h;
}

}  // namespace dptune::messages
