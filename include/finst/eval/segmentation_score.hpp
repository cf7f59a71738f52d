// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// One frame's segmentation against its truth objects, object by object: the
// object's best segment is the one holding most of its points; it is
// *merged* when the object's points are below `share` (80 %) of that
// segment's points; otherwise *split* when two or more segments each hold at
// least `part` (20 %) of it; otherwise *correct* when its best segment holds
// at least `share` of it; otherwise *missed* (no segment holds enough of it).
// Independent of PCL and of how the segments were made.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <vector>

namespace finst::eval {

enum class ObjectOutcome { correct, merged, split, missed };

struct SegmentationScore {
  int objects = 0, correct = 0, merged = 0, split = 0, missed = 0;
  void add(ObjectOutcome o) {
    ++objects;
    (o == ObjectOutcome::correct ? correct : o == ObjectOutcome::merged ? merged : o == ObjectOutcome::split ? split : missed)++;
  }
  SegmentationScore& operator+=(const SegmentationScore& s) {
    objects += s.objects, correct += s.correct, merged += s.merged, split += s.split, missed += s.missed;
    return *this;
  }
};

/// Per point: `object` (0 = not an object) and `segment` (0 = in no
/// segment). Returns each object's outcome, by object.
inline std::map<std::uint32_t, ObjectOutcome> score_objects(const std::vector<std::uint32_t>& object,
                                                            const std::vector<std::uint32_t>& segment,
                                                            double share = 0.8, double part = 0.2) {
  if (object.size() != segment.size()) throw std::invalid_argument("finst::eval::score_objects: one segment per point");
  std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> overlap;  // object → segment → points
  std::map<std::uint32_t, std::size_t> object_size, segment_size;
  for (std::size_t k = 0; k < object.size(); ++k) {
    if (segment[k] != 0) ++segment_size[segment[k]];
    if (object[k] == 0) continue;
    ++object_size[object[k]];
    if (segment[k] != 0) ++overlap[object[k]][segment[k]];
  }
  std::map<std::uint32_t, ObjectOutcome> out;
  for (const auto& [o, size] : object_size) {
    std::uint32_t best = 0;
    std::size_t best_n = 0, parts = 0;
    const auto it = overlap.find(o);
    if (it != overlap.end())
      for (const auto& [s, n] : it->second) {
        if (n > best_n) best = s, best_n = n;
        if (static_cast<double>(n) >= part * static_cast<double>(size)) ++parts;
      }
    if (best != 0 && static_cast<double>(best_n) < share * static_cast<double>(segment_size[best]))
      out[o] = ObjectOutcome::merged;
    else if (parts >= 2)
      out[o] = ObjectOutcome::split;
    else if (best != 0 && static_cast<double>(best_n) >= share * static_cast<double>(size))
      out[o] = ObjectOutcome::correct;
    else
      out[o] = ObjectOutcome::missed;
  }
  return out;
}

/// The tally of score_objects.
inline SegmentationScore score_segmentation(const std::vector<std::uint32_t>& object, const std::vector<std::uint32_t>& segment,
                                            double share = 0.8, double part = 0.2) {
  SegmentationScore s;
  for (const auto& [o, outcome] : score_objects(object, segment, share, part)) s.add(outcome);
  return s;
}

}  // namespace finst::eval
