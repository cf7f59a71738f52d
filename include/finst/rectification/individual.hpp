// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// What rectification hands on and what it keeps: an individual of this frame
// before the tracker gives it an ID, how rectification made it, what the
// ambiguity graph decided, and the memory of the last frames' true objects
// (O*_{k−1} of the paper, with their feature memories).
#pragma once

#include "finst/colour_signature.hpp"
#include "finst/gaussian.hpp"
#include "finst/location_front_end.hpp"
#include "finst/rectification/feature_memory.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace finst {

/// How rectification made an object this frame.
enum class Rectified {
  none,    ///< a candidate as the front end found it
  merged,  ///< the parts of a falsely separated object, merged
  split,   ///< cut out of a falsely merged segment by its features
};

inline const char* to_string(Rectified r) {
  switch (r) {
    case Rectified::none: return "none";
    case Rectified::merged: return "merged";
    case Rectified::split: return "split";
  }
  return "?";
}

/// A view of an object: its Gaussian and how many input points it had.
struct ObjectView {
  Gaussian<double, 3> gaussian;
  std::size_t points = 0;
  int age = 0;  ///< frames since it was the object's view
};

/// An object of this frame before its track ID is known.
struct Individual {
  Gaussian<double, 3> gaussian;
  std::vector<int> points;  ///< input indices, ascending
  Rectified rectified = Rectified::none;
  FeatureMemory memory;     ///< what the next frame knows of it
  ColourSignature colour;   ///< its points' colours (rectification.growth_chroma only)
  /// The ID of the remembered object it continues (0: none known). The
  /// Individuator gives an object recalled from memory this ID back.
  std::uint32_t id = 0;
  bool born = true;         ///< it continues no remembered object
  std::optional<ObjectView> full = std::nullopt;  ///< the fullest recent view of the object it continues (none: this one)
  std::optional<ObjectView> largest = std::nullopt;  ///< its largest recent view (RememberedObject::largest; none: this one)
  /// It reaches within piece_edge_margin of the workspace's boundary (with
  /// entry_remembered or edge_remembered: it, or an object it continues,
  /// once did): something that came in from outside, the arm. Found by
  /// rectification in every frame with either, else only in a frame where a
  /// piece may join.
  bool entered = false;
  bool colour_pending = false;  ///< its colours are refreshed once foreign voxels are given away (colours_after_foreign)
  /// Frames since the object it continues was born (0: born this frame).
  int age = 0;
  /// The ID of the object it was born a piece of, kept apart only because
  /// the arm was near (RectificationParams::held_piece_frames; 0: none).
  std::uint32_t piece_of = 0;
};

/// What shows of a remembered object that no individual of this frame
/// continues, where it is too little to be a segment or was left out of one
/// (a box's edge between the fingers that hold it, a sliver beside the box
/// in front of it): points of its colours within its Gaussian's reach
/// (RectificationParams::glimpse_mahalanobis). They carry its ID, and the
/// Individuator reports it as glimpsed; it is no individual of the frame
/// (neither the tracker nor the next frame's graph sees it), and the memory
/// of it stays as it was.
struct Glimpse {
  std::uint32_t id = 0;        ///< the remembered object's track ID
  std::vector<int> points;     ///< input indices, ascending
  Gaussian<double, 3> gaussian;  ///< of their voxels
};

/// A segment as a clear individual: its voxels are the memory it leaves.
inline Individual clear_individual(const FrontEndFrame& f, Segment& s, Rectified how, FeatureMemory memory) {
  memory.observe_clear(f.voxels.centroids_of(s.voxels));
  return Individual{std::move(s.gaussian), std::move(s.points), how, std::move(memory), {}};
}

/// The segments of a frame as they are (location only).
inline std::vector<Individual> as_individuals(FrontEndFrame& f) {
  std::vector<Individual> out;
  out.reserve(f.segments.size());
  for (auto& s : f.segments) out.push_back(Individual{std::move(s.gaussian), std::move(s.points), Rectified::none, {}, {}});
  return out;
}

/// What the ambiguity graph decided in a frame (the proposed method; all
/// zero with the other methods). On a sequence's first frame every candidate
/// is new: there are no previous objects.
struct GraphDecision {
  int previous_objects = 0;    ///< true objects of the last frame(s) in the graph
  int candidates = 0;          ///< this frame's segments
  int clear = 0;               ///< candidates matched one-to-one with a previous object
  int new_objects = 0;         ///< candidates without an arc
  int unobserved = 0;          ///< previous objects without an arc
  int falsely_separated = 0;   ///< previous objects seen as ≥ 2 candidates (merged back)
  int separated_parts = 0;     ///< the candidates those consist of
  int falsely_merged = 0;      ///< candidates holding ≥ 2 previous objects (split by feature)
};

/// A true object of an earlier frame.
struct RememberedObject {
  Gaussian<double, 3> gaussian;
  FeatureMemory memory;
  int unseen = 0;          ///< frames since it was last an object of a frame
  bool taken = false;      ///< this frame made an object of it
  std::size_t points = 0;  ///< input points it had then
  ColourSignature colour;  ///< its points' colours then (rectification.growth_chroma only)
  std::uint32_t id = 0;    ///< its track ID (0: not known)
  ObjectView full;         ///< its fullest recent view (ObjectMemory::remember)
  bool entered = false;    ///< it came in from the workspace's edge (Individual::entered)
  /// Its largest recent view: replaced only by a view of at least as many
  /// points, or when old (kLargestViewRule), so that it does not
  /// shrink with an object the hand covers a little more every frame.
  ObjectView largest;
  int age = 0;                 ///< frames since it was born (Individual::age)
  std::uint32_t piece_of = 0;  ///< Individual::piece_of
};

