// Tests of ambiguity_graph.hpp: the paper's Fig. 4 example built from
// Gaussians, the multiple-solution case of Fig. 7, random graphs against a
// brute-force minimum-cost solution, the rescues and fragments; and of
// occlusion.hpp, the line-of-sight test fragments are vetoed by.
#include "finst/ambiguity_graph.hpp"
#include "finst/occlusion.hpp"
#include "finst/rng.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <utility>
#include <vector>

namespace {

using G = finst::Gaussian<double, 3>;
using V3 = Eigen::Vector3d;
using finst::AmbiguityArcs;
using finst::CandidateKind;

G blob(const V3& mean, const V3& sigma) { return G(mean, Eigen::Matrix3d(sigma.cwiseAbs2().asDiagonal()), 100); }

TEST(AmbiguityGraph, Fig4Classification) {
  // Previous true objects: O1 alone, O2 a long box, O3 and O4 side by side.
  const std::vector<G> previous{blob({0, 0, 0.8}, {0.02, 0.02, 0.02}), blob({0.3, 0, 0.8}, {0.05, 0.02, 0.02}),
                                blob({0, 0.3, 0.8}, {0.02, 0.02, 0.02}), blob({0.06, 0.3, 0.8}, {0.02, 0.02, 0.02})};
  // Candidates: O1 moved a little; O2 split into two halves by an occluder;
  // O3 and O4 merged by contact; a new object O5.
  const std::vector<G> current{blob({0.005, 0.003, 0.8}, {0.02, 0.02, 0.02}), blob({0.27, 0, 0.8}, {0.025, 0.02, 0.02}),
                               blob({0.33, 0, 0.8}, {0.025, 0.02, 0.02}), finst::merge(previous[2], previous[3]),
                               blob({0.5, 0.5, 0.8}, {0.03, 0.03, 0.03})};
  const auto a = finst::ambiguity_test(previous, current);
  ASSERT_EQ(a.candidates.size(), 5u);
  EXPECT_EQ(a.candidates[0].kind, CandidateKind::matched);
  EXPECT_EQ(a.candidates[0].parent, 0);
  EXPECT_EQ(a.candidates[1].kind, CandidateKind::separated_part);
  EXPECT_EQ(a.candidates[1].parent, 1);
  EXPECT_EQ(a.candidates[2].kind, CandidateKind::separated_part);
  EXPECT_EQ(a.candidates[2].parent, 1);
  EXPECT_EQ(a.candidates[3].kind, CandidateKind::merged);
  EXPECT_EQ(a.candidates[3].parts, (std::vector<int>{2, 3}));
  EXPECT_EQ(a.candidates[4].kind, CandidateKind::new_object);
  EXPECT_EQ(a.separated[1], (std::vector<int>{1, 2}));
  for (int p = 0; p < 4; ++p) EXPECT_FALSE(a.unobserved[p]);
  // Without the previous O1, nothing else changes; with O1 gone from the
  // candidates, it is unobserved.
  const auto b = finst::ambiguity_test(previous, std::vector<G>(current.begin() + 1, current.end()));
  EXPECT_TRUE(b.unobserved[0]);
  EXPECT_EQ(b.candidates[2].kind, CandidateKind::merged);
}

/// A graph from explicit arc costs (inf = none).
AmbiguityArcs arcs_of(int p, int c, std::vector<std::tuple<int, int, double>> down, std::vector<std::tuple<int, int, double>> up) {
  AmbiguityArcs a{Eigen::MatrixXd::Constant(p, c, AmbiguityArcs::none()), Eigen::MatrixXd::Constant(c, p, AmbiguityArcs::none())};
  for (auto [i, j, w] : down) a.down(i, j) = w;
  for (auto [j, i, w] : up) a.up(j, i) = w;
  return a;
}

TEST(AmbiguityGraph, Fig7PicksTheMinimumCostSolution) {
  // Previous A; candidates x, y. A → x (1), A → y (2), x → A (0.5): A is both
  // parent and child. The solutions are {A→x, A→y} (cost 3: A separated) and
  // {x→A} (cost 0.5: x matched, y new); the second is the minimum.
  const auto a = finst::classify(finst::second_cut(arcs_of(1, 2, {{0, 0, 1.0}, {0, 1, 2.0}}, {{0, 0, 0.5}})));
  EXPECT_DOUBLE_EQ(a.cost, 0.5);
  EXPECT_EQ(a.candidates[0].kind, CandidateKind::matched);
  EXPECT_EQ(a.candidates[1].kind, CandidateKind::new_object);
  // With the reverse arc dearer, A stays separated.
  const auto b = finst::classify(finst::second_cut(arcs_of(1, 2, {{0, 0, 1.0}, {0, 1, 2.0}}, {{0, 0, 5.0}})));
  EXPECT_EQ(b.candidates[0].kind, CandidateKind::separated_part);
  EXPECT_EQ(b.candidates[1].kind, CandidateKind::separated_part);
  EXPECT_DOUBLE_EQ(b.cost, 3.0);
}

// ---- random graphs against brute force ----

struct Arc {
  int tail, head;  // node ids: previous 0..P−1, candidates P..
  double cost;
};

std::vector<Arc> list_arcs(const AmbiguityArcs& a) {
  std::vector<Arc> out;
  const int p = static_cast<int>(a.previous()), c = static_cast<int>(a.current());
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < c; ++j) {
      if (a.down(i, j) < AmbiguityArcs::none()) out.push_back({i, p + j, a.down(i, j)});
      if (a.up(j, i) < AmbiguityArcs::none()) out.push_back({p + j, i, a.up(j, i)});
    }
  return out;
}

