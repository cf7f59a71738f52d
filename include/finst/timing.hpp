// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The clock every stage times its steps with (the timings of FrameResult).
#pragma once

#include <chrono>

namespace finst::detail {

using Clock = std::chrono::steady_clock;

/// Milliseconds from a to b.
inline double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace finst::detail
