// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Object indexing by improved multi-frame tracking (IMFT; SPEC §5, after
// Shafique & Shah's multi-frame correspondence): persistent track IDs for the
// objects of every frame. The last W frames form a window; each frame the
// maximum-weight path cover of the window's forward-in-time graph is solved
// anew as a maximum-weight bipartite matching of its split graph, so that a
// false link made under noise or occlusion is corrected while it is still in
// the window. Links that leave the window are final. Independent of PCL.
#pragma once

#include "finst/distances.hpp"
#include "finst/assignment.hpp"

#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <stdexcept>
#include <vector>

namespace finst {

struct ImftParams {
  int window = 5;                 ///< W: frames in the window (~0.17 s at 30 Hz); a track ends after W frames unseen
  double distance_floor = 50.0;   ///< eq 6's max is taken as max(dmax, floor): one lone close pair still weighs ~1
  double max_distance = 400.0;    ///< arcs with a larger symmetric KL are never candidates
  double min_weight = 0.05;       ///< arcs weighing less are dropped
  double skip_penalty = 0.1;      ///< subtracted per frame an arc skips
  /// Read by the Individuator, not the tracker: two objects of a frame to
  /// which the tracker gave the IDs of the remembered objects that
  /// rectification says each other continues exchange them (the tracker's
  /// Gaussians alone swap a box hidden in the hand, seen as a few points on
  /// the box under it, with that box). false: the tracker's IDs as they are
  /// (the paper).
  bool keep_continuations = true;
  /// With keep_continuations: an object that continues a remembered one and
  /// holds at least half of its fullest recent view (kFullViewShare) takes
  /// the continued ID from a new object the tracker gave it to, which takes
  /// the object's (the tracker gave a box's ID to a piece beside it, and the
  /// box a sliver's). false: a new object keeps a continued ID it was given.
  bool whole_takes_from_new = true;
  void validate() const {
    if (window < 1 || window > 1000) throw std::invalid_argument("finst::ImftParams: window must be in [1, 1000]");
    if (!(distance_floor >= 0) || !std::isfinite(distance_floor))
      throw std::invalid_argument("finst::ImftParams: distance_floor must be finite and >= 0");
    if (!(max_distance > 0)) throw std::invalid_argument("finst::ImftParams: max_distance must be > 0");
    if (!(min_weight >= 0 && min_weight < 1)) throw std::invalid_argument("finst::ImftParams: min_weight must be in [0, 1)");
    if (!(skip_penalty >= 0) || !std::isfinite(skip_penalty))
      throw std::invalid_argument("finst::ImftParams: skip_penalty must be finite and >= 0");
  }
};

/// How an observation of the newest frame joined a track.
enum class LinkKind { new_track, extension, after_gap };

template <typename Scalar = double>
class Imft {
 public:
  using G = Gaussian<Scalar, 3>;

  struct Assignment {
    std::vector<std::uint32_t> ids;  ///< per observation of the frame: its track ID (≥ 1)
    std::vector<LinkKind> kinds;     ///< per observation
    std::vector<std::uint32_t> unseen;  ///< live tracks not observed in this frame (occluded or gone), ascending
    int corrections = 0;  ///< links inside the window changed by this frame's solve
  };

  explicit Imft(ImftParams params = {}) : params_(params) { params_.validate(); }

  const ImftParams& params() const { return params_; }
  /// Observations the window holds now (at most W frames' worth): the tracker's memory.
  std::size_t window_observations() const { return vertices_.size(); }
  /// Frames processed since construction or reset().
  std::int64_t frame() const { return frame_; }
  void reset() {
    vertices_.clear();
    base_ = 0;
    frame_ = 0;
    next_id_ = 1;
  }

