// vantage batch (batch_job.hpp): the store to one registered model as a graph of jobs.
#include "vantage/jobs/batch_job.hpp"

#include <tbb/parallel_for.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>

#include "batch_parts.hpp"
#include "batch_ranks.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/integrate_job.hpp"
#include "vantage/jobs/model_job.hpp"
#include "vantage/mapping/mesh.hpp"
#include "vantage/mapping/voxel_grid.hpp"
#include "vantage/storage/atomic_file.hpp"
#include "vantage/storage/json_limits.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/scan_store.hpp"
#include "vantage/storage/site_map_io.hpp"

namespace vantage::jobs {

namespace fs = std::filesystem;

namespace {

void require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw bad_input("batch: " + field + " must be " + rule);
}

// The true poses of a `vantage sim survey` truth file, by scan id.
ScanPoses read_truth(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw bad_input("cannot read the truth file", {.file = path});
  std::stringstream ss;
  ss << in.rdbuf();
  ScanPoses out;
  const std::string text = ss.str();
  check_json_depth(text, path);
  try {
    const auto j = nlohmann::json::parse(text);
    for (const auto& s : j.at("scans")) {
      std::array<double, 16> m{};
      const auto& t = s.at("T_world_scan_true");
      if (!t.is_array() || t.size() != 16) throw bad_input("T_world_scan_true must hold 16 numbers", {.file = path});
      for (std::size_t k = 0; k < 16; ++k) m[k] = t.at(k).get<double>();
      out[batch::whole(s.at("id"), 1, INT64_MAX, "a scan's id", path)] = pose_from_row_major(m);
    }
  } catch (const nlohmann::json::exception& e) {
    throw bad_input(std::string("not a truth file of `vantage sim survey`: ") + e.what(), {.file = path});
  }
  return out;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double angle_deg(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180 / M_PI;
}

}  // namespace

void BatchRequest::validate() const {
  config.validate();
  require(std::isfinite(mesh_voxel) && mesh_voxel > 0, "mesh_voxel", "> 0 metres");
  require(std::isfinite(cloud_voxel) && cloud_voxel >= 0, "cloud_voxel", ">= 0 metres");
  require(std::isfinite(grid_voxel) && grid_voxel > 0, "grid_voxel", "> 0 metres");
  if (out_dir.empty()) throw bad_input("batch: no output folder (-o)");
}

BatchRanks batch_ranks() {
  const auto& r = batch::Ranks::world();
  return {r.rank(), r.size()};
}

BatchJobResult run_batch(Engine& engine, const BatchRequest& req, const RunOptions& options) {
  req.validate();
  if (fs::exists(req.out_dir) && !fs::is_directory(req.out_dir))
    throw bad_input("the output is a file, not a folder", {.file = req.out_dir});
  BatchJobResult result;
  registration::BatchConfig config = req.config;
  double mesh_voxel = req.mesh_voxel, grid_voxel = req.grid_voxel;
  std::vector<ScanInfo> infos;
  std::vector<registration::ScanInput> scans;  // ids, poses, covariances: no points
  std::vector<BoundingBox> boxes;
  std::vector<registration::PreparedCloud> prepared;
  std::vector<registration::ScanPair> pairs;
  std::vector<registration::PairResult> pair_results;
  const batch::Ranks& ranks = batch::Ranks::world();
  std::vector<std::size_t> mine;  // this rank's pairs
  std::string rank_error;         // a distributed step's failure, held until the ranks agree
  nlohmann::json config_json;     // the effective settings (batch.json's "config")
  std::optional<batch::Earlier> earlier;  // the last run in OUTDIR, with --incremental
  result.rank = ranks.rank();
  result.ranks = ranks.size();
  std::optional<SiteMap> map;
  ScanPoses truth, final_poses;
  mapping::Mesh mesh;
  PointCloud cloud;
  auto grid = std::make_shared<mapping::VoxelGrid>(1.0);
  const fs::path tmp = fs::path(req.out_dir) / (".batch-tmp-" + std::to_string(::getpid()));
  // Each scan read by a store handle of its own (SQLite: one connection per thread),
  // prepared, and its raw points dropped.
  auto prepare = [&](const std::vector<std::size_t>& which, JobContext& ctx) {
    ctx.set_total(which.size());
    tbb::parallel_for(std::size_t{0}, which.size(), [&](std::size_t c) {
      if (ctx.cancelled()) return;
      const std::size_t i = which[c];
      const ScanStore store(req.store_path, {.read_only = true});
      prepared[i] = registration::PreparedCloud(store.read_scan(infos[i].id), config.icp);
      ctx.add_done(1);
    });
    ctx.throw_if_cancelled();
  };
  auto timed = [&result](const char* phase, auto&& body) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    result.phase_s[phase] = seconds_since(t0);
  };

