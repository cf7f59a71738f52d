// finst — the pipeline compiled for pcl::PointXYZRGBA and pcl::PointXYZRGBL
// clouds (declared in finst/pcl/individuator.hpp).
// SPDX-License-Identifier: BSD-3-Clause
#include "finst/pcl/individuator.hpp"

namespace finst {

template FrameResult Individuator<pcl::PointXYZRGBA>::process(const pcl::PointCloud<pcl::PointXYZRGBA>&);
template FrameResult Individuator<pcl::PointXYZRGBL>::process(const pcl::PointCloud<pcl::PointXYZRGBL>&);

template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZRGBA>&, FrontEndFrame&);
template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZRGBL>&, FrontEndFrame&);

}  // namespace finst
