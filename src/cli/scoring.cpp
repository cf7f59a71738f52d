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

eval::PmotaSummary score_folders(const fs::path& truth_dir, const fs::path& result_dir,
                                 const eval::PmotaOptions& options) {
  const io::PcdSequence truth(truth_dir), result(result_dir);
  if (truth.size() != result.size())
    throw io::Error(result_dir.string() + ": " + std::to_string(result.size()) + " frames, but the truth " +
                    truth_dir.string() + " has " + std::to_string(truth.size()));
  eval::PmotaAccumulator acc(options);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto g = labels_of(truth.path(i), "truth");
    const auto h = labels_of(result.path(i), "a result");
    if (g.size() != h.size())
      throw io::Error(result.path(i).string() + ": " + std::to_string(h.size()) + " points, but its truth " +
                      truth.path(i).string() + " has " + std::to_string(g.size()));
    acc.add_frame(g, h);
  }
  return acc.summary();
}

}  // namespace finst::cli
