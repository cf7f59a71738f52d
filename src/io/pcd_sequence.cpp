// finst — PCD sequence reading and labelled cloud writing.
// SPDX-License-Identifier: BSD-3-Clause
#include "finst/io/pcd_sequence.hpp"

#include "pcd_parser.hpp"

#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace finst::io {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& path, const std::string& what) { throw Error(path.string() + ": " + what); }

void check_readable_file(const fs::path& path) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) fail(path, "no such file");
  if (!fs::is_regular_file(status)) fail(path, "not a regular file");
  if (fs::file_size(path, ec) == 0 || ec) fail(path, "empty file (0 bytes), not a PCD file");
}

void check_xyz(const fs::path& path, const detail::PcdBlob& blob) {
  for (const char* axis : {"x", "y", "z"}) {
    const auto* f = blob.field(axis);
    if (!f) fail(path, std::string("no '") + axis + "' field; finst needs x y z");
    if (f->type != 'F') fail(path, std::string("field '") + axis + "' is not a float");
  }
}

}  // namespace

bool PcdInfo::has_field(const std::string& name) const {
  return std::find(fields.begin(), fields.end(), name) != fields.end();
}

namespace {

// The header of `path`, checked for x y z when `need_xyz`.
PcdInfo header_of(const fs::path& path, bool need_xyz) {
  check_readable_file(path);
  const detail::PcdBlob blob = detail::parse_pcd_header(path);
  if (need_xyz) check_xyz(path, blob);
  PcdInfo info;
  info.width = blob.width;
  info.height = blob.height;
  for (const auto& f : blob.fields) info.fields.push_back(f.name);
  return info;
}

}  // namespace

PcdInfo read_pcd_header(const fs::path& path) { return header_of(path, false); }

PcdInfo read_pcd_info(const fs::path& path) { return header_of(path, true); }

struct PcdReader::Buffers {
  detail::PcdBlob blob;
  detail::UninitializedVector<std::uint8_t> packed;
};

PcdReader::PcdReader() : buffers_(std::make_unique<Buffers>()) {}
PcdReader::~PcdReader() = default;
PcdReader::PcdReader(PcdReader&&) noexcept = default;
PcdReader& PcdReader::operator=(PcdReader&&) noexcept = default;

namespace {

// Parses `path` into `blob` with read_frame's checks (x y z only when
// `need_xyz`); its label field, or null.
const detail::PcdField* parse_checked(const fs::path& path, detail::PcdBlob& blob, detail::UninitializedVector<std::uint8_t>& packed,
                                      bool need_xyz = true) {
  check_readable_file(path);
  detail::parse_pcd(path, blob, packed);
  if (need_xyz) check_xyz(path, blob);
  const detail::PcdField* label = blob.field("label");
  if (label && label->type == 'F') fail(path, "field 'label' is a float; labels must be integers");
  return label;
}

// The labels of field `label` into `out` (which has one slot per point).
void copy_labels(const fs::path& path, const detail::PcdBlob& blob, const detail::PcdField& label, std::uint32_t* out) {
  const std::size_t n = static_cast<std::size_t>(blob.points());
  const std::uint8_t* v = blob.values(label);
  const std::size_t stride = blob.stride(label);
  if (label.type == 'U' && label.size == 4) {
    for (std::size_t i = 0; i < n; ++i) std::memcpy(out + i, v + i * stride, 4);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double x = detail::read_value(v + i * stride, label);
    if (!(x >= 0) || x > std::numeric_limits<std::uint32_t>::max()) {
      std::ostringstream msg;
      msg << "point " << i << " has label " << x << "; labels must be in [0, 2^32)";
      fail(path, msg.str());
    }
    out[i] = static_cast<std::uint32_t>(x);
  }
}

// One coordinate of every point (`axis` 0, 1, 2: x, y, z, PCL's data[axis]) into the cloud.
template <typename PointT>
void copy_axis(const detail::PcdBlob& blob, const detail::PcdField& f, pcl::PointCloud<PointT>& cloud, int axis) {
  const std::size_t n = cloud.size();
  const std::uint8_t* v = blob.values(f);
  const std::size_t stride = blob.stride(f);
  if (f.type == 'F' && f.size == 4) {
    for (std::size_t i = 0; i < n; ++i) std::memcpy(&cloud[i].data[axis], v + i * stride, 4);
  } else {
    for (std::size_t i = 0; i < n; ++i) cloud[i].data[axis] = static_cast<float>(detail::read_value(v + i * stride, f));
  }
}

}  // namespace

