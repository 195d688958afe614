#pragma once
/// Must(expected[, what]): the value, or a test failure naming `what` (e.g. the expression) and the
/// status, and an abort (for set-up steps a test cannot go on without, e.g. creating DDS
/// entities).

#include <gtest/gtest.h>

#include <cstdlib>
#include <utility>

#include "common/status.hpp"

namespace dptune::testing {

template <typename T>
T Must(Expected<T> e, const char* what = nullptr) {
  if (!e.ok()) {
    ADD_FAILURE() << (what ? what : "Must") << ": " << e.status().message();
    std::abort();
  }
  return std::move(e).value();
}

}  // namespace dptune::testing
