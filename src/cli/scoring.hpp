// finst — scoring a result folder against a truth folder (finst eval, finst report).
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "finst/eval/pmota.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

namespace finst::cli {

/// The hand's label of a finst sim sequence, from its truth.json; throws
/// io::Error naming the file when it is absent or has none.
std::uint32_t hand_label_of(const std::filesystem::path& truth_dir);

/// The same where the truth is a finst sim sequence (it has a truth.json);
/// none for other truth (real recordings have no hand label).
std::optional<std::uint32_t> sim_hand_label(const std::filesystem::path& truth_dir);

/// PMOTA (eq 11) of every frame of `result_dir` against `truth_dir`: same
/// number of frames, same number of points per frame, both with a label
/// field; otherwise io::Error naming the file.
eval::PmotaSummary score_folders(const std::filesystem::path& truth_dir, const std::filesystem::path& result_dir,
                                 const eval::PmotaOptions& options);

/// The same for several result folders in one pass over the truth (each
/// truth frame read once); `progress(done, total)` after every frame.
std::vector<eval::PmotaSummary> score_folders(const std::filesystem::path& truth_dir,
                                              const std::vector<std::filesystem::path>& result_dirs,
                                              const eval::PmotaOptions& options,
                                              const std::function<void(int, int)>& progress = {});

}  // namespace finst::cli
