// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// What every stage may ask of the sensor: where it sees from. The front end's
// table-band recovery follows camera rays from it; rectification asks whether
// one segment hides another from it.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace finst {

struct SensorParams {
  /// [m] The camera centre in the cloud's frame: the origin for clouds in the
  /// camera frame, as RGB-D drivers give them.
  std::array<float, 3> viewpoint{0, 0, 0};
  Eigen::Vector3f eye() const { return Eigen::Vector3f(viewpoint[0], viewpoint[1], viewpoint[2]); }
  void validate() const {
    if (!std::all_of(viewpoint.begin(), viewpoint.end(), [](float x) { return std::isfinite(x); }))
      throw std::invalid_argument("finst::SensorParams: viewpoint must be finite");
  }
};

}  // namespace finst
