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

#include "finst/individuator.hpp"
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
  auto camera = sim::Camera::looking_at(V3(c.real(-0.2, 0.2), c.real(-0.7, -0.4), c.real(0.7, 1.2)),
                                        V3(c.real(-0.1, 0.1), c.real(-0.05, 0.15), 0));
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = 525.0 * width / 640.0;
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  sim::DepthNoise noise;
  noise.enabled = c.integer(0, 3) != 0;
  Rng rng(static_cast<std::uint64_t>(c.integer(0, std::numeric_limits<int>::max())));
  pcl::PointCloud<pcl::PointXYZRGBL> rendered;
  renderer.render(scene, camera, noise, rng, rendered);

  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  cloud.resize(rendered.size());
  for (std::size_t i = 0; i < rendered.size(); ++i) {
    auto& p = cloud[i];
    p.x = rendered[i].x;
    p.y = rendered[i].y;
    p.z = rendered[i].z;
    p.rgba = rendered[i].rgba;
  }
  cloud.width = rendered.width;
  cloud.height = rendered.height;
  cloud.is_dense = false;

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
