// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The ambiguity graph (the paper's eq 7–9, Fig. 4–8; SPEC §3): nodes are the
// previous frame's true objects and this frame's candidates; arcs run between
// the two sets in both directions, an arc from parent i to child j meaning "j
// is (a part of) i", with cost dKL(O_j ‖ O_i) (eq 8; smaller is stronger).
// The first cut erases both arcs of a pair whose gate exceeds alpha (eq 9);
// the greedy second cut (Fig. 8) removes arcs until no child has two parents
// (constraint 2) and no node is both parent and child (constraint 3). The
// classification then names every candidate clear (matched or new), part of
// a falsely separated object, or falsely merged. Small dense matrices;
// independent of PCL.
#pragma once

#include "finst/distances.hpp"
#include "finst/gaussian.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace finst {

/// The gate of the first cut.
enum class AmbiguityGate {
  normalized_l2,  ///< normalized_l2 (SPEC §2), in [0, 2]; eq 9 compares its half with alpha
  mean_gate,      ///< 1 − exp(−½ δᵀ(Σi+Σj)⁻¹δ), shape-free, in [0, 1)
};

struct AmbiguityParams {
  /// The default from a sweep on the stacking scenario, seed 3 (docs/results.md):
  /// with normalized_l2 a small object beside the middle of a merged segment
  /// is cut away from it and the merge is never seen.
  AmbiguityGate gate = AmbiguityGate::mean_gate;
  double alpha = 0.99;  ///< eq 9: arcs with gate/2 > alpha are erased (mean_gate: gate > alpha; 0.99 ≈ 3 Mahalanobis units)
  /// Of the two arcs of a pair, keep only the one whose parent is the larger
  /// Gaussian (larger |Σ|): a part is smaller than its whole. Without it the
  /// two near-equal costs of an object and the segment it forms with a small
  /// neighbour decide the direction by noise, and a grasped object vanishes
  /// into the hand's segment (measured on the stacking scenario: docs/results.md).
  bool parent_is_larger = true;
  /// A previous object the second cut leaves without an arc, though a
  /// candidate could hold it (the first cut kept an arc from that candidate
  /// to it), is taken to be in that candidate, which becomes falsely merged:
  /// the box set down on another, whose own arc to their joint segment was
  /// the cheaper. Off: such an object is unobserved and leaves the graph
  /// (the paper). Measured on the stacking scenario (docs/results.md).
  bool rescue_lost = true;
  void validate() const {
    if (!(alpha > 0 && alpha < 1)) throw std::invalid_argument("finst::AmbiguityParams: alpha must be in (0, 1)");
  }
};

/// Arcs of the graph as two dense cost matrices; +∞ marks no arc.
/// down(p, c): parent p (previous object) → child c (candidate);
/// up(c, p): parent c (candidate) → child p (previous object).
/// Node ids for ties: previous objects 0..P−1, candidates P..P+C−1.
struct AmbiguityArcs {
  Eigen::MatrixXd down;  ///< P × C
  Eigen::MatrixXd up;    ///< C × P
  Eigen::Index previous() const { return down.rows(); }
  Eigen::Index current() const { return down.cols(); }
  static double none() { return std::numeric_limits<double>::infinity(); }
};

/// Eq 8 costs and the first cut (eq 9) between the previous objects and the candidates.
template <typename Scalar>
AmbiguityArcs build_ambiguity_arcs(const std::vector<Gaussian<Scalar, 3>>& previous, const std::vector<Gaussian<Scalar, 3>>& current,
                                   const AmbiguityParams& params = {}) {
  params.validate();
  const auto p = static_cast<Eigen::Index>(previous.size()), c = static_cast<Eigen::Index>(current.size());
  AmbiguityArcs arcs{Eigen::MatrixXd::Constant(p, c, AmbiguityArcs::none()), Eigen::MatrixXd::Constant(c, p, AmbiguityArcs::none())};
  for (Eigen::Index i = 0; i < p; ++i)
    for (Eigen::Index j = 0; j < c; ++j) {
      const auto& a = previous[static_cast<std::size_t>(i)];
      const auto& b = current[static_cast<std::size_t>(j)];
      const double gate = params.gate == AmbiguityGate::normalized_l2 ? double(normalized_l2(a, b)) / 2.0 : double(mean_gate(a, b));
      if (gate > params.alpha) continue;  // the first cut erases both arcs of the pair
      const bool down = !params.parent_is_larger || a.log_det() >= b.log_det();
      const bool up = !params.parent_is_larger || b.log_det() >= a.log_det();
      if (down) arcs.down(i, j) = double(kl_divergence(b, a));  // child b given parent a
      if (up) arcs.up(j, i) = double(kl_divergence(a, b));      // child a given parent b
    }
  return arcs;
}

