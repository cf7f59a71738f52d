// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Segmentation by shape: neighbouring voxels are one object only across
// convex or flat connections (the local-convexity idea of Stein et al.,
// CVPR 2014, applied to the voxels themselves instead of supervoxels). Two
// touching objects meet at a concave crease (a box on a box, a can against a
// box); the faces of one convex object meet at convex edges. The regions
// refine the Euclidean clusters: every region lies within one cluster, and
// every voxel of a cluster ends in one region. No PCL type.
#pragma once

#include "finst/normals.hpp"
#include "finst/voxel_grid.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace finst {

/// The colour cue, where the cloud has colour: neighbouring regions of one
/// Euclidean cluster whose mean colours are alike in both brightness and hue
/// are one object that its shape cut (the inside and the outside of a bowl
/// across its thin rim, a mug's handle).
struct ColourJoin {
  bool enabled = true;
  float max_rgb = 45.0f;     ///< mean colours within this RGB distance (0–255 a channel)
  float max_chroma = 12.0f;  ///< ... and chromaticities r,g,b/(r+g+b)·255 within this distance
  std::size_t min_contacts = 3;  ///< neighbouring voxel pairs between the two regions, at least
  /// [0–255] neighbouring voxels whose mean colours differ by more are not
  /// joined by shape either (a colour edge); a boundary they make stands
  /// only where it also runs along a crease (min_crease_share). 0: no RGB edges.
  float edge_rgb = 80.0f;
  /// [0–255] ... or whose chromaticities (r, g, b)/(r+g+b)·255 differ by
  /// more: a change of hue at any brightness. 0: no hue edges.
  float edge_chroma = 30.0f;
  /// [0–255] a voxel whose points' chromaticities spread (root mean square
  /// distance from their mean) by more than this straddles a colour boundary
  /// (two boxes of different colours stacked face-flush): it joins no
  /// neighbour until the regions are made, then the region it touches most —
  /// its blended colour no longer bridges the colour edge. Two colours d
  /// apart blended half and half spread by d/2: at 16, a boundary between
  /// colours 32 or more apart, just over edge_chroma (30). 0: off.
  float mixed_chroma = 16.0f;
  /// A gentle boundary between two regions (crease_deg) joins them only
  /// where their mean colours are alike (within edge_rgb and edge_chroma):
  /// the top of a lower box, a voxel or two wide around the box on it, has
  /// normals blended with both and would chain two boxes of different
  /// colours. false: every gentle boundary joins.
  bool gentle_alike = true;
  /// A region too small or thin to stand (ConvexParams::min_region,
  /// max_border_share) joins, of its neighbours, the one it touches most
  /// among those of alike mean colour (within edge_rgb and edge_chroma),
  /// where any is: the narrow front face of an upper box, its normals
  /// blended with both edges, is of the box's colour, not of the lower box
  /// whose face it is flush with. false: the one it touches most.
  bool small_alike = true;
  /// In the test of two regions that only a band of mixed voxels parts
  /// (ConvexParams::min_crease_share over the band's connections), steps —
  /// convex connections the sanity criterion cannot decide — count as
  /// creases too. false: concave connections only. A print that ends at a
  /// box's convex edge blends the normals there into steps; two boxes
  /// stacked meet at a concave crease, or flush.
  bool mixed_steps = false;
  /// [m] a boundary of colour edges without a crease (what a print makes)
  /// still parts two regions stacked one on the other: along the table's
  /// normal (given to convex_regions as `up`) the upper one rises above the
  /// lower one's top by more than this, their heights overlap by at most
  /// this, and the lower one's top is a ledge — a voxel facing up (within
  /// 30°) at its top height within this, in it or beside it. Two boxes of
  /// different colours stacked face-flush meet so, the lower top showing
  /// beside the upper box; the lower part of a print ends on an upright
  /// face. 0: off (every crease-less colour boundary is a print).
  float stack_margin = 0.01f;
  void validate() const {
    if (!(stack_margin >= 0) || !std::isfinite(stack_margin))
      throw std::invalid_argument("finst::ColourJoin: stack_margin must be finite and >= 0");
    if (!(mixed_chroma >= 0) || !std::isfinite(mixed_chroma))
      throw std::invalid_argument("finst::ColourJoin: mixed_chroma must be finite and >= 0");
    if (!(max_rgb >= 0) || !std::isfinite(max_rgb)) throw std::invalid_argument("finst::ColourJoin: max_rgb must be finite and >= 0");
    if (!(max_chroma >= 0) || !std::isfinite(max_chroma))
      throw std::invalid_argument("finst::ColourJoin: max_chroma must be finite and >= 0");
    if (!(edge_chroma >= 0) || !std::isfinite(edge_chroma))
      throw std::invalid_argument("finst::ColourJoin: edge_chroma must be finite and >= 0");
    if (!(edge_rgb >= 0) || !std::isfinite(edge_rgb)) throw std::invalid_argument("finst::ColourJoin: edge_rgb must be finite and >= 0");
    if (min_contacts < 1) throw std::invalid_argument("finst::ColourJoin: min_contacts must be >= 1");
  }
};

