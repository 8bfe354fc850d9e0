// Writing scans: chunks are compressed in parallel (TBB, inside the caller's arena)
// and inserted in order within one savepoint, so a scan is all there or not at all.
#include <tbb/parallel_for.h>

#include <cmath>

#include "chunk_codec.hpp"
#include "scan_store_impl.hpp"
#include "vantage/engine/error.hpp"

namespace vantage {

struct ScanWriter::Impl {
  ScanStore::Impl& store;
  ScanMetadata meta;
  sqlite::Savepoint savepoint;
  std::int64_t id = 0;
  std::uint32_t chunk_size;
  std::uint32_t next_chunk = 0;
  std::uint64_t points = 0;
  std::optional<std::uint32_t> fields;
  BoundingBox bbox;
  PointCloud pending;  // points not yet filling a chunk
  bool committed = false;

  Impl(ScanStore::Impl& s, ScanMetadata m)
      : store(s), meta(std::move(m)), savepoint(*s.db), chunk_size(s.options.chunk_size) {
    if (meta.covariance) {
      const PoseCovariance& c = *meta.covariance;
      if (!c.allFinite() || (c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1 + c.cwiseAbs().maxCoeff()) ||
          (c.diagonal().array() < 0).any()) {
        throw bad_input("scan '" + meta.name +
                            "': pose covariance must be finite and symmetric with a non-negative "
                            "diagonal",
                        store.at());
      }
    }
    // The row is inserted first to get the id; commit() fills in the counts.
    sqlite::Stmt ins(*store.db,
                     "INSERT INTO scans(name, sensor, acquired_at, init_tx, init_ty, init_tz, "
                     "init_qx, init_qy, init_qz, init_qw, point_count, chunk_count, chunk_size, "
                     "fields, init_cov) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 0, 0, ?, 0, ?)");
    ins.bind(1, std::string_view(meta.name)).bind(2, std::string_view(meta.sensor));
    ins.bind(3, meta.acquired_at);
    bind_pose(ins, 4, meta.T_world_scan);
    ins.bind(11, static_cast<std::int64_t>(chunk_size));
    // 36 doubles, column-major as Eigen stores them (little endian on every target).
    if (meta.covariance) ins.bind_blob(12, meta.covariance->data(), sizeof(double) * 36);
    ins.run();
    id = sqlite3_last_insert_rowid(store.db->handle());
  }

  // Encodes the full chunks of `cloud` starting at `begin`, in parallel, and inserts
  // them; returns the index of the first point not written.
  std::size_t write_full_chunks(const PointCloud& cloud, std::size_t begin) {
    const std::size_t n_chunks = (cloud.size() - begin) / chunk_size;
    if (n_chunks == 0) return begin;
    // Bounded batches keep memory at a few chunks per thread for huge scans.
    const std::size_t batch = 16;
    for (std::size_t b0 = 0; b0 < n_chunks; b0 += batch) {
      const std::size_t b1 = std::min(n_chunks, b0 + batch);
      std::vector<std::vector<std::uint8_t>> blobs(b1 - b0);
      tbb::parallel_for(b0, b1, [&](std::size_t c) {
        const std::size_t s = begin + c * chunk_size;
        blobs[c - b0] = chunk_codec::encode(cloud, s, s + chunk_size, store.options.compression_level);
      });
      for (auto& blob : blobs) insert_chunk(blob, chunk_size);
    }
    return begin + n_chunks * chunk_size;
  }

  void insert_chunk(const std::vector<std::uint8_t>& blob, std::size_t count) {
    sqlite::Stmt ins(*store.db,
                     "INSERT INTO chunks(scan_id, idx, point_count, crc32c, data) "
                     "VALUES (?, ?, ?, ?, ?)");
    ins.bind(1, id).bind(2, static_cast<std::int64_t>(next_chunk++));
    ins.bind(3, static_cast<std::int64_t>(count));
    ins.bind(4, static_cast<std::int64_t>(chunk_codec::crc32c(blob.data(), blob.size())));
    ins.bind_blob(5, blob.data(), blob.size());
    ins.run();
  }
};

ScanWriter::ScanWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ScanWriter::ScanWriter(ScanWriter&&) noexcept = default;
ScanWriter::~ScanWriter() = default;  // an uncommitted savepoint rolls back

void ScanWriter::append(const PointCloud& points) {
  auto& w = *impl_;
  if (w.committed) throw runtime_failure("scan already committed", w.store.at_scan(w.id));
  if (!points.consistent()) {
    throw bad_input("point cloud has fields of different lengths", w.store.at_scan(w.id));
  }
  const std::uint32_t fields = chunk_codec::fields_of(points);
  if (points.empty()) return;
  if (w.fields && *w.fields != fields) {
    throw bad_input("points appended with different optional fields (intensity/normals/time)",
                    w.store.at_scan(w.id));
  }
  w.fields = fields;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f p = points.point(i);
    if (!p.allFinite()) {
      throw bad_input("point " + std::to_string(w.points + i) + " has a non-finite coordinate",
                      w.store.at_scan(w.id));
    }
    w.bbox.extend(p.cast<double>());
  }
  w.points += points.size();
  std::size_t begin = 0;
  if (!w.pending.empty()) {
    // Top up the pending chunk first.
    const std::size_t take = std::min<std::size_t>(w.chunk_size - w.pending.size(), points.size());
    w.pending.append(points, 0, take);
    begin = take;
    if (w.pending.size() == w.chunk_size) {
      w.write_full_chunks(w.pending, 0);
      w.pending.clear();
    }
  }
  if (begin < points.size()) {
    const std::size_t rest = w.write_full_chunks(points, begin);
    w.pending.append(points, rest, points.size());
  }
}

std::int64_t ScanWriter::commit() {
  auto& w = *impl_;
  if (w.committed) throw runtime_failure("scan already committed", w.store.at_scan(w.id));
  if (!w.pending.empty()) {
    w.insert_chunk(chunk_codec::encode(w.pending, 0, w.pending.size(),
                                       w.store.options.compression_level),
                   w.pending.size());
    w.pending.clear();
  }
  sqlite::Stmt u(*w.store.db,
                 "UPDATE scans SET point_count=?, chunk_count=?, fields=?, min_x=?, min_y=?, "
                 "min_z=?, max_x=?, max_y=?, max_z=? WHERE id=?");
  u.bind(1, static_cast<std::int64_t>(w.points)).bind(2, static_cast<std::int64_t>(w.next_chunk));
  u.bind(3, static_cast<std::int64_t>(w.fields.value_or(0)));
  if (w.bbox.empty()) {
    for (int i = 4; i <= 9; ++i) u.bind_null(i);
  } else {
    for (int i = 0; i < 3; ++i) u.bind(4 + i, w.bbox.min[i]).bind(7 + i, w.bbox.max[i]);
  }
  u.bind(10, w.id);
  u.run();
  w.savepoint.release();
  w.committed = true;
  return w.id;
}

ScanWriter ScanStore::begin_scan(const ScanMetadata& meta) {
  if (impl_->options.read_only) throw bad_input("store is open read-only", impl_->at());
  return ScanWriter(std::make_unique<ScanWriter::Impl>(*impl_, meta));
}

std::int64_t ScanStore::add_scan(const ScanMetadata& meta, const PointCloud& points) {
  ScanWriter writer = begin_scan(meta);
  writer.append(points);
  return writer.commit();
}

}  // namespace vantage
