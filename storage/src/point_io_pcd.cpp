// PCD reading (PCL's format, pointclouds.org "The PCD file format": VERSION .5 to .7,
// DATA ascii, binary, binary_compressed) and the PCD header for writing.
#include <algorithm>
#include <bit>
#include <cstring>
#include <optional>
#include <vector>

#include "point_io_internal.hpp"

namespace vantage::point_io {
namespace {

enum class PcdData { ascii, binary, compressed };

struct PcdField {
  std::string name;
  Scalar type = Scalar::f32;
  std::size_t count = 1;
  std::size_t offset = 0;  ///< bytes before this field in one binary record
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t points = 0;
  std::size_t stride = 0;  ///< bytes of one binary record
  PcdData data = PcdData::ascii;
  const char* body = nullptr;  ///< first byte after the DATA line
  std::int64_t lines = 0;      ///< lines in the header
  int field_of[slot_count];    ///< index into fields of each Slot; -1 when absent
};

bool pcd_scalar(char type, std::size_t size, Scalar& out) {
  static constexpr Scalar kInts[] = {Scalar::i8, Scalar::i16, Scalar::i32, Scalar::i64};
  static constexpr Scalar kUints[] = {Scalar::u8, Scalar::u16, Scalar::u32, Scalar::u64};
  const int log = size == 1 ? 0 : size == 2 ? 1 : size == 4 ? 2 : size == 8 ? 3 : -1;
  if (log < 0) return false;
  switch (type) {
    case 'F':
      out = size == 4 ? Scalar::f32 : Scalar::f64;
      return size == 4 || size == 8;
    case 'I':
      out = kInts[log];
      return true;
    case 'U':
      out = kUints[log];
      return true;
  }
  return false;
}

// Reads the words after a header keyword; BadInput when there are none.
std::vector<std::string_view> values(Words& w, const std::string& path, std::string_view key,
                                     std::int64_t line) {
  std::vector<std::string_view> out;
  std::string_view word;
  while (w.next(word)) out.push_back(word);
  if (out.empty()) fail(path, std::string(key) + " has no values", line);
  return out;
}

std::size_t one_size(Words& w, const std::string& path, std::string_view key, std::int64_t line) {
  const auto v = values(w, path, key, line);
  std::size_t n = 0;
  if (v.size() != 1 || !parse_size(v[0], n))
    fail(path, "bad " + std::string(key) + " (expected one count)", line);
  return n;
}

void finish_header(const std::string& path, PcdHeader& h, const std::vector<std::size_t>& sizes,
                   const std::vector<char>& types, const std::vector<std::size_t>& counts,
                   std::int64_t line) {
  if (h.fields.empty()) fail(path, "missing FIELDS line", line);
  auto same_count = [&](const char* key, std::size_t got) {
    if (got == h.fields.size()) return;
    fail(path,
         std::string(key) + " has " + std::to_string(got) + " values for " +
             std::to_string(h.fields.size()) + " fields",
         line);
  };
  same_count("SIZE", sizes.size());
  same_count("TYPE", types.size());
  if (!counts.empty()) same_count("COUNT", counts.size());
  static constexpr std::pair<std::string_view, Slot> kNames[] = {
      {"x", sx},         {"y", sy},         {"z", sz},        {"intensity", sintensity},
      {"normal_x", snx}, {"normal_y", sny}, {"normal_z", snz}};
  std::fill(std::begin(h.field_of), std::end(h.field_of), -1);
  for (std::size_t k = 0; k < h.fields.size(); ++k) {
    PcdField& f = h.fields[k];
    if (!pcd_scalar(types[k], sizes[k], f.type)) {
      fail(path,
           "field '" + f.name + "' has an unsupported TYPE " + types[k] + " with SIZE " +
               std::to_string(sizes[k]),
           line);
    }
    if (!counts.empty()) f.count = counts[k];
    if (f.count == 0) fail(path, "field '" + f.name + "' has COUNT 0", line);
    f.offset = h.stride;
    if (f.count > (SIZE_MAX - h.stride) / sizes[k]) {
      fail(path, "field '" + f.name + "' has too large a COUNT", line);
    }
    h.stride += sizes[k] * f.count;
    for (const auto& [name, slot] : kNames) {
      if (f.name != name) continue;
      if (h.field_of[slot] >= 0) fail(path, "duplicate field '" + f.name + "'", line);
      if (f.count != 1) {
        fail(path, "field '" + f.name + "' has COUNT " + std::to_string(f.count) + ", expected 1",
             line);
      }
      h.field_of[slot] = static_cast<int>(k);
    }
  }
  for (const Slot s : {sx, sy, sz}) {
    if (h.field_of[s] < 0) fail(path, std::string("no '") + "xyz"[s] + "' field in FIELDS", line);
  }
  const int normals = (h.field_of[snx] >= 0) + (h.field_of[sny] >= 0) + (h.field_of[snz] >= 0);
  if (normals != 0 && normals != 3)
    fail(path, "only some of the fields normal_x normal_y normal_z", line);
}

PcdHeader parse_header(const FileBuffer& f) {
  const std::string& path = f.path;
  PcdHeader h;
  std::vector<std::size_t> sizes, counts;
  std::vector<char> types;
  std::optional<std::size_t> width, height, points;
  std::int64_t points_line = 0;
  const char* p = f.begin();
  std::string_view line, key;
  std::int64_t n = 0;
  while (next_line(p, f.end(), line)) {
    ++n;
    Words w(line);
    if (!w.next(key) || key[0] == '#') continue;
    if (key == "VERSION") {
      const auto v = values(w, path, key, n);
      static constexpr std::string_view kVersions[] = {".5", "0.5", ".6", "0.6", ".7", "0.7"};
      if (v.size() != 1 ||
          std::find(std::begin(kVersions), std::end(kVersions), v[0]) == std::end(kVersions)) {
        fail(path, "unsupported PCD version " + quote(line), n);
      }
    } else if (key == "FIELDS" || key == "COLUMNS") {
      for (const auto name : values(w, path, key, n)) h.fields.push_back({std::string(name)});
    } else if (key == "SIZE" || key == "COUNT") {
      auto& out = key == "SIZE" ? sizes : counts;
      for (const auto v : values(w, path, key, n)) {
        std::size_t s = 0;
        if (!parse_size(v, s)) fail(path, "bad " + std::string(key) + " value " + quote(v), n);
        out.push_back(s);
      }
    } else if (key == "TYPE") {
      for (const auto v : values(w, path, key, n)) {
        if (v.size() != 1) fail(path, "bad TYPE value " + quote(v) + " (expected F, I or U)", n);
        types.push_back(v[0]);
      }
    } else if (key == "WIDTH") {
      width = one_size(w, path, key, n);
    } else if (key == "HEIGHT") {
      height = one_size(w, path, key, n);
    } else if (key == "POINTS") {
      points = one_size(w, path, key, n);
      points_line = n;
    } else if (key == "VIEWPOINT") {  // parsed for validity; points are returned as stored
      const auto v = values(w, path, key, n);
      double d = 0;
      bool ok = v.size() == 7;
      for (const auto s : v) ok = ok && parse_double(s, d);
      if (!ok) fail(path, "bad VIEWPOINT (expected 7 numbers: tx ty tz qw qx qy qz)", n);
    } else if (key == "DATA") {
      const auto v = values(w, path, key, n);
      if (v.size() == 1 && v[0] == "ascii") {
        h.data = PcdData::ascii;
      } else if (v.size() == 1 && v[0] == "binary") {
        h.data = PcdData::binary;
      } else if (v.size() == 1 && v[0] == "binary_compressed") {
        h.data = PcdData::compressed;
      } else {
        fail(path,
             "unknown DATA line " + quote(line) + " (expected ascii, binary or binary_compressed)",
             n);
      }
      finish_header(path, h, sizes, types, counts, n);
      const std::size_t rows = height.value_or(1);
      if (width && rows != 0 && *width > SIZE_MAX / rows) fail(path, "WIDTH * HEIGHT overflows", n);
      if (points && width && *points != *width * rows) {
        fail(path,
             "POINTS " + std::to_string(*points) +
                 " differs from WIDTH * HEIGHT = " + std::to_string(*width * rows),
             points_line);
      }
      if (!points && !width) fail(path, "missing POINTS (and WIDTH)", n);
      h.points = points ? *points : *width * rows;
      h.body = p;
      h.lines = n;
      return h;
    } else {
      fail(path, "unknown PCD header line " + quote(line), n);
    }
  }
  fail(path, "missing DATA line (the header never ends)");
}

std::uint32_t load_u32le(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap32(v);
  return v;
}

// PCL writes binary data in the machine's byte order, which is little endian in practice.
void read_binary(const FileBuffer& f, const PcdHeader& h, PointBuilder& out) {
  const bool swap = std::endian::native == std::endian::big;
  const char* data = h.body;
  std::size_t avail = static_cast<std::size_t>(f.end() - h.body);
  std::vector<char> inflated;
  if (h.data == PcdData::compressed) {
    if (avail < 8) fail(f.path, "binary_compressed data lacks its 8-byte size header");
    const std::size_t packed = load_u32le(data), unpacked = load_u32le(data + 4);
    if (h.points > UINT32_MAX / h.stride) fail(f.path, "too many points for binary_compressed");
    if (unpacked != h.points * h.stride) {
      fail(f.path, "binary_compressed data holds " + std::to_string(unpacked) +
                       " bytes, expected " + std::to_string(h.points * h.stride) + " for " +
                       std::to_string(h.points) + " points");
    }
    if (packed > avail - 8) {
      fail(f.path, "binary_compressed data truncated: " + std::to_string(packed) +
                       " bytes declared, " + std::to_string(avail - 8) + " present");
    }
    if (packed < avail - 8) {
      fail(f.path, std::to_string(avail - 8 - packed) +
                       " bytes of unexpected data after the compressed block");
    }
    // An LZF reference of 3 bytes yields at most 264: a larger ratio is corrupt, and
    // refusing it early keeps a lying header from making us allocate gigabytes.
    if (unpacked / 88 > packed) {
      fail(f.path, "corrupt binary_compressed data: no LZF stream expands that much");
    }
    inflated.resize(unpacked);
    lzf_decompress(f.path, reinterpret_cast<const unsigned char*>(data + 8), packed,
                   reinterpret_cast<unsigned char*>(inflated.data()), unpacked);
  } else {
    if (h.points > avail / h.stride) {
      fail(f.path, "expected " + std::to_string(h.points) + " points, found " +
                       std::to_string(avail / h.stride));
    }
    if (avail != h.points * h.stride) {
      fail(f.path, std::to_string(avail - h.points * h.stride) +
                       " bytes of unexpected data after the last point");
    }
  }
  Column cols[slot_count];
  for (int s = 0; s < slot_count; ++s) {
    if (h.field_of[s] < 0) continue;
    const PcdField& field = h.fields[h.field_of[s]];
    // binary is one record per point; binary_compressed stores each field's values
    // for all points together (structure of arrays).
    cols[s] = h.data == PcdData::compressed ? Column{inflated.data() + h.points * field.offset,
                                                     scalar_size(field.type), nullptr}
                                            : Column{data + field.offset, h.stride, nullptr};
    cols[s].load = scalar_loader(field.type, swap);
  }
  out.reserve(h.points, h.points);
  add_columns(cols, h.points, out);
}

void read_ascii(const FileBuffer& f, const PcdHeader& h, PointBuilder& out) {
  // Each value takes at least one byte of the file, so the vectors below stay small.
  std::size_t per_line = 0;
  for (const PcdField& field : h.fields) per_line += field.count;  // <= stride: no overflow
  if (per_line > static_cast<std::size_t>(f.end() - h.body)) {
    fail(f.path, "FIELDS and COUNT give " + std::to_string(per_line) +
                     " values per point, more than the data holds");
  }
  // What each value on a line is: the Slot it fills (-1: skipped) and if it is float32.
  std::vector<int> slot_of;
  std::vector<bool> is_f32;
  for (std::size_t k = 0; k < h.fields.size(); ++k) {
    int slot = -1;
    for (int s = 0; s < slot_count; ++s) {
      if (h.field_of[s] == static_cast<int>(k)) slot = s;
    }
    for (std::size_t c = 0; c < h.fields[k].count; ++c) {
      slot_of.push_back(slot);
      is_f32.push_back(h.fields[k].type == Scalar::f32);
    }
  }
  out.reserve(h.points, static_cast<std::size_t>(f.end() - h.body) / (2 * per_line) + 1);
  const char* p = h.body;
  std::string_view line, tok;
  std::int64_t n = h.lines;
  std::size_t point = 0;
  float v[slot_count] = {};
  double d = 0;
  while (next_line(p, f.end(), line)) {
    ++n;
    Words w(line);
    if (!w.next(tok)) continue;  // blank line
    if (point == h.points) fail(f.path, "unexpected data after the last point: " + quote(tok), n);
    for (std::size_t k = 0; k < per_line; ++k) {
      if (k > 0 && !w.next(tok)) {
        fail(f.path,
             "line has " + std::to_string(k) + " values, expected " + std::to_string(per_line), n);
      }
      const int s = slot_of[k];
      const bool ok = (s >= 0 && is_f32[k]) ? parse_float(tok, v[s]) : parse_double(tok, d);
      if (!ok) {
        fail(f.path, quote(tok) + " is not a number (point " + std::to_string(point) + ")", n);
      }
      if (s >= 0 && !is_f32[k]) v[s] = static_cast<float>(d);
    }
    if (w.next(tok)) fail(f.path, "line has more than " + std::to_string(per_line) + " values", n);
    out.add(v, point++, n);
  }
  if (point < h.points) {
    fail(f.path, "expected " + std::to_string(h.points) + " points, found " + std::to_string(point),
         n);
  }
}

}  // namespace

PointReadResult read_pcd(const FileBuffer& file, const PointReadOptions& options) {
  const PcdHeader h = parse_header(file);
  if (h.points == 0) fail(file.path, "contains no points");
  PointBuilder out(file.path, h.field_of[sintensity] >= 0, h.field_of[snx] >= 0,
                   options.drop_invalid);
  if (h.data == PcdData::ascii) {
    read_ascii(file, h, out);
  } else {
    read_binary(file, h, out);
  }
  return out.finish();
}

std::string pcd_header(std::size_t points, bool intensity, bool normals, bool binary) {
  std::string fields = "x y z", size = "4 4 4", type = "F F F", count = "1 1 1";
  const int extra = (intensity ? 1 : 0) + (normals ? 3 : 0);
  if (intensity) fields += " intensity";
  if (normals) fields += " normal_x normal_y normal_z";
  for (int k = 0; k < extra; ++k) {
    size += " 4";
    type += " F";
    count += " 1";
  }
  const std::string n = std::to_string(points);
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         size + "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + n +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA " +
         (binary ? "binary" : "ascii") + "\n";
}

}  // namespace vantage::point_io
