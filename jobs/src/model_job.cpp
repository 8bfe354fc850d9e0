#include "vantage/jobs/model_job.hpp"

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include "vantage/engine/error.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {

namespace {

namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// Fails early (before minutes of integration) on an output that cannot be written: its
// folder must exist. write_file_atomically still reports anything else at the end.
void check_output(const std::string& path, const std::string& what) {
  const fs::path parent = fs::path(path).parent_path();
  if (fs::is_directory(path)) throw bad_input(what + " is a folder, not a file", {.file = path});
  if (!parent.empty() && !fs::is_directory(parent))
    throw bad_input(what + ": no such folder " + parent.string(), {.file = path});
}

}  // namespace

std::uint64_t integrate_store_tsdf(mapping::TsdfVolume& volume, const std::string& store_path, JobContext* ctx,
                                   mapping::VoxelDownsampler* merged, const ScanPoses* poses) {
  const ScanStore store(store_path, {.read_only = true});
  const std::vector<ScanInfo> scans = store.scans();
  std::uint64_t total = 0, done = 0;
  for (const ScanInfo& s : scans) total += s.point_count;
  if (ctx) ctx->set_total(total);
  for (const ScanInfo& s : scans) {
    const Pose T = pose_of(s, poses);
    const Eigen::Matrix3f R = T.linear().cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();
    // Chunks stream: a scan never has to be in memory at once. Each chunk's normals,
    // when the scan has none, are estimated from the chunk's own points (a chunk is a
    // run of consecutive columns, so only its two edges lose neighbours).
    store.for_each_chunk(s.id, [&](std::uint32_t, const PointCloud& chunk) {
      if (ctx) ctx->throw_if_cancelled();
      PointCloud world;
      world.reserve(chunk.size(), false, chunk.has_normals());
      for (std::size_t i = 0; i < chunk.size(); ++i) {
        const Eigen::Vector3f p = R * chunk.point(i) + t;
        world.x.push_back(p.x());
        world.y.push_back(p.y());
        world.z.push_back(p.z());
        if (chunk.has_normals()) {
          const Eigen::Vector3f n = R * chunk.normal(i);
          world.nx.push_back(n.x());
          world.ny.push_back(n.y());
          world.nz.push_back(n.z());
        }
      }
      volume.integrate(world, T.translation(), [ctx] { return ctx && ctx->cancelled(); });
      if (merged) merged->add(world);
      done += chunk.size();
      if (ctx) ctx->add_done(chunk.size());
    });
  }
  return done;
}

ModelResult build_model(Engine& engine, const ModelRequest& request, const RunOptions& options) {
  request.tsdf.validate();
  request.mesh.validate();
  if (!(request.points_voxel >= 0) || !std::isfinite(request.points_voxel))
    throw bad_input("the merged cloud's voxel size must be >= 0 metres (0 = the model's voxel size)");
  if (request.mesh_path.empty()) throw bad_input("no mesh output file given (-o)");
  if (lower_extension(request.mesh_path) != ".ply")
    throw bad_input("the mesh is written as PLY: the output file must end in .ply", {.file = request.mesh_path});
  check_output(request.mesh_path, "the mesh output");
  if (!request.points_path.empty()) {
    point_format_from_path(request.points_path);  // BadInput for an unknown extension
    check_output(request.points_path, "the point cloud output");
    if (fs::absolute(request.points_path).lexically_normal() == fs::absolute(request.mesh_path).lexically_normal())
      throw bad_input("the mesh and the point cloud would be the same file", {.file = request.mesh_path});
  }
  if (!fs::is_regular_file(request.store_path)) throw bad_input("no such scan store", {.file = request.store_path});

  ModelResult result;
  {
    const ScanStore store(request.store_path, {.read_only = true});
    const std::vector<ScanInfo> scans = store.scans();
    result.scans = scans.size();
    if (scans.empty()) throw bad_input("the store has no scans: nothing to model", {.file = request.store_path});
  }

  auto volume = std::make_shared<mapping::TsdfVolume>(request.tsdf);
  std::optional<mapping::VoxelDownsampler> merged;
  if (!request.points_path.empty())
    merged.emplace(request.points_voxel > 0 ? request.points_voxel : request.tsdf.voxel_size);
  mapping::Mesh mesh;
  PointCloud cloud;

  JobGraph graph;
  const JobId integrate = graph.add("integrate scans", ResourceClass::cpu, {}, [&](JobContext& ctx) {
    result.points_in = integrate_store_tsdf(*volume, request.store_path, &ctx, merged ? &*merged : nullptr);
    result.voxels = volume->voxel_count();
  });
  const JobId meshing = graph.add("mesh", ResourceClass::cpu, {integrate}, [&](JobContext& ctx) {
    ctx.throw_if_cancelled();
    mesh = volume->extract_mesh(request.mesh);
    if (mesh.empty())
      throw bad_input("the scans give no surface to mesh (" + std::to_string(result.points_in) + " points, " +
                          std::to_string(result.voxels) +
                          " voxels observed): try a larger --voxel or a lower --min-weight",
                      {.file = request.store_path});
    result.vertices = mesh.vertices.size();
    result.triangles = mesh.triangles.size();
    result.area = mesh.area();
    if (merged) cloud = merged->cloud();
    result.points_out = cloud.size();
  });
  graph.add("write", ResourceClass::io, {meshing}, [&](JobContext&) {
    if (!merged) {
      mapping::write_mesh_ply(request.mesh_path, mesh);
      return;
    }
    // Both outputs or neither, and an existing file is never damaged: the mesh goes to
    // a temporary beside its target and is renamed once the cloud is in place.
    const std::string tmp = request.mesh_path + ".model-tmp." + std::to_string(::getpid());
    try {
      mapping::write_mesh_ply(tmp, mesh);
      write_points(request.points_path, cloud);
      fs::rename(tmp, request.mesh_path);
    } catch (const fs::filesystem_error& e) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw bad_input(std::string("cannot put the mesh in place: ").append(e.code().message()),
                      {.file = request.mesh_path});
    } catch (...) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw;
    }
  });
  result.report = engine.run(graph, options);
  result.report.rethrow_if_failed();
  return result;
}

}  // namespace vantage::jobs