/// The greedy second cut (SPEC §3, Fig. 8): while a node breaks constraint 2
/// (in-degree > 1) or 3 (in- and out-degree ≥ 1), fix the cheapest arc
/// touching such a node that is not fixed yet — ties to lower tail, then
/// head id — and delete every arc that conflicts with it (the other arcs into
/// its child, the arcs out of its child, the arcs into its parent). Fixed
/// arcs stay. Ends in at most as many steps as there are arcs.
inline AmbiguityArcs second_cut(AmbiguityArcs arcs) {
  const Eigen::Index p = arcs.previous(), c = arcs.current(), n = p + c;
  if (arcs.up.rows() != c || arcs.up.cols() != p) throw std::invalid_argument("finst::second_cut: arc matrices of mismatched sizes");
  const double inf = AmbiguityArcs::none();
  // Unified view: cost(tail, head) over node ids.
  const auto cost = [&](Eigen::Index t, Eigen::Index h) -> double& { return t < p ? arcs.down(t, h - p) : arcs.up(t - p, h); };
  const auto exists = [&](Eigen::Index t, Eigen::Index h) {
    return (t < p) != (h < p) && cost(t, h) < inf;
  };
  std::vector<char> fixed(static_cast<std::size_t>(n * n), 0);
  std::vector<int> in(static_cast<std::size_t>(n)), out(static_cast<std::size_t>(n));
  for (;;) {
    std::fill(in.begin(), in.end(), 0), std::fill(out.begin(), out.end(), 0);
    for (Eigen::Index t = 0; t < n; ++t)
      for (Eigen::Index h = 0; h < n; ++h)
        if (exists(t, h)) ++out[static_cast<std::size_t>(t)], ++in[static_cast<std::size_t>(h)];
    const auto problematic = [&](Eigen::Index v) {
      const auto k = static_cast<std::size_t>(v);
      return in[k] > 1 || (in[k] >= 1 && out[k] >= 1);
    };
    Eigen::Index bt = -1, bh = -1;
    double best = inf;
    for (Eigen::Index t = 0; t < n; ++t)
      for (Eigen::Index h = 0; h < n; ++h) {
        if (!exists(t, h) || fixed[static_cast<std::size_t>(t * n + h)]) continue;
        if (!problematic(t) && !problematic(h)) continue;
        if (cost(t, h) < best) best = cost(t, h), bt = t, bh = h;  // scan order breaks ties by tail, then head
      }
    if (bt < 0) break;
    fixed[static_cast<std::size_t>(bt * n + bh)] = 1;
    for (Eigen::Index v = 0; v < n; ++v) {
      if (v != bt && exists(v, bh)) cost(v, bh) = inf;  // other arcs into the child
      if (exists(bh, v)) cost(bh, v) = inf;              // arcs out of the child
      if (exists(v, bt)) cost(v, bt) = inf;              // arcs into the parent
    }
  }
  return arcs;
}

/// What the graph says of a candidate (eq 7).
enum class CandidateKind {
  matched,         ///< clear: one arc, with a previous object that has no other
  new_object,      ///< clear: no arc
  separated_part,  ///< child of a previous object that has ≥ 2 children (falsely separated)
  merged,          ///< parent of ≥ 2 previous objects (falsely merged)
};

inline const char* to_string(CandidateKind k) {
  switch (k) {
    case CandidateKind::matched: return "matched";
    case CandidateKind::new_object: return "new";
    case CandidateKind::separated_part: return "separated";
    case CandidateKind::merged: return "merged";
  }
  return "?";
}

struct Ambiguity {
  struct Candidate {
    CandidateKind kind = CandidateKind::new_object;
    int parent = -1;          ///< matched / separated_part: the previous object
    std::vector<int> parts;   ///< merged: the previous objects it holds
  };
  std::vector<Candidate> candidates;          ///< per candidate
  std::vector<std::vector<int>> separated;    ///< per previous object: its children if ≥ 2, else empty
  std::vector<bool> unobserved;               ///< per previous object: no arc left
  AmbiguityArcs arcs;                          ///< after the second cut
  double cost = 0;                             ///< sum of the remaining arcs' costs
};

