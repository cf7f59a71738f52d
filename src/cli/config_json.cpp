// finst — IndividuatorConfig to and from JSON.
// SPDX-License-Identifier: BSD-3-Clause
#include "config_json.hpp"

#include "finst/io/error.hpp"

#include <fstream>

namespace finst::cli {
using nlohmann::json;

json config_to_json(const IndividuatorConfig& c) {
  const auto& fe = c.front_end;
  json ws = {{"radius", fe.workspace.radius}};
  if (fe.workspace.centre) ws["centre"] = {fe.workspace.centre->x(), fe.workspace.centre->y(), fe.workspace.centre->z()};
  if (fe.workspace.is_box()) {
    ws["box_min"] = {fe.workspace.box_min->x(), fe.workspace.box_min->y(), fe.workspace.box_min->z()};
    ws["box_max"] = {fe.workspace.box_max->x(), fe.workspace.box_max->y(), fe.workspace.box_max->z()};
  }
  return {{"method", to_string(c.method)},
          {"front_end",
           {{"workspace", ws},
            {"leaf", fe.leaf},
            {"plane",
             {{"threshold", fe.plane.threshold},
              {"max_iterations", fe.plane.max_iterations},
              {"seed", fe.plane.seed},
              {"min_inlier_fraction", fe.plane.min_inlier_fraction},
              {"min_inliers", fe.plane.min_inliers},
              {"reuse_fraction", fe.plane.reuse_fraction}}},
            {"clustering",
             {{"tolerance", fe.clustering.tolerance},
              {"min_size", fe.clustering.min_size},
              {"max_size", fe.clustering.max_size}}}}},
          {"rectification",
           {{"graph",
             {{"gate", c.rectification.graph.gate == AmbiguityGate::mean_gate ? "mean_gate" : "normalized_l2"},
              {"alpha", c.rectification.graph.alpha},
              {"parent_is_larger", c.rectification.graph.parent_is_larger}}},
            {"gmm",
             {{"points_per_component", c.rectification.gmm.points_per_component},
              {"max_components", c.rectification.gmm.max_components},
              {"max_iterations", c.rectification.gmm.max_iterations},
              {"seed", c.rectification.gmm.seed}}},
            {"registration",
             {{"outlier_weight", c.rectification.registration.outlier_weight},
              {"sensor_noise", c.rectification.registration.sensor_noise},
              {"initial_noise", c.rectification.registration.initial_noise},
              {"annealing", c.rectification.registration.annealing},
              {"max_iterations", c.rectification.registration.max_iterations},
              {"cutoff", c.rectification.registration.cutoff}}},
            {"gsf",
             {{"max_hypotheses", c.rectification.gsf.max_hypotheses},
              {"process_translation", c.rectification.gsf.process_translation},
              {"process_rotation", c.rectification.gsf.process_rotation},
              {"spawn_yaw", c.rectification.gsf.spawn_yaw},
              {"support_ratio", c.rectification.gsf.support_ratio}}},
            {"keep_unobserved", c.rectification.keep_unobserved},
            {"min_part_voxels", c.rectification.min_part_voxels},
            {"max_change_kl", c.rectification.max_change_kl},
            {"min_new_voxels", c.rectification.min_new_voxels},
            {"inside_mahalanobis", c.rectification.inside_mahalanobis}}},
          {"tracker",
           {{"window", c.tracker.window},
            {"distance_floor", c.tracker.distance_floor},
            {"max_distance", c.tracker.max_distance},
            {"min_weight", c.tracker.min_weight},
            {"skip_penalty", c.tracker.skip_penalty}}}};
}

namespace {

struct Reader {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw io::Error(file + ": '" + key + "' " + what);
  }
  // Checks that `j` is an object with no keys outside `known`.
  void keys(const json& j, const std::string& where, std::initializer_list<const char*> known) const {
    if (!j.is_object()) fail(where, "must be an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool ok = false;
      for (const char* k : known) ok = ok || it.key() == k;
      if (!ok) fail(where.empty() ? it.key() : where + "." + it.key(), "is not a parameter (see docs/parameters.md)");
    }
  }
  template <typename T>
  void get(const json& j, const char* key, const std::string& where, T& out) const {
    if (!j.contains(key)) return;
    try {
      out = j.at(key).get<T>();
    } catch (const json::exception&) {
      fail(where + key, "has the wrong type");
    }
  }
  Eigen::Vector3f vec3(const json& j, const std::string& key) const {
    if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
      fail(key, "must be an array of 3 numbers");
    return {j[0].get<float>(), j[1].get<float>(), j[2].get<float>()};
  }
};

}  // namespace

