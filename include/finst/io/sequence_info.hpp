// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The optional `sequence.json` beside a sequence's frames.
#pragma once

#include "finst/io/error.hpp"

#include <array>
#include <filesystem>
#include <optional>

namespace finst::io {

/// Pinhole intrinsics of the depth camera, in pixels.
struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
};

/// A workspace in the camera frame: a sphere (centre, radius) or, when
/// `box_min`/`box_max` are set, an axis-aligned box.
struct WorkspaceInfo {
  std::optional<std::array<double, 3>> centre;
  double radius = 0.5;
  std::optional<std::array<double, 3>> box_min;
  std::optional<std::array<double, 3>> box_max;
};

/// What `sequence.json` may say; every part is optional.
struct SequenceInfo {
  std::optional<double> frame_rate;  ///< frames per second
  std::optional<Intrinsics> intrinsics;
  std::optional<WorkspaceInfo> workspace;
};

/// The file name looked for beside the frames.
inline constexpr const char* sequence_info_file = "sequence.json";

/// Reads `folder/sequence.json`; an absent file gives an empty SequenceInfo.
/// A malformed file or a value of the wrong type or range (frame rate ≤ 0,
/// focal length ≤ 0, size ≤ 0, radius ≤ 0, box_min ≥ box_max) throws Error
/// naming the file and the key.
SequenceInfo read_sequence_info(const std::filesystem::path& folder);

/// Writes `folder/sequence.json` (only the parts that are set).
void write_sequence_info(const std::filesystem::path& folder, const SequenceInfo& info);

}  // namespace finst::io
