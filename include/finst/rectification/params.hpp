// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The parameters of rectification (the paper's section III-B; SPEC §4): the
// ambiguity graph's first cut, the object models, their registration and
// pose filter, and the rules that say what a frame's candidates are.
#pragma once

#include "finst/ambiguity_graph.hpp"
#include "finst/gaussian_sum_filter.hpp"
#include "finst/gmm.hpp"
#include "finst/gmm_registration.hpp"

#include <cmath>
#include <stdexcept>

namespace finst {

struct RectificationParams {
  AmbiguityParams graph;             ///< first cut of the ambiguity graph
  GmmParams gmm;                     ///< object models (K from the object's size)
  RegistrationParams registration;  ///< robust GMM registration
  GsfParams gsf;                     ///< pose filter
  /// Objects not seen stay parents of the ambiguity graph for up to this
  /// many frames (2 s at 30 Hz) — a candidate can be matched with them,
  /// split or merged against them — in a frame where:
  /// - their place is seen again: a surface lies at the distance of at
  ///   least half of the voxels of their last clear view, within two voxels
  ///   along the line of sight (one whose place the sensor sees past has
  ///   gone, one behind something is hidden: neither is in a segment there);
  /// - their place is not taken: no object of the last frame has their ID
  ///   or lies within their gate (graph.alpha);
  /// - they are at least unobserved_min_age frames old.
  /// Their model is their fullest recent view, not the last one the hand
  /// shrank; a candidate matched with one alone is it coming back into
  /// view (not split by its last view's model); the graph's rescues
  /// (graph.rescue_lost, contain_mahalanobis) take in the last frame's
  /// objects only. 0 (the paper): the last frame's objects only. Each
  /// condition traced and measured (docs/results.md, "Remembered objects
  /// as parents of the graph").
  int keep_unobserved = 60;
  /// With keep_unobserved: only an object at least this many frames old
  /// (1 s at 30 Hz) is a parent while unseen; a piece born a frame ago and
  /// gone the next was a piece of what is there now.
  int unobserved_min_age = 30;
  /// Objects not seen are remembered for this many frames beyond those
  /// (default 2 s at 30 Hz) with their fullest recent view, ID and colours:
  /// a candidate that would be a new object is first recalled as one of them
  /// when it lies within the gate (graph.alpha) of the remembered view and,
  /// with colour, mostly has its colours — a box hidden under a board, or in
  /// the hand, that comes out again keeps its ID. They are parents of the
  /// graph only as keep_unobserved says. 0: off (the paper).
  int recall_frames = 60;
  /// With recall_frames: a candidate within the gate of a remembered
  /// object's last view (not only its fullest) may recall it: the fullest
  /// view may be from before the hand moved it. false: the fullest only.
  bool recall_last_view = true;
  /// An object's fullest recent view (its Gaussian and point count: what
  /// recall, glimpses and tracker.whole_takes_from_new compare against) is
  /// replaced by its view of a frame that holds at least this share of its
  /// points, or once it is older than full_view_frames. 0.5: by every view
  /// that is not partial (kFullViewShare), so that an object the hand covers
  /// a little more every frame walks it down to the sliver left.
  double full_view_share = 0.9;
  int full_view_frames = 60;  ///< … frames (0: never too old)
  int min_part_voxels = 5;   ///< an object given fewer voxels of the segment is occluded there
  /// With growth_chroma: an object the graph finds in a falsely merged
  /// segment that holds fewer than min_part_voxels voxels of its colours is
  /// not in it and is given no part (a box lifted off another beyond the
  /// graph's gate, whose old place the uncovered top of the one below now
  /// fills); it is unobserved there, for recall. Where one object is left,
  /// the segment is matched to it. false: every object the graph names is
  /// given a part by the split (the paper).
  bool owners_by_colour = true;
  /// An object "does not change substantially" between frames (constraint 1)
  /// while dKL(now ‖ before) is at most this. Falsely separated parts whose
  /// union is farther from the object they came from are individuals (a pile
  /// taken apart); a matched candidate farther from its parent is split by
  /// the parent's features (it picked something up).
  /// Measured on the training seeds (docs/results.md): 3 (the first choice)
  /// left a hand that took an object in as one track; 0.5 with
  /// max_split_growth 1.5 lifted unstacking from −0.34 to 0.67.
  double max_change_kl = 0.5;
  /// … unless it holds more than this many times the parent's input points:
  /// then it is the parent uncovered (the hand lifted off it), kept whole.
  double max_split_growth = 1.5;
  /// Falsely separated parts whose union spreads farther than the object did
  /// in its last clear view — a standard deviation along its widest axis
  /// more than this many times the clear view's — are not one object's
  /// pieces (the pieces an occluder leaves of an object span at most √3 of
  /// it, and that only when it hides most of it): they are individuals even
  /// while their union changes slowly (a box lifted off a pile, frame by
  /// frame). 0: off.
  double max_fragment_spread = 1.5;
  /// Falsely separated parts that touch — one Euclidean cluster, a voxel of
  /// each within clustering.tolerance of the other — are one object even
  /// when their union changed by more than max_change_kl: the pieces a shape
  /// cue (the convex front end) cut one moving object into, a hand at its
  /// fingers. Parts a gap parts are individuals as before. Off (measured:
  /// held-out unstacking 0.7615 / 0.8370 → 0.7511 / 0.8440, hand not scored /
  /// scored, docs/results.md): the paper.
  bool join_touching_parts = false;
  /// With growth_chroma: falsely separated parts of distinct colours —
  /// neither mostly of the other's colours — are distinct objects even where
  /// their union is the object unchanged: a pile of boxes of different
  /// colours seen as one segment until the front end sees it apart (parts of
  /// alike colours are merged as before). The part closest to the object
  /// keeps its ID. false: every falsely separated object is merged (the paper).
  bool distinct_colour_parts = true;
  /// [m] With growth_chroma: a candidate that would be born a new object
  /// (and is not recalled) of whose points at least half are of the colours
  /// of an object that continues a remembered one, and whose voxels lie
  /// within this distance of that object's — directly or through other
  /// objects of the frame — is a piece of it that the front end cut off: it
  /// joins it (fingertips beyond a gap of lost depth at the hand's edge, the
  /// part of a box a sweeping hand uncovers). Default two gaps of
  /// clustering.tolerance; 0: off, it is a new object (the paper).
  double piece_distance = 0.04;
  /// [m] With piece_distance: only an object with a voxel within this of
  /// the workspace's boundary takes a piece in — the arm, reaching in from
  /// outside, whose fingers the front end cuts off. A piece near the arm
  /// beside an object on the table stays new: in the scenes measured it was
  /// more often a box in the hand of that object's colours than a part of it
  /// (docs/results.md, "Pieces join the arm, and foreign points"); one near
  /// no arm joins the object beside it with piece_beside. 0: any object.
  double piece_edge_margin = 0.03;
  /// With piece_edge_margin: an object that reached the workspace's edge
  /// once stays one that did (the arm, when the rest of it is out of view:
  /// entry_remembered does this alone), and such an object keeps none of
  /// its points of another object's colours (they are unlabelled). Against
  /// the defaults before entry_remembered it lifted the reading that scores
  /// the hand (held-out unstacking +0.012 to +0.033) and cost the one that
  /// does not 0.001-0.002 (docs/results.md, "A lead, not taken: pieces join
  /// an arm that came in from the edge, remembered"): off.
  bool edge_remembered = false;
  /// With piece_edge_margin: a piece that lies within piece_distance of no
  /// object that came in from the edge joins an object of its colours it
  /// lies within piece_distance of directly, on the table too: the part of a
  /// box that the hand uncovered beside it (docs/results.md, "A piece beside
  /// an object, away from the arm"). false: only the arm takes pieces.
  bool piece_beside = true;
  /// With piece_beside: a piece that would have joined the object beside it
  /// but for the arm near it is born, remembered as a piece of that object;
  /// when within this many frames of its birth the two are one segment, a
  /// falsely merged one to the graph, it is no part of it: the segment is
  /// the object's (the top of a box the hand uncovered, beside the hand,
  /// that then grows into the box's segment). 0: off.
  int held_piece_frames = 30;
  /// With piece_edge_margin: whether an object reaches the workspace's edge
  /// is found in every frame, and one that did once stays one that did (the
  /// arm, once only its hand is in view): pieces join it, and with
  /// foreign_to_arm foreign voxels near it are its. edge_remembered does
  /// this too, and its colour rule besides. false: found anew in each frame
  /// where a piece may join (docs/results.md, "The arm remembered, and what
  /// lies near it").
  bool entry_remembered = true;
  /// With foreign_voxels and piece_edge_margin: a foreign voxel (of none of
  /// its individual's colours) that touches no individual of its colours but
  /// lies within piece_distance of one that came in from the edge, of its
  /// colours, is that one's (a fingertip the front end cut off the hand and
  /// put in a box's segment). false: it touches, or it stays.
  bool foreign_to_arm = true;
  /// With foreign_voxels and piece_edge_margin: the foreign voxels (and, in
  /// the voxels it keeps, the points) of an individual that came in from the
  /// edge — the arm — that are of the colours of another individual, which
  /// does not take them, are unlabelled, as those of a hidden object's
  /// colours are: what the hand holds that is no object of the frame (a box
  /// lifted off the pile whose segment it was part of). A colour no other
  /// individual has (a print) stays the arm's. false: they stay the arm's.
  bool foreign_off_arm = true;
  /// With foreign_off_arm: in every voxel the arm keeps, not only where it
  /// shows foreign voxels, and in every voxel it takes from another
  /// individual, its points of none of its colours that are of another
  /// individual's or a hidden object's colours are unlabelled (one point of
  /// a box among the fingers, in a voxel mostly skin, or brought along by a
  /// voxel the hand reaches into). By SPEC §7 one such point on the arm's
  /// track, of a box with no track of its own, makes the arm's points false
  /// positives of the box. false: only where it shows foreign voxels.
  bool foreign_points_off_arm = true;
  /// With growth_chroma: the colours of an object matched one-to-one are
  /// refreshed from its view only once foreign voxels are given away, found
  /// against the colours it had (skin the front end put in a box's segment
  /// is not made a colour of the box: it goes to the hand). false: refreshed
  /// first, from the whole segment.
  bool colours_after_foreign = true;
  /// With colours_after_foreign: a matched object seen with less than
  /// kFullViewShare of the points of its largest view of the last 60 frames
  /// (kLargestViewRule; the hand over it) keeps the colours it had. In a partial view the few points of its
  /// neighbour that its segment holds (a band of the box below) weigh more,
  /// and would become a colour of it. false: refreshed from every view.
  bool colours_from_full_views = true;
  /// With colours_after_foreign: a colour a matched object did not have,
  /// near a colour another object of the frame had, does not become its own
  /// (the skin of the fingers over a box in the hand, the band of the box
  /// beside it). false: its colours are those of its points.
  bool colours_not_of_others = true;
  /// A previous object the ambiguity graph leaves unobserved, whose Gaussian
  /// holds at least min_part_voxels voxels of a matched or merged candidate
  /// within this Mahalanobis distance, is taken to be in that candidate (it
  /// went into another object's segment beyond the graph's gate: a box at
  /// the hand's fingers). 0: off.
  double contain_mahalanobis = 3.0;
  /// Points of object voxels that no individual holds (fragments that
  /// joined no segment, foreign points left unlabelled), of the colours of a
  /// remembered object that no individual of the frame continues and within
  /// this Mahalanobis distance of its last or its fullest view, are a
  /// glimpse of it (Glimpse): the Individuator labels them with its ID
  /// where no object of the frame holds that ID. No glimpse where an object
  /// of the frame is of its colours (the rest of it, seen under another ID).
  /// Neither the graph nor the tracker sees them. Clouds with colour and
  /// growth_chroma only. 0: off.
  double glimpse_mahalanobis = 3.0;
  /// A glimpse has at least this many points (fewer stay unlabelled).
  int min_glimpse_points = 10;
  /// Clusters of object voxels too small to be segments (below
  /// clustering.min_size, dropped as clutter by location-only) enter the
  /// ambiguity graph as fragments: one that is a part of a previous object
  /// seen in a segment as well joins that segment, unless the segment hides
  /// part of it from the sensor (the hand over the box it holds). The sliver
  /// an occluder cuts off an object stays the object's, so its Gaussian still
  /// covers it when the sliver grows into a segment of its own. Fragments are
  /// never objects by themselves. Off: they are background (the paper).
  /// Measured (docs/results.md): occluding +0.015-0.035 on 10 of 12 seeds,
  /// stacking unchanged.
  bool join_fragments = true;
  /// Outlier voxels of a split that reach within this distance [m] of the
  /// workspace's boundary are more of something reaching in from outside
  /// (the arm entering): they join the part they touch instead of becoming a
  /// new object. 0: off (the paper: every cluster no model explains is new).
  /// Measured on unstacking seeds 1-3 (docs/results.md): 0.02 keeps the hand
  /// one track and lifts PMOTA with the hand scored from 0.48 to 0.77, but
  /// with it not scored lowers it from 0.85 to 0.73 (seed 3: the one hand
  /// model takes in the box it grasps); off until both readings gain.
  double edge_margin = 0.0;
  /// Outlier voxels of a split whose colour — chromaticity (r, g, b)/(r+g+b)
  /// scaled to 0–255, which shading does not change — is within this of a
  /// part they touch are more of that part (an arm reaching further into
  /// view, a hand turning its fingers to the camera), not a new object.
  /// And a candidate matched to one object (or a part of one seen apart)
  /// that holds a cluster (of min_new_voxels) of voxels farther than this
  /// from every colour the object had (its ColourSignature, refreshed from
  /// clear views only) holds something else — a box in the hand, fingers on
  /// a pile — which is new. Clouds with colour only; the proposed method
  /// only (the feature-only baseline stays the paper's). 0: off (the paper:
  /// every cluster no model explains is new, a matched candidate is one object).
  /// Measured (docs/results.md, "Growth by colour"): the hand one track
  /// instead of four to six; unstacking with the hand scored 0.48 -> 0.87
  /// (training seeds 1-3) and 0.43 -> 0.86 (held-out 81-84), not scored
  /// 0.85 -> 0.87 and 0.75 -> 0.75; occluding scored 0.82 -> 0.95; stacking
  /// level (held out -0.0006).
  double growth_chroma = 20.0;
  /// With growth_chroma: a chromaticity (a bin of ColourSignature) is a
  /// colour of an object when at least this share of its points have it.
  double colour_share = 0.1;
  int min_new_voxels = 30;  ///< outlier voxels form a new candidate from this many (per cluster) …
  /// With growth_chroma: the voxels of an object that are of none of its
  /// colours but of another's are no part of it. Those touching another
  /// object of their colours (directly or through more such voxels) are
  /// that one's: a box's side in the segment of the hand that grasps it.
  /// Those of the colours of a remembered object that no object of the frame
  /// continues are what shows of that hidden one (a box in the hand, too
  /// little of it for min_new_voxels): their points are left unlabelled, not
  /// given the holder's ID. Then point by point in the voxels the holder
  /// keeps (mostly of its colours): a point of none of its colours but of
  /// a hidden object's it shows is unlabelled too, and one of the colours of
  /// an object owning a neighbouring voxel is that one's (the edge of a box
  /// among the fingers that grasp it). false: every voxel is its segment's
  /// object's. Measured (docs/results.md, "Foreign voxels", "Pieces join
  /// the arm, and foreign points").
  bool foreign_voxels = true;
  double inside_mahalanobis = 0.0;  ///< … when their mean lies farther than this from every part's Gaussian (0: always)
  void validate() const {
    graph.validate();
    gmm.validate();
    registration.validate();
    gsf.validate();
    if (keep_unobserved < 0 || keep_unobserved > 100000)
      throw std::invalid_argument("finst::RectificationParams: keep_unobserved must be in [0, 100000]");
    if (unobserved_min_age < 0 || unobserved_min_age > 100000)
      throw std::invalid_argument("finst::RectificationParams: unobserved_min_age must be in [0, 100000]");
    if (recall_frames < 0 || recall_frames > 100000)
      throw std::invalid_argument("finst::RectificationParams: recall_frames must be in [0, 100000]");
    if (!(full_view_share >= 0 && full_view_share <= 1))
      throw std::invalid_argument("finst::RectificationParams: full_view_share must be in [0, 1]");
    if (full_view_frames < 0 || full_view_frames > 100000)
      throw std::invalid_argument("finst::RectificationParams: full_view_frames must be in [0, 100000]");
    if (!(colour_share > 0 && colour_share <= 1)) throw std::invalid_argument("finst::RectificationParams: colour_share must be in (0, 1]");
    if (held_piece_frames < 0 || held_piece_frames > 100000)
      throw std::invalid_argument("finst::RectificationParams: held_piece_frames must be in [0, 100000]");
    if (min_part_voxels < 1) throw std::invalid_argument("finst::RectificationParams: min_part_voxels must be >= 1");
    if (!(max_fragment_spread == 0 || (max_fragment_spread >= 1 && std::isfinite(max_fragment_spread))))
      throw std::invalid_argument("finst::RectificationParams: max_fragment_spread must be 0 (off) or finite and >= 1");
    if (!(piece_distance >= 0 && piece_distance <= 1))
      throw std::invalid_argument("finst::RectificationParams: piece_distance must be in [0, 1] m");
    if (!(piece_edge_margin >= 0 && piece_edge_margin <= 1))
      throw std::invalid_argument("finst::RectificationParams: piece_edge_margin must be in [0, 1] m");
    if (!(max_change_kl >= 0)) throw std::invalid_argument("finst::RectificationParams: max_change_kl must be >= 0");
    if (!(max_split_growth >= 1) || std::isnan(max_split_growth))
      throw std::invalid_argument("finst::RectificationParams: max_split_growth must be >= 1");
    if (!(inside_mahalanobis >= 0) || !std::isfinite(inside_mahalanobis))
      throw std::invalid_argument("finst::RectificationParams: inside_mahalanobis must be finite and >= 0");
    if (!(glimpse_mahalanobis >= 0) || !std::isfinite(glimpse_mahalanobis))
      throw std::invalid_argument("finst::RectificationParams: glimpse_mahalanobis must be finite and >= 0");
    if (min_glimpse_points < 1) throw std::invalid_argument("finst::RectificationParams: min_glimpse_points must be >= 1");
    if (!(contain_mahalanobis >= 0) || !std::isfinite(contain_mahalanobis))
      throw std::invalid_argument("finst::RectificationParams: contain_mahalanobis must be finite and >= 0");
    if (!(edge_margin >= 0) || !std::isfinite(edge_margin))
      throw std::invalid_argument("finst::RectificationParams: edge_margin must be finite and >= 0");
    if (!(growth_chroma >= 0) || !std::isfinite(growth_chroma))
      throw std::invalid_argument("finst::RectificationParams: growth_chroma must be finite and >= 0");
    if (min_new_voxels < 1) throw std::invalid_argument("finst::RectificationParams: min_new_voxels must be >= 1");
  }
};

}  // namespace finst
