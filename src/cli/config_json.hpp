// finst — IndividuatorConfig to and from JSON (finst run --config, run.json).
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "finst/config.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace finst::cli {

/// Every parameter, with its current value.
nlohmann::json config_to_json(const IndividuatorConfig& config);

/// Reads a JSON object of the same shape as config_to_json's; absent keys keep
/// their defaults, unknown keys are an error (a typo must not pass silently).
/// Throws io::Error naming the file and the key; the result is validated.
IndividuatorConfig read_config_file(const std::string& path);

/// The workspace of the sequence in `folder` (its sequence.json, when it has
/// one: finst sim writes the scene's) unless `config` sets one already — what
/// `finst run --input folder` does. Throws io::Error for a malformed file.
void apply_sequence_workspace(IndividuatorConfig& config, const std::string& folder);

/// `finst run`'s options on `config`: the method and the front end when named
/// (empty: the configuration's), then the workspace of the sequence in
/// `folder` when one is given (apply_sequence_workspace). Throws
/// std::invalid_argument for an unknown name, io::Error for a malformed
/// sequence.json.
void apply_run_options(IndividuatorConfig& config, const std::string& method, const std::string& segmentation,
                       const std::string& folder);

/// The same from a parsed JSON value; `where` names its source in the errors.
IndividuatorConfig config_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace finst::cli
