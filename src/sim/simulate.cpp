// finst — frame analysis and writing a rendered scenario to disk.
// SPDX-License-Identifier: BSD-3-Clause
#include "finst/io/output_folder.hpp"
#include "finst/io/pcd_sequence.hpp"
#include "finst/io/sequence_info.hpp"
#include "finst/sim/scenario.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <set>
#include <unordered_map>

namespace finst::sim {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  const auto b = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffffu; };
  return b(x) | (b(y) << 21) | (b(z) << 42);
}

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

FrameAnalysis analyse_frame(const pcl::PointCloud<pcl::PointXYZRGBL>& cloud, double leaf, double tolerance,
                            std::size_t min_piece_voxels) {
  FrameAnalysis a;
  // 1. Voxel centroids per label.
  struct Voxel {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    std::uint32_t label = 0;
  };
  std::unordered_map<std::uint64_t, std::size_t> index;  // (voxel, label) → slot
  std::vector<Voxel> voxels;
  for (const auto& p : cloud) {
    if (p.label == 0 || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    ++a.visible[p.label];
    const std::uint64_t k = cell_key(static_cast<std::int64_t>(std::floor(p.x / leaf)),
                                     static_cast<std::int64_t>(std::floor(p.y / leaf)),
                                     static_cast<std::int64_t>(std::floor(p.z / leaf))) *
                                31 +
                            p.label;
    auto [it, fresh] = index.emplace(k, voxels.size());
    if (fresh) voxels.push_back({Eigen::Vector3d::Zero(), 0, p.label});
    Voxel& v = voxels[it->second];
    v.sum += Eigen::Vector3d(p.x, p.y, p.z);
    ++v.n;
  }
  std::vector<Eigen::Vector3d> c(voxels.size());
  for (std::size_t i = 0; i < voxels.size(); ++i) c[i] = voxels[i].sum / static_cast<double>(voxels[i].n);
  // 2. Neighbours within the tolerance, through a grid of tolerance-sized cells.
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  const auto cell = [&](const Eigen::Vector3d& q) {
    return Eigen::Vector3i(static_cast<int>(std::floor(q.x() / tolerance)), static_cast<int>(std::floor(q.y() / tolerance)),
                           static_cast<int>(std::floor(q.z() / tolerance)));
  };
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3i g = cell(c[i]);
    grid[cell_key(g.x(), g.y(), g.z())].push_back(i);
  }
  UnionFind uf(c.size());
  std::set<std::pair<std::uint32_t, std::uint32_t>> contacts;
  const double tol2 = tolerance * tolerance;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3i g = cell(c[i]);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(cell_key(g.x() + dx, g.y() + dy, g.z() + dz));
          if (it == grid.end()) continue;
          for (const std::size_t j : it->second) {
            if (j <= i || (c[i] - c[j]).squaredNorm() > tol2) continue;
            const std::uint32_t li = voxels[i].label, lj = voxels[j].label;
            if (li == lj)
              uf.unite(i, j);
            else
              contacts.insert({std::min(li, lj), std::max(li, lj)});
          }
        }
  }
  std::map<std::size_t, std::size_t> component_size;
  for (std::size_t i = 0; i < c.size(); ++i) ++component_size[uf.find(i)];
  for (const auto& [root, size] : component_size) {
    int& pieces = a.pieces[voxels[root].label];
    if (size >= min_piece_voxels) ++pieces;
  }
  a.contacts.assign(contacts.begin(), contacts.end());
  return a;
}

