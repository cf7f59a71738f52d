// The PCL adaptor of fit_gaussian reads clouds in place and agrees with the
// Eigen-only core.
#include "finst/pcl/gaussian_adaptor.hpp"

#include <gtest/gtest.h>

#include <pcl/point_types.h>

#include <limits>
#include <random>
#include <vector>

namespace {

pcl::PointCloud<pcl::PointXYZRGB> random_cloud(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n01;
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  for (std::size_t i = 0; i < n; ++i) {
    pcl::PointXYZRGB p;
    p.x = 0.4f + 0.02f * n01(rng);
    p.y = -0.1f + 0.05f * n01(rng);
    p.z = 0.9f + 0.01f * n01(rng);
    cloud.push_back(p);
  }
  return cloud;
}

TEST(GaussianAdaptor, IndicesSelectTheSamePointsAsTheEigenCore) {
  const auto cloud = random_cloud(500, 1);
  const pcl::Indices indices = {3, 10, 11, 12, 40, 41, 250, 499, 7, 8};
  std::vector<Eigen::Vector3f> pts;
  for (const auto i : indices) pts.push_back(cloud[static_cast<std::size_t>(i)].getVector3fMap());
  const double eps = 1e-4 / 12;
  const auto from_cloud = finst::fit_gaussian(cloud, indices, eps);
  const auto from_eigen = finst::fit_gaussian(pts, static_cast<float>(eps));
  EXPECT_TRUE(from_cloud.mean().isApprox(from_eigen.mean().cast<double>(), 1e-6));
  EXPECT_TRUE(from_cloud.covariance().isApprox(from_eigen.covariance().cast<double>(), 1e-5));
  EXPECT_EQ(from_cloud.count(), indices.size());
  const auto whole = finst::fit_gaussian(cloud, eps);
  EXPECT_EQ(whole.count(), 500u);
  EXPECT_NEAR(whole.covariance()(1, 1), 0.05 * 0.05 + eps, 0.2 * 0.05 * 0.05);
}

TEST(GaussianAdaptor, BadIndicesAndNonFinitePointsAreErrors) {
  auto cloud = random_cloud(20, 2);
  EXPECT_THROW(finst::fit_gaussian(cloud, pcl::Indices{0, 20}, 1e-6), std::invalid_argument);
  EXPECT_THROW(finst::fit_gaussian(cloud, pcl::Indices{-1}, 1e-6), std::invalid_argument);
  EXPECT_THROW(finst::fit_gaussian(cloud, pcl::Indices{}, 1e-6), std::invalid_argument);
  cloud[5].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(finst::fit_gaussian(cloud, pcl::Indices{4, 5, 6}, 1e-6), std::invalid_argument);
  EXPECT_NO_THROW(finst::fit_gaussian(cloud, pcl::Indices{4, 6}, 1e-6));
}

}  // namespace
