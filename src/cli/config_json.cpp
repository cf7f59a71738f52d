// finst — IndividuatorConfig to and from JSON.
// SPDX-License-Identifier: BSD-3-Clause
#include "config_json.hpp"

#include "finst/io/error.hpp"
#include "finst/io/sequence_info.hpp"
#include "finst/parameter_table.hpp"

#include <array>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <type_traits>
#include <utility>
#include <vector>

namespace finst::cli {
using nlohmann::json;

namespace {

// Every parameter is in finst::for_each_parameter's table (parameter_table.hpp):
// writing run.json and reading --config both walk it, so neither can miss a
// field. Per leaf type: how it reads from and writes to JSON.

json::json_pointer pointer(const std::string& dotted) {
  std::string p = "/" + dotted;
  for (char& ch : p)
    if (ch == '.') ch = '/';
  return json::json_pointer(p);
}

const std::vector<std::pair<const char*, AmbiguityGate>>& names_of(AmbiguityGate) {
  static const std::vector<std::pair<const char*, AmbiguityGate>> n = {{"normalized_l2", AmbiguityGate::normalized_l2},
                                                                        {"mean_gate", AmbiguityGate::mean_gate}};
  return n;
}

json to_json_value(Method m) { return to_string(m); }
json to_json_value(Segmentation m) { return to_string(m); }
json to_json_value(AmbiguityGate g) {
  for (const auto& [name, value] : names_of(g))
    if (value == g) return name;
  return nullptr;
}
json to_json_value(const std::optional<Eigen::Vector3f>& v) {
  return v ? json{v->x(), v->y(), v->z()} : json(nullptr);
}
json to_json_value(const std::array<float, 3>& v) { return {v[0], v[1], v[2]}; }
template <typename T>
json to_json_value(const T& v) {
  static_assert(std::is_arithmetic_v<T>, "a leaf type config_json.cpp does not know");
  return v;
}

// Reads `v` into `value`; returns what is wrong with it, or nothing.
template <typename Enum>
std::optional<std::string> parsed_name(const json& v, Enum& value, Enum (*parse)(const std::string&)) {
  if (!v.is_string()) return "must be a string";
  try {
    value = parse(v.get<std::string>());
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}
std::optional<std::string> from_json_value(const json& v, Method& value) { return parsed_name(v, value, &parse_method); }
std::optional<std::string> from_json_value(const json& v, Segmentation& value) {
  return parsed_name(v, value, &parse_segmentation);
}
std::optional<std::string> from_json_value(const json& v, AmbiguityGate& value) {
  for (const auto& [name, g] : names_of(value))
    if (v == name) return value = g, std::nullopt;
  return "must be \"normalized_l2\" or \"mean_gate\"";
}
std::optional<std::string> vector_of(const json& v, Eigen::Vector3f& out) {
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    return "must be an array of 3 numbers";
  out = Eigen::Vector3f(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
  return std::nullopt;
}
std::optional<std::string> from_json_value(const json& v, std::optional<Eigen::Vector3f>& value) {
  if (v.is_null()) return value.reset(), std::nullopt;
  Eigen::Vector3f x;
  auto wrong = vector_of(v, x);
  if (!wrong) value = x;
  return wrong;
}
std::optional<std::string> from_json_value(const json& v, std::array<float, 3>& value) {
  Eigen::Vector3f x;
  auto wrong = vector_of(v, x);
  if (!wrong) value = {x.x(), x.y(), x.z()};
  return wrong;
}
template <typename T>
std::optional<std::string> from_json_value(const json& v, T& value) {
  static_assert(std::is_arithmetic_v<T>, "a leaf type config_json.cpp does not know");
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) return "must be true or false";
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer() || (!std::is_signed_v<T> && !v.is_number_unsigned())) return "must be an integer";
    const bool fits = v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                                             : v.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                                   v.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
    if (!fits) return "is out of range";
  } else {
    if (!v.is_number()) return "must be a number";
  }
  value = v.get<T>();
  return std::nullopt;
}

}  // namespace

json config_to_json(const IndividuatorConfig& c) {
  json j = json::object();
  for_each_parameter(c, [&](const std::string& path, const auto& value) {
    json v = to_json_value(value);
    if (!v.is_null()) j[pointer(path)] = std::move(v);  // an unset optional is left out
  });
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
  return config_from_json(j, path);
}

void apply_sequence_workspace(IndividuatorConfig& config, const std::string& folder) {
  const io::SequenceInfo info = io::read_sequence_info(folder);
  if (!info.workspace || config.front_end.workspace.centre || config.front_end.workspace.is_box()) return;
  const auto vector = [](const std::array<double, 3>& a) {
    return Eigen::Vector3f(static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(a[2]));
  };
  const auto& w = *info.workspace;
  if (w.box_min && w.box_max) {
    config.front_end.workspace.box_min = vector(*w.box_min);
    config.front_end.workspace.box_max = vector(*w.box_max);
  } else if (w.centre) {
    config.front_end.workspace.centre = vector(*w.centre);
    config.front_end.workspace.radius = static_cast<float>(w.radius);
  }
}

void apply_run_options(IndividuatorConfig& config, const std::string& method, const std::string& segmentation,
                       const std::string& folder) {
  if (!method.empty()) config.method = parse_method(method);
  if (!segmentation.empty()) config.front_end.segmentation = parse_segmentation(segmentation);
  if (!folder.empty()) apply_sequence_workspace(config, folder);
}

IndividuatorConfig config_from_json(const json& j, const std::string& path) {
  const auto fail = [&](const std::string& key, const std::string& what) -> io::Error {
    return io::Error(path + ": '" + key + "' " + what);
  };
  IndividuatorConfig c;
  // The known leaves and the sections above them.
  std::set<std::string> leaves, sections = {""};
  for_each_parameter(c, [&](const std::string& p, const auto&) { leaves.insert(p); });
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
      else if (key == "front_end.band.viewpoint")
        throw fail(key, "is now 'sensor.viewpoint' (see docs/parameters.md)");
      else if (!leaves.count(key))
        throw fail(key, "is not a parameter (see docs/parameters.md)");
    }
  };
  check(check, j, "");
  for_each_parameter(c, [&](const std::string& p, auto& value) {
    const auto ptr = pointer(p);
    if (!j.contains(ptr)) return;
    if (const auto wrong = from_json_value(j.at(ptr), value)) throw fail(p, *wrong);
  });
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw io::Error(path + ": " + e.what());
  }
  return c;
}

}  // namespace finst::cli
