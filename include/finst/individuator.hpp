// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The pipeline of the paper's Fig. 3, one cloud per frame: individuation by
// location (the front end) → rectification (the proposed method) or
// individuation by feature (the feature-only baseline) → object indexing
// (IMFT) → a persistent object ID for every input point. The Individuator only
// composes the stages. One per camera stream; no global state: several may
// run in parallel threads. No PCL header: any cloud type whose points have
// x, y, z works (a pcl::PointCloud, a std::vector of points).
#pragma once

#include "finst/config.hpp"
#include "finst/imft.hpp"
#include "finst/location_front_end.hpp"
#include "finst/rectification.hpp"
#include "finst/timing.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>
#include <vector>

namespace finst {

/// What happened to an object this frame.
enum class ObjectState {
  new_object,  ///< a new track
  tracked,     ///< its track continues from the last frame
  reappeared,  ///< its track continues from an earlier frame (or from memory)
  glimpsed,    ///< mostly hidden: what shows of it is too little to track (a Glimpse); labelled with its ID, not tracked this frame
};

inline const char* to_string(ObjectState s) {
  switch (s) {
    case ObjectState::new_object: return "new";
    case ObjectState::tracked: return "tracked";
    case ObjectState::reappeared: return "reappeared";
    case ObjectState::glimpsed: return "glimpsed";
  }
  return "?";
}

struct TrackedObject {
  std::uint32_t id = 0;            ///< the track ID, ≥ 1, never reused in a sequence (of fewer than 2^32 tracks)
  Gaussian<double, 3> gaussian;    ///< of the object's voxels
  std::vector<int> points;         ///< input point indices, ascending
  ObjectState state = ObjectState::new_object;
  Rectified rectified = Rectified::none;
};

struct StageTimings {
  double front_end_ms = 0, rectification_ms = 0, tracking_ms = 0, total_ms = 0;
  FrontEndTimings front_end;  ///< the front end's steps
};

struct FrameResult {
  /// One label per input point, in input order (a label image for an
  /// organized cloud): 0 = background (table, outside the workspace, no depth,
  /// clutter), otherwise the track ID of the object the point belongs to.
  std::vector<std::uint32_t> labels;
  std::vector<TrackedObject> objects;   ///< this frame's objects, largest first
  std::vector<std::uint32_t> occluded;  ///< live tracks not seen this frame
  GraphDecision graph;                  ///< proposed method: the ambiguity graph's classification
  StageTimings timings;
};

/// What an Individuator holds between frames. Bounded by the scene, not by
/// the length of the stream: ended tracks and the models of objects no longer
/// remembered are freed.
struct IndividuatorState {
  std::size_t window_observations = 0;  ///< observations in the tracker's window (W frames)
  std::size_t remembered_objects = 0;   ///< objects the ambiguity graph knows from earlier frames
  std::size_t remembered_voxels = 0;    ///< their voxels kept for fitting models
  std::size_t model_components = 0;     ///< GMM components of their fitted models
  std::size_t pose_hypotheses = 0;      ///< their pose filters' hypotheses
};

namespace detail {
template <typename T>
struct is_shared_ptr : std::false_type {};
template <typename T>
struct is_shared_ptr<std::shared_ptr<T>> : std::true_type {};
}  // namespace detail

/// The IDs `ids` of a frame's objects (as the tracker gave them), where
/// `continued[k]` is the ID of the remembered object rectification says
/// object k continues (0: none, it is new): two objects each holding the
/// ID the other continues exchange them (ImftParams::keep_continuations).
/// A new object holding a continued ID keeps it (a split that gave its
/// owner's ID to a sliver and made the rest new: the tracker is right) —
/// unless the object continuing it is seen whole (`whole[k]`, where given:
/// it holds at least half the fullest recent view of the object it
/// continues): then that one takes it, and the new one its ID (the tracker
/// gave a box's ID to a sliver cut off it, and the box a sliver's).
/// Returns the positions whose ID changed, in the order they changed.
inline std::vector<std::size_t> keep_continued_ids(std::vector<std::uint32_t>& ids, const std::vector<std::uint32_t>& continued,
                                                   const std::vector<char>& whole = {}) {
  if (continued.size() != ids.size()) throw std::invalid_argument("finst::keep_continued_ids: one continued ID per object");
  if (!whole.empty() && whole.size() != ids.size()) throw std::invalid_argument("finst::keep_continued_ids: one whole flag per object");
  std::vector<std::size_t> changed;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const std::uint32_t want = continued[k];
    if (want == 0 || want == ids[k]) continue;
    const auto holder = std::find(ids.begin(), ids.end(), want);
    if (holder == ids.end()) continue;
    const auto j = static_cast<std::size_t>(holder - ids.begin());
    if (continued[j] != ids[k] && !(continued[j] == 0 && !whole.empty() && whole[k])) continue;
    std::swap(ids[k], ids[j]);
    changed.push_back(k), changed.push_back(j);
  }
  return changed;
}

