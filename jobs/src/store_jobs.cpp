#include "vantage/jobs/store_jobs.hpp"

#include "vantage/storage/point_io.hpp"

namespace vantage::jobs {

namespace {
void transform_in_place(PointCloud& c, const Pose& T) {
  const Eigen::Matrix3f R = T.rotation().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f p = R * c.point(i) + t;
    c.x[i] = p.x();
    c.y[i] = p.y();
    c.z[i] = p.z();
    if (c.has_normals()) {
      const Eigen::Vector3f n = R * c.normal(i);
      c.nx[i] = n.x();
      c.ny[i] = n.y();
      c.nz[i] = n.z();
    }
  }
}
}  // namespace

std::uint64_t export_scan(Engine& engine, const ExportRequest& request, const RunOptions& options) {
  const PointFormat format = point_format_from_path(request.out_path);
  std::uint64_t written = 0;
  JobGraph graph;
  graph.add("export scan " + std::to_string(request.scan_id), ResourceClass::io, {},
            [&](JobContext& ctx) {
              ScanStore store(request.store_path, {.read_only = true});
              const ScanInfo info = store.scan(request.scan_id);
              const Pose T = info.T_world_scan_registered.value_or(info.meta.T_world_scan);
              ctx.set_total(info.point_count);
              PointFileWriter writer(request.out_path, format, info.point_count,
                                     info.has_intensity, info.has_normals,
                                     {.binary = !request.ascii});
              store.for_each_chunk(request.scan_id, [&](std::uint32_t, const PointCloud& chunk) {
                ctx.throw_if_cancelled();
                if (request.frame == ExportFrame::world) {
                  PointCloud moved = chunk;
                  transform_in_place(moved, T);
                  writer.append(moved);
                } else {
                  writer.append(chunk);
                }
                ctx.add_done(chunk.size());
              });
              writer.commit();
              written = info.point_count;
            });
  engine.run(graph, options).rethrow_if_failed();
  return written;
}

StoreCheckReport check_store(Engine& engine, const std::string& store_path,
                             const RunOptions& options) {
  StoreCheckReport report;
  JobGraph graph;
  graph.add("check store", ResourceClass::io, {}, [&](JobContext& ctx) {
    ScanStore store(store_path, {.read_only = true});
    std::uint64_t reported = 0;
    report = store.check([&](std::uint64_t done, std::uint64_t total) {
      ctx.throw_if_cancelled();
      ctx.set_total(total);
      ctx.add_done(done - reported);
      reported = done;
    });
  });
  engine.run(graph, options).rethrow_if_failed();
  return report;
}

}  // namespace vantage::jobs
