// finst — the pipeline compiled for clouds of pcl::PointXYZ, PointXYZRGB,
// PointXYZRGBA and PointXYZRGBL (declared in finst/pcl/individuator.hpp).
// One translation unit: nearly all of its compile time is the point-type-free
// code the four share (docs/architecture.md, "The build").
// SPDX-License-Identifier: BSD-3-Clause
#include "finst/pcl/individuator.hpp"

namespace finst {

template FrameResult Individuator<pcl::PointXYZ>::process(const pcl::PointCloud<pcl::PointXYZ>&);
template FrameResult Individuator<pcl::PointXYZRGB>::process(const pcl::PointCloud<pcl::PointXYZRGB>&);
template FrameResult Individuator<pcl::PointXYZRGBA>::process(const pcl::PointCloud<pcl::PointXYZRGBA>&);
template FrameResult Individuator<pcl::PointXYZRGBL>::process(const pcl::PointCloud<pcl::PointXYZRGBL>&);

template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZ>&, FrontEndFrame&);
template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZRGB>&, FrontEndFrame&);
template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZRGBA>&, FrontEndFrame&);
template void LocationFrontEnd::process(const pcl::PointCloud<pcl::PointXYZRGBL>&, FrontEndFrame&);

}  // namespace finst
