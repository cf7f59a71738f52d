// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Folders for a test's files: one tree per test process under the system's
// temporary directory, removed when the process ends (ctest runs each test
// in a process of its own: nothing is left behind).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace finst::testing {

/// A fresh, empty folder `name` of this process's tree.
inline std::filesystem::path scratch_folder(const std::string& name) {
  struct Tree {
    std::filesystem::path root;
    ~Tree() {
      std::error_code ignored;
      std::filesystem::remove_all(root, ignored);
    }
  };
  static const Tree tree{std::filesystem::temp_directory_path() / ("finst_test_" + std::to_string(::getpid()))};
  const std::filesystem::path p = tree.root / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace finst::testing
