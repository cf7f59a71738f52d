// Uses the installed finst and checks values against closed forms.
#include <finst/distances.hpp>
#include <finst/gaussian.hpp>
#include <finst/version.hpp>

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
  std::printf("finst %s: kl %.12f (expected %.12f), normalized_l2 %.12f (expected %.12f) -> %s\n", finst::version(), kl,
              expected_kl, nl2, expected_nl2, ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