  /// Adds one frame of observations and returns their track IDs.
  Assignment update(const std::vector<G>& observations) {
    const std::int64_t now = frame_++;
    // 1. Slide the window: links out of vertices that leave it become final.
    while (!vertices_.empty() && vertices_.front().frame <= now - params_.window) {
      const Vertex& old = vertices_.front();
      if (old.succ >= 0) vertices_[static_cast<std::size_t>(old.succ - base_)].committed = true;
      vertices_.pop_front();
      ++base_;
    }
    for (auto& v : vertices_) {  // links into the leaving frame are gone
      if (v.pred >= 0 && v.pred < base_) v.pred = -1;
    }
    const std::int64_t first_new = base_ + static_cast<std::int64_t>(vertices_.size());
    for (const auto& g : observations) vertices_.push_back(Vertex{g, now});

    // 2. Candidate arcs u → v, frame(u) < frame(v), v not already final.
    const int n = static_cast<int>(vertices_.size());
    struct Arc {
      std::int64_t u, v;
      double d;
    };
    std::vector<Arc> arcs;
    double dmax = 0;
    for (int vi = 0; vi < n; ++vi) {
      const Vertex& v = at(base_ + vi);
      if (v.committed) continue;
      for (int ui = 0; ui < vi; ++ui) {
        const Vertex& u = at(base_ + ui);
        if (u.frame >= v.frame) continue;
        const double d = static_cast<double>(symmetric_kl(u.g, v.g));
        if (!(d <= params_.max_distance)) continue;
        arcs.push_back({base_ + ui, base_ + vi, d});
        dmax = std::max(dmax, d);
      }
    }
    const double denominator = std::max(dmax, params_.distance_floor);
    // 3. Maximum-weight matching of the split graph (out-copies × in-copies),
    //    exactly, by the Hungarian method on negated weights.
    Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(n, n);
    std::vector<double> weight_of(static_cast<std::size_t>(n) * n, -1);
    for (const Arc& a : arcs) {
      const double gap = static_cast<double>(at(a.v).frame - at(a.u).frame);
      const double w = (denominator > 0 ? 1.0 - a.d / denominator : 1.0) - params_.skip_penalty * (gap - 1);
      if (w < params_.min_weight) continue;
      cost(a.u - base_, a.v - base_) = -w;
      weight_of[static_cast<std::size_t>(a.u - base_) * n + (a.v - base_)] = w;
    }
    // Committed vertices have no candidate in-arc: their in-link is final.
    const std::vector<int> match = min_cost_assignment(cost);
    Assignment out;
    std::vector<std::int64_t> old_pred(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      old_pred[static_cast<std::size_t>(i)] = at(base_ + i).pred;
      if (!at(base_ + i).committed) at(base_ + i).pred = -1;
      at(base_ + i).succ = -1;
    }
    for (int ui = 0; ui < n; ++ui) {
      const int vi = match[static_cast<std::size_t>(ui)];
      if (vi < 0 || weight_of[static_cast<std::size_t>(ui) * n + vi] < 0) continue;
      at(base_ + ui).succ = base_ + vi;
      at(base_ + vi).pred = base_ + ui;
    }
    // Old vertices whose predecessor changed: corrections of earlier links.
    for (std::int64_t i = 0; i < first_new - base_; ++i)
      if (at(base_ + i).pred != old_pred[static_cast<std::size_t>(i)] && !at(base_ + i).committed) ++out.corrections;

    // 4. Track IDs along the paths, in frame order. A head keeps the ID it
    //    had unless an earlier head claims it; otherwise it gets a new one.
    std::map<std::uint32_t, std::int64_t> claimed;  // id → head
    for (int i = 0; i < n; ++i) {
      Vertex& v = at(base_ + i);
      if (v.pred >= 0) {
        v.id = at(v.pred).id;
      } else if (v.committed || (v.id != 0 && !claimed.count(v.id))) {
        claimed[v.id] = base_ + i;
      } else {
        v.id = next_id_++;
        if (next_id_ == 0) next_id_ = 1;  // after 2^32 - 1 tracks in one sequence IDs wrap; 0 stays background
        claimed[v.id] = base_ + i;
      }
    }
    // 5. The newest frame's answer.
    std::map<std::uint32_t, std::int64_t> last_frame;  // per live track, its latest frame in the window
    for (int i = 0; i < n; ++i) {
      const Vertex& v = at(base_ + i);
      auto [it, fresh] = last_frame.emplace(v.id, v.frame);
      if (!fresh) it->second = std::max(it->second, v.frame);
    }
    for (std::int64_t i = first_new; i < base_ + n; ++i) {
      const Vertex& v = at(i);
      out.ids.push_back(v.id);
      if (v.pred < 0)
        out.kinds.push_back(LinkKind::new_track);
      else
        out.kinds.push_back(at(v.pred).frame == now - 1 ? LinkKind::extension : LinkKind::after_gap);
    }
    for (const auto& [id, f] : last_frame)
      if (f < now) out.unseen.push_back(id);
    return out;
  }

  /// The track ID the window now gives observation `index` of frame `frame`
  /// (which must still be in the window): corrections change it.
  std::uint32_t track_of(std::int64_t frame, std::size_t index) const {
    std::size_t k = 0;
    for (const auto& v : vertices_)
      if (v.frame == frame && k++ == index) return v.id;
    throw std::out_of_range("finst::Imft::track_of: that observation is not in the window");
  }

 private:
  struct Vertex {
    G g;
    std::int64_t frame;
    std::int64_t pred = -1;  // absolute vertex number (64-bit: no overflow in any run)
    std::int64_t succ = -1;
    std::uint32_t id = 0;
    bool committed = false;  // the in-link is final (its tail left the window)
  };
  Vertex& at(std::int64_t absolute) { return vertices_[static_cast<std::size_t>(absolute - base_)]; }
  const Vertex& at(std::int64_t absolute) const { return vertices_[static_cast<std::size_t>(absolute - base_)]; }

  ImftParams params_;
  std::deque<Vertex> vertices_;  // the window, in frame order
  std::int64_t base_ = 0;                 // absolute number of vertices_.front()
  std::int64_t frame_ = 0;
  std::uint32_t next_id_ = 1;
};

}  // namespace finst
