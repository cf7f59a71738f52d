// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Rectification (the paper's Fig. 3, middle box; section III-B): the ambiguity
// graph of this frame's segments against the last frame's true objects, then
// every candidate as the graph classifies it — a clear one kept, a new one
// learnt, the parts of a falsely separated object merged, a falsely merged
// segment split by the features of the objects it holds. It remembers the
// true objects of each frame for the next. Independent of PCL.
#pragma once

#include "finst/ambiguity_graph.hpp"
#include "finst/location_front_end.hpp"
#include "finst/occlusion.hpp"
#include "finst/rectification/fragments.hpp"
#include "finst/rectification/individual.hpp"
#include "finst/rectification/params.hpp"
#include "finst/rectification/split_by_feature.hpp"
#include "finst/sensor.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cstdint>
#include <iterator>
#include <limits>
#include <numeric>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

namespace finst {

/// What the graph `a` decided about `segments` candidates and `previous` objects.
inline GraphDecision decision_of(const Ambiguity& a, std::size_t previous, std::size_t segments) {
  GraphDecision d;
  d.previous_objects = static_cast<int>(previous);
  d.candidates = static_cast<int>(segments);
  for (std::size_t c = 0; c < segments; ++c) {
    const auto kind = a.candidates[c].kind;
    d.clear += kind == CandidateKind::matched;
    d.new_objects += kind == CandidateKind::new_object;
    d.separated_parts += kind == CandidateKind::separated_part;
    d.falsely_merged += kind == CandidateKind::merged;
  }
  for (std::size_t p = 0; p < a.separated.size(); ++p) {
    d.falsely_separated += !a.separated[p].empty();
    d.unobserved += a.unobserved[p];
  }
  return d;
}

namespace detail {
/// How many points of `a` lie within `distance` of a point of `b`; with
/// `first`, 1 at the first one. Brute force, |a| · |b| steps.
inline std::size_t points_near(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b, float distance,
                               bool first = false) {
  const float d2 = distance * distance;
  std::size_t near = 0;
  for (const auto& p : a)
    if (std::any_of(b.begin(), b.end(), [&](const Eigen::Vector3f& q) { return (p - q).squaredNorm() <= d2; })) {
      ++near;
      if (first) break;
    }
  return near;
}

/// The voxels (`voxel_of_point`, −1: none) of the input points `points`, ascending, each once.
inline std::vector<int> voxels_of(const std::vector<int>& points, const std::vector<int>& voxel_of_point) {
  std::vector<int> v;
  for (const int i : points)
    if (const int x = voxel_of_point[static_cast<std::size_t>(i)]; x >= 0) v.push_back(x);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

/// Whether the point sets `parts` form one connected group, two of them
/// joined where a point of one lies within `tolerance` of a point of the
/// other (they would be one Euclidean cluster). Brute force over pairs.
inline bool connected(const std::vector<std::vector<Eigen::Vector3f>>& parts, float tolerance) {
  if (parts.size() < 2) return true;
  const auto touch = [tolerance](const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
    return points_near(a, b, tolerance, true) > 0;
  };
  std::vector<char> reached(parts.size(), 0);
  std::vector<std::size_t> wave{0};
  reached[0] = 1;
  std::size_t n = 1;
  while (!wave.empty()) {
    const std::size_t a = wave.back();
    wave.pop_back();
    for (std::size_t b = 0; b < parts.size(); ++b)
      if (!reached[b] && touch(parts[a], parts[b])) reached[b] = 1, ++n, wave.push_back(b);
  }
  return n == parts.size();
}
}  // namespace detail

class Rectifier {
 public:
  /// Throws std::invalid_argument for absurd parameters.
  explicit Rectifier(RectificationParams params = {}, SensorParams sensor = {}) : params_(std::move(params)), sensor_(sensor) {
    params_.validate();
    sensor_.validate();
  }

  const RectificationParams& params() const { return params_; }
  const ObjectMemory& memory() const { return memory_; }