/// Classifies the result of the second cut (eq 7).
inline Ambiguity classify(const AmbiguityArcs& arcs) {
  const Eigen::Index p = arcs.previous(), c = arcs.current();
  const double inf = AmbiguityArcs::none();
  Ambiguity a;
  a.arcs = arcs;
  a.candidates.resize(static_cast<std::size_t>(c));
  a.separated.resize(static_cast<std::size_t>(p));
  a.unobserved.assign(static_cast<std::size_t>(p), true);
  std::vector<std::vector<int>> children(static_cast<std::size_t>(p));
  for (Eigen::Index i = 0; i < p; ++i)
    for (Eigen::Index j = 0; j < c; ++j) {
      if (arcs.down(i, j) < inf) children[static_cast<std::size_t>(i)].push_back(static_cast<int>(j)), a.cost += arcs.down(i, j);
      if (arcs.up(j, i) < inf) a.candidates[static_cast<std::size_t>(j)].parts.push_back(static_cast<int>(i)), a.cost += arcs.up(j, i);
      if (arcs.down(i, j) < inf || arcs.up(j, i) < inf) a.unobserved[static_cast<std::size_t>(i)] = false;
    }
  for (Eigen::Index i = 0; i < p; ++i) {
    const auto& ch = children[static_cast<std::size_t>(i)];
    if (ch.size() >= 2) a.separated[static_cast<std::size_t>(i)] = ch;
    for (const int j : ch) {
      auto& cand = a.candidates[static_cast<std::size_t>(j)];
      cand.parent = static_cast<int>(i);
      cand.kind = ch.size() >= 2 ? CandidateKind::separated_part : CandidateKind::matched;
    }
  }
  for (auto& cand : a.candidates) {
    if (cand.parts.size() >= 2) {
      cand.kind = CandidateKind::merged;
    } else if (cand.parts.size() == 1) {
      cand.kind = CandidateKind::matched;
      cand.parent = cand.parts.front();
      cand.parts.clear();
    }
  }
  return a;
}

/// Makes previous object `p` a part of candidate `c` when `c` is matched (it
/// becomes merged, of its parent and `p`) or merged; returns false, changing
/// nothing, for candidates of other kinds. `p` is observed after it. Arcs and
/// cost are left to the caller.
inline bool take_into(Ambiguity& a, int c, int p) {
  auto& cand = a.candidates[static_cast<std::size_t>(c)];
  if (cand.kind == CandidateKind::matched) {
    cand.parts = {cand.parent, p};
    cand.parent = -1;
    cand.kind = CandidateKind::merged;
  } else if (cand.kind == CandidateKind::merged) {
    cand.parts.push_back(p);
  } else {
    return false;
  }
  a.unobserved[static_cast<std::size_t>(p)] = false;
  return true;
}

/// The rescues' default: every previous object may be rescued.
struct AnyPrevious {
  bool operator()(std::size_t) const { return true; }
};

/// `rescue_lost`: every previous object `a` calls unobserved that has an arc
/// from a candidate in `first_cut` (the arcs before the second cut) becomes
/// a part of the candidate of the cheapest such arc, when that candidate is
/// matched (it becomes merged, of its parent and this object) or merged;
/// the arc is restored in `a.arcs`. Objects taken from candidates of other
/// kinds stay unobserved. `may_rescue(p)` says whether object p may be
/// rescued at all (every one by default).
template <typename MayRescue = AnyPrevious>
void rescue_lost(const AmbiguityArcs& first_cut, Ambiguity& a, MayRescue&& may_rescue = {}) {
  const double inf = AmbiguityArcs::none();
  for (Eigen::Index p = 0; p < first_cut.previous(); ++p) {
    if (!a.unobserved[static_cast<std::size_t>(p)] || !may_rescue(static_cast<std::size_t>(p))) continue;
    Eigen::Index best = -1;
    for (Eigen::Index c = 0; c < first_cut.current(); ++c)
      if (first_cut.up(c, p) < inf && (best < 0 || first_cut.up(c, p) < first_cut.up(best, p))) best = c;
    if (best < 0) continue;
    const auto& cand = a.candidates[static_cast<std::size_t>(best)];
    if (cand.kind == CandidateKind::matched) {
      // Its parent reached it by a down arc or an up arc; either way it is now one of two parts.
      a.arcs.down(cand.parent, best) = inf;
      a.arcs.up(best, cand.parent) = first_cut.up(best, cand.parent) < inf ? first_cut.up(best, cand.parent) : first_cut.down(cand.parent, best);
    }
    if (take_into(a, static_cast<int>(best), static_cast<int>(p))) a.arcs.up(best, p) = first_cut.up(best, p);
  }
  a.cost = 0;
  for (Eigen::Index i = 0; i < a.arcs.previous(); ++i)
    for (Eigen::Index j = 0; j < a.arcs.current(); ++j) {
      if (a.arcs.down(i, j) < inf) a.cost += a.arcs.down(i, j);
      if (a.arcs.up(j, i) < inf) a.cost += a.arcs.up(j, i);
    }
}