/// `PointT`: the point type of the clouds it is fed (x, y, z as floats).
template <typename PointT>
class Individuator {
 public:
  /// Throws std::invalid_argument for absurd parameters.
  explicit Individuator(IndividuatorConfig config = {})
      : config_((config.validate(), std::move(config))),
        front_end_(config_.front_end, config_.sensor),
        rectifier_(config_.rectification, config_.sensor),
        feature_only_(config_.rectification),
        tracker_(config_.tracker) {}

  const IndividuatorConfig& config() const { return config_; }

  /// Individuates one frame: a cloud of PointT (size() and operator[]), or a
  /// shared pointer to one (a pcl::PointCloud<PointT>::ConstPtr). Throws
  /// std::invalid_argument for a null pointer.
  template <typename Cloud>
  FrameResult process(const Cloud& cloud);

  /// What this instance holds between frames now.
  IndividuatorState state() const {
    const ObjectMemory& m = config_.method == Method::feature_only ? feature_only_.memory() : rectifier_.memory();
    return {tracker_.window_observations(), m.objects().size(), m.voxels(), m.model_components(), m.pose_hypotheses()};
  }

  /// Starts a new sequence: forgets the workspace centre found, the table,
  /// the tracks and the object models; IDs start again at 1.
  void reset() {
    front_end_.reset();
    rectifier_.reset();
    feature_only_.reset();
    tracker_.reset();
    alias_.clear();
  }

 private:
  // The middle box of Fig. 3, by method.
  template <typename Cloud>
  std::vector<Individual> individuate(const Cloud& cloud, FrontEndFrame& f, GraphDecision& decision) {
    switch (config_.method) {
      case Method::location_only: return as_individuals(f);
      case Method::proposed: return rectifier_.rectify(cloud, f, &decision, &glimpses_);
      case Method::feature_only: return feature_only_.individuate(cloud, f);
    }
    return {};
  }

  static std::vector<Gaussian<double, 3>> gaussians_of(const std::vector<Individual>& individuals) {
    std::vector<Gaussian<double, 3>> out;
    out.reserve(individuals.size());
    for (const auto& o : individuals) out.push_back(o.gaussian);
    return out;
  }

  // The IDs the tracker gave, as reported: a new track of an individual that
  // continues a remembered object (recalled after the tracker's window) is
  // that object's ID, unless another object of the frame holds it. Every
  // individual learns its ID for the memory.
  void identify(std::vector<Individual>& individuals, typename Imft<double>::Assignment& assignment) {
    std::unordered_map<std::uint32_t, std::uint32_t> live;
    const auto reported = [&](std::uint32_t track) {
      const auto it = alias_.find(track);
      return it == alias_.end() ? track : it->second;
    };
    std::vector<std::uint32_t> ids(individuals.size());
    for (std::size_t k = 0; k < individuals.size(); ++k) ids[k] = reported(assignment.ids[k]);
    // Two individuals the tracker gave the IDs of the objects each other
    // continues exchange them.
    if (config_.tracker.keep_continuations) {
      std::vector<std::uint32_t> continued(individuals.size(), 0);
      std::vector<char> whole(config_.tracker.whole_takes_from_new ? individuals.size() : 0, 0);
      for (std::size_t k = 0; k < individuals.size(); ++k) {
        const Individual& o = individuals[k];
        if (!o.born) continued[k] = o.id;
        if (!whole.empty() && !o.born && o.full)
          whole[k] = !partial_of(o.points.size(), *o.full);
      }
      for (const std::size_t k : keep_continued_ids(ids, continued, whole)) live[assignment.ids[k]] = ids[k];
    }
    for (std::size_t k = 0; k < individuals.size(); ++k) {
      const std::uint32_t want = individuals[k].id;
      if (assignment.kinds[k] != LinkKind::new_track || want == 0 || want == ids[k]) continue;
      if (std::find(ids.begin(), ids.end(), want) != ids.end()) continue;
      live[assignment.ids[k]] = want;
      ids[k] = want;
    }
    // The aliases of tracks still alive stay; an ended track's is dropped.
    for (std::size_t k = 0; k < individuals.size(); ++k) {
      const auto it = alias_.find(assignment.ids[k]);
      if (it != alias_.end()) live.emplace(it->first, it->second);
      assignment.ids[k] = individuals[k].id = ids[k];
    }
    for (auto& track : assignment.unseen) {
      const auto it = alias_.find(track);
      if (it != alias_.end()) live.emplace(it->first, it->second);
      track = reported(track);
    }
    auto& unseen = assignment.unseen;
    unseen.erase(std::remove_if(unseen.begin(), unseen.end(), [&](std::uint32_t id) { return std::find(ids.begin(), ids.end(), id) != ids.end(); }),
                 unseen.end());
    std::sort(unseen.begin(), unseen.end());
    alias_ = std::move(live);
  }

