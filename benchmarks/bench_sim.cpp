// The test bed's renderer: one 640×480 frame of each scenario, and the frame
// analysis that finds contacts, pieces and hidden objects.
//   build/release/benchmarks/finst_bench_sim
#include "finst/sim/scenario.hpp"

#include <benchmark/benchmark.h>

namespace {

finst::sim::Scenario scenario(finst::sim::ScenarioKind kind) {
  finst::sim::ScenarioConfig c;
  c.kind = kind;
  c.seed = 3;
  return finst::sim::Scenario(c);
}

void BM_RenderFrame(benchmark::State& state) {
  const auto s = scenario(static_cast<finst::sim::ScenarioKind>(state.range(0)));
  int k = 0;
  finst::sim::Renderer renderer;
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  for (auto _ : state) {
    s.render_frame(k, renderer, cloud);
    benchmark::DoNotOptimize(cloud.data());
    k = (k + 7) % s.config().frames;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(finst::sim::to_string(s.config().kind));
}
BENCHMARK(BM_RenderFrame)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_AnalyseFrame(benchmark::State& state) {
  const auto s = scenario(finst::sim::ScenarioKind::stacking);
  const auto cloud = s.render_frame(150);
  for (auto _ : state) benchmark::DoNotOptimize(finst::sim::analyse_frame(cloud));
}
BENCHMARK(BM_AnalyseFrame)->Unit(benchmark::kMillisecond);

}  // namespace
