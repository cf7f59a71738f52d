// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// PMOTA, point-level multiple object tracking accuracy (the paper's eq 11),
// exactly as SPEC §7 resolves it. Independent of PCL: labels in, scores out.
#pragma once

#include "finst/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace finst::eval {

struct PmotaOptions {
  /// Truth labels treated as background (0), e.g. the hand: their points are
  /// not counted, except as false positives when a matched track absorbs them.
  std::vector<std::uint32_t> ignore_labels;
  /// Count a wrong-ID point twice (as a miss and a false positive) instead of
  /// once as a mismatch. Off by default (SPEC §7).
  bool double_count_mismatches = false;
};

/// Error counts of one object, one frame or a whole sequence.
struct ErrorCounts {
  std::uint64_t truth_points = 0;
  std::uint64_t misses = 0;
  std::uint64_t mismatches = 0;
  std::uint64_t false_positives = 0;
  std::uint64_t id_switches = 0;
  ErrorCounts& operator+=(const ErrorCounts& o) {
    truth_points += o.truth_points;
    misses += o.misses;
    mismatches += o.mismatches;
    false_positives += o.false_positives;
    id_switches += o.id_switches;
    return *this;
  }
};

struct FrameScore {
  std::size_t frame = 0;
  ErrorCounts counts;
  std::size_t objects = 0;  ///< truth objects present
  /// 1 − errors / truth points; NaN in a frame without truth points.
  double pmota = std::numeric_limits<double>::quiet_NaN();
  std::map<std::uint32_t, std::uint32_t> matches;  ///< M_t: object → track
};

struct PmotaSummary {
  double pmota_mean = std::numeric_limits<double>::quiet_NaN();  ///< over frames with truth points
  double pmota_std = std::numeric_limits<double>::quiet_NaN();   ///< population std over those frames
  double pmota_pooled = std::numeric_limits<double>::quiet_NaN();  ///< over all points of all frames
  ErrorCounts totals;
  std::size_t frames = 0;
  std::size_t frames_scored = 0;  ///< frames with at least one truth point
  std::vector<FrameScore> per_frame;
  std::map<std::uint32_t, ErrorCounts> per_object;
};

/// Accumulates PMOTA frame by frame. Per frame t (SPEC §7):
///  1. overlaps C[i, h] = the number of points with truth i and hypothesis h (both ≠ 0);
///  2. correspondence M_t: an object keeps the track it was last matched to
///     while their overlap is > 0 and the track is still free (objects in
///     ascending ID order), the rest are matched by maximum total overlap
///     (Hungarian, pairs with C > 0 only);
///  3. per object i: misses (h = 0), mismatches (h ≠ 0, h ≠ M_t(i); and in a
///     frame where M_t(i) differs from the last track i was matched to — an ID
///     switch — also the points labelled M_t(i)), false positives (truth 0,
///     h = M_t(i)); points with truth 0 on unmatched tracks are not counted.
class PmotaAccumulator {
 public:
  explicit PmotaAccumulator(PmotaOptions options = {})
      : options_(std::move(options)), ignored_(options_.ignore_labels.begin(), options_.ignore_labels.end()) {}

  /// Scores one frame; `truth` and `hypothesis` hold one label per point.
  const FrameScore& add_frame(const std::vector<std::uint32_t>& truth, const std::vector<std::uint32_t>& hypothesis) {
    if (truth.size() != hypothesis.size()) {
      std::ostringstream msg;
      msg << "finst::eval::PmotaAccumulator: frame " << frames_.size() << " has " << truth.size()
          << " truth labels but " << hypothesis.size() << " result labels";
      throw std::invalid_argument(msg.str());
    }
    return add_frame(truth.data(), hypothesis.data(), truth.size());
  }

  const FrameScore& add_frame(const std::uint32_t* truth, const std::uint32_t* hypothesis, std::size_t n) {
    // Overlaps, per object and with the background.
    std::map<std::uint32_t, ObjectFrame> objects;
    std::map<std::uint32_t, std::uint64_t> background;  // track → #points with truth 0
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t g = ignored_.count(truth[k]) ? 0u : truth[k];
      const std::uint32_t h = hypothesis[k];
      if (g == 0) {
        if (h != 0) ++background[h];
        continue;
      }
      ObjectFrame& o = objects[g];
      ++o.points;
      if (h == 0)
        ++o.misses;
      else
        ++o.overlap[h];
    }

