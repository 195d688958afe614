#pragma once
// Skipping a test for a missing tool: a skip on a developer's machine, a failure in CI, which
// installs every tool (.ci/run sets CI=true). Missing privileges (root, CAP_NET_RAW, ...) are not
// tools: tests skip for those with plain GTEST_SKIP.

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

namespace dptune::testing {

/// True when the environment says this is a CI run (CI=true, as .ci/run and most CI systems set).
inline bool InCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::strcmp(ci, "true") == 0;
}

}  // namespace dptune::testing

/// GTEST_SKIP() << message, or under CI=true GTEST_FAIL() << message: returns from the calling
/// function either way.
#define DPTUNE_SKIP_FOR_MISSING_TOOL(message)                                                    \
  do {                                                                                           \
    if (::dptune::testing::InCi()) {                                                             \
      GTEST_FAIL() << "CI=true, and CI installs every tool: " << message;                        \
    } else {                                                                                     \
      GTEST_SKIP() << message;                                                                   \
    }                                                                                            \
  } while (0)
