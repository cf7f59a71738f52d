// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Individuation by location (the paper's Fig. 3, first box; SPEC §1): crop to
// the workspace, voxel grid, table removal, Euclidean clustering, and one
// Gaussian per segment, with every segment's input points kept so that labels
// reach every input point. One instance per camera stream: it remembers the
// workspace centre and the table plane between frames.
#pragma once

#include "finst/convex_segmentation.hpp"
#include "finst/euclidean_clustering.hpp"
#include "finst/footprint.hpp"
#include "finst/occlusion_bridges.hpp"
#include "finst/stack_cuts.hpp"
#include "finst/gaussian.hpp"
#include "finst/preprocess.hpp"
#include "finst/sensor.hpp"
#include "finst/timing.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace finst {

namespace detail {
/// Whether points of type P carry colour (r, g, b members, as PCL's RGB types).
template <typename P, typename = void>
struct has_rgb : std::false_type {};
template <typename P>
struct has_rgb<P, std::void_t<decltype(std::declval<const P&>().r), decltype(std::declval<const P&>().g),
                              decltype(std::declval<const P&>().b)>> : std::true_type {};
template <typename P>
constexpr bool has_rgb_v = has_rgb<P>::value;
}  // namespace detail

/// The table band: removing every point within the plane threshold also
/// removes the lowest centimetre of every object standing on the table. Band
/// points next to a segment (within the clustering tolerance of one of its
/// voxels) are given back to it when they stand clearly above the table
/// (`height_margin`), or when their camera ray (from SensorParams::viewpoint)
/// meets the table inside the segment's footprint — the bottom of its side
/// faces, whatever their measured height (depth noise moves a point along its ray, not across it: a face
/// point measured below the plane still has its ray end under the object, a
/// table point in front of a face still has its ray end in front of it). The
/// footprint is the convex hull of the segment's voxels projected on the table
/// with its outward bias removed (`fit_footprint`: `edge_band`,
/// `edge_merge_deg`), grown by `footprint_margin`.
struct BandRecovery {
  bool enabled = true;
  float height_margin = 0.005f;     ///< [m] ~2.5σ of the depth noise at 1 m
  float footprint_margin = 0.0f;    ///< [m] grows the footprint (negative: shrinks it)
  float edge_band = 0.004f;         ///< [m] voxels this far inside a footprint side place it
  float edge_merge_deg = 10.0f;     ///< [deg] hull edges turning less than this are one side
  void validate() const {
    if (!(height_margin >= 0) || !std::isfinite(height_margin))
      throw std::invalid_argument("finst::BandRecovery: height_margin must be finite and >= 0");
    if (!std::isfinite(footprint_margin) || std::abs(footprint_margin) > 0.05f)
      throw std::invalid_argument("finst::BandRecovery: footprint_margin must be within ±0.05 m");
    if (!(edge_band >= 0) || !std::isfinite(edge_band))
      throw std::invalid_argument("finst::BandRecovery: edge_band must be finite and >= 0");
    if (!(edge_merge_deg >= 0 && edge_merge_deg < 90))
      throw std::invalid_argument("finst::BandRecovery: edge_merge_deg must be in [0, 90)");
  }
};

/// How the voxels above the table become segments.
enum class Segmentation {
  euclidean,  ///< connected components within the clustering tolerance (the paper's, PCL's)
  convex,     ///< those components cut at their concave creases (convex_segmentation.hpp)
};

inline const char* to_string(Segmentation s) { return s == Segmentation::convex ? "convex" : "euclidean"; }

/// "euclidean" or "convex"; throws std::invalid_argument otherwise.
inline Segmentation parse_segmentation(const std::string& name) {
  if (name == "euclidean") return Segmentation::euclidean;
  if (name == "convex") return Segmentation::convex;
  throw std::invalid_argument("unknown segmentation '" + name + "' (available: euclidean, convex)");
}

