// XYZ text reading: one point per line, `x y z` or `x y z intensity`.
#include <cstring>
#include <optional>

#include "point_io_internal.hpp"

namespace vantage::point_io {
namespace {

// Splits a line at spaces, tabs and commas into at most `max` values (more are only
// counted). A comma with no value before or after it is an empty value: returns -1.
int split(std::string_view line, std::string_view* out, int max) {
  const char* p = line.data();
  const char* const end = p + line.size();
  int n = 0;
  bool want_value = false;  // after a comma
  for (;;) {
    while (p < end && is_space(*p)) ++p;
    if (p == end) return want_value ? -1 : n;
    if (*p == ',') {
      if (n == 0 || want_value) return -1;
      want_value = true;
      ++p;
      continue;
    }
    const char* begin = p;
    while (p < end && !is_space(*p) && *p != ',') ++p;
    if (n < max) out[n] = {begin, static_cast<std::size_t>(p - begin)};
    ++n;
    want_value = false;
  }
}

}  // namespace

PointReadResult read_xyz(const FileBuffer& file, const PointReadOptions& options) {
  std::optional<PointBuilder> out;  // made at the first point, which tells the columns
  int columns = 0;
  std::int64_t first_line = 0, n = 0;
  std::size_t point = 0;
  std::string_view line, values[4];
  float v[slot_count] = {};
  const char* p = file.begin();
  while (next_line(p, file.end(), line)) {
    ++n;
    if (const void* hash = std::memchr(line.data(), '#', line.size())) {
      line = line.substr(0, static_cast<std::size_t>(static_cast<const char*>(hash) - line.data()));
    }
    const int count = split(line, values, 4);
    if (count == 0) continue;
    if (count < 0) fail(file.path, "empty value between commas", n);
    if (count != 3 && count != 4) {
      fail(file.path,
           "line has " + std::to_string(count) +
               " values, expected 3 (x y z) or 4 (x y z intensity)",
           n);
    }
    if (columns == 0) {
      columns = count;
      first_line = n;
      out.emplace(file.path, count == 4, false, options.drop_invalid);
      out->reserve(file.size / 24, file.size / 24);  // a typical line is 24-40 bytes
    } else if (count != columns) {
      fail(file.path,
           "line has " + std::to_string(count) + " values, but line " + std::to_string(first_line) +
               " has " + std::to_string(columns),
           n);
    }
    for (int k = 0; k < count; ++k) {
      if (!parse_float(values[k], v[k])) {
        fail(file.path, quote(values[k]) + " is not a number (point " + std::to_string(point) + ")",
             n);
      }
    }
    out->add(v, point++, n);
  }
  if (!out) fail(file.path, "contains no points");
  return out->finish();
}

}  // namespace vantage::point_io
