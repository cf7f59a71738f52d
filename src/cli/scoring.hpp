// finst — scoring a result folder against a truth folder (finst eval, finst report).
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "finst/eval/pmota.hpp"

#include <cstdint>
#include <filesystem>

namespace finst::cli {

/// The hand's label of a finst sim sequence, from its truth.json; throws
/// io::Error naming the file when it is absent or has none.
std::uint32_t hand_label_of(const std::filesystem::path& truth_dir);

/// PMOTA (eq 11) of every frame of `result_dir` against `truth_dir`: same
/// number of frames, same number of points per frame, both with a label
/// field; otherwise io::Error naming the file.
eval::PmotaSummary score_folders(const std::filesystem::path& truth_dir, const std::filesystem::path& result_dir,
                                 const eval::PmotaOptions& options);

}  // namespace finst::cli