  /// The individuals of frame `f` of `cloud` (whose segments it may grow by
  /// fragments and move from). `decision`, when given, receives what the
  /// graph decided; `glimpses`, when given, what shows of remembered objects
  /// that no individual continues (glimpse_mahalanobis).
  template <typename Cloud>
  std::vector<Individual> rectify(const Cloud& cloud, FrontEndFrame& f, GraphDecision* decision = nullptr,
                                  std::vector<Glimpse>* glimpses = nullptr) {
    auto& previous = memory_.objects();
    const std::size_t segments = f.segments.size();
    // The graph's parents: the objects of the last frame and, with
    // keep_unobserved, the unseen ones whose place is seen again (a prefix
    // of the memory); the others can only be recalled (below).
    std::size_t parents = memory_.seen_within(0);
    if (params_.keep_unobserved > 0) {
      std::optional<SightDepths> seen;  // made when an unseen object needs it
      // An unseen object whose ID a seen one has lives on in that one; one
      // within the gate of a seen one has its place taken (by itself under
      // another ID, or by another object).
      std::vector<std::pair<std::uint32_t, Gaussian<double, 3>>> last;  // copies: the memory is reordered below
      for (const auto& o : previous)
        if (o.unseen == 0) last.emplace_back(o.id, o.gaussian);
      const auto place_free = [&](const RememberedObject& o) {
        return std::none_of(last.begin(), last.end(), [&](const auto& s) {
          return (o.id != 0 && s.first == o.id) || double(mean_gate(s.second, o.full.gaussian)) <= params_.graph.alpha;
        });
      };
      parents = memory_.parents_first(params_.keep_unobserved, [&](const RememberedObject& o) {
        if (o.unseen == 0) return true;
        if (o.age < params_.unobserved_min_age || !place_free(o)) return false;
        if (!seen) seen.emplace(f.voxels.centroids, sensor_.eye(), sight_axis(f), f.voxels.leaf);
        return place_seen_again(*seen, o, f.voxels.leaf);
      });
    }
    std::vector<Gaussian<double, 3>> before;
    for (std::size_t p = 0; p < parents; ++p) before.push_back(model_of(previous[p]));
    const Ambiguity a = ambiguity(f, before);
    if (decision) *decision = decision_of(a, before.size(), segments);
    const std::vector<int> voxel_of_point = f.voxels.voxel_of_points(cloud.size());
    std::vector<Individual> out;
    for (std::size_t c = 0; c < segments; ++c) {
      const auto& cand = a.candidates[c];
      switch (cand.kind) {
        case CandidateKind::new_object: out.push_back(clear_individual(f, f.segments[c], Rectified::none, {})); break;
        case CandidateKind::matched: matched(cloud, f, voxel_of_point, f.segments[c], previous[static_cast<std::size_t>(cand.parent)], out); break;
        case CandidateKind::separated_part: break;  // below, once per parent
        case CandidateKind::merged: {
          std::vector<RememberedObject*> owners;
          for (const int p : cand.parts) owners.push_back(&previous[static_cast<std::size_t>(p)]);
          if (params_.owners_by_colour && params_.growth_chroma > 0) keep_owners_of_its_colours(cloud, f, voxel_of_point, f.segments[c], owners);
          if (params_.held_piece_frames > 0) drop_held_pieces(owners);
          if (owners.size() == 1)
            matched(cloud, f, voxel_of_point, f.segments[c], *owners.front(), out);
          else
            split(cloud, f, voxel_of_point, f.segments[c], owners, out);
          break;
        }
      }
    }
    for (std::size_t p = 0; p < a.separated.size(); ++p)
      if (!a.separated[p].empty()) merge_separated(cloud, f, voxel_of_point, a, p, out);
    // An object's colours are refreshed from clear views only: one merged or
    // split keeps its parent's (the hand's fingers in a pile's segment must
    // not make skin a colour of the pile). With colours_after_foreign a
    // matched one's are refreshed last, from what it keeps.
    if (params_.growth_chroma > 0)
      for (auto& o : out) {
        if (o.colour.empty() || (o.rectified == Rectified::none && !params_.colours_after_foreign))
          o.colour = colour_signature_of(cloud, o.points);
        else if (o.rectified == Rectified::none)
          o.colour_pending = true;  // once its foreign voxels are given away
      }
    if (params_.recall_frames > 0)
      for (auto& o : out)
        if (o.born) recall(cloud, o);
    const bool remember_entry = params_.edge_remembered || params_.entry_remembered;
    if (params_.piece_edge_margin > 0 && (remember_entry || std::any_of(out.begin(), out.end(), [](const Individual& o) { return o.born; }))) {
      const auto margin = static_cast<float>(params_.piece_edge_margin);
      for (auto& o : out)
        if (!(remember_entry && o.entered)) {  // an object it continues came in from the edge
          const auto at = f.voxels.centroids_of(detail::voxels_of(o.points, voxel_of_point));
          o.entered = std::any_of(at.begin(), at.end(), [&](const Eigen::Vector3f& p) { return f.workspace.near_boundary(p, margin); });
        }
    }
    if (params_.piece_distance > 0 && params_.growth_chroma > 0 && parents > 0) join_born_pieces(cloud, f, voxel_of_point, out);
    if (params_.foreign_voxels && params_.growth_chroma > 0) reassign_foreign(cloud, f, voxel_of_point, out);
    std::vector<ColourSignature> had;  // with colours_not_of_others: the colours the objects had (their parents')
    if (params_.colours_not_of_others)
      for (const auto& o : out) had.push_back(o.colour);
    for (std::size_t q = 0; q < out.size(); ++q) {
      Individual& o = out[q];
      if (!o.colour_pending) continue;
      o.colour_pending = false;
      // A partial view (less than kFullViewShare of its largest) keeps the
      // colours it had: what covers the rest of it is not its colour.
      if (params_.colours_from_full_views && o.largest && partial_of(o.points.size(), *o.largest)) continue;
      ColourSignature now = colour_signature_of(cloud, o.points);
      if (params_.colours_not_of_others)  // a colour it did not have, that another object of the frame has, is that one's
        now = now.kept_if([&](const Eigen::Vector3f& c) {
          if (had[q].near(c, 0.0)) return true;
          for (std::size_t r = 0; r < out.size(); ++r)
            if (r != q && had[r].near(c, params_.growth_chroma)) return false;
          return true;
        });
      if (!now.empty()) o.colour = std::move(now);
    }
    if (glimpses) *glimpses = glimpses_of(cloud, f, voxel_of_point, out);
    return out;
  }

  /// The frame is done: its individuals are the true objects the next frame is tested against.
  void remember(std::vector<Individual>& individuals) {
    memory_.remember(individuals, std::max(params_.keep_unobserved, params_.recall_frames),
                     FullViewRule{params_.full_view_share, params_.full_view_frames});
  }
  /// Forgets every object: a new sequence.
  void reset() { memory_.clear(); }

 private:
  // The ambiguity test of this frame's segments (and fragments, folded into
  // them) against the remembered objects, with the rescue of contained ones.
  Ambiguity ambiguity(FrontEndFrame& f, const std::vector<Gaussian<double, 3>>& before) const {
    const std::size_t segments = f.segments.size();
    std::vector<Segment> fragments;
    if (params_.join_fragments && !before.empty()) fragments = fragments_of(f);
    std::vector<Gaussian<double, 3>> now;
    for (const auto& s : f.segments) now.push_back(s.gaussian);
    for (const auto& s : fragments) now.push_back(s.gaussian);
    // The rescues take in the objects of the last frame only: an unseen
    // one is in a segment by its own arcs or not at all.
    const auto last_frame_only = [&](std::size_t p) { return memory_.objects()[p].unseen == 0; };
    Ambiguity a = ambiguity_test(before, now, params_.graph, last_frame_only);
    if (!fragments.empty()) join_fragments(f, fragments, sensor_.eye(), a);
    rescue_contained(
        before,
        [&](std::size_t c) { return c < segments ? f.voxels.centroids_of(f.segments[c].voxels) : std::vector<Eigen::Vector3f>{}; },
        params_.contain_mahalanobis, params_.min_part_voxels, a, last_frame_only);
    return a;
  }

  // Where the sensor looks: the workspace's centre, else the voxels' mean.
  static Eigen::Vector3f sight_axis(const FrontEndFrame& f) {
    if (f.workspace.centre) return *f.workspace.centre;
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (const auto& c : f.voxels.centroids) sum += c;
    return f.voxels.size() > 0 ? Eigen::Vector3f(sum / static_cast<float>(f.voxels.size())) : Eigen::Vector3f(0, 0, 1);
  }
  // Whether an unseen object's place is seen again this frame: a surface
  // lies at the distance of at least half of its last clear view's voxels
  // (within two voxels). Where the sensor sees past them it has gone (in
  // the hand, say); where something is in front it is hidden: in neither
  // case is it in a segment there.
  static bool place_seen_again(const SightDepths& seen, const RememberedObject& o, float leaf) {
    const auto& at = o.memory.clear_points;
    std::size_t surface = 0;
    for (const auto& x : at) surface += seen.sight(x, 2 * leaf) == Sight::at;
    return !at.empty() && 2 * surface >= at.size();
  }

