// The paper's Fig. 5: a fixed wide "scene" Gaussian (σ = 5, the parent) and a
// narrow "model" Gaussian (σ = 1, the child) moving from 0 to 60 along x.
// Prints the distances finst offers at each offset: the L2 distance saturates
// once the two stop overlapping, the two KL divergences keep rising, and
// KL(model‖scene) < KL(scene‖model) — why eq 8 costs an arc parent → child by
// KL(child‖parent).
#include <finst/distances.hpp>

#include <cstdio>

int main() {
  using G = finst::Gaussian<double, 3>;
  const G scene(Eigen::Vector3d::Zero(), 25 * Eigen::Matrix3d::Identity());
  std::printf("Fig. 5 (3-D, isotropic): scene sigma = 5 fixed at 0, model sigma = 1 at x\n");
  std::printf("%5s %14s %14s %14s %14s\n", "x", "L2", "normalized_L2", "KL(m||s)", "KL(s||m)");
  for (int x = 0; x <= 60; x += 5) {
    const G model(Eigen::Vector3d(x, 0, 0), Eigen::Matrix3d::Identity());
    std::printf("%5d %14.6e %14.6f %14.4f %14.4f\n", x, finst::l2_distance(model, scene),
                finst::normalized_l2(model, scene), finst::kl_divergence(model, scene),
                finst::kl_divergence(scene, model));
  }
  return 0;
}
