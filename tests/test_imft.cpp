// IMFT multi-frame tracking on scripted Gaussian tracks with known answers.
#include "finst/imft.hpp"

#include <gtest/gtest.h>

#include <set>

namespace {

using G = finst::Gaussian<double, 3>;
using finst::Imft;
using finst::LinkKind;

G blob(double x, double y, double sigma = 0.02) {
  return G(Eigen::Vector3d(x, y, 1.0), sigma * sigma * Eigen::Matrix3d::Identity(), 100);
}

TEST(Imft, TwoObjectsCrossingKeepTheirIds) {
  Imft<> t;
  std::uint32_t a = 0, b = 0;
  for (int k = 0; k <= 40; ++k) {
    const double s = -0.2 + 0.01 * k;  // A goes right, B goes left, 6 cm apart in y
    const auto r = t.update({blob(s, 0.0), blob(-s, 0.06)});
    ASSERT_EQ(r.ids.size(), 2u);
    if (k == 0) {
      a = r.ids[0], b = r.ids[1];
      EXPECT_NE(a, b);
      EXPECT_EQ(r.kinds[0], LinkKind::new_track);
    } else {
      EXPECT_EQ(r.ids[0], a) << "frame " << k;
      EXPECT_EQ(r.ids[1], b) << "frame " << k;
      EXPECT_EQ(r.kinds[0], LinkKind::extension);
    }
  }
}

TEST(Imft, ShortOcclusionKeepsTheIdLongOneEndsTheTrack) {
  const int w = 5;
  finst::ImftParams p;
  p.window = w;
  Imft<> t(p);
  std::uint32_t id = 0, other = 0;
  for (int k = 0; k < 10; ++k) {
    const auto r = t.update({blob(0, 0), blob(0.3, 0)});
    id = r.ids[0], other = r.ids[1];
  }
  // Unseen for W − 2 frames: the same ID when it comes back, after a gap.
  for (int k = 0; k < w - 2; ++k) {
    const auto r = t.update({blob(0.3, 0)});
    EXPECT_EQ(r.ids[0], other);
    EXPECT_EQ(r.unseen, std::vector<std::uint32_t>{id});
  }
  auto r = t.update({blob(0.001, 0), blob(0.3, 0)});
  EXPECT_EQ(r.ids[0], id);
  EXPECT_EQ(r.kinds[0], LinkKind::after_gap);
  // Unseen for more than W frames: the track ends; a reappearance is new.
  for (int k = 0; k < w + 2; ++k) r = t.update({blob(0.3, 0)});
  EXPECT_TRUE(r.unseen.empty());
  r = t.update({blob(0, 0), blob(0.3, 0)});
  EXPECT_NE(r.ids[0], id);
  EXPECT_GT(r.ids[0], other);  // fresh, never a reused number
  EXPECT_EQ(r.kinds[0], LinkKind::new_track);
  EXPECT_EQ(r.ids[1], other);
}

// B jumps towards A while A is hidden for one frame: alone, that frame links
// B's observation to A (it is nearer A's last position). The next frame shows
// A back in place and B where it jumped to; the window's solve moves the
// frame's observation to B's track — a correction an extension-only tracker
// cannot make.
TEST(Imft, AFalseLinkIsCorrectedInsideTheWindow) {
  Imft<> t;
  std::uint32_t a = 0, b = 0;
  for (int k = 0; k < 3; ++k) {
    const auto r = t.update({blob(0, 0), blob(0.09, 0)});
    a = r.ids[0], b = r.ids[1];
  }
  const auto noisy_frame = t.frame();
  const auto r3 = t.update({blob(0.04, 0)});
  EXPECT_EQ(r3.ids[0], a);  // the frame alone: the nearer track
  const auto r4 = t.update({blob(0, 0), blob(0.04, 0)});
  EXPECT_EQ(r4.ids[0], a);
  EXPECT_EQ(r4.ids[1], b);
  EXPECT_GE(r4.corrections, 1);
  EXPECT_EQ(t.track_of(noisy_frame, 0), b) << "the noisy frame's link was not corrected";
  for (int k = 0; k < 6; ++k) {
    const auto r = t.update({blob(0, 0), blob(0.04, 0)});
    EXPECT_EQ(r.ids[0], a);
    EXPECT_EQ(r.ids[1], b);
  }
}

TEST(Imft, DegenerateCases) {
  Imft<> t;
  // Nothing observed: no IDs, nothing unseen.
  auto r = t.update({});
  EXPECT_TRUE(r.ids.empty() && r.unseen.empty());
  // One candidate every frame (a lone static object, distance 0): one track.
  std::set<std::uint32_t> ids;
  for (int k = 0; k < 20; ++k) ids.insert(t.update({blob(0.1, 0.1)}).ids[0]);
  EXPECT_EQ(ids.size(), 1u);
  // All distances equal: two identical objects far apart, static.
  Imft<> u;
  const auto first = u.update({blob(-0.3, 0), blob(0.3, 0)});
  for (int k = 0; k < 10; ++k) EXPECT_EQ(u.update({blob(-0.3, 0), blob(0.3, 0)}).ids, first.ids);
  // A far-away newcomer never steals an ID.
  const auto with_new = u.update({blob(-0.3, 0), blob(0.3, 0), blob(0, 0.4)});
  EXPECT_EQ(with_new.kinds[2], LinkKind::new_track);
  EXPECT_EQ(std::set<std::uint32_t>(with_new.ids.begin(), with_new.ids.end()).size(), 3u);
}

TEST(Imft, ResetStartsIdsAgain) {
  Imft<> t;
  t.update({blob(0, 0), blob(0.2, 0)});
  t.reset();
  EXPECT_EQ(t.update({blob(0, 0)}).ids[0], 1u);
  EXPECT_EQ(t.frame(), 1);
}

TEST(Imft, AbsurdParametersAreRejected) {
  finst::ImftParams p;
  p.window = 0;
  EXPECT_THROW(Imft<>{p}, std::invalid_argument);
  p = {};
  p.min_weight = 1.5;
  EXPECT_THROW(Imft<>{p}, std::invalid_argument);
  p = {};
  p.skip_penalty = -1;
  EXPECT_THROW(Imft<>{p}, std::invalid_argument);
}

}  // namespace