template <typename PointT>
void PcdReader::read(const fs::path& path, Frame<PointT>& frame) {
  detail::PcdBlob& blob = buffers_->blob;
  const detail::PcdField* label = parse_checked(path, blob, buffers_->packed);

  if (!frame.cloud || frame.cloud.use_count() != 1) frame.cloud.reset(new pcl::PointCloud<PointT>);
  auto& cloud = *frame.cloud;
  const std::size_t n = static_cast<std::size_t>(blob.points());
  cloud.resize(n);
  cloud.width = blob.width;  // resize() makes the cloud unorganized: restore the layout
  cloud.height = blob.height;
  cloud.sensor_origin_ = Eigen::Vector4f::Zero();
  cloud.sensor_orientation_ = Eigen::Quaternionf::Identity();

  // The colour: its field's value ('rgb' made opaque), or what a new point has.
  const std::uint8_t* vc = nullptr;
  std::size_t sc = 0;
  std::uint32_t opaque = 0, none = 0;
  if constexpr (pcl::traits::has_color_v<PointT>) {
    const detail::PcdField* colour = blob.field("rgba");
    if (!colour) colour = blob.field("rgb");
    if (colour && colour->size == 4) {
      vc = blob.values(*colour);
      sc = blob.stride(*colour);
      opaque = colour->name == "rgb" ? 0xff000000u : 0u;
    }
    none = PointT{}.rgba;
  }
  bool finite = true;
  const auto finish = [&](std::size_t i, PointT& p) {
    finite = finite && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
    if constexpr (pcl::traits::has_color_v<PointT>) {
      std::uint32_t rgba = none;
      if (vc) {
        std::memcpy(&rgba, vc + i * sc, 4);
        rgba |= opaque;
      }
      p.rgba = rgba;
    }
  };
  const detail::PcdField& fx = *blob.field("x");
  const detail::PcdField& fy = *blob.field("y");
  const detail::PcdField& fz = *blob.field("z");
  const auto is_float = [](const detail::PcdField& f) { return f.type == 'F' && f.size == 4; };
  if (is_float(fx) && is_float(fy) && is_float(fz)) {
    // The common layout in one pass over the cloud: each point written once.
    const std::uint8_t *vx = blob.values(fx), *vy = blob.values(fy), *vz = blob.values(fz);
    const std::size_t sx = blob.stride(fx), sy = blob.stride(fy), sz = blob.stride(fz);
    for (std::size_t i = 0; i < n; ++i) {
      PointT& p = cloud[i];
      std::memcpy(&p.x, vx + i * sx, 4);
      std::memcpy(&p.y, vy + i * sy, 4);
      std::memcpy(&p.z, vz + i * sz, 4);
      finish(i, p);
    }
  } else {
    // Field by field, each converted to float.
    copy_axis(blob, fx, cloud, 0);
    copy_axis(blob, fy, cloud, 1);
    copy_axis(blob, fz, cloud, 2);
    for (std::size_t i = 0; i < n; ++i) finish(i, cloud[i]);
  }
  cloud.is_dense = finite;
  frame.has_truth = label != nullptr;
  if (label) {
    frame.truth.resize(n);
    copy_labels(path, blob, *label, frame.truth.data());
    if constexpr (pcl::traits::has_label_v<PointT>)
      for (std::size_t i = 0; i < n; ++i) cloud[i].label = frame.truth[i];
  } else {
    frame.truth.clear();
    if constexpr (pcl::traits::has_label_v<PointT>)
      for (std::size_t i = 0; i < n; ++i) cloud[i].label = 0;
  }
}