SimulationSummary simulate(const ScenarioConfig& config, const fs::path& out, bool compressed,
                           const std::function<void(int, int)>& progress) {
  const Scenario scenario(config);
  io::prepare_output_folder(out, {});
  const Camera& cam = scenario.camera();
  const Eigen::Isometry3d world_to_camera = cam.pose.inverse();
  const std::uint32_t hand = scenario.hand_label();

  json objects = json::array();
  for (const auto& o : scenario.objects())
    objects.push_back({{"label", o.label},
                       {"shape", o.shape == Shape::box ? "box" : "cylinder"},
                       {"size", {o.size.x(), o.size.y(), o.size.z()}},
                       {"colour", {o.colour[0], o.colour[1], o.colour[2]}},
                       {"role", o.role}});
  json frames = json::array();
  SimulationSummary summary;
  summary.frames = config.frames;
  std::map<std::uint32_t, int> split_run, hidden_run;
  Renderer renderer;
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  for (int k = 0; k < config.frames; ++k) {
    scenario.render_frame(k, renderer, cloud);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.pcd", k);
    io::write_labelled(out / name, cloud, compressed);
    const FrameAnalysis fa = analyse_frame(cloud);

    json poses = json::array();
    for (std::size_t i = 0; i < scenario.objects().size(); ++i) {
      const auto& o = scenario.objects()[i];
      const ObjectPose p = scenario.pose_at(i, k);
      Eigen::Isometry3d world = Eigen::Isometry3d::Identity();
      world.linear() = Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      world.translation() = p.base + 0.5 * o.size.z() * Eigen::Vector3d::UnitZ();
      const Eigen::Isometry3d in_cam = world_to_camera * world;
      const Eigen::Quaterniond q(in_cam.linear());
      const Eigen::Vector3d t = in_cam.translation();
      const auto vis = fa.visible.find(o.label);
      const auto pcs = fa.pieces.find(o.label);
      const std::size_t visible = vis == fa.visible.end() ? 0 : vis->second;
      const int pieces = pcs == fa.pieces.end() ? 0 : pcs->second;
      poses.push_back({{"label", o.label},
                       {"centre", {t.x(), t.y(), t.z()}},
                       {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                       {"visible_points", visible},
                       {"pieces", pieces}});
      // Runs of split and hidden frames.
      const bool split = pieces >= 2, hidden = visible == 0;
      split_run[o.label] = split ? split_run[o.label] + 1 : 0;
      hidden_run[o.label] = hidden ? hidden_run[o.label] + 1 : 0;
      summary.split_frames[o.label] += split;
      summary.hidden_frames[o.label] += hidden;
      summary.longest_split_run[o.label] = std::max(summary.longest_split_run[o.label], split_run[o.label]);
      summary.longest_hidden_run[o.label] = std::max(summary.longest_hidden_run[o.label], hidden_run[o.label]);
    }
    bool object_contact = false, hand_contact = false;
    json contacts = json::array();
    for (const auto& [a, b] : fa.contacts) {
      contacts.push_back({a, b});
      (b == hand ? hand_contact : object_contact) = true;
    }
    summary.contact_frames += object_contact;
    summary.hand_contact_frames += hand_contact;
    const auto hv = fa.visible.find(hand);
    frames.push_back({{"frame", k},
                      {"file", name},
                      {"objects", poses},
                      {"hand_visible_points", hv == fa.visible.end() ? 0 : hv->second},
                      {"contacts", contacts}});
    if (progress) progress(k + 1, config.frames);
  }

  io::SequenceInfo info;
  info.frame_rate = config.frame_rate;
  info.intrinsics = io::Intrinsics{cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy};
  io::WorkspaceInfo ws;
  const Eigen::Vector3d centre = scenario.workspace_centre();
  ws.centre = std::array<double, 3>{centre.x(), centre.y(), centre.z()};
  ws.radius = Scenario::kWorkspaceRadius;
  info.workspace = ws;
  io::write_sequence_info(out, info);

  const auto to_json = [](const std::map<std::uint32_t, int>& m) {
    json j = json::object();
    for (const auto& [k, v] : m) j[std::to_string(k)] = v;
    return j;
  };
  const Eigen::Vector3d n = world_to_camera.linear() * Eigen::Vector3d::UnitZ();
  const double d = -n.dot(world_to_camera.translation());
  json truth = {{"format", "finst-truth"},
                {"version", 1},
                {"scenario", to_string(config.kind)},
                {"seed", config.seed},
                {"frames", config.frames},
                {"frame_rate", config.frame_rate},
                {"noise", config.noise},
                {"hand_label", hand},
                {"table_plane_camera", {n.x(), n.y(), n.z(), d}},
                {"objects", objects},
                {"summary",
                 {{"contact_frames", summary.contact_frames},
                  {"hand_contact_frames", summary.hand_contact_frames},
                  {"split_frames", to_json(summary.split_frames)},
                  {"hidden_frames", to_json(summary.hidden_frames)},
                  {"longest_split_run", to_json(summary.longest_split_run)},
                  {"longest_hidden_run", to_json(summary.longest_hidden_run)}}},
                {"per_frame", frames}};
  std::ofstream f(out / "truth.json");
  f << truth.dump(1) << '\n';
  if (!f) throw io::Error((out / "truth.json").string() + ": cannot write");
  return summary;
}

}  // namespace finst::sim