struct ConvexParams {
  NormalParams normals;
  /// [deg] concave connections whose normals differ by less than this are
  /// still joined (surface noise, gently curved objects)
  float concavity_deg = 5.0f;
  /// Convex connections whose normals' crossing line runs along the line
  /// between the voxels are undecidable (a step, not an edge): not joined.
  bool sanity = true;
  /// [voxels] smaller regions join the neighbouring region they touch most
  /// (the voxels along a crease, whose normals are blends of both sides)
  std::size_t min_region = 20;
  /// [deg] two regions are cut apart only where the normals across their
  /// boundary differ by this much on average (a crease); gentler boundaries
  /// (the inside of a bowl or a mug, cut voxel by voxel) are joined again,
  /// where the two regions' colours are alike (ColourJoin::gentle_alike).
  /// 0: every cut stands.
  float crease_deg = 15.0f;
  /// Two regions stay apart only where at least this share of the cut
  /// connections between them are creases (concave, or steps) rather than
  /// colour edges (ColourJoin::edge_rgb): a printed face is not cut.
  float min_crease_share = 0.15f;
  /// A region of which at least this share of voxels border another region
  /// is a crease, not an object: it joins the region it touches most.
  /// 1: only `min_region` decides.
  float max_border_share = 0.8f;
  /// Boundaries of no crease on average (crease_deg) are joined before the
  /// print rule (min_crease_share) judges the regions they make; false:
  /// both rules judge the regions as convexity left them, in one pass.
  bool gentle_first = true;
  ColourJoin colour;
  void validate() const {
    normals.validate();
    colour.validate();
    if (!(concavity_deg >= 0 && concavity_deg <= 180))
      throw std::invalid_argument("finst::ConvexParams: concavity_deg must be in [0, 180]");
    if (!(min_crease_share >= 0 && min_crease_share <= 1))
      throw std::invalid_argument("finst::ConvexParams: min_crease_share must be in [0, 1]");
    if (!(max_border_share > 0 && max_border_share <= 1))
      throw std::invalid_argument("finst::ConvexParams: max_border_share must be in (0, 1]");
    if (min_region > (std::size_t{1} << 30)) throw std::invalid_argument("finst::ConvexParams: min_region is absurd");
  }
};

namespace detail {
/// A colour's chromaticity (r, g, b)/(r+g+b), scaled to 0–255.
inline Eigen::Vector3f chromaticity(const Eigen::Vector3f& c) { return c * (255.0f / std::max(1.0f, c.sum())); }

/// The cosine of the angle between `a` and `b`, in [−1, 1].
inline float cosine(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::clamp(a.dot(b) / std::sqrt(a.squaredNorm() * b.squaredNorm()), -1.0f, 1.0f);
}
/// An angle in degrees from its cosine.
inline float degrees_of_cosine(float c) { return std::acos(c) * (180.0f / 3.14159265358979f); }
inline float angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return degrees_of_cosine(cosine(a, b)); }
}  // namespace detail

/// How two neighbouring surface patches connect (convex_connection).
enum class Connection {
  joined,   ///< flat or convex: one surface
  concave,  ///< a crease between two surfaces
  step,     ///< convex by sign, but undecidable (the sanity criterion)
};

namespace detail {
/// classify_connection with its thresholds worked out once.
struct ConnectionTest {
  explicit ConnectionTest(const ConvexParams& p)
      : cos_concavity(std::cos(p.concavity_deg * (3.14159265358979f / 180.0f))), sanity(p.sanity) {}
  float cos_concavity;
  bool sanity;
  Connection operator()(const Eigen::Vector3f& ps, const Eigen::Vector3f& ns, const Eigen::Vector3f& pt,
                        const Eigen::Vector3f& nt) const {
    if (!ns.allFinite() || !nt.allFinite()) return Connection::joined;
    if (ns.dot(nt) > cos_concavity) return Connection::joined;  // normals within concavity_deg
    const Eigen::Vector3f d = ps - pt;
    if (!((ns - nt).dot(d) > 0)) return Connection::concave;
    if (!sanity) return Connection::joined;
    const Eigen::Vector3f crossing = ns.cross(nt);
    if (!(crossing.squaredNorm() > 0) || !(d.squaredNorm() > 0)) return Connection::step;
    const float beta = angle_deg(ns, nt), theta = angle_deg(crossing, d);
    const float folded = std::min(theta, 180.0f - theta);
    return folded >= 60.0f / (1.0f + std::exp(-0.25f * (beta - 25.0f))) ? Connection::joined : Connection::step;
  }
};
}  // namespace detail

