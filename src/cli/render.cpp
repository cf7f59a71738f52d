// finst render — PNG images of a labelled sequence.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"
#include "frame_image.hpp"

#include "finst/io/output_folder.hpp"
#include "finst/io/pcd_sequence.hpp"

#include <iostream>
#include <memory>
#include <optional>

namespace finst::cli {
namespace fs = std::filesystem;

Runner add_render(CLI::App& app) {
  struct Options {
    std::string input, truth, output, frames;
    int every = 1;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--input", o->input, "Folder of organized labelled frames (a finst run output, whole or labels only, or finst sim truth)")
      ->required();
  app.add_option("--truth", o->truth, "Folder of the truth frames: drawn on the left of each result");
  app.add_option("--frames", o->frames,
                 "Folder of the frames a labels-only result labels (finst run --fields label; default: its run.json's)");
  app.add_option("--output", o->output, "Folder for the PNG images (never an input folder)")->required();
  app.add_option("--every", o->every, "Draw every n-th frame")->check(CLI::PositiveNumber)->capture_default_str();
  return [o] {
    const io::PcdSequence seq(o->input);
    std::optional<io::PcdSequence> truth;
    std::vector<fs::path> inputs = {o->input};
    if (!o->truth.empty()) {
      truth.emplace(o->truth);
      inputs.push_back(o->truth);
      if (truth->size() != seq.size())
        throw io::Error(o->input + ": " + std::to_string(seq.size()) + " frames, but the truth " + o->truth + " has " +
                        std::to_string(truth->size()));
    }
    const auto events = read_rectification_events(fs::path(o->input) / "tracks.csv");
    const fs::path frames = frames_of(o->input, o->frames);
    if (!frames.empty()) inputs.push_back(frames);
    io::prepare_output_folder(o->output, inputs);
    Progress progress("finst render");
    std::size_t images = 0;
    for (std::size_t i = 0; i < seq.size(); i += static_cast<std::size_t>(o->every)) {
      const Image image = sequence_figure(seq, truth ? &*truth : nullptr, events, i, frames);
      write_png(fs::path(o->output) / (seq.path(i).stem().string() + ".png"), image);
      ++images;
      progress.update(static_cast<int>(i + 1), static_cast<int>(seq.size()));
    }
    progress.finish();
    std::cout << "finst render: " << images << " images of " << o->input << (truth ? " beside its truth" : "")
              << " in " << o->output << '\n';
    return 0;
  };
}

}  // namespace finst::cli
