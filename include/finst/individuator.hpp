// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The pipeline of the paper's Fig. 3, one cloud per frame: individuation by
// location (front end) → [rectification, with the proposed method] → object
// indexing (IMFT) → a persistent object ID for every input point.
// One Individuator per camera stream; no global state: several may run in
// parallel threads.
#pragma once

#include "finst/imft.hpp"
#include "finst/location_front_end.hpp"

#include <pcl/point_cloud.h>

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace finst {

/// Which individuation strategy runs. Only what works is listed.
enum class Method {
  location_only,  ///< Euclidean clustering + IMFT (the paper's individuation-by-location baseline)
};

inline const char* to_string(Method m) {
  switch (m) {
    case Method::location_only: return "location";
  }
  return "?";
}

/// "location" (or "location_only"); throws std::invalid_argument otherwise.
inline Method parse_method(const std::string& name) {
  if (name == "location" || name == "location_only") return Method::location_only;
  throw std::invalid_argument("unknown method '" + name + "' (available: location)");
}

/// Every tunable of every stage, with the paper's defaults (docs/parameters.md).
struct IndividuatorConfig {
  Method method = Method::location_only;
  FrontEndParams front_end;  ///< workspace, voxel leaf, table plane, clustering
  ImftParams tracker;        ///< window, weights
  /// Throws std::invalid_argument naming the absurd value.
  void validate() const {
    front_end.validate();
    tracker.validate();
  }
};

/// What happened to an object this frame.
enum class ObjectState { new_object, tracked, reappeared };

inline const char* to_string(ObjectState s) {
  switch (s) {
    case ObjectState::new_object: return "new";
    case ObjectState::tracked: return "tracked";
    case ObjectState::reappeared: return "reappeared";
  }
  return "?";
}

struct TrackedObject {
  std::uint32_t id = 0;            ///< the track ID, ≥ 1, never reused in a sequence
  Gaussian<double, 3> gaussian;    ///< of the object's voxels
  std::vector<int> points;         ///< input point indices, ascending
  ObjectState state = ObjectState::new_object;
};

struct StageTimings {
  double front_end_ms = 0, tracking_ms = 0, total_ms = 0;
  FrontEndTimings front_end;  ///< the front end's steps
};

struct FrameResult {
  /// One label per input point, in input order (a label image for an
  /// organized cloud): 0 = background (table, outside the workspace, no depth,
  /// clutter), otherwise the track ID of the object the point belongs to.
  std::vector<std::uint32_t> labels;
  std::vector<TrackedObject> objects;   ///< this frame's objects, largest first
  std::vector<std::uint32_t> occluded;  ///< live tracks not seen this frame
  StageTimings timings;
};

template <typename PointT>
class Individuator {
 public:
  using Cloud = pcl::PointCloud<PointT>;

  /// Throws std::invalid_argument for absurd parameters.
  explicit Individuator(IndividuatorConfig config = {})
      : config_((config.validate(), std::move(config))), front_end_(config_.front_end), tracker_(config_.tracker) {}

  const IndividuatorConfig& config() const { return config_; }

  /// Individuates one frame. Throws std::invalid_argument for a null cloud.
  FrameResult process(const typename Cloud::ConstPtr& cloud) {
    if (!cloud) throw std::invalid_argument("finst::Individuator::process: null cloud");
    return process(*cloud);
  }

  FrameResult process(const Cloud& cloud) {
    using clock = std::chrono::steady_clock;
    const auto ms = [](clock::time_point a, clock::time_point b) {
      return std::chrono::duration<double, std::milli>(b - a).count();
    };
    const auto t0 = clock::now();
    FrontEndFrame f = front_end_.process(cloud);
    const auto t1 = clock::now();
    std::vector<Gaussian<double, 3>> observations;
    observations.reserve(f.segments.size());
    for (const auto& s : f.segments) observations.push_back(s.gaussian);
    const auto assignment = tracker_.update(observations);
    FrameResult r;
    // The front end's labels are segment positions + 1: map them to track IDs in place.
    r.labels = std::move(f.labels);
    for (auto& l : r.labels)
      if (l != 0) l = assignment.ids[l - 1];
    for (std::size_t k = 0; k < f.segments.size(); ++k) {
      const std::uint32_t id = assignment.ids[k];
      const LinkKind kind = assignment.kinds[k];
      r.objects.push_back(TrackedObject{id, std::move(f.segments[k].gaussian), std::move(f.segments[k].points),
                                        kind == LinkKind::new_track   ? ObjectState::new_object
                                        : kind == LinkKind::extension ? ObjectState::tracked
                                                                      : ObjectState::reappeared});
    }
    r.occluded = assignment.unseen;
    const auto t2 = clock::now();
    r.timings.front_end_ms = ms(t0, t1);
    r.timings.tracking_ms = ms(t1, t2);
    r.timings.total_ms = ms(t0, t2);
    r.timings.front_end = f.timings;
    return r;
  }

  /// Starts a new sequence: forgets the workspace centre found, the table,
  /// the tracks; IDs start again at 1.
  void reset() {
    front_end_.reset();
    tracker_.reset();
  }

 private:
  IndividuatorConfig config_;
  LocationFrontEnd front_end_;
  Imft<double> tracker_;
};

}  // namespace finst
