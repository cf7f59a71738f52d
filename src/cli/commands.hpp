// finst — the command-line tool's subcommands.
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace finst::cli {

/// A subcommand registers its options on `app` and returns what runs it.
/// The runner returns the exit code: 0 ok, 1 bad input (the error is on stderr).
using Runner = std::function<int()>;

Runner add_sim(CLI::App& app);
Runner add_run(CLI::App& app);
Runner add_eval(CLI::App& app);
Runner add_render(CLI::App& app);
Runner add_report(CLI::App& app);
Runner add_bench(CLI::App& app);

/// A progress line on stderr, only when stderr is a terminal.
class Progress {
 public:
  explicit Progress(std::string what);
  void update(int done, int total);
  void finish();

 private:
  std::string what_;
  bool tty_;
  double start_;
  bool shown_ = false;
};

}  // namespace finst::cli
