// Location-only individuation on the real mOSD Kinect frames: how many truth
// objects come out correct, merged with another (under-segmented), split
// (over-segmented) or missed, per category of the learn set.
//   build/release/examples/finst_mosd_segmentation ../shared/data/mosd/learn
// Truth (SPEC §9): label / 10 is the object (≥ 2), 1–9 the table, 0 no depth.
#include <finst/io/pcd_sequence.hpp>
#include <finst/location_front_end.hpp>

#include <cstdio>
#include <map>
#include <string>

namespace {

const char* category(std::size_t frame) {
  if (frame <= 16) return "boxes";
  if (frame <= 24) return "stacked boxes";
  if (frame <= 32) return "occluded";
  return "cylinders";
}

struct Tally {
  int frames = 0, objects = 0, correct = 0, merged = 0, split = 0, missed = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <folder of mOSD learn*.pcd>\n", argv[0]);
    return 2;
  }
  try {
    const finst::io::PcdSequence seq(argv[1]);
    std::map<std::string, Tally> tally;
    std::vector<std::string> order;
    for (std::size_t i = 0; i < seq.size(); ++i) {
      const auto frame = seq.read<pcl::PointXYZRGBA>(i);
      if (!frame.has_truth) throw finst::io::Error(seq.path(i).string() + ": no label field");
      finst::LocationFrontEnd front_end;  // every frame on its own
      const auto result = front_end.process(*frame.cloud);
      // overlap[object][segment] over input points; segment 0 = background.
      std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> overlap;
      std::map<std::uint32_t, std::size_t> size;
      for (std::size_t p = 0; p < frame.truth.size(); ++p) {
        const std::uint32_t object = frame.truth[p] / 10;
        if (object < 2) continue;
        ++size[object];
        ++overlap[object][result.labels[p]];
      }
      const std::string cat = category(i);
      if (!tally.count(cat)) order.push_back(cat);
      Tally& t = tally[cat];
      ++t.frames;
      for (const auto& [object, by_segment] : overlap) {
        ++t.objects;
        // Segments holding ≥ 10 % of the object's points.
        std::vector<std::uint32_t> holding;
        for (const auto& [segment, n] : by_segment)
          if (segment != 0 && n * 10 >= size[object]) holding.push_back(segment);
        bool merged = false;
        for (const std::uint32_t segment : holding)
          for (const auto& [other, other_by_segment] : overlap) {
            if (other == object) continue;
            const auto it = other_by_segment.find(segment);
            if (it != other_by_segment.end() && it->second * 10 >= size[other]) merged = true;
          }
        if (holding.empty())
          ++t.missed;
        else if (merged)
          ++t.merged;
        else if (holding.size() >= 2)
          ++t.split;
        else
          ++t.correct;
      }
    }
    std::printf("| category | frames | objects | correct | merged | split | missed |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    Tally all;
    for (const auto& cat : order) {
      const Tally& t = tally[cat];
      std::printf("| %s | %d | %d | %d | %d | %d | %d |\n", cat.c_str(), t.frames, t.objects, t.correct, t.merged,
                  t.split, t.missed);
      all.frames += t.frames, all.objects += t.objects, all.correct += t.correct;
      all.merged += t.merged, all.split += t.split, all.missed += t.missed;
    }
    std::printf("| all | %d | %d | %d | %d | %d | %d |\n", all.frames, all.objects, all.correct, all.merged, all.split,
                all.missed);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finst_mosd_segmentation: %s\n", e.what());
    return 1;
  }
  return 0;
}