struct FrontEndParams {
  Workspace workspace;
  float leaf = 0.01f;  ///< [m] voxel size (the paper: 10 mm)
  PlaneParams plane;
  Segmentation segmentation = Segmentation::euclidean;
  ClusteringParams clustering;
  ConvexParams convex;  ///< used by Segmentation::convex
  OcclusionJoin occlusion;  ///< used by Segmentation::convex: regions seen apart behind a nearer object joined
  StackCut stacks;          ///< used by Segmentation::convex: a stack seen as one region cut at its ledge
  BandRecovery band;
  void validate() const {
    workspace.validate();
    if (!(leaf > 0) || !std::isfinite(leaf)) throw std::invalid_argument("finst::FrontEndParams: leaf must be > 0");
    plane.validate();
    if (segmentation != Segmentation::euclidean && segmentation != Segmentation::convex)
      throw std::invalid_argument("finst::FrontEndParams: unknown segmentation");
    clustering.validate();
    convex.validate();
    occlusion.validate();
    stacks.validate();
    band.validate();
  }
};



/// The Gaussian of the voxels `voxels` of `grid`: of their centroids, plus
/// voxel_variance(leaf)·I (SPEC §2) — a segment's, a fragment's, an object's.
inline Gaussian<double, 3> gaussian_of_voxels(const VoxelGrid& grid, const std::vector<int>& voxels) {
  return detail::fit_gaussian_by<double, 3>(
      voxels.size(), [&](std::size_t k) -> const Eigen::Vector3f& { return grid.centroids[static_cast<std::size_t>(voxels[k])]; },
      voxel_variance(grid.leaf));
}

/// One candidate object of a frame (a member of O_k in the paper).
struct Segment {
  std::vector<int> voxels;  ///< into FrontEndFrame::voxels
  std::vector<int> points;  ///< input point indices, ascending
  Gaussian<double, 3> gaussian;  ///< of the voxel centroids, + leaf²/12·I
};

/// Milliseconds per step of one frame.
struct FrontEndTimings {
  double workspace_ms = 0;  ///< finding the workspace centre (first frame only)
  double voxel_ms = 0;      ///< crop to the workspace and voxel grid, one pass
  double plane_ms = 0;      ///< table plane and the voxels above it
  double cluster_ms = 0;    ///< Euclidean clustering (and, by shape, the normals and convex regions)
  double segment_ms = 0;    ///< Gaussians and the labels of every input point
  double total_ms = 0;
};


struct FrontEndFrame {
  Workspace workspace;         ///< the crop the points were taken from (its centre set, unless a box)
  VoxelGrid voxels;            ///< of the cropped points
  ClusteringParams clustering;  ///< how the segments were found: a segment is at least min_size voxels, apart from the others by the tolerance
  std::optional<Plane> table;  ///< none when no table is in view
  bool table_reused = false;   ///< last frame's plane was refitted instead of a new RANSAC
  std::vector<int> object_voxels;  ///< voxels above the table band
  std::vector<Segment> segments;   ///< largest first
  std::vector<std::uint32_t> labels;  ///< per input point: segment position + 1, 0 = background
  FrontEndTimings timings;
};

class LocationFrontEnd {
 public:
  /// Throws std::invalid_argument for absurd parameters.
  explicit LocationFrontEnd(FrontEndParams params = {}, SensorParams sensor = {})
      : params_(std::move(params)), sensor_(sensor) {
    params_.validate();
    sensor_.validate();
  }

  const FrontEndParams& params() const { return params_; }
  /// The workspace centre in use (found from the first frame unless given).
  const std::optional<Eigen::Vector3f>& workspace_centre() const { return centre_; }
  /// Forgets the workspace centre found and the table plane: a new sequence.
  void reset() {
    centre_ = params_.workspace.centre;
    table_.reset();
    table_inliers_ = 0;
  }

  /// Processes one frame: any cloud whose points have x, y, z (organized or
  /// not; NaN points are background).
  template <typename Cloud>
  FrontEndFrame process(const Cloud& cloud) {
    FrontEndFrame f;
    process(cloud, f);
    return f;
  }

  /// The same into `f`, every field of it overwritten and its buffers reused:
  /// a stream that passes the same frame each time allocates no voxel grid
  /// or label array once they have grown to the frames' size.
  template <typename Cloud>
  void process(const Cloud& cloud, FrontEndFrame& f);

