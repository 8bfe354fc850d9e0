// Reading scans chunk by chunk, and the integrity check. Chunks are verified
// (CRC-32C of the stored blob, then zstd's content checksum and the point count)
// before their points are handed out; a damaged chunk is a BadInput Error naming
// the file, the scan and the chunk.
#include <tbb/parallel_for.h>

#include <algorithm>

#include "chunk_codec.hpp"
#include "scan_store_impl.hpp"
#include "vantage/engine/error.hpp"

namespace vantage {

namespace {

struct RawChunk {
  std::uint32_t index = 0;
  std::uint64_t count = 0;
  std::uint32_t crc = 0;
  std::vector<std::uint8_t> blob;
};

// Verifies and decodes one chunk; returns what is wrong, or an empty string.
std::string decode_chunk(const RawChunk& raw, std::uint32_t expected_index,
                         std::uint32_t fields, PointCloud& out) {
  if (raw.index != expected_index) {
    return "missing (found chunk " + std::to_string(raw.index) + " in its place)";
  }
  const std::uint32_t crc = chunk_codec::crc32c(raw.blob.data(), raw.blob.size());
  if (crc != raw.crc) {
    return "checksum mismatch (stored " + std::to_string(raw.crc) + ", computed " +
           std::to_string(crc) + ")";
  }
  return chunk_codec::decode(raw.blob.data(), raw.blob.size(), raw.count, fields, out);
}

std::uint32_t fields_of(const ScanInfo& s) {
  return (s.has_intensity ? chunk_codec::kIntensity : 0u) |
         (s.has_normals ? chunk_codec::kNormals : 0u) | (s.has_time ? chunk_codec::kTime : 0u);
}

// The points the scan's chunk rows hold, each row counted at most chunk_size: what
// read_scan() may reserve. The scan record is not covered by the chunks' checksums, so
// its point_count alone must not size an allocation (a damaged one gave
// std::length_error); stream_chunks() then compares the record with the chunks.
std::uint64_t chunk_points(sqlite::Db& db, const ScanInfo& info) {
  sqlite::Stmt q(db,
                 "SELECT coalesce(sum(min(max(point_count, 0), ?)), 0) FROM chunks WHERE scan_id = ?");
  q.bind(1, static_cast<std::int64_t>(info.chunk_size)).bind(2, info.id);
  q.step();
  return static_cast<std::uint64_t>(q.int64(0));
}

}  // namespace

void ScanStore::for_each_chunk(
    std::int64_t id, const std::function<void(std::uint32_t, const PointCloud&)>& fn) const {
  stream_chunks(scan(id), fn);
}

void ScanStore::stream_chunks(
    const ScanInfo& info, const std::function<void(std::uint32_t, const PointCloud&)>& fn) const {
  const Impl& impl = *impl_;
  const std::int64_t id = info.id;
  const std::uint32_t fields = fields_of(info);
  sqlite::Stmt q(*impl.db,
                 "SELECT idx, point_count, crc32c, data FROM chunks WHERE scan_id = ? "
                 "ORDER BY idx");
  q.bind(1, id);
  // Chunks are fetched in small batches and decoded in parallel, then handed out in
  // order: memory stays at one batch whatever the scan's size.
  const std::size_t batch = 8;
  std::uint32_t next = 0;
  std::uint64_t points = 0;
  bool more = true;
  while (more) {
    std::vector<RawChunk> raws;
    while (raws.size() < batch && (more = q.step())) {
      RawChunk r;
      r.index = static_cast<std::uint32_t>(q.int64(0));
      const std::int64_t count = q.int64(1);
      if (count < 0 || count > static_cast<std::int64_t>(info.chunk_size))
        throw bad_input("damaged chunk: it claims " + std::to_string(count) + " points, outside 0.." +
                            std::to_string(info.chunk_size) + " (the scan's chunk size)",
                        impl.at_chunk(id, q.int64(0)));
      r.count = static_cast<std::uint64_t>(count);
      r.crc = static_cast<std::uint32_t>(q.int64(2));
      const auto* b = static_cast<const std::uint8_t*>(q.blob(3));
      r.blob.assign(b, b + q.blob_size(3));
      raws.push_back(std::move(r));
    }
    std::vector<PointCloud> clouds(raws.size());
    std::vector<std::string> errors(raws.size());
    tbb::parallel_for(std::size_t{0}, raws.size(), [&](std::size_t i) {
      errors[i] = decode_chunk(raws[i], next + static_cast<std::uint32_t>(i), fields, clouds[i]);
    });
    for (std::size_t i = 0; i < raws.size(); ++i) {
      if (!errors[i].empty()) {
        throw bad_input("damaged chunk: " + errors[i], impl.at_chunk(id, next));
      }
      points += clouds[i].size();
      fn(next++, clouds[i]);
    }
  }
  if (next != info.chunk_count || points != info.point_count) {
    throw bad_input("scan is incomplete: " + std::to_string(next) + " of " +
                        std::to_string(info.chunk_count) + " chunks, " + std::to_string(points) +
                        " of " + std::to_string(info.point_count) + " points",
                    impl.at_scan(id));
  }
}

PointCloud ScanStore::read_scan(std::int64_t id) const {
  const ScanInfo info = scan(id);
  PointCloud out;
  out.reserve(std::min(info.point_count, chunk_points(*impl_->db, info)), info.has_intensity,
              info.has_normals, info.has_time);
  stream_chunks(info, [&](std::uint32_t, const PointCloud& chunk) { out.append(chunk); });
  return out;
}

StoreCheckReport ScanStore::check(
    const std::function<void(std::uint64_t, std::uint64_t)>& progress) const {
  StoreCheckReport report;
  {
    sqlite::Stmt q(*impl_->db, "PRAGMA integrity_check");
    while (q.step()) {
      const std::string line = q.text(0);
      if (line != "ok") report.problems.push_back(path() + ": sqlite: " + line);
    }
  }
  // Scan by scan, so that a damaged record is one problem naming its scan, not the end
  // of the check.
  std::vector<std::int64_t> ids;
  {
    sqlite::Stmt q(*impl_->db, "SELECT id FROM scans ORDER BY id");
    while (q.step()) ids.push_back(q.int64(0));
  }
  std::vector<std::optional<ScanInfo>> all;
  std::uint64_t total = 0, done = 0;
  for (const std::int64_t id : ids) {
    try {
      all.push_back(scan(id));
      total += all.back()->point_count;
    } catch (const Error& e) {
      all.emplace_back();
      report.problems.push_back(e.what());
    }
  }
  for (const auto& s : all) {
    ++report.scans;
    if (!s) continue;
    try {
      stream_chunks(*s, [&](std::uint32_t, const PointCloud& chunk) {
        ++report.chunks;
        report.points += chunk.size();
        done += chunk.size();
        if (progress) progress(done, total);
      });
    } catch (const Error& e) {
      report.problems.push_back(e.what());
    }
  }
  return report;
}

}  // namespace vantage
