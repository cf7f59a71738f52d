// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// A sequence is a folder of PCD files, one per frame, in natural name order
// (frame2.pcd before frame10.pcd). Frames are read one at a time.
#pragma once

#include "finst/io/error.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace finst::io {

/// One frame read from a PCD file: the cloud (organized or not, as stored)
/// and, when the file has a `label` field, the ground truth label per point
/// (0 = background), one per point; `truth` is empty and `has_truth` false
/// otherwise.
template <typename PointT>
struct Frame {
  typename pcl::PointCloud<PointT>::Ptr cloud;
  std::vector<std::uint32_t> truth;
  bool has_truth = false;
};

/// What a PCD header says, read without loading the data.
struct PcdInfo {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::string> fields;
  bool has_field(const std::string& name) const;
};

/// Reads the header of `path`. Throws Error (naming the file) when it is
/// missing, empty or not a PCD header, or has no float x, y, z fields.
PcdInfo read_pcd_info(const std::filesystem::path& path);

/// The same for any PCD file, whatever its fields (a label-only result too).
PcdInfo read_pcd_header(const std::filesystem::path& path);

/// Reads one PCD file (ASCII, binary or binary_compressed) into a cloud of
/// `PointT` — PointXYZ, PointXYZRGB, PointXYZRGBA or PointXYZRGBL — keeping
/// width × height. Fields the file lacks stay default (colour 0); a `label`
/// field is returned as truth (for PointXYZRGBL it also fills the points'
/// label). Throws Error naming the file when it is missing, empty, truncated
/// or malformed, or lacks x, y, z.
template <typename PointT>
Frame<PointT> read_frame(const std::filesystem::path& path);

/// Reads PCD files one after another into the same storage: the file's
/// bytes, the decompressed data, and the cloud and truth of the frame it is
/// given when that frame's cloud is not shared, so that a stream of frames of
/// one size allocates nothing after the first. One per thread (it holds
/// buffers, nothing global); checks and errors are read_frame's.
class PcdReader {
 public:
  PcdReader();
  ~PcdReader();
  PcdReader(PcdReader&&) noexcept;
  PcdReader& operator=(PcdReader&&) noexcept;

  /// Reads `path` into `frame` (as read_frame does). Its cloud is reused when
  /// no one else holds it, replaced by a new one otherwise. After an Error
  /// the frame may hold part of the file.
  template <typename PointT>
  void read(const std::filesystem::path& path, Frame<PointT>& frame);

  /// Only the `label` field of `path`, one per point, into `labels`: of a
  /// labelled cloud or of a label-only file (write_labels; no x y z needed).
  /// Returns false when the file has no label; throws Error as read_frame
  /// does for a missing, empty, truncated or malformed file.
  bool read_labels(const std::filesystem::path& path, std::vector<std::uint32_t>& labels);

 private:
  struct Buffers;
  std::unique_ptr<Buffers> buffers_;
};

/// Natural order of file names: runs of digits compare as numbers.
bool natural_less(const std::string& a, const std::string& b);

/// The `*.pcd` files of a folder, in natural name order.
class PcdSequence {
 public:
  /// Throws Error when `folder` does not exist, is not a folder or holds no
  /// `.pcd` file.
  explicit PcdSequence(const std::filesystem::path& folder);

  const std::filesystem::path& folder() const { return folder_; }
  std::size_t size() const { return paths_.size(); }
  const std::vector<std::filesystem::path>& paths() const { return paths_; }
  const std::filesystem::path& path(std::size_t i) const { return paths_.at(i); }

  template <typename PointT>
  Frame<PointT> read(std::size_t i) const {
    return read_frame<PointT>(path(i));
  }

 private:
  std::filesystem::path folder_;
  std::vector<std::filesystem::path> paths_;
};

/// Writes a labelled cloud as binary PCD (`binary_compressed` when
/// `compressed`), keeping width × height. Throws Error naming the file.
void write_labelled(const std::filesystem::path& path, const pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                    bool compressed = false);

/// Writes the labels of a frame alone: a PCD whose one field is `label`
/// (unsigned, 4 bytes), width × height as the frame's, binary
/// (`binary_compressed` when `compressed`). The frame it labels stays the
/// reference for x y z and colour (read_result joins them again). Throws
/// Error naming the file, or when width × height is not the label count.
void write_labels(const std::filesystem::path& path, std::uint32_t width, std::uint32_t height,
                  const std::vector<std::uint32_t>& labels, bool compressed = false);

/// A labelled result frame as `finst run` writes it: a whole labelled cloud
/// (x y z, colour, label), or its labels alone (write_labels), whose points
/// then come from `points`, the frame the labels were computed from (x y z
/// and colour from it; width × height and labels from `path`). The labels
/// are also returned as the frame's truth. Throws Error naming the file when
/// `path` has no label field, or is label-only and `points` is empty, cannot
/// be read or has another width × height.
Frame<pcl::PointXYZRGBL> read_result(const std::filesystem::path& path, const std::filesystem::path& points = {});

/// A PointXYZRGBL copy of `cloud` (same width × height and point order) with
/// `labels[i]` as the label of point i. Colour is copied where PointT has one.
/// Throws Error if the sizes differ.
template <typename PointT>
pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<PointT>& cloud,
                                                 const std::vector<std::uint32_t>& labels);

extern template void PcdReader::read(const std::filesystem::path&, Frame<pcl::PointXYZ>&);
extern template void PcdReader::read(const std::filesystem::path&, Frame<pcl::PointXYZRGB>&);
extern template void PcdReader::read(const std::filesystem::path&, Frame<pcl::PointXYZRGBA>&);
extern template void PcdReader::read(const std::filesystem::path&, Frame<pcl::PointXYZRGBL>&);
extern template Frame<pcl::PointXYZ> read_frame<pcl::PointXYZ>(const std::filesystem::path&);
extern template Frame<pcl::PointXYZRGB> read_frame<pcl::PointXYZRGB>(const std::filesystem::path&);
extern template Frame<pcl::PointXYZRGBA> read_frame<pcl::PointXYZRGBA>(const std::filesystem::path&);
extern template Frame<pcl::PointXYZRGBL> read_frame<pcl::PointXYZRGBL>(const std::filesystem::path&);
extern template pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<pcl::PointXYZ>&,
                                                                 const std::vector<std::uint32_t>&);
extern template pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<pcl::PointXYZRGB>&,
                                                                 const std::vector<std::uint32_t>&);
extern template pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<pcl::PointXYZRGBA>&,
                                                                 const std::vector<std::uint32_t>&);
extern template pcl::PointCloud<pcl::PointXYZRGBL> make_labelled(const pcl::PointCloud<pcl::PointXYZRGBL>&,
                                                                 const std::vector<std::uint32_t>&);

}  // namespace finst::io
