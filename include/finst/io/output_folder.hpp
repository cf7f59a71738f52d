// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "finst/io/error.hpp"

#include <filesystem>
#include <vector>

namespace finst::io {

/// Name of the marker file finst leaves in every folder it writes.
inline constexpr const char* output_marker = ".finst-output";

/// Makes `out` ready for a tool's output and guarantees that nothing the user
/// gave is overwritten. Throws Error when `out` is one of `inputs` or inside
/// one of them, when it exists and is not a folder, or when it holds files
/// but no finst marker (a folder finst did not make). Otherwise creates it
/// (with parents) and leaves the marker in it. A folder finst made before is
/// reused: its outputs are replaced.
void prepare_output_folder(const std::filesystem::path& out, const std::vector<std::filesystem::path>& inputs);

/// Checks a single output file a tool was told to write (as `finst eval
/// --json`): throws Error when it lies in one of the `inputs` folders (or
/// below one), is one of the `inputs`, or exists and is a folder. The file
/// itself, named by the user as an output, may be replaced.
void check_output_file(const std::filesystem::path& file, const std::vector<std::filesystem::path>& inputs);

}  // namespace finst::io
