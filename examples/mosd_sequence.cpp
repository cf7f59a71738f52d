// The real mOSD Kinect frames learn17-learn24 (one camera pose; boxes
// rearranged and stacked between frames) taken as a sequence: what the
// ambiguity graph decides frame by frame, and the PMOTA of the three methods.
//   build/release/examples/finst_mosd_sequence ../shared/data/mosd/learn [first (17)] [last (24)]
// Truth (SPEC §9): label / 10 is the object (≥ 2), 1-9 the table, 0 no depth.
#include <finst/eval/pmota.hpp>
#include <finst/pcl/individuator.hpp>
#include <finst/io/pcd_sequence.hpp>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: %s <mOSD learn folder> [first (17)] [last (24)]\n", argv[0]);
    return 2;
  }
  try {
    const finst::io::PcdSequence seq(argv[1]);
    const int first = argc > 2 ? std::atoi(argv[2]) : 17, last = argc > 3 ? std::atoi(argv[3]) : 24;
    const std::vector<finst::Method> methods = {finst::Method::proposed, finst::Method::location_only,
                                                finst::Method::feature_only};
    std::vector<std::unique_ptr<finst::Individuator<pcl::PointXYZRGBA>>> runs;
    std::vector<finst::eval::PmotaAccumulator> scores(methods.size());
    for (const auto m : methods) {
      finst::IndividuatorConfig config;
      config.method = m;
      runs.push_back(std::make_unique<finst::Individuator<pcl::PointXYZRGBA>>(config));
    }
    std::printf("| frame | truth objects | graph: previous / candidates | clear | new | unobserved | falsely separated "
                "(parts) | falsely merged | proposed: objects, PMOTA | location: objects, PMOTA | feature: objects, "
                "PMOTA |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int n = first; n <= last; ++n) {
      std::size_t index = seq.size();
      for (std::size_t i = 0; i < seq.size(); ++i)
        if (seq.path(i).filename() == "learn" + std::to_string(n) + ".pcd") index = i;
      if (index == seq.size()) throw finst::io::Error(std::string(argv[1]) + ": no learn" + std::to_string(n) + ".pcd");
      const auto frame = seq.read<pcl::PointXYZRGBA>(index);
      if (!frame.has_truth) throw finst::io::Error(seq.path(index).string() + ": no label field");
      std::vector<std::uint32_t> truth(frame.truth.size());
      std::vector<bool> present(1024, false);
      int objects = 0;
      for (std::size_t p = 0; p < truth.size(); ++p) {
        truth[p] = frame.truth[p] / 10 >= 2 ? frame.truth[p] / 10 : 0;
        if (truth[p] < present.size() && truth[p] && !present[truth[p]]) present[truth[p]] = true, ++objects;
      }
      std::string row = "| learn" + std::to_string(n) + " | " + std::to_string(objects);
      for (std::size_t m = 0; m < methods.size(); ++m) {
        const finst::FrameResult r = runs[m]->process(frame.cloud);
        const double pmota = scores[m].add_frame(truth, r.labels).pmota;
        if (m == 0) {
          const finst::GraphDecision& g = r.graph;
          char cells[160];
          std::snprintf(cells, sizeof cells, " | %d / %d | %d | %d | %d | %d (%d) | %d", g.previous_objects, g.candidates,
                        g.clear, g.new_objects, g.unobserved, g.falsely_separated, g.separated_parts, g.falsely_merged);
          row += cells;
        }
        char cell[64];
        std::snprintf(cell, sizeof cell, " | %zu, %.3f", r.objects.size(), pmota);
        row += cell;
      }
      std::printf("%s |\n", row.c_str());
    }
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const auto s = scores[m].summary();
      std::printf("%s: PMOTA mean %.3f, pooled %.3f, ID switches %llu\n", finst::to_string(methods[m]), s.pmota_mean,
                  s.pmota_pooled, static_cast<unsigned long long>(s.totals.id_switches));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
  return 0;
}
