// finst — a strict, bounds-checked PCD parser (private to src/io).
// SPDX-License-Identifier: BSD-3-Clause
//
// PCL's own reader trusts its input: a forged header or corrupt compressed
// data can make it read out of bounds. finst parses PCD itself, validating
// every count against the file before it allocates or copies, and reports the
// first inconsistency as an Error naming the file.
#pragma once

#include "finst/uninitialized.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace finst::io::detail {

using finst::detail::UninitializedVector;

struct PcdField {
  std::string name;
  char type = 'F';  ///< 'F' float, 'I' signed, 'U' unsigned
  std::uint32_t size = 4;
  std::uint32_t count = 1;
  std::uint32_t offset = 0;  ///< in the point, in bytes
  std::uint64_t block = 0;   ///< field-major data: where this field's values begin
  std::uint32_t bytes() const { return size * count; }
};

/// A PCD file's content: the fields and the points, either as an array of
/// structures (`point_step` bytes per point, fields at their offsets: ascii,
/// binary) or field-major as binary_compressed stores them (each field's
/// values for all points in turn, from `block`). `values(f)` and `stride(f)`
/// reach value i of field f in either layout.
struct PcdBlob {
  std::vector<PcdField> fields;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t point_step = 0;
  std::string encoding;  ///< ascii, binary, binary_compressed
  bool field_major = false;
  UninitializedVector<std::uint8_t> data;  ///< every byte written (read, or unpacked) before it is read

  const PcdField* field(const std::string& name) const {
    for (const auto& f : fields)
      if (f.name == name) return &f;
    return nullptr;
  }
  std::uint64_t points() const { return std::uint64_t{width} * height; }
  /// Field f's first value; null when there are no points.
  const std::uint8_t* values(const PcdField& f) const {
    return data.empty() ? nullptr : data.data() + (field_major ? f.block : f.offset);
  }
  std::size_t stride(const PcdField& f) const { return field_major ? f.bytes() : point_step; }
};

/// Parses the header only (`data` stays empty).
PcdBlob parse_pcd_header(const std::filesystem::path& path);

/// Parses the whole file into `blob`, reusing the storage of `blob.data` and
/// of `packed` (the compressed bytes) from the file read before.
void parse_pcd(const std::filesystem::path& path, PcdBlob& blob, UninitializedVector<std::uint8_t>& packed);

/// Reads the value at `value` (element `k` of field `f`) as a double.
double read_value(const std::uint8_t* value, const PcdField& f, std::uint32_t k = 0);

/// LZF decompression (the codec of binary_compressed), bounds-checked.
/// Returns false on corrupt input or when the output would not be exactly
/// `out.size()` bytes.
bool lzf_decompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out, std::size_t out_size);

}  // namespace finst::io::detail
