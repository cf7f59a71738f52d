// Uses the installed finst and checks values against closed forms.
#include <finst/distances.hpp>
#include <finst/gaussian.hpp>
#include <finst/pcl/individuator.hpp>
#include <finst/version.hpp>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  // KL(N(0, I) ‖ N(δ, 4I)) in 3-D = ½(3/4 + |δ|²/4 − 3 + 3 ln 4).
  const finst::Gaussian<double, 3> a(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  const finst::Gaussian<double, 3> b(Eigen::Vector3d(1, 2, 2), 4 * Eigen::Matrix3d::Identity());
  const double kl = finst::kl_divergence(a, b);
  const double expected_kl = 0.5 * (0.75 + 9.0 / 4 - 3 + 3 * std::log(4.0));
  const double expected_back = 0.5 * (12 + 9 - 3 - 3 * std::log(4.0));
  // Concentric isotropic σ = 1 and σ = 2: normalized_l2 = 2 − 2 (2·1·2/5)^{3/2}.
  const finst::Gaussian<double, 3> c(Eigen::Vector3d::Zero(), 4 * Eigen::Matrix3d::Identity());
  const double nl2 = finst::normalized_l2(a, c);
  const double expected_nl2 = 2 - 2 * std::pow(0.8, 1.5);
  // fit_gaussian of ±1 along each axis: variance 1/3 + eps.
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < 3; ++k)
    for (const double s : {-1.0, 1.0}) pts.push_back(s * Eigen::Vector3d::Unit(k));
  const auto fit = finst::fit_gaussian(pts, 0.5);
  const double expected_var = 2.0 / 6 + 0.5;
  const double l2 = finst::l2_distance(a, a);
  const bool ok = std::abs(kl - expected_kl) < 1e-12 && std::abs(finst::symmetric_kl(a, b) - expected_kl - expected_back) < 1e-12 &&
                  std::abs(nl2 - expected_nl2) < 1e-12 && std::abs(fit.covariance()(1, 1) - expected_var) < 1e-15 &&
                  l2 == 0.0;
  // The pipeline: two boxes' worth of points standing apart on a plane.
  finst::IndividuatorConfig config;
  config.method = finst::Method::location_only;
  config.front_end.workspace.centre = Eigen::Vector3f(0, 0, 1);
  finst::Individuator<pcl::PointXYZRGB> individuator(config);
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZRGB>);
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) {  // the table, 1 m away, 4 mm spacing
      pcl::PointXYZRGB p;
      p.x = -0.2f + 0.004f * i, p.y = -0.2f + 0.004f * j, p.z = 1.0f;
      cloud->push_back(p);
    }
  for (const float cx : {-0.1f, 0.1f})  // two 6 cm cubes, top faces towards the camera
    for (int i = 0; i < 15; ++i)
      for (int j = 0; j < 15; ++j)
        for (int k = 0; k < 15; ++k) {
          pcl::PointXYZRGB p;
          p.x = cx + 0.004f * i, p.y = 0.004f * j, p.z = 0.94f + 0.004f * k;
          cloud->push_back(p);
        }
  const finst::FrameResult r = individuator.process(cloud);
  const bool pipeline_ok = r.labels.size() == cloud->size() && r.objects.size() == 2 && r.objects[0].id != r.objects[1].id;
  std::printf("finst %s: Individuator: %zu labels for %zu points, %zu objects\n", finst::version(), r.labels.size(),
              cloud->size(), r.objects.size());
  std::printf("finst %s: kl %.12f (expected %.12f), normalized_l2 %.12f (expected %.12f) -> %s\n", finst::version(), kl,
              expected_kl, nl2, expected_nl2, ok ? "ok" : "WRONG");
  return ok && pipeline_ok ? 0 : 1;
}
