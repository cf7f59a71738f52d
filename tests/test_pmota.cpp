// PMOTA (eq 11, SPEC §7) on hand-made label sequences with known answers,
// the assignment it relies on against brute force, and the seen-apart
// ceiling on a hand-made pile taken apart.
#include "finst/eval/pmota.hpp"
#include "finst/eval/seen_apart.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

namespace {

using Labels = std::vector<std::uint32_t>;
using finst::eval::PmotaAccumulator;

// n points of object `id` followed by m background points.
Labels block(std::uint32_t id, std::size_t n) { return Labels(n, id); }
Labels concat(std::initializer_list<Labels> parts) {
  Labels out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> value(0, 9), size(1, 5);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = size(rng), cols = size(rng);
    Eigen::MatrixXd c(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) c(i, j) = value(rng);
    const std::vector<int> a = finst::min_cost_assignment(c);
    double got = 0;
    int assigned = 0;
    std::vector<char> used(cols, 0);
    for (int i = 0; i < rows; ++i)
      if (a[i] >= 0) {
        ASSERT_FALSE(used[a[i]]);
        used[a[i]] = 1;
        got += c(i, a[i]);
        ++assigned;
      }
    EXPECT_EQ(assigned, std::min(rows, cols));
    // Brute force: every injection of the smaller side into the larger.
    const bool by_rows = rows <= cols;
    const int n = by_rows ? rows : cols, m = by_rows ? cols : rows;
    std::vector<int> perm(m);
    std::iota(perm.begin(), perm.end(), 0);
    double best = 1e18;
    do {
      double s = 0;
      for (int k = 0; k < n; ++k) s += by_rows ? c(k, perm[k]) : c(perm[k], k);
      best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
    EXPECT_DOUBLE_EQ(got, best) << "trial " << trial;
  }
}

TEST(Pmota, PerfectTrackingIsOne) {
  PmotaAccumulator acc;
  const Labels truth = concat({block(0, 50), block(3, 20), block(7, 30)});
  for (int t = 0; t < 5; ++t) EXPECT_EQ(acc.add_frame(truth, truth).pmota, 1.0);
  const auto s = acc.summary();
  EXPECT_EQ(s.pmota_mean, 1.0);
  EXPECT_EQ(s.pmota_std, 0.0);
  EXPECT_EQ(s.pmota_pooled, 1.0);
  EXPECT_EQ(s.totals.truth_points, 5u * 50);
  EXPECT_EQ(s.totals.id_switches, 0u);
}

TEST(Pmota, EverythingUnlabelledIsZero) {
  PmotaAccumulator acc;
  const Labels truth = concat({block(0, 10), block(1, 20), block(2, 30)});
  const auto& f = acc.add_frame(truth, Labels(truth.size(), 0));
  EXPECT_EQ(f.pmota, 0.0);
  EXPECT_EQ(f.counts.misses, 50u);
}

TEST(Pmota, ConsistentRenumberingIsStillOne) {
  PmotaAccumulator acc;
  const Labels truth = concat({block(1, 20), block(2, 30), block(0, 5)});
  const Labels hyp = concat({block(907, 20), block(12, 30), block(0, 5)});
  for (int t = 0; t < 4; ++t) EXPECT_EQ(acc.add_frame(truth, hyp).pmota, 1.0);
  EXPECT_EQ(acc.summary().totals.id_switches, 0u);
}

TEST(Pmota, SwapAtFrameTCountsOnThatFrameOnly) {
  PmotaAccumulator acc;
  const Labels truth = concat({block(1, 20), block(2, 30)});
  const Labels before = concat({block(10, 20), block(20, 30)});
  const Labels after = concat({block(20, 20), block(10, 30)});
  EXPECT_EQ(acc.add_frame(truth, before).pmota, 1.0);
  EXPECT_EQ(acc.add_frame(truth, before).pmota, 1.0);
  const auto& swap = acc.add_frame(truth, after);
  EXPECT_EQ(swap.counts.id_switches, 2u);
  EXPECT_EQ(swap.counts.mismatches, 50u);
  EXPECT_EQ(swap.pmota, 0.0);
  EXPECT_EQ(acc.add_frame(truth, after).pmota, 1.0);
  EXPECT_EQ(acc.add_frame(truth, after).pmota, 1.0);
  const auto s = acc.summary();
  EXPECT_EQ(s.totals.id_switches, 2u);
  EXPECT_DOUBLE_EQ(s.pmota_mean, 4.0 / 5);
  EXPECT_DOUBLE_EQ(s.pmota_pooled, 1.0 - 50.0 / 250);
}

TEST(Pmota, SplitObjectCountsItsSmallerPartAsMismatches) {
  PmotaAccumulator acc;
  const Labels truth = block(4, 100);
  const Labels hyp = concat({block(1, 70), block(2, 30)});
  const auto& f = acc.add_frame(truth, hyp);
  EXPECT_EQ(f.counts.mismatches, 30u);
  EXPECT_DOUBLE_EQ(f.pmota, 0.7);
  EXPECT_EQ(f.matches.at(4), 1u);
}

TEST(Pmota, TwoEqualObjectsMergedScoreHalf) {
  PmotaAccumulator acc;
  const Labels truth = concat({block(1, 40), block(2, 40)});
  const Labels hyp = block(9, 80);
  EXPECT_DOUBLE_EQ(acc.add_frame(truth, hyp).pmota, 0.5);
}

TEST(Pmota, AbsorbedBackgroundIsFalsePositive) {
  PmotaAccumulator acc;
  const Labels truth = concat({block(1, 40), block(0, 60)});
  // The track covers the object and 10 background points; 50 background
  // points carry a track matched to no object: not counted.
  const Labels hyp = concat({block(5, 40), block(5, 10), block(6, 50)});
  const auto& f = acc.add_frame(truth, hyp);
  EXPECT_EQ(f.counts.false_positives, 10u);
  EXPECT_DOUBLE_EQ(f.pmota, 1.0 - 10.0 / 40);
}

TEST(Pmota, IgnoredLabelBehavesAsBackground) {
  // The hand (label 9) is ignored: its own points do not count, but a matched
  // track that absorbs it makes false positives.
  finst::eval::PmotaOptions options;
  options.ignore_labels = {9};
  PmotaAccumulator acc(options);
  const Labels truth = concat({block(1, 40), block(9, 20)});
  EXPECT_EQ(acc.add_frame(truth, concat({block(3, 40), block(0, 20)})).pmota, 1.0);
  EXPECT_EQ(acc.add_frame(truth, concat({block(3, 40), block(4, 20)})).pmota, 1.0);
  EXPECT_DOUBLE_EQ(acc.add_frame(truth, concat({block(3, 40), block(3, 20)})).pmota, 0.5);
  PmotaAccumulator counted;  // without the option the hand is an object
  EXPECT_DOUBLE_EQ(counted.add_frame(truth, concat({block(3, 40), block(0, 20)})).pmota, 40.0 / 60);
}

TEST(Pmota, KeepsTheLastMatchAcrossAbsenceAndCountsAReturnUnderAnotherTrackAsSwitch) {
  PmotaAccumulator acc;
  const Labels present = concat({block(1, 10), block(0, 10)});
  const Labels absent = block(0, 20);
  acc.add_frame(present, concat({block(5, 10), block(0, 10)}));
  EXPECT_TRUE(std::isnan(acc.add_frame(absent, absent).pmota));  // no truth points: not scored
  const auto& back = acc.add_frame(present, concat({block(6, 10), block(0, 10)}));
  EXPECT_EQ(back.counts.id_switches, 1u);
  EXPECT_EQ(back.pmota, 0.0);
  const auto s = acc.summary();
  EXPECT_EQ(s.frames, 3u);
  EXPECT_EQ(s.frames_scored, 2u);
  EXPECT_DOUBLE_EQ(s.pmota_mean, 0.5);
}

TEST(Pmota, KeptMatchWinsOverALargerNewOverlap) {
  // Object 1 stays with track 5 while they overlap at all (CLEAR MOT).
  PmotaAccumulator acc;
  const Labels truth = block(1, 10);
  acc.add_frame(truth, block(5, 10));
  const auto& f = acc.add_frame(truth, concat({block(5, 3), block(6, 7)}));
  EXPECT_EQ(f.matches.at(1), 5u);
  EXPECT_EQ(f.counts.mismatches, 7u);
  EXPECT_EQ(f.counts.id_switches, 0u);
}

TEST(Pmota, DoubleCountingOption) {
  finst::eval::PmotaOptions options;
  options.double_count_mismatches = true;
  PmotaAccumulator acc(options);
  EXPECT_DOUBLE_EQ(acc.add_frame(block(4, 100), concat({block(1, 70), block(2, 30)})).pmota, 0.4);
}

TEST(Pmota, SizeMismatchIsAnError) {
  PmotaAccumulator acc;
  EXPECT_THROW(acc.add_frame(Labels(3, 1), Labels(4, 1)), std::invalid_argument);
}

// A pile of three objects (10, 20, 30 points) and the hand (label 9): what
// the seen-apart ideal labels, frame by frame, from truth and segments.
TEST(SeenApart, APileIsOneObjectUntilItsPartsAreSeenApart) {
  finst::eval::SeenApart ideal({9});
  const Labels truth = concat({block(1, 10), block(2, 20), block(3, 30), block(9, 5), block(0, 5)});
  const auto segments = [](std::uint32_t s1, std::uint32_t s2, std::uint32_t s3, std::uint32_t hand) {
    return concat({block(s1, 10), block(s2, 20), block(s3, 30), block(hand, 5), block(0, 5)});
  };
  const auto expect = [&](std::uint32_t l1, std::uint32_t l2, std::uint32_t l3) {
    return concat({block(l1, 10), block(l2, 20), block(l3, 30), block(0, 10)});
  };
  // Together from the start: one individual under the lowest label; the hand is not an object.
  EXPECT_EQ(ideal.label(truth, segments(1, 1, 1, 1)), expect(1, 1, 1));
  // Object 3 lifted off with the hand: known from now on.
  EXPECT_EQ(ideal.label(truth, segments(2, 2, 1, 1)), expect(1, 1, 3));
  // Put back in contact: still known apart; 1 and 2 have never been apart.
  EXPECT_EQ(ideal.label(truth, segments(1, 1, 1, 0)), expect(1, 1, 3));
  // Object 2 taken off: all three known.
  EXPECT_EQ(ideal.label(truth, segments(1, 2, 1, 2)), expect(1, 2, 3));
  EXPECT_EQ(ideal.label(truth, segments(1, 1, 1, 1)), expect(1, 2, 3));
}

TEST(SeenApart, HiddenMembersStayWithTheirGroupAndNewcomersJoinWhatTheyAreSeenWith) {
  finst::eval::SeenApart ideal;
  const Labels truth = concat({block(1, 10), block(2, 10), block(3, 10), block(4, 10)});
  const auto segments = [](std::uint32_t s1, std::uint32_t s2, std::uint32_t s3, std::uint32_t s4) {
    return concat({block(s1, 10), block(s2, 10), block(s3, 10), block(s4, 10)});
  };
  // 1, 2, 3 together; 4 in no segment yet: not known, background.
  EXPECT_EQ(ideal.label(truth, segments(5, 5, 5, 0)), concat({block(1, 30), block(0, 10)}));
  // 1 in no segment while 2 and 3 are seen apart: 2 keeps the group (with 1), 3 leaves it.
  // The ideal labels every point of an object it knows, in a segment or not.
  EXPECT_EQ(ideal.label(truth, segments(0, 5, 6, 0)), concat({block(1, 20), block(3, 10), block(0, 10)}));
  EXPECT_EQ(ideal.label(truth, segments(5, 5, 6, 0)), concat({block(1, 20), block(3, 10), block(0, 10)}));
  // 4 first seen in contact with 3: one individual with it.
  EXPECT_EQ(ideal.label(truth, segments(5, 5, 6, 6)), concat({block(1, 20), block(3, 20)}));
  EXPECT_THROW(ideal.label(truth, Labels(3, 0)), std::invalid_argument);
}

// The ideal's labels scored: the pile frame of three equal objects scores 1/3.
TEST(SeenApart, ThreeEqualObjectsNeverSeenApartScoreAThird) {
  finst::eval::SeenApart ideal;
  PmotaAccumulator acc;
  const Labels truth = concat({block(1, 30), block(2, 30), block(3, 30)});
  EXPECT_NEAR(acc.add_frame(truth, ideal.label(truth, Labels(90, 1))).pmota, 1.0 / 3.0, 1e-12);
}

}  // namespace
