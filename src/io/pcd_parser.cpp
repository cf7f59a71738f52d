// finst — a strict, bounds-checked PCD parser.
// SPDX-License-Identifier: BSD-3-Clause
#include "pcd_parser.hpp"

#include "finst/io/error.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace finst::io::detail {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 20;
// LZF emits at most 264 output bytes per 2 input bytes of a back reference.
constexpr std::uint64_t kMaxLzfRatio = 132;

[[noreturn]] void fail(const fs::path& path, const std::string& what) { throw Error(path.string() + ": " + what); }

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::uint64_t parse_count(const fs::path& path, const std::string& key, const std::string& s) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
    fail(path, "header " + key + " '" + s + "' is not a non-negative integer");
  errno = 0;
  const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
  if (errno == ERANGE || v > std::numeric_limits<std::uint32_t>::max())
    fail(path, "header " + key + " '" + s + "' is too large");
  return v;
}

struct Header {
  PcdBlob blob;
  std::size_t data_offset = 0;  // bytes from the start of the file
};

Header read_header(const fs::path& path, std::ifstream& in) {
  Header h;
  std::vector<std::string> names, sizes, types, counts;
  bool have_width = false, have_height = false, have_points = false, have_fields = false;
  std::uint64_t width = 0, height = 0, points = 0;
  std::string line;
  std::size_t consumed = 0;
  while (true) {
    if (!std::getline(in, line)) fail(path, "the header ends before its DATA line: not a PCD file, or truncated");
    consumed += line.size() + 1;
    if (consumed > kMaxHeaderBytes) fail(path, "no DATA line in the first 1 MiB: not a PCD file");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto words = split(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string& key = words[0];
    const std::vector<std::string> rest(words.begin() + 1, words.end());
    if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names = rest;
      have_fields = true;
    } else if (key == "SIZE") {
      sizes = rest;
    } else if (key == "TYPE") {
      types = rest;
    } else if (key == "COUNT") {
      counts = rest;
    } else if (key == "WIDTH" && rest.size() == 1) {
      width = parse_count(path, key, rest[0]);
      have_width = true;
    } else if (key == "HEIGHT" && rest.size() == 1) {
      height = parse_count(path, key, rest[0]);
      have_height = true;
    } else if (key == "POINTS" && rest.size() == 1) {
      points = parse_count(path, key, rest[0]);
      have_points = true;
    } else if (key == "DATA" && rest.size() == 1) {
      h.blob.encoding = rest[0];
      break;
    } else {
      fail(path, "unexpected header line '" + line.substr(0, 60) + "': not a PCD file");
    }
  }
  h.data_offset = consumed;
  if (h.blob.encoding != "ascii" && h.blob.encoding != "binary" && h.blob.encoding != "binary_compressed")
    fail(path, "unknown DATA encoding '" + h.blob.encoding + "' (ascii, binary or binary_compressed)");
  if (!have_fields || names.empty()) fail(path, "the header has no FIELDS");
  if (sizes.size() != names.size()) fail(path, "the header's SIZE does not list one size per field");
  if (types.size() != names.size()) fail(path, "the header's TYPE does not list one type per field");
  if (!counts.empty() && counts.size() != names.size())
    fail(path, "the header's COUNT does not list one count per field");
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    PcdField f;
    f.name = names[i];
    if (types[i].size() != 1 || std::string("FIU").find(types[i][0]) == std::string::npos)
      fail(path, "field '" + f.name + "' has TYPE '" + types[i] + "' (F, I or U)");
    f.type = types[i][0];
    const std::uint64_t size = parse_count(path, "SIZE", sizes[i]);
    if (size != 1 && size != 2 && size != 4 && size != 8) fail(path, "field '" + f.name + "' has SIZE " + sizes[i]);
    if (f.type == 'F' && size != 4 && size != 8) fail(path, "float field '" + f.name + "' must have SIZE 4 or 8");
    f.size = static_cast<std::uint32_t>(size);
    const std::uint64_t count = counts.empty() ? 1 : parse_count(path, "COUNT", counts[i]);
    if (count == 0 || count > 4096) fail(path, "field '" + f.name + "' has COUNT " + std::to_string(count));
    f.count = static_cast<std::uint32_t>(count);
    f.offset = static_cast<std::uint32_t>(offset);
    offset += size * count;
    h.blob.fields.push_back(f);
  }
  if (offset > (1u << 20)) fail(path, "points of more than 1 MiB each");
  h.blob.point_step = static_cast<std::uint32_t>(offset);
  if (!have_width) {
    if (!have_points) fail(path, "the header gives neither WIDTH nor POINTS");
    width = points, height = 1;
  }
  if (!have_height) height = 1;  // older PCD versions: unorganized
  if (have_points && width * height != points)
    fail(path, "the header's WIDTH x HEIGHT (" + std::to_string(width) + " x " + std::to_string(height) +
                   ") differs from POINTS (" + std::to_string(points) + ")");
  if (width * height > std::numeric_limits<std::uint32_t>::max()) fail(path, "too many points");
  h.blob.width = static_cast<std::uint32_t>(width);
  h.blob.height = static_cast<std::uint32_t>(height);
  return h;
}

