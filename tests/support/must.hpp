#pragma once
/// Must(expected): the value, or a test failure naming the status and an abort (for set-up steps
/// a test cannot go on without, e.g. creating DDS entities).

#include <gtest/gtest.h>

#include <cstdlib>
#include <utility>

#include "common/status.hpp"

namespace dptune::testing {

template <typename T>
T Must(Expected<T> e) {
  if (!e.ok()) {
    ADD_FAILURE() << e.status().message();
    std::abort();
  }
  return std::move(e).value();
}

}  // namespace dptune::testing
