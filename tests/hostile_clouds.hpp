// Hostile point clouds for finst's reliability tests and fuzzers: rendered
// table-top scenes of random (also flat, thin, tiny, huge, stacked or
// overlapping) objects, then damaged — NaN holes up to all of the cloud,
// infinities and absurd coordinates, every point the same, the organization
// dropped, the cloud cut to a few points or none — and the rules every
// Individuator result must keep, whatever it was given.
//
// The generator reads its decisions from a `Choices` source: an Rng for the
// tests, the fuzzer's bytes for the fuzzers (one decision, one draw).
#pragma once

#include "finst/pcl/individuator.hpp"
#include "finst/sim/scene.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <sstream>
#include <string>

namespace finst::testing {

/// Choices from a seeded Rng.
struct RngChoices {
  explicit RngChoices(std::uint64_t seed) : rng(seed) {}
  int integer(int lo, int hi) { return rng.integer(lo, hi); }
  double real(double lo, double hi) { return rng.uniform(lo, hi); }
  Rng rng;
};

/// The scenarios' camera (or one at `eye` looking at `target`) at another
/// resolution, the same field of view.
inline sim::Camera camera_at(int width, int height, const Eigen::Vector3d& eye = Eigen::Vector3d(0, -0.5, 0.9),
                             const Eigen::Vector3d& target = Eigen::Vector3d(0, 0.05, 0)) {
  auto cam = sim::Camera::looking_at(eye, target);
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = 525.0 * width / 640.0;
  cam.cx = 0.5 * (width - 1);
  cam.cy = 0.5 * (height - 1);
  return cam;
}

/// A rendered frame as a camera driver gives it: xyz and colour, no truth.
inline void as_camera_cloud(const pcl::PointCloud<pcl::PointXYZRGBL>& rendered, pcl::PointCloud<pcl::PointXYZRGB>& cloud) {
  cloud.resize(rendered.size());
  for (std::size_t i = 0; i < rendered.size(); ++i) {
    cloud[i].x = rendered[i].x;
    cloud[i].y = rendered[i].y;
    cloud[i].z = rendered[i].z;
    cloud[i].rgba = rendered[i].rgba;
  }
  cloud.width = rendered.width;  // resize() made it unorganized
  cloud.height = rendered.height;
  cloud.is_dense = false;
}

namespace detail {

template <typename Choices>
sim::Primitive hostile_primitive(Choices& c, std::uint32_t label) {
  using V3 = Eigen::Vector3d;
  V3 half;
  switch (c.integer(0, 11)) {
    case 0: half = V3(0.04, 0.0005, 0.05); break;   // flat: a board, 1 mm thick
    case 1: half = V3(0.003, 0.003, 0.08); break;    // a line: a thin rod
    case 2: half = V3(0.003, 0.003, 0.003); break;   // smaller than a voxel or two
    case 3: half = V3(0.3, 0.25, 0.2); break;        // larger than the workspace
    default: half = V3(c.real(0.01, 0.08), c.real(0.01, 0.08), c.real(0.01, 0.08)); break;
  }
  const double lying = c.integer(0, 3) == 0 ? c.real(0.0, 1.6) : 0.0;  // tipped over, up to ~90°
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(c.real(-3.2, 3.2), V3::UnitZ()) * Eigen::AngleAxisd(lying, V3::UnitX())).toRotationMatrix();
  // Resting on the table (mostly), hovering or sunk into it; objects placed
  // at random overlap or stand on each other now and then.
  const double z = c.integer(0, 2) != 0 ? half.z() : c.real(-0.05, 0.3);
  const V3 centre(c.real(-0.3, 0.3), c.real(-0.2, 0.3), z);
  const sim::Colour colour{static_cast<std::uint8_t>(c.integer(0, 255)), 90, 180};
  switch (c.integer(0, 2)) {
    case 0: return sim::Primitive::cylinder(centre, rotation, half.x(), 2 * half.z(), label, colour);
    case 1: return sim::Primitive::capsule(centre, centre + rotation * V3(0, 0, 2 * half.z()), std::min(half.x(), 0.08), label, colour);
    default: return sim::Primitive::box(centre, rotation, 2 * half, label, colour);
  }
}

inline float extreme_value(int which) {
  switch (which) {
    case 0: return 1e6f;
    case 1: return -1e6f;
    case 2: return 1e30f;
    case 3: return std::numeric_limits<float>::infinity();
    case 4: return -std::numeric_limits<float>::infinity();
    case 5: return std::numeric_limits<float>::max();
    case 6: return std::numeric_limits<float>::denorm_min();
    case 7: return std::numeric_limits<float>::quiet_NaN();
    default: return 0.0f;
  }
}

}  // namespace detail

