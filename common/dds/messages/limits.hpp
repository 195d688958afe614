#pragma once
/// The bounds of protocol 2 (idl/dptune.idl), for code that must not see the generated header.
/// common/dds/messages/limits.cpp checks at compile time that they equal the IDL's.

#include <cstddef>
#include <cstdint>

namespace dptune::messages {

inline constexpr uint32_t kProtocol = 2;
inline constexpr size_t kMaxGains = 16;
inline constexpr size_t kMaxId = 63;
inline constexpr size_t kMaxGainName = 15;
inline constexpr size_t kMaxText = 127;
inline constexpr size_t kMaxPath = 255;
inline constexpr size_t kMaxConfig = 16384;
inline constexpr size_t kMaxReadySessions = 64;
inline constexpr size_t kMaxBatch = 64;
/// Workers a RunStatus lists with their jobs.
inline constexpr size_t kMaxRunWorkers = 256;
/// Worker capacity bounds a WorkerStatus may announce.
inline constexpr uint32_t kMaxThreads = 4096;
inline constexpr uint32_t kMaxSlots = 65536;

/// The hash of a job's gains that a Result echoes (FNV-1a 64 over the IEEE-754 bytes of the
/// values in order): a worker that simulated another candidate is found out, and gain values
/// need not travel back. Not a defence against a forger (DDS Security is).
uint64_t GainsHash(const double* values, size_t n);

}  // namespace dptune::messages
