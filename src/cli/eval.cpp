// finst eval — PMOTA of a result sequence against the truth.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"
#include "scoring.hpp"

#include "finst/io/error.hpp"
#include "finst/io/output_folder.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <vector>

namespace finst::cli {
namespace fs = std::filesystem;

Runner add_eval(CLI::App& app) {
  struct Options {
    std::string truth, result, json, csv;
    std::vector<std::uint32_t> ignore;
    bool ignore_hand = false;
    bool double_count = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--truth", o->truth, "Folder of labelled truth frames (label field)")->required();
  app.add_option("--result", o->result, "Folder of labelled result frames, same count and order")->required();
  app.add_option("--ignore-label", o->ignore, "A truth label to treat as background (repeatable)");
  app.add_flag("--ignore-hand", o->ignore_hand, "Treat the hand of a finst sim sequence as background");
  app.add_flag("--double-count", o->double_count, "Count a wrong-ID point as a miss and a false positive");
  app.add_option("--json", o->json, "Write metrics.json here");
  app.add_option("--csv", o->csv, "Write per-frame scores here");
  return [o] {
    // Checked before scoring (minutes on long sequences), and never inside the inputs.
    for (const std::string* file : {&o->json, &o->csv})
      if (!file->empty()) io::check_output_file(*file, {o->truth, o->result});
    if (!o->json.empty() && !o->csv.empty() && fs::weakly_canonical(fs::absolute(o->json)) == fs::weakly_canonical(fs::absolute(o->csv)))
      throw io::Error(o->json + ": given as both --json and --csv");
    eval::PmotaOptions options;
    options.ignore_labels = o->ignore;
    if (o->ignore_hand) options.ignore_labels.push_back(hand_label_of(o->truth));
    options.double_count_mismatches = o->double_count;
    // A finst sim truth has a hand: the other reading too (with it scored, or not), in the same pass.
    std::vector<eval::PmotaOptions> readings{options};
    if (const auto hand = sim_hand_label(o->truth)) readings.push_back(other_reading(options, *hand, o->ignore_hand));
    auto scored = score_folders(o->truth, std::vector<fs::path>{o->result}, readings);
    const eval::PmotaSummary s = std::move(scored[0][0]);
    std::optional<eval::PmotaSummary> other;
    if (scored.size() > 1) other = std::move(scored[1][0]);
    const auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
    const auto reading = [&](const eval::PmotaSummary& r) {
      return nlohmann::json{{"pmota_mean", num(r.pmota_mean)},           {"pmota_std", num(r.pmota_std)},
                            {"pmota_pooled", num(r.pmota_pooled)},       {"misses", r.totals.misses},
                            {"false_positives", r.totals.false_positives}, {"mismatches", r.totals.mismatches},
                            {"id_switches", r.totals.id_switches}};
    };
    if (!o->json.empty()) {
      nlohmann::json per_frame = nlohmann::json::array();
      for (const auto& f : s.per_frame) per_frame.push_back(num(f.pmota));
      nlohmann::json j = {{"pmota_mean", num(s.pmota_mean)},
                          {"pmota_std", num(s.pmota_std)},
                          {"pmota_pooled", num(s.pmota_pooled)},
                          {"misses", s.totals.misses},
                          {"false_positives", s.totals.false_positives},
                          {"mismatches", s.totals.mismatches},
                          {"id_switches", s.totals.id_switches},
                          {"frames", s.frames},
                          {"frames_scored", s.frames_scored},
                          {"truth_points", s.totals.truth_points},
                          {"per_frame_pmota", per_frame}};
      if (other) {
        j["hand_scored"] = reading(o->ignore_hand ? *other : s);
        j["hand_not_scored"] = reading(o->ignore_hand ? s : *other);
      }
      std::ofstream out(o->json);
      out << j.dump(2) << '\n';
      if (!out) throw io::Error(o->json + ": cannot write");
    }
    if (!o->csv.empty()) {
      std::ofstream out(o->csv);
      out << "frame,pmota,truth_points,misses,mismatches,false_positives,id_switches,objects\n";
      for (const auto& f : s.per_frame) {
        char line[256];
        std::snprintf(line, sizeof line, "%zu,%.9f,%llu,%llu,%llu,%llu,%llu,%zu\n", f.frame, f.pmota,
                      static_cast<unsigned long long>(f.counts.truth_points),
                      static_cast<unsigned long long>(f.counts.misses),
                      static_cast<unsigned long long>(f.counts.mismatches),
                      static_cast<unsigned long long>(f.counts.false_positives),
                      static_cast<unsigned long long>(f.counts.id_switches), f.objects);
        out << line;
      }
      if (!out) throw io::Error(o->csv + ": cannot write");
    }
    std::printf("PMOTA mean %.4f std %.4f pooled %.4f over %zu frames (%zu scored); misses %llu, mismatches %llu, "
                "false positives %llu, ID switches %llu\n",
                s.pmota_mean, s.pmota_std, s.pmota_pooled, s.frames, s.frames_scored,
                static_cast<unsigned long long>(s.totals.misses), static_cast<unsigned long long>(s.totals.mismatches),
                static_cast<unsigned long long>(s.totals.false_positives),
                static_cast<unsigned long long>(s.totals.id_switches));
    if (other)
      std::printf("with the hand %s: PMOTA mean %.4f std %.4f pooled %.4f; ID switches %llu\n", o->ignore_hand ? "scored" : "not scored",
                  other->pmota_mean, other->pmota_std, other->pmota_pooled, static_cast<unsigned long long>(other->totals.id_switches));
    return 0;
  };
}

}  // namespace finst::cli
