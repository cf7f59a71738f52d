// Reads a folder of PCD frames in name order, individuates every frame with
// finst's default (the proposed method) and prints each frame's objects.
#include <finst/pcl/individuator.hpp>
#include <finst/io/pcd_sequence.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <folder of PCD frames>\n", argv[0]);
    return 2;
  }
  try {
    const finst::io::PcdSequence frames(argv[1]);        // *.pcd in natural name order
    finst::Individuator<pcl::PointXYZRGB> individuator{finst::IndividuatorConfig{}};
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const auto frame = frames.read<pcl::PointXYZRGB>(k);  // any point type with x y z in the file
      const finst::FrameResult result = individuator.process(frame.cloud);
      // result.labels[i] is the track ID of input point i (0: background).
      std::printf("frame %zu (%.1f ms):", k, result.timings.total_ms);
      for (const auto& object : result.objects) {
        const auto& m = object.gaussian.mean();
        std::printf(" [id %u, %zu points at (%.3f, %.3f, %.3f) m, %s]", object.id, object.points.size(), m.x(), m.y(),
                    m.z(), finst::to_string(object.state));
      }
      std::printf("\n");
    }
    return 0;
  } catch (const std::exception& e) {  // finst::io::Error names the file; std::invalid_argument a parameter
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
}