    // Correspondence: keep last matches that still overlap, then Hungarian.
    std::map<std::uint32_t, std::uint32_t> match;
    std::set<std::uint32_t> used;
    for (auto& [id, o] : objects) {
      const auto last = last_match_.find(id);
      if (last == last_match_.end()) continue;
      const auto ov = o.overlap.find(last->second);
      if (ov != o.overlap.end() && ov->second > 0 && !used.count(last->second)) {
        match[id] = last->second;
        used.insert(last->second);
      }
    }
    std::vector<std::uint32_t> free_objects, free_tracks;
    {
      std::set<std::uint32_t> tracks;
      for (const auto& [id, o] : objects) {
        if (match.count(id)) continue;
        free_objects.push_back(id);
        for (const auto& [h, c] : o.overlap)
          if (!used.count(h)) tracks.insert(h);
      }
      free_tracks.assign(tracks.begin(), tracks.end());
    }
    if (!free_objects.empty() && !free_tracks.empty()) {
      Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(free_objects.size()),
                                                   static_cast<Eigen::Index>(free_tracks.size()));
      for (std::size_t r = 0; r < free_objects.size(); ++r)
        for (std::size_t c = 0; c < free_tracks.size(); ++c) {
          const auto& ov = objects[free_objects[r]].overlap;
          const auto it = ov.find(free_tracks[c]);
          if (it != ov.end()) cost(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = -double(it->second);
        }
      const std::vector<int> assigned = min_cost_assignment(cost);
      for (std::size_t r = 0; r < free_objects.size(); ++r) {
        if (assigned[r] < 0) continue;
        const auto& ov = objects[free_objects[r]].overlap;
        const std::uint32_t h = free_tracks[static_cast<std::size_t>(assigned[r])];
        if (ov.count(h)) match[free_objects[r]] = h;  // C > 0 only
      }
    }

    // Errors.
    FrameScore score;
    score.frame = frames_.size();
    score.objects = objects.size();
    for (const auto& [id, o] : objects) {
      ErrorCounts e;
      e.truth_points = o.points;
      e.misses = o.misses;
      const auto m = match.find(id);
      std::uint64_t on_match = 0;
      if (m != match.end()) {
        on_match = o.overlap.at(m->second);
        const auto last = last_match_.find(id);
        if (last != last_match_.end() && last->second != m->second) {
          e.id_switches = 1;
          e.mismatches += on_match;
        }
        const auto bg = background.find(m->second);
        if (bg != background.end()) e.false_positives = bg->second;
        last_match_[id] = m->second;
      }
      for (const auto& [h, c] : o.overlap)
        if (m == match.end() || h != m->second) e.mismatches += c;
      score.counts += e;
      per_object_[id] += e;
    }
    score.matches = std::move(match);
    const std::uint64_t errors = score.counts.misses + score.counts.false_positives +
                                 (options_.double_count_mismatches ? 2 : 1) * score.counts.mismatches;
    if (score.counts.truth_points > 0)
      score.pmota = 1.0 - static_cast<double>(errors) / static_cast<double>(score.counts.truth_points);
    total_errors_ += errors;
    frames_.push_back(std::move(score));
    return frames_.back();
  }

  std::size_t frames() const { return frames_.size(); }

  PmotaSummary summary() const {
    PmotaSummary s;
    s.frames = frames_.size();
    s.per_frame = frames_;
    s.per_object = per_object_;
    double sum = 0;
    for (const auto& f : frames_) {
      s.totals += f.counts;
      if (std::isnan(f.pmota)) continue;
      ++s.frames_scored;
      sum += f.pmota;
    }
    if (s.frames_scored > 0) {
      s.pmota_mean = sum / static_cast<double>(s.frames_scored);
      double var = 0;
      for (const auto& f : frames_)
        if (!std::isnan(f.pmota)) var += (f.pmota - s.pmota_mean) * (f.pmota - s.pmota_mean);
      s.pmota_std = std::sqrt(var / static_cast<double>(s.frames_scored));
    }
    if (s.totals.truth_points > 0)
      s.pmota_pooled = 1.0 - static_cast<double>(total_errors_) / static_cast<double>(s.totals.truth_points);
    return s;
  }

 private:
  struct ObjectFrame {
    std::uint64_t points = 0;
    std::uint64_t misses = 0;
    std::map<std::uint32_t, std::uint64_t> overlap;  // track → #points
  };

  PmotaOptions options_;
  std::set<std::uint32_t> ignored_;
  std::map<std::uint32_t, std::uint32_t> last_match_;  // object → the track it was last matched to
  std::map<std::uint32_t, ErrorCounts> per_object_;
  std::vector<FrameScore> frames_;
  std::uint64_t total_errors_ = 0;
};

}  // namespace finst::eval
