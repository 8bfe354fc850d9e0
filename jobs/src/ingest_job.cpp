#include "vantage/jobs/ingest_job.hpp"

#include <chrono>
#include <filesystem>

#include "vantage/engine/error.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/store_lock.hpp"

namespace vantage::jobs {

IngestResult ingest(Engine& engine, const IngestRequest& request, const RunOptions& options) {
  StoreOptions store_options = request.store;
  store_options.create_if_missing = true;
  store_options.validate();
  if (request.files.empty()) throw bad_input("no point files to import");
  // A store this import would have created is removed again when it fails, so that
  // a failed import leaves nothing behind.
  std::error_code ec;
  const bool existed = std::filesystem::exists(request.store_path, ec);
  // Before the files are read: a second writer of the store fails at once, and no other
  // process writes the store while a failed import removes what it created.
  const StoreWriterLock lock(request.store_path);

  std::vector<PointReadResult> parsed(request.files.size());
  IngestResult result;
  JobGraph graph;
  std::vector<JobId> parse_jobs;
  for (std::size_t i = 0; i < request.files.size(); ++i) {
    const std::string& file = request.files[i];
    parse_jobs.push_back(graph.add(
        "read " + std::filesystem::path(file).filename().string(), ResourceClass::io, {},
        [&, i](JobContext& ctx) {
          ctx.throw_if_cancelled();
          parsed[i] = read_points(request.files[i], {.drop_invalid = request.drop_invalid});
          ctx.set_total(parsed[i].cloud.size());
          ctx.add_done(parsed[i].cloud.size());
        }));
  }
  graph.add("write store", ResourceClass::cpu, parse_jobs, [&](JobContext& ctx) {
    std::uint64_t total = 0;
    for (const auto& p : parsed) total += p.cloud.size();
    ctx.set_total(total);
    ScanStore store(request.store_path, store_options);
    ScanStore::Transaction tx(store);
    const double now =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
            .count();
    for (std::size_t i = 0; i < parsed.size(); ++i) {
      ctx.throw_if_cancelled();
      ScanMetadata meta;
      meta.name = std::filesystem::path(request.files[i]).filename().string();
      meta.sensor = "imported from " + request.files[i];
      meta.acquired_at = now;
      meta.T_world_scan = request.T_world_scan.value_or(Pose::Identity());
      const std::int64_t id = store.add_scan(meta, parsed[i].cloud);
      result.scans.push_back({id, request.files[i], parsed[i].cloud.size(), parsed[i].dropped});
      ctx.add_done(parsed[i].cloud.size());
      parsed[i] = {};  // release the points once stored
    }
    tx.commit();
  });
  result.report = engine.run(graph, options);
  if (!result.report.ok() && !existed) {
    for (const char* suffix : {"", "-wal", "-shm", ".lock"}) {
      std::filesystem::remove(request.store_path + suffix, ec);
    }
  }
  result.report.rethrow_if_failed();
  return result;
}

}  // namespace vantage::jobs
