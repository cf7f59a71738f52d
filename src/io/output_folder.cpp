// finst — output folders that never touch the input.
// SPDX-License-Identifier: BSD-3-Clause
#include "finst/io/output_folder.hpp"

#include <fstream>

namespace finst::io {
namespace fs = std::filesystem;

namespace {
// True when `inner` is `outer` or lies inside it (both already canonical).
bool is_within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

// The canonical form of the output `out`; throws Error when it is one of the
// inputs or lies inside one, worded by `refusal(out is that input, input)`.
template <typename Refusal>
fs::path outside_inputs(const fs::path& out, const std::vector<fs::path>& inputs, const char* what, Refusal&& refusal) {
  std::error_code ec;
  const fs::path target = fs::weakly_canonical(fs::absolute(out), ec);
  if (ec) throw Error(out.string() + ": cannot resolve the output " + what + ": " + ec.message());
  for (const auto& in : inputs) {
    const fs::path source = fs::weakly_canonical(fs::absolute(in), ec);
    if (!ec && is_within(target, source)) throw Error(out.string() + ": " + refusal(target == source, in.string()));
  }
  return target;
}
}  // namespace

void prepare_output_folder(const fs::path& out, const std::vector<fs::path>& inputs) {
  const fs::path target = outside_inputs(out, inputs, "folder", [](bool same, const std::string& in) {
    return std::string("the output folder is ") + (same ? "the" : "inside the") + " input folder " + in +
           "; finst never writes into its input, choose another --output";
  });
  std::error_code ec;
  if (fs::exists(target, ec)) {
    if (!fs::is_directory(target, ec)) throw Error(out.string() + ": exists and is not a folder");
    const bool empty = fs::directory_iterator(target, ec) == fs::directory_iterator();
    if (!empty && !fs::exists(target / output_marker, ec))
      throw Error(out.string() + ": the folder is not empty and was not made by finst; choose an empty or new "
                  "folder so that nothing in it is overwritten");
  } else if (!fs::create_directories(target, ec) || ec) {
    throw Error(out.string() + ": cannot create the output folder: " + ec.message());
  }
  std::ofstream marker(target / output_marker);
  marker << "This folder was written by finst; finst may replace its outputs here.\n";
  if (!marker) throw Error(out.string() + ": cannot write into the output folder");
}

void check_output_file(const fs::path& file, const std::vector<fs::path>& inputs) {
  const fs::path target = outside_inputs(file, inputs, "file", [](bool same, const std::string& in) {
    return std::string(same ? "is the input " : "lies in the input folder ") + in +
           "; finst never writes into its input, write it elsewhere";
  });
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw Error(file.string() + ": is a folder, not a file to write");
}

}  // namespace finst::io
