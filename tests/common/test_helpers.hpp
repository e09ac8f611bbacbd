#pragma once
// Small helpers shared by test files: 2D vectors and a watchdog for inputs that once hung.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <thread>

#include "canopy/core/state.hpp"

namespace canopy::test {

inline VecX v2(double x, double y) {
  VecX p(2);
  p << x, y;
  return p;
}

/// Runs f on its own thread; a hang ends the test executable after `seconds` (with a
/// message) instead of blocking the suite until the ctest timeout.
template <class F>
void with_watchdog(const char* what, int seconds, F f) {
  auto done = std::make_shared<std::promise<void>>();
  auto finished = done->get_future();
  std::thread([done, f]() mutable {
    f();
    done->set_value();
  }).detach();
  if (finished.wait_for(std::chrono::seconds(seconds)) != std::future_status::ready) {
    std::fprintf(stderr, "FAILED: %s did not finish within %d s (a hang)\n", what, seconds);
    std::_Exit(1);
  }
}

}  // namespace canopy::test
