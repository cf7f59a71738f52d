// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Every tunable of the pipeline in one struct, with the paper's defaults
// (docs/parameters.md); parameter_table.hpp walks all of them by name.
#pragma once

#include "finst/imft.hpp"
#include "finst/location_front_end.hpp"
#include "finst/rectification/params.hpp"
#include "finst/sensor.hpp"

#include <stdexcept>
#include <string>

namespace finst {

/// Which individuation strategy runs.
enum class Method {
  proposed,       ///< location + ambiguity graph + rectification by feature (the paper's method)
  location_only,  ///< Euclidean clustering + IMFT (the paper's individuation-by-location baseline)
  feature_only,   ///< every object registered and every voxel labelled by eq 10, every frame (the paper's baseline)
};

inline const char* to_string(Method m) {
  switch (m) {
    case Method::proposed: return "proposed";
    case Method::location_only: return "location";
    case Method::feature_only: return "feature";
  }
  return "?";
}

/// "proposed", "location" (or "location_only"), "feature" (or "feature_only");
/// throws std::invalid_argument otherwise.
inline Method parse_method(const std::string& name) {
  if (name == "proposed") return Method::proposed;
  if (name == "location" || name == "location_only") return Method::location_only;
  if (name == "feature" || name == "feature_only") return Method::feature_only;
  throw std::invalid_argument("unknown method '" + name + "' (available: proposed, location, feature)");
}

/// Every tunable of every stage, with the paper's defaults (docs/parameters.md).
struct IndividuatorConfig {
  Method method = Method::proposed;
  SensorParams sensor;                ///< where the camera sees from
  /// workspace, voxel leaf, table plane, segmentation. The pipeline's front
  /// end segments by shape (Segmentation::convex: better than Euclidean
  /// clustering for every method in both readings of the synthetic
  /// benchmark and on the real frames, docs/segmentation.md); a
  /// FrontEndParams of its own stays Euclidean, the paper's and PCL's.
  FrontEndParams front_end = [] {
    FrontEndParams f;
    f.segmentation = Segmentation::convex;
    return f;
  }();
  RectificationParams rectification;  ///< ambiguity graph, GMMs, registration, pose filter
  ImftParams tracker;                 ///< window, weights
  /// Throws std::invalid_argument naming the absurd value.
  void validate() const {
    sensor.validate();
    front_end.validate();
    rectification.validate();
    tracker.validate();
  }
};

}  // namespace finst
