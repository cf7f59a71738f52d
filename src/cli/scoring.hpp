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

/// The same for several result folders and several readings (option sets)
/// in one pass, every frame read once: [reading][result]; `progress(done,
/// total)` after every frame.
std::vector<std::vector<eval::PmotaSummary>> score_folders(const std::filesystem::path& truth_dir,
                                                           const std::vector<std::filesystem::path>& result_dirs,
                                                           const std::vector<eval::PmotaOptions>& readings,
                                                           const std::function<void(int, int)>& progress = {});

/// The other reading of `options` for a truth whose hand is label `hand`:
/// the hand scored where `hand_ignored` (its label taken out of the ignored
/// ones), not scored otherwise.
eval::PmotaOptions other_reading(const eval::PmotaOptions& options, std::uint32_t hand, bool hand_ignored);

}  // namespace finst::cli
