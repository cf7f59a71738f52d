// finst — the CLI's progress line.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace finst::cli {

Progress::Progress(std::string what)
    : what_(std::move(what)),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count()) {}

void Progress::update(int done, int total) {
  if (!tty_) return;
  const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  const double rate = done / std::max(now - start_, 1e-9);
  const double eta = (total - done) / std::max(rate, 1e-9);
  std::fprintf(stderr, "\r%s: frame %d/%d, %.1f frames/s, ETA %.0f s   ", what_.c_str(), done, total, rate, eta);
  shown_ = true;
}

void Progress::finish() {
  if (shown_) std::fprintf(stderr, "\n");
  shown_ = false;
}

}  // namespace finst::cli