  // The store's scans table, the map and truth files, and the data's scale: every rank.
  auto index_store = [&] {
    if (!fs::is_regular_file(req.store_path)) throw bad_input("no such scan store", {.file = req.store_path});
    if (ranks.root()) {
      try {
        fs::create_directories(req.out_dir);
      } catch (const fs::filesystem_error& e) {
        throw bad_input(std::string("cannot create the output folder: ") + e.code().message(), {.file = req.out_dir});
      }
    }
    if (!req.map_path.empty()) map = read_site_map(req.map_path);
    if (!req.truth_path.empty()) truth = read_truth(req.truth_path);
    const ScanStore store(req.store_path, {.read_only = true});
    infos = store.scans();
    if (infos.empty()) throw bad_input("the store has no scans to reconstruct", {.file = req.store_path});
    for (const auto& info : infos) {
      if (info.point_count == 0) throw bad_input("the scan has no points", {.file = req.store_path, .scan = info.id});
      registration::ScanInput s;
      s.id = info.id;
      s.T_world_scan = info.meta.T_world_scan;
      s.covariance = info.meta.covariance;
      scans.push_back(std::move(s));
      boxes.push_back(info.bbox);
      result.ids.push_back(info.id);
    }
    if (req.scale_to_data) {
      result.scale = registration::scale_of_store(store, infos);
      config = registration::scaled(req.config, result.scale);
      if (req.pair_distance_set) config.max_pair_distance = req.config.max_pair_distance;
      if (req.prior_sigma_set) config.graph.default_translation_sigma = req.config.graph.default_translation_sigma;
      mesh_voxel *= result.scale.factor;
      grid_voxel *= result.scale.factor;
    }
    config_json = batch::config_key(config, mesh_voxel, grid_voxel, req.cloud_voxel);
    if (req.incremental) {
      const std::string last = (fs::path(req.out_dir) / "batch.json").string();
      earlier = batch::read_earlier(last);
      if (earlier && earlier->config != config_json)
        throw bad_input("the last run here used other settings (batch.json's \"config\"); run without "
                        "--incremental, or into another folder",
                        {.file = last});
    }
  };

