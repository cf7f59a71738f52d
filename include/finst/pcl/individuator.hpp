// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The Individuator for PCL clouds, with its pipeline compiled once, in the
// library: for the four point types below, Individuator<P>::process of a
// pcl::PointCloud<P> (or a pointer to one), and the front end's process
// (finst/pcl/front_end.hpp), are not compiled again in the including
// translation unit, which saves most of its build time. Any other
// point type or cloud type works as with finst/individuator.hpp alone.
#pragma once

#include "finst/individuator.hpp"
#include "finst/pcl/front_end.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace finst {

extern template FrameResult Individuator<pcl::PointXYZ>::process(const pcl::PointCloud<pcl::PointXYZ>&);
extern template FrameResult Individuator<pcl::PointXYZRGB>::process(const pcl::PointCloud<pcl::PointXYZRGB>&);
extern template FrameResult Individuator<pcl::PointXYZRGBA>::process(const pcl::PointCloud<pcl::PointXYZRGBA>&);
extern template FrameResult Individuator<pcl::PointXYZRGBL>::process(const pcl::PointCloud<pcl::PointXYZRGBL>&);

}  // namespace finst
