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
  /// It reaches within piece_edge_margin of the workspace's boundary (with
  /// entry_remembered or edge_remembered: it, or an object it continues,
  /// once did): something that came in from outside, the arm. Found by
  /// rectification in every frame with either, else only in a frame where a
  /// piece may join.
  bool entered = false;
  bool colour_pending = false;  ///< its colours are refreshed once foreign voxels are given away (colours_after_foreign)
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
  ObjectView full;         ///< its fullest recent view: refreshed by views of at least kFullViewShare of it
  bool entered = false;    ///< it came in from the workspace's edge (Individual::entered)
};

/// An object's view replaces its full view when it holds at least this share
/// of the full view's points (a view losing more is a partial one: the hand
/// over it, a box set on it).
inline constexpr double kFullViewShare = 0.5;

/// Individual `o` continues remembered object `parent`: its ID and full view.
inline void continue_object(Individual& o, const RememberedObject& parent) {
  o.id = parent.id;
  o.born = false;
  o.full = parent.full;
  o.entered = o.entered || parent.entered;
}

/// The true objects of the last frame, and those of earlier frames not seen
/// for at most `keep` frames, newest first (unseen ascending).
class ObjectMemory {
 public:
  std::vector<RememberedObject>& objects() { return objects_; }
  const std::vector<RememberedObject>& objects() const { return objects_; }
  bool empty() const { return objects_.empty(); }
  /// How many of the objects (a prefix) were unseen for at most `frames` frames.
  std::size_t seen_within(int frames) const {
    std::size_t n = 0;
    while (n < objects_.size() && objects_[n].unseen <= frames) ++n;
    return n;
  }

  /// The frame is done: its individuals are the objects now (their feature
  /// memories are moved out, their Gaussians and point counts copied); the
  /// remembered objects no individual came from age by one frame.
  void remember(std::vector<Individual>& individuals, int keep) {
    std::vector<RememberedObject> next;
    next.reserve(individuals.size() + objects_.size());
    for (auto& o : individuals) {
      const ObjectView view{o.gaussian, o.points.size()};
      const bool partial = o.full && static_cast<double>(view.points) < kFullViewShare * static_cast<double>(o.full->points);
      next.push_back(RememberedObject{o.gaussian, std::move(o.memory), 0, false, o.points.size(), o.colour, o.id, partial ? *o.full : view, o.entered});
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