/// One hostile frame. `renderer` keeps its buffers between calls.
template <typename Choices>
pcl::PointCloud<pcl::PointXYZRGB> hostile_frame(Choices& c, sim::Renderer& renderer) {
  using V3 = Eigen::Vector3d;
  sim::Scene scene;
  if (c.integer(0, 7) == 0) {  // no table in view: only the floor
    scene.table.x_min = 10;
    scene.table.x_max = 11;
  }
  const int objects = c.integer(0, 6);
  for (int k = 0; k < objects; ++k) scene.primitives.push_back(detail::hostile_primitive(c, static_cast<std::uint32_t>(k + 1)));

  static constexpr int kWidths[] = {1, 7, 160, 320, 320, 320};  // objects need 160 or more to be found
  const int width = kWidths[c.integer(0, 5)];
  const int height = std::max(1, width * 3 / 4 + c.integer(-1, 1));
  const auto camera = camera_at(width, height, V3(c.real(-0.2, 0.2), c.real(-0.7, -0.4), c.real(0.7, 1.2)),
                                V3(c.real(-0.1, 0.1), c.real(-0.05, 0.15), 0));
  sim::DepthNoise noise;
  noise.enabled = c.integer(0, 3) != 0;
  Rng rng(static_cast<std::uint64_t>(c.integer(0, std::numeric_limits<int>::max())));
  pcl::PointCloud<pcl::PointXYZRGBL> rendered;
  renderer.render(scene, camera, noise, rng, rendered);

  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  as_camera_cloud(rendered, cloud);

  // Holes: none, some, 99 %, all.
  static constexpr double kHoles[] = {0.0, 0.0, 0.0, 0.3, 0.99, 1.0};
  const double holes = kHoles[c.integer(0, 5)];
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : cloud.points)
    if (holes > 0 && rng.uniform() < holes) p.x = p.y = p.z = nan;
  // Absurd coordinates on a few points, one axis or all three.
  const int absurd = c.integer(0, 2) == 0 ? c.integer(1, 6) : 0;
  for (int k = 0; k < absurd && !cloud.empty(); ++k) {
    auto& p = cloud[static_cast<std::size_t>(rng.integer(0, static_cast<int>(cloud.size()) - 1))];
    const float v = detail::extreme_value(c.integer(0, 8));
    switch (c.integer(0, 3)) {
      case 0: p.x = v; break;
      case 1: p.y = v; break;
      case 2: p.z = v; break;
      default: p.x = p.y = p.z = v; break;
    }
  }
  // Every point the same.
  if (c.integer(0, 11) == 0)
    for (auto& p : cloud.points) p = cloud.empty() ? p : cloud[0];
  // Organization dropped, or the cloud cut down to a few points or none.
  switch (c.integer(0, 9)) {
    case 0:
      cloud.width = static_cast<std::uint32_t>(cloud.size());
      cloud.height = 1;
      break;
    case 1: {
      const std::size_t n = std::min<std::size_t>(cloud.size(), static_cast<std::size_t>(c.integer(0, 3)));
      cloud.resize(n);  // unorganized after it: give width and height again
      cloud.width = static_cast<std::uint32_t>(n);
      cloud.height = 1;
      break;
    }
    default: break;
  }
  return cloud;
}

/// An endless small (160 × 120) stream: three lanes where an object stays
/// `life` frames, then is gone for `gap` (more than the tracker's window: its
/// track ends), then another one comes; and two boxes that slide into
/// contact and apart every 200 frames. For long runs.
class LongRunStream {
 public:
  static constexpr int kLife = 120, kGap = 12;

