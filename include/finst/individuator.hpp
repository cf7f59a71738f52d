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
#include "finst/occlusion.hpp"
#include "finst/rectification.hpp"

#include <pcl/point_cloud.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace finst {

/// Which individuation strategy runs.
enum class Method {
  proposed,       ///< location + ambiguity graph + rectification by feature (the paper's method)
  location_only,  ///< Euclidean clustering + IMFT (the paper's individuation-by-location baseline)
  feature_only,   ///< every object registered and every voxel labelled by eq 10, every frame (the paper's baseline)
};

inline const char* to_string(Method m) {
  switch (m) {
    case Method::proposed: return "proposed";
    case Method::location_only: return "location";
    case Method::feature_only: return "feature";
  }
  return "?";
}

/// "proposed", "location" (or "location_only"), "feature" (or "feature_only");
/// throws std::invalid_argument otherwise.
inline Method parse_method(const std::string& name) {
  if (name == "proposed") return Method::proposed;
  if (name == "location" || name == "location_only") return Method::location_only;
  if (name == "feature" || name == "feature_only") return Method::feature_only;
  throw std::invalid_argument("unknown method '" + name + "' (available: proposed, location, feature)");
}

/// Every tunable of every stage, with the paper's defaults (docs/parameters.md).
struct IndividuatorConfig {
  Method method = Method::proposed;
  FrontEndParams front_end;            ///< workspace, voxel leaf, table plane, clustering
  RectificationParams rectification;  ///< ambiguity graph, GMMs, registration, pose filter
  ImftParams tracker;                  ///< window, weights
  /// Throws std::invalid_argument naming the absurd value.
  void validate() const {
    front_end.validate();
    rectification.validate();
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
    const auto ms = detail::ms_between;
    const auto t0 = clock::now();
    FrontEndFrame f = front_end_.process(cloud);
    const auto t1 = clock::now();
    std::vector<Object> objects;
    decision_ = GraphDecision{};
    if (config_.method != Method::location_only) {
      cloud_ = &cloud;
      voxel_of_point_.assign(cloud.size(), -1);
      for (std::size_t k = 0; k < f.voxels.points.size(); ++k) voxel_of_point_[static_cast<std::size_t>(f.voxels.points[k])] = f.voxels.voxel_of[k];
    }
    switch (config_.method) {
      case Method::location_only: objects = as_candidates(f); break;
      case Method::proposed: objects = rectify(f); break;
      case Method::feature_only: objects = by_feature(f); break;
    }
    const auto t2 = clock::now();
    std::vector<Gaussian<double, 3>> observations;
    observations.reserve(objects.size());
    for (const auto& o : objects) observations.push_back(o.gaussian);
    const auto assignment = tracker_.update(observations);
    FrameResult r;
    r.labels.assign(cloud.size(), 0);
    for (std::size_t k = 0; k < objects.size(); ++k) {
      const std::uint32_t id = assignment.ids[k];
      const LinkKind kind = assignment.kinds[k];
      for (const int i : objects[k].points) r.labels[static_cast<std::size_t>(i)] = id;
      r.objects.push_back(TrackedObject{id, objects[k].gaussian, std::move(objects[k].points),
                                        kind == LinkKind::new_track   ? ObjectState::new_object
                                        : kind == LinkKind::extension ? ObjectState::tracked
                                                                      : ObjectState::reappeared,
                                        objects[k].rectified});
    }
    r.occluded = assignment.unseen;
    r.graph = decision_;
    if (config_.method != Method::location_only) {
      // This frame's objects, and those of earlier frames not seen in it for
      // a while (occluded): an object hidden under the hand must still be
      // known when the hand's segment swallows it.
      std::vector<Previous> next;
      for (std::size_t k = 0; k < objects.size(); ++k)
        next.push_back(Previous{objects[k].gaussian, std::move(objects[k].memory), 0, false, r.objects[k].points.size()});
      for (auto& old : previous_)
        if (!old.taken && old.unseen + 1 <= config_.rectification.keep_unobserved)
          next.push_back(Previous{std::move(old.gaussian), std::move(old.memory), old.unseen + 1, false, old.points});
      previous_ = std::move(next);
    }
    std::sort(r.objects.begin(), r.objects.end(), [](const TrackedObject& a, const TrackedObject& b) {
      return a.points.size() != b.points.size() ? a.points.size() > b.points.size() : a.id < b.id;
    });
    const auto t3 = clock::now();
    r.timings.front_end_ms = ms(t0, t1);
    r.timings.rectification_ms = ms(t1, t2);
    r.timings.tracking_ms = ms(t2, t3);
    r.timings.total_ms = ms(t0, t3);
    r.timings.front_end = f.timings;
    return r;
  }

