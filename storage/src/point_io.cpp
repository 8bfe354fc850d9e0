// Format dispatch and the helpers every point file reader shares (point_io_internal.hpp).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "point_io_internal.hpp"

namespace vantage {
namespace point_io {

void fail(const std::string& path, const std::string& what, std::int64_t line) {
  ErrorLocation where{path};
  if (line > 0) where.line = line;
  throw bad_input(what, std::move(where));
}

namespace {

std::string errno_text() { return std::error_code(errno, std::generic_category()).message(); }

// Closes the descriptor however load_file leaves.
struct Fd {
  int fd;
  ~Fd() { ::close(fd); }
};

}  // namespace

FileBuffer load_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open: " + errno_text());
  Fd guard{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(path, "cannot read: " + errno_text());
  if (S_ISDIR(st.st_mode))
    fail(path, "cannot read: " + std::make_error_code(std::errc::is_a_directory).message());

  // Regular files are read in one allocation; pipes and the like grow the buffer.
  std::size_t capacity = S_ISREG(st.st_mode) ? static_cast<std::size_t>(st.st_size) + 1 : 1 << 20;
  FileBuffer file{path, std::make_unique_for_overwrite<char[]>(capacity), 0};
  for (;;) {
    if (file.size + 1 == capacity) {
      if (S_ISREG(st.st_mode)) break;  // the file's length when we opened it
      auto bigger = std::make_unique_for_overwrite<char[]>(capacity * 2);
      std::memcpy(bigger.get(), file.bytes.get(), file.size);
      file.bytes = std::move(bigger);
      capacity *= 2;
    }
    const ::ssize_t got = ::read(fd, file.bytes.get() + file.size, capacity - 1 - file.size);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) fail(path, "cannot read: " + errno_text());
    if (got == 0) break;
    file.size += static_cast<std::size_t>(got);
  }
  if (file.size == 0) fail(path, "empty file");
  file.bytes[file.size] = '\0';
  return file;
}

bool next_line(const char*& p, const char* end, std::string_view& line) {
  if (p >= end) return false;
  const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
  const char* stop = nl ? static_cast<const char*>(nl) : end;
  line = {p, static_cast<std::size_t>(stop - p)};
  p = nl ? stop + 1 : end;
  return true;
}

namespace {

// from_chars takes no leading '+'; PLY and PCD writers occasionally emit one.
template <class T>
bool parse_number(std::string_view token, T& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && *b == '-') return false;
  }
  if (b == e) return false;
  const auto [ptr, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && ptr == e;
}

}  // namespace

bool parse_float(std::string_view token, float& out) {
  if (parse_number(token, out)) return true;
  // from_chars refuses values beyond float's range ("1e-50", "1e39"); they are numbers
  // that round to 0 or infinity, as the file's writer would have read them.
  double d = 0;
  if (!parse_number(token, d)) return false;
  out = static_cast<float>(d);
  return true;
}
bool parse_double(std::string_view token, double& out) { return parse_number(token, out); }

bool parse_size(std::string_view token, std::size_t& out) {
  if (token.empty() || token[0] == '+') return false;
  return parse_number(token, out);
}

std::string quote(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (const char c : token.substr(0, kMax)) out += (c >= 32 && c < 127) ? c : '?';
  if (token.size() > kMax) out += "...";
  return out + "'";
}

std::size_t scalar_size(Scalar type) {
  switch (type) {
    case Scalar::i8:
    case Scalar::u8:
      return 1;
    case Scalar::i16:
    case Scalar::u16:
      return 2;
    case Scalar::i32:
    case Scalar::u32:
    case Scalar::f32:
      return 4;
    case Scalar::i64:
    case Scalar::u64:
    case Scalar::f64:
      return 8;
  }
  return 0;
}

bool scalar_is_float(Scalar type) { return type == Scalar::f32 || type == Scalar::f64; }

