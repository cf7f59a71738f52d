// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// A table-top scene of analytic primitives and an RGB-D camera that ray-casts
// it into an organized, labelled point cloud with structured-light noise
// (SPEC §8). World frame: the table top is z = 0, z up. The cloud is in the
// camera frame, as a depth camera delivers it: x right, y down, z forward.
#pragma once

#include "finst/rng.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <array>
#include <cstdint>
#include <vector>

namespace finst::sim {

using Colour = std::array<std::uint8_t, 3>;
using finst::Rng;

enum class Shape { box, cylinder, capsule };

/// One solid. Box: centre `centre`, axes the columns of `rotation`, half
/// sizes `half`. Cylinder: axis the rotation's z column, radius half.x(),
/// half height half.z(). Capsule: the segment a–b swept by a ball of `radius`.
struct Primitive {
  Shape shape = Shape::box;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Constant(0.02);
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.01;
  std::uint32_t label = 0;
  Colour colour{128, 128, 128};

  static Primitive box(const Eigen::Vector3d& centre, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& size,
                       std::uint32_t label, Colour colour);
  static Primitive cylinder(const Eigen::Vector3d& centre, const Eigen::Matrix3d& rotation, double radius,
                            double height, std::uint32_t label, Colour colour);
  static Primitive capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, std::uint32_t label,
                           Colour colour);
};

/// The table: a rectangle at z = 0 (label 0) and, below it, an endless floor.
struct Table {
  double x_min = -0.6, x_max = 0.6, y_min = -0.4, y_max = 0.5;
  double floor_z = -0.72;
  Colour colour{150, 120, 90};
  Colour floor_colour{90, 90, 95};
};

struct Scene {
  Table table;
  std::vector<Primitive> primitives;
};

/// A pinhole depth camera; `pose` maps camera coordinates (x right, y down,
/// z forward) to the world.
struct Camera {
  int width = 640;
  int height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();

  /// A camera at `eye` looking at `target`, the image's up towards +z.
  static Camera looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);
};

/// Structured-light depth errors (SPEC §8), all off when `enabled` is false.
struct DepthNoise {
  bool enabled = true;
  double sigma_at_0_4m = 0.0012;  ///< axial σ(z) = sigma_at_0_4m + quadratic·(z − 0.4)²  [m]
  double quadratic = 0.0019;
  double baseline = 0.075;          ///< projector–camera baseline [m], for disparity
  double disparity_step = 1.0 / 8;  ///< disparity quantisation [px]
  double edge_jump = 0.02;          ///< a depth step larger than this [m] between neighbours is an edge
  double edge_drop = 0.6;           ///< probability to drop a pixel on a depth edge
  double grazing_deg = 78.0;        ///< pixels seen more obliquely than this are dropped
};

/// Renders scenes into organized width × height clouds in the camera frame:
/// xyz (NaN where no depth), rgb, label (0 = table, floor, nothing). Keeps its
/// scratch buffers, so that rendering a sequence allocates nothing after the
/// first frame; use one Renderer per thread.
class Renderer {
 public:
  void render(const Scene& scene, const Camera& camera, const DepthNoise& noise, Rng& rng,
              pcl::PointCloud<pcl::PointXYZRGBL>& out);

 private:
  struct Hit {
    double depth;  // camera z
    Eigen::Vector3f normal;  // world
    std::uint32_t label;
    Colour colour;
  };
  std::vector<Hit> hits_;
};

/// One frame with a temporary Renderer.
pcl::PointCloud<pcl::PointXYZRGBL> render(const Scene& scene, const Camera& camera, const DepthNoise& noise,
                                          Rng& rng);

/// The nearest hit of the ray o + t·d (t > t_min) with one primitive; false if
/// none. `normal` is the outward unit normal there. `d` need not be unit.
bool intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& t,
               Eigen::Vector3d& normal);

}  // namespace finst::sim