bool parse_ascii_value(const char*& p, const PcdField& f, std::uint8_t* out) {
  while (*p == ' ' || *p == '\t') ++p;
  if (*p == '\0') return false;
  char* end = nullptr;
  if (f.type == 'F') {
    errno = 0;
    const double v = std::strtod(p, &end);
    if (end == p) return false;
    if (f.size == 4) {
      const float x = static_cast<float>(v);
      std::memcpy(out, &x, 4);
    } else {
      std::memcpy(out, &v, 8);
    }
  } else if (f.type == 'U') {
    if (*p == '-') return false;
    const unsigned long long v = std::strtoull(p, &end, 10);
    if (end == p) return false;
    const std::uint64_t x = v;
    std::memcpy(out, &x, f.size);  // little-endian: the low bytes
  } else {
    const long long v = std::strtoll(p, &end, 10);
    if (end == p) return false;
    const std::int64_t x = v;
    std::memcpy(out, &x, f.size);
  }
  p = end;
  return true;
}

void read_ascii(const fs::path& path, std::ifstream& in, PcdBlob& blob) {
  const std::uint64_t n = blob.points();
  blob.data.assign(n * blob.point_step, 0);
  std::string line;
  std::uint64_t i = 0;
  while (i < n && std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const char* p = line.c_str();
    std::uint8_t* point = blob.data.data() + i * blob.point_step;
    for (const auto& f : blob.fields)
      for (std::uint32_t k = 0; k < f.count; ++k)
        if (!parse_ascii_value(p, f, point + f.offset + k * f.size))
          fail(path, "ASCII point " + std::to_string(i) + " has too few or malformed values");
    ++i;
  }
  if (i < n) fail(path, "truncated: " + std::to_string(i) + " of " + std::to_string(n) + " ASCII points");
}

}  // namespace

