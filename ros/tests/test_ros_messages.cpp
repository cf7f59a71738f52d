// The node's message conversions on hand-made messages (no ROS master needed).
// SPDX-License-Identifier: BSD-3-Clause
#include "cloud_message.hpp"

#include "image.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sensor_msgs/PointField.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace {

using sensor_msgs::PointCloud2;
using sensor_msgs::PointField;

PointField make_field(const std::string& name, std::uint32_t offset, std::uint8_t type) {
  PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

template <typename T>
void put(PointCloud2& m, std::size_t row, std::size_t col, std::uint32_t offset, T v) {
  std::memcpy(m.data.data() + row * m.row_step + col * m.point_step + offset, &v, sizeof v);
}
template <typename T>
T get(const PointCloud2& m, std::size_t row, std::size_t col, std::uint32_t offset) {
  T v;
  std::memcpy(&v, m.data.data() + row * m.row_step + col * m.point_step + offset, sizeof v);
  return v;
}

// A 3 × 2 organized cloud: x y z FLOAT32 at 0 4 8, 4 bytes of padding, rgb at
// 16, point_step 20, each row padded by 8 bytes; point (r, c) at
// (c, r, 1 + r + c) with colour 0x00RRGGBB = (10 r, 20 c, 30).
PointCloud2 xyz_rgb_cloud() {
  PointCloud2 m;
  m.header.frame_id = "camera";
  m.header.seq = 7;
  m.header.stamp = ros::Time(12, 345);
  m.width = 3;
  m.height = 2;
  m.fields = {make_field("x", 0, PointField::FLOAT32), make_field("y", 4, PointField::FLOAT32),
              make_field("z", 8, PointField::FLOAT32), make_field("rgb", 16, PointField::FLOAT32)};
  m.point_step = 20;
  m.row_step = 3 * 20 + 8;
  m.data.assign(m.row_step * m.height, 0xAB);  // padding bytes are not zero: they must be carried, not read
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t c = 0; c < 3; ++c) {
      put(m, r, c, 0, static_cast<float>(c));
      put(m, r, c, 4, static_cast<float>(r));
      put(m, r, c, 8, static_cast<float>(1 + r + c));
      put(m, r, c, 16, static_cast<std::uint32_t>((10 * r) << 16 | (20 * c) << 8 | 30));
    }
  return m;
}

TEST(RosCloud, ReadsCoordinatesAndColourOfAPaddedOrganizedCloud) {
  const PointCloud2 m = xyz_rgb_cloud();
  pcl::PointCloud<finst_ros::Point> cloud;
  finst_ros::cloud_from_message(m, cloud);
  ASSERT_EQ(cloud.width, 3u);
  ASSERT_EQ(cloud.height, 2u);
  EXPECT_TRUE(cloud.is_dense);
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t c = 0; c < 3; ++c) {
      const auto& p = cloud.at(static_cast<int>(c), static_cast<int>(r));
      EXPECT_EQ(p.x, static_cast<float>(c));
      EXPECT_EQ(p.y, static_cast<float>(r));
      EXPECT_EQ(p.z, static_cast<float>(1 + r + c));
      EXPECT_EQ(p.r, 10 * r);
      EXPECT_EQ(p.g, 20 * c);
      EXPECT_EQ(p.b, 30);
      EXPECT_EQ(p.a, 255);  // `rgb` is opaque, as finst's PCD reader reads it
    }
}

TEST(RosCloud, ReadsDoubleCoordinatesRgbaAsItIsAndNoColourAsPclsDefault) {
  PointCloud2 m;
  m.width = 2;
  m.height = 1;
  m.fields = {make_field("z", 0, PointField::FLOAT64), make_field("y", 8, PointField::FLOAT64),
              make_field("x", 16, PointField::FLOAT64), make_field("rgba", 24, PointField::UINT32)};
  m.point_step = 28;
  m.row_step = 56;
  m.data.resize(56);
  put(m, 0, 0, 0, 1.5), put(m, 0, 0, 8, -0.25), put(m, 0, 0, 16, 0.125), put(m, 0, 0, 24, 0x11223344u);
  put(m, 0, 1, 0, std::numeric_limits<double>::quiet_NaN()), put(m, 0, 1, 8, 0.0), put(m, 0, 1, 16, 0.0),
      put(m, 0, 1, 24, 0u);
  pcl::PointCloud<finst_ros::Point> cloud;
  finst_ros::cloud_from_message(m, cloud);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud[0].x, 0.125f);
  EXPECT_EQ(cloud[0].y, -0.25f);
  EXPECT_EQ(cloud[0].z, 1.5f);
  EXPECT_EQ(cloud[0].rgba, 0x11223344u);
  EXPECT_TRUE(std::isnan(cloud[1].z));
  EXPECT_FALSE(cloud.is_dense);

  m.fields.pop_back();  // no colour
  finst_ros::cloud_from_message(m, cloud);
  EXPECT_EQ(cloud[0].rgba, finst_ros::Point{}.rgba);
}

