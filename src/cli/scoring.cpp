// finst — scoring a result folder against a truth folder.
// SPDX-License-Identifier: BSD-3-Clause
#include "scoring.hpp"

#include "finst/io/pcd_sequence.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <exception>
#include <fstream>
#include <future>
#include <string>
#include <thread>
#include <vector>

namespace finst::cli {
namespace fs = std::filesystem;

namespace {

void read_labels(io::PcdReader& reader, const fs::path& file, const char* what, std::vector<std::uint32_t>& out) {
  if (!reader.read_labels(file, out))
    throw io::Error(file.string() + ": has no 'label' field, so it cannot serve as " + what);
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

std::optional<std::uint32_t> sim_hand_label(const fs::path& truth_dir) {
  if (!fs::exists(truth_dir / "truth.json")) return std::nullopt;
  return hand_label_of(truth_dir);
}

eval::PmotaOptions other_reading(const eval::PmotaOptions& options, std::uint32_t hand, bool hand_ignored) {
  eval::PmotaOptions other = options;
  auto& ignored = other.ignore_labels;
  if (hand_ignored) {
    const auto at = std::find(ignored.begin(), ignored.end(), hand);
    if (at != ignored.end()) ignored.erase(at);
  } else {
    ignored.push_back(hand);
  }
  return other;
}

std::vector<std::vector<eval::PmotaSummary>> score_folders(const fs::path& truth_dir, const std::vector<fs::path>& result_dirs,
                                                           const std::vector<eval::PmotaOptions>& readings,
                                                           const std::function<void(int, int)>& progress) {
  const io::PcdSequence truth(truth_dir);
  std::vector<io::PcdSequence> results;
  for (const auto& dir : result_dirs) {
    results.emplace_back(dir);
    if (results.back().size() != truth.size())
      throw io::Error(dir.string() + ": " + std::to_string(results.back().size()) + " frames, but the truth " +
                      truth_dir.string() + " has " + std::to_string(truth.size()));
  }
  std::vector<std::vector<eval::PmotaAccumulator>> acc;  // [reading][result]
  for (const auto& options : readings) acc.emplace_back(results.size(), eval::PmotaAccumulator(options));
  // Reading is most of the time: the frames of a block are read on every
  // core, each thread with its own reader, then scored in order. An error is
  // the one of the earliest frame, as when reading one frame after another.
  const std::size_t threads = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8);
  const std::size_t block = 2 * threads;
  std::vector<io::PcdReader> readers(threads);
  // labels[k][0] the truth of the block's frame k, labels[k][1 + r] result r.
  std::vector<std::vector<std::vector<std::uint32_t>>> labels(block,
                                                              std::vector<std::vector<std::uint32_t>>(1 + results.size()));
  for (std::size_t first = 0; first < truth.size(); first += block) {
    const std::size_t count = std::min(block, truth.size() - first);
    std::vector<std::exception_ptr> errors(count);
    {
      std::vector<std::future<void>> jobs;
      for (std::size_t t = 0; t < std::min(threads, count); ++t)
        jobs.push_back(std::async(std::launch::async, [&, t] {
          for (std::size_t k = t; k < count; k += threads) {
            try {
              read_labels(readers[t], truth.path(first + k), "truth", labels[k][0]);
              for (std::size_t r = 0; r < results.size(); ++r)
                read_labels(readers[t], results[r].path(first + k), "a result", labels[k][1 + r]);
            } catch (...) {
              errors[k] = std::current_exception();
              return;
            }
          }
        }));
    }  // the futures wait for their threads here
    for (std::size_t k = 0; k < count; ++k) {
      if (errors[k]) std::rethrow_exception(errors[k]);
      const std::size_t i = first + k;
      const auto& g = labels[k][0];
      for (std::size_t r = 0; r < results.size(); ++r) {
        const auto& h = labels[k][1 + r];
        if (g.size() != h.size())
          throw io::Error(results[r].path(i).string() + ": " + std::to_string(h.size()) + " points, but its truth " +
                          truth.path(i).string() + " has " + std::to_string(g.size()));
        for (auto& reading : acc) reading[r].add_frame(g, h);
      }
      if (progress) progress(static_cast<int>(i + 1), static_cast<int>(truth.size()));
    }
  }
  std::vector<std::vector<eval::PmotaSummary>> out;
  for (const auto& reading : acc) {
    out.emplace_back();
    for (const auto& a : reading) out.back().push_back(a.summary());
  }
  return out;
}

eval::PmotaSummary score_folders(const fs::path& truth_dir, const fs::path& result_dir,
                                 const eval::PmotaOptions& options) {
  return score_folders(truth_dir, std::vector<fs::path>{result_dir}, std::vector<eval::PmotaOptions>{options}).front().front();
}

}  // namespace finst::cli
