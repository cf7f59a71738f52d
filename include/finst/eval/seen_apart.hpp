// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The seen-apart ceiling: the labels of an ideal method that knows nothing
// of the objects in advance and learns each one the first time it is seen
// apart from the others — in a segment of its own. Objects that have only
// ever been seen together (a pile that is there from the first frame) are
// one individual to it, as they are to every method that starts from
// individuation by location; from the frame a group is seen in different
// segments it keeps its parts apart forever, and it never loses an ID.
// Scored with PMOTA, it bounds what such a method can reach on a sequence:
// the part of a target that no such method can meet. Independent of PCL.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

namespace finst::eval {

class SeenApart {
 public:
  /// `ignore_labels`: truth labels that are not objects (the hand).
  explicit SeenApart(std::vector<std::uint32_t> ignore_labels = {}) : ignored_(ignore_labels.begin(), ignore_labels.end()) {}

  /// Per point: `truth` (0 = background) and the segment a location-based
  /// individuation put it in (0 = none). Returns the ideal method's label
  /// per point: the representative (a truth label) of the object's group —
  /// for every point of an object known, in a segment or not — and 0 for
  /// background, ignored points and objects no segment has held yet.
  std::vector<std::uint32_t> label(const std::vector<std::uint32_t>& truth, const std::vector<std::uint32_t>& segment) {
    if (truth.size() != segment.size()) throw std::invalid_argument("finst::eval::SeenApart: one segment per truth label");
    // The segment that holds most of each visible object's points.
    std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> count;  // object → segment → points
    for (std::size_t k = 0; k < truth.size(); ++k)
      if (truth[k] != 0 && !ignored_.count(truth[k]) && segment[k] != 0) ++count[truth[k]][segment[k]];
    std::map<std::uint32_t, std::uint32_t> seen_in;  // object → segment
    for (const auto& [o, per] : count) {
      std::uint32_t best = 0;
      std::size_t most = 0;
      for (const auto& [s, n] : per)
        if (n > most) most = n, best = s;
      seen_in[o] = best;
    }
    // Objects seen for the first time join the group of a known object in
    // their segment; objects new together form a group of their own.
    std::map<std::uint32_t, std::uint32_t> fresh_group;  // segment → representative of a new group
    for (const auto& [o, s] : seen_in) {
      if (group_.count(o)) continue;
      std::uint32_t joined = 0;
      for (const auto& [other, t] : seen_in)
        if (t == s && group_.count(other) && other != o) joined = group_.at(other);
      if (joined == 0) {
        auto it = fresh_group.find(s);
        joined = it == fresh_group.end() ? (fresh_group[s] = o) : it->second;  // seen_in is ordered: the lowest label leads
      }
      group_[o] = joined;
    }
    // A group seen in several segments comes apart: the members in each
    // segment are a group; the representative keeps its own and the members
    // not in view.
    std::map<std::uint32_t, std::map<std::uint32_t, std::vector<std::uint32_t>>> parts;  // group → segment → members
    for (const auto& [o, s] : seen_in) parts[group_.at(o)][s].push_back(o);
    for (const auto& [rep, by_segment] : parts) {
      if (by_segment.size() < 2) continue;
      const auto home = seen_in.find(rep);
      for (const auto& [s, members] : by_segment) {
        if (home != seen_in.end() ? s == home->second : members.front() == by_segment.begin()->second.front()) continue;
        for (const std::uint32_t o : members) group_[o] = members.front();
      }
    }
    std::vector<std::uint32_t> out(truth.size(), 0);
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const auto it = group_.find(truth[k]);
      if (it != group_.end() && !ignored_.count(truth[k])) out[k] = it->second;
    }
    return out;
  }

 private:
  std::set<std::uint32_t> ignored_;
  std::map<std::uint32_t, std::uint32_t> group_;  // object → its group's representative
};

}  // namespace finst::eval
