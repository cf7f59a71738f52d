// finst — images of labelled frames.
// SPDX-License-Identifier: BSD-3-Clause
#include "frame_image.hpp"
#include "text.hpp"

#include "finst/io/error.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <vector>

namespace finst::cli {
namespace fs = std::filesystem;


std::map<std::size_t, FrameEvents> read_rectification_events(const std::filesystem::path& tracks_csv) {
  std::map<std::size_t, FrameEvents> out;
  std::ifstream in(tracks_csv);
  if (!in) return out;
  std::string line;
  if (!std::getline(in, line)) return out;
  const std::vector<std::string> header = split_commas(line);
  const auto column = [&](const char* name) -> std::size_t {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw io::Error(tracks_csv.string() + ": no '" + name + "' column in the header (is it a finst run tracks.csv?)");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_frame = column("frame"), c_id = column("track_id"), c_rect = column("rectified");
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const std::vector<std::string> f = split_commas(line);
    const auto bad = [&](const std::string& why) {
      return io::Error(tracks_csv.string() + ":" + std::to_string(n) + ": " + why);
    };
    if (f.size() <= std::max({c_frame, c_id, c_rect})) throw bad("too few fields");
    const std::string& r = f[c_rect];
    if (r != "merged" && r != "split") continue;
    try {
      std::size_t used_frame = 0, used_id = 0;
      const unsigned long long frame = std::stoull(f[c_frame], &used_frame);
      const unsigned long id = std::stoul(f[c_id], &used_id);
      if (used_frame != f[c_frame].size() || used_id != f[c_id].size()) throw std::invalid_argument("trailing text");
      out[static_cast<std::size_t>(frame)][static_cast<std::uint32_t>(id)] = r == "merged" ? 'M' : 'S';
    } catch (const std::exception&) {
      throw bad("frame and track_id must be non-negative integers");
    }
  }
  return out;
}

int text_scale(int width) { return std::max(1, (width + 399) / 400); }

Image labelled_image(const pcl::PointCloud<pcl::PointXYZRGBL>& cloud, const FrameEvents& events,
                     const std::string& caption, const std::string& source) {
  if (cloud.height <= 1 || cloud.width == 0 || cloud.size() != static_cast<std::size_t>(cloud.width) * cloud.height)
    throw io::Error(source + ": not an organized cloud (" + std::to_string(cloud.width) + " x " +
                    std::to_string(cloud.height) + "); only organized frames can be drawn as images");
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  Image image(w, h);
  struct Extent {
    double sx = 0, sy = 0;
    std::size_t n = 0;
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  };
  std::map<std::uint32_t, Extent> objects;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto& p = cloud.at(x, y);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      std::uint8_t* px = image.at(x, y);
      px[0] = p.r, px[1] = p.g, px[2] = p.b;
      if (p.label == 0) continue;
      image.set(x, y, blend(px, label_colour(p.label), overlay_weight));
      Extent& e = objects[p.label];
      e.sx += x, e.sy += y, ++e.n;
      e.x0 = std::min(e.x0, x), e.y0 = std::min(e.y0, y), e.x1 = std::max(e.x1, x), e.y1 = std::max(e.y1, y);
    }
  const int scale = text_scale(w);
  for (const auto& [label, e] : objects) {
    std::string text = std::to_string(label);
    const auto ev = events.find(label);
    if (ev != events.end()) {
      text += ev->second;
      draw_rectangle(image, e.x0 - 1, e.y0 - 1, e.x1 + 1, e.y1 + 1, {255, 255, 255});
    }
    const int cx = static_cast<int>(std::lround(e.sx / static_cast<double>(e.n)));
    const int cy = static_cast<int>(std::lround(e.sy / static_cast<double>(e.n)));
    draw_text(image, cx - text_width(text, scale) / 2, cy - 4 * scale, text, scale);
  }
  if (!caption.empty()) draw_text(image, 0, 0, caption, scale);
  return image;
}

Image frame_figure(const pcl::PointCloud<pcl::PointXYZRGBL>& result, const std::string& result_source,
                   const pcl::PointCloud<pcl::PointXYZRGBL>* truth, const std::string& truth_source,
                   const FrameEvents& events) {
  Image right = labelled_image(result, events, "RESULT", result_source);
  if (!truth) return right;
  if (truth->width != result.width || truth->height != result.height)
    throw io::Error(truth_source + ": " + std::to_string(truth->width) + " x " + std::to_string(truth->height) +
                    ", but the result " + result_source + " is " + std::to_string(result.width) + " x " +
                    std::to_string(result.height));
  const Image left = labelled_image(*truth, {}, "TRUTH", truth_source);
  return side_by_side(left, right, 4);
}

Image sequence_figure(const io::PcdSequence& result, const io::PcdSequence* truth,
                      const std::map<std::size_t, FrameEvents>& events, std::size_t k, const fs::path& frames) {
  const auto points_of = [&](const fs::path& file) { return frames.empty() ? fs::path() : frames / file.filename(); };
  const auto frame = io::read_result(result.path(k), points_of(result.path(k)));
  std::optional<io::Frame<pcl::PointXYZRGBL>> truth_frame;
  if (truth) truth_frame = io::read_result(truth->path(k), points_of(truth->path(k)));
  const auto ev = events.find(k);
  return frame_figure(*frame.cloud, result.path(k).string(), truth_frame ? truth_frame->cloud.get() : nullptr,
                      truth ? truth->path(k).string() : std::string(), ev == events.end() ? FrameEvents{} : ev->second);
}

fs::path frames_of(const fs::path& result_dir, const std::string& given) {
  const fs::path file = result_dir / "run.json";
  std::ifstream in(file);
  std::string fields = "all";
  fs::path recorded;
  if (in) {
    try {
      const auto run = nlohmann::json::parse(in);
      fields = run.value("fields", std::string("all"));
      recorded = run.value("input_frames", std::string());
    } catch (const nlohmann::json::exception& e) {
      throw io::Error(file.string() + ": not a finst run.json: " + e.what());
    }
  }
  const fs::path frames = given.empty() ? recorded : fs::path(given);
  if (fields != "label") return frames;
  std::error_code ec;
  if (frames.empty() || !fs::is_directory(frames, ec))
    throw io::Error(result_dir.string() + ": holds labels only (finst run --fields label), and the frames they label" +
                    (frames.empty() ? std::string() : " (" + frames.string() + ")") +
                    " are not there: give their folder with --frames");
  return frames;
}

}  // namespace finst::cli
