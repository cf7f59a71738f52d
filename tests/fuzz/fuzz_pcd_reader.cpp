// libFuzzer target: any bytes as a PCD file, read as finst reads frames.
// The only outcome allowed besides a cloud is finst::io::Error naming the file.
#include "finst/io/pcd_sequence.hpp"

#include <pcl/point_types.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace {

const std::filesystem::path& scratch_file() {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("finst_fuzz_pcd_" + std::to_string(getpid()) + ".pcd");
  return path;
}

template <typename PointT>
void read_as(const std::filesystem::path& path) {
  try {
    const auto frame = finst::io::read_frame<PointT>(path);
    const std::size_t n = frame.cloud->size();
    if (n != std::size_t{frame.cloud->width} * frame.cloud->height) {
      std::fprintf(stderr, "cloud of %zu points is %u x %u\n", n, frame.cloud->width, frame.cloud->height);
      std::abort();
    }
    if (frame.has_truth && frame.truth.size() != n) {
      std::fprintf(stderr, "%zu truth labels for %zu points\n", frame.truth.size(), n);
      std::abort();
    }
  } catch (const finst::io::Error& e) {
    if (std::string(e.what()).find(path.string()) == std::string::npos) {
      std::fprintf(stderr, "error without the file's name: %s\n", e.what());
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& path = scratch_file();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    (void)finst::io::read_pcd_info(path);
  } catch (const finst::io::Error&) {
  }
  read_as<pcl::PointXYZ>(path);
  read_as<pcl::PointXYZRGBL>(path);
  return 0;
}