  JobGraph g;
  const JobId index = g.add("index", ResourceClass::io, {}, [&](JobContext&) {
    timed("index", [&] {
      try {
        index_store();
      } catch (const std::exception& e) {
        if (!ranks.distributed()) throw;
        rank_error = batch::held(e);
      }
      if (ranks.distributed()) ranks.agree("index", rank_error);
    });
  });
  // Under mpirun each rank prepares and registers its share of the pairs; their results
  // are gathered in pair order on every rank and rank 0 does the rest (batch_ranks.hpp).
  // A distributed step's failure is held until the ranks agree, so none waits forever.
  const JobId pair = g.add("pairs", ResourceClass::cpu, {index}, [&](JobContext&) {
    timed("pairs", [&] {
      std::vector<Pose> T;
      for (const auto& s : scans) T.push_back(s.T_world_scan);
      pairs = registration::candidate_pairs(T, boxes, config);
      pair_results.assign(pairs.size(), {});
      // With --incremental a pair of two scans the last run had, at the same initial
      // poses, keeps its link: ICP is deterministic, so a full run would compute it again.
      std::vector<std::size_t> todo;
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        const auto [i, j] = pairs[k];
        if (earlier) {
          const auto link = earlier->links.find({infos[i].id, infos[j].id});
          const auto a = earlier->initial.find(infos[i].id), b = earlier->initial.find(infos[j].id);
          if (link != earlier->links.end() && a != earlier->initial.end() && b != earlier->initial.end() &&
              a->second == pose_to_row_major(infos[i].meta.T_world_scan) &&
              b->second == pose_to_row_major(infos[j].meta.T_world_scan)) {
            pair_results[k] = link->second;
            pair_results[k].target = i;
            pair_results[k].source = j;
            ++result.reused_links;
            continue;
          }
        }
        todo.push_back(k);
      }
      std::vector<registration::ScanPair> todo_pairs;
      for (std::size_t k : todo) todo_pairs.push_back(pairs[k]);
      std::vector<std::uint64_t> points;
      for (const auto& info : infos) points.push_back(info.point_count);
      const auto shares = batch::assign_pairs(todo_pairs, points, ranks.size());
      for (std::size_t c : shares[static_cast<std::size_t>(ranks.rank())]) mine.push_back(todo[c]);
    });
  });
  const JobId prep = g.add("preprocess", ResourceClass::cpu, {pair}, [&](JobContext& ctx) {
    timed("preprocess", [&] {
      std::vector<std::size_t> needed;
      if (!ranks.distributed() && !earlier) {
        needed.resize(infos.size());
        std::iota(needed.begin(), needed.end(), std::size_t{0});
      } else {
        std::vector<bool> in(infos.size(), false);
        for (std::size_t k : mine) in[pairs[k].first] = in[pairs[k].second] = true;
        for (std::size_t i = 0; i < in.size(); ++i)
          if (in[i]) needed.push_back(i);
      }
      prepared.resize(infos.size());
      try {
        prepare(needed, ctx);
      } catch (const std::exception& e) {
        if (!ranks.distributed()) throw;
        rank_error = batch::held(e);
      }
      for (const auto& info : infos) result.points += info.point_count;
    });
  });
  const JobId icp = g.add("pairwise ICP", ResourceClass::cpu, {prep}, [&](JobContext& ctx) {
    timed("pairwise ICP", [&] {
      ctx.set_total(mine.size());
      std::vector<Pose> T;
      for (const auto& s : scans) T.push_back(s.T_world_scan);
      std::vector<registration::ScanPair> subset;
      for (std::size_t k : mine) subset.push_back(pairs[k]);
      try {
        if (rank_error.empty()) {
          auto done = registration::register_pairs(prepared, T, subset, config.icp, [&ctx] {
            ctx.add_done(1);
            ctx.throw_if_cancelled();
          });
          for (std::size_t c = 0; c < mine.size(); ++c) pair_results[mine[c]] = std::move(done[c]);
        }
      } catch (const std::exception& e) {
        if (!ranks.distributed()) throw;
        rank_error = batch::held(e);
      }
      if (!ranks.distributed()) return;
      ranks.agree("preprocess and pairwise ICP", rank_error);
      for (const std::string& bytes : ranks.all_gather(batch::encode_pairs(mine, pair_results)))
        batch::decode_pairs(bytes, pair_results);
    });
  });
  const JobId graph = g.add("pose graph", ResourceClass::cpu, {icp}, [&](JobContext& ctx) {
    if (!ranks.root()) return;
    timed("pose graph", [&] {
      if (std::any_of(prepared.begin(), prepared.end(), [](const auto& p) { return p.levels() == 0; })) {
        // The submap pass needs the levels of scans this rank did not prepare (under
        // mpirun, or with --incremental): prepared here only when a first solve leaves a
        // scan unregistered or on an island.
        const auto first = registration::solve_batch(scans, pair_results, config);
        const bool lone = std::any_of(first.quality.begin(), first.quality.end(),
                                      [](const RegistrationQuality& q) { return q.status != RegistrationStatus::registered; }) ||
                          std::any_of(first.group.begin(), first.group.end(), [](int g) { return g != 0; });
        if (lone) {
          std::vector<std::size_t> missing;
          for (std::size_t i = 0; i < prepared.size(); ++i)
            if (prepared[i].levels() == 0) missing.push_back(i);
          prepare(missing, ctx);
        }
      }
      result.batch = registration::solve_with_submaps(scans, prepared, std::move(pair_results), config,
                                                      [&ctx] { ctx.throw_if_cancelled(); });
      prepared.clear();  // the levels and trees are no longer needed
      result.links = batch::classify_links(result.batch);
      for (std::size_t i = 0; i < scans.size(); ++i) {
        const Pose& T = result.batch.T_world_scan[i];
        final_poses[scans[i].id] = T;
        BatchScanResult s;
        s.id = scans[i].id;
        s.name = infos[i].meta.name;
        s.change_m = (T.translation() - scans[i].T_world_scan.translation()).norm();
        s.change_deg = angle_deg(T, scans[i].T_world_scan);
        if (const auto it = truth.find(s.id); it != truth.end()) {
          s.has_truth = true;
          s.error_m = (T.translation() - it->second.translation()).norm();
          s.error_deg = angle_deg(T, it->second);
        }
        result.scans.push_back(s);
      }
    });
  });
  const JobId merge = g.add("merge", ResourceClass::cpu, {graph}, [&](JobContext& ctx) {
    if (!ranks.root()) return;
    timed("merge", [&] {
      mapping::TsdfConfig tsdf;
      tsdf.voxel_size = mesh_voxel;
      tsdf.range_reference *= result.scale.factor;
      mapping::TsdfVolume volume(tsdf);
      mapping::VoxelDownsampler merged(req.cloud_voxel > 0 ? req.cloud_voxel : mesh_voxel);
      integrate_store_tsdf(volume, req.store_path, &ctx, &merged, &final_poses);
      mesh = volume.extract_mesh({});
      if (mesh.empty())
        throw bad_input("the scans give no surface to mesh (" + std::to_string(volume.voxel_count()) +
                            " voxels observed): try a larger --mesh-voxel",
                        {.file = req.store_path});
      cloud = merged.cloud();
      *grid = mapping::VoxelGrid(grid_voxel);
      integrate_store(*grid, req.store_path, {}, &ctx, nullptr, &final_poses);
      result.mesh_vertices = mesh.vertices.size();
      result.mesh_triangles = mesh.triangles.size();
      result.cloud_points = cloud.size();
      result.grid_occupied = grid->count(mapping::VoxelState::occupied);
      result.grid_empty = grid->count(mapping::VoxelState::empty);
    });
  });
  g.add("report", ResourceClass::io, {merge}, [&](JobContext&) {
    if (!ranks.root()) return;
    const auto t0 = std::chrono::steady_clock::now();
    fs::create_directories(tmp);
    result.outputs = {{"model", "model.ply"}, {"cloud", "cloud.ply"}, {"voxels", "voxels.vdb"},
                      {"report", "report.html"}, {"batch", "batch.json"}};
    mapping::write_mesh_ply((tmp / "model.ply").string(), mesh);
    write_points((tmp / "cloud.ply").string(), cloud);
    grid->save((tmp / "voxels.vdb").string());
    std::vector<std::string> names;
    std::vector<Point2> positions;
    for (const auto& info : infos) names.push_back(info.meta.name);
    for (const auto& s : scans) positions.push_back(final_poses[s.id].translation().head<2>());
    result.phase_s["report"] = seconds_since(t0);
    write_file_atomically((tmp / "report.html").string(),
                          batch::batch_html(req, result, map ? &*map : nullptr, positions));
    std::vector<Pose> initial;
    for (const auto& s : scans) initial.push_back(s.T_world_scan);
    write_file_atomically((tmp / "batch.json").string(), batch::batch_json(req, result, names, initial, config_json));
    // Into place: the files one by one, each by a rename (atomic), the JSON last.
    for (const char* f : {"model.ply", "cloud.ply", "voxels.vdb", "report.html", "batch.json"})
      fs::rename(tmp / f, fs::path(req.out_dir) / f);
    fs::remove(tmp);
  });
  result.report = engine.run(g, options);
  if (!result.report.ok()) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
  }
  result.report.rethrow_if_failed();
  return result;
}

}  // namespace vantage::jobs