bool PcdReader::read_labels(const fs::path& path, std::vector<std::uint32_t>& labels) {
  detail::PcdBlob& blob = buffers_->blob;
  const detail::PcdField* label = parse_checked(path, blob, buffers_->packed, false);
  if (!label) return false;
  labels.resize(static_cast<std::size_t>(blob.points()));
  copy_labels(path, blob, *label, labels.data());
  return true;
}

template <typename PointT>
Frame<PointT> read_frame(const fs::path& path) {
  Frame<PointT> frame;
  PcdReader().read(path, frame);
  return frame;
}

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
    const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
    if (da && db) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      // Compare the numbers without leading zeros: longer is larger, then digit by digit.
      std::size_t is = i, js = j;
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      if (ie - is != je - js) return ie - is < je - js;
      const int c = a.compare(is, ie - is, b, js, je - js);
      if (c != 0) return c < 0;
      if (ie - i != je - j) return ie - i < je - j;  // fewer leading zeros first
      i = ie, j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

PcdSequence::PcdSequence(const fs::path& folder) : folder_(folder) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) throw Error(folder.string() + ": no such folder");
  if (!fs::is_directory(folder, ec)) throw Error(folder.string() + ": not a folder");
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.path().extension() == ".pcd" && entry.is_regular_file(ec)) paths_.push_back(entry.path());
  }
  if (ec) throw Error(folder.string() + ": cannot list the folder: " + ec.message());
  if (paths_.empty()) throw Error(folder.string() + ": no .pcd files in this folder");
  std::sort(paths_.begin(), paths_.end(), [](const fs::path& a, const fs::path& b) {
    return natural_less(a.filename().string(), b.filename().string());
  });
}

namespace {

// Writes `cloud` (a PointCloud or a PCLPointCloud2) with PCL's writer, binary
// or binary_compressed; `header` (the fields' lines) when it is empty, which
// PCL refuses to write: an empty frame is still a frame.
template <typename Cloud>
void write_pcd(const fs::path& path, const Cloud& cloud, bool empty, const char* header, bool compressed, const char* what) {
  const std::string failed = std::string("could not write ") + what + " (does the folder exist and is it writable?)";
  if (empty) {
    std::ofstream out(path, std::ios::binary);
    out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n" << header
        << "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA binary\n";
    if (!out) fail(path, failed);
    return;
  }
  pcl::PCDWriter writer;
  int rc = -1;
  try {
    rc = compressed ? writer.writeBinaryCompressed(path.string(), cloud) : writer.writeBinary(path.string(), cloud);
  } catch (const pcl::PCLException&) {
    rc = -1;
  }
  if (rc < 0) fail(path, failed);
}

}  // namespace

void write_labelled(const fs::path& path, const pcl::PointCloud<pcl::PointXYZRGBL>& cloud, bool compressed) {
  write_pcd(path, cloud, cloud.empty(), "FIELDS x y z rgb label\nSIZE 4 4 4 4 4\nTYPE F F F U U\nCOUNT 1 1 1 1 1\n", compressed,
            "the labelled cloud");
}

void write_labels(const fs::path& path, std::uint32_t width, std::uint32_t height, const std::vector<std::uint32_t>& labels,
                  bool compressed) {
  if (std::uint64_t{width} * height != labels.size()) {
    std::ostringstream msg;
    msg << labels.size() << " labels for a frame of " << width << " x " << height << " points";
    fail(path, msg.str());
  }
  pcl::PCLPointCloud2 blob;
  blob.width = width;
  blob.height = height;
  blob.fields.resize(1);
  blob.fields[0].name = "label";
  blob.fields[0].offset = 0;
  blob.fields[0].datatype = pcl::PCLPointField::UINT32;
  blob.fields[0].count = 1;
  blob.point_step = 4;
  blob.row_step = 4 * width;
  blob.is_dense = true;
  blob.data.resize(4 * labels.size());
  if (!labels.empty()) std::memcpy(blob.data.data(), labels.data(), blob.data.size());
  write_pcd(path, blob, labels.empty(), "FIELDS label\nSIZE 4\nTYPE U\nCOUNT 1\n", compressed, "the labels");
}

