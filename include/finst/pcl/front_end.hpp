// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The front end for PCL clouds, compiled once, in the library: for the four
// point types below, LocationFrontEnd::process of a pcl::PointCloud<P> is not
// compiled again in the including translation unit. Any other cloud type
// works as with finst/location_front_end.hpp alone.
#pragma once

#include "finst/location_front_end.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace finst {

extern template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZ>&, FrontEndFrame&);
extern template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZRGB>&, FrontEndFrame&);
extern template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZRGBA>&, FrontEndFrame&);
extern template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZRGBL>&, FrontEndFrame&);

}  // namespace finst
