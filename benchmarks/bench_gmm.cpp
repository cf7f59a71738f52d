// Individuation by feature: EM fit and joint registration against the number
// of points and components. Run from a Release build:
//   build/release/benchmarks/finst_bench_core --benchmark_filter='Gmm|Register'
// Points are voxel-like samples (one per 1 cm cell) of box surfaces; the
// registration recovers a 5° / 1 cm motion of two touching boxes.
#include "finst/gmm.hpp"
#include "finst/gmm_registration.hpp"
#include "finst/rng.hpp"
#include "finst/voxel_grid.hpp"

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <vector>

namespace {

using V3 = Eigen::Vector3d;

// One point per `spacing`² cell of the five faces of a box seen from above.
std::vector<V3> box(const V3& centre, const V3& size, double spacing, finst::Rng& rng) {
  std::vector<V3> out;
  for (const int f : {0, 1, 2, 3, 5}) {
    const int axis = f / 2, u = (axis + 1) % 3, v = (axis + 2) % 3;
    const int nu = std::max(1, static_cast<int>(size(u) / spacing)), nv = std::max(1, static_cast<int>(size(v) / spacing));
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nv; ++j) {
        V3 p;
        p(axis) = (f % 2 ? 0.5 : -0.5) * size(axis);
        p(u) = size(u) * ((i + rng.uniform()) / nu - 0.5);
        p(v) = size(v) * ((j + rng.uniform()) / nv - 0.5);
        out.push_back(centre + p);
      }
  }
  return out;
}

// A box scaled so that it has about n points at 1 cm spacing.
std::vector<V3> box_with(std::size_t n, const V3& centre, finst::Rng& rng) {
  const double s = std::sqrt(static_cast<double>(n) / 188.0);  // 10×6×4 cm has 188 cells of 1 cm²
  return box(centre, V3(0.10, 0.06, 0.04) * s, 0.01, rng);
}

void BM_FitGmm(benchmark::State& state) {
  finst::Rng rng(1);
  const auto pts = box_with(static_cast<std::size_t>(state.range(0)), V3(0, 0, 1), rng);
  finst::GmmParams p;
  p.max_components = static_cast<int>(state.range(1));
  p.points_per_component = 1;  // K = max_components
  finst::GmmFitReport report;
  for (auto _ : state) benchmark::DoNotOptimize(finst::fit_gmm(pts, finst::voxel_variance(0.01f), p, &report));
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["iterations"] = report.iterations;
}
BENCHMARK(BM_FitGmm)->ArgsProduct({{100, 300, 1000, 3000}, {4, 16}})->Unit(benchmark::kMillisecond);

void BM_RegisterTwoTouchingBoxes(benchmark::State& state) {
  finst::Rng rng(2);
  const auto a = box_with(static_cast<std::size_t>(state.range(0)) / 2, V3(0, 0, 1), rng);
  auto b = box_with(static_cast<std::size_t>(state.range(0)) / 2, V3(0, 0, 1), rng);
  const double width = (a.front() - a.back()).cwiseAbs().x();
  for (auto& p : b) p.x() += std::max(width, 0.05) + 0.002;
  finst::GmmParams gp;
  gp.max_components = static_cast<int>(state.range(1));
  gp.points_per_component = 1;
  const auto ga = finst::fit_gmm(a, finst::voxel_variance(0.01f), gp), gb = finst::fit_gmm(b, finst::voxel_variance(0.01f), gp);
  finst::RigidPose<double> motion;
  motion.rotation = Eigen::AngleAxisd(5 * 3.14159265358979 / 180, V3::UnitZ()).toRotationMatrix();
  motion.translation = V3(0.01, 0, 0);
  std::vector<V3> scene;
  for (const auto& p : a) scene.push_back(motion * p);
  scene.insert(scene.end(), b.begin(), b.end());
  const auto at = [&](std::size_t k) -> const V3& { return scene[k]; };
  int iterations = 0;
  for (auto _ : state) {
    const auto r = finst::register_gmms({&ga, &gb}, {finst::RigidPose<double>{}, finst::RigidPose<double>{}}, scene.size(), at);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["points"] = static_cast<double>(scene.size());
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_RegisterTwoTouchingBoxes)->ArgsProduct({{200, 600, 2000}, {4, 16}})->Unit(benchmark::kMillisecond);

}  // namespace