  // A remembered object's model as a parent of the graph: an unseen one's
  // fullest recent view, else its last view.
  static const Gaussian<double, 3>& model_of(const RememberedObject& o) { return o.unseen > 0 ? o.full.gaussian : o.gaussian; }

  // The owners of a falsely merged segment `s` of which it holds fewer than
  // min_part_voxels voxels of their colours are not in it (a box lifted off
  // another beyond the graph's gate, whose old place the one below now fills
  // with its uncovered top): they leave `owners`, unobserved here, to be
  // recalled or glimpsed. Owners without colours stay; so do all of them
  // where none would.
  template <typename Cloud>
  void keep_owners_of_its_colours(const Cloud& cloud, const FrontEndFrame& f, const std::vector<int>& voxel_of_point, const Segment& s,
                                  std::vector<RememberedObject*>& owners) const {
    const std::vector<Eigen::Vector4f> colour = detail::voxel_colour_sums(cloud, voxel_of_point, f.voxels, s.voxels, s.points);
    if (colour.empty()) return;
    std::vector<Eigen::Vector3f> chromas;
    for (const auto& sum : colour)
      if (const Eigen::Vector3f ch = chromaticity_of_sum(sum); ch.allFinite()) chromas.push_back(ch);
    keep_owners_if(owners, [&](const RememberedObject* o) {
      const auto of_it = std::count_if(chromas.begin(), chromas.end(), [&](const Eigen::Vector3f& ch) { return o->colour.near(ch, params_.growth_chroma); });
      return o->colour.empty() || of_it >= params_.min_part_voxels;
    });
  }

  // An owner of a falsely merged segment born at most held_piece_frames ago
  // as a piece of another owner (RectificationParams::held_piece_frames) is
  // that one's: it leaves `owners`.
  void drop_held_pieces(std::vector<RememberedObject*>& owners) const {
    keep_owners_if(owners, [&](const RememberedObject* o) {
      return o->piece_of == 0 || o->age > params_.held_piece_frames ||
             std::none_of(owners.begin(), owners.end(), [&](const RememberedObject* x) { return x != o && x->id == o->piece_of; });
    });
  }

  // The owners for which `keep` holds, unless it holds for none: then all.
  template <typename Keep>
  static void keep_owners_if(std::vector<RememberedObject*>& owners, Keep keep) {
    std::vector<RememberedObject*> kept;
    for (auto* o : owners)
      if (keep(o)) kept.push_back(o);
    if (!kept.empty()) owners = std::move(kept);
  }

  // Splits segment `s` among `owners` by their features.
  template <typename Cloud>
  void split(const Cloud& cloud, const FrontEndFrame& f, const std::vector<int>& voxel_of_point, const Segment& s,
             const std::vector<RememberedObject*>& owners, std::vector<Individual>& out) const {
    std::vector<FeatureMemory*> memories;
    for (auto* p : owners) memories.push_back(&p->memory);
    const std::size_t first = out.size();
    const std::vector<bool> given = split_by_feature(cloud, f, voxel_of_point, s.voxels, s.points, memories, params_, out);
    std::size_t next = first;  // the owners' parts come first, in owner order
    for (std::size_t q = 0; q < owners.size(); ++q)
      if (given[q]) {
        owners[q]->taken = true;
        continue_object(out[next], *owners[q]);
        out[next++].colour = owners[q]->colour;
      }
  }

  // A candidate matched one-to-one with `parent`. One that grew well beyond
  // its parent holds something more (an object picked up from a pile, say):
  // it is split by the parent's features, and what the parent does not
  // explain is new. One that grew to many times its parent's points is the
  // parent seen more (uncovered), not split by a model of the sliver it was.
  //
  // With growth_chroma, a candidate holding a cluster of voxels (at least
  // min_new_voxels) of colours its parent did not have holds something else
  // (a box in the hand): those clusters are new, the rest is the parent.
  // A candidate matched with an object unseen last frame (keep_unobserved)
  // is that object coming back into view, however little of it shows: it is
  // not split by a model of its last view.
  template <typename Cloud>
  void matched(const Cloud& cloud, const FrontEndFrame& f, const std::vector<int>& voxel_of_point, Segment& s, RememberedObject& parent,
               std::vector<Individual>& out) const {
    if (params_.growth_chroma > 0 && !parent.colour.empty() && carve_other_colours(cloud, f, voxel_of_point, s, parent.colour, out)) {
      if (s.voxels.empty()) return;  // all of it something else: the parent is not here
      parent.taken = true;
      out.push_back(Individual{std::move(s.gaussian), std::move(s.points), Rectified::split, std::move(parent.memory), parent.colour});
      continue_object(out.back(), parent);
      return;
    }
    if (parent.unseen == 0 && kl_divergence(s.gaussian, parent.gaussian) > params_.max_change_kl &&
        static_cast<double>(s.points.size()) <= params_.max_split_growth * static_cast<double>(parent.points) &&
        !parent.memory.clear_points.empty()) {
      split(cloud, f, voxel_of_point, s, {&parent}, out);
      return;
    }
    parent.taken = true;
    out.push_back(clear_individual(f, s, Rectified::none, std::move(parent.memory)));
    continue_object(out.back(), parent);
    if (params_.colours_after_foreign) out.back().colour = parent.colour;  // refreshed once its foreign voxels are given away
  }

  // The chromaticities of `points` of `cloud` (none without colour).
  template <typename Cloud>
  static std::vector<Eigen::Vector3f> chromas_of(const Cloud& cloud, const std::vector<int>& points) {
    using Point = std::decay_t<decltype(cloud[0])>;
    std::vector<Eigen::Vector3f> chromas;
    if constexpr (detail::has_rgb_v<Point>) {
      chromas.reserve(points.size());
      for (const int i : points) chromas.push_back(chroma_of(cloud, i));
    }
    return chromas;
  }
  // The chromaticity of point i of `cloud` (a cloud with colour).
  template <typename Cloud>
  static Eigen::Vector3f chroma_of(const Cloud& cloud, int i) {
    return chromaticity_of_sum(detail::colour_of(cloud[static_cast<std::size_t>(i)]));
  }
  // The per-point colour signature of `points` of `cloud` (empty without colour).
  template <typename Cloud>
  ColourSignature colour_signature_of(const Cloud& cloud, const std::vector<int>& points) const {
    return ColourSignature::of(chromas_of(cloud, points), params_.colour_share);
  }

