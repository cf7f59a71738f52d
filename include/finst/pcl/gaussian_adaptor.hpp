// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// fit_gaussian for PCL clouds. Kept apart from gaussian.hpp so that users of
// the Eigen-only core never include PCL.
#pragma once

#include "finst/gaussian.hpp"

#include <pcl/point_cloud.h>
#include <pcl/types.h>

#include <sstream>
#include <stdexcept>

namespace finst {

/// Gaussian of the x, y, z of `cloud[indices[i]]`, exactly as the range
/// version of fit_gaussian (double accumulation, population covariance,
/// + eps·I). Throws `std::invalid_argument` for no index, an index outside the
/// cloud, or a point whose coordinates are not finite (the front end drops
/// those before fitting). The cloud is read in place, never copied.
template <typename Scalar = double, typename PointT>
Gaussian<Scalar, 3> fit_gaussian(const pcl::PointCloud<PointT>& cloud, const pcl::Indices& indices, Scalar eps) {
  const std::size_t size = cloud.size();
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] < 0 || static_cast<std::size_t>(indices[i]) >= size) {
      std::ostringstream msg;
      msg << "finst::fit_gaussian: index " << indices[i] << " (entry " << i << ") is outside the cloud of "
          << size << " points";
      throw std::invalid_argument(msg.str());
    }
  }
  return detail::fit_gaussian_by<Scalar, 3>(
      indices.size(), [&](std::size_t i) { return cloud[static_cast<std::size_t>(indices[i])].getVector3fMap(); },
      eps);
}

/// Gaussian of every point of `cloud` (which must all be finite).
template <typename Scalar = double, typename PointT>
Gaussian<Scalar, 3> fit_gaussian(const pcl::PointCloud<PointT>& cloud, Scalar eps) {
  return detail::fit_gaussian_by<Scalar, 3>(
      cloud.size(), [&](std::size_t i) { return cloud[i].getVector3fMap(); }, eps);
}

}  // namespace finst
