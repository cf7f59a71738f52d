// libFuzzer target: the fuzzer's bytes choose a short sequence of hostile
// frames (tests/hostile_clouds.hpp) and the method; every result must keep
// the result's rules, and the only exception allowed is a clear
// std::invalid_argument from finst, after which the instance goes on.
#include "hostile_clouds.hpp"

#include <fuzzer/FuzzedDataProvider.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

struct FuzzChoices {
  FuzzedDataProvider& bytes;
  int integer(int lo, int hi) { return bytes.ConsumeIntegralInRange<int>(lo, hi); }
  double real(double lo, double hi) { return bytes.ConsumeFloatingPointInRange<double>(lo, hi); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider bytes(data, size);
  FuzzChoices choices{bytes};
  static finst::sim::Renderer renderer;
  finst::IndividuatorConfig config;
  config.method = static_cast<finst::Method>(choices.integer(0, 2));
  finst::Individuator<pcl::PointXYZRGB> individuator(config);
  const int frames = choices.integer(1, 4);
  for (int k = 0; k < frames; ++k) {
    const auto cloud = finst::testing::hostile_frame(choices, renderer);
    try {
      const finst::FrameResult r = individuator.process(cloud);
      const std::string broken = finst::testing::broken_rules(cloud, r);
      if (!broken.empty()) {
        std::fprintf(stderr, "frame %d: %s\n", k, broken.c_str());
        std::abort();
      }
    } catch (const std::invalid_argument& e) {
      if (std::string(e.what()).rfind("finst::", 0) != 0) {
        std::fprintf(stderr, "an error that does not say where it comes from: %s\n", e.what());
        std::abort();
      }
    }
  }
  return 0;
}