  // Segment `s` of an object of colours `colours`: its voxels of colours
  // farther than growth_chroma from every one of them, in clusters of at
  // least min_new_voxels, are new individuals appended to `out`; `s` keeps
  // the rest (its voxels, points and Gaussian; no voxels when nothing is
  // left). False, and nothing changed, when there is no such cluster.
  template <typename Cloud>
  bool carve_other_colours(const Cloud& cloud, const FrontEndFrame& f, const std::vector<int>& voxel_of_point, Segment& s,
                           const ColourSignature& colours, std::vector<Individual>& out) const {
    const std::vector<Eigen::Vector4f> colour = detail::voxel_colour_sums(cloud, voxel_of_point, f.voxels, s.voxels, s.points);
    if (colour.empty()) return false;
    std::vector<Eigen::Vector3f> other_pts;
    std::vector<int> other_voxels;
    for (std::size_t k = 0; k < s.voxels.size(); ++k) {
      const Eigen::Vector3f ch = chromaticity_of_sum(colour[k]);
      if (ch.allFinite() && !colours.near(ch, params_.growth_chroma)) {
        other_pts.push_back(f.voxels.centroids[static_cast<std::size_t>(s.voxels[k])]);
        other_voxels.push_back(s.voxels[k]);
      }
    }
    if (other_pts.size() < static_cast<std::size_t>(params_.min_new_voxels)) return false;
    ClusteringParams cp = f.clustering;
    cp.min_size = params_.min_new_voxels;
    const Clusters others = euclidean_clusters(other_pts, cp);
    if (others.clusters.empty()) return false;
    // Voxel → part: 0 what stays, 1 + c cluster c.
    std::vector<int> part_of_voxel(f.voxels.size(), -1);
    for (const int v : s.voxels) part_of_voxel[static_cast<std::size_t>(v)] = 0;
    for (std::size_t c = 0; c < others.clusters.size(); ++c)
      for (const int k : others.clusters[c]) part_of_voxel[static_cast<std::size_t>(other_voxels[static_cast<std::size_t>(k)])] = static_cast<int>(1 + c);
    std::vector<std::vector<int>> part_voxels(1 + others.clusters.size());
    for (const int v : s.voxels) part_voxels[static_cast<std::size_t>(part_of_voxel[static_cast<std::size_t>(v)])].push_back(v);
    std::vector<std::optional<Gaussian<double, 3>>> g(part_voxels.size());
    for (std::size_t q = 0; q < part_voxels.size(); ++q)
      if (!part_voxels[q].empty()) g[q] = gaussian_of_voxels(f.voxels, part_voxels[q]);
    auto part_points = detail::points_of_parts(cloud, voxel_of_point, s.voxels, s.points, part_of_voxel, g);
    for (std::size_t q = 1; q < part_voxels.size(); ++q) {
      if (part_points[q].empty()) continue;
      FeatureMemory m;
      m.observe_clear(f.voxels.centroids_of(part_voxels[q]));
      out.push_back(Individual{std::move(*g[q]), std::move(part_points[q]), Rectified::none, std::move(m), {}});
    }
    if (part_voxels[0].empty() || part_points[0].empty()) {
      s.voxels.clear();
      s.points.clear();
    } else {
      s = Segment{std::move(part_voxels[0]), std::move(part_points[0]), std::move(*g[0])};
    }
    return true;
  }

  // A falsely separated object `p`: one object of all its children, with the
  // parent's memory — unless the parts together are no longer the object
  // they came from (a pile taken apart, an object lifted off another: their
  // union changed by more than max_change_kl, or spreads beyond the object's
  // last clear view by more than max_fragment_spread): then they are
  // individuals, and the child closest to the parent (eq 8) keeps its memory.
  // Parts that touch (join_touching_parts) are one object even when their
  // union changed: the pieces a shape cue cut a moving object into (a hand at
  // its fingers).
  //
  // With growth_chroma, the clusters of a child's voxels of colours the
  // parent did not have are no part of it (fingers touching a pile): new
  // objects.
  template <typename Cloud>
  void merge_separated(const Cloud& cloud, FrontEndFrame& f, const std::vector<int>& voxel_of_point, const Ambiguity& a, std::size_t p,
                       std::vector<Individual>& out) {
    RememberedObject& parent = memory_.objects()[p];
    std::vector<int> children;
    for (const int c : a.separated[p]) {
      Segment& s = f.segments[static_cast<std::size_t>(c)];
      if (params_.growth_chroma > 0 && !parent.colour.empty()) carve_other_colours(cloud, f, voxel_of_point, s, parent.colour, out);
      if (!s.voxels.empty()) children.push_back(c);
    }
    if (children.empty()) return;
    if (split_by_colours(cloud, f, a, p, children, out)) return;
    std::vector<int> points;
    std::vector<Eigen::Vector3f> pts;
    std::vector<std::vector<Eigen::Vector3f>> parts;
    for (const int c : children) {
      const auto& s = f.segments[static_cast<std::size_t>(c)];
      points.insert(points.end(), s.points.begin(), s.points.end());
      parts.push_back(f.voxels.centroids_of(s.voxels));
      pts.insert(pts.end(), parts.back().begin(), parts.back().end());
    }
    std::sort(points.begin(), points.end());
    Gaussian<double, 3> whole = detail::voxel_gaussian(pts, f.voxels.leaf);
    parent.taken = true;
    const bool same = kl_divergence(whole, model_of(parent)) <= params_.max_change_kl ||
                      (params_.join_touching_parts && detail::connected(parts, f.clustering.tolerance));
    if (same && !spreads_beyond(whole, parent.memory, f.voxels.leaf)) {
      // The parts of an occluded object are not a clear view of it: its model stays.
      out.push_back(Individual{std::move(whole), std::move(points), Rectified::merged, std::move(parent.memory), parent.colour});
      continue_object(out.back(), parent);
      return;
    }
    const int heir = children[closest_child(a, p, children)];
    for (const int c : children) {
      out.push_back(clear_individual(f, f.segments[static_cast<std::size_t>(c)], Rectified::none,
                                     c == heir ? std::move(parent.memory) : FeatureMemory{}));
      if (c == heir) continue_object(out.back(), parent);
    }
  }

  // The position in `children` of the child closest to previous object `p`
  // (eq 8; the first of equals): the one that keeps its memory and ID.
  static std::size_t closest_child(const Ambiguity& a, std::size_t p, const std::vector<int>& children) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < children.size(); ++i)
      if (a.arcs.down(static_cast<Eigen::Index>(p), children[i]) < a.arcs.down(static_cast<Eigen::Index>(p), children[best])) best = i;
    return best;
  }