TEST(RosCloud, RejectsWhatItCannotReadWithAReason) {
  const auto message_of = [](const PointCloud2& m) {
    pcl::PointCloud<finst_ros::Point> cloud;
    try {
      finst_ros::cloud_from_message(m, cloud);
    } catch (const finst_ros::CloudError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PointCloud2 m = xyz_rgb_cloud();
  m.fields.erase(m.fields.begin() + 2);
  EXPECT_NE(message_of(m).find("no 'z' field"), std::string::npos) << message_of(m);

  m = xyz_rgb_cloud();
  m.fields[0].datatype = PointField::INT16;
  EXPECT_NE(message_of(m).find("'x' is not FLOAT32"), std::string::npos) << message_of(m);

  m = xyz_rgb_cloud();
  m.is_bigendian = true;
  EXPECT_NE(message_of(m).find("big-endian"), std::string::npos) << message_of(m);

  m = xyz_rgb_cloud();
  m.data.resize(m.data.size() - 1);  // truncated
  EXPECT_NE(message_of(m).find("bytes of data"), std::string::npos) << message_of(m);

  m = xyz_rgb_cloud();
  m.row_step = 40;  // less than width × point_step
  EXPECT_NE(message_of(m).find("row_step"), std::string::npos) << message_of(m);

  m = xyz_rgb_cloud();
  m.fields[3].offset = 18;  // rgb's 4 bytes end past point_step
  EXPECT_NE(message_of(m).find("outside the point"), std::string::npos) << message_of(m);

  m = xyz_rgb_cloud();
  m.fields[3].datatype = 42;
  EXPECT_NE(message_of(m).find("datatype 42"), std::string::npos) << message_of(m);

  m = xyz_rgb_cloud();
  m.width = 0, m.height = 0, m.data.clear();  // an empty cloud is a cloud
  EXPECT_EQ(message_of(m), "no error");
}

TEST(RosCloud, LabelledCloudKeepsEveryInputByteAndAppendsTheLabel) {
  const PointCloud2 in = xyz_rgb_cloud();
  const std::vector<std::uint32_t> labels = {0, 1, 2, 3, 40000, 5};
  PointCloud2 out;
  finst_ros::labelled_message(in, labels, out);
  EXPECT_EQ(out.header.frame_id, "camera");
  EXPECT_EQ(out.header.seq, 7u);
  EXPECT_EQ(out.header.stamp, ros::Time(12, 345));
  ASSERT_EQ(out.width, 3u);
  ASSERT_EQ(out.height, 2u);
  ASSERT_EQ(out.point_step, 24u);
  ASSERT_EQ(out.row_step, 72u);  // packed
  ASSERT_EQ(out.data.size(), 144u);
  ASSERT_EQ(out.fields.size(), 5u);
  EXPECT_EQ(out.fields[4].name, "label");
  EXPECT_EQ(out.fields[4].offset, 20u);
  EXPECT_EQ(out.fields[4].datatype, PointField::UINT32);
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t c = 0; c < 3; ++c) {
      EXPECT_EQ(std::memcmp(out.data.data() + r * 72 + c * 24, in.data.data() + r * in.row_step + c * 20, 20), 0);
      EXPECT_EQ(get<std::uint32_t>(out, r, c, 20), labels[r * 3 + c]);
    }

  // A cloud with a 4-byte label already (finst sim's frames carry the truth): overwritten in place.
  PointCloud2 labelled = out;
  const std::vector<std::uint32_t> again = {9, 9, 9, 0, 0, 7};
  finst_ros::labelled_message(labelled, again, out);
  ASSERT_EQ(out.point_step, 24u);
  ASSERT_EQ(out.fields.size(), 5u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(get<std::uint32_t>(out, i / 3, i % 3, 20), again[i]);

  EXPECT_THROW(finst_ros::labelled_message(in, std::vector<std::uint32_t>(5), out), finst_ros::CloudError);
}

TEST(RosCloud, LabelImageIsThe32BitImageOfTheLabels) {
  std_msgs::Header h;
  h.frame_id = "camera";
  const std::vector<std::uint32_t> labels = {0, 1, 2, 3, 4, 5};
  sensor_msgs::Image image;
  finst_ros::label_image(h, 3, 2, labels, image);
  EXPECT_EQ(image.encoding, "32SC1");
  EXPECT_EQ(image.header.frame_id, "camera");
  ASSERT_EQ(image.width, 3u);
  ASSERT_EQ(image.height, 2u);
  ASSERT_EQ(image.step, 12u);
  ASSERT_EQ(image.data.size(), 24u);
  for (std::size_t i = 0; i < 6; ++i) {
    std::int32_t v;
    std::memcpy(&v, image.data.data() + 4 * i, 4);
    EXPECT_EQ(v, static_cast<std::int32_t>(i));
  }
  EXPECT_THROW(finst_ros::label_image(h, 2, 2, labels, image), finst_ros::CloudError);
}

// Two objects with known points: one of four points spanning a known box (and a
// NaN point), one whose points are all without depth.
struct TwoObjects {
  pcl::PointCloud<finst_ros::Point> cloud;
  std::vector<int> a_points = {0, 1, 2, 3, 4}, b_points = {5};
  finst_ros::FrameReport result;
  TwoObjects() {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float xyz[6][3] = {{0.1f, 0.2f, 1.0f}, {0.3f, 0.1f, 1.2f}, {0.2f, 0.4f, 1.1f},
                             {nan, nan, nan},     {0.15f, 0.3f, 0.9f}, {nan, nan, nan}};
    cloud.resize(6);
    for (int i = 0; i < 6; ++i) cloud[i].x = xyz[i][0], cloud[i].y = xyz[i][1], cloud[i].z = xyz[i][2];
    result.objects = {{3, &a_points, Eigen::Vector3d(0.2, 0.25, 1.05), Eigen::Matrix3d::Identity() * 0.01, "tracked", "split"},
                      {12, &b_points, Eigen::Vector3d(0, 0, 1), Eigen::Matrix3d::Identity() * 0.02, "new", "none"}};
    result.occluded = {8};
  }
};

TEST(RosCloud, MarkersClearThePreviousFrameAndBoxEachObjectInItsColour) {
  const TwoObjects s;
  std_msgs::Header h;
  h.frame_id = "camera";
  visualization_msgs::MarkerArray markers;
  finst_ros::object_markers(h, s.cloud, s.result, markers);
  ASSERT_EQ(markers.markers.size(), 5u);
  EXPECT_EQ(markers.markers[0].action, visualization_msgs::Marker::DELETEALL);
  const auto& box = markers.markers[1];
  EXPECT_EQ(box.type, visualization_msgs::Marker::CUBE);
  EXPECT_EQ(box.header.frame_id, "camera");
  EXPECT_NEAR(box.pose.position.x, 0.2, 1e-6);  // the bounds: x 0.1–0.3, y 0.1–0.4, z 0.9–1.2
  EXPECT_NEAR(box.pose.position.y, 0.25, 1e-6);
  EXPECT_NEAR(box.pose.position.z, 1.05, 1e-6);
  EXPECT_NEAR(box.scale.x, 0.2, 1e-6);
  EXPECT_NEAR(box.scale.y, 0.3, 1e-6);
  EXPECT_NEAR(box.scale.z, 0.3, 1e-6);
  const finst::cli::Rgb c = finst::cli::label_colour(3);
  EXPECT_FLOAT_EQ(box.color.r, c[0] / 255.0f);
  EXPECT_FLOAT_EQ(box.color.g, c[1] / 255.0f);
  EXPECT_FLOAT_EQ(box.color.b, c[2] / 255.0f);
  const auto& text = markers.markers[2];
  EXPECT_EQ(text.type, visualization_msgs::Marker::TEXT_VIEW_FACING);
  EXPECT_EQ(text.text, "3");
  EXPECT_NE(text.id, box.id);
  EXPECT_EQ(markers.markers[4].text, "12");
  EXPECT_NE(markers.markers[3].id, box.id);  // one marker ID per object and kind
}

TEST(RosCloud, ObjectsJsonListsEachObjectWithItsExtentAndTheOccludedTracks) {
  const TwoObjects s;
  std_msgs::Header h;
  h.frame_id = "camera";
  h.seq = 41;
  h.stamp = ros::Time(1700000000, 123456789);
  const nlohmann::json j = nlohmann::json::parse(finst_ros::objects_json(h, s.cloud, s.result));
  EXPECT_EQ(j["header"]["frame_id"], "camera");
  EXPECT_EQ(j["header"]["seq"], 41);
  EXPECT_EQ(j["header"]["stamp"]["secs"], 1700000000);
  EXPECT_EQ(j["header"]["stamp"]["nsecs"], 123456789);
  ASSERT_EQ(j["objects"].size(), 2u);
  const auto& a = j["objects"][0];
  EXPECT_EQ(a["id"], 3);
  EXPECT_EQ(a["points"], 5);
  EXPECT_EQ(a["state"], "tracked");
  EXPECT_EQ(a["rectified"], "split");
  EXPECT_NEAR(a["centroid"][1].get<double>(), 0.25, 1e-12);
  ASSERT_EQ(a["covariance"].size(), 9u);
  EXPECT_NEAR(a["covariance"][4].get<double>(), 0.01, 1e-12);
  EXPECT_EQ(a["covariance"][1].get<double>(), 0.0);
  EXPECT_NEAR(a["min"][2].get<double>(), 0.9, 1e-6);
  EXPECT_NEAR(a["max"][1].get<double>(), 0.4, 1e-6);
  const auto& b = j["objects"][1];  // no finite point: a zero extent, not infinities
  EXPECT_EQ(b["min"], nlohmann::json({0.0, 0.0, 0.0}));
  EXPECT_EQ(b["max"], nlohmann::json({0.0, 0.0, 0.0}));
  EXPECT_EQ(j["occluded"], nlohmann::json({8}));
}

}  // namespace
