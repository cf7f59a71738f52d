// finst — sequence.json.
// SPDX-License-Identifier: BSD-3-Clause
#include "finst/io/sequence_info.hpp"

#include <nlohmann/json.hpp>

#include <fstream>

namespace finst::io {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Reader {
  const fs::path& path;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error(path.string() + ": '" + key + "' " + what);
  }
  double positive(const json& j, const std::string& key) const {
    if (!j.is_number()) fail(key, "must be a number");
    const double v = j.get<double>();
    if (!(v > 0) || !std::isfinite(v)) fail(key, "must be > 0");
    return v;
  }
  double number(const json& j, const std::string& key) const {
    if (!j.is_number()) fail(key, "must be a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(key, "must be finite");
    return v;
  }
  std::array<double, 3> vec3(const json& j, const std::string& key) const {
    if (!j.is_array() || j.size() != 3) fail(key, "must be an array of 3 numbers");
    return {number(j[0], key), number(j[1], key), number(j[2], key)};
  }
};

}  // namespace

SequenceInfo read_sequence_info(const fs::path& folder) {
  const fs::path path = folder / sequence_info_file;
  SequenceInfo info;
  std::error_code ec;
  if (!fs::exists(path, ec)) return info;
  std::ifstream in(path);
  if (!in) throw Error(path.string() + ": cannot open");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(path.string() + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw Error(path.string() + ": must hold a JSON object");
  const Reader r{path};
  if (j.contains("frame_rate")) info.frame_rate = r.positive(j["frame_rate"], "frame_rate");
  if (j.contains("intrinsics")) {
    const json& k = j["intrinsics"];
    if (!k.is_object()) r.fail("intrinsics", "must be an object");
    Intrinsics in_;
    if (k.contains("width")) in_.width = static_cast<int>(r.positive(k["width"], "intrinsics.width"));
    if (k.contains("height")) in_.height = static_cast<int>(r.positive(k["height"], "intrinsics.height"));
    if (k.contains("fx")) in_.fx = r.positive(k["fx"], "intrinsics.fx");
    if (k.contains("fy")) in_.fy = r.positive(k["fy"], "intrinsics.fy");
    if (k.contains("cx")) in_.cx = r.number(k["cx"], "intrinsics.cx");
    if (k.contains("cy")) in_.cy = r.number(k["cy"], "intrinsics.cy");
    info.intrinsics = in_;
  }
  if (j.contains("workspace")) {
    const json& w = j["workspace"];
    if (!w.is_object()) r.fail("workspace", "must be an object");
    WorkspaceInfo ws;
    if (w.contains("centre")) ws.centre = r.vec3(w["centre"], "workspace.centre");
    if (w.contains("radius")) ws.radius = r.positive(w["radius"], "workspace.radius");
    if (w.contains("box_min") != w.contains("box_max")) r.fail("workspace", "needs both box_min and box_max");
    if (w.contains("box_min")) {
      ws.box_min = r.vec3(w["box_min"], "workspace.box_min");
      ws.box_max = r.vec3(w["box_max"], "workspace.box_max");
      for (int k = 0; k < 3; ++k)
        if (!((*ws.box_min)[k] < (*ws.box_max)[k])) r.fail("workspace.box_min", "must be < box_max on every axis");
    }
    info.workspace = ws;
  }
  return info;
}

void write_sequence_info(const fs::path& folder, const SequenceInfo& info) {
  json j = json::object();
  j["format"] = "finst-sequence";
  j["version"] = 1;
  if (info.frame_rate) j["frame_rate"] = *info.frame_rate;
  if (info.intrinsics) {
    const auto& k = *info.intrinsics;
    j["intrinsics"] = {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}};
  }
  if (info.workspace) {
    const auto& w = *info.workspace;
    json wj = {{"radius", w.radius}};
    if (w.centre) wj["centre"] = *w.centre;
    if (w.box_min) wj["box_min"] = *w.box_min;
    if (w.box_max) wj["box_max"] = *w.box_max;
    j["workspace"] = wj;
  }
  const fs::path path = folder / sequence_info_file;
  std::ofstream out(path);
  out << j.dump(2) << '\n';
  if (!out) throw Error(path.string() + ": cannot write");
}

}  // namespace finst::io