  // Every input point the ID of its object, and the points of a glimpse the
  // glimpsed object's ID where no object of the frame holds it (the object
  // then reported as glimpsed); the objects largest first.
  static void label(std::size_t points, std::vector<Individual>& individuals, const typename Imft<double>::Assignment& assignment,
                    std::vector<Glimpse>& glimpses, FrameResult& r) {
    r.labels.assign(points, 0);
    for (std::size_t k = 0; k < individuals.size(); ++k) {
      const std::uint32_t id = assignment.ids[k];
      const LinkKind kind = assignment.kinds[k];
      for (const int i : individuals[k].points) r.labels[static_cast<std::size_t>(i)] = id;
      r.objects.push_back(TrackedObject{id, individuals[k].gaussian, std::move(individuals[k].points),
                                        kind == LinkKind::new_track   ? ObjectState::new_object
                                        : kind == LinkKind::extension ? ObjectState::tracked
                                                                      : ObjectState::reappeared,
                                        individuals[k].rectified});
    }
    r.occluded = assignment.unseen;
    const auto held = [&](std::uint32_t id) {
      return std::any_of(r.objects.begin(), r.objects.end(), [id](const TrackedObject& o) { return o.id == id; });
    };
    for (auto& g : glimpses) {
      if (g.id == 0 || held(g.id)) continue;
      for (const int i : g.points) r.labels[static_cast<std::size_t>(i)] = g.id;
      r.occluded.erase(std::remove(r.occluded.begin(), r.occluded.end(), g.id), r.occluded.end());
      r.objects.push_back(TrackedObject{g.id, std::move(g.gaussian), std::move(g.points), ObjectState::glimpsed, Rectified::none});
    }
    glimpses.clear();
    std::sort(r.objects.begin(), r.objects.end(), [](const TrackedObject& a, const TrackedObject& b) {
      return a.points.size() != b.points.size() ? a.points.size() > b.points.size() : a.id < b.id;
    });
  }

  IndividuatorConfig config_;
  LocationFrontEnd front_end_;
  FrontEndFrame frame_;  // the front end's output, kept for its buffers only
  Rectifier rectifier_;
  FeatureOnly feature_only_;
  Imft<double> tracker_;
  std::unordered_map<std::uint32_t, std::uint32_t> alias_;  // tracker's track ID → reported ID (recalled objects)
  std::vector<Glimpse> glimpses_;  // the frame's, from rectification to the labels (kept for its buffer only)
};

// Defined outside the class, so not inline: an `extern template` of it (as in
// finst/pcl/individuator.hpp) keeps a translation unit from compiling it again.
template <typename PointT>
template <typename Cloud>
FrameResult Individuator<PointT>::process(const Cloud& cloud) {
  if constexpr (detail::is_shared_ptr<Cloud>::value) {
    if (!cloud) throw std::invalid_argument("finst::Individuator::process: null cloud");
    return process(*cloud);
  } else {
    static_assert(std::is_same_v<std::decay_t<decltype(cloud[0])>, PointT>, "a cloud of the Individuator's point type");
    const auto t0 = detail::Clock::now();
    FrontEndFrame& f = frame_;  // its buffers reused frame after frame
    front_end_.process(cloud, f);
    const auto t1 = detail::Clock::now();
    FrameResult r;
    std::vector<Individual> individuals = individuate(cloud, f, r.graph);
    const auto t2 = detail::Clock::now();
    auto assignment = tracker_.update(gaussians_of(individuals));
    identify(individuals, assignment);
    if (config_.method == Method::proposed) rectifier_.remember(individuals);
    if (config_.method == Method::feature_only) feature_only_.remember(individuals);
    label(cloud.size(), individuals, assignment, glimpses_, r);
    const auto t3 = detail::Clock::now();
    r.timings = {detail::ms_between(t0, t1), detail::ms_between(t1, t2), detail::ms_between(t2, t3), detail::ms_between(t0, t3), f.timings};
    return r;
  }
}

}  // namespace finst