Frame<pcl::PointXYZRGBL> read_result(const fs::path& path, const fs::path& points) {
  const PcdInfo info = read_pcd_header(path);
  if (info.has_field("x")) {
    Frame<pcl::PointXYZRGBL> frame = read_frame<pcl::PointXYZRGBL>(path);
    if (!frame.has_truth) fail(path, "has no 'label' field, so it is not a labelled result");
    return frame;
  }
  PcdReader reader;
  std::vector<std::uint32_t> labels;
  if (!reader.read_labels(path, labels)) fail(path, "has neither x y z nor a 'label' field, so it is not a labelled result");
  if (points.empty()) fail(path, "holds labels only; the frame they label is needed for x y z (finst render --frames)");
  Frame<pcl::PointXYZRGBL> frame;
  reader.read(points, frame);
  if (frame.cloud->width != info.width || frame.cloud->height != info.height) {
    std::ostringstream msg;
    msg << "holds the labels of " << info.width << " x " << info.height << " points, but the frame " << points.string()
        << " has " << frame.cloud->width << " x " << frame.cloud->height;
    fail(path, msg.str());
  }
  for (std::size_t i = 0; i < labels.size(); ++i) (*frame.cloud)[i].label = labels[i];
  frame.truth = std::move(labels);
  frame.has_truth = true;
  return frame;
}

template <typename PointT>
pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<PointT>& cloud,
                                                 const std::vector<std::uint32_t>& labels) {
  if (labels.size() != cloud.size()) {
    std::ostringstream msg;
    msg << "finst::io::make_labelled: " << labels.size() << " labels for a cloud of " << cloud.size() << " points";
    throw Error(msg.str());
  }
  pcl::PointCloud<pcl::PointXYZRGBL> out;
  out.resize(cloud.size());
  out.width = cloud.width;
  out.height = cloud.height;
  out.is_dense = cloud.is_dense;
  out.sensor_origin_ = cloud.sensor_origin_;
  out.sensor_orientation_ = cloud.sensor_orientation_;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    auto& q = out[i];
    q.x = cloud[i].x;
    q.y = cloud[i].y;
    q.z = cloud[i].z;
    if constexpr (pcl::traits::has_color_v<PointT>)
      q.rgba = cloud[i].rgba;
    else
      q.rgba = 0xff000000u;
    q.label = labels[i];
  }
  return out;
}

template void PcdReader::read(const fs::path&, Frame<pcl::PointXYZ>&);
template void PcdReader::read(const fs::path&, Frame<pcl::PointXYZRGB>&);
template void PcdReader::read(const fs::path&, Frame<pcl::PointXYZRGBA>&);
template void PcdReader::read(const fs::path&, Frame<pcl::PointXYZRGBL>&);
template Frame<pcl::PointXYZ> read_frame<pcl::PointXYZ>(const fs::path&);
template Frame<pcl::PointXYZRGB> read_frame<pcl::PointXYZRGB>(const fs::path&);
template Frame<pcl::PointXYZRGBA> read_frame<pcl::PointXYZRGBA>(const fs::path&);
template Frame<pcl::PointXYZRGBL> read_frame<pcl::PointXYZRGBL>(const fs::path&);
template pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<pcl::PointXYZ>&,
                                                          const std::vector<std::uint32_t>&);
template pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<pcl::PointXYZRGB>&,
                                                          const std::vector<std::uint32_t>&);
template pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<pcl::PointXYZRGBA>&,
                                                          const std::vector<std::uint32_t>&);
template pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<pcl::PointXYZRGBL>&,
                                                          const std::vector<std::uint32_t>&);

}  // namespace finst::io
