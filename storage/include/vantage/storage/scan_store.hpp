#pragma once
// The chunked scan store (DESIGN.md, "storage/"): the project's data at rest in one
// SQLite file (default name site.vantage) in WAL mode.
//
// - Scans: id, name, sensor description, acquisition time, the initial pose
//   T_world_scan (the robot's estimate), the registered pose (set by registration),
//   point count, bounding box (scanner frame), the optional fields present.
// - Points in chunks (default 65,536 points): float32 columns, byte-shuffled and
//   zstd-compressed, each chunk with a CRC-32C (chunk_codec.hpp explains the layout).
// - Adding a scan is one transaction: after a crash at any moment the store holds the
//   whole scan or none of it. Several scans can share one transaction (Transaction).
// - Reading streams chunk by chunk; a scan never has to be in memory at once.
// - Mission checkpoints: small named blobs, written in the caller's transaction.
//
// Thread-safety: a ScanStore is one SQLite connection and is not thread-safe. Open one
// ScanStore per thread: any number of readers (threads or processes) run alongside
// one writer; a writer waits up to StoreOptions::busy_timeout_ms for another writer.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage {

/// Covariance of a pose estimate, 6x6, order (x, y, z, rx, ry, rz): the true pose is
/// R = Exp([rx, ry, rz]) * R_est, t = t_est + [x, y, z], i.e. the translation error in the
/// world frame (metres) and the rotation error as a small rotation vector about world
/// axes (radians). A planar filter's (x, y, heading) maps to entries 0, 1 and 5.
using PoseCovariance = Eigen::Matrix<double, 6, 6>;

enum class RegistrationStatus { unregistered, registered, failed };
/// "unregistered", "registered" or "failed".
const char* to_string(RegistrationStatus status) noexcept;

/// How a scan's registered pose was obtained (registration issue; shown by `store ls`).
struct RegistrationQuality {
  RegistrationStatus status = RegistrationStatus::unregistered;
  double rmse = 0;             ///< metres, over the inliers
  double inlier_fraction = 0;  ///< 0..1
  int iterations = 0;
  std::int64_t reference = 0;  ///< scan registered against; 0 = the model or a pose graph
  std::string note{};          ///< e.g. "too little overlap (0.08)"
};

/// Version 2 added the initial pose's covariance and the registration record; a version 1
/// store is upgraded in place when opened for writing (read-only opens read it as is).
inline constexpr int kStoreSchemaVersion = 2;
inline constexpr const char* kDefaultStoreName = "site.vantage";

struct StoreOptions {
  std::uint32_t chunk_size = 65536;  ///< points per chunk for new scans
  int compression_level = 3;         ///< zstd level, 1 (fast) .. 19 (small)
  bool create_if_missing = false;
  bool read_only = false;
  int busy_timeout_ms = 10000;
  /// Names the bad field; throws a BadInput Error.
  void validate() const;
};

/// What the caller knows about a new scan.
struct ScanMetadata {
  std::string name{};
  std::string sensor{};         ///< free-form sensor description
  double acquired_at = 0;       ///< seconds since the Unix epoch (UTC)
  Pose T_world_scan = Pose::Identity();  ///< initial pose estimate
  std::optional<PoseCovariance> covariance{};  ///< of T_world_scan, when the robot knows it
};

/// A stored scan's record.
struct ScanInfo {
  std::int64_t id = 0;
  ScanMetadata meta;
  std::optional<Pose> T_world_scan_registered;
  RegistrationQuality registration{};
  std::uint64_t point_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint32_t chunk_size = 0;
  bool has_intensity = false;
  bool has_normals = false;
  bool has_time = false;  ///< per-point times (PointCloud::time)
  BoundingBox bbox;  ///< in the scanner frame
};

/// Result of ScanStore::check().
struct StoreCheckReport {
  std::uint64_t scans = 0, chunks = 0, points = 0;
  std::vector<std::string> problems;  ///< each names the scan and chunk
  bool ok() const noexcept { return problems.empty(); }
};

namespace sqlite {
class Db;
}

class ScanStore;

/// Streams the points of one new scan into the store. Nothing is visible to other
/// connections until commit(); destroying an uncommitted writer rolls it back.
class ScanWriter {
 public:
  ScanWriter(ScanWriter&&) noexcept;
  ~ScanWriter();
  /// Appends points; every call must carry the same optional fields.
  void append(const PointCloud& points);
  /// Writes the scan record; returns the scan id.
  std::int64_t commit();

 private:
  friend class ScanStore;
  struct Impl;
  explicit ScanWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class ScanStore {
 public:
  /// Opens a store; with options.create_if_missing, creates it when the file does not
  /// exist. Throws a BadInput Error naming the file when it is missing, is not a
  /// Vantage store, or has a newer or unknown schema.
  explicit ScanStore(const std::string& path, const StoreOptions& options = {});
  ~ScanStore();
  ScanStore(ScanStore&&) noexcept;
  ScanStore& operator=(ScanStore&&) noexcept;

  const std::string& path() const noexcept;
  int schema_version() const;

  std::vector<ScanInfo> scans() const;
  /// Throws a BadInput Error when there is no such scan.
  ScanInfo scan(std::int64_t id) const;

  /// Adds a scan in one transaction (chunks compressed in parallel); returns its id.
  std::int64_t add_scan(const ScanMetadata& meta, const PointCloud& points);
  ScanWriter begin_scan(const ScanMetadata& meta);

  /// Calls `fn(chunk_index, points)` for each chunk in order. Throws a BadInput Error
  /// naming the file, scan and chunk when a chunk is damaged.
  void for_each_chunk(std::int64_t id,
                      const std::function<void(std::uint32_t, const PointCloud&)>& fn) const;
  PointCloud read_scan(std::int64_t id) const;

  /// Sets the registered pose (status registered, no statistics); the initial pose stays.
  void set_registered_pose(std::int64_t id, const Pose& T_world_scan);
  /// Records a registration outcome; with a pose, sets the registered pose too. A failed
  /// registration passes std::nullopt and keeps whatever registered pose there was.
  void set_registration(std::int64_t id, const std::optional<Pose>& T_world_scan,
                        const RegistrationQuality& quality);

  void put_checkpoint(const std::string& key, const std::string& value);
  std::optional<std::string> checkpoint(const std::string& key) const;

  /// Verifies SQLite's integrity and every chunk (checksum, decompression, counts).
  StoreCheckReport check(const std::function<void(std::uint64_t, std::uint64_t)>& progress = {})
      const;

  /// Groups several writes into one atomic commit; rolls back unless commit() is
  /// called. Transactions nest.
  class Transaction {
   public:
    explicit Transaction(ScanStore& store);
    ~Transaction();
    Transaction(const Transaction&) = delete;
    Transaction& operator=(const Transaction&) = delete;
    void commit();

   private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };

 private:
  friend class ScanWriter;
  /// for_each_chunk for a scan whose record the caller already has.
  void stream_chunks(const ScanInfo& info,
                     const std::function<void(std::uint32_t, const PointCloud&)>& fn) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage
