// Reading PCD frames: finst's reader against pcl::io::loadPCDFile on the same
// files in one run — the 45 mOSD learn frames (640×480, binary_compressed,
// label x y z rgba), each benchmark cycling through them; the files are in
// the page cache after the first pass, so this is decoding, not the disk.
//   build/release/benchmarks/finst_bench_front_end --benchmark_filter=Read
// Counters: MB/s = file bytes read per second; points/s.
#include "finst/io/pcd_sequence.hpp"

#include <benchmark/benchmark.h>

#include <pcl/io/pcd_io.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace {
namespace fs = std::filesystem;

const std::vector<fs::path>& mosd_files() {
  static const std::vector<fs::path> files = [] {
    fs::path dir = fs::path(FINST_SHARED_DATA) / "mosd" / "learn";
    if (const char* env = std::getenv("FINST_DATA_DIR")) dir = fs::path(env) / "mosd" / "learn";
    if (!fs::is_directory(dir)) return std::vector<fs::path>{};
    return finst::io::PcdSequence(dir).paths();
  }();
  return files;
}

// Runs `read(path)` over the files in turn; false when the data is absent.
template <typename Read>
void cycle(benchmark::State& state, Read read) {
  const auto& files = mosd_files();
  if (files.empty()) {
    state.SkipWithError("no mOSD frames (FINST_DATA_DIR)");
    return;
  }
  std::size_t k = 0, bytes = 0, points = 0;
  for (auto _ : state) {
    const fs::path& path = files[k++ % files.size()];
    points += read(path);
    bytes += fs::file_size(path);
  }
  state.counters["MB/s"] = benchmark::Counter(static_cast<double>(bytes) / 1e6, benchmark::Counter::kIsRate);
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
}

void BM_Pcl_LoadPCDFile(benchmark::State& state) {
  cycle(state, [](const fs::path& path) {
    pcl::PointCloud<pcl::PointXYZRGBA> cloud;
    if (pcl::io::loadPCDFile(path.string(), cloud) < 0) throw std::runtime_error("PCL could not read " + path.string());
    benchmark::DoNotOptimize(cloud.points.data());
    return cloud.size();
  });
}
BENCHMARK(BM_Pcl_LoadPCDFile)->Unit(benchmark::kMillisecond);

// A new frame and new buffers every time, as read_frame is.
void BM_Finst_ReadFrame(benchmark::State& state) {
  cycle(state, [](const fs::path& path) {
    const auto frame = finst::io::read_frame<pcl::PointXYZRGBA>(path);
    benchmark::DoNotOptimize(frame.cloud->points.data());
    return frame.cloud->size();
  });
}
BENCHMARK(BM_Finst_ReadFrame)->Unit(benchmark::kMillisecond);

// One reader and one frame for the whole stream, as `finst run` reads.
void BM_Finst_PcdReader(benchmark::State& state) {
  finst::io::PcdReader reader;
  finst::io::Frame<pcl::PointXYZRGBA> frame;
  cycle(state, [&](const fs::path& path) {
    reader.read(path, frame);
    benchmark::DoNotOptimize(frame.cloud->points.data());
    return frame.cloud->size();
  });
}
BENCHMARK(BM_Finst_PcdReader)->Unit(benchmark::kMillisecond);

// The labels alone, as `finst eval` reads truth and results.
void BM_Finst_ReadLabels(benchmark::State& state) {
  finst::io::PcdReader reader;
  std::vector<std::uint32_t> labels;
  cycle(state, [&](const fs::path& path) {
    reader.read_labels(path, labels);
    benchmark::DoNotOptimize(labels.data());
    return labels.size();
  });
}
BENCHMARK(BM_Finst_ReadLabels)->Unit(benchmark::kMillisecond);

}  // namespace