  /// What this instance holds between frames now.
  IndividuatorState state() const {
    IndividuatorState s;
    s.window_observations = tracker_.window_observations();
    s.remembered_objects = previous_.size();
    for (const auto& p : previous_) {
      s.remembered_voxels += p.memory.clear_points.size();
      if (p.memory.track) {
        s.model_components += p.memory.track->model.size();
        s.pose_hypotheses += p.memory.track->hypotheses.size();
      }
    }
    return s;
  }

  /// Starts a new sequence: forgets the workspace centre found, the table,
  /// the tracks and the object models; IDs start again at 1.
  void reset() {
    front_end_.reset();
    tracker_.reset();
    previous_.clear();
  }

 private:
  // An object of this frame before its track ID is known.
  struct Object {
    Gaussian<double, 3> gaussian;
    std::vector<int> points;  // input indices, ascending
    Rectified rectified = Rectified::none;
    FeatureMemory memory;
  };
  // A true object of the last frame (O*_{k−1}).
  struct Previous {
    Gaussian<double, 3> gaussian;
    FeatureMemory memory;
    int unseen = 0;      // frames since it was last an object of a frame
    bool taken = false;  // this frame made an object of it
    std::size_t points = 0;  // input points it had then
  };

  std::vector<Eigen::Vector3f> centroids_of(const FrontEndFrame& f, const std::vector<int>& voxels) const {
    std::vector<Eigen::Vector3f> out;
    out.reserve(voxels.size());
    for (const int v : voxels) out.push_back(f.voxels.centroids[static_cast<std::size_t>(v)]);
    return out;
  }
  double eps() const { return static_cast<double>(config_.front_end.leaf) * config_.front_end.leaf / 12.0; }
  Gaussian<double, 3> gaussian_of(const std::vector<Eigen::Vector3f>& pts) const {
    return detail::fit_gaussian_by<double, 3>(pts.size(), [&](std::size_t k) -> const Eigen::Vector3f& { return pts[k]; }, eps());
  }
  Object clear_object(const FrontEndFrame& f, Segment& s, Rectified how, FeatureMemory memory) const {
    memory.observe_clear(centroids_of(f, s.voxels));
    return Object{std::move(s.gaussian), std::move(s.points), how, std::move(memory)};
  }

  // Location only: the candidates as they are.
  std::vector<Object> as_candidates(FrontEndFrame& f) const {
    std::vector<Object> out;
    for (auto& s : f.segments) out.push_back(Object{std::move(s.gaussian), std::move(s.points), Rectified::none, {}});
    return out;
  }

