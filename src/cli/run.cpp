// finst run — individuate every frame of a PCD folder.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"

#include "config_json.hpp"
#include "series.hpp"
#include "finst/pcl/individuator.hpp"
#include "finst/io/output_folder.hpp"
#include "finst/io/pcd_sequence.hpp"
#include "finst/io/sequence_info.hpp"
#include "finst/version.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>

namespace finst::cli {
namespace fs = std::filesystem;

namespace {

// The configuration of a run: the file's (or the defaults), the method when
// given, and the workspace a sequence.json names unless the file names one.
IndividuatorConfig config_of(const std::string& file, const std::string& method, const std::string& segmentation,
                             const std::string& input) {
  IndividuatorConfig config;
  if (!file.empty()) config = read_config_file(file);
  apply_run_options(config, method, segmentation, input);  // the method only when given: the file's otherwise
  return config;
}

// Frame k's rows of tracks.csv: its objects, then the live tracks not seen.
void write_track_rows(std::ostream& tracks, std::size_t k, const FrameResult& r) {
  for (const auto& obj : r.objects) {
    char line[256];
    const auto& m = obj.gaussian.mean();
    std::snprintf(line, sizeof line, "%zu,%u,%zu,%.6f,%.6f,%.6f,%s,%s\n", k, obj.id, obj.points.size(), m.x(), m.y(), m.z(),
                  to_string(obj.state), to_string(obj.rectified));
    tracks << line;
  }
  for (const auto id : r.occluded) tracks << k << ',' << id << ",0,,,,occluded,none\n";
}

nlohmann::json summary(const Series& s) {
  if (s.values.empty()) return {{"mean", nullptr}, {"p50", nullptr}, {"p99", nullptr}};
  return {{"mean", s.mean()}, {"p50", s.quantile(0.5)}, {"p99", s.quantile(0.99)}};
}

}  // namespace

Runner add_run(CLI::App& app) {
  struct Options {
    std::string input, output, method, segmentation, config, encoding = "binary_compressed", fields = "all";
  };
  auto o = std::make_shared<Options>();
  app.add_option("--input", o->input, "Folder of PCD frames (any point type with x y z)")->required();
  app.add_option("--output", o->output, "Folder for the labelled frames, tracks.csv and run.json (never the input)")
      ->required();
  app.add_option("--method", o->method,
                 "Individuation method: proposed, location or feature (default: the config file's, else proposed)")
      ->check(CLI::IsMember({"proposed", "location", "feature"}));
  app.add_option("--segmentation", o->segmentation,
                 "Front end: convex or euclidean (default: the config file's front_end.segmentation, else convex)")
      ->check(CLI::IsMember({"euclidean", "convex"}));
  app.add_option("--config", o->config, "JSON file with parameters (see docs/parameters.md); defaults otherwise");
  app.add_option("--encoding", o->encoding, "PCD encoding of the labelled frames")
      ->check(CLI::IsMember({"binary", "binary_compressed"}))
      ->capture_default_str();
  app.add_option("--fields", o->fields,
                 "What each labelled frame holds: all (x y z rgb label, a whole PointXYZRGBL cloud) or label (the "
                 "labels alone; the input frames stay the reference for x y z, run.json names them)")
      ->check(CLI::IsMember({"all", "label"}))
      ->capture_default_str();
  return [o] {
    const IndividuatorConfig config = config_of(o->config, o->method, o->segmentation, o->input);
    const io::PcdSequence seq(o->input);
    Individuator<pcl::PointXYZRGBA> individuator(config);
    io::prepare_output_folder(o->output, {o->input});
    const fs::path out(o->output);
    std::ofstream tracks(out / "tracks.csv");
    tracks << "frame,track_id,points,mean_x,mean_y,mean_z,state,rectified\n";
    // Per-frame time of each stage: timing.csv (the report's plots) and run.json.
    const std::vector<std::pair<const char*, double (*)(const StageTimings&)>> stages = {
        {"total", [](const StageTimings& t) { return t.total_ms; }},
        {"front_end", [](const StageTimings& t) { return t.front_end_ms; }},
        {"crop_and_voxel_grid", [](const StageTimings& t) { return t.front_end.voxel_ms; }},
        {"table_plane", [](const StageTimings& t) { return t.front_end.plane_ms; }},
        {"clustering", [](const StageTimings& t) { return t.front_end.cluster_ms; }},
        {"rectification", [](const StageTimings& t) { return t.rectification_ms; }},
        {"tracking", [](const StageTimings& t) { return t.tracking_ms; }}};
    std::vector<Series> times(stages.size());
    std::ofstream timing(out / "timing.csv");
    timing << "frame";
    for (const auto& stage : stages) timing << ',' << stage.first << "_ms";
    timing << '\n';
    Progress progress("finst run");
    std::size_t objects = 0;
    io::PcdReader reader;  // one for the stream: no allocation per frame
    io::Frame<pcl::PointXYZRGBA> frame;
    const bool compressed = o->encoding == "binary_compressed";
    for (std::size_t k = 0; k < seq.size(); ++k) {
      reader.read(seq.path(k), frame);
      const FrameResult r = individuator.process(frame.cloud);
      if (o->fields == "label")
        io::write_labels(out / seq.path(k).filename(), frame.cloud->width, frame.cloud->height, r.labels, compressed);
      else
        io::write_labelled(out / seq.path(k).filename(), io::make_labelled(*frame.cloud, r.labels), compressed);
      write_track_rows(tracks, k, r);
      objects += r.objects.size();
      timing << k;
      for (std::size_t j = 0; j < stages.size(); ++j) {
        const double ms = stages[j].second(r.timings);
        times[j].add(ms);
        char cell[32];
        std::snprintf(cell, sizeof cell, ",%.4f", ms);
        timing << cell;
      }
      timing << '\n';
      progress.update(static_cast<int>(k + 1), static_cast<int>(seq.size()));
    }
    progress.finish();
    if (!tracks) throw io::Error((out / "tracks.csv").string() + ": cannot write");
    if (!timing) throw io::Error((out / "timing.csv").string() + ": cannot write");
    nlohmann::json timing_ms;
    for (std::size_t j = 0; j < stages.size(); ++j) timing_ms[stages[j].first] = summary(times[j]);
    nlohmann::json run = {{"finst_version", finst::version()},
                          {"input", o->input},
                          {"frames", seq.size()},
                          {"fields", o->fields},
                          {"method", to_string(config.method)},
                          {"segmentation", to_string(config.front_end.segmentation)},
                          {"parameters", config_to_json(config)},
                          {"timing_ms", timing_ms}};
    // Labels alone: where the frames they label are, wherever the output is read from.
    if (o->fields == "label") run["input_frames"] = fs::absolute(o->input).lexically_normal().string();
    std::ofstream(out / "run.json") << run.dump(2) << '\n';
    std::printf("finst run: %zu frames of %s, %zu objects in all, %.2f ms per frame (mean); %s, "
                "tracks.csv, timing.csv and run.json in %s\n",
                seq.size(), o->input.c_str(), objects, run["timing_ms"]["total"]["mean"].get<double>(),
                o->fields == "label" ? "labels of each frame" : "labelled frames", o->output.c_str());
    return 0;
  };
}

}  // namespace finst::cli
