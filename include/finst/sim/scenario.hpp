// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The scripted manipulation scenarios of the test bed (SPEC §8): a hand
// stacks, unstacks or passes over boxes and cylinders on a table, seen by a
// depth camera 0.9 m above the table, with per-point truth.
#pragma once

#include "finst/sim/scene.hpp"

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace finst::sim {

/// apart: objects slide and turn on the table on their own, never touching,
/// the hand out of view — the no-contact control case.
enum class ScenarioKind { stacking, unstacking, occluding, apart };

/// "stacking" / "unstacking" / "occluding" / "apart"; throws std::invalid_argument otherwise.
ScenarioKind parse_scenario_kind(const std::string& name);
const char* to_string(ScenarioKind kind);

/// The fewest objects a scenario can have: unstacking takes a pile of three apart.
inline int min_objects(ScenarioKind kind) { return kind == ScenarioKind::unstacking ? 3 : 2; }

struct ScenarioConfig {
  ScenarioKind kind = ScenarioKind::stacking;
  std::uint64_t seed = 1;
  int frames = 300;        ///< at 30 Hz: 10 s
  int objects = 3;         ///< objects on the table (unstacking needs ≥ 3, stacking ≥ 2)
  bool noise = true;       ///< structured-light noise, quantisation, dropped pixels
  double frame_rate = 30;  ///< [Hz]
};

/// An object of the scene (the hand is not one of them).
struct ObjectSpec {
  std::uint32_t label = 0;
  Shape shape = Shape::box;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: x y z extents; cylinder: diameter, diameter, height
  Colour colour{0, 0, 0};
  std::string role;  ///< what the script does with it: "carried", "base", "pile", "hidden", "split", "bystander", "sliding"
};

/// A rigid pose of an object: the centre of its base on the table side.
struct ObjectPose {
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  ///< world, centre of the bottom face
  double yaw = 0;                                  ///< rotation about world z [rad]
};

/// A seeded scenario: objects, camera and the hand's script. Frames are
/// rendered on demand; `scene_at(k)` is a pure function of the config and k.
class Scenario {
 public:
  /// Throws std::invalid_argument for a config it cannot honour (frames < 30,
  /// too few or too many objects, frame rate ≤ 0).
  explicit Scenario(const ScenarioConfig& config);

  const ScenarioConfig& config() const { return config_; }
  const Camera& camera() const { return camera_; }
  const std::vector<ObjectSpec>& objects() const { return objects_; }
  std::uint32_t hand_label() const { return static_cast<std::uint32_t>(objects_.size() + 1); }
  /// The workspace (SPEC §1), in the camera frame: a sphere of
  /// kWorkspaceRadius around the point where the optical axis meets the
  /// table. sequence.json names it; the truth labels no point outside it
  /// (SPEC §7: 0 = none, "table, outside, no depth"): the forearm beyond it
  /// is not an object of the scene, and no front end keeps it.
  Eigen::Vector3d workspace_centre() const;
  static constexpr double kWorkspaceRadius = 0.5;  ///< [m]

  ObjectPose pose_at(std::size_t object, int frame) const;
  Scene scene_at(int frame) const;
  /// Renders frame k with the scenario's noise, seeded by (seed, k); labels
  /// are the truth, 0 outside the workspace.
  pcl::PointCloud<pcl::PointXYZRGBL> render_frame(int frame) const;
  /// The same into `out`, reusing `renderer`'s buffers.
  void render_frame(int frame, Renderer& renderer, pcl::PointCloud<pcl::PointXYZRGBL>& out) const;

  /// One key pose of the hand's script; the hand moves smoothly between keys.
  struct HandKey {
    double frame = 0;
    Eigen::Vector3d palm = Eigen::Vector3d::Zero();  ///< world
    double yaw = 0;          ///< 0: fingers point to −x (the hand enters from the image's right)
    double grip = 0;         ///< 0 open and flat … 1 fingers down around an object
    double point = 0;        ///< 0 … 1 index finger extended, the others curled
    double half_width = 0.03;  ///< half size of what the fingers close around
  };
  /// The hand carries `object` from frame `start` to frame `end`.
  struct Carry {
    std::size_t object = 0;
    double start = 0, end = 0;
  };
  HandKey hand_at(double frame) const;
  std::vector<Primitive> hand_primitives(const HandKey& key) const;

 private:
  ScenarioConfig config_;
  Camera camera_;
  Scene base_scene_;
  std::vector<ObjectSpec> objects_;
  std::vector<ObjectPose> initial_;
  std::vector<ObjectPose> drift_;  ///< per object: displacement and turn over the whole sequence (apart)
  std::vector<HandKey> keys_;
  std::vector<Carry> carries_;
};

/// What a rendered frame shows, from its labels (independent of the script):
/// visible pixels per label, the pieces each object falls into under 20 mm
/// Euclidean clustering of its 10 mm voxels (pieces of ≥ `min_piece_voxels`),
/// and the pairs of labels whose voxels come within 20 mm (clustering merges them).
struct FrameAnalysis {
  std::map<std::uint32_t, std::size_t> visible;
  std::map<std::uint32_t, int> pieces;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> contacts;  ///< (a < b)
};
FrameAnalysis analyse_frame(const pcl::PointCloud<pcl::PointXYZRGBL>& cloud, double leaf = 0.01,
                            double tolerance = 0.02, std::size_t min_piece_voxels = 30);

/// What `simulate` rendered, in numbers (also in truth.json's "summary").
struct SimulationSummary {
  int frames = 0;
  int contact_frames = 0;       ///< frames where two objects (not the hand) touch
  int hand_contact_frames = 0;  ///< frames where the hand touches an object
  std::map<std::uint32_t, int> split_frames;   ///< per object: frames seen in ≥ 2 pieces
  std::map<std::uint32_t, int> hidden_frames;  ///< per object: frames with no visible pixel
  std::map<std::uint32_t, int> longest_split_run;
  std::map<std::uint32_t, int> longest_hidden_run;
};

/// Renders the whole scenario into `out` (which must be new, empty or a finst
/// output folder): frame_00000.pcd … (organized PointXYZRGBL, label = truth),
/// sequence.json and truth.json (objects, hand label, per-frame poses in the
/// camera frame, visible pixels, contacts, split and hidden frames).
/// `compressed` writes binary_compressed instead of binary PCD.
SimulationSummary simulate(const ScenarioConfig& config, const std::filesystem::path& out, bool compressed = true,
                           const std::function<void(int, int)>& progress = {});

}  // namespace finst::sim
