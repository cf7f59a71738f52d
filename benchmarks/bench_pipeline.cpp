// The whole pipeline per 640×480 frame, in a stream: each method on
// consecutive frames of the synthetic stacking scenario while the hand is at
// work (frames 90-208, every second one; the stream restarts with reset()
// after the last), the location-only method as the baseline of the others in
// the same process, the stock PCL front-end chain's share measured in
// finst_bench_front_end.
//   build/release/benchmarks/finst_bench_pipeline
// Counters: mean, p50 and p99 of the per-frame latency, and per stage.
#include "finst/pcl/individuator.hpp"
#include "finst/sim/scenario.hpp"
#include "hostile_clouds.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>

namespace {

void BM_Stream(benchmark::State& state, finst::Method method) {
  finst::sim::ScenarioConfig c;
  c.seed = 3;
  const finst::sim::Scenario s(c);
  std::vector<pcl::PointCloud<pcl::PointXYZRGBL>> frames;
  for (int k = 90; k < 210; k += 2) frames.push_back(s.render_frame(k));  // the hand at work: contacts
  finst::IndividuatorConfig config;
  config.method = method;
  finst::Individuator<pcl::PointXYZRGBL> individuator(config);
  std::vector<double> total, front_end, rectification, tracking;
  std::size_t k = 0;
  for (auto _ : state) {
    const auto r = individuator.process(frames[k]);
    total.push_back(r.timings.total_ms);
    front_end.push_back(r.timings.front_end_ms);
    rectification.push_back(r.timings.rectification_ms);
    tracking.push_back(r.timings.tracking_ms);
    k = (k + 1) % frames.size();
    if (k == 0) individuator.reset();
  }
  const auto stat = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
  };
  const auto mean = [](const std::vector<double>& v) {
    double m = 0;
    for (const double x : v) m += x;
    return m / static_cast<double>(v.size());
  };
  state.counters["mean_ms"] = mean(total);
  state.counters["p50_ms"] = stat(total, 0.5);
  state.counters["p99_ms"] = stat(total, 0.99);
  state.counters["front_end_ms"] = mean(front_end);
  state.counters["rectification_ms"] = mean(rectification);
  state.counters["tracking_ms"] = mean(tracking);
}
BENCHMARK_CAPTURE(BM_Stream, location, finst::Method::location_only)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Stream, proposed, finst::Method::proposed)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Stream, feature, finst::Method::feature_only)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// No slowdown over a long run: 10,000 small frames of objects that come, go
// and touch (tests/hostile_clouds.hpp, the long-run test's stream), the
// proposed method; the mean latency of the last 1,000 frames against that of
// frames 1,000-1,999 of the same run (the first thousand warm up).
void BM_LongRun(benchmark::State& state) {
  for (auto _ : state) {
    finst::Individuator<pcl::PointXYZRGB> individuator;
    finst::testing::LongRunStream stream;
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    double early = 0, late = 0;
    for (int k = 0; k < 10000; ++k) {
      stream.frame(k, cloud);
      const double ms = individuator.process(cloud).timings.total_ms;
      if (k >= 1000 && k < 2000) early += ms / 1000;
      if (k >= 9000) late += ms / 1000;
    }
    state.counters["frames_1000_1999_ms"] = early;
    state.counters["frames_9000_9999_ms"] = late;
    state.counters["late_over_early"] = late / early;
  }
}
BENCHMARK(BM_LongRun)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
