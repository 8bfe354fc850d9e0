// PointFileWriter: streams points into a temporary file beside the target and renames
// it into place on commit(), so readers never see a half-written file.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <system_error>
#include <vector>

#include "point_io_internal.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage {

using point_io::fail;

namespace {

std::string errno_text() { return std::error_code(errno, std::generic_category()).message(); }

// The columns written for each point, in file order.
std::vector<const std::vector<float>*> columns(const PointCloud& c, bool intensity, bool normals) {
  std::vector<const std::vector<float>*> cols{&c.x, &c.y, &c.z};
  if (intensity) cols.push_back(&c.intensity);
  if (normals) cols.insert(cols.end(), {&c.nx, &c.ny, &c.nz});
  return cols;
}

// Interleaved little-endian float32 records (PLY binary_little_endian, PCD binary).
void encode_binary(const std::vector<const std::vector<float>*>& cols, std::size_t begin,
                   std::size_t end, std::string& out) {
  out.resize((end - begin) * cols.size() * 4);
  char* p = out.data();
  for (std::size_t i = begin; i < end; ++i) {
    for (const auto* col : cols) {
      std::uint32_t u;
      std::memcpy(&u, &(*col)[i], 4);
      if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
      std::memcpy(p, &u, 4);
      p += 4;
    }
  }
}

// One line per point; std::to_chars' shortest form reads back to the same float.
void encode_text(const std::vector<const std::vector<float>*>& cols, std::size_t begin,
                 std::size_t end, std::string& out) {
  constexpr std::size_t kMaxChars = 16;  // "-1.1754944e-38" and a separator
  out.resize((end - begin) * cols.size() * kMaxChars);
  char* p = out.data();
  char* const limit = out.data() + out.size();
  for (std::size_t i = begin; i < end; ++i) {
    for (std::size_t k = 0; k < cols.size(); ++k) {
      p = std::to_chars(p, limit, (*cols[k])[i]).ptr;
      *p++ = k + 1 == cols.size() ? '\n' : ' ';
    }
  }
  out.resize(static_cast<std::size_t>(p - out.data()));
}

std::atomic<unsigned> temp_counter{0};

}  // namespace

struct PointFileWriter::State {
  std::string path, temp;
  PointFormat format = PointFormat::ply;
  bool binary = true, intensity = false, normals = false;
  std::size_t total = 0, written = 0;
  int fd = -1;
  std::string buffer;

  // A failed write (a full disk) is a Runtime Error naming the file (atomic_file.hpp).
  void write_all(const std::string& bytes) { vantage::write_all(fd, bytes.data(), bytes.size(), path); }
};

PointFileWriter::PointFileWriter() = default;

PointFileWriter::PointFileWriter(const std::string& path, PointFormat format,
                                 std::size_t total_points, bool has_intensity, bool has_normals,
                                 const PointWriteOptions& options) {
  open(path, format, total_points, has_intensity, has_normals, options);
}

PointFileWriter::~PointFileWriter() { discard(); }

PointFileWriter::PointFileWriter(PointFileWriter&&) noexcept = default;

PointFileWriter& PointFileWriter::operator=(PointFileWriter&& other) noexcept {
  if (this != &other) {
    discard();
    state_ = std::move(other.state_);
  }
  return *this;
}

std::size_t PointFileWriter::points_written() const noexcept {
  return state_ ? state_->written : 0;
}

void PointFileWriter::discard() noexcept {
  if (!state_) return;
  if (state_->fd >= 0) ::close(state_->fd);
  ::unlink(state_->temp.c_str());
  state_.reset();
}

void PointFileWriter::open(const std::string& path, PointFormat format, std::size_t total_points,
                           bool has_intensity, bool has_normals, const PointWriteOptions& options) {
  if (state_) fail(path, "PointFileWriter is already open for " + state_->path);
  if (total_points == 0) fail(path, "no points to write");
  auto s = std::make_unique<State>();
  s->path = path;
  s->temp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(temp_counter++);
  s->format = format;
  s->binary = options.binary && format != PointFormat::xyz;
  s->intensity = has_intensity;
  s->normals = has_normals;
  s->total = total_points;
  s->fd = ::open(s->temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (s->fd < 0) {
    if (is_out_of_space(errno)) throw_write_error(path, errno);
    fail(path, "cannot create '" + s->temp + "': " + errno_text());
  }
  state_ = std::move(s);
  try {
    switch (format) {
      case PointFormat::ply:
        state_->write_all(
            point_io::ply_header(total_points, has_intensity, has_normals, state_->binary));
        break;
      case PointFormat::pcd:
        state_->write_all(
            point_io::pcd_header(total_points, has_intensity, has_normals, state_->binary));
        break;
      case PointFormat::xyz:
        break;
    }
  } catch (...) {
    discard();
    throw;
  }
}

void PointFileWriter::append(const PointCloud& chunk) {
  if (!state_) throw bad_input("PointFileWriter::append: the writer is not open");
  State& s = *state_;
  try {
    if (!chunk.consistent()) fail(s.path, "inconsistent point cloud (field lengths differ)");
    if (chunk.empty()) return;
    if (chunk.has_intensity() != s.intensity || chunk.has_normals() != s.normals) {
      fail(s.path, std::string("chunk fields differ from the file's: intensity ") +
                       (chunk.has_intensity() ? "yes" : "no") + ", normals " +
                       (chunk.has_normals() ? "yes" : "no"));
    }
    if (chunk.size() > s.total - s.written) {
      fail(s.path, "more points appended than the " + std::to_string(s.total) + " declared");
    }
    // XYZ text has no normals: they are declared but not written.
    const auto cols = columns(chunk, s.intensity, s.normals && s.format != PointFormat::xyz);
    constexpr std::size_t kSlice = 65536;  // bounds the encode buffer for huge chunks
    for (std::size_t b = 0; b < chunk.size(); b += kSlice) {
      const std::size_t e = std::min(chunk.size(), b + kSlice);
      if (s.binary)
        encode_binary(cols, b, e, s.buffer);
      else
        encode_text(cols, b, e, s.buffer);
      s.write_all(s.buffer);
    }
    s.written += chunk.size();
  } catch (...) {
    discard();
    throw;
  }
}

void PointFileWriter::commit() {
  if (!state_) throw bad_input("PointFileWriter::commit: the writer is not open");
  State& s = *state_;
  try {
    if (s.written != s.total) {
      fail(s.path, "declared " + std::to_string(s.total) + " points but " +
                       std::to_string(s.written) + " were appended");
    }
    if (::fsync(s.fd) != 0) throw_write_error(s.path, errno);
    const int fd = s.fd;
    s.fd = -1;
    if (::close(fd) != 0) throw_write_error(s.path, errno);
    if (std::rename(s.temp.c_str(), s.path.c_str()) != 0) {
      fail(s.path, "cannot rename '" + s.temp + "' into place: " + errno_text());
    }
  } catch (...) {
    discard();
    throw;
  }
  state_.reset();
}

}  // namespace vantage