  // With distinct_colour_parts: the children of falsely separated object
  // `p` grouped by colour (two are alike where either is mostly of the
  // other's colours, transitively). Several groups are several objects, each
  // one individual: the group of the child closest to the parent (eq 8)
  // continues it, the others are born. False, and nothing done, for one group.
  template <typename Cloud>
  bool split_by_colours(const Cloud& cloud, FrontEndFrame& f, const Ambiguity& a, std::size_t p, const std::vector<int>& children,
                        std::vector<Individual>& out) {
    if (!params_.distinct_colour_parts || !(params_.growth_chroma > 0) || children.size() < 2) return false;
    const std::size_t n = children.size();
    std::vector<std::vector<Eigen::Vector3f>> chromas(n);
    std::vector<ColourSignature> colours(n);
    for (std::size_t i = 0; i < n; ++i) {
      chromas[i] = chromas_of(cloud, f.segments[static_cast<std::size_t>(children[i])].points);
      colours[i] = ColourSignature::of(chromas[i], params_.colour_share);
      if (colours[i].empty()) return false;  // no colour to tell them apart
    }
    std::vector<std::pair<std::size_t, std::size_t>> alike;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        if (mostly_of(chromas[i], colours[j]) || mostly_of(chromas[j], colours[i])) alike.emplace_back(i, j);
    // group[i]: the lowest child alike to i, directly or through others.
    std::vector<int> group(n);
    std::iota(group.begin(), group.end(), 0);
    for (bool changed = true; changed;) {
      changed = false;
      for (const auto& [i, j] : alike)
        if (group[i] != group[j]) {
          group[i] = group[j] = std::min(group[i], group[j]);
          changed = true;
        }
    }
    if (std::all_of(group.begin(), group.end(), [&](int g) { return g == group[0]; })) return false;
    const std::size_t heir = closest_child(a, p, children);
    RememberedObject& parent = memory_.objects()[p];
    parent.taken = true;
    for (std::size_t r = 0; r < n; ++r) {
      if (group[r] != static_cast<int>(r)) continue;  // one individual per group, made at its root
      std::vector<int> points, voxels;
      for (std::size_t i = 0; i < n; ++i)
        if (group[i] == static_cast<int>(r)) {
          const Segment& s = f.segments[static_cast<std::size_t>(children[i])];
          points.insert(points.end(), s.points.begin(), s.points.end());
          voxels.insert(voxels.end(), s.voxels.begin(), s.voxels.end());
        }
      std::sort(points.begin(), points.end()), std::sort(voxels.begin(), voxels.end());
      const bool heirs = group[heir] == static_cast<int>(r);
      Gaussian<double, 3> gaussian = detail::voxel_gaussian(f.voxels.centroids_of(voxels), f.voxels.leaf);
      Segment whole{std::move(voxels), std::move(points), std::move(gaussian)};
      out.push_back(clear_individual(f, whole, Rectified::none, heirs ? std::move(parent.memory) : FeatureMemory{}));
      if (heirs) continue_object(out.back(), parent);
    }
    return true;
  }