 private:
  // The Euclidean clusters (positions into f.object_voxels) cut by shape,
  // and joined again by colour where the cloud has it.
  template <typename Cloud>
  std::vector<std::vector<int>> shape_regions(const Cloud& cloud, const FrontEndFrame& f,
                                              const std::vector<std::vector<int>>& clusters) {
    const ConvexParams& p = params_.convex;
    const VoxelNeighbours index(f.voxels, f.object_voxels, [](std::size_t) { return true; });  // one for every step
    const int reach = cells_within(params_.clustering.tolerance, params_.leaf);
    // The table's normal: up, for the stacking test of crease-less colour
    // boundaries and the stack cut (zero: no table, neither).
    const Eigen::Vector3f up = f.table ? f.table->normal : Eigen::Vector3f::Zero();
    // The last two steps, the same for every cloud: stacks cut at their
    // ledge, then regions seen apart behind a nearer object joined.
    const auto cut_and_join = [&](std::vector<std::vector<int>> regions, const std::vector<Eigen::Vector3f>& normals) {
      regions = cut_stacks(f.voxels, f.object_voxels, normals, std::move(regions), up, f.table ? f.table->d : 0.0f, params_.stacks, p,
                           p.min_region, &index);
      return join_behind_occluders(cloud, f.voxels, f.object_voxels, std::move(regions), normals, sensor_.eye(), params_.occlusion, &pixels_);
    };
    // The normals; `also(k, p)` sees every input point p of object voxel k
    // when they are computed from the points.
    const auto normals_with = [&](auto&& also) {
      return p.normals.from_points
                 ? voxel_point_normals(cloud, f.voxels, f.object_voxels, sensor_.eye(), p.normals, &index, also)
                 : voxel_normals(f.voxels, f.object_voxels, sensor_.eye(), p.normals, &index);
    };
    using Point = std::decay_t<decltype(cloud[0])>;
    if constexpr (detail::has_rgb_v<Point>) {
      if (p.colour.enabled) {
        // Per object voxel: the sum of its points' colours and their count,
        // summed in the pass that reads the points for the normals.
        const std::size_t n = f.object_voxels.size();
        std::vector<Eigen::Vector3f> sum(n, Eigen::Vector3f::Zero()), mean, chroma;
        std::vector<float> count(n, 0.0f), chroma2;
        const bool spread = p.colour.mixed_chroma > 0;  // the chromaticities' spread too
        if (spread) chroma.assign(n, Eigen::Vector3f::Zero()), chroma2.assign(n, 0.0f);
        const auto add_colour = [&](std::size_t k, const Point& q) {
          const Eigen::Vector3f c(q.r, q.g, q.b);
          sum[k] += c;
          count[k] += 1;
          if (spread) {
            const Eigen::Vector3f h = detail::chromaticity(c);
            chroma[k] += h;
            chroma2[k] += h.squaredNorm();
          }
        };
        const auto normals = normals_with(add_colour);
        if (!p.normals.from_points) {  // the colours need a pass of their own
          std::vector<int> position(f.voxels.size(), -1);
          for (std::size_t k = 0; k < n; ++k) position[static_cast<std::size_t>(f.object_voxels[k])] = static_cast<int>(k);
          for (std::size_t k = 0; k < f.voxels.points.size(); ++k) {
            const int at = position[static_cast<std::size_t>(f.voxels.voxel_of[k])];
            if (at >= 0) add_colour(static_cast<std::size_t>(at), cloud[static_cast<std::size_t>(f.voxels.points[k])]);
          }
        }
        if (p.colour.edge_rgb > 0 || p.colour.edge_chroma > 0) {  // colour edges of either kind
          const float limit = p.colour.mixed_chroma * p.colour.mixed_chroma;
          for (std::size_t k = 0; k < n; ++k) {
            const float m = std::max(1.0f, count[k]);
            // A voxel of mixed colours: NaN (convex_regions places it last).
            const bool mixed = spread && chroma2[k] / m - (chroma[k] / m).squaredNorm() > limit;
            mean.push_back(mixed ? Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()) : Eigen::Vector3f(sum[k] / m));
          }
        }
        auto regions = convex_regions(f.voxels, f.object_voxels, normals, clusters, p, reach, mean, &index, up);
        std::vector<int> cluster_of(n, -1);
        for (std::size_t c = 0; c < clusters.size(); ++c)
          for (const int k : clusters[c]) cluster_of[static_cast<std::size_t>(k)] = static_cast<int>(c);
        std::vector<Eigen::Vector3f> colour;
        for (const auto& r : regions) {
          Eigen::Vector3f s = Eigen::Vector3f::Zero();
          float m = 0;
          for (const int k : r) s += sum[static_cast<std::size_t>(k)], m += count[static_cast<std::size_t>(k)];
          colour.push_back(s / std::max(1.0f, m));
        }
        return cut_and_join(join_regions_by_colour(f.voxels, f.object_voxels, std::move(regions), colour, cluster_of, p.colour, &index), normals);
      }
    }
    const auto normals = normals_with([](std::size_t, const Point&) {});
    return cut_and_join(convex_regions(f.voxels, f.object_voxels, normals, clusters, p, reach, {}, &index, up), normals);
  }

  // Gives the table-band points beside a segment back to it (BandRecovery).
  template <typename Cloud>
  void recover_band(const Cloud& cloud, FrontEndFrame& f, const std::vector<std::uint32_t>& voxel_segment) const {
    const Plane& plane = *f.table;
    const float threshold = params_.plane.threshold;
    // Segment voxels by cell; band voxels (above the plane, within the
    // threshold) with a segment voxel among their 26 neighbours.
    const VoxelNeighbours segment_cells(f.voxels, [&](std::size_t v) { return voxel_segment[v] != 0; });
    // For every band voxel beside a segment, the segment voxels within reach
    // of the clustering tolerance (looked up once per voxel, not per point).
    const int reach = cells_within(params_.clustering.tolerance, params_.leaf);
    std::vector<int> near_start(f.voxels.size() + 1, 0);
    std::vector<int> near;
    bool any = false;
    // Boxes around the segments, grown by the reach: most table voxels are
    // far from every segment and are rejected by them at once.
    std::vector<Eigen::AlignedBox3f> boxes(f.segments.size());
    const float grow = params_.clustering.tolerance + params_.leaf;
    for (std::size_t c = 0; c < f.segments.size(); ++c) {
      for (const int v : f.segments[c].voxels) boxes[c].extend(f.voxels.centroids[static_cast<std::size_t>(v)]);
      boxes[c].min().array() -= grow;
      boxes[c].max().array() += grow;
    }
    for (std::size_t v = 0; v < f.voxels.size(); ++v) {
      near_start[v] = static_cast<int>(near.size());
      if (voxel_segment[v] != 0) continue;
      const float d = plane.distance(f.voxels.centroids[v]);
      if (d < -threshold || d > threshold) continue;
      bool in_a_box = false;
      for (const auto& b : boxes) in_a_box = in_a_box || b.contains(f.voxels.centroids[v]);
      if (!in_a_box) continue;
      if (!segment_cells.any_neighbour(f.voxels.cells[v], 1)) continue;
      any = true;
      segment_cells.for_each_neighbour(f.voxels.cells[v], reach, [&](int u) { near.push_back(u); });
    }
    near_start[f.voxels.size()] = static_cast<int>(near.size());
    if (!any) return;
    // Footprints: each segment's voxels projected onto the table.
    Eigen::Vector3f e1 = plane.normal.unitOrthogonal(), e2 = plane.normal.cross(e1);
    std::vector<Footprint> footprints(f.segments.size());
    for (std::size_t c = 0; c < f.segments.size(); ++c) {
      std::vector<Eigen::Vector2f> pts;
      for (const int v : f.segments[c].voxels) {
        const Eigen::Vector3f& q = f.voxels.centroids[static_cast<std::size_t>(v)];
        pts.emplace_back(e1.dot(q), e2.dot(q));
      }
      footprints[c] = fit_footprint(pts, params_.band.edge_band, params_.band.edge_merge_deg);
    }
    const Eigen::Vector3f eye = sensor_.eye();
    const float eye_height = plane.distance(eye);
    const float tol2 = params_.clustering.tolerance * params_.clustering.tolerance;
    std::vector<std::size_t> had(f.segments.size());  // points per segment before the band's
    for (std::size_t c = 0; c < f.segments.size(); ++c) had[c] = f.segments[c].points.size();
    bool added = false;
    for (std::size_t k = 0; k < f.voxels.points.size(); ++k) {
      const std::size_t v = static_cast<std::size_t>(f.voxels.voxel_of[k]);
      if (near_start[v] == near_start[v + 1]) continue;
      const int i = f.voxels.points[k];
      const auto& p = cloud[static_cast<std::size_t>(i)];
      const Eigen::Vector3f q(p.x, p.y, p.z);
      const float height = plane.distance(q);
      if (height < -threshold) continue;
      // The nearest segment voxel within the clustering tolerance.
      float best = tol2;
      int best_voxel = -1;
      for (int m = near_start[v]; m < near_start[v + 1]; ++m) {
        const int u = near[static_cast<std::size_t>(m)];
        const float d2 = (f.voxels.centroids[static_cast<std::size_t>(u)] - q).squaredNorm();
        if (d2 < best) best = d2, best_voxel = u;
      }
      if (best_voxel < 0) continue;
      const std::uint32_t c = voxel_segment[static_cast<std::size_t>(best_voxel)];
      // Clearly above the table, or its ray ends over the segment's footprint
      // (the ray eye → q meets the plane at eye + t (q − eye)).
      if (!(height > params_.band.height_margin)) {
        const float drop = eye_height - height;
        if (!(eye_height > 0 && drop > 0)) continue;  // a ray that never meets the table from above
        const Eigen::Vector3f x = eye + (eye_height / drop) * (q - eye);
        if (footprints[c - 1].inside_distance(Eigen::Vector2f(e1.dot(x), e2.dot(x))) < -params_.band.footprint_margin) continue;
      }
      f.labels[static_cast<std::size_t>(i)] = c;
      f.segments[c - 1].points.push_back(i);
      added = true;
    }
    if (added)  // both runs ascending: the band's points come in input order too
      for (std::size_t c = 0; c < f.segments.size(); ++c) {
        auto& points = f.segments[c].points;
        std::inplace_merge(points.begin(), points.begin() + static_cast<std::ptrdiff_t>(had[c]), points.end());
      }
  }

  // Where the optical axis meets the table, from this frame: the dominant
  // plane of what the central cone of the view sees (within ~14° of the axis,
  // where the camera looks at the workspace; the floor or a wall may dominate
  // the whole image). Failing a table, the median depth along the axis.
  // (From every fourth point it took 1.5 ms instead of 2.2 ms of a fresh
  // frame, but the centre moved by up to 1 mm and, through the crop and the
  // table plane, a held-out stacking PMOTA by 0.006: measured and dropped.)
  template <typename Cloud>
  void find_centre(const Cloud& cloud) {
    // Points farther than half the voxel keys' range (5 km at 10 mm) are
    // driver garbage, not a table: they must not make the frame an error.
    const float max_depth = params_.leaf * static_cast<float>(1 << 19);
    VoxelGrid grid;
    detail::voxelize_selected(
        cloud, cloud.size(),
        [&](std::size_t i) {
          const auto& p = cloud[i];
          return detail::finite_xyz(p) && p.z > 0 && p.z < max_depth && std::abs(p.x) < 0.25f * p.z && std::abs(p.y) < 0.25f * p.z;
        },
        params_.leaf, scratch_, grid);
    if (grid.size() == 0) return;
    const auto fit = find_plane(grid.centroids, params_.plane);
    if (fit && std::abs(fit->plane.normal.z()) > 1e-3f) {
      const float t = -fit->plane.d / fit->plane.normal.z();
      if (t > 0) {
        centre_ = Eigen::Vector3f(0, 0, t);
        return;
      }
    }
    std::vector<float> depth;
    for (const auto& c : grid.centroids) depth.push_back(c.z());
    std::nth_element(depth.begin(), depth.begin() + static_cast<std::ptrdiff_t>(depth.size() / 2), depth.end());
    centre_ = Eigen::Vector3f(0, 0, depth[depth.size() / 2]);
  }

  FrontEndParams params_;
  SensorParams sensor_;
  std::optional<Eigen::Vector3f> centre_ = params_.workspace.centre;
  std::optional<Plane> table_;
  std::size_t table_inliers_ = 0;
  detail::VoxelScratch scratch_;
  std::vector<int> pixels_;  ///< the occlusion join's image of voxel positions, all −1 between frames
};

