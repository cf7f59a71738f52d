// Gaussian fitting and distances. Run from a Release build:
//   build/release/benchmarks/finst_bench_core --benchmark_min_time=0.2
// The memory-read baseline sums the same points once: fit_gaussian's
// bytes/s against it shows how close the two-pass fit is to the memory bound.
#include "finst/distances.hpp"

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

namespace {

std::vector<Eigen::Vector3f> points(std::size_t n) {
  std::mt19937_64 rng(42);
  std::normal_distribution<float> n01;
  std::vector<Eigen::Vector3f> p(n);
  for (auto& v : p) v = Eigen::Vector3f(0.5f + 0.03f * n01(rng), 0.1f * n01(rng), 1.0f + 0.01f * n01(rng));
  return p;
}

std::vector<finst::Gaussian<double, 3>> gaussians(std::size_t n) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2), s(0.005, 0.05);
  std::vector<finst::Gaussian<double, 3>> g;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Matrix3d a = Eigen::Matrix3d::Random() * s(rng);
    g.emplace_back(Eigen::Vector3d(u(rng), u(rng), u(rng)), a * a.transpose() + 1e-5 * Eigen::Matrix3d::Identity());
  }
  return g;
}

void BM_MemoryRead(benchmark::State& state) {
  const auto p = points(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& v : p) sum += v.cast<double>();
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * p.size() * sizeof(p[0])));
}
BENCHMARK(BM_MemoryRead)->RangeMultiplier(10)->Range(1000, 100000);

void BM_FitGaussian(benchmark::State& state) {
  const auto p = points(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(finst::fit_gaussian(p, 1e-4f / 12));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * p.size() * sizeof(p[0])));
}
BENCHMARK(BM_FitGaussian)->RangeMultiplier(10)->Range(1000, 100000);

void BM_SymmetricKl(benchmark::State& state) {
  const auto g = gaussians(2);
  for (auto _ : state) benchmark::DoNotOptimize(finst::symmetric_kl(g[0], g[1]));
}
BENCHMARK(BM_SymmetricKl);

void BM_NormalizedL2(benchmark::State& state) {
  const auto g = gaussians(2);
  for (auto _ : state) benchmark::DoNotOptimize(finst::normalized_l2(g[0], g[1]));
}
BENCHMARK(BM_NormalizedL2);

// What the ambiguity graph needs per frame for 20 previous objects and 20
// candidates: KL both ways (arc costs) and the normalized-L2 gate.
void BM_AllPairs20x20(benchmark::State& state) {
  const auto prev = gaussians(20);
  const auto cur = gaussians(40);
  Eigen::MatrixXd kl_pc(20, 20), kl_cp(20, 20), gate(20, 20);
  for (auto _ : state) {
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j) {
        const auto& p = prev[static_cast<std::size_t>(i)];
        const auto& c = cur[static_cast<std::size_t>(20 + j)];
        kl_pc(i, j) = finst::kl_divergence(c, p);
        kl_cp(i, j) = finst::kl_divergence(p, c);
        gate(i, j) = finst::normalized_l2(p, c);
      }
    benchmark::DoNotOptimize(kl_pc.data());
    benchmark::DoNotOptimize(kl_cp.data());
    benchmark::DoNotOptimize(gate.data());
  }
}
BENCHMARK(BM_AllPairs20x20);

}  // namespace
