#include "vantage/jobs/integrate_job.hpp"

#include <charconv>
#include <filesystem>
#include <set>
#include <sstream>

#include "vantage/engine/error.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {

namespace {

// The grid's "integrated_scans" metadata: a .vdb file is outside bytes, so a damaged
// list is a BadInput naming the file and the key (std::stoll threw invalid_argument).
std::set<std::int64_t> parse_ids(const std::string& text, const std::string& grid_path) {
  std::set<std::int64_t> ids;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::int64_t id = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), id);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() || id < 1)
      throw bad_input("damaged grid metadata 'integrated_scans': '" + item + "' is not a scan id",
                      {.file = grid_path});
    ids.insert(id);
  }
  return ids;
}

std::string format_ids(const std::set<std::int64_t>& ids) {
  std::string out;
  for (std::int64_t id : ids) {
    if (!out.empty()) out += ',';
    out += std::to_string(id);
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector3d> scan_positions(const std::string& store_path) {
  const ScanStore store(store_path, {.read_only = true});
  std::vector<Eigen::Vector3d> out;
  for (const ScanInfo& s : store.scans()) out.push_back(pose_of(s).translation());
  return out;
}

std::vector<std::int64_t> integrate_store(mapping::VoxelGrid& grid, const std::string& store_path,
                                          const mapping::IntegrateConfig& config, JobContext* ctx,
                                          std::uint64_t* points, const ScanPoses* poses) {
  const ScanStore store(store_path, {.read_only = true});
  std::set<std::int64_t> done = parse_ids(grid.meta("integrated_scans"), "the voxel grid");
  std::vector<ScanInfo> pending;
  std::uint64_t total = 0;
  for (const ScanInfo& s : store.scans())
    if (!done.count(s.id)) {
      pending.push_back(s);
      total += s.point_count;
    }
  if (ctx) ctx->set_total(total);
  std::vector<std::int64_t> ids;
  for (const ScanInfo& s : pending) {
    const Eigen::Isometry3f T = pose_of(s, poses).cast<float>();
    const Eigen::Vector3d origin = pose_of(s, poses).translation();
    // Each chunk's rays are independent of the others', so the scan streams.
    store.for_each_chunk(s.id, [&](std::uint32_t, const PointCloud& chunk) {
      if (ctx) ctx->throw_if_cancelled();
      PointCloud world;
      world.reserve(chunk.size(), false, false);
      for (std::size_t i = 0; i < chunk.size(); ++i) {
        const Eigen::Vector3f p = T * chunk.point(i);
        world.x.push_back(p.x());
        world.y.push_back(p.y());
        world.z.push_back(p.z());
      }
      mapping::integrate_scan(grid, world, origin, config, [ctx] { return ctx && ctx->cancelled(); });
      if (ctx) ctx->add_done(chunk.size());
      if (points) *points += chunk.size();
    });
    done.insert(s.id);
    ids.push_back(s.id);
  }
  grid.set_meta("integrated_scans", format_ids(done));
  return ids;
}

IntegrateResult integrate(Engine& engine, const IntegrateRequest& request, const RunOptions& options) {
  const mapping::IntegrateConfig config{.max_range = request.max_range};
  config.validate();
  if (!std::filesystem::exists(request.store_path))
    throw bad_input("no such scan store", {.file = request.store_path});
  auto grid = std::make_shared<mapping::VoxelGrid>(request.voxel_size);
  IntegrateResult result;
  JobGraph graph;
  const JobId load = graph.add("load grid", ResourceClass::io, {}, [&](JobContext&) {
    if (!std::filesystem::exists(request.grid_path)) return;
    *grid = mapping::VoxelGrid::load(request.grid_path);
    parse_ids(grid->meta("integrated_scans"), request.grid_path);
    if (grid->voxel_size() != request.voxel_size)
      throw bad_input("the grid has voxel size " + std::to_string(grid->voxel_size()) + " m, not the requested " +
                          std::to_string(request.voxel_size) + " m",
                      {.file = request.grid_path});
  });
  const JobId run = graph.add("integrate scans", ResourceClass::cpu, {load}, [&](JobContext& ctx) {
    result.already = ScanStore(request.store_path, {.read_only = true}).scans().size();
    result.integrated = integrate_store(*grid, request.store_path, config, &ctx, &result.points);
    result.already -= result.integrated.size();
  });
  graph.add("save grid", ResourceClass::io, {run}, [&](JobContext&) {
    grid->set_meta("max_range", std::to_string(request.max_range));
    grid->save(request.grid_path);
    result.empty = grid->count(mapping::VoxelState::empty);
    result.occupied = grid->count(mapping::VoxelState::occupied);
  });
  result.report = engine.run(graph, options);
  result.report.rethrow_if_failed();
  return result;
}

}  // namespace vantage::jobs
