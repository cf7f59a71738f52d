// finst — IndividuatorConfig to and from JSON.
// SPDX-License-Identifier: BSD-3-Clause
#include "config_json.hpp"

#include "finst/io/error.hpp"

#include <array>
#include <cstdint>
#include <fstream>
#include <limits>
#include <set>

namespace finst::cli {
using nlohmann::json;

namespace {

// Every scalar parameter once, by its dotted JSON path: writing run.json and
// reading --config both walk this table, so neither can miss a field.
// The method, the workspace's optional vectors and the gate (an enum) are
// handled beside it.
template <typename Config, typename Visit>
void for_each_scalar(Config& c, Visit&& v) {
  auto& fe = c.front_end;
  v("front_end.workspace.radius", fe.workspace.radius);
  v("front_end.leaf", fe.leaf);
  v("front_end.plane.threshold", fe.plane.threshold);
  v("front_end.plane.max_iterations", fe.plane.max_iterations);
  v("front_end.plane.seed", fe.plane.seed);
  v("front_end.plane.min_inlier_fraction", fe.plane.min_inlier_fraction);
  v("front_end.plane.min_inliers", fe.plane.min_inliers);
  v("front_end.plane.reuse_fraction", fe.plane.reuse_fraction);
  v("front_end.clustering.tolerance", fe.clustering.tolerance);
  v("front_end.clustering.min_size", fe.clustering.min_size);
  v("front_end.clustering.max_size", fe.clustering.max_size);
  v("front_end.band.enabled", fe.band.enabled);
  v("front_end.band.height_margin", fe.band.height_margin);
  v("front_end.band.footprint_margin", fe.band.footprint_margin);
  v("front_end.band.edge_band", fe.band.edge_band);
  v("front_end.band.edge_merge_deg", fe.band.edge_merge_deg);
  auto& rc = c.rectification;
  v("rectification.graph.alpha", rc.graph.alpha);
  v("rectification.graph.parent_is_larger", rc.graph.parent_is_larger);
  v("rectification.graph.rescue_lost", rc.graph.rescue_lost);
  v("rectification.gmm.points_per_component", rc.gmm.points_per_component);
  v("rectification.gmm.max_components", rc.gmm.max_components);
  v("rectification.gmm.max_iterations", rc.gmm.max_iterations);
  v("rectification.gmm.seed", rc.gmm.seed);
  v("rectification.registration.outlier_weight", rc.registration.outlier_weight);
  v("rectification.registration.sensor_noise", rc.registration.sensor_noise);
  v("rectification.registration.initial_noise", rc.registration.initial_noise);
  v("rectification.registration.annealing", rc.registration.annealing);
  v("rectification.registration.max_iterations", rc.registration.max_iterations);
  v("rectification.registration.cutoff", rc.registration.cutoff);
  v("rectification.gsf.max_hypotheses", rc.gsf.max_hypotheses);
  v("rectification.gsf.process_translation", rc.gsf.process_translation);
  v("rectification.gsf.process_rotation", rc.gsf.process_rotation);
  v("rectification.gsf.spawn_yaw", rc.gsf.spawn_yaw);
  v("rectification.gsf.respawn_after", rc.gsf.respawn_after);
  v("rectification.gsf.support_ratio", rc.gsf.support_ratio);
  v("rectification.keep_unobserved", rc.keep_unobserved);
  v("rectification.min_part_voxels", rc.min_part_voxels);
  v("rectification.max_change_kl", rc.max_change_kl);
  v("rectification.max_split_growth", rc.max_split_growth);
  v("rectification.min_new_voxels", rc.min_new_voxels);
  v("rectification.inside_mahalanobis", rc.inside_mahalanobis);
  v("rectification.contain_mahalanobis", rc.contain_mahalanobis);
  v("rectification.join_fragments", rc.join_fragments);
  v("tracker.window", c.tracker.window);
  v("tracker.distance_floor", c.tracker.distance_floor);
  v("tracker.max_distance", c.tracker.max_distance);
  v("tracker.min_weight", c.tracker.min_weight);
  v("tracker.skip_penalty", c.tracker.skip_penalty);
}

// The 3-vectors: the workspace's optional ones and the band's viewpoint.
template <typename Config, typename Visit>
void for_each_vector(Config& c, Visit&& v) {
  v("front_end.workspace.centre", c.front_end.workspace.centre);
  v("front_end.workspace.box_min", c.front_end.workspace.box_min);
  v("front_end.workspace.box_max", c.front_end.workspace.box_max);
  v("front_end.band.viewpoint", c.front_end.band.viewpoint);
}

std::optional<Eigen::Vector3f> vector_of(const std::optional<Eigen::Vector3f>& v) { return v; }
std::optional<Eigen::Vector3f> vector_of(const std::array<float, 3>& v) { return Eigen::Vector3f(v[0], v[1], v[2]); }
void assign(std::optional<Eigen::Vector3f>& to, const Eigen::Vector3f& v) { to = v; }
void assign(std::array<float, 3>& to, const Eigen::Vector3f& v) { to = {v.x(), v.y(), v.z()}; }

constexpr const char* gate_path = "rectification.graph.gate";

json::json_pointer pointer(const std::string& dotted) {
  std::string p = "/" + dotted;
  for (char& ch : p)
    if (ch == '.') ch = '/';
  return json::json_pointer(p);
}

}  // namespace

json config_to_json(const IndividuatorConfig& c) {
  json j = {{"method", to_string(c.method)}};
  for_each_scalar(c, [&](const char* path, const auto& value) { j[pointer(path)] = value; });
  for_each_vector(c, [&](const char* path, const auto& value) {
    if (const auto v = vector_of(value)) j[pointer(path)] = {v->x(), v->y(), v->z()};
  });
  j[pointer(gate_path)] = c.rectification.graph.gate == AmbiguityGate::mean_gate ? "mean_gate" : "normalized_l2";
  return j;
}

IndividuatorConfig read_config_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw io::Error(path + ": cannot open the configuration file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw io::Error(path + ": not valid JSON: " + e.what());
  }
  const auto fail = [&](const std::string& key, const std::string& what) -> io::Error {
    return io::Error(path + ": '" + key + "' " + what);
  };
  IndividuatorConfig c;
  // The known leaves and the sections above them.
  std::set<std::string> leaves = {"method", gate_path}, sections = {""};
  const auto known = [&](const char* p, const auto&) { leaves.insert(p); };
  for_each_scalar(c, known);
  for_each_vector(c, known);
  for (const std::string& leaf : leaves)
    for (std::size_t dot = leaf.find('.'); dot != std::string::npos; dot = leaf.find('.', dot + 1))
      sections.insert(leaf.substr(0, dot));
  // Every key of the file must be a known leaf or section (a typo must not pass silently).
  const auto check = [&](const auto& self, const json& node, const std::string& where) -> void {
    if (!node.is_object()) throw fail(where.empty() ? "(top level)" : where, "must be an object");
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = where.empty() ? it.key() : where + "." + it.key();
      if (sections.count(key))
        self(self, it.value(), key);
      else if (!leaves.count(key))
        throw fail(key, "is not a parameter (see docs/parameters.md)");
    }
  };
  check(check, j, "");
  for_each_scalar(c, [&](const char* p, auto& value) {
    const auto ptr = pointer(p);
    if (!j.contains(ptr)) return;
    const json& v = j.at(ptr);
    using T = std::decay_t<decltype(value)>;
    const bool ok = std::is_same_v<T, bool> ? v.is_boolean()
                    : std::is_integral_v<T> ? v.is_number_integer() && (std::is_signed_v<T> || v.is_number_unsigned())
                                            : v.is_number();
    if (!ok) throw fail(p, std::is_same_v<T, bool> ? "must be true or false" : std::is_integral_v<T> ? "must be an integer" : "must be a number");
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      const bool fits = v.is_number_unsigned()
                            ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                            : v.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min());
      if (!fits) throw fail(p, "is out of range");
    }
    value = v.get<T>();
  });
  for_each_vector(c, [&](const char* p, auto& value) {
    const auto ptr = pointer(p);
    if (!j.contains(ptr)) return;
    const json& v = j.at(ptr);
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
      throw fail(p, "must be an array of 3 numbers");
    assign(value, Eigen::Vector3f(v[0].get<float>(), v[1].get<float>(), v[2].get<float>()));
  });
  if (j.contains("method")) {
    if (!j["method"].is_string()) throw fail("method", "must be a string");
    try {
      c.method = parse_method(j["method"].get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw fail("method", e.what());
    }
  }
  if (j.contains(pointer(gate_path))) {
    const json& g = j.at(pointer(gate_path));
    if (g == "mean_gate")
      c.rectification.graph.gate = AmbiguityGate::mean_gate;
    else if (g == "normalized_l2")
      c.rectification.graph.gate = AmbiguityGate::normalized_l2;
    else
      throw fail(gate_path, "must be \"normalized_l2\" or \"mean_gate\"");
  }
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw io::Error(path + ": " + e.what());
  }
  return c;
}

}  // namespace finst::cli
