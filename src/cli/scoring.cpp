// finst — scoring a result folder against a truth folder.
// SPDX-License-Identifier: BSD-3-Clause
#include "scoring.hpp"

#include "finst/io/pcd_sequence.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <string>
#include <vector>

namespace finst::cli {
namespace fs = std::filesystem;

namespace {

std::vector<std::uint32_t> labels_of(const fs::path& file, const char* what) {
  auto frame = io::read_frame<pcl::PointXYZ>(file);
  if (!frame.has_truth) throw io::Error(file.string() + ": has no 'label' field, so it cannot serve as " + what);
  return std::move(frame.truth);
}

}  // namespace

std::uint32_t hand_label_of(const fs::path& truth_dir) {
  const fs::path file = truth_dir / "truth.json";
  std::ifstream in(file);
  if (!in) throw io::Error(file.string() + ": --ignore-hand needs the truth.json that finst sim writes");
  try {
    return nlohmann::json::parse(in).at("hand_label").get<std::uint32_t>();
  } catch (const nlohmann::json::exception& e) {
    throw io::Error(file.string() + ": no usable 'hand_label': " + e.what());
  }
}

std::vector<eval::PmotaSummary> score_folders(const fs::path& truth_dir, const std::vector<fs::path>& result_dirs,
                                              const eval::PmotaOptions& options,
                                              const std::function<void(int, int)>& progress) {
  const io::PcdSequence truth(truth_dir);
  std::vector<io::PcdSequence> results;
  for (const auto& dir : result_dirs) {
    results.emplace_back(dir);
    if (results.back().size() != truth.size())
      throw io::Error(dir.string() + ": " + std::to_string(results.back().size()) + " frames, but the truth " +
                      truth_dir.string() + " has " + std::to_string(truth.size()));
  }
  std::vector<eval::PmotaAccumulator> acc(results.size(), eval::PmotaAccumulator(options));
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto g = labels_of(truth.path(i), "truth");
    for (std::size_t r = 0; r < results.size(); ++r) {
      const auto h = labels_of(results[r].path(i), "a result");
      if (g.size() != h.size())
        throw io::Error(results[r].path(i).string() + ": " + std::to_string(h.size()) + " points, but its truth " +
                        truth.path(i).string() + " has " + std::to_string(g.size()));
      acc[r].add_frame(g, h);
    }
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(truth.size()));
  }
  std::vector<eval::PmotaSummary> out;
  for (const auto& a : acc) out.push_back(a.summary());
  return out;
}

eval::PmotaSummary score_folders(const fs::path& truth_dir, const fs::path& result_dir,
                                 const eval::PmotaOptions& options) {
  return score_folders(truth_dir, std::vector<fs::path>{result_dir}, options).front();
}

}  // namespace finst::cli
