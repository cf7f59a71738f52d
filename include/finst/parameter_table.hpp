// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// The one table of every parameter: each field of each parameter struct of
// IndividuatorConfig, by name, in declaration order. Writing run.json,
// reading `--config`, the docs' parameter page (checked by a test) and the
// test that every field is here all walk it: a field added to a struct and
// not to this table fails that test.
#pragma once

#include "finst/config.hpp"

#include <string>
#include <type_traits>

namespace finst {

/// Whether T is a parameter struct (a section of the table) rather than a leaf.
template <typename T>
constexpr bool is_parameter_section_v =
    std::is_same_v<T, IndividuatorConfig> || std::is_same_v<T, SensorParams> || std::is_same_v<T, FrontEndParams> ||
    std::is_same_v<T, Workspace> || std::is_same_v<T, PlaneParams> || std::is_same_v<T, ClusteringParams> ||
    std::is_same_v<T, ConvexParams> || std::is_same_v<T, NormalParams> || std::is_same_v<T, ColourJoin> || std::is_same_v<T, OcclusionJoin> || std::is_same_v<T, StackCut> || std::is_same_v<T, BandRecovery> || std::is_same_v<T, RectificationParams> || std::is_same_v<T, AmbiguityParams> ||
    std::is_same_v<T, GmmParams> || std::is_same_v<T, RegistrationParams> || std::is_same_v<T, GsfParams> ||
    std::is_same_v<T, ImftParams>;

/// Calls `visit(name, field)` for every field of the parameter struct `s`
/// (const or not), in declaration order.
template <typename S, typename Visit>
void for_each_field(S& s, Visit&& v) {
  using T = std::remove_const_t<S>;
  static_assert(is_parameter_section_v<T>, "not a parameter struct");
  if constexpr (std::is_same_v<T, IndividuatorConfig>) {
    v("method", s.method), v("sensor", s.sensor), v("front_end", s.front_end), v("rectification", s.rectification);
    v("tracker", s.tracker);
  } else if constexpr (std::is_same_v<T, SensorParams>) {
    v("viewpoint", s.viewpoint);
  } else if constexpr (std::is_same_v<T, FrontEndParams>) {
    v("workspace", s.workspace), v("leaf", s.leaf), v("plane", s.plane), v("segmentation", s.segmentation);
    v("clustering", s.clustering), v("convex", s.convex), v("occlusion", s.occlusion), v("stacks", s.stacks), v("band", s.band);
  } else if constexpr (std::is_same_v<T, Workspace>) {
    v("centre", s.centre), v("radius", s.radius), v("box_min", s.box_min), v("box_max", s.box_max);
  } else if constexpr (std::is_same_v<T, PlaneParams>) {
    v("threshold", s.threshold), v("max_iterations", s.max_iterations), v("seed", s.seed);
    v("min_inlier_fraction", s.min_inlier_fraction), v("min_inliers", s.min_inliers), v("reuse_fraction", s.reuse_fraction);
  } else if constexpr (std::is_same_v<T, ClusteringParams>) {
    v("tolerance", s.tolerance), v("min_size", s.min_size), v("max_size", s.max_size);
  } else if constexpr (std::is_same_v<T, ConvexParams>) {
    v("normals", s.normals), v("concavity_deg", s.concavity_deg), v("sanity", s.sanity), v("min_region", s.min_region);
    v("crease_deg", s.crease_deg), v("min_crease_share", s.min_crease_share), v("max_border_share", s.max_border_share), v("gentle_first", s.gentle_first);
    v("colour", s.colour);
  } else if constexpr (std::is_same_v<T, ColourJoin>) {
    v("enabled", s.enabled), v("max_rgb", s.max_rgb), v("max_chroma", s.max_chroma), v("min_contacts", s.min_contacts);
    v("edge_rgb", s.edge_rgb), v("edge_chroma", s.edge_chroma), v("mixed_chroma", s.mixed_chroma), v("gentle_alike", s.gentle_alike);
    v("mixed_steps", s.mixed_steps), v("stack_margin", s.stack_margin), v("small_alike", s.small_alike);
  } else if constexpr (std::is_same_v<T, OcclusionJoin>) {
    v("enabled", s.enabled), v("min_bridges", s.min_bridges), v("min_bridge_share", s.min_bridge_share);
    v("max_angle_deg", s.max_angle_deg), v("max_offset", s.max_offset), v("offset_slope", s.offset_slope), v("margin", s.margin);
    v("side", s.side);
  } else if constexpr (std::is_same_v<T, StackCut>) {
    v("enabled", s.enabled), v("margin", s.margin), v("min_creases", s.min_creases), v("min_cover", s.min_cover), v("max_base", s.max_base), v("on_regions", s.on_regions), v("max_depth", s.max_depth);
  } else if constexpr (std::is_same_v<T, NormalParams>) {
    v("from_points", s.from_points), v("passes", s.passes), v("own_points", s.own_points), v("min_planarity", s.min_planarity);
  } else if constexpr (std::is_same_v<T, BandRecovery>) {
    v("enabled", s.enabled), v("height_margin", s.height_margin), v("footprint_margin", s.footprint_margin);
    v("edge_band", s.edge_band), v("edge_merge_deg", s.edge_merge_deg);
  } else if constexpr (std::is_same_v<T, RectificationParams>) {
    v("graph", s.graph), v("gmm", s.gmm), v("registration", s.registration), v("gsf", s.gsf);
    v("keep_unobserved", s.keep_unobserved), v("unobserved_min_age", s.unobserved_min_age), v("recall_frames", s.recall_frames), v("recall_last_view", s.recall_last_view), v("full_view_share", s.full_view_share), v("full_view_frames", s.full_view_frames), v("min_part_voxels", s.min_part_voxels), v("owners_by_colour", s.owners_by_colour), v("max_change_kl", s.max_change_kl);
    v("max_split_growth", s.max_split_growth), v("max_fragment_spread", s.max_fragment_spread),
        v("join_touching_parts", s.join_touching_parts), v("distinct_colour_parts", s.distinct_colour_parts),
        v("piece_distance", s.piece_distance),
        v("piece_edge_margin", s.piece_edge_margin), v("edge_remembered", s.edge_remembered), v("piece_beside", s.piece_beside), v("held_piece_frames", s.held_piece_frames),
        v("entry_remembered", s.entry_remembered), v("foreign_to_arm", s.foreign_to_arm), v("foreign_off_arm", s.foreign_off_arm), v("foreign_points_off_arm", s.foreign_points_off_arm),
        v("colours_after_foreign", s.colours_after_foreign), v("colours_from_full_views", s.colours_from_full_views), v("colours_not_of_others", s.colours_not_of_others),
        v("contain_mahalanobis", s.contain_mahalanobis), v("glimpse_mahalanobis", s.glimpse_mahalanobis),
        v("min_glimpse_points", s.min_glimpse_points);
    v("join_fragments", s.join_fragments), v("min_new_voxels", s.min_new_voxels), v("foreign_voxels", s.foreign_voxels),
        v("inside_mahalanobis", s.inside_mahalanobis);
    v("edge_margin", s.edge_margin), v("growth_chroma", s.growth_chroma), v("colour_share", s.colour_share);
  } else if constexpr (std::is_same_v<T, AmbiguityParams>) {
    v("gate", s.gate), v("alpha", s.alpha), v("parent_is_larger", s.parent_is_larger), v("rescue_lost", s.rescue_lost);
  } else if constexpr (std::is_same_v<T, GmmParams>) {
    v("points_per_component", s.points_per_component), v("max_components", s.max_components);
    v("max_iterations", s.max_iterations), v("tolerance", s.tolerance), v("min_weight", s.min_weight), v("seed", s.seed);
  } else if constexpr (std::is_same_v<T, RegistrationParams>) {
    v("outlier_weight", s.outlier_weight), v("sensor_noise", s.sensor_noise), v("initial_noise", s.initial_noise);
    v("annealing", s.annealing), v("max_iterations", s.max_iterations), v("translation_tolerance", s.translation_tolerance);
    v("rotation_tolerance", s.rotation_tolerance), v("cutoff", s.cutoff), v("min_support", s.min_support);
  } else if constexpr (std::is_same_v<T, GsfParams>) {
    v("max_hypotheses", s.max_hypotheses), v("process_translation", s.process_translation);
    v("process_rotation", s.process_rotation), v("measurement_translation", s.measurement_translation);
    v("measurement_rotation", s.measurement_rotation), v("spawn_yaw", s.spawn_yaw), v("confident_weight", s.confident_weight);
    v("fit_margin", s.fit_margin), v("support_ratio", s.support_ratio), v("prune_weight", s.prune_weight);
    v("merge_distance", s.merge_distance), v("respawn_after", s.respawn_after);
  } else if constexpr (std::is_same_v<T, ImftParams>) {
    v("window", s.window), v("distance_floor", s.distance_floor), v("max_distance", s.max_distance);
    v("min_weight", s.min_weight), v("skip_penalty", s.skip_penalty), v("keep_continuations", s.keep_continuations),
        v("whole_takes_from_new", s.whole_takes_from_new);
  }
}

/// Calls `visit(path, leaf)` for every leaf parameter under `s` (a number, a
/// bool, an enum, an optional or fixed 3-vector), `path` dotted from `s`
/// ("front_end.plane.threshold" from the IndividuatorConfig), `prefix` first.
template <typename S, typename Visit>
void for_each_parameter(S& s, Visit&& visit, const std::string& prefix = "") {
  for_each_field(s, [&](const char* name, auto& field) {
    using F = std::remove_const_t<std::remove_reference_t<decltype(field)>>;
    const std::string path = prefix.empty() ? std::string(name) : prefix + "." + name;
    if constexpr (is_parameter_section_v<F>)
      for_each_parameter(field, visit, path);
    else
      visit(path, field);
  });
}

}  // namespace finst
