#pragma once
// Shared pieces of the point file readers and writers (point_io*.cpp): the file
// buffer, text tokenizing and number parsing, binary scalar loading, and the
// PointBuilder that validates and collects points.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "vantage/engine/error.hpp"
#include "vantage/storage/point_io.hpp"

namespace vantage::point_io {

// ---- errors -------------------------------------------------------------------------

/// BadInput naming the file, and the 1-based text line when line > 0.
[[noreturn]] void fail(const std::string& path, const std::string& what, std::int64_t line = 0);

// ---- whole-file buffer ----------------------------------------------------------------

/// The bytes of a file, followed by one NUL that is not counted in size.
struct FileBuffer {
  std::string path;
  std::unique_ptr<char[]> bytes;
  std::size_t size = 0;
  const char* begin() const { return bytes.get(); }
  const char* end() const { return bytes.get() + size; }
};

/// Reads the whole file; BadInput "cannot open/read: <strerror>" or "empty file".
FileBuffer load_file(const std::string& path);

// ---- text ------------------------------------------------------------------------------

inline bool is_space(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }

/// Splits [p, end) at '\n'; returns false at the end. The line excludes the '\n'.
bool next_line(const char*& p, const char* end, std::string_view& line);

/// Splits one line into whitespace-separated words.
class Words {
 public:
  explicit Words(std::string_view line) : p_(line.data()), end_(line.data() + line.size()) {}
  bool next(std::string_view& word) {
    while (p_ < end_ && is_space(*p_)) ++p_;
    if (p_ == end_) return false;
    const char* begin = p_;
    while (p_ < end_ && !is_space(*p_)) ++p_;
    word = {begin, static_cast<std::size_t>(p_ - begin)};
    return true;
  }
  /// What is left of the line, leading spaces removed.
  std::string_view rest() {
    while (p_ < end_ && is_space(*p_)) ++p_;
    return {p_, static_cast<std::size_t>(end_ - p_)};
  }

 private:
  const char* p_;
  const char* end_;
};

/// The whole token must be a number (a leading '+' is allowed; "nan"/"inf" parse).
bool parse_float(std::string_view token, float& out);
bool parse_double(std::string_view token, double& out);
/// A non-negative decimal integer.
bool parse_size(std::string_view token, std::size_t& out);

/// "'tok'" shortened to a readable length, for messages.
std::string quote(std::string_view token);

// ---- binary scalars ---------------------------------------------------------------

enum class Scalar : std::uint8_t { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64 };

std::size_t scalar_size(Scalar type);
bool scalar_is_float(Scalar type);
/// Loads one value of `type` at p (unaligned), byte-swapped when `swap`, as float.
using LoadFn = float (*)(const char* p);
LoadFn scalar_loader(Scalar type, bool swap);
/// Loads an integer value (for PLY list counts); negative values come back as -1.
std::int64_t load_count(const char* p, Scalar type, bool swap);

// ---- collecting points --------------------------------------------------------------

/// Slots of the values a reader hands to PointBuilder::add, in this order.
enum Slot { sx, sy, sz, sintensity, snx, sny, snz, slot_count };

/// Validates and collects points. A point is invalid when any value read for it (xyz,
/// and intensity or normals when the file has them) is NaN or infinite: invalid
/// points are a BadInput unless drop_invalid, which drops and counts them.
class PointBuilder {
 public:
  PointBuilder(const std::string& path, bool intensity, bool normals, bool drop_invalid);
  /// Reserves for `expected` points, at most `cap` (so a lying header cannot make us
  /// allocate more than the file can hold).
  void reserve(std::size_t expected, std::size_t cap);
  /// Adds the point with index `index` (0-based in the file); `line` > 0 for text.
  void add(const float* v, std::size_t index, std::int64_t line) {
    if (!finite(v[sx]) || !finite(v[sy]) || !finite(v[sz]) ||
        (intensity_ && !finite(v[sintensity])) ||
        (normals_ && (!finite(v[snx]) || !finite(v[sny]) || !finite(v[snz])))) {
      invalid(v, index, line);
      return;
    }
    c_.x.push_back(v[sx]);
    c_.y.push_back(v[sy]);
    c_.z.push_back(v[sz]);
    if (intensity_) c_.intensity.push_back(v[sintensity]);
    if (normals_) {
      c_.nx.push_back(v[snx]);
      c_.ny.push_back(v[sny]);
      c_.nz.push_back(v[snz]);
    }
  }
  /// The result; BadInput "contains no points" when nothing was kept.
  PointReadResult finish();

 private:
  static bool finite(float f) { return std::isfinite(f); }
  void invalid(const float* v, std::size_t index, std::int64_t line);

  const std::string& path_;
  bool intensity_, normals_, drop_;
  std::size_t dropped_ = 0;
  PointCloud c_;
};

/// One value per point in a binary block: the value of point i is at base + i * step.
struct Column {
  const char* base = nullptr;
  std::size_t step = 0;
  LoadFn load = nullptr;
};

/// Adds `count` points whose values are in `cols` (indexed by Slot; absent optional
/// fields have load == nullptr).
void add_columns(const Column* cols, std::size_t count, PointBuilder& out);

/// Decompresses an LZF block (liblzf's format, which PCD binary_compressed uses) that
/// must fill exactly out_size bytes; BadInput naming `path` when it is corrupt.
void lzf_decompress(const std::string& path, const unsigned char* in, std::size_t in_size,
                    unsigned char* out, std::size_t out_size);

// ---- formats -----------------------------------------------------------------------

PointReadResult read_ply(const FileBuffer& file, const PointReadOptions& options);
PointReadResult read_pcd(const FileBuffer& file, const PointReadOptions& options);
PointReadResult read_xyz(const FileBuffer& file, const PointReadOptions& options);

std::string ply_header(std::size_t points, bool intensity, bool normals, bool binary);
std::string pcd_header(std::size_t points, bool intensity, bool normals, bool binary);

}  // namespace vantage::point_io
