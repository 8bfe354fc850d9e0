#pragma once
// Point files of the ecosystem: PLY (ascii, binary little/big endian), PCD (ascii,
// binary, binary_compressed) and XYZ text. Readers validate everything they read and
// throw a BadInput Error naming the file and the line (text) or point (binary, 0-based
// index) and what is wrong; writers write to a temporary file beside the target and
// rename it, so a failed write never leaves a partial file.
//
// What is read:
// - PLY: the `vertex` element (other elements, list properties included, are skipped)
//   with scalar properties x, y, z (required), intensity or scalar_intensity, and
//   nx ny nz or normal_x normal_y normal_z; any scalar type; other properties skipped.
//   In ascii files each item of an element is one line.
// - PCD (VERSION .5 to .7 or none): fields x y z, intensity, normal_x normal_y
//   normal_z; other fields (rgb, curvature, `_` padding, COUNT > 1) skipped. Points are
//   returned as stored: VIEWPOINT is parsed but not applied.
// - XYZ (.xyz, .txt): lines `x y z` or `x y z intensity`, numbers separated by spaces,
//   tabs or commas; blank lines and `#` comments skipped; every line has the same count.
// A point is invalid when any value read for it (x, y, z, and the intensity or normal
// when the file has them) is NaN or infinite. A file with no points is a BadInput: a
// scan without points is of no use to anything downstream.
#include <cstddef>
#include <memory>
#include <string>

#include "vantage/storage/point_cloud.hpp"

namespace vantage {

enum class PointFormat { ply, pcd, xyz };

/// Format from the file's extension (.ply, .pcd, .xyz/.txt, any case); BadInput when unknown.
PointFormat point_format_from_path(const std::string& path);

struct PointReadOptions {
  /// Invalid points (see above) are an error unless this is set, in which case they are
  /// dropped (PCL writes NaN for invalid points of organized clouds) and counted in
  /// PointReadResult::dropped.
  bool drop_invalid = false;
};

struct PointReadResult {
  PointCloud cloud;
  std::size_t dropped = 0;
};

/// Reads a whole point file (held in memory while it is parsed). Thread-safe.
PointReadResult read_points(const std::string& path, const PointReadOptions& options = {});

struct PointWriteOptions {
  bool binary = true;  ///< PLY/PCD binary (little endian) or ascii; XYZ is always text
};

/// Writes `cloud` (which must hold at least one point): PLY and PCD with float32
/// x y z [intensity] [normals]; XYZ with x y z [intensity] (XYZ has no normals, they
/// are not written). Text uses the shortest digits that read back to the same float.
void write_points(const std::string& path, const PointCloud& cloud,
                  const PointWriteOptions& options = {});

/// Writes a point file chunk by chunk, so a large scan never has to be in memory at
/// once. The points go to `PATH.tmp.<pid>.<n>` beside the target; commit() renames it
/// into place, and a writer destroyed (or failing) before commit() removes it. Every
/// error is a BadInput naming the target path, after which the writer is closed.
/// Not thread-safe; one writer per file.
class PointFileWriter {
 public:
  PointFileWriter();
  /// Constructs and open()s.
  PointFileWriter(const std::string& path, PointFormat format, std::size_t total_points,
                  bool has_intensity, bool has_normals, const PointWriteOptions& options = {});
  ~PointFileWriter();
  PointFileWriter(PointFileWriter&&) noexcept;
  PointFileWriter& operator=(PointFileWriter&&) noexcept;
  PointFileWriter(const PointFileWriter&) = delete;
  PointFileWriter& operator=(const PointFileWriter&) = delete;

  /// Starts a file of `total_points` (> 0) points with the given optional fields; the
  /// headers of PLY and PCD state the count up front. The writer must not be open.
  void open(const std::string& path, PointFormat format, std::size_t total_points,
            bool has_intensity, bool has_normals, const PointWriteOptions& options = {});
  /// Appends the points of `chunk`, whose optional fields must be those given to open().
  void append(const PointCloud& chunk);
  /// Checks that total_points were appended, flushes to disk and renames into place.
  void commit();

  bool is_open() const noexcept { return state_ != nullptr; }
  std::size_t points_written() const noexcept;

 private:
  struct State;
  void discard() noexcept;
  std::unique_ptr<State> state_;
};

}  // namespace vantage