  // Splits the voxels `voxels` (and the input points `points` they and the
  // table band hold) among the objects `memories` by their features; outlier
  // voxels form new candidates. Appends the objects made to `out`.
  void split(FrontEndFrame& f, const std::vector<int>& voxels, const std::vector<int>& points, const std::vector<Previous*>& owners,
             std::vector<Object>& out) {
    std::vector<FeatureMemory*> memories;
    for (auto* p : owners) memories.push_back(&p->memory);
    sorted_voxels_ = voxels;
    std::sort(sorted_voxels_.begin(), sorted_voxels_.end());
    const auto pts = centroids_of(f, voxels);
    const Eigen::Vector3d up = f.table ? Eigen::Vector3d(f.table->normal.cast<double>()) : Eigen::Vector3d(Eigen::Vector3d::UnitZ());
    const std::vector<int> label = individuate_by_feature(
        memories, pts.size(), [&](std::size_t k) -> const Eigen::Vector3f& { return pts[k]; }, up, config_.rectification);
    // Voxel → part (memories' position), or part count + outlier cluster.
    const std::size_t parts = memories.size();
    std::vector<int> part_of_voxel(f.voxels.size(), -1);
    std::vector<std::vector<Eigen::Vector3f>> part_pts(parts);
    for (std::size_t k = 0; k < voxels.size(); ++k)
      if (label[k] >= 0) {
        part_of_voxel[static_cast<std::size_t>(voxels[k])] = label[k];
        part_pts[static_cast<std::size_t>(label[k])].push_back(pts[k]);
      }
    // Outlier voxels: clusters of them that are large and lie outside every
    // part's Gaussian are new candidates (an object no model knows, say one
    // lifted off a pile). The others join the part they touch (a chain of
    // neighbours within the clustering tolerance): the edges and newly seen
    // faces of an object its model explains poorly.
    std::vector<Eigen::Vector3f> outlier_pts;
    std::vector<int> outlier_voxels;
    for (std::size_t k = 0; k < voxels.size(); ++k)
      if (label[k] < 0) outlier_pts.push_back(pts[k]), outlier_voxels.push_back(voxels[k]);
    std::vector<std::optional<Gaussian<double, 3>>> part_gaussian(parts);
    for (std::size_t q = 0; q < parts; ++q)
      if (!part_pts[q].empty()) part_gaussian[q] = gaussian_of(part_pts[q]);
    ClusteringParams cp = config_.front_end.clustering;
    cp.min_size = 1;
    const Clusters outliers = euclidean_clusters(outlier_pts, cp);
    std::vector<std::vector<Eigen::Vector3f>> new_pts;
    const double inside2 = config_.rectification.inside_mahalanobis * config_.rectification.inside_mahalanobis;
    for (const auto& cluster : outliers.clusters) {
      if (cluster.size() < static_cast<std::size_t>(config_.rectification.min_new_voxels)) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const int k : cluster) mean += outlier_pts[static_cast<std::size_t>(k)].cast<double>();
      mean /= static_cast<double>(cluster.size());
      bool inside = false;
      for (const auto& g : part_gaussian) inside = inside || (g && g->mahalanobis_squared(mean) <= inside2);
      if (inside) continue;
      new_pts.emplace_back();
      for (const int k : cluster) {
        part_of_voxel[static_cast<std::size_t>(outlier_voxels[static_cast<std::size_t>(k)])] = static_cast<int>(parts + new_pts.size() - 1);
        new_pts.back().push_back(outlier_pts[static_cast<std::size_t>(k)]);
      }
    }
    while (attach_leftovers(f, voxels, part_of_voxel, part_pts, parts) > 0) {
    }
    const std::size_t total = parts + new_pts.size();
    std::vector<std::optional<Gaussian<double, 3>>> g(total);
    for (std::size_t q = 0; q < parts; ++q)
      if (!part_pts[q].empty()) g[q] = gaussian_of(part_pts[q]);
    for (std::size_t c = 0; c < new_pts.size(); ++c) g[parts + c] = gaussian_of(new_pts[c]);
    // Every input point: its voxel's part; band points (their voxel is none of
    // the segment's) to the part whose Gaussian is densest there.
    std::vector<std::vector<int>> part_points(total);
    for (const int i : points) {
      const int v = voxel_of_point_[static_cast<std::size_t>(i)];
      int q = v >= 0 ? part_of_voxel[static_cast<std::size_t>(v)] : -1;
      const bool in_segment = v >= 0 && std::binary_search(sorted_voxels_.begin(), sorted_voxels_.end(), v);
      if (q < 0 && !in_segment && v >= 0) {
        const auto& pt = (*cloud_)[static_cast<std::size_t>(i)];
        const Eigen::Vector3d x(pt.x, pt.y, pt.z);
        double best = -std::numeric_limits<double>::infinity();
        for (std::size_t p = 0; p < total; ++p)
          if (g[p]) {
            const double l = log_density(*g[p], x);
            if (l > best) best = l, q = static_cast<int>(p);
          }
      }
      if (q >= 0) part_points[static_cast<std::size_t>(q)].push_back(i);
    }
    for (std::size_t q = 0; q < total; ++q) {
      if (!g[q] || part_points[q].empty()) continue;  // occluded here
      if (q < parts) {
        out.push_back(Object{std::move(*g[q]), std::move(part_points[q]), Rectified::split, std::move(*memories[q])});
        owners[q]->taken = true;
      } else {
        FeatureMemory m;
        m.observe_clear(new_pts[q - parts]);
        out.push_back(Object{std::move(*g[q]), std::move(part_points[q]), Rectified::none, std::move(m)});
      }
    }
  }

  // One pass: every unlabelled voxel joins the part of the nearest labelled
  // voxel within the clustering tolerance. Returns how many joined.
  std::size_t attach_leftovers(const FrontEndFrame& f, const std::vector<int>& voxels, std::vector<int>& part_of_voxel,
                        std::vector<std::vector<Eigen::Vector3f>>& part_pts, std::size_t parts) const {
    const auto key = [](const Eigen::Vector3i& c) { return cell_key(c); };
    std::vector<std::pair<std::uint64_t, int>> labelled;
    std::vector<int> leftover;
    for (const int v : voxels) {
      const int q = part_of_voxel[static_cast<std::size_t>(v)];
      if (q >= 0 && q < static_cast<int>(parts)) labelled.emplace_back(key(f.voxels.cells[static_cast<std::size_t>(v)]), v);
      if (q < 0) leftover.push_back(v);
    }
    if (leftover.empty() || labelled.empty()) return 0;
    std::sort(labelled.begin(), labelled.end());
    const float tol = config_.front_end.clustering.tolerance;
    const int reach = static_cast<int>(std::ceil(tol / config_.front_end.leaf));
    std::vector<std::pair<int, int>> joins;  // (voxel, part), applied after the pass: no chains
    for (const int v : leftover) {
      const Eigen::Vector3i& c = f.voxels.cells[static_cast<std::size_t>(v)];
      const Eigen::Vector3f& x = f.voxels.centroids[static_cast<std::size_t>(v)];
      float best = tol * tol;
      int part = -1;
      for (int dz = -reach; dz <= reach; ++dz)
        for (int dy = -reach; dy <= reach; ++dy)
          for (int dx = -reach; dx <= reach; ++dx) {
            const std::uint64_t k = key(c + Eigen::Vector3i(dx, dy, dz));
            const auto it = std::lower_bound(labelled.begin(), labelled.end(), std::make_pair(k, -1));
            if (it == labelled.end() || it->first != k) continue;
            const float d2 = (f.voxels.centroids[static_cast<std::size_t>(it->second)] - x).squaredNorm();
            if (d2 <= best) best = d2, part = part_of_voxel[static_cast<std::size_t>(it->second)];
          }
      if (part >= 0) joins.emplace_back(v, part);
    }
    for (const auto& [v, q] : joins) {
      part_of_voxel[static_cast<std::size_t>(v)] = q;
      part_pts[static_cast<std::size_t>(q)].push_back(f.voxels.centroids[static_cast<std::size_t>(v)]);
    }
    return joins.size();
  }

  // Clusters of the object voxels no segment holds (too small to be one):
  // the fragments the ambiguity graph may give back to an object.
  std::vector<Segment> fragments_of(const FrontEndFrame& f) const {
    std::vector<char> in_segment(f.voxels.size(), 0);
    for (const auto& s : f.segments)
      for (const int v : s.voxels) in_segment[static_cast<std::size_t>(v)] = 1;
    std::vector<int> loose;
    for (const int v : f.object_voxels)
      if (!in_segment[static_cast<std::size_t>(v)]) loose.push_back(v);
    if (loose.empty()) return {};
    ClusteringParams cp = config_.front_end.clustering;
    cp.min_size = 1;
    cp.max_size = std::max<std::size_t>(config_.front_end.clustering.min_size, 2) - 1;
    const Clusters clusters = euclidean_clusters(centroids_of(f, loose), cp);
    std::vector<Segment> out;
    std::vector<int> fragment_of_voxel(f.voxels.size(), -1);
    for (const auto& cluster : clusters.clusters) {
      std::vector<int> voxels;
      for (const int k : cluster) {
        const int v = loose[static_cast<std::size_t>(k)];
        voxels.push_back(v);
        fragment_of_voxel[static_cast<std::size_t>(v)] = static_cast<int>(out.size());
      }
      Gaussian<double, 3> g = gaussian_of(centroids_of(f, voxels));
      out.push_back(Segment{std::move(voxels), {}, std::move(g)});
    }
    auto points = f.voxels.points_of_parts([&](std::size_t v) { return fragment_of_voxel[v]; }, out.size());
    for (std::size_t g = 0; g < out.size(); ++g) out[g].points = std::move(points[g]);
    return out;
  }

  // The proposed method: ambiguity graph against the last frame's true
  // objects, then merge the falsely separated, split the falsely merged.
  std::vector<Object> rectify(FrontEndFrame& f) {
    const std::size_t segments = f.segments.size();
    std::vector<Segment> fragments;
    if (config_.rectification.join_fragments && !previous_.empty()) fragments = fragments_of(f);
    std::vector<Gaussian<double, 3>> before, now;
    for (const auto& p : previous_) before.push_back(p.gaussian);
    for (const auto& s : f.segments) now.push_back(s.gaussian);
    for (const auto& s : fragments) now.push_back(s.gaussian);
    Ambiguity a = ambiguity_test(before, now, config_.rectification.graph);
    if (!fragments.empty()) {
      // A fragment its segment hides in part (the hand over what it holds) is not a part of it.
      const auto& vp = config_.front_end.band.viewpoint;
      const Eigen::Vector3f eye(vp[0], vp[1], vp[2]);
      std::vector<std::vector<Eigen::Vector3f>> heir_points(segments);
      const std::vector<int> joins = fold_fragments(a, segments, [&](std::size_t g, int c) {
        auto& front = heir_points[static_cast<std::size_t>(c)];
        if (front.empty()) front = centroids_of(f, f.segments[static_cast<std::size_t>(c)].voxels);
        return !occludes(front, centroids_of(f, fragments[g].voxels), eye, config_.front_end.clustering.tolerance);
      });
      std::vector<bool> grown(segments, false);
      for (std::size_t g = 0; g < fragments.size(); ++g) {
        if (joins[g] < 0) continue;
        Segment& s = f.segments[static_cast<std::size_t>(joins[g])];
        s.voxels.insert(s.voxels.end(), fragments[g].voxels.begin(), fragments[g].voxels.end());
        const auto middle = s.points.insert(s.points.end(), fragments[g].points.begin(), fragments[g].points.end());
        std::inplace_merge(s.points.begin(), middle, s.points.end());
        grown[static_cast<std::size_t>(joins[g])] = true;
      }
      for (std::size_t c = 0; c < segments; ++c)
        if (grown[c]) f.segments[c].gaussian = gaussian_of(centroids_of(f, f.segments[c].voxels));
    }
    rescue_contained(
        before,
        [&](std::size_t c) { return c < segments ? centroids_of(f, f.segments[c].voxels) : std::vector<Eigen::Vector3f>{}; },
        config_.rectification.contain_mahalanobis, config_.rectification.min_part_voxels, a);
    decision_ = GraphDecision{};
    decision_.previous_objects = static_cast<int>(before.size());
    decision_.candidates = static_cast<int>(segments);
    for (std::size_t c = 0; c < segments; ++c) {
      const auto& cand = a.candidates[c];
      decision_.clear += cand.kind == CandidateKind::matched;
      decision_.new_objects += cand.kind == CandidateKind::new_object;
      decision_.separated_parts += cand.kind == CandidateKind::separated_part;
      decision_.falsely_merged += cand.kind == CandidateKind::merged;
    }
    for (std::size_t p = 0; p < a.separated.size(); ++p) {
      decision_.falsely_separated += !a.separated[p].empty();
      decision_.unobserved += a.unobserved[p];
    }
    std::vector<Object> out;
    std::vector<bool> used_previous(previous_.size(), false);
    for (std::size_t c = 0; c < f.segments.size(); ++c) {
      const auto& cand = a.candidates[c];
      switch (cand.kind) {
        case CandidateKind::new_object: out.push_back(clear_object(f, f.segments[c], Rectified::none, {})); break;
        case CandidateKind::matched: {
          Previous& parent = previous_[static_cast<std::size_t>(cand.parent)];
          // A candidate that grew well beyond its one parent holds something
          // more (an object picked up from a pile, say): split it by the
          // parent's features; what the parent does not explain is new. One
          // that grew to many times its parent's points is the parent seen
          // more (uncovered), not split by a model of the sliver it was.
          const auto& rc = config_.rectification;
          if (kl_divergence(f.segments[c].gaussian, parent.gaussian) > rc.max_change_kl &&
              static_cast<double>(f.segments[c].points.size()) <= rc.max_split_growth * static_cast<double>(parent.points) &&
              !parent.memory.clear_points.empty()) {
            split(f, f.segments[c].voxels, f.segments[c].points, {&parent}, out);
          } else {
            parent.taken = true;
            out.push_back(clear_object(f, f.segments[c], Rectified::none, std::move(parent.memory)));
          }
          break;
        }
        case CandidateKind::separated_part: break;  // below, once per parent
        case CandidateKind::merged: {
          std::vector<Previous*> memories;
          for (const int p : cand.parts) memories.push_back(&previous_[static_cast<std::size_t>(p)]);
          split(f, f.segments[c].voxels, f.segments[c].points, std::move(memories), out);
          break;
        }
      }
    }
    // Falsely separated: one object of all its children, with the parent's memory.
    for (std::size_t p = 0; p < a.separated.size(); ++p) {
      const auto& children = a.separated[p];
      if (children.empty()) continue;
      std::vector<int> points;
      std::vector<Eigen::Vector3f> pts;
      for (const int c : children) {
        const auto& s = f.segments[static_cast<std::size_t>(c)];
        points.insert(points.end(), s.points.begin(), s.points.end());
        const auto cp = centroids_of(f, s.voxels);
        pts.insert(pts.end(), cp.begin(), cp.end());
      }
      std::sort(points.begin(), points.end());
      Gaussian<double, 3> whole = gaussian_of(pts);
      if (kl_divergence(whole, previous_[p].gaussian) <= config_.rectification.max_change_kl) {
        // The parts of an occluded object are not a clear view of it: its model stays.
        out.push_back(Object{std::move(whole), std::move(points), Rectified::merged, std::move(previous_[p].memory)});
        previous_[p].taken = true;
        continue;
      }
      // The parts together are no longer the object they came from (a pile
      // taken apart, an object lifted off another): they are individuals.
      // The child closest to the parent (eq 8) keeps its memory.
      int heir = children.front();
      for (const int c : children)
        if (a.arcs.down(static_cast<Eigen::Index>(p), c) < a.arcs.down(static_cast<Eigen::Index>(p), heir)) heir = c;
      for (const int c : children)
        out.push_back(clear_object(f, f.segments[static_cast<std::size_t>(c)], Rectified::none,
                                   c == heir ? std::move(previous_[p].memory) : FeatureMemory{}));
      previous_[p].taken = true;
    }
    return out;
  }

  // The feature-only method: every known object registered into all object
  // voxels and every voxel labelled by eq 10; clustering only seeds new
  // objects from the voxels no model explains; models refreshed each frame.
  std::vector<Object> by_feature(FrontEndFrame& f) {
    std::vector<Object> out;
    if (previous_.empty()) {
      out = as_candidates(f);
      for (std::size_t k = 0; k < out.size(); ++k) out[k].memory.observe_clear(centroids_of(f, f.segments[k].voxels));
      return out;
    }
    std::vector<Previous*> memories;
    for (auto& p : previous_) memories.push_back(&p);
    std::vector<int> points;
    for (const auto& s : f.segments) points.insert(points.end(), s.points.begin(), s.points.end());
    std::sort(points.begin(), points.end());
    split(f, f.object_voxels, points, memories, out);
    // Refresh every model from the voxels it was given (the model follows the object).
    for (auto& o : out) {
      if (!o.memory.track) continue;
      std::vector<Eigen::Vector3f> pts;
      // The object's voxels: those of its points (one entry per voxel).
      for (const int i : o.points) {
        const int v = voxel_of_point_[static_cast<std::size_t>(i)];
        if (v >= 0) pts.push_back(f.voxels.centroids[static_cast<std::size_t>(v)]);
      }
      std::sort(pts.begin(), pts.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
        return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
      });
      pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
      if (pts.size() < 3) continue;
      ModelTrack& t = *o.memory.track;
      const auto at = [&](std::size_t k) -> const Eigen::Vector3f& { return pts[k]; };
      GmmParams gp = config_.rectification.gmm;
      gp.max_iterations = 5;
      const RigidPose<double> pose = t.map().pose;
      t.model = refresh_gmm_by(t.model.transformed(pose.rotation, pose.translation), pts.size(), at, gp);
      t.hypotheses = {PoseHypothesis{}};
      t.reference_support = static_cast<double>(pts.size());
      o.memory.clear_points = std::move(pts);
    }
    return out;
  }

  IndividuatorConfig config_;
  GraphDecision decision_;  // of the frame in process()
  LocationFrontEnd front_end_;
  Imft<double> tracker_;
  std::vector<Previous> previous_;
  // This frame's cloud, the voxel of each of its points (−1: none), and
  // split()'s scratch: the sorted voxels of the segment it works on.
  const Cloud* cloud_ = nullptr;
  std::vector<int> voxel_of_point_;
  std::vector<int> sorted_voxels_;
};

}  // namespace finst
