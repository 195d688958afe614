#pragma once
// Whether this test program was built with a sanitizer (scripts/sanitize; CMake defines
// DPTUNE_SANITIZED for -DDPTUNE_SANITIZE builds, with g++ or clang). Tests that need a run to be
// still going when they signal it scale its length with this: under ASan or TSan an episode is
// 10-30x slower. A bound on work, never a measurement.

namespace dptune::testing {

#if defined(DPTUNE_SANITIZED)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

}  // namespace dptune::testing