double read_value(const std::uint8_t* value, const PcdField& f, std::uint32_t k) {
  const std::uint8_t* p = value + k * f.size;
  if (f.type == 'F') {
    if (f.size == 4) {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    double v;
    std::memcpy(&v, p, 8);
    return v;
  }
  if (f.type == 'U') {
    std::uint64_t v = 0;
    std::memcpy(&v, p, f.size);
    return static_cast<double>(v);
  }
  std::int64_t v = 0;
  std::memcpy(&v, p, f.size);
  if (f.size < 8) {  // sign-extend
    const int shift = 64 - 8 * static_cast<int>(f.size);
    v = static_cast<std::int64_t>(static_cast<std::uint64_t>(v) << shift) >> shift;
  }
  return static_cast<double>(v);
}

namespace {

// Every command bounds-checked, from input `ip` and output offset `op` on.
bool lzf_checked(const std::uint8_t* ip, const std::uint8_t* const in_end, std::uint8_t* const base, std::size_t op,
                 const std::size_t out_size) {
  while (ip < in_end) {
    std::size_t ctrl = *ip++;
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (static_cast<std::size_t>(in_end - ip) < len || out_size - op < len) return false;
      // A fixed 32-byte copy where both ends have room (the bytes past len are written again next).
      if (static_cast<std::size_t>(in_end - ip) >= 32 && out_size - op >= 32)
        std::memcpy(base + op, ip, 32);
      else
        std::memcpy(base + op, ip, len);
      ip += len;
      op += len;
    } else {  // a back reference
      std::size_t len = ctrl >> 5;
      if (ip >= in_end) return false;
      if (len == 7) {
        len += *ip++;
        if (ip >= in_end) return false;
      }
      const std::size_t back = ((ctrl & 0x1f) << 8) + *ip++ + 1;
      len += 2;
      if (back > op || out_size - op < len) return false;
      // out[op + k] = out[op + k - back]: copied from the start of the period in
      // doubling steps, each a copy that does not overlap itself (one step when
      // back >= len); k stays a multiple of back between steps.
      std::uint8_t* const o = base + op;
      const std::uint8_t* const from = o - back;
      if (back >= 16 && out_size - op >= len + 16) {
        // 16 bytes at a time, inlined: each chunk's source is written already.
        for (std::size_t k = 0; k < len; k += 16) std::memcpy(o + k, from + k, 16);
        op += len;
        continue;
      }
      for (std::size_t k = 0; k < len;) {
        const std::size_t n = std::min(k + back, len - k);
        std::memcpy(o + k, from, n);
        k += n;
      }
      op += len;
    }
  }
  return op == out_size;
}

}  // namespace

bool lzf_decompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* const base, const std::size_t out_size) {
  const std::uint8_t* ip = in;
  const std::uint8_t* const in_end = in + in_size;
  std::uint8_t* op = base;
  // While this much room is left at both ends no command needs a bounds test:
  // one reads at most 33 input bytes (a literal's fixed 32-byte copy from the
  // byte after its control byte) and writes at most 264 + 15 output bytes (a
  // back reference's copy in whole 16-byte moves). The rest is checked.
  constexpr std::size_t kInRoom = 34, kOutRoom = 288;
  if (in_size >= kInRoom && out_size >= kOutRoom) {
    const std::uint8_t* const in_fast = in_end - kInRoom;
    const std::uint8_t* const out_fast = base + out_size - kOutRoom;
    while (ip <= in_fast && op <= out_fast) {
      const std::size_t ctrl = *ip;
      if (ctrl < 32) {  // a literal run of ctrl + 1 bytes; the bytes copied past it are written again next
        std::memcpy(op, ip + 1, 16);
        std::memcpy(op + 16, ip + 17, 16);
        op += ctrl + 1;
        ip += ctrl + 2;
        continue;
      }
      std::size_t len = ctrl >> 5;  // a back reference
      ++ip;
      if (len == 7) len += *ip++;
      const std::size_t back = ((ctrl & 0x1f) << 8) + *ip++ + 1;
      len += 2;
      if (back > static_cast<std::size_t>(op - base)) return false;
      // out[k] = out[k - back], in moves no longer than `back` so that each
      // reads bytes written already.
      const std::uint8_t* const from = op - back;
      if (back >= 16) {
        std::memcpy(op, from, 16);
        std::memcpy(op + 16, from + 16, 16);
        if (len > 32)
          for (std::size_t k = 32; k < len; k += 16) std::memcpy(op + k, from + k, 16);
      } else if (back >= 8) {
        std::memcpy(op, from, 8);
        std::memcpy(op + 8, from + 8, 8);
        if (len > 16)
          for (std::size_t k = 16; k < len; k += 8) std::memcpy(op + k, from + k, 8);
      } else if (back == 4) {  // one 4-byte value repeated (a float, a colour): most near references
        std::uint32_t v;
        std::memcpy(&v, from, 4);
        const std::uint64_t pattern = v | std::uint64_t{v} << 32;
        std::memcpy(op, &pattern, 8);
        std::memcpy(op + 8, &pattern, 8);
        if (len > 16)
          for (std::size_t k = 16; k < len; k += 8) std::memcpy(op + k, &pattern, 8);
      } else {
        // The period's smallest multiple of at least 8 bytes byte by byte,
        // then 8-byte moves from that far back.
        static constexpr std::uint8_t kPeriod8[8] = {0, 8, 8, 9, 8, 10, 12, 14};
        const std::size_t d = kPeriod8[back];
        for (std::size_t k = 0; k < d; ++k) op[k] = from[k];
        for (std::size_t k = d; k < len; k += 8) std::memcpy(op + k, op + k - d, 8);
      }
      op += len;
    }
  }
  return lzf_checked(ip, in_end, base, static_cast<std::size_t>(op - base), out_size);
}