/// How two neighbouring surface patches (centroids `ps`, `pt`, unit normals
/// `ns`, `nt`, both turned towards the eye) connect: joined when flat
/// (normals within `concavity_deg`) or convex — (ns − nt)·(ps − pt) > 0, each
/// normal leaning away from the other patch — unless, with `sanity`, the line
/// ns × nt where the two planes cross is closer in direction to ps − pt than
/// 60° / (1 + e^(−0.25 (β − 25°))) for normals β apart (a step). A patch
/// without a normal (NaN) is joined: location alone decides there.
inline Connection classify_connection(const Eigen::Vector3f& ps, const Eigen::Vector3f& ns, const Eigen::Vector3f& pt,
                                      const Eigen::Vector3f& nt, const ConvexParams& params) {
  return detail::ConnectionTest(params)(ps, ns, pt, nt);
}

/// Whether two neighbouring patches are one surface (classify_connection).
inline bool convex_connection(const Eigen::Vector3f& ps, const Eigen::Vector3f& ns, const Eigen::Vector3f& pt,
                              const Eigen::Vector3f& nt, const ConvexParams& params) {
  return classify_connection(ps, ns, pt, nt, params) == Connection::joined;
}

namespace detail {
/// The non-empty lists of `groups`, each sorted, largest first, then by
/// first element.
inline std::vector<std::vector<int>> sorted_regions(std::vector<std::vector<int>>& groups) {
  std::vector<std::vector<int>> out;
  for (auto& m : groups)
    if (!m.empty()) {
      std::sort(m.begin(), m.end());
      out.push_back(std::move(m));
    }
  std::stable_sort(out.begin(), out.end(), [](const std::vector<int>& x, const std::vector<int>& y) {
    return x.size() != y.size() ? x.size() > y.size() : x.front() < y.front();
  });
  return out;
}

inline int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

/// Joins the sets of `x` and `y` (the smaller root becomes the parent).
inline void unite(std::vector<int>& parent, int x, int y) {
  const int a = find_root(parent, x), b = find_root(parent, y);
  if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
}

/// The regions `regions` joined as the sets of `parent` (one entry per
/// region) say, in sorted_regions' order.
inline std::vector<std::vector<int>> joined_regions(std::vector<int>& parent, const std::vector<std::vector<int>>& regions) {
  std::vector<std::vector<int>> groups(regions.size());
  for (std::size_t r = 0; r < regions.size(); ++r) {
    auto& to = groups[static_cast<std::size_t>(find_root(parent, static_cast<int>(r)))];
    to.insert(to.end(), regions[r].begin(), regions[r].end());
  }
  return sorted_regions(groups);
}

/// Sorts `items` (each with region roots `a` ≤ `b`) by their pair of regions
/// and calls `run(first, last)` once for each pair's run of items.
template <typename Item, typename Run>
void for_each_region_pair(std::vector<Item>& items, Run&& run) {
  std::sort(items.begin(), items.end(), [](const Item& x, const Item& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  for (auto i = items.begin(); i != items.end();) {
    auto e = i;
    while (e != items.end() && e->a == i->a && e->b == i->b) ++e;
    run(i, e);
    i = e;
  }
}

/// The voxels flagged `mixed` (each its own root in `parent`, in no list of
/// `members`) join, wave by wave, the region (root) their placed neighbours
/// (`neighbours(k, 1, visit)`) most belong to (ties: the larger region); when
/// no wave places any, the next looks up to `reach` cells away (as a small
/// region does), so that a group the cluster's 2-cell reach alone connects is
/// no segment of its own; a group that touches no region within `reach` is
/// a region of its own.
template <typename Neighbours>
void place_mixed(std::vector<char> mixed, std::vector<int>& parent, std::vector<std::vector<int>>& members, int reach,
                 Neighbours&& neighbours) {
  std::vector<int> waiting;
  for (std::size_t k = 0; k < mixed.size(); ++k)
    if (mixed[k]) waiting.push_back(static_cast<int>(k));
  std::vector<std::pair<int, int>> contacts, placed;
  int radius = 1;
  while (!waiting.empty()) {
    placed.clear();
    for (const int k : waiting) {
      contacts.clear();
      neighbours(static_cast<std::size_t>(k), radius, [&](std::size_t j) {
        if (mixed[j]) return;
        const int o = find_root(parent, static_cast<int>(j));
        auto it = std::find_if(contacts.begin(), contacts.end(), [&](const auto& c) { return c.first == o; });
        if (it == contacts.end()) contacts.emplace_back(o, 1);
        else ++it->second;
      });
      if (contacts.empty()) continue;
      const auto best = std::max_element(contacts.begin(), contacts.end(), [&](const auto& a, const auto& b) {
        if (a.second != b.second) return a.second < b.second;
        return members[static_cast<std::size_t>(a.first)].size() < members[static_cast<std::size_t>(b.first)].size();
      });
      placed.emplace_back(k, best->first);
    }
    if (placed.empty()) {
      if (radius >= reach) break;
      ++radius;
      continue;
    }
    radius = 1;
    for (const auto& [k, root] : placed) {  // after the wave: its order does not matter
      mixed[static_cast<std::size_t>(k)] = 0;
      parent[static_cast<std::size_t>(k)] = root;
      members[static_cast<std::size_t>(root)].push_back(k);
    }
    waiting.erase(std::remove_if(waiting.begin(), waiting.end(), [&](int k) { return !mixed[static_cast<std::size_t>(k)]; }), waiting.end());
  }
  // Groups touching no region: regions of their own (connected among themselves).
  for (const int k : waiting)
    neighbours(static_cast<std::size_t>(k), 1, [&](std::size_t j) {
      if (!mixed[j]) return;
      unite(parent, k, static_cast<int>(j));
    });
  for (const int k : waiting) members[static_cast<std::size_t>(find_root(parent, k))].push_back(k);
}
}  // namespace detail

/// The convex regions of `clusters` (lists of positions into `voxels`, voxels
/// of `grid`; e.g. the Euclidean clusters of their centroids): per region its
/// positions, ascending; regions largest first, then by first position.
/// `normals[k]` is the normal of voxels[k] (voxel_normals). Voxels in no
/// cluster are in no region. Neighbours are the 26 cells around a voxel; a
/// region below `min_region` joins the region of its cluster it touches most
/// (over the cube of `reach` cells when it touches none at one cell), until
/// every region is large enough or alone in its cluster. With `colours`
/// (mean RGB per voxel), a NaN colour marks a voxel of mixed colours
/// (ColourJoin::mixed_chroma): it is left out until the regions are made,
/// then joins the region of its cluster it touches most (in waves, so a
/// band of them follows the regions on either side). `up`, the table's
/// normal (zero: none), enables the stacking test of ColourJoin::stack_margin.
inline std::vector<std::vector<int>> convex_regions(const VoxelGrid& grid, const std::vector<int>& voxels,
                                                    const std::vector<Eigen::Vector3f>& normals,
                                                    const std::vector<std::vector<int>>& clusters,
                                                    const ConvexParams& params, int reach = 2,
                                                    const std::vector<Eigen::Vector3f>& colours = {},
                                                    const VoxelNeighbours* index = nullptr,
                                                    const Eigen::Vector3f& up = Eigen::Vector3f::Zero()) {
  params.validate();
  if (normals.size() != voxels.size()) throw std::invalid_argument("finst::convex_regions: one normal per voxel");
  if (!colours.empty() && colours.size() != voxels.size()) throw std::invalid_argument("finst::convex_regions: one colour per voxel");
  const bool colour_edges = !colours.empty() && params.colour.enabled && (params.colour.edge_rgb > 0 || params.colour.edge_chroma > 0);
  const float edge_rgb = params.colour.edge_rgb > 0 ? params.colour.edge_rgb : std::numeric_limits<float>::infinity();
  const float edge_chroma = params.colour.edge_chroma > 0 ? params.colour.edge_chroma : std::numeric_limits<float>::infinity();
  const std::size_t n = voxels.size();
  std::vector<int> cluster_of(n, -1), position(grid.size(), -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const int k : clusters[c]) cluster_of[static_cast<std::size_t>(k)] = static_cast<int>(c);
  for (std::size_t k = 0; k < n; ++k)
    if (cluster_of[k] >= 0) position[static_cast<std::size_t>(voxels[k])] = static_cast<int>(k);
  std::optional<VoxelNeighbours> own;
  if (!index) index = &own.emplace(grid, voxels, [&](std::size_t v) { return position[v] >= 0; });
  const detail::ConnectionTest test(params);
  // Voxels of mixed colours: in no region until the end.
  std::vector<char> mixed(n, 0);
  std::size_t mixed_count = 0;
  if (colour_edges)
    for (std::size_t k = 0; k < n; ++k)
      if (cluster_of[k] >= 0 && !colours[k].allFinite()) mixed[k] = 1, ++mixed_count;
  const auto any_neighbours = [&](std::size_t k, int r, auto&& visit) {
    index->for_each_neighbour(grid.cells[static_cast<std::size_t>(voxels[k])], r, [&](int u) {
      const int j = position[static_cast<std::size_t>(u)];
      if (j >= 0 && j != static_cast<int>(k) && cluster_of[static_cast<std::size_t>(j)] == cluster_of[k])
        visit(static_cast<std::size_t>(j));
    });
  };
  // Two colours within edge_rgb and edge_chroma: no colour edge between them.
  const auto no_colour_edge = [&](const Eigen::Vector3f& x, const Eigen::Vector3f& y) {
    return (x - y).norm() < edge_rgb && (detail::chromaticity(x) - detail::chromaticity(y)).norm() < edge_chroma;
  };
  const auto neighbours = [&](std::size_t k, int r, auto&& visit) {
    any_neighbours(k, r, [&](std::size_t j) {
      if (!mixed[j]) visit(j);
    });
  };
  // Regions: connected components over the convex connections.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  struct Cut {
    int a, b;
    float cos_beta;  // the cosine of the normals' angle (the angle itself only where it is needed)
    bool concave;  // a crease (not a colour edge)
  };
  std::vector<Cut> cuts;
  for (std::size_t k = 0; k < n; ++k) {
    if (cluster_of[k] < 0 || mixed[k]) continue;
    const Eigen::Vector3f& p = grid.centroids[static_cast<std::size_t>(voxels[k])];
    index->for_each_later_neighbour(grid.cells[static_cast<std::size_t>(voxels[k])], [&](int u) {
      const int at = position[static_cast<std::size_t>(u)];
      if (at < 0 || mixed[static_cast<std::size_t>(at)] || cluster_of[static_cast<std::size_t>(at)] != cluster_of[k]) return;
      const auto j = static_cast<std::size_t>(at);
      const Connection shape = test(p, normals[k], grid.centroids[static_cast<std::size_t>(voxels[j])], normals[j]);
      const bool colour = !colour_edges || no_colour_edge(colours[k], colours[j]);
      if (shape == Connection::joined && colour) {
        detail::unite(parent, static_cast<int>(k), static_cast<int>(j));
      } else if (params.crease_deg > 0 || colour_edges) {
        const bool concave = shape != Connection::joined;
        cuts.push_back({static_cast<int>(k), static_cast<int>(j), concave ? detail::cosine(normals[k], normals[j]) : 1.0f, concave});
      }
    });
  }
  // With `up` and colour: each region's range of heights (its voxels'
  // centroids along `up`), as the components now stand, for the stacking
  // test of the two print rules below.
  const bool stacking = colour_edges && params.colour.stack_margin > 0 && up.allFinite() && up.squaredNorm() > 0;
  std::vector<float> lowest, highest;
  std::vector<char> ledge;  // per root: a surface facing up at its top, in it or beside it
  bool ledges_found = false;
  const float cos_up = std::cos(30.0f * (3.14159265358979f / 180.0f));
  const Eigen::Vector3f u = stacking ? Eigen::Vector3f(up.normalized()) : Eigen::Vector3f::Zero();
  const auto height = [&](std::size_t k) { return u.dot(grid.centroids[static_cast<std::size_t>(voxels[k])]); };
  const auto measure_heights = [&] {
    if (!stacking) return;
    const float inf = std::numeric_limits<float>::infinity();
    lowest.assign(n, inf), highest.assign(n, -inf);
    ledges_found = false;
    for (std::size_t k = 0; k < n; ++k)
      if (cluster_of[k] >= 0 && !mixed[k]) {
        const auto r = static_cast<std::size_t>(detail::find_root(parent, static_cast<int>(k)));
        const float h = height(k);
        lowest[r] = std::min(lowest[r], h), highest[r] = std::max(highest[r], h);
      }
  };
  const auto find_ledges = [&] {
    ledge.assign(n, 0);
    const float margin = params.colour.stack_margin;
    const auto facing_up = [&](std::size_t j, std::size_t r) {
      return std::abs(u.dot(normals[j])) >= cos_up && std::abs(height(j) - highest[r]) <= margin;
    };
    for (std::size_t k = 0; k < n; ++k) {
      if (cluster_of[k] < 0 || mixed[k]) continue;
      const auto r = static_cast<std::size_t>(detail::find_root(parent, static_cast<int>(k)));
      if (ledge[r] || highest[r] - height(k) > 2 * margin) continue;  // only voxels near the region's top
      if (facing_up(k, r)) {
        ledge[r] = 1;
        continue;
      }
      any_neighbours(k, 1, [&](std::size_t j) {
        if (!ledge[r] && facing_up(j, r)) ledge[r] = 1;
      });
    }
    ledges_found = true;
  };
  // One region on the other: the upper one rises above the lower one's top
  // by more than stack_margin, their heights overlap by at most that, and
  // the lower one's top is a ledge — a surface facing up, in it or beside
  // it (the part of a print below its edge ends on an upright face).
  const auto stacked = [&](int x, int y) {
    if (!stacking) return false;
    auto a = static_cast<std::size_t>(x), b = static_cast<std::size_t>(y);
    if (highest[a] > highest[b]) std::swap(a, b);
    const float margin = params.colour.stack_margin;
    if (!(highest[b] - highest[a] > margin && highest[a] - lowest[b] <= margin)) return false;
    if (!ledges_found) find_ledges();
    return ledge[a] != 0;
  };
  // Boundaries between two regions that are no crease on average are joined.
  // Each cut between the roots of its two regions; cuts inside one region
  // decide nothing.
  const auto between_roots = [&] {
    for (auto& c : cuts) {
      c.a = detail::find_root(parent, c.a), c.b = detail::find_root(parent, c.b);
      if (c.a > c.b) std::swap(c.a, c.b);
    }
    cuts.erase(std::remove_if(cuts.begin(), cuts.end(), [](const Cut& c) { return c.a == c.b; }), cuts.end());
  };
  if (!cuts.empty()) {
    between_roots();
    // With `gentle_alike`, each region's mean colour, as the components
    // left it (so that the joins below do not depend on their order).
    std::vector<Eigen::Vector3f> region_colour;
    std::vector<float> region_count;
    if (colour_edges && params.colour.gentle_alike) {
      region_colour.assign(n, Eigen::Vector3f::Zero()), region_count.assign(n, 0.0f);
      for (std::size_t k = 0; k < n; ++k)
        if (cluster_of[k] >= 0 && !mixed[k]) {
          const auto r = static_cast<std::size_t>(detail::find_root(parent, static_cast<int>(k)));
          region_colour[r] += colours[k], region_count[r] += 1;
        }
      for (std::size_t r = 0; r < n; ++r) region_colour[r] /= std::max(1.0f, region_count[r]);
    }
    measure_heights();
    const auto alike = [&](int x, int y) {  // no colour edge between the two regions' means
      return region_colour.empty() ||
             no_colour_edge(region_colour[static_cast<std::size_t>(x)], region_colour[static_cast<std::size_t>(y)]);
    };
    // A boundary mostly of colour edges (few creases along it) cuts nothing
    // unless one region is stacked on the other (the print rule), and
    // neither does a gentle one (creases below crease_deg on average)
    // between regions of alike colour. With `gentle_first`, the gentle
    // boundaries are joined first and the print rule then judges the
    // regions they make, so that a sliver along a gentle crease (the bottom
    // row of a box's face) is judged as the face it belongs to.
    enum class Rule { both, gentle, print };
    const auto join_boundaries = [&](Rule rule) {
      detail::for_each_region_pair(cuts, [&](auto first, auto last) {
        std::size_t concave = 0;
        double sum = 0;
        for (auto c = first; c != last; ++c)
          if (c->concave) sum += static_cast<double>(detail::degrees_of_cosine(c->cos_beta)), ++concave;
        const auto all = static_cast<double>(last - first);
        const auto print = [&] {
          return static_cast<double>(concave) < static_cast<double>(params.min_crease_share) * all && !stacked(first->a, first->b);
        };
        const auto gentle = [&] {
          return sum < static_cast<double>(params.crease_deg) * static_cast<double>(concave) && alike(first->a, first->b);
        };
        if ((rule != Rule::gentle && print()) || (rule != Rule::print && gentle())) detail::unite(parent, first->a, first->b);
      });
    };
    if (!params.gentle_first) {
      join_boundaries(Rule::both);
    } else {
      join_boundaries(Rule::gentle);
      between_roots();
      measure_heights();  // of the joined regions (their ledges are found anew)
      join_boundaries(Rule::print);
    }
  }
  // Two regions that only a band of mixed voxels parts are cut apart there
  // only where the band runs along a crease as well (min_crease_share of
  // its voxels meet one of the two across a concave connection, or a step
  // with `mixed_steps`):
  // a print on a face is one surface, two boxes stacked face-flush are not.
  if (mixed_count > 0) {
    struct Band {
      int a, b;
      int connections, creases;  // of the band voxel with either region
    };
    std::vector<Band> band;
    struct Touch {
      int root, connections, creases;
    };
    std::vector<Touch> touching;
    for (std::size_t m = 0; m < n; ++m) {
      if (!mixed[m]) continue;
      touching.clear();
      const Eigen::Vector3f& p = grid.centroids[static_cast<std::size_t>(voxels[m])];
      neighbours(m, 1, [&](std::size_t j) {
        const int r = detail::find_root(parent, static_cast<int>(j));
        const Connection c = test(p, normals[m], grid.centroids[static_cast<std::size_t>(voxels[j])], normals[j]);
        const bool crease = c == Connection::concave || (params.colour.mixed_steps && c == Connection::step);
        auto it = std::find_if(touching.begin(), touching.end(), [&](const Touch& t) { return t.root == r; });
        if (it == touching.end()) touching.push_back({r, 1, crease ? 1 : 0});
        else ++it->connections, it->creases += crease;
      });
      for (std::size_t x = 0; x < touching.size(); ++x)
        for (std::size_t y = x + 1; y < touching.size(); ++y) {
          const auto [a, b] = std::minmax(touching[x].root, touching[y].root);
          band.push_back({a, b, touching[x].connections + touching[y].connections, touching[x].creases + touching[y].creases});
        }
    }
    measure_heights();
    detail::for_each_region_pair(band, [&](auto first, auto last) {
      double connections = 0, creases = 0;
      for (auto b = first; b != last; ++b) connections += b->connections, creases += b->creases;
      if (creases < static_cast<double>(params.min_crease_share) * connections && !stacked(first->a, first->b))
        detail::unite(parent, first->a, first->b);
    });
  }
  // Members of every root (each voxel's root found once: the border pass
  // below reads it per pair).
  std::vector<std::vector<int>> members(n);
  std::vector<int> root_of(n, -1);
  for (std::size_t k = 0; k < n; ++k)
    if (cluster_of[k] >= 0 && !mixed[k]) {
      root_of[k] = detail::find_root(parent, static_cast<int>(k));
      members[static_cast<std::size_t>(root_of[k])].push_back(static_cast<int>(k));
    }
  // Small regions, and thin ones (a crease: most of their voxels border
  // another region), join the neighbour they touch most, smallest first.
  std::vector<int> border(n, 0);  // per root: its voxels next to another region
  if (params.max_border_share < 1) {
    // A voxel is at a border when a neighbour of its cluster (not mixed)
    // has another root; the relation is symmetric, so each pair is seen once.
    std::vector<char> at_border(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      if (root_of[k] < 0) continue;
      index->for_each_later_neighbour(grid.cells[static_cast<std::size_t>(voxels[k])], [&](int u) {
        const int j = position[static_cast<std::size_t>(u)];
        if (j < 0 || cluster_of[static_cast<std::size_t>(j)] != cluster_of[k]) return;
        const int other = root_of[static_cast<std::size_t>(j)];
        if (other >= 0 && other != root_of[k]) at_border[k] = 1, at_border[static_cast<std::size_t>(j)] = 1;
      });
    }
    for (std::size_t k = 0; k < n; ++k)
      if (at_border[k]) ++border[static_cast<std::size_t>(root_of[k])];
  }
  const auto absorbed = [&](std::size_t r) {
    if (members[r].empty()) return false;
    const double size = static_cast<double>(members[r].size());
    return members[r].size() < params.min_region || static_cast<double>(border[r]) >= static_cast<double>(params.max_border_share) * size;
  };
  std::vector<int> small;
  for (std::size_t r = 0; r < n; ++r)
    if (!members[r].empty() && absorbed(r)) small.push_back(static_cast<int>(r));
  std::stable_sort(small.begin(), small.end(), [&](int a, int b) {
    return members[static_cast<std::size_t>(a)].size() < members[static_cast<std::size_t>(b)].size();
  });
  std::vector<std::pair<int, int>> contacts;  // (root, count)
  // With small_alike, per root the sum of its members' colours, kept through the joins below.
  std::vector<Eigen::Vector3f> colour_sum;
  if (colour_edges && params.colour.small_alike && !small.empty()) {
    colour_sum.assign(n, Eigen::Vector3f::Zero());
    for (std::size_t k = 0; k < n; ++k)
      if (root_of[k] >= 0) colour_sum[static_cast<std::size_t>(root_of[k])] += colours[k];
  }
  const auto mean_colour = [&](int root) -> Eigen::Vector3f {
    return colour_sum[static_cast<std::size_t>(root)] / static_cast<float>(members[static_cast<std::size_t>(root)].size());
  };
  for (const int r : small) {
    const int root = detail::find_root(parent, r);
    if (root != r || !absorbed(static_cast<std::size_t>(r))) continue;  // joined already, or grown by joins
    for (const int at : {1, reach}) {
      contacts.clear();
      for (const int k : members[static_cast<std::size_t>(r)])
        neighbours(static_cast<std::size_t>(k), at, [&](std::size_t j) {
          const int o = detail::find_root(parent, static_cast<int>(j));
          if (o == r) return;
          auto it = std::find_if(contacts.begin(), contacts.end(), [&](const auto& c) { return c.first == o; });
          if (it == contacts.end()) contacts.emplace_back(o, 1);
          else ++it->second;
        });
      if (!contacts.empty() || at >= reach) break;
    }
    if (contacts.empty()) continue;
    // With small_alike, only the neighbours of alike mean colour, where any is.
    if (!colour_sum.empty() && contacts.size() > 1) {
      const Eigen::Vector3f own = mean_colour(r);
      const auto unlike = [&](const std::pair<int, int>& c) { return !no_colour_edge(own, mean_colour(c.first)); };
      if (!std::all_of(contacts.begin(), contacts.end(), unlike)) contacts.erase(std::remove_if(contacts.begin(), contacts.end(), unlike), contacts.end());
    }
    const auto best = std::max_element(contacts.begin(), contacts.end(), [&](const auto& a, const auto& b) {
      if (a.second != b.second) return a.second < b.second;
      return members[static_cast<std::size_t>(a.first)].size() < members[static_cast<std::size_t>(b.first)].size();
    });
    const int into = best->first;
    parent[static_cast<std::size_t>(r)] = into;
    auto& to = members[static_cast<std::size_t>(into)];
    to.insert(to.end(), members[static_cast<std::size_t>(r)].begin(), members[static_cast<std::size_t>(r)].end());
    members[static_cast<std::size_t>(r)].clear();
    if (!colour_sum.empty()) colour_sum[static_cast<std::size_t>(into)] += colour_sum[static_cast<std::size_t>(r)];
    border[static_cast<std::size_t>(into)] += border[static_cast<std::size_t>(r)];  // a bound: some of them are inside now
  }
  if (mixed_count > 0) detail::place_mixed(mixed, parent, members, reach, any_neighbours);
  return detail::sorted_regions(members);
}

/// Joins the neighbouring `regions` (lists of positions into `voxels`, as
/// convex_regions gives them) of one cluster (`cluster_of[k]` for position
/// k) whose mean colours `colour` (RGB, 0–255, one per region) are alike
/// (ColourJoin). Returns the joined regions in convex_regions' order.
inline std::vector<std::vector<int>> join_regions_by_colour(const VoxelGrid& grid, const std::vector<int>& voxels,
                                                            std::vector<std::vector<int>> regions,
                                                            const std::vector<Eigen::Vector3f>& colour,
                                                            const std::vector<int>& cluster_of, const ColourJoin& params,
                                                            const VoxelNeighbours* index = nullptr) {
  params.validate();
  if (colour.size() != regions.size()) throw std::invalid_argument("finst::join_regions_by_colour: one colour per region");
  if (cluster_of.size() != voxels.size()) throw std::invalid_argument("finst::join_regions_by_colour: one cluster per voxel");
  if (!params.enabled || regions.size() < 2) return regions;
  std::vector<int> region_cluster(regions.size(), -1);
  for (std::size_t r = 0; r < regions.size(); ++r)
    if (!regions[r].empty()) region_cluster[r] = cluster_of[static_cast<std::size_t>(regions[r].front())];
  std::vector<int> region_of(grid.size(), -1);
  std::vector<int> listed;
  for (std::size_t r = 0; r < regions.size(); ++r)
    for (const int k : regions[r]) {
      const int v = voxels[static_cast<std::size_t>(k)];
      region_of[static_cast<std::size_t>(v)] = static_cast<int>(r);
      listed.push_back(v);
    }
  std::optional<VoxelNeighbours> own;
  if (!index) index = &own.emplace(grid, listed, [](std::size_t) { return true; });
  std::vector<std::pair<int, int>> pairs;  // (lower region, higher region) per touching voxel pair
  for (const int v : listed) {
    const int a = region_of[static_cast<std::size_t>(v)];
    index->for_each_neighbour(grid.cells[static_cast<std::size_t>(v)], 1, [&](int u) {
      const int b = region_of[static_cast<std::size_t>(u)];
      if (a < b && region_cluster[static_cast<std::size_t>(a)] == region_cluster[static_cast<std::size_t>(b)]) pairs.emplace_back(a, b);
    });
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> parent(regions.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t i = 0; i < pairs.size();) {
    std::size_t e = i;
    while (e < pairs.size() && pairs[e] == pairs[i]) ++e;
    const auto [a, b] = pairs[i];
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    if (e - i >= params.min_contacts && (colour[ua] - colour[ub]).norm() < params.max_rgb &&
        (detail::chromaticity(colour[ua]) - detail::chromaticity(colour[ub])).norm() < params.max_chroma) {
      detail::unite(parent, a, b);
    }
    i = e;
  }
  return detail::joined_regions(parent, regions);
}

}  // namespace finst