  /// Frame `k` into `cloud`; returns how many objects appear in it for the first time.
  int frame(int k, pcl::PointCloud<pcl::PointXYZRGB>& cloud) {
    using V3 = Eigen::Vector3d;
    sim::Scene scene;
    int appearing = 0;
    for (int lane = 0; lane < 3; ++lane) {
      const int t = k + 40 * lane, phase = t % (kLife + kGap), generation = t / (kLife + kGap);
      if (phase >= kLife) continue;
      appearing += phase == 0 || k == 0;
      const double size = 0.05 + 0.01 * (generation % 3);
      const V3 at(-0.25 + 0.12 * lane, 0.2 + 0.0005 * phase, size / 2);
      if (generation % 2 == 0)
        scene.primitives.push_back(sim::Primitive::box(at, Eigen::Matrix3d::Identity(), V3(size, size, size),
                                                       static_cast<std::uint32_t>(1 + lane), {200, 60, 60}));
      else
        scene.primitives.push_back(sim::Primitive::cylinder(at, Eigen::Matrix3d::Identity(), size / 2, size,
                                                            static_cast<std::uint32_t>(1 + lane), {60, 200, 60}));
    }
    const double gap = 0.02 * std::abs((k % 200) - 100) / 100.0;  // 2 cm apart … touching … apart
    scene.primitives.push_back(sim::Primitive::box(V3(0.07 - gap / 2, -0.05, 0.03), Eigen::Matrix3d::Identity(), V3(0.06, 0.06, 0.06), 4, {60, 60, 200}));
    scene.primitives.push_back(sim::Primitive::box(V3(0.14 + gap / 2, -0.05, 0.04), Eigen::Matrix3d::Identity(), V3(0.08, 0.08, 0.08), 5, {200, 200, 60}));
    Rng rng(static_cast<std::uint64_t>(k) + 1);
    renderer_.render(scene, camera_, sim::DepthNoise{}, rng, rendered_);
    as_camera_cloud(rendered_, cloud);
    return appearing;
  }

 private:
  sim::Camera camera_ = camera_at(160, 120);
  sim::Renderer renderer_;
  pcl::PointCloud<pcl::PointXYZRGBL> rendered_;
};

/// The rules every result keeps; returns what was broken, or "" when none.
template <typename PointT>
std::string broken_rules(const pcl::PointCloud<PointT>& cloud, const FrameResult& r) {
  std::ostringstream why;
  if (r.labels.size() != cloud.size()) {
    why << r.labels.size() << " labels for " << cloud.size() << " points";
    return why.str();
  }
  std::set<std::uint32_t> ids;
  std::vector<std::uint32_t> owner(cloud.size(), 0);
  for (const auto& o : r.objects) {
    if (o.id == 0 || !ids.insert(o.id).second) why << "object ID " << o.id << " is zero or repeated; ";
    if (o.points.empty()) why << "object " << o.id << " has no points; ";
    if (!o.gaussian.mean().allFinite() || !o.gaussian.covariance().allFinite()) why << "object " << o.id << " has a non-finite Gaussian; ";
    for (std::size_t k = 0; k < o.points.size(); ++k) {
      const int i = o.points[k];
      if (i < 0 || static_cast<std::size_t>(i) >= cloud.size() || (k > 0 && o.points[k - 1] >= i)) {
        why << "object " << o.id << " has point index " << i << " out of range or out of order; ";
        break;
      }
      const auto& p = cloud[static_cast<std::size_t>(i)];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) why << "object " << o.id << " holds a non-finite point " << i << "; ";
      if (owner[static_cast<std::size_t>(i)] != 0) why << "point " << i << " is in two objects; ";
      owner[static_cast<std::size_t>(i)] = o.id;
    }
  }
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (r.labels[i] != owner[i]) {
      why << "point " << i << " is labelled " << r.labels[i] << " but belongs to " << owner[i] << "; ";
      break;
    }
  for (const std::uint32_t id : r.occluded)
    if (ids.count(id)) why << "track " << id << " is both seen and occluded; ";
  return why.str();
}

}  // namespace finst::testing
