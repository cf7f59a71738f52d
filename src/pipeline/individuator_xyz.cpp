// finst — the pipeline compiled for pcl::PointXYZ and pcl::PointXYZRGB clouds
// (declared in finst/pcl/individuator.hpp).
// SPDX-License-Identifier: BSD-3-Clause
#include "finst/pcl/individuator.hpp"

namespace finst {

template FrameResult Individuator<pcl::PointXYZ>::process(const pcl::PointCloud<pcl::PointXYZ>&);
template FrameResult Individuator<pcl::PointXYZRGB>::process(const pcl::PointCloud<pcl::PointXYZRGB>&);

template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZ>&, FrontEndFrame&);
template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZRGB>&, FrontEndFrame&);

}  // namespace finst