// Defined outside the class, so not inline: an `extern template` of it (as in
// finst/pcl/front_end.hpp) keeps a translation unit from compiling it again.
template <typename Cloud>
void LocationFrontEnd::process(const Cloud& cloud, FrontEndFrame& f) {
  using clock = std::chrono::steady_clock;
  const auto ms = detail::ms_between;
  const auto t0 = clock::now();
  f.clustering = params_.clustering;
  f.table.reset();
  f.table_reused = false;
  f.object_voxels.clear();
  f.segments.clear();
  f.timings = {};
  f.labels.assign(cloud.size(), 0);
  Workspace& ws = f.workspace;
  ws = params_.workspace;
  if (!ws.is_box() && !centre_) find_centre(cloud);
  if (!ws.is_box() && !centre_) {  // nothing finite in view yet
    f.voxels.clear();
    f.voxels.leaf = params_.leaf;
    f.timings.total_ms = ms(t0, clock::now());
    return;
  }
  ws.centre = centre_;
  const auto t1 = clock::now();
  voxelize_workspace(cloud, ws, params_.leaf, scratch_, f.voxels);  // crop and voxels in one pass
  const auto t2 = clock::now();
  const auto fit = find_plane(f.voxels.centroids, params_.plane, table_, table_inliers_);
  if (fit) {
    f.table = fit->plane;
    f.table_reused = fit->refit_previous;
    table_ = fit->plane;
    table_inliers_ = fit->inliers.size();
    for (std::size_t v = 0; v < f.voxels.size(); ++v)
      if (fit->plane.distance(f.voxels.centroids[v]) > params_.plane.threshold) f.object_voxels.push_back(static_cast<int>(v));
  } else {
    for (std::size_t v = 0; v < f.voxels.size(); ++v) f.object_voxels.push_back(static_cast<int>(v));
  }
  const auto t3 = clock::now();
  Clusters clusters = euclidean_clusters(f.voxels.centroids_of(f.object_voxels), params_.clustering);
  if (params_.segmentation == Segmentation::convex) clusters.clusters = shape_regions(cloud, f, clusters.clusters);
  const auto t4 = clock::now();
  // Segment of every voxel (0 = none), then the input points of every segment.
  std::vector<std::uint32_t> voxel_segment(f.voxels.size(), 0);
  f.segments.reserve(clusters.clusters.size());
  for (std::size_t c = 0; c < clusters.clusters.size(); ++c) {
    std::vector<int> voxels;
    voxels.reserve(clusters.clusters[c].size());
    for (const int k : clusters.clusters[c]) {
      const int v = f.object_voxels[static_cast<std::size_t>(k)];
      voxels.push_back(v);
      voxel_segment[static_cast<std::size_t>(v)] = static_cast<std::uint32_t>(c + 1);
    }
    auto g = gaussian_of_voxels(f.voxels, voxels);
    f.segments.push_back(Segment{std::move(voxels), {}, std::move(g)});
  }
  auto points = f.voxels.points_of_parts([&](std::size_t v) { return static_cast<int>(voxel_segment[v]) - 1; },
                                         f.segments.size());  // ascending: the crop keeps input order
  for (std::size_t c = 0; c < f.segments.size(); ++c) {
    for (const int i : points[c]) f.labels[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(c + 1);
    f.segments[c].points = std::move(points[c]);
  }
  if (params_.band.enabled && f.table && !f.segments.empty()) recover_band(cloud, f, voxel_segment);
  const auto t5 = clock::now();
  f.timings = {ms(t0, t1), ms(t1, t2), ms(t2, t3), ms(t3, t4), ms(t4, t5), ms(t0, t5)};
}

}  // namespace finst
