// Wall-clock timing of the stages of a run, in milliseconds.
#pragma once

#include <chrono>

namespace semap {

/// Milliseconds between successive Lap() calls (the first from construction).
class Stopwatch {
 public:
  double Lap() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace semap
