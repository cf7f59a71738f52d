// finst — splitting the CLI's comma-separated text (lists, CSV lines).
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

namespace finst::cli {

/// The fields of a comma-separated line, empty ones included: "a,,b" gives
/// three fields, "" one (empty). No quoting: finst's CSV files need none.
inline std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out(1);
  for (const char c : line) {
    if (c == ',')
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

}  // namespace finst::cli
