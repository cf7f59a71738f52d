// finst sim — render a scenario.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"

#include "finst/sim/scenario.hpp"

#include <iostream>

namespace finst::cli {

Runner add_sim(CLI::App& app) {
  struct Options {
    std::string scenario = "stacking";
    std::uint64_t seed = 1;
    int frames = 300;
    int objects = 3;
    bool no_noise = false;
    std::string encoding = "binary_compressed";
    std::string out;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--scenario", o->scenario, "stacking | unstacking | occluding | apart (no contact)")
      ->check(CLI::IsMember({"stacking", "unstacking", "occluding", "apart"}))
      ->capture_default_str();
  app.add_option("--seed", o->seed, "Seed: object sizes, colours, positions and timing")->capture_default_str();
  app.add_option("--frames", o->frames, "Number of frames at 30 Hz")->check(CLI::Range(30, 100000))->capture_default_str();
  app.add_option("--objects", o->objects, "Objects on the table")->check(CLI::Range(2, 8))->capture_default_str();
  app.add_flag("--no-noise", o->no_noise, "Exact depth: no noise, no quantisation, no dropped pixels");
  app.add_option("--encoding", o->encoding, "PCD encoding of the frames")
      ->check(CLI::IsMember({"binary", "binary_compressed"}))
      ->capture_default_str();
  app.add_option("--output,--out", o->out, "Output folder (new, empty, or written by finst before)")->required();
  return [o] {
    sim::ScenarioConfig config;
    config.kind = sim::parse_scenario_kind(o->scenario);
    config.seed = o->seed;
    config.frames = o->frames;
    config.objects = o->objects;
    config.noise = !o->no_noise;
    Progress progress("finst sim");
    const auto summary = sim::simulate(config, o->out, o->encoding == "binary_compressed",
                                       [&](int done, int total) { progress.update(done, total); });
    progress.finish();
    std::cout << "finst sim: " << summary.frames << " frames of '" << o->scenario << "' (seed " << o->seed
              << ") in " << o->out << "; objects touching in " << summary.contact_frames << " frames";
    for (const auto& [label, n] : summary.longest_split_run)
      if (n > 0) std::cout << "; object " << label << " split for " << n << " frames";
    for (const auto& [label, n] : summary.longest_hidden_run)
      if (n > 0) std::cout << "; object " << label << " hidden for " << n << " frames";
    std::cout << '\n';
    return 0;
  };
}

}  // namespace finst::cli
