// finst ROS node — between sensor_msgs/PointCloud2 and finst: the cloud in,
// the labelled cloud, label image, markers and object list out.
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <Eigen/Core>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace finst_ros {

/// The point type the node feeds finst: `finst run`'s, so that both give the
/// same labels for the same frames.
using Point = pcl::PointXYZRGBA;

/// A PointCloud2 finst cannot read; what() says why.
struct CloudError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads a PointCloud2 into `cloud` (its storage reused): x y z as FLOAT32 or
/// FLOAT64, the colour from an `rgba` or `rgb` field of 4 bytes where there is
/// one (as finst's PCD reader: `rgb` opaque, `rgba` as it is, none: PCL's
/// default colour). The layout (width × height, organized or not) is kept.
/// Throws CloudError for a cloud without x y z, big-endian data, fields outside
/// the point, or data shorter than height × row_step.
void cloud_from_message(const sensor_msgs::PointCloud2& msg, pcl::PointCloud<Point>& cloud);

/// `in` with a `label` field (UINT32, the track ID, 0 = background) per point:
/// an existing 4-byte `label` field is overwritten, otherwise one is appended
/// to every point. Header, layout and the other fields are `in`'s; rows are
/// packed (row_step = width × point_step). `labels` has one entry per point.
void labelled_message(const sensor_msgs::PointCloud2& in, const std::vector<std::uint32_t>& labels,
                      sensor_msgs::PointCloud2& out);

/// The labels as a 32SC1 image of width × height (for organized clouds).
void label_image(const std_msgs::Header& header, std::uint32_t width, std::uint32_t height,
                 const std::vector<std::uint32_t>& labels, sensor_msgs::Image& out);

/// What the outputs tell of one object of a frame (finst::TrackedObject's
/// Gaussian, points and states, without the pipeline's headers).
struct ObjectReport {
  std::uint32_t id = 0;
  const std::vector<int>* points = nullptr;  ///< its input point indices (the frame result's)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  const char* state = "";      ///< finst::to_string(ObjectState)
  const char* rectified = "";  ///< finst::to_string(Rectified)
};
/// A frame's objects, and the live tracks not seen in it.
struct FrameReport {
  std::vector<ObjectReport> objects;
  std::vector<std::uint32_t> occluded;
};

/// An object's axis-aligned extent: the bounds of its finite points.
struct Extent {
  Eigen::Vector3f min = Eigen::Vector3f::Zero(), max = Eigen::Vector3f::Zero();
};
Extent extent_of(const pcl::PointCloud<Point>& cloud, const std::vector<int>& points);

/// Per object a CUBE over its extent (translucent, in the colour `finst render`
/// gives its ID) and a TEXT_VIEW_FACING with its ID above it, after a
/// DELETEALL marker that clears the previous frame's. Namespace "finst".
void object_markers(const std_msgs::Header& header, const pcl::PointCloud<Point>& cloud, const FrameReport& frame,
                    visualization_msgs::MarkerArray& out);

/// The frame's objects as a JSON object (docs/ros.md): header (stamp, frame_id,
/// seq), objects (id, points, centroid, covariance row-major, min, max, state,
/// rectified) and occluded (IDs of live tracks not seen).
std::string objects_json(const std_msgs::Header& header, const pcl::PointCloud<Point>& cloud, const FrameReport& frame);

}  // namespace finst_ros
