// finst report — one self-contained HTML file for the runs of a sequence:
// the Table I summary, per-frame PMOTA of each method (the paper's Fig. 10),
// per-frame time per stage, and the worst frames as thumbnails.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"
#include "frame_image.hpp"
#include "scoring.hpp"
#include "series.hpp"
#include "svg_plot.hpp"
#include "text.hpp"

#include "finst/io/output_folder.hpp"
#include "finst/io/pcd_sequence.hpp"
#include "finst/version.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

namespace finst::cli {
namespace fs = std::filesystem;

namespace {

// A finst run output folder and what the report shows of it.
struct RunData {
  std::string name;
  fs::path folder;
  std::vector<double> pmota;  // per frame; NaN where the truth has no object
  std::optional<eval::PmotaSummary> score;
  std::optional<eval::PmotaSummary> other_score;  // the other reading of a finst sim truth (hand scored / not)
  std::vector<std::string> stages;          // timing.csv columns after frame
  std::vector<std::vector<double>> stage_ms;  // [stage][frame]
  std::map<std::size_t, FrameEvents> events;
  std::size_t frames = 0;
  fs::path input_frames;  // the frames a labels-only output labels; empty for whole labelled clouds
};

std::string method_of(const fs::path& folder) {
  std::ifstream in(folder / "run.json");
  if (!in) return folder.filename().string();
  try {
    return nlohmann::json::parse(in).at("method").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw io::Error((folder / "run.json").string() + ": no usable 'method': " + e.what());
  }
}

void read_timing(const fs::path& file, RunData& run) {
  std::ifstream in(file);
  if (!in) return;
  std::string line;
  if (!std::getline(in, line)) return;
  const std::vector<std::string> header = split_commas(line);
  if (header.front() != "frame")
    throw io::Error(file.string() + ": the first column must be 'frame' (is it a finst run timing.csv?)");
  for (std::size_t j = 1; j < header.size(); ++j) {
    std::string name = header[j];
    if (name.size() > 3 && name.compare(name.size() - 3, 3, "_ms") == 0) name.resize(name.size() - 3);
    run.stages.push_back(name);
  }
  run.stage_ms.assign(run.stages.size(), {});
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split_commas(line);
    if (cells.size() != header.size())
      throw io::Error(file.string() + ":" + std::to_string(n) + ": " + std::to_string(cells.size()) + " fields, the header has " +
                      std::to_string(header.size()));
    for (std::size_t j = 0; j < run.stages.size(); ++j) {
      const std::string& cell = cells[j + 1];
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0')
        throw io::Error(file.string() + ":" + std::to_string(n) + ": '" + cell + "' is not a number");
      run.stage_ms[j].push_back(v);
    }
  }
}

const char* method_colour(const std::string& name) {
  if (name == "proposed") return "#d62728";
  if (name == "location_only" || name == "location") return "#1f77b4";
  if (name == "feature_only" || name == "feature") return "#2ca02c";
  return "#7f7f7f";
}

constexpr const char* stage_colours[] = {"#000000", "#1f77b4", "#17becf", "#bcbd22", "#9467bd", "#d62728", "#ff7f0e", "#8c564b"};

// A number for the table; "–" (HTML) or "-" (the terminal's table) when there is none.
std::string fixed(double v, int digits, const char* none = "–") {
  if (!std::isfinite(v)) return none;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

Series finite(const std::vector<double>& values) {
  Series s;
  for (const double v : values)
    if (std::isfinite(v)) s.add(v);
  return s;
}

const std::vector<double>* total_time(const RunData& run) {
  for (std::size_t j = 0; j < run.stages.size(); ++j)
    if (run.stages[j] == "total") return &run.stage_ms[j];
  return nullptr;
}

// Frames to show: the `count` lowest-PMOTA scored frames (earliest first on
// ties) at least 10 frames apart, or without truth the first, middle and last.
std::vector<std::size_t> frames_to_show(const RunData& run, int count) {
  std::vector<std::size_t> frames;
  if (run.score) {
    for (std::size_t i = 0; i < run.pmota.size(); ++i)
      if (std::isfinite(run.pmota[i])) frames.push_back(i);
    std::stable_sort(frames.begin(), frames.end(), [&](std::size_t a, std::size_t b) { return run.pmota[a] < run.pmota[b]; });
    // At least 10 frames apart, so that one bad stretch does not fill every thumbnail.
    std::vector<std::size_t> chosen;
    for (const std::size_t k : frames) {
      if (chosen.size() == static_cast<std::size_t>(count)) break;
      if (std::all_of(chosen.begin(), chosen.end(), [&](std::size_t c) { return (k > c ? k - c : c - k) >= 10; }))
        chosen.push_back(k);
    }
    frames = std::move(chosen);
  } else if (run.frames > 0) {
    frames = {0, run.frames / 2, run.frames - 1};
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  }
  return frames;
}

struct ReportOptions {
  std::vector<std::string> results;
  std::string truth, output;
  bool ignore_hand = false;
  int worst = 3;
};

// The runs of the result folders, scored against the truth when there is one;
// runs of the same method told apart by folder.
std::vector<RunData> load_runs(const ReportOptions& o, const eval::PmotaOptions& options, const std::optional<io::PcdSequence>& truth,
                               std::vector<fs::path>& inputs) {
  std::vector<RunData> runs;
  for (const auto& folder : o.results) {
    RunData run;
    run.folder = folder;
    run.name = method_of(folder);
    run.frames = io::PcdSequence(folder).size();
    inputs.push_back(folder);
    run.input_frames = frames_of(folder, {});
    if (!run.input_frames.empty()) inputs.push_back(run.input_frames);
    read_timing(run.folder / "timing.csv", run);
    run.events = read_rectification_events(run.folder / "tracks.csv");
    runs.push_back(std::move(run));
  }
  if (truth) {
    std::vector<fs::path> folders;
    for (const auto& run : runs) folders.push_back(run.folder);
    // A finst sim truth has a hand: the other reading too, in the same pass.
    std::vector<eval::PmotaOptions> readings{options};
    if (const auto hand = sim_hand_label(o.truth)) readings.push_back(other_reading(options, *hand, o.ignore_hand));
    Progress progress("finst report: scoring");
    auto scores = score_folders(o.truth, folders, readings, [&](int done, int total) { progress.update(done, total); });
    progress.finish();
    for (std::size_t r = 0; r < runs.size(); ++r) {
      for (const auto& f : scores[0][r].per_frame) runs[r].pmota.push_back(f.pmota);
      runs[r].score = std::move(scores[0][r]);
      if (scores.size() > 1) runs[r].other_score = std::move(scores[1][r]);
    }
  }
  // The same method twice: tell the runs apart by folder (counted before any is renamed).
  std::map<std::string, int> uses;
  for (const auto& run : runs) ++uses[run.name];
  for (auto& run : runs)
    if (uses[run.name] > 1) run.name += " (" + run.folder.filename().string() + ")";
  return runs;
}

// Table I, in the page and on stdout.
// `ignore_hand`: the reading of the first PMOTA columns (the other, where
// the truth has a hand, in the column after them).
std::string summary_html(const std::vector<RunData>& runs, bool ignore_hand) {
  const bool both = !runs.empty() && runs.front().other_score.has_value();
  const std::string reading = std::string("hand ") + (ignore_hand ? "not scored" : "scored");
  const std::string other = std::string("hand ") + (ignore_hand ? "scored" : "not scored");
  std::string html;
  html += "<h2>Summary (as the paper's Table I)</h2>\n<table class=\"summary\">\n<tr><th class=\"name\">method</th>"
          "<th>PMOTA mean" + (both ? ", " + reading : std::string()) +
          "</th><th>std</th><th>pooled</th><th>ID switches</th>" +
          (both ? "<th>PMOTA mean, " + other + "</th><th>std</th>" : std::string()) +
          "<th>ms/frame mean</th><th>std</th><th>p99</th><th>frames</th><th class=\"name\">folder</th></tr>\n";
  std::printf("%-24s %8s %7s %8s %5s %9s %7s %7s%s\n", "method", "PMOTA", "std", "pooled", "IDsw", "ms/frame", "std", "p99",
              both ? ("  PMOTA, " + other).c_str() : "");
  for (const auto& run : runs) {
    const Series t = total_time(run) ? finite(*total_time(run)) : Series{};
    const double pm = run.score ? run.score->pmota_mean : std::nan("");
    const double ps = run.score ? run.score->pmota_std : std::nan("");
    const double pp = run.score ? run.score->pmota_pooled : std::nan("");
    const std::string idsw = run.score ? std::to_string(run.score->totals.id_switches) : "–";
    const std::string other_cells =
        both ? "<td>" + fixed(run.other_score->pmota_mean, 4) + "</td><td>" + fixed(run.other_score->pmota_std, 4) + "</td>" : std::string();
    html += "<tr><td class=\"name\">" + html_escape(run.name) + "</td><td>" + fixed(pm, 4) + "</td><td>" + fixed(ps, 4) +
            "</td><td>" + fixed(pp, 4) + "</td><td>" + idsw + "</td>" + other_cells + "<td>" + fixed(t.mean(), 2) + "</td><td>" +
            fixed(t.stddev(), 2) + "</td><td>" + fixed(t.quantile(0.99), 2) + "</td><td>" + std::to_string(run.frames) +
            "</td><td class=\"name\"><code>" + html_escape(run.folder.string()) + "</code></td></tr>\n";
    std::printf("%-24s %8s %7s %8s %5s %9s %7s %7s%s\n", run.name.c_str(), fixed(pm, 4, "-").c_str(),
                fixed(ps, 4, "-").c_str(), fixed(pp, 4, "-").c_str(), run.score ? idsw.c_str() : "-",
                fixed(t.mean(), 2, "-").c_str(), fixed(t.stddev(), 2, "-").c_str(), fixed(t.quantile(0.99), 2, "-").c_str(),
                both ? ("  " + fixed(run.other_score->pmota_mean, 4)).c_str() : "");
  }
  html += "</table>\n<p>PMOTA: eq 11 per frame, mean and population std over the frames with truth objects; pooled: "
          "over all points of all frames. Time: the whole <code>process()</code> call per frame, from timing.csv.</p>\n";

  return html;
}

// PMOTA per frame, all runs together and one by one.
std::string pmota_html(const std::vector<RunData>& runs) {
  std::string html;
  html += "<h2>PMOTA per frame (as the paper's Fig. 10)</h2>\n";
  std::vector<PlotLine> all;
  for (const auto& run : runs) all.push_back({run.name, method_colour(run.name), run.pmota});
  PlotSpec spec{"plot pmota-all", "All methods", "frame", "PMOTA", 0, 1};
  html += svg_line_plot(spec, all);
  for (const auto& run : runs) {
    PlotSpec one{"plot pmota", "PMOTA per frame: " + run.name, "frame", "PMOTA", 0, 1};
    html += "<div class=\"method\">\n" + svg_line_plot(one, {{run.name, method_colour(run.name), run.pmota}}) + "</div>\n";
  }
  return html;
}

std::string timing_html(const std::vector<RunData>& runs) {
  std::string html;
  html += "<h2>Time per frame and stage</h2>\n";
  for (const auto& run : runs) {
    if (run.stages.empty()) {
      html += "<p>" + html_escape(run.name) + ": no timing.csv in the folder.</p>\n";
      continue;
    }
    std::vector<PlotLine> lines;
    for (std::size_t j = 0; j < run.stages.size(); ++j)
      lines.push_back({run.stages[j], stage_colours[j % std::size(stage_colours)], run.stage_ms[j]});
    PlotSpec spec{"plot timing", "Time per stage: " + run.name, "frame", "ms", 0, 0};
    html += "<div class=\"method\">\n" + svg_line_plot(spec, lines) + "</div>\n";
  }

  return html;
}

// The worst frames of each run (all, without truth), drawn with the truth beside.
std::string frames_html(const std::vector<RunData>& runs, const ReportOptions& o, const std::optional<io::PcdSequence>& truth) {
  std::string html;
  html += std::string("<h2>") + (truth ? "Worst frames" : "Frames") + "</h2>\n";
  for (const auto& run : runs) {
    const io::PcdSequence seq(run.folder);
    html += "<h3>" + html_escape(run.name) + "</h3>\n";
    for (const std::size_t k : frames_to_show(run, o.worst)) {
      if (io::read_pcd_header(seq.path(k)).height <= 1) {
        html += "<p>frame " + std::to_string(k) + ": not organized, no image.</p>\n";
        continue;
      }
      const Image figure = sequence_figure(seq, truth ? &*truth : nullptr, run.events, k, run.input_frames);
      const Image thumb = downscale(figure, (figure.width + 719) / 720);
      html += "<figure><img alt=\"frame " + std::to_string(k) + "\" width=\"" + std::to_string(thumb.width) +
              "\" height=\"" + std::to_string(thumb.height) + "\" src=\"data:image/png;base64," +
              base64(encode_png(thumb)) + "\"><figcaption>frame " + std::to_string(k) + " (" +
              html_escape(seq.path(k).filename().string()) + ")" +
              (run.score ? ", PMOTA " + fixed(run.pmota[k], 4) : std::string()) + "</figcaption></figure>\n";
    }
  }
  return html;
}

}  // namespace

Runner add_report(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  app.add_option("--result", o->results, "A finst run output folder (repeat for each method)")->required();
  app.add_option("--truth", o->truth, "Folder of the truth frames: per-frame PMOTA and the truth beside each thumbnail");
  app.add_flag("--ignore-hand", o->ignore_hand, "Treat the hand of a finst sim sequence as background");
  app.add_option("--worst", o->worst, "Thumbnails of the n worst frames of each method")
      ->check(CLI::Range(0, 50))
      ->capture_default_str();
  app.add_option("--output", o->output, "Folder for report.html (never an input folder)")->required();
  return [o] {
    if (o->ignore_hand && o->truth.empty()) throw io::Error("--ignore-hand needs --truth");
    std::optional<io::PcdSequence> truth;
    std::vector<fs::path> inputs;
    eval::PmotaOptions options;
    if (!o->truth.empty()) {
      truth.emplace(o->truth);
      inputs.push_back(o->truth);
      if (o->ignore_hand) options.ignore_labels.push_back(hand_label_of(o->truth));
    }
    const std::vector<RunData> runs = load_runs(*o, options, truth, inputs);
    io::prepare_output_folder(o->output, inputs);
    const fs::path html_path = fs::path(o->output) / "report.html";

    std::string html;
    html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>finst report</title>\n";
    html += "<style>\nbody{font-family:sans-serif;margin:2em;max-width:1500px}table{border-collapse:collapse}"
            "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}"
            "td.name,th.name{text-align:left}figure{display:inline-block;margin:0 1em 1em 0}"
            "figcaption{font-size:small}\n</style>\n</head>\n<body>\n";
    html += "<h1>finst report</h1>\n<p>finst " + html_escape(finst::version()) + "; ";
    html += truth ? "truth <code>" + html_escape(o->truth) + "</code>" + (o->ignore_hand ? " (hand not scored)" : "")
                  : std::string("no truth given, so no PMOTA");
    html += "; " + std::to_string(runs.size()) + " run(s).</p>\n";
    html += summary_html(runs, o->ignore_hand);
    if (truth) html += pmota_html(runs);
    html += timing_html(runs);
    html += frames_html(runs, *o, truth);
    html += "</body>\n</html>\n";
    std::ofstream out(html_path, std::ios::binary);
    out << html;
    out.close();
    if (!out) throw io::Error(html_path.string() + ": cannot write");
    std::cout << "finst report: " << html_path.string() << '\n';
    return 0;
  };
}

}  // namespace finst::cli
