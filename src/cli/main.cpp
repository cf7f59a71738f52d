// finst — command-line tools: simulate, run, evaluate, render, report, bench.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"

#include "finst/io/error.hpp"
#include "finst/version.hpp"

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"finst: find and track the individual objects on a table in RGB-D point-cloud sequences"};
  app.set_version_flag("--version", std::string("finst ") + finst::version());
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, finst::cli::Runner>> commands;
  const auto add = [&](const char* name, const char* help, finst::cli::Runner (*make)(CLI::App&)) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands.emplace_back(sub, make(*sub));
  };
  add("sim", "Render a labelled synthetic manipulation sequence (stacking, unstacking, occluding)",
      finst::cli::add_sim);
  add("run", "Individuate every frame of a PCD folder: labelled frames, tracks.csv, run.json", finst::cli::add_run);
  add("eval", "Score a labelled result sequence against the truth (PMOTA, eq 11)", finst::cli::add_eval);
  add("render", "Draw PNG images of a labelled sequence", finst::cli::add_render);
  add("report", "One self-contained HTML page for the runs of a sequence: Table I, Fig. 10, times, worst frames",
      finst::cli::add_report);
  add("bench", "Table I: render scenarios in memory, run every method, print PMOTA and time per frame",
      finst::cli::add_bench);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const finst::io::Error& e) {
    std::cerr << "finst: " << e.what() << '\n';
    return 1;
  } catch (const std::invalid_argument& e) {
    std::cerr << "finst: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "finst: unexpected error: " << e.what() << '\n';
    return 1;
  }
  return 2;
}