namespace {

// The unsigned integer of N bytes, and its byte swap.
template <std::size_t N>
struct Bits;
template <>
struct Bits<1> {
  using type = std::uint8_t;
  static type swap(type v) { return v; }
};
template <>
struct Bits<2> {
  using type = std::uint16_t;
  static type swap(type v) { return __builtin_bswap16(v); }
};
template <>
struct Bits<4> {
  using type = std::uint32_t;
  static type swap(type v) { return __builtin_bswap32(v); }
};
template <>
struct Bits<8> {
  using type = std::uint64_t;
  static type swap(type v) { return __builtin_bswap64(v); }
};

template <class T, bool Swap>
T load_raw(const char* p) {
  using B = Bits<sizeof(T)>;
  typename B::type u;
  std::memcpy(&u, p, sizeof u);
  if constexpr (Swap) u = B::swap(u);
  T v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

template <class T, bool Swap>
float load_float(const char* p) {
  return static_cast<float>(load_raw<T, Swap>(p));
}

template <bool Swap>
LoadFn loader(Scalar type) {
  switch (type) {
    case Scalar::i8:
      return load_float<std::int8_t, Swap>;
    case Scalar::u8:
      return load_float<std::uint8_t, Swap>;
    case Scalar::i16:
      return load_float<std::int16_t, Swap>;
    case Scalar::u16:
      return load_float<std::uint16_t, Swap>;
    case Scalar::i32:
      return load_float<std::int32_t, Swap>;
    case Scalar::u32:
      return load_float<std::uint32_t, Swap>;
    case Scalar::i64:
      return load_float<std::int64_t, Swap>;
    case Scalar::u64:
      return load_float<std::uint64_t, Swap>;
    case Scalar::f32:
      return load_float<float, Swap>;
    case Scalar::f64:
      return load_float<double, Swap>;
  }
  return nullptr;
}

template <bool Swap>
std::int64_t count_at(const char* p, Scalar type) {
  switch (type) {
    case Scalar::i8:
      return load_raw<std::int8_t, Swap>(p);
    case Scalar::u8:
      return load_raw<std::uint8_t, Swap>(p);
    case Scalar::i16:
      return load_raw<std::int16_t, Swap>(p);
    case Scalar::u16:
      return load_raw<std::uint16_t, Swap>(p);
    case Scalar::i32:
      return load_raw<std::int32_t, Swap>(p);
    case Scalar::u32:
      return load_raw<std::uint32_t, Swap>(p);
    case Scalar::i64:
      return load_raw<std::int64_t, Swap>(p);
    case Scalar::u64: {
      const std::uint64_t v = load_raw<std::uint64_t, Swap>(p);
      return v > static_cast<std::uint64_t>(INT64_MAX) ? -1 : static_cast<std::int64_t>(v);
    }
    case Scalar::f32:
    case Scalar::f64:
      break;
  }
  return -1;
}

}  // namespace

LoadFn scalar_loader(Scalar type, bool swap) {
  return swap ? loader<true>(type) : loader<false>(type);
}

std::int64_t load_count(const char* p, Scalar type, bool swap) {
  const std::int64_t n = swap ? count_at<true>(p, type) : count_at<false>(p, type);
  return n < 0 ? -1 : n;
}

PointBuilder::PointBuilder(const std::string& path, bool intensity, bool normals, bool drop_invalid)
    : path_(path), intensity_(intensity), normals_(normals), drop_(drop_invalid) {}

void PointBuilder::reserve(std::size_t expected, std::size_t cap) {
  c_.reserve(std::min(expected, cap), intensity_, normals_);
}

void PointBuilder::invalid(const float* v, std::size_t index, std::int64_t line) {
  if (drop_) {
    ++dropped_;
    return;
  }
  static constexpr const char* kNames[slot_count] = {"x", "y", "z", "intensity", "nx", "ny", "nz"};
  int bad = sx;
  while (std::isfinite(v[bad])) ++bad;  // add() saw at least one non-finite value
  char text[32];
  const auto r = std::to_chars(text, text + sizeof text, v[bad]);
  fail(path_,
       "point " + std::to_string(index) + ": " + kNames[bad] + " is " + std::string(text, r.ptr) +
           " (use drop_invalid to skip such points)",
       line);
}

PointReadResult PointBuilder::finish() {
  if (c_.empty()) {
    fail(path_, dropped_ ? "contains no valid points (" + std::to_string(dropped_) + " dropped)"
                         : std::string("contains no points"));
  }
  return {std::move(c_), dropped_};
}

void add_columns(const Column* cols, std::size_t count, PointBuilder& out) {
  float v[slot_count] = {};
  for (std::size_t i = 0; i < count; ++i) {
    for (int s = 0; s < slot_count; ++s) {
      if (cols[s].load) v[s] = cols[s].load(cols[s].base + i * cols[s].step);
    }
    out.add(v, i, 0);
  }
}

}  // namespace point_io

PointFormat point_format_from_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply") return PointFormat::ply;
  if (ext == ".pcd") return PointFormat::pcd;
  if (ext == ".xyz" || ext == ".txt") return PointFormat::xyz;
  point_io::fail(path, (ext.empty() ? std::string("no file extension")
                                    : "unknown point file extension '" + ext + "'") +
                           " (expected .ply, .pcd, .xyz or .txt)");
}

PointReadResult read_points(const std::string& path, const PointReadOptions& options) {
  const PointFormat format = point_format_from_path(path);
  const point_io::FileBuffer file = point_io::load_file(path);
  switch (format) {
    case PointFormat::ply:
      return point_io::read_ply(file, options);
    case PointFormat::pcd:
      return point_io::read_pcd(file, options);
    case PointFormat::xyz:
      return point_io::read_xyz(file, options);
  }
  point_io::fail(path, "unknown point format");
}

void write_points(const std::string& path, const PointCloud& cloud,
                  const PointWriteOptions& options) {
  PointFileWriter writer;
  writer.open(path, point_format_from_path(path), cloud.size(), cloud.has_intensity(),
              cloud.has_normals(), options);
  writer.append(cloud);
  writer.commit();
}

}  // namespace vantage
