// finst ROS node — PointCloud2 in, labelled PointCloud2, label image, markers, objects out.
// SPDX-License-Identifier: BSD-3-Clause
#include "cloud_message.hpp"

#include "image.hpp"  // label_colour: the palette of finst render

#include <nlohmann/json.hpp>
#include <sensor_msgs/PointField.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace finst_ros {
namespace {

using sensor_msgs::PointField;

const PointField* field(const sensor_msgs::PointCloud2& msg, const char* name) {
  for (const auto& f : msg.fields)
    if (f.name == name) return &f;
  return nullptr;
}

std::size_t datatype_size(std::uint8_t type) {
  switch (type) {
    case PointField::INT8: case PointField::UINT8: return 1;
    case PointField::INT16: case PointField::UINT16: return 2;
    case PointField::INT32: case PointField::UINT32: case PointField::FLOAT32: return 4;
    case PointField::FLOAT64: return 8;
    default: return 0;
  }
}

// A coordinate field: present, one FLOAT32 or FLOAT64 inside the point.
const PointField& coordinate(const sensor_msgs::PointCloud2& msg, const char* name) {
  const PointField* f = field(msg, name);
  if (!f) throw CloudError(std::string("the cloud has no '") + name + "' field (finst needs x y z)");
  if (f->datatype != PointField::FLOAT32 && f->datatype != PointField::FLOAT64)
    throw CloudError(std::string("field '") + name + "' is not FLOAT32 or FLOAT64");
  if (f->count != 1) throw CloudError(std::string("field '") + name + "' has count " + std::to_string(f->count));
  return *f;
}

bool inside_point(const sensor_msgs::PointCloud2& msg, const PointField& f) {
  return static_cast<std::uint64_t>(f.offset) + datatype_size(f.datatype) * std::max<std::uint32_t>(f.count, 1) <=
         msg.point_step;
}

// The checks every reader of `msg`'s bytes relies on.
void check_layout(const sensor_msgs::PointCloud2& msg) {
  if (msg.is_bigendian) throw CloudError("big-endian clouds are not supported");
  const std::uint64_t n = static_cast<std::uint64_t>(msg.width) * msg.height;
  if (n == 0) return;
  if (static_cast<std::uint64_t>(msg.width) * msg.point_step > msg.row_step)
    throw CloudError("row_step " + std::to_string(msg.row_step) + " is less than width x point_step (" +
                     std::to_string(msg.width) + " x " + std::to_string(msg.point_step) + ")");
  if (static_cast<std::uint64_t>(msg.row_step) * msg.height > msg.data.size())
    throw CloudError("the cloud has " + std::to_string(msg.data.size()) + " bytes of data for " +
                     std::to_string(msg.height) + " rows of " + std::to_string(msg.row_step) + " bytes");
  for (const auto& f : msg.fields) {
    if (datatype_size(f.datatype) == 0)
      throw CloudError("field '" + f.name + "' has datatype " + std::to_string(f.datatype) + ", which PointField does not define");
    if (!inside_point(msg, f))
      throw CloudError("field '" + f.name + "' lies outside the point (point_step " + std::to_string(msg.point_step) + ")");
  }
}

float read_coordinate(const std::uint8_t* p, const PointField& f) {
  if (f.datatype == PointField::FLOAT32) {
    float v;
    std::memcpy(&v, p + f.offset, 4);
    return v;
  }
  double v;
  std::memcpy(&v, p + f.offset, 8);
  return static_cast<float>(v);
}

}  // namespace

