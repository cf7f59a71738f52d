// A camera stream: a driver thread delivers a frame every 33 ms (30 Hz) the
// way an RGB-D driver's callback does — the newest frame waits in a one-slot
// mailbox, an older one not yet taken is dropped — and the processing thread
// individuates whatever is newest. Prints per frame the time in process()
// and the latency from capture to labels, then the summary.
//   build/release/examples/finst_stream [frames (150)] [stacking|unstacking|occluding|apart]
// The frames come from finst's scene renderer, so this needs no camera.
#include <finst/pcl/individuator.hpp>
#include <finst/sim/scenario.hpp>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using Cloud = pcl::PointCloud<pcl::PointXYZRGBL>;

struct Delivery {
  int index = 0;
  Clock::time_point captured;
  Cloud::ConstPtr cloud;
};

// The driver's side hands over the newest frame; the consumer takes it.
class Mailbox {
 public:
  void put(Delivery d) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (slot_) ++dropped_;
    slot_ = std::move(d);
    ready_.notify_one();
  }
  void close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    ready_.notify_one();
  }
  std::optional<Delivery> take() {  // empty once closed and drained
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait(lock, [&] { return slot_ || closed_; });
    std::optional<Delivery> d = std::move(slot_);
    slot_.reset();
    return d;
  }
  int dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::optional<Delivery> slot_;
  bool closed_ = false;
  int dropped_ = 0;
};

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

int main(int argc, char** argv) {
  try {
    const int frames = argc > 1 ? std::atoi(argv[1]) : 150;
    finst::sim::ScenarioConfig sc;
    sc.kind = finst::sim::parse_scenario_kind(argc > 2 ? argv[2] : "stacking");
    sc.frames = std::max(frames, 30);
    const finst::sim::Scenario scenario(sc);

    Mailbox mailbox;
    std::thread driver([&] {  // the camera: one frame every 1/30 s
      finst::sim::Renderer renderer;
      auto next = Clock::now();
      for (int k = 0; k < frames; ++k) {
        std::this_thread::sleep_until(next);
        next += std::chrono::microseconds(33333);
        auto cloud = std::make_shared<Cloud>();
        scenario.render_frame(k, renderer, *cloud);
        mailbox.put({k, Clock::now(), std::move(cloud)});  // stamped when the frame is complete
      }
      mailbox.close();
    });

    finst::Individuator<pcl::PointXYZRGBL> individuator{finst::IndividuatorConfig{}};
    std::vector<double> latency, busy;
    while (const auto d = mailbox.take()) {
      const auto t0 = Clock::now();
      const finst::FrameResult r = individuator.process(d->cloud);
      const auto t1 = Clock::now();
      busy.push_back(ms(t1 - t0));
      latency.push_back(ms(t1 - d->captured));
      std::printf("frame %3d: process %6.2f ms, latency %6.2f ms, %zu objects\n", d->index, busy.back(),
                  latency.back(), r.objects.size());
    }
    driver.join();
    if (latency.empty()) return 0;
    std::sort(latency.begin(), latency.end());
    double sum = 0;
    for (const double v : latency) sum += v;
    const std::size_t p99 = std::min(latency.size() - 1, static_cast<std::size_t>(0.99 * latency.size()));
    std::printf("%zu frames individuated, %d dropped (a newer frame arrived first); latency mean %.2f ms, p99 %.2f "
                "ms, max %.2f ms\n",
                latency.size(), mailbox.dropped(), sum / latency.size(), latency[p99], latency.back());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
}
