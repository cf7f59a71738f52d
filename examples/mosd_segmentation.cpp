// Segmentation on the real mOSD Kinect frames, every frame on its own: per
// category of the learn set, how many truth objects come out correct, merged
// with another, split or missed (eval/segmentation_score.hpp), for finst's
// Euclidean front end, its convex front end and PCL's supervoxels + LCCP on
// the points the front end keeps above the table (tests/lccp_baseline.hpp).
//   build/release/examples/finst_mosd_segmentation ../shared/data/mosd/learn
// Truth (SPEC §9): label / 10 is the object (≥ 2), 1–9 the table, 0 no depth.
#include "lccp_baseline.hpp"

#include <finst/eval/segmentation_score.hpp>
#include <finst/io/pcd_sequence.hpp>
#include <finst/location_front_end.hpp>
#include <finst/timing.hpp>

#include <array>
#include <chrono>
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

constexpr std::array<const char*, 3> kMethods = {"Euclidean", "convex", "LCCP"};

struct Row {
  int frames = 0;
  std::array<finst::eval::SegmentationScore, kMethods.size()> score;
};

void print_cell(const finst::eval::SegmentationScore& s) {
  std::printf(" %d / %d / %d / %d |", s.correct, s.merged, s.split, s.missed);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <folder of mOSD learn*.pcd>\n", argv[0]);
    return 2;
  }
  try {
    using clock = std::chrono::steady_clock;
    const finst::io::PcdSequence seq(argv[1]);
    std::map<std::string, Row> rows;
    std::vector<std::string> order;
    std::array<double, kMethods.size()> ms{};
    for (std::size_t i = 0; i < seq.size(); ++i) {
      const auto frame = seq.read<pcl::PointXYZRGBA>(i);
      if (!frame.has_truth) throw finst::io::Error(seq.path(i).string() + ": no label field");
      std::vector<std::uint32_t> object(frame.truth.size());
      for (std::size_t p = 0; p < object.size(); ++p) object[p] = frame.truth[p] / 10 >= 2 ? frame.truth[p] / 10 : 0;
      std::array<std::vector<std::uint32_t>, kMethods.size()> labels;
      for (std::size_t m = 0; m < 2; ++m) {
        finst::FrontEndParams params;
        params.segmentation = m == 0 ? finst::Segmentation::euclidean : finst::Segmentation::convex;
        finst::LocationFrontEnd front_end(params);  // every frame on its own
        const auto t0 = clock::now();
        const auto result = front_end.process(*frame.cloud);
        const auto t1 = clock::now();
        ms[m] += finst::detail::ms_between(t0, t1);
        labels[m] = result.labels;
        if (m == 0) {
          labels[2] = finst::testing::lccp_labels(*frame.cloud, result);
          ms[2] += finst::detail::ms_between(t1, clock::now()) + finst::detail::ms_between(t0, t1);
        }
      }
      const std::string cat = category(i);
      if (!rows.count(cat)) order.push_back(cat);
      Row& row = rows[cat];
      ++row.frames;
      for (std::size_t m = 0; m < kMethods.size(); ++m) row.score[m] += finst::eval::score_segmentation(object, labels[m]);
    }
    std::printf("correct / merged / split / missed of the truth objects\n\n| category | frames | objects |");
    for (const char* m : kMethods) std::printf(" %s |", m);
    std::printf("\n|---|---|---|");
    for (std::size_t m = 0; m < kMethods.size(); ++m) std::printf("---|");
    std::printf("\n");
    Row all;
    for (const auto& cat : order) {
      const Row& row = rows[cat];
      std::printf("| %s | %d | %d |", cat.c_str(), row.frames, row.score[0].objects);
      for (const auto& s : row.score) print_cell(s);
      std::printf("\n");
      all.frames += row.frames;
      for (std::size_t m = 0; m < kMethods.size(); ++m) all.score[m] += row.score[m];
    }
    std::printf("| all | %d | %d |", all.frames, all.score[0].objects);
    for (const auto& s : all.score) print_cell(s);
    std::printf("\n\nmean ms per frame (one fresh front end per frame; LCCP includes the front end it starts from):");
    for (std::size_t m = 0; m < kMethods.size(); ++m)
      std::printf(" %s %.1f", kMethods[m], ms[m] / static_cast<double>(std::max<std::size_t>(1, seq.size())));
    std::printf("\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finst_mosd_segmentation: %s\n", e.what());
    return 1;
  }
  return 0;
}