IndividuatorConfig read_config_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw io::Error(path + ": cannot open the configuration file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw io::Error(path + ": not valid JSON: " + e.what());
  }
  const Reader r{path};
  IndividuatorConfig c;
  r.keys(j, "", {"method", "front_end", "rectification", "tracker"});
  if (j.contains("method")) {
    std::string m;
    r.get(j, "method", "", m);
    try {
      c.method = parse_method(m);
    } catch (const std::invalid_argument& e) {
      r.fail("method", e.what());
    }
  }
  if (j.contains("front_end")) {
    const json& f = j["front_end"];
    r.keys(f, "front_end", {"workspace", "leaf", "plane", "clustering"});
    r.get(f, "leaf", "front_end.", c.front_end.leaf);
    if (f.contains("workspace")) {
      const json& w = f["workspace"];
      r.keys(w, "front_end.workspace", {"radius", "centre", "box_min", "box_max"});
      r.get(w, "radius", "front_end.workspace.", c.front_end.workspace.radius);
      if (w.contains("centre")) c.front_end.workspace.centre = r.vec3(w["centre"], "front_end.workspace.centre");
      if (w.contains("box_min")) c.front_end.workspace.box_min = r.vec3(w["box_min"], "front_end.workspace.box_min");
      if (w.contains("box_max")) c.front_end.workspace.box_max = r.vec3(w["box_max"], "front_end.workspace.box_max");
    }
    if (f.contains("plane")) {
      const json& p = f["plane"];
      r.keys(p, "front_end.plane", {"threshold", "max_iterations", "seed", "min_inlier_fraction", "min_inliers", "reuse_fraction"});
      r.get(p, "threshold", "front_end.plane.", c.front_end.plane.threshold);
      r.get(p, "max_iterations", "front_end.plane.", c.front_end.plane.max_iterations);
      r.get(p, "seed", "front_end.plane.", c.front_end.plane.seed);
      r.get(p, "min_inlier_fraction", "front_end.plane.", c.front_end.plane.min_inlier_fraction);
      r.get(p, "min_inliers", "front_end.plane.", c.front_end.plane.min_inliers);
      r.get(p, "reuse_fraction", "front_end.plane.", c.front_end.plane.reuse_fraction);
    }
    if (f.contains("clustering")) {
      const json& cl = f["clustering"];
      r.keys(cl, "front_end.clustering", {"tolerance", "min_size", "max_size"});
      r.get(cl, "tolerance", "front_end.clustering.", c.front_end.clustering.tolerance);
      r.get(cl, "min_size", "front_end.clustering.", c.front_end.clustering.min_size);
      r.get(cl, "max_size", "front_end.clustering.", c.front_end.clustering.max_size);
    }
  }
  if (j.contains("rectification")) {
    const json& x = j["rectification"];
    auto& rc = c.rectification;
    r.keys(x, "rectification", {"graph", "gmm", "registration", "gsf", "keep_unobserved", "min_part_voxels", "max_change_kl", "min_new_voxels", "inside_mahalanobis"});
    r.get(x, "min_part_voxels", "rectification.", rc.min_part_voxels);
    r.get(x, "keep_unobserved", "rectification.", rc.keep_unobserved);
    r.get(x, "min_new_voxels", "rectification.", rc.min_new_voxels);
    r.get(x, "max_change_kl", "rectification.", rc.max_change_kl);
    r.get(x, "inside_mahalanobis", "rectification.", rc.inside_mahalanobis);
    if (x.contains("graph")) {
      const json& g = x["graph"];
      r.keys(g, "rectification.graph", {"gate", "alpha", "parent_is_larger"});
      if (g.contains("gate")) {
        std::string gate;
        r.get(g, "gate", "rectification.graph.", gate);
        if (gate == "mean_gate")
          rc.graph.gate = AmbiguityGate::mean_gate;
        else if (gate == "normalized_l2")
          rc.graph.gate = AmbiguityGate::normalized_l2;
        else
          r.fail("rectification.graph.gate", "must be \"normalized_l2\" or \"mean_gate\"");
      }
      r.get(g, "alpha", "rectification.graph.", rc.graph.alpha);
      r.get(g, "parent_is_larger", "rectification.graph.", rc.graph.parent_is_larger);
    }
    if (x.contains("gmm")) {
      const json& g = x["gmm"];
      r.keys(g, "rectification.gmm", {"points_per_component", "max_components", "max_iterations", "seed"});
      r.get(g, "points_per_component", "rectification.gmm.", rc.gmm.points_per_component);
      r.get(g, "max_components", "rectification.gmm.", rc.gmm.max_components);
      r.get(g, "max_iterations", "rectification.gmm.", rc.gmm.max_iterations);
      r.get(g, "seed", "rectification.gmm.", rc.gmm.seed);
    }
    if (x.contains("registration")) {
      const json& g = x["registration"];
      r.keys(g, "rectification.registration", {"outlier_weight", "sensor_noise", "initial_noise", "annealing", "max_iterations", "cutoff"});
      r.get(g, "outlier_weight", "rectification.registration.", rc.registration.outlier_weight);
      r.get(g, "sensor_noise", "rectification.registration.", rc.registration.sensor_noise);
      r.get(g, "initial_noise", "rectification.registration.", rc.registration.initial_noise);
      r.get(g, "annealing", "rectification.registration.", rc.registration.annealing);
      r.get(g, "max_iterations", "rectification.registration.", rc.registration.max_iterations);
      r.get(g, "cutoff", "rectification.registration.", rc.registration.cutoff);
    }
    if (x.contains("gsf")) {
      const json& g = x["gsf"];
      r.keys(g, "rectification.gsf", {"max_hypotheses", "process_translation", "process_rotation", "spawn_yaw", "support_ratio"});
      r.get(g, "max_hypotheses", "rectification.gsf.", rc.gsf.max_hypotheses);
      r.get(g, "process_translation", "rectification.gsf.", rc.gsf.process_translation);
      r.get(g, "process_rotation", "rectification.gsf.", rc.gsf.process_rotation);
      r.get(g, "spawn_yaw", "rectification.gsf.", rc.gsf.spawn_yaw);
      r.get(g, "support_ratio", "rectification.gsf.", rc.gsf.support_ratio);
    }
  }
  if (j.contains("tracker")) {
    const json& t = j["tracker"];
    r.keys(t, "tracker", {"window", "distance_floor", "max_distance", "min_weight", "skip_penalty"});
    r.get(t, "window", "tracker.", c.tracker.window);
    r.get(t, "distance_floor", "tracker.", c.tracker.distance_floor);
    r.get(t, "max_distance", "tracker.", c.tracker.max_distance);
    r.get(t, "min_weight", "tracker.", c.tracker.min_weight);
    r.get(t, "skip_penalty", "tracker.", c.tracker.skip_penalty);
  }
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw io::Error(path + ": " + e.what());
  }
  return c;
}

}  // namespace finst::cli