  // Whether `whole` spreads along its widest axis by more than
  // max_fragment_spread standard deviations of the object's last clear view
  // along its own widest axis (rotation does not count).
  bool spreads_beyond(const Gaussian<double, 3>& whole, const FeatureMemory& memory, float leaf) const {
    if (!(params_.max_fragment_spread > 0) || memory.clear_points.size() < 2) return false;
    const auto widest = [](const Eigen::Matrix3d& c) { return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c, Eigen::EigenvaluesOnly).eigenvalues()(2); };
    const double clear = widest(detail::voxel_gaussian(memory.clear_points, leaf).covariance());
    const double s = params_.max_fragment_spread;
    return widest(whole.covariance()) > s * s * clear;
  }

  // The glimpses of the remembered objects no individual of this frame
  // continues: each point of an object voxel that no individual in `out`
  // holds, of a colour of such an object and within glimpse_mahalanobis of
  // its last or its fullest view (its voxel's centroid), is the nearest
  // one's; an object with at least min_glimpse_points of them is glimpsed.
  template <typename Cloud>
  std::vector<Glimpse> glimpses_of(const Cloud& cloud, const FrontEndFrame& f, const std::vector<int>& voxel_of_point,
                                   const std::vector<Individual>& out) const {
    std::vector<Glimpse> found;
    if constexpr (detail::has_rgb_v<std::decay_t<decltype(cloud[0])>>) {
      if (!(params_.glimpse_mahalanobis > 0) || !(params_.growth_chroma > 0)) return found;
      const auto& objects = memory_.objects();
      std::vector<std::size_t> hidden;
      for (std::size_t r = 0; r < objects.size(); ++r)
        if (!objects[r].taken && objects[r].id != 0 && !objects[r].colour.empty()) hidden.push_back(r);
      if (hidden.empty()) return found;
      std::vector<char> held(cloud.size(), 0), object_voxel(f.voxels.size(), 0);
      for (const auto& o : out)
        for (const int i : o.points) held[static_cast<std::size_t>(i)] = 1;
      for (const int v : f.object_voxels) object_voxel[static_cast<std::size_t>(v)] = 1;
      const double r2 = params_.glimpse_mahalanobis * params_.glimpse_mahalanobis;
      std::vector<std::vector<int>> points(hidden.size());
      std::vector<std::vector<Eigen::Vector3f>> chromas(hidden.size());  // of those points
      for (const int i : f.voxels.points) {
        const int v = voxel_of_point[static_cast<std::size_t>(i)];
        if (held[static_cast<std::size_t>(i)] || v < 0 || !object_voxel[static_cast<std::size_t>(v)]) continue;
        const Eigen::Vector3f ch = chroma_of(cloud, i);
        if (!ch.allFinite()) continue;
        const Eigen::Vector3d x = f.voxels.centroids[static_cast<std::size_t>(v)].cast<double>();
        int best = -1;
        double best_d2 = r2;
        for (std::size_t h = 0; h < hidden.size(); ++h) {
          const RememberedObject& m = objects[hidden[h]];
          if (!m.colour.near(ch, params_.growth_chroma)) continue;
          const double d2 = std::min(double(m.gaussian.mahalanobis_squared(x)), double(m.full.gaussian.mahalanobis_squared(x)));
          if (d2 <= best_d2) best = static_cast<int>(h), best_d2 = d2;
        }
        if (best >= 0) points[static_cast<std::size_t>(best)].push_back(i), chromas[static_cast<std::size_t>(best)].push_back(ch);
      }
      for (std::size_t h = 0; h < hidden.size(); ++h) {
        if (points[h].size() < static_cast<std::size_t>(params_.min_glimpse_points)) continue;
        std::sort(points[h].begin(), points[h].end());
        const std::vector<int> voxels = detail::voxels_of(points[h], voxel_of_point);
        Gaussian<double, 3> g = detail::voxel_gaussian(f.voxels.centroids_of(voxels), f.voxels.leaf);
        // An individual of the frame of the glimpse's colours may be the
        // rest of the object, seen under another ID (a box an arm cuts in
        // two, tracked as two): no glimpse. Only an object whose colours are
        // nowhere in view is glimpsed.
        const bool seen = std::any_of(out.begin(), out.end(), [&](const Individual& o) { return !o.colour.empty() && mostly_of(chromas[h], o.colour); });
        if (!seen) found.push_back(Glimpse{objects[hidden[h]].id, std::move(points[h]), std::move(g)});
      }
    }
    return found;
  }

  // A born individual `o` that is a remembered object no individual of this
  // frame continues (one the graph left unobserved, or one older than its
  // parents): within the gate of its full view (or, with recall_last_view,
  // of its last view: the full one may be from before the hand moved it)
  // and, where both have colours,
  // with at least half of its points of the object's colours; of several,
  // the one its Gaussian is closest to (eq 8). `o` then continues it: its ID,
  // and its models where `o` is a partial view of it.
  template <typename Cloud>
  void recall(const Cloud& cloud, Individual& o) {
    auto& objects = memory_.objects();
    const bool colours = params_.growth_chroma > 0;
    std::vector<Eigen::Vector3f> chromas;
    if (colours) chromas = chromas_of(cloud, o.points);
    int best = -1;
    double best_cost = 0;
    for (std::size_t r = 0; r < objects.size(); ++r) {
      const RememberedObject& m = objects[r];
      if (m.taken) continue;
      const bool near_full = double(mean_gate(m.full.gaussian, o.gaussian)) <= params_.graph.alpha;
      const bool near_last = params_.recall_last_view && double(mean_gate(m.gaussian, o.gaussian)) <= params_.graph.alpha;
      if (!near_full && !near_last) continue;
      if (colours && !m.colour.empty() && !mostly_of(chromas, m.colour)) continue;
      const double cost = std::min(near_full ? double(kl_divergence(o.gaussian, m.full.gaussian)) : std::numeric_limits<double>::infinity(),
                                   near_last ? double(kl_divergence(o.gaussian, m.gaussian)) : std::numeric_limits<double>::infinity());
      if (best < 0 || cost < best_cost) best = static_cast<int>(r), best_cost = cost;
    }
    if (best < 0) return;
    RememberedObject& m = objects[static_cast<std::size_t>(best)];
    m.taken = true;
    continue_object(o, m);
    if (partial_of(o.points.size(), m.full)) {
      o.memory = std::move(m.memory);  // a partial view: the models of the fuller one stay
      o.colour = m.colour;
    }
  }

  // The voxels of an individual that are of none of its colours are no part
  // of it where they are of the colours of another: those that touch
  // another individual of their colours, directly or through other such
  // voxels, are that one's (a box's side in the segment of the hand that
  // grasps it, fingers in a pile's segment); the others, where they are of
  // the colours of a remembered object that no individual of this frame
  // continues, are what shows of that hidden object (a box in the hand),
  // and their points are left unlabelled. Then point by point, in the
  // voxels an individual keeps: a point of none of its colours is unlabelled
  // when it is of a hidden object's that the individual shows, and goes to
  // an individual owning a neighbouring voxel when it is of that one's (the
  // edge of a box among the fingers that grasp it, a few points in voxels
  // mostly skin). In the arm with foreign_points_off_arm, such a point of
  // another individual's or a hidden object's colours is unlabelled in every
  // voxel it keeps or takes. An individual keeps at least one voxel, and its
  // points when it would lose all of them.
  template <typename Cloud>
  void reassign_foreign(const Cloud& cloud, const FrontEndFrame& f, const std::vector<int>& voxel_of_point, std::vector<Individual>& out) const {
    const auto& objects = memory_.objects();
    const std::size_t n = out.size();
    // Per individual: its voxels (sorted) and their chromaticities; per voxel, its individual.
    std::vector<std::vector<int>> voxels(n);
    std::vector<std::vector<Eigen::Vector3f>> chroma(n);
    std::vector<int> owner(f.voxels.size(), -1);
    for (std::size_t q = 0; q < n; ++q) {
      voxels[q] = detail::voxels_of(out[q].points, voxel_of_point);
      for (const auto& c : detail::voxel_colour_sums(cloud, voxel_of_point, f.voxels, voxels[q], out[q].points))
        chroma[q].push_back(chromaticity_of_sum(c));
      for (const int v : voxels[q]) owner[static_cast<std::size_t>(v)] = static_cast<int>(q);
    }
    const std::vector<int> first_owner = owner;  // whose points a voxel holds
    const auto of_colours = [&](const ColourSignature& c, const Eigen::Vector3f& ch) { return !c.empty() && c.near(ch, params_.growth_chroma); };
    // The foreign voxels: (individual, position in its list).
    std::vector<std::pair<std::size_t, std::size_t>> foreign;
    std::vector<std::size_t> left(n);
    for (std::size_t q = 0; q < n; ++q) {
      left[q] = voxels[q].size();
      if (out[q].colour.empty()) continue;
      for (std::size_t k = 0; k < chroma[q].size(); ++k)  // (a voxel whose points two individuals share moves with its last owner's)
        if (first_owner[static_cast<std::size_t>(voxels[q][k])] == static_cast<int>(q) && chroma[q][k].allFinite() &&
            !out[q].colour.near(chroma[q][k], params_.growth_chroma))
          foreign.emplace_back(q, k);
    }
    if (foreign.empty() && n < 2) return;
    // Given, wave by wave, to a touching individual of their colours.
    const VoxelNeighbours index(f.voxels, [&](std::size_t v) { return owner[v] >= 0; });
    std::vector<char> moved(foreign.size(), 0);
    const auto piece = static_cast<float>(params_.piece_distance);
    std::vector<int> reached;  // the voxels given to the arm from afar
    // One pass over the foreign voxels not yet moved: each goes to the first
    // other individual of its colours owning a voxel u within `cells` of it
    // for which `takes(r, u, v)`. Whether any moved.
    const auto pass = [&](int cells, bool afar, auto&& takes) {
      bool any = false;
      for (std::size_t e = 0; e < foreign.size(); ++e) {
        const std::size_t q = foreign[e].first, k = foreign[e].second;
        if (moved[e] || left[q] <= 1) continue;
        const int v = voxels[q][k];
        int dest = -1;
        index.for_each_neighbour(f.voxels.cells[static_cast<std::size_t>(v)], cells, [&](int u) {
          const int r = owner[static_cast<std::size_t>(u)];
          if (dest < 0 && r >= 0 && r != static_cast<int>(q) && of_colours(out[static_cast<std::size_t>(r)].colour, chroma[q][k]) && takes(r, u, v)) dest = r;
        });
        if (dest < 0) continue;
        owner[static_cast<std::size_t>(v)] = dest, moved[e] = 1, --left[q], any = true;
        if (afar) reached.push_back(v);
      }
      return any;
    };
    // With foreign_to_arm, once none is left touching: a foreign voxel within
    // piece_distance of the arm — an individual that came in from the edge —
    // is the arm's (a fingertip the front end cut off the hand and put in a
    // box's segment); then the waves again from it.
    const auto near_arm = [&](int r, int u, int v) {
      return out[static_cast<std::size_t>(r)].entered &&
             (f.voxels.centroids[static_cast<std::size_t>(u)] - f.voxels.centroids[static_cast<std::size_t>(v)]).norm() <= piece;
    };
    int reach = params_.foreign_to_arm && params_.piece_edge_margin > 0 && piece > 0 ? cells_within(piece, f.voxels.leaf) : 0;
    for (bool any = true; any;) {
      any = pass(1, false, [](int, int, int) { return true; });
      if (!any && reach > 0) any = pass(std::exchange(reach, 0), true, near_arm);
    }
    std::sort(reached.begin(), reached.end());
    // The others, of a hidden object's colours, or in the arm with
    // foreign_off_arm of another individual's: unlabelled.
    const auto of_hidden = [&](const Eigen::Vector3f& ch) {
      return std::any_of(objects.begin(), objects.end(), [&](const RememberedObject& m) { return !m.taken && of_colours(m.colour, ch); });
    };
    // Whether `ch` is of the colours of an individual other than q.
    const auto of_another = [&](std::size_t q, const Eigen::Vector3f& ch) {
      for (std::size_t r = 0; r < n; ++r)
        if (r != q && of_colours(out[r].colour, ch)) return true;
      return false;
    };
    std::vector<char> shows_hidden(n, 0);
    for (std::size_t e = 0; e < foreign.size(); ++e) {
      const std::size_t q = foreign[e].first, k = foreign[e].second;
      if (moved[e] || left[q] <= 1) continue;
      if (of_hidden(chroma[q][k]) || (params_.foreign_off_arm && out[q].entered && of_another(q, chroma[q][k]))) owner[static_cast<std::size_t>(voxels[q][k])] = -2, --left[q], shows_hidden[q] = 1;
    }
    // Per voxel, the other individuals (two at most) that own a neighbouring voxel.
    std::vector<std::array<int, 2>> beside(f.voxels.size(), {-1, -1});
    const auto note = [&](int v, int r) {
      auto& b = beside[static_cast<std::size_t>(v)];
      if (b[0] < 0)
        b[0] = r;
      else if (b[0] != r && b[1] < 0)
        b[1] = r;
    };
    for (std::size_t v = 0; v < owner.size(); ++v)
      if (const int o = owner[v]; o >= 0)
        index.for_each_later_neighbour(f.voxels.cells[v], [&](int u) {
          const int r = owner[static_cast<std::size_t>(u)];
          if (r >= 0 && r != o) note(static_cast<int>(v), r), note(u, o);
        });
    const bool arm_holds_own = params_.edge_remembered && params_.piece_edge_margin > 0;
    const bool arm_points = params_.foreign_off_arm && params_.foreign_points_off_arm;
    // Where point i of individual q, in its own voxel v (or none: −1), goes
    // by its colour when that is none of q's: unlabelled (−2) when of a hidden
    // object's that q shows, or, in the arm with edge_remembered, of any other
    // individual's; the neighbouring individual's whose colour it is; else,
    // of another individual's, in the arm with foreign_off_arm where it shows
    // something (with foreign_points_off_arm anywhere, and of a hidden
    // object's too), unlabelled; else q.
    const auto by_colour = [&](std::size_t q, int i, int v) -> int {
      const int stay = static_cast<int>(q);
      if constexpr (!detail::has_rgb_v<std::decay_t<decltype(cloud[0])>>) {
        return stay;
      } else {
        const bool in_arm = arm_holds_own && out[q].entered;
        const bool beside_another = v >= 0 && beside[static_cast<std::size_t>(v)][0] >= 0;
        const bool points_off_arm = arm_points && out[q].entered;
        if (out[q].colour.empty() || !(in_arm || shows_hidden[q] || beside_another || points_off_arm)) return stay;
        const Eigen::Vector3f ch = chroma_of(cloud, i);
        if (!ch.allFinite() || out[q].colour.near(ch, params_.growth_chroma)) return stay;
        if (shows_hidden[q] && of_hidden(ch)) return -2;
        if (beside_another)
          for (const int r : beside[static_cast<std::size_t>(v)])
            if (r >= 0 && of_colours(out[static_cast<std::size_t>(r)].colour, ch)) return r;
        if (points_off_arm) return of_another(q, ch) || of_hidden(ch) ? -2 : stay;
        const bool off_arm = params_.foreign_off_arm && shows_hidden[q] && out[q].entered;
        return (in_arm || off_arm) && of_another(q, ch) ? -2 : stay;
      }
    };
    // Whether point i is of colours `c` (true where no colour tells).
    const auto of_point_colours = [&](const ColourSignature& c, int i) {
      if constexpr (!detail::has_rgb_v<std::decay_t<decltype(cloud[0])>>) {
        return true;
      } else {
        const Eigen::Vector3f ch = chroma_of(cloud, i);
        return !ch.allFinite() || of_colours(c, ch);
      }
    };
    // Whether point i is of none of individual q's colours but of another
    // individual's or a hidden object's (false where no colour tells).
    const auto off_colours = [&](std::size_t q, int i) {
      if constexpr (!detail::has_rgb_v<std::decay_t<decltype(cloud[0])>>) {
        return false;
      } else {
        if (out[q].colour.empty()) return false;
        const Eigen::Vector3f ch = chroma_of(cloud, i);
        return ch.allFinite() && !of_colours(out[q].colour, ch) && (of_another(q, ch) || of_hidden(ch));
      }
    };
    std::vector<std::vector<int>> points(n);
    std::vector<int> to_of;
    std::vector<char> by_point;
    for (std::size_t q = 0; q < n; ++q) {
      to_of.assign(out[q].points.size(), static_cast<int>(q));
      by_point.assign(out[q].points.size(), 0);
      std::size_t stays = 0;
      for (std::size_t j = 0; j < out[q].points.size(); ++j) {
        const int i = out[q].points[j];
        const int v = voxel_of_point[static_cast<std::size_t>(i)];
        int& to = to_of[j];
        to = v >= 0 && first_owner[static_cast<std::size_t>(v)] == static_cast<int>(q) ? owner[static_cast<std::size_t>(v)] : static_cast<int>(q);
        if (to >= 0 && to != static_cast<int>(q)) {
          const auto& taker = out[static_cast<std::size_t>(to)];
          if (std::binary_search(reached.begin(), reached.end(), v) && !of_point_colours(taker.colour, i))
            to = static_cast<int>(q);  // a point of another colour in a voxel given to the arm from afar stays
          else if (arm_points && taker.entered && off_colours(static_cast<std::size_t>(to), i))
            to = -2;  // nor does the arm take with a voxel a point of none of its colours that is of another's or a hidden one's
        }
        if (to == static_cast<int>(q)) {
          to = by_colour(q, i, v);
          by_point[j] = to != static_cast<int>(q);
        }
        stays += to == static_cast<int>(q);
      }
      for (std::size_t j = 0; j < out[q].points.size(); ++j) {
        const int to = stays == 0 && by_point[j] ? static_cast<int>(q) : to_of[j];  // an individual keeps its points when it would lose all
        if (to >= 0) points[static_cast<std::size_t>(to)].push_back(out[q].points[j]);
      }
    }
    for (std::size_t q = 0; q < n; ++q) {
      std::sort(points[q].begin(), points[q].end());
      if (points[q] == out[q].points) continue;
      out[q].points = std::move(points[q]);
      const std::vector<int> now = detail::voxels_of(out[q].points, voxel_of_point);
      if (!now.empty()) out[q].gaussian = detail::voxel_gaussian(f.voxels.centroids_of(now), f.voxels.leaf);
    }
  }

  // A born individual — no remembered object continues in it — of whose
  // points at least half are of the colours of an individual that continues
  // a remembered one (those it had and those of its points now: a box cut
  // off a pile is not of the colours of the rest of it), and which lies
  // within piece_distance of it (voxel to voxel), directly or through other
  // individuals of this frame, is a piece of that one the front end cut off
  // (a finger the convex front end cut from the hand, beyond the box the
  // hand holds): it joins it — of several, the one fewest touches away,
  // then the one it has most voxels near. With piece_edge_margin only an
  // individual reaching the workspace's boundary (the arm) takes pieces —
  // and, with piece_beside, one the piece lies within piece_distance of
  // directly, where no such individual is that near the piece (the part of
  // a box the hand uncovered beside it). A joined piece is left with no
  // points, then dropped.
  template <typename Cloud>
  void join_born_pieces(const Cloud& cloud, const FrontEndFrame& f, const std::vector<int>& voxel_of_point, std::vector<Individual>& out) const {
    if (std::none_of(out.begin(), out.end(), [](const Individual& o) { return o.born; })) return;
    const std::size_t n = out.size();
    std::vector<std::vector<Eigen::Vector3f>> at(n);
    for (std::size_t k = 0; k < n; ++k) at[k] = f.voxels.centroids_of(detail::voxels_of(out[k].points, voxel_of_point));
    // contacts(a, b): voxels of a within piece_distance of a voxel of b.
    std::vector<std::size_t> contacts(n * n, 0);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b)
        if (a != b) contacts[a * n + b] = detail::points_near(at[a], at[b], static_cast<float>(params_.piece_distance));
    std::vector<ColourSignature> now(n);  // the colours of an individual's points of this frame
    for (std::size_t b = 0; b < n; ++b) {
      if (!out[b].born) continue;
      const std::vector<Eigen::Vector3f> chromas = chromas_of(cloud, out[b].points);
      // Hops from b over touching individuals (breadth first).
      std::vector<int> hops(n, -1);
      std::vector<std::size_t> wave{b};
      hops[b] = 0;
      for (std::size_t w = 0; w < wave.size(); ++w)
        for (std::size_t q = 0; q < n; ++q)
          if (hops[q] < 0 && !out[q].points.empty() && contacts[wave[w] * n + q] > 0) hops[q] = hops[wave[w]] + 1, wave.push_back(q);
      std::size_t best = n, held = n;  // held: the one it would join beside, but for the arm near
      bool near_arm = false;  // within piece_distance of an individual that came in from the edge
      for (std::size_t r = 0; r < n; ++r) near_arm = near_arm || (r != b && out[r].entered && contacts[b * n + r] > 0);
      for (std::size_t q = 0; q < n; ++q) {
        const bool beside = params_.piece_beside && hops[q] == 1;
        const bool may = !(params_.piece_edge_margin > 0) || out[q].entered || (beside && !near_arm);
        const bool held_back = !may && beside && params_.held_piece_frames > 0;
        if (hops[q] <= 0 || out[q].born || out[q].colour.empty() || !(may || held_back) || !mostly_of(chromas, out[q].colour)) continue;
        if (now[q].empty()) now[q] = colour_signature_of(cloud, out[q].points);
        if (!mostly_of(chromas, now[q])) continue;
        std::size_t& pick = may ? best : held;
        if (pick == n || hops[q] < hops[pick] || (hops[q] == hops[pick] && contacts[b * n + q] > contacts[b * n + pick])) pick = q;
      }
      if (best == n && held != n) out[b].piece_of = out[held].id;
      if (best == n) continue;
      Individual& into = out[best];
      std::vector<int> points;
      points.reserve(into.points.size() + out[b].points.size());
      std::merge(into.points.begin(), into.points.end(), out[b].points.begin(), out[b].points.end(), std::back_inserter(points));
      into.points = std::move(points);
      at[best].insert(at[best].end(), at[b].begin(), at[b].end());
      into.gaussian = detail::voxel_gaussian(at[best], f.voxels.leaf);
      into.rectified = Rectified::merged;
      for (std::size_t q = 0; q < n; ++q) contacts[best * n + q] += contacts[b * n + q], contacts[q * n + best] += contacts[q * n + b];
      out[b].points.clear();
    }
    out.erase(std::remove_if(out.begin(), out.end(), [](const Individual& o) { return o.points.empty(); }), out.end());
  }

  // Whether at least half of `chromas` (of those with a colour; true for none) are near `colours`.
  bool mostly_of(const std::vector<Eigen::Vector3f>& chromas, const ColourSignature& colours) const {
    std::size_t near = 0, known = 0;
    for (const auto& c : chromas)
      if (c.allFinite()) ++known, near += colours.near(c, params_.growth_chroma);
    return 2 * near >= known;
  }

  RectificationParams params_;
  SensorParams sensor_;
  ObjectMemory memory_;
};

}  // namespace finst