void cloud_from_message(const sensor_msgs::PointCloud2& msg, pcl::PointCloud<Point>& cloud) {
  const PointField& fx = coordinate(msg, "x");
  const PointField& fy = coordinate(msg, "y");
  const PointField& fz = coordinate(msg, "z");
  check_layout(msg);
  const PointField* colour = field(msg, "rgba");
  if (!colour) colour = field(msg, "rgb");
  if (colour && datatype_size(colour->datatype) != 4) colour = nullptr;  // not a packed colour: none
  const std::uint32_t opaque = colour && colour->name == "rgb" ? 0xff000000u : 0u;
  const std::uint32_t none = Point{}.rgba;

  const std::size_t n = static_cast<std::size_t>(msg.width) * msg.height;
  cloud.resize(n);
  cloud.width = msg.width;  // resize() makes the cloud unorganized: restore the layout
  cloud.height = msg.height;
  cloud.sensor_origin_ = Eigen::Vector4f::Zero();
  cloud.sensor_orientation_ = Eigen::Quaternionf::Identity();
  bool dense = true;
  std::size_t i = 0;
  for (std::uint32_t row = 0; row < msg.height; ++row) {
    const std::uint8_t* p = msg.data.data() + static_cast<std::size_t>(row) * msg.row_step;
    for (std::uint32_t col = 0; col < msg.width; ++col, ++i, p += msg.point_step) {
      Point& q = cloud[i];
      q.x = read_coordinate(p, fx), q.y = read_coordinate(p, fy), q.z = read_coordinate(p, fz);
      dense = dense && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
      if (colour) {
        std::uint32_t rgba;
        std::memcpy(&rgba, p + colour->offset, 4);
        q.rgba = rgba | opaque;
      } else {
        q.rgba = none;
      }
    }
  }
  cloud.is_dense = dense;
}

void labelled_message(const sensor_msgs::PointCloud2& in, const std::vector<std::uint32_t>& labels,
                      sensor_msgs::PointCloud2& out) {
  check_layout(in);
  const std::size_t n = static_cast<std::size_t>(in.width) * in.height;
  if (labels.size() != n)
    throw CloudError(std::to_string(labels.size()) + " labels for a cloud of " + std::to_string(n) + " points");
  const PointField* existing = field(in, "label");
  const bool overwrite = existing && datatype_size(existing->datatype) == 4 && existing->count == 1;
  out.header = in.header;
  out.width = in.width;
  out.height = in.height;
  out.is_bigendian = false;
  out.is_dense = in.is_dense;
  out.fields = in.fields;
  std::uint32_t label_offset = 0;
  if (overwrite) {
    out.point_step = in.point_step;
    label_offset = existing->offset;
    for (auto& f : out.fields)
      if (f.name == "label") f.datatype = PointField::UINT32;
  } else {
    if (existing)  // a label of another size: give the name to finst's
      for (auto& f : out.fields)
        if (f.name == "label") f.name = "label_input";
    label_offset = in.point_step;
    out.point_step = in.point_step + 4;
    PointField f;
    f.name = "label";
    f.offset = label_offset;
    f.datatype = PointField::UINT32;
    f.count = 1;
    out.fields.push_back(f);
  }
  out.row_step = out.width * out.point_step;
  out.data.resize(static_cast<std::size_t>(out.row_step) * out.height);
  std::size_t i = 0;
  for (std::uint32_t row = 0; row < in.height; ++row) {
    const std::uint8_t* p = in.data.data() + static_cast<std::size_t>(row) * in.row_step;
    std::uint8_t* q = out.data.data() + static_cast<std::size_t>(row) * out.row_step;
    for (std::uint32_t col = 0; col < in.width; ++col, ++i, p += in.point_step, q += out.point_step) {
      std::memcpy(q, p, in.point_step);
      std::memcpy(q + label_offset, &labels[i], 4);
    }
  }
}

void label_image(const std_msgs::Header& header, std::uint32_t width, std::uint32_t height,
                 const std::vector<std::uint32_t>& labels, sensor_msgs::Image& out) {
  if (labels.size() != static_cast<std::size_t>(width) * height)
    throw CloudError(std::to_string(labels.size()) + " labels for an image of " + std::to_string(width) + " x " +
                     std::to_string(height));
  out.header = header;
  out.width = width;
  out.height = height;
  out.encoding = "32SC1";
  out.is_bigendian = false;
  out.step = width * 4;
  out.data.resize(labels.size() * 4);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    // IDs stay below 2^31 in any stream a camera can produce at 30 Hz; clamp the rest.
    const std::int32_t v = static_cast<std::int32_t>(std::min<std::uint32_t>(labels[i], std::numeric_limits<std::int32_t>::max()));
    std::memcpy(out.data.data() + 4 * i, &v, 4);
  }
}