/// Constraints 2 and 3 on a subset of arcs.
bool valid(const std::vector<Arc>& arcs, unsigned mask, int n) {
  std::vector<int> in(static_cast<std::size_t>(n)), out(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < arcs.size(); ++k)
    if (mask >> k & 1u) ++out[static_cast<std::size_t>(arcs[k].tail)], ++in[static_cast<std::size_t>(arcs[k].head)];
  for (int v = 0; v < n; ++v)
    if (in[static_cast<std::size_t>(v)] > 1 || (in[static_cast<std::size_t>(v)] >= 1 && out[static_cast<std::size_t>(v)] >= 1)) return false;
  return true;
}

/// Maximal valid subsets are the solutions (the paper: a solution deletes the false arcs).
bool maximal(const std::vector<Arc>& arcs, unsigned mask, int n) {
  for (std::size_t k = 0; k < arcs.size(); ++k)
    if (!(mask >> k & 1u) && valid(arcs, mask | (1u << k), n)) return false;
  return true;
}

double cost_of(const std::vector<Arc>& arcs, unsigned mask) {
  double s = 0;
  for (std::size_t k = 0; k < arcs.size(); ++k)
    if (mask >> k & 1u) s += arcs[k].cost;
  return s;
}

TEST(AmbiguityGraph, RandomGraphsAgainstBruteForce) {
  finst::Rng rng(2014);
  int optimal = 0, trials = 0, greedy_not_worse_than_random = 0;
  double greedy_total = 0, random_total = 0;
  while (trials < 400) {
    const int p = rng.integer(1, 4), c = rng.integer(1, 4);
    AmbiguityArcs a{Eigen::MatrixXd::Constant(p, c, AmbiguityArcs::none()), Eigen::MatrixXd::Constant(c, p, AmbiguityArcs::none())};
    for (int i = 0; i < p; ++i)
      for (int j = 0; j < c; ++j)
        if (rng.chance(0.5)) a.down(i, j) = rng.uniform(0, 10), a.up(j, i) = rng.uniform(0, 10);  // the first cut is symmetric
    const std::vector<Arc> all = list_arcs(a);
    if (all.size() > 16) continue;
    ++trials;
    const int n = p + c;
    const auto cut = finst::second_cut(a);
    // The greedy result keeps a subset of the arcs, satisfies constraints 2 and 3, and is maximal.
    unsigned gmask = 0;
    for (std::size_t k = 0; k < all.size(); ++k) {
      const auto& arc = all[k];
      const double w = arc.tail < p ? cut.down(arc.tail, arc.head - p) : cut.up(arc.tail - p, arc.head);
      if (w < AmbiguityArcs::none()) {
        EXPECT_EQ(w, arc.cost);
        gmask |= 1u << k;
      }
    }
    ASSERT_TRUE(valid(all, gmask, n));
    ASSERT_TRUE(maximal(all, gmask, n));
    double best = AmbiguityArcs::none();
    for (unsigned m = 0; m < (1u << all.size()); ++m)
      if (valid(all, m, n) && maximal(all, m, n)) best = std::min(best, cost_of(all, m));
    const double g = cost_of(all, gmask);
    EXPECT_GE(g, best - 1e-12);
    if (g <= best + 1e-12) ++optimal;
    // Keeping arcs at random: visit them in a random order, keep each that keeps the set valid.
    std::vector<std::size_t> order(all.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    for (std::size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[static_cast<std::size_t>(rng.integer(0, static_cast<int>(k) - 1))]);
    unsigned rmask = 0;
    for (const std::size_t k : order)
      if (valid(all, rmask | (1u << k), n)) rmask |= 1u << k;
    greedy_total += g, random_total += cost_of(all, rmask);
    greedy_not_worse_than_random += g <= cost_of(all, rmask) + 1e-12;
  }
  std::printf("greedy second cut optimal in %d of %d random graphs; mean cost greedy %.3f, random %.3f; greedy <= random in %d\n",
              optimal, trials, greedy_total / trials, random_total / trials, greedy_not_worse_than_random);
  EXPECT_LE(greedy_total, random_total);
  EXPECT_GE(optimal, trials / 2);
}

TEST(AmbiguityGraph, EmptyAndDegenerate) {
  const std::vector<G> none;
  const std::vector<G> one{blob({0, 0, 1}, {0.02, 0.02, 0.02})};
  const auto a = finst::ambiguity_test(none, one);
  ASSERT_EQ(a.candidates.size(), 1u);
  EXPECT_EQ(a.candidates[0].kind, CandidateKind::new_object);
  const auto b = finst::ambiguity_test(one, none);
  ASSERT_EQ(b.unobserved.size(), 1u);
  EXPECT_TRUE(b.unobserved[0]);
  const auto c = finst::ambiguity_test(one, one);
  EXPECT_EQ(c.candidates[0].kind, CandidateKind::matched);
  finst::AmbiguityParams bad;
  bad.alpha = 1.5;
  EXPECT_THROW(finst::ambiguity_test(one, one, bad), std::invalid_argument);
}

// The box set down on the base (stacking): previous base B (0) and box b
// (1); one candidate x of both. B → x is cheap (x looks like B, a little
// larger), x → b dear. The second cut keeps B → x and drops x → b: b is
// unobserved, x a clear match — the box would leave the graph. rescue_lost
// makes x falsely merged, of B and b.
TEST(AmbiguityGraph, RescueLostMakesTheCandidateThatCouldHoldALostObjectMerged) {
  const AmbiguityArcs first = arcs_of(2, 1, {{0, 0, 0.06}}, {{0, 1, 2.4}});
  auto a = finst::classify(finst::second_cut(first));
  ASSERT_TRUE(a.unobserved[1]);
  ASSERT_EQ(a.candidates[0].kind, CandidateKind::matched);
  finst::rescue_lost(first, a);
  EXPECT_FALSE(a.unobserved[1]);
  EXPECT_EQ(a.candidates[0].kind, CandidateKind::merged);
  EXPECT_EQ(a.candidates[0].parts, (std::vector<int>{0, 1}));
  EXPECT_EQ(a.candidates[0].parent, -1);
  EXPECT_DOUBLE_EQ(a.cost, 0.06 + 2.4);
  // Two lost objects in one candidate: both become its parts.
  const AmbiguityArcs two = arcs_of(3, 1, {{0, 0, 0.06}}, {{0, 1, 2.4}, {0, 2, 3.0}});
  auto m = finst::classify(finst::second_cut(two));
  ASSERT_TRUE(m.unobserved[1] && m.unobserved[2]);
  finst::rescue_lost(two, m);
  EXPECT_EQ(m.candidates[0].kind, CandidateKind::merged);
  EXPECT_EQ(m.candidates[0].parts, (std::vector<int>{0, 1, 2}));
  EXPECT_FALSE(m.unobserved[1] || m.unobserved[2]);
}

TEST(AmbiguityGraph, RescueLostLeavesPartsOfASeparatedObjectAndObjectsOutOfReach) {
  // A → x, A → y (A falsely separated); x → b. The cut keeps A → x: b is
  // unobserved, and x, a part of A, does not take it.
  const AmbiguityArcs first = arcs_of(2, 2, {{0, 0, 0.1}, {0, 1, 0.1}}, {{0, 1, 1.0}});
  auto a = finst::classify(finst::second_cut(first));
  ASSERT_TRUE(a.unobserved[1]);
  finst::rescue_lost(first, a);
  EXPECT_TRUE(a.unobserved[1]);
  EXPECT_EQ(a.candidates[0].kind, CandidateKind::separated_part);
  // An object no candidate reached in the first cut stays unobserved; ambiguity_test applies the rescue.
  const std::vector<G> previous{blob({0, 0, 1}, {0.02, 0.02, 0.02}), blob({0.5, 0, 1}, {0.02, 0.02, 0.02})};
  const std::vector<G> current{blob({0.002, 0, 1}, {0.02, 0.02, 0.02})};
  EXPECT_TRUE(finst::ambiguity_test(previous, current).unobserved[1]);
  EXPECT_EQ(finst::ambiguity_test(previous, current).candidates[0].kind, CandidateKind::matched);
}

// A box lost into the hand's segment beyond the gate: the hand (0) is
// matched to candidate x, the box (1) has no arc. x holds 8 points within
// 3σ of the box's Gaussian; candidate y (new) holds 20, but a new candidate
// is not an object's segment seen before.
TEST(AmbiguityGraph, RescueContainedTakesALostObjectIntoTheMatchedCandidateThatHoldsIt) {
  const std::vector<G> previous{blob({0, 0, 1}, {0.1, 0.03, 0.03}), blob({0.25, 0, 1}, {0.01, 0.01, 0.01})};
  std::vector<std::vector<Eigen::Vector3f>> points(2);
  for (int k = 0; k < 50; ++k) points[0].emplace_back(-0.2f + 0.008f * k, 0.0f, 1.0f);  // the hand, up to x = 0.19
  for (int k = 0; k < 8; ++k) points[0].emplace_back(0.24f + 0.0025f * k, 0.005f, 1.0f);  // the box's points in it
  for (int k = 0; k < 20; ++k) points[1].emplace_back(0.25f, 0.0f, 1.0f);
  const auto of = [&](std::size_t c) -> const std::vector<Eigen::Vector3f>& { return points[c]; };
  const AmbiguityArcs arcs = arcs_of(2, 2, {{0, 0, 0.05}}, {});
  auto a = finst::classify(finst::second_cut(arcs));
  ASSERT_TRUE(a.unobserved[1]);
  ASSERT_EQ(a.candidates[1].kind, CandidateKind::new_object);
  auto strict = a;
  finst::rescue_contained(previous, of, 3.0, 9, strict);  // 8 points are too few
  EXPECT_TRUE(strict.unobserved[1]);
  EXPECT_EQ(strict.candidates[0].kind, CandidateKind::matched);
  auto off = a;
  finst::rescue_contained(previous, of, 0.0, 5, off);
  EXPECT_TRUE(off.unobserved[1]);
  finst::rescue_contained(previous, of, 3.0, 5, a);
  EXPECT_FALSE(a.unobserved[1]);
  EXPECT_EQ(a.candidates[0].kind, CandidateKind::merged);
  EXPECT_EQ(a.candidates[0].parts, (std::vector<int>{0, 1}));
  EXPECT_EQ(a.candidates[1].kind, CandidateKind::new_object);
  // The hand's own points lie beyond 3σ of the box: the box's Gaussian is what decides.
  std::vector<std::vector<Eigen::Vector3f>> far{std::vector<Eigen::Vector3f>(points[0].begin(), points[0].begin() + 50), {}};
  auto b = finst::classify(finst::second_cut(arcs));
  finst::rescue_contained(previous, [&](std::size_t c) { return far[c]; }, 3.0, 5, b);
  EXPECT_TRUE(b.unobserved[1]);
}

// Previous A, B, C; segments x, y, z; fragments g, h, k (candidates 3–5).
// A → x, A → g: g joins x and A is matched to x. B → y, z, h: h joins z (the
// cheaper arc from B) and B stays separated into y, z. C → k: only a fragment
// holds C, which is unobserved; k is background.
TEST(AmbiguityGraph, FoldFragmentsJoinsAPartOfAnObjectToItsSegmentAndDropsTheRest) {
  const AmbiguityArcs arcs =
      arcs_of(3, 6, {{0, 0, 0.1}, {0, 3, 0.4}, {1, 1, 0.3}, {1, 2, 0.2}, {1, 4, 0.5}, {2, 5, 0.1}}, {});
  const auto cut = finst::classify(finst::second_cut(arcs));
  ASSERT_EQ(cut.separated[0], (std::vector<int>{0, 3}));
  ASSERT_EQ(cut.separated[1], (std::vector<int>{1, 2, 4}));
  ASSERT_EQ(cut.candidates[5].kind, CandidateKind::matched);
  auto a = cut;
  EXPECT_EQ(finst::fold_fragments(a, 3), (std::vector<int>{0, 2, -1}));
  EXPECT_EQ(a.candidates[0].kind, CandidateKind::matched);
  EXPECT_EQ(a.candidates[0].parent, 0);
  EXPECT_TRUE(a.separated[0].empty());
  EXPECT_FALSE(a.unobserved[0]);
  EXPECT_EQ(a.separated[1], (std::vector<int>{1, 2}));
  EXPECT_EQ(a.candidates[1].kind, CandidateKind::separated_part);
  EXPECT_TRUE(a.unobserved[2]);
  for (int c = 3; c < 6; ++c) EXPECT_EQ(a.candidates[static_cast<std::size_t>(c)].kind, CandidateKind::new_object);
  // A fragment that may not join the segment it would join (x) is background; its object is matched to x all the same.
  auto b = cut;
  std::vector<std::pair<std::size_t, int>> asked;
  EXPECT_EQ(finst::fold_fragments(b, 3,
                                  [&](std::size_t g, int c) {
                                    asked.emplace_back(g, c);
                                    return c != 0;
                                  }),
            (std::vector<int>{-1, 2, -1}));
  EXPECT_EQ(asked, (std::vector<std::pair<std::size_t, int>>{{0, 0}, {1, 2}}));
  EXPECT_EQ(b.candidates[0].kind, CandidateKind::matched);
  // Only fragments as parts: the object is unobserved.
  auto c = finst::classify(finst::second_cut(arcs_of(1, 3, {{0, 1, 0.1}, {0, 2, 0.2}}, {})));
  EXPECT_EQ(finst::fold_fragments(c, 1), (std::vector<int>{-1, -1}));
  EXPECT_TRUE(c.unobserved[0]);
  EXPECT_TRUE(c.separated[0].empty());
  // No fragments: nothing changes.
  auto d = cut;
  EXPECT_TRUE(finst::fold_fragments(d, 6).empty());
  EXPECT_EQ(d.separated, cut.separated);
}

// Seen from the origin: a point 2 cm before another on its line of sight
// hides it; one beside the line (a fixed angle), or at the same depth, or
// behind, does not.
TEST(Occlusion, APointNearerOnTheLineOfSightHidesAnother) {
  const Eigen::Vector3f eye = Eigen::Vector3f::Zero();
  const std::vector<Eigen::Vector3f> back{{0.0f, 0.0f, 1.0f}};
  const float tol = 0.02f;
  EXPECT_TRUE(finst::occludes({{0.0f, 0.0f, 0.9f}}, back, eye, tol));
  EXPECT_TRUE(finst::occludes({{0.015f, 0.0f, 0.9f}}, back, eye, tol));    // 1.67 cm off at 1 m: within
  EXPECT_FALSE(finst::occludes({{0.025f, 0.0f, 0.9f}}, back, eye, tol));   // 2.8 cm off at 1 m
  EXPECT_FALSE(finst::occludes({{0.0f, 0.0f, 0.99f}}, back, eye, tol));    // nearer by less than the tolerance
  EXPECT_FALSE(finst::occludes({{0.0f, 0.0f, 1.1f}}, back, eye, tol));     // behind
  EXPECT_FALSE(finst::occludes({{0.0f, 0.0f, -0.5f}}, back, eye, tol));    // behind the eye
  EXPECT_FALSE(finst::occludes({}, back, eye, tol));
  // The eye moved: the same pair is side by side.
  EXPECT_FALSE(finst::occludes({{0.0f, 0.0f, 0.9f}}, back, Eigen::Vector3f(1.0f, 0.0f, 0.95f), tol));
  // Two boxes side by side on a table seen from above and aside hide nothing of each other;
  // a hand 10 cm above one hides it.
  std::vector<Eigen::Vector3f> box, beside, hand;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      box.emplace_back(0.01f * i, 0.01f * j, 1.0f);
      beside.emplace_back(0.08f + 0.01f * i, 0.01f * j, 1.0f);
      hand.emplace_back(0.01f * i, 0.01f * j, 0.9f);
    }
  EXPECT_FALSE(finst::occludes(beside, box, eye, tol));
  EXPECT_FALSE(finst::occludes(box, beside, eye, tol));
  EXPECT_TRUE(finst::occludes(hand, box, eye, tol));
  EXPECT_FALSE(finst::occludes(box, hand, eye, tol));
}

}  // namespace
