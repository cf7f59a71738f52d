// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <stdexcept>

namespace finst::io {

/// Every I/O failure: a missing or malformed file, a folder without frames,
/// an output folder that would overwrite input. The message names the file
/// and, where there is one, the fix.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace finst::io