Extent extent_of(const pcl::PointCloud<Point>& cloud, const std::vector<int>& points) {
  Extent e;
  e.min.setConstant(std::numeric_limits<float>::infinity());
  e.max.setConstant(-std::numeric_limits<float>::infinity());
  for (const int i : points) {
    const Eigen::Vector3f p = cloud[static_cast<std::size_t>(i)].getVector3fMap();
    if (!p.allFinite()) continue;
    e.min = e.min.cwiseMin(p);
    e.max = e.max.cwiseMax(p);
  }
  if (!(e.min.array() <= e.max.array()).all()) e.min.setZero(), e.max.setZero();  // no finite point
  return e;
}

void object_markers(const std_msgs::Header& header, const pcl::PointCloud<Point>& cloud, const FrameReport& frame,
                    visualization_msgs::MarkerArray& out) {
  out.markers.clear();
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.ns = "finst";
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  for (const auto& o : frame.objects) {
    const Extent e = extent_of(cloud, *o.points);
    const finst::cli::Rgb c = finst::cli::label_colour(o.id);
    visualization_msgs::Marker box;
    box.header = header;
    box.ns = "finst";
    box.id = static_cast<std::int32_t>(2 * (o.id % (1u << 30)));
    box.type = visualization_msgs::Marker::CUBE;
    box.action = visualization_msgs::Marker::ADD;
    const Eigen::Vector3f centre = (e.min + e.max) / 2, size = (e.max - e.min).cwiseMax(0.002f);
    box.pose.position.x = centre.x(), box.pose.position.y = centre.y(), box.pose.position.z = centre.z();
    box.pose.orientation.w = 1;
    box.scale.x = size.x(), box.scale.y = size.y(), box.scale.z = size.z();
    box.color.r = c[0] / 255.0f, box.color.g = c[1] / 255.0f, box.color.b = c[2] / 255.0f, box.color.a = 0.35f;
    out.markers.push_back(box);
    visualization_msgs::Marker text = box;
    text.id = box.id + 1;
    text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    text.text = std::to_string(o.id);
    // Above the box as the camera sees it: the camera's y axis points down.
    text.pose.position.y = e.min.y() - 0.03;
    text.scale.x = text.scale.y = 0, text.scale.z = 0.04;  // a text marker's height is scale.z
    text.color.a = 1;
    out.markers.push_back(text);
  }
}

std::string objects_json(const std_msgs::Header& header, const pcl::PointCloud<Point>& cloud, const FrameReport& frame) {
  using nlohmann::json;
  json objects = json::array();
  for (const auto& o : frame.objects) {
    const Extent e = extent_of(cloud, *o.points);
    const Eigen::Vector3d& m = o.centroid;
    const Eigen::Matrix3d& s = o.covariance;
    json cov = json::array();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cov.push_back(s(r, c));
    objects.push_back({{"id", o.id},
                       {"points", o.points->size()},
                       {"centroid", {m.x(), m.y(), m.z()}},
                       {"covariance", cov},
                       {"min", {e.min.x(), e.min.y(), e.min.z()}},
                       {"max", {e.max.x(), e.max.y(), e.max.z()}},
                       {"state", o.state},
                       {"rectified", o.rectified}});
  }
  const json doc = {{"header", {{"stamp", {{"secs", header.stamp.sec}, {"nsecs", header.stamp.nsec}}}, {"frame_id", header.frame_id}, {"seq", header.seq}}},
                    {"objects", objects},
                    {"occluded", frame.occluded}};
  return doc.dump();
}

}  // namespace finst_ros