/// A view of an object that holds less than this share of its full view's
/// points is a partial one (the hand over it, a box set on it).
inline constexpr double kFullViewShare = 0.5;

/// Whether a view of `points` points is a partial view of `view` (kFullViewShare).
inline bool partial_of(std::size_t points, const ObjectView& view) {
  return static_cast<double>(points) < kFullViewShare * static_cast<double>(view.points);
}

/// When an object's view of this frame becomes its full view.
struct FullViewRule {
  /// It holds at least this share of the full view's points (0.5 =
  /// kFullViewShare: any view that is not partial, so that an object hidden
  /// a little more every frame walks its full view down with it) …
  double refresh_share = 0.5;
  /// … or the full view is older than this many frames (0: never too old).
  int max_age = 0;
};

/// The rule of an object's largest recent view: only a view of at least as
/// many points replaces it, or any view once it is 2 s (60 frames at 30 Hz) old.
inline constexpr FullViewRule kLargestViewRule{1.0, 60};

/// Individual `o` continues remembered object `parent`: its ID and full view.
inline void continue_object(Individual& o, const RememberedObject& parent) {
  o.id = parent.id;
  o.born = false;
  o.full = parent.full;
  o.largest = parent.largest;
  o.entered = o.entered || parent.entered;
  o.age = parent.age + 1;
  o.piece_of = parent.piece_of;
}

/// The true objects of the last frame, and those of earlier frames not seen
/// for at most `keep` frames: the last frame's first, then the older ones
/// (unseen ascending, unless parents_first put some of them ahead).
class ObjectMemory {
 public:
  std::vector<RememberedObject>& objects() { return objects_; }
  const std::vector<RememberedObject>& objects() const { return objects_; }
  bool empty() const { return objects_.empty(); }
  /// How many of the objects (a prefix) were unseen for at most `frames`
  /// frames (for `frames` > 0: before parents_first reordered them).
  std::size_t seen_within(int frames) const {
    std::size_t n = 0;
    while (n < objects_.size() && objects_[n].unseen <= frames) ++n;
    return n;
  }

  /// Puts the objects unseen for at most `frames` frames for which
  /// `eligible(o)` holds first (in their order; the others after them, in
  /// theirs) and returns how many there are: the parents of a frame's graph.
  template <typename Eligible>
  std::size_t parents_first(int frames, Eligible&& eligible) {
    const auto end = std::stable_partition(objects_.begin(), objects_.end(),
                                           [&](const RememberedObject& o) { return o.unseen <= frames && eligible(o); });
    return static_cast<std::size_t>(end - objects_.begin());
  }

  /// The frame is done: its individuals are the objects now (their feature
  /// memories are moved out, their Gaussians and point counts copied); the
  /// remembered objects no individual came from age by one frame.
  /// An individual's full view is its own view where `full_rule` says so,
  /// else the one of the object it continues, a frame older; its largest
  /// view likewise by `largest_rule`.
  void remember(std::vector<Individual>& individuals, int keep, const FullViewRule& full_rule = {},
                const FullViewRule& largest_rule = kLargestViewRule) {
    std::vector<RememberedObject> next;
    next.reserve(individuals.size() + objects_.size());
    const auto view_by = [](const Individual& o, const std::optional<ObjectView>& kept, const FullViewRule& rule) {
      ObjectView view{o.gaussian, o.points.size(), 0};
      if (kept && static_cast<double>(view.points) < rule.refresh_share * static_cast<double>(kept->points) &&
          (rule.max_age <= 0 || kept->age < rule.max_age)) {
        view = *kept;
        ++view.age;
      }
      return view;
    };
    for (auto& o : individuals) {
      ObjectView full = view_by(o, o.full, full_rule), largest = view_by(o, o.largest, largest_rule);
      next.push_back(RememberedObject{o.gaussian, std::move(o.memory), 0, false, o.points.size(), o.colour, o.id, std::move(full), o.entered,
                                      std::move(largest), o.age, o.piece_of});
    }
    for (auto& old : objects_)
      if (!old.taken && old.unseen + 1 <= keep) {
        next.push_back(std::move(old));
        next.back().unseen += 1;
      }
    objects_ = std::move(next);
  }
  void clear() { objects_.clear(); }

  /// Voxels, GMM components and pose hypotheses held.
  std::size_t voxels() const {
    std::size_t n = 0;
    for (const auto& p : objects_) n += p.memory.clear_points.size();
    return n;
  }
  std::size_t model_components() const {
    std::size_t n = 0;
    for (const auto& p : objects_) n += p.memory.track ? p.memory.track->model.size() : 0;
    return n;
  }
  std::size_t pose_hypotheses() const {
    std::size_t n = 0;
    for (const auto& p : objects_) n += p.memory.track ? p.memory.track->hypotheses.size() : 0;
    return n;
  }

 private:
  std::vector<RememberedObject> objects_;
};

}  // namespace finst
