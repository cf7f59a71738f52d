// finst — images of labelled frames: the camera image with each object in its
// track's colour, its ID at the object, rectification events marked, and the
// truth beside the result (the paper's Fig. 9 rows).
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "image.hpp"

#include "finst/io/pcd_sequence.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

namespace finst::cli {

/// What rectification did to the objects of one frame: track ID → 'M'
/// (merged from falsely separated segments) or 'S' (split out of a falsely
/// merged segment).
using FrameEvents = std::map<std::uint32_t, char>;

/// The rectification events of a `finst run` output folder, by frame, read
/// from its tracks.csv (columns frame, track_id, rectified). An absent file
/// gives no events; a malformed one throws io::Error naming the line.
std::map<std::size_t, FrameEvents> read_rectification_events(const std::filesystem::path& tracks_csv);

/// Share of an object pixel's colour that is the track's colour (the rest is
/// the camera image).
inline constexpr double overlay_weight = 0.6;

/// The camera image of an organized labelled frame with every labelled point
/// in its label's colour (label_colour, blended by overlay_weight), the label
/// drawn at the centre of its pixels, and a white box with 'M' or 'S' after
/// the ID around an object that `events` marks. Points without depth are
/// black; `caption` goes in the top-left corner. Throws io::Error when the
/// cloud is not organized.
Image labelled_image(const pcl::PointCloud<pcl::PointXYZRGBL>& cloud, const FrameEvents& events,
                     const std::string& caption, const std::string& source);

/// One figure of a frame: the result's labelled_image ("RESULT"), with the
/// truth's ("TRUTH") on its left when `truth` is given (same size required).
Image frame_figure(const pcl::PointCloud<pcl::PointXYZRGBL>& result, const std::string& result_source,
                   const pcl::PointCloud<pcl::PointXYZRGBL>* truth, const std::string& truth_source,
                   const FrameEvents& events);

/// frame_figure of frame k of a result sequence, beside frame k of `truth`
/// when given, with the events `tracks.csv` recorded for frame k. A result
/// (or truth) frame of labels only takes its points from the frame of the
/// same name in `frames` (see frames_of).
Image sequence_figure(const io::PcdSequence& result, const io::PcdSequence* truth,
                      const std::map<std::size_t, FrameEvents>& events, std::size_t k,
                      const std::filesystem::path& frames = {});

/// The folder of the frames a `finst run` output labels when it holds labels
/// only (run.json "fields": "label"): `given` when not empty, else run.json's
/// "input_frames". Empty for an output of whole labelled clouds (and no `given`).
/// Throws io::Error when a labels-only output's frames folder is not there.
std::filesystem::path frames_of(const std::filesystem::path& result_dir, const std::string& given);

/// Text scale for an image `width` pixels wide: 1 up to 400, then 2, ...
int text_scale(int width);

}  // namespace finst::cli