/// Every previous object `a` calls unobserved whose Gaussian `previous[p]`
/// holds at least `min_points` of the points of a matched or merged
/// candidate within Mahalanobis distance `mahalanobis` becomes a part of the
/// candidate holding the most (take_into): it went into another object's
/// segment beyond the first cut's gate. `points_of(c)` gives candidate c's
/// points (a range of Eigen 3-vectors); `may_rescue(p)` as for rescue_lost.
template <typename Scalar, typename PointsOf, typename MayRescue = AnyPrevious>
void rescue_contained(const std::vector<Gaussian<Scalar, 3>>& previous, PointsOf&& points_of, double mahalanobis, int min_points,
                      Ambiguity& a, MayRescue&& may_rescue = {}) {
  const double r2 = mahalanobis * mahalanobis;
  if (!(r2 > 0)) return;
  for (std::size_t p = 0; p < previous.size() && p < a.unobserved.size(); ++p) {
    if (!a.unobserved[p] || !may_rescue(p)) continue;
    int best = -1, most = min_points - 1;
    for (std::size_t c = 0; c < a.candidates.size(); ++c) {
      const CandidateKind kind = a.candidates[c].kind;
      if (kind != CandidateKind::matched && kind != CandidateKind::merged) continue;
      int inside = 0;
      for (const auto& x : points_of(c)) inside += double(previous[p].mahalanobis_squared(x.template cast<Scalar>())) <= r2;
      if (inside > most) most = inside, best = static_cast<int>(c);
    }
    if (best >= 0) take_into(a, best, static_cast<int>(p));
  }
}

/// The whole ambiguity test: arcs, first cut, second cut, classification
/// (and `rescue_lost` when set, of the objects `may_rescue` allows).
template <typename Scalar, typename MayRescue = AnyPrevious>
Ambiguity ambiguity_test(const std::vector<Gaussian<Scalar, 3>>& previous, const std::vector<Gaussian<Scalar, 3>>& current,
                         const AmbiguityParams& params = {}, MayRescue&& may_rescue = {}) {
  const AmbiguityArcs first = build_ambiguity_arcs(previous, current, params);
  Ambiguity a = classify(second_cut(first));
  if (params.rescue_lost) rescue_lost(first, a, may_rescue);
  return a;
}

/// Candidates from `first_fragment` on are fragments: clusters too small to
/// be objects by themselves (a sliver an occluder cut off an object). Folds
/// them out of `a`: a fragment that is a part of a falsely separated
/// previous object with another, non-fragment part joins the one of those
/// parts its arc from the object is cheapest to (eq 8; ties to the lower
/// id), and the object is matched to that part if it is its only part left.
/// Every other fragment is background and keeps no arc in the
/// classification; a previous object that only fragments held is
/// unobserved. `may_join(g, c)` (g counts from 0 at first_fragment) says
/// whether fragment g may join candidate c, the part it would join (c does
/// not hide it from the sensor, say); one that may not is background, and
/// the object's classification is the same either way.
/// Returns, per fragment, the candidate it joins or −1.
template <typename MayJoin>
std::vector<int> fold_fragments(Ambiguity& a, std::size_t first_fragment, MayJoin&& may_join) {
  const std::size_t n = a.candidates.size();
  std::vector<int> joins(n > first_fragment ? n - first_fragment : 0, -1);
  const auto is_fragment = [&](int c) { return static_cast<std::size_t>(c) >= first_fragment; };
  for (std::size_t p = 0; p < a.separated.size(); ++p) {
    auto& children = a.separated[p];
    if (std::none_of(children.begin(), children.end(), is_fragment)) continue;
    std::vector<int> kept;
    for (const int c : children)
      if (!is_fragment(c)) kept.push_back(c);
    int heir = -1;
    for (const int c : kept)
      if (heir < 0 || a.arcs.down(static_cast<Eigen::Index>(p), c) < a.arcs.down(static_cast<Eigen::Index>(p), heir)) heir = c;
    for (const int c : children)
      if (is_fragment(c) && heir >= 0 && may_join(static_cast<std::size_t>(c) - first_fragment, heir))
        joins[static_cast<std::size_t>(c) - first_fragment] = heir;
    if (kept.empty()) {
      a.unobserved[p] = true;
      children.clear();
    } else if (kept.size() == 1) {
      a.candidates[static_cast<std::size_t>(heir)] = Ambiguity::Candidate{CandidateKind::matched, static_cast<int>(p), {}};
      children.clear();
    } else {
      children = std::move(kept);
    }
  }
  for (std::size_t c = first_fragment; c < n; ++c) {
    const auto& cand = a.candidates[c];
    if (cand.kind == CandidateKind::matched) a.unobserved[static_cast<std::size_t>(cand.parent)] = true;
    if (cand.kind == CandidateKind::merged)
      for (const int p : cand.parts) a.unobserved[static_cast<std::size_t>(p)] = true;
    a.candidates[c] = Ambiguity::Candidate{};
  }
  return joins;
}
inline std::vector<int> fold_fragments(Ambiguity& a, std::size_t first_fragment) {
  return fold_fragments(a, first_fragment, [](std::size_t, std::size_t) { return true; });
}

}  // namespace finst
