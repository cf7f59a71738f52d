// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// An object's colours as rectification remembers them: which chromaticities
// (r, g, b)/(r + g + b), scaled to 0–255 — what shading does not change — its
// points have, on a grid of 8 × 8 chromaticity units over (r, g) (b follows
// from them). A printed box keeps every colour of its print; a region of
// another colour in its segment is something else. Independent of PCL.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace finst {

/// The chromaticity (r, g, b)/(r + g + b)·255 of a colour sum (r, g, b, count);
/// NaN where there is no colour (no point, or black).
inline Eigen::Vector3f chromaticity_of_sum(const Eigen::Vector4f& sum) {
  const float total = sum.x() + sum.y() + sum.z();
  if (!(sum.w() > 0) || !(total > 0)) return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  return sum.head<3>() * (255.0f / total);
}

class ColourSignature {
 public:
  static constexpr int kBins = 32;        ///< per axis
  static constexpr float kBinWidth = 8;   ///< chromaticity units per bin

  bool empty() const { return bins_.none(); }
  std::size_t size() const { return bins_.count(); }

  /// The bins holding at least `share` of `chromas` (NaN entries skipped).
  static ColourSignature of(const std::vector<Eigen::Vector3f>& chromas, double share) {
    std::vector<int> count(kBins * kBins, 0);
    std::size_t n = 0;
    for (const auto& c : chromas)
      if (c.allFinite()) ++count[static_cast<std::size_t>(index(c))], ++n;
    ColourSignature s;
    const double need = std::max(1.0, share * static_cast<double>(n));
    for (int b = 0; b < kBins * kBins; ++b)
      if (n > 0 && count[static_cast<std::size_t>(b)] >= need) s.bins_.set(static_cast<std::size_t>(b));
    return s;
  }

  /// The bins of the signature for whose centre chromaticity (r, g, b)
  /// `keep(chroma)` holds.
  template <typename Keep>
  ColourSignature kept_if(Keep keep) const {
    ColourSignature s;
    for (int r = 0; r < kBins; ++r)
      for (int g = 0; g < kBins; ++g) {
        const auto b = static_cast<std::size_t>(r * kBins + g);
        if (!bins_.test(b)) continue;
        const float cr = (static_cast<float>(r) + 0.5f) * kBinWidth, cg = (static_cast<float>(g) + 0.5f) * kBinWidth;
        if (keep(Eigen::Vector3f(cr, cg, 255.0f - cr - cg))) s.bins_.set(b);
      }
    return s;
  }

  /// Whether `chroma` lies within `distance` of a bin of the signature (of
  /// the bin's nearest point). False for NaN and for an empty signature.
  bool near(const Eigen::Vector3f& chroma, double distance) const {
    if (!chroma.allFinite() || bins_.none()) return false;
    const int reach = static_cast<int>(std::ceil(distance / kBinWidth));
    const int r0 = bin(chroma.x()), g0 = bin(chroma.y());
    const double d2 = distance * distance;
    for (int r = std::max(0, r0 - reach); r <= std::min(kBins - 1, r0 + reach); ++r)
      for (int g = std::max(0, g0 - reach); g <= std::min(kBins - 1, g0 + reach); ++g) {
        if (!bins_.test(static_cast<std::size_t>(r * kBins + g))) continue;
        const double dr = gap(chroma.x(), r), dg = gap(chroma.y(), g);
        if (dr * dr + dg * dg <= d2) return true;
      }
    return false;
  }

 private:
  static int bin(float v) { return std::clamp(static_cast<int>(v / kBinWidth), 0, kBins - 1); }
  static int index(const Eigen::Vector3f& c) { return bin(c.x()) * kBins + bin(c.y()); }
  // Distance of v to bin b's interval.
  static double gap(float v, int b) {
    const double lo = b * kBinWidth, hi = lo + kBinWidth;
    return v < lo ? lo - v : v > hi ? v - hi : 0.0;
  }

  std::bitset<kBins * kBins> bins_;
};

}  // namespace finst