PcdBlob parse_pcd_header(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  return read_header(path, in).blob;
}

void parse_pcd(const fs::path& path, PcdBlob& out, UninitializedVector<std::uint8_t>& packed) {
  std::error_code ec;
  const std::uint64_t file_size = fs::file_size(path, ec);
  if (ec) fail(path, "cannot read its size: " + ec.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  Header h = read_header(path, in);
  h.blob.data.swap(out.data);  // the storage of the frame read before
  out = std::move(h.blob);
  PcdBlob& blob = out;
  const std::uint64_t n = blob.points();
  const std::uint64_t bytes = n * blob.point_step;
  const std::uint64_t available = file_size > h.data_offset ? file_size - h.data_offset : 0;
  if (blob.encoding == "ascii") {
    // Every value takes at least a digit and a separator.
    std::uint64_t values = 0;
    for (const auto& f : blob.fields) values += f.count;
    if (n * values * 2 > available + 1)
      fail(path, "truncated: the header promises " + std::to_string(n) + " ASCII points");
    read_ascii(path, in, blob);
  } else if (blob.encoding == "binary") {
    if (available < bytes)
      fail(path, "truncated: " + std::to_string(available) + " bytes of point data where the header needs " +
                     std::to_string(bytes));
    blob.data.resize(bytes);
    in.read(reinterpret_cast<char*>(blob.data.data()), static_cast<std::streamsize>(bytes));
    if (!in && bytes > 0) fail(path, "could not read the point data");
  } else {
    std::uint32_t sizes[2] = {0, 0};
    if (n == 0 && available < 8) {
      blob.data.clear();
      return;
    }
    if (available < 8) fail(path, "truncated: no compressed-size words after the header");
    in.read(reinterpret_cast<char*>(sizes), 8);
    const std::uint64_t compressed = sizes[0], uncompressed = sizes[1];
    if (uncompressed != bytes)
      fail(path, "its compressed block unpacks to " + std::to_string(uncompressed) + " bytes where the header needs " +
                     std::to_string(bytes) + ": corrupt");
    if (compressed > available - 8)
      fail(path, "truncated: the compressed block needs " + std::to_string(compressed) + " bytes, " +
                     std::to_string(available - 8) + " remain");
    if (uncompressed > compressed * kMaxLzfRatio + 64) fail(path, "impossible compression ratio: corrupt");
    packed.resize(compressed);
    in.read(reinterpret_cast<char*>(packed.data()), static_cast<std::streamsize>(compressed));
    if (!in && compressed > 0) fail(path, "could not read the compressed point data");
    // binary_compressed stores each field for all points in turn: kept so,
    // the reader takes each value from its field's block.
    blob.data.resize(uncompressed);  // not filled: LZF writes every byte when it succeeds
    if (!lzf_decompress(packed.data(), packed.size(), blob.data.data(), blob.data.size())) fail(path, "corrupt compressed point data");
    blob.field_major = true;
    std::uint64_t at = 0;
    for (auto& f : blob.fields) {
      f.block = at;
      at += std::uint64_t{f.bytes()} * n;
    }
  }
}

}  // namespace finst::io::detail
