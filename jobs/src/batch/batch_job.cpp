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

namespace {

// One run of the pipeline: its state, and one method per step of batch_job.hpp.
class BatchRun {
 public:
  explicit BatchRun(const BatchRequest& req)
      : req_(req), config_(req.config), mesh_voxel_(req.mesh_voxel), grid_voxel_(req.grid_voxel),
        tmp_(fs::path(req.out_dir) / (".batch-tmp-" + std::to_string(::getpid()))) {
    result.rank = ranks_.rank();
    result.ranks = ranks_.size();
  }

  BatchJobResult result;
  const fs::path& tmp() const { return tmp_; }
  const batch::Ranks& ranks() const { return ranks_; }

  /// Runs `body` as step `phase`, timed.
  template <class F>
  void timed(const char* phase, F&& body) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    result.phase_s[phase] = seconds_since(t0);
  }
  /// The same for a step every rank takes part in: under mpirun a failure is held
  /// (rank_error_) until the ranks agree, so that no rank waits forever for one that
  /// threw; the steps after a held failure are skipped.
  template <class F>
  void collective(const char* phase, F&& body) {
    try {
      if (rank_error_.empty()) timed(phase, body);
    } catch (const std::exception& e) {
      if (!ranks_.distributed()) throw;
      rank_error_ = batch::held(e);
    }
  }
  void agree(const char* what) {
    if (ranks_.distributed()) ranks_.agree(what, rank_error_);
  }

  // The store's scans table, the map and truth files, and the data's scale: every rank.
  void index_store() {
    if (!fs::is_regular_file(req_.store_path)) throw bad_input("no such scan store", {.file = req_.store_path});
    if (ranks_.root()) {
      try {
        fs::create_directories(req_.out_dir);
      } catch (const fs::filesystem_error& e) {
        throw bad_input(std::string("cannot create the output folder: ") + e.code().message(), {.file = req_.out_dir});
      }
    }
    if (!req_.map_path.empty()) map_ = read_site_map(req_.map_path);
    if (!req_.truth_path.empty()) truth_ = read_truth(req_.truth_path);
    const ScanStore store(req_.store_path, {.read_only = true});
    infos_ = store.scans();
    if (infos_.empty()) throw bad_input("the store has no scans to reconstruct", {.file = req_.store_path});
    for (const auto& info : infos_) {
      if (info.point_count == 0) throw bad_input("the scan has no points", {.file = req_.store_path, .scan = info.id});
      registration::ScanInput s;
      s.id = info.id;
      s.T_world_scan = info.meta.T_world_scan;
      s.covariance = info.meta.covariance;
      scans_.push_back(std::move(s));
      initial_.push_back(info.meta.T_world_scan);
      boxes_.push_back(info.bbox);
      result.ids.push_back(info.id);
      result.points += info.point_count;
    }
    if (req_.scale_to_data) {
      result.scale = registration::scale_of_store(store, infos_);
      config_ = registration::scaled(req_.config, result.scale);
      if (req_.pair_distance_set) config_.max_pair_distance = req_.config.max_pair_distance;
      if (req_.prior_sigma_set) config_.graph.default_translation_sigma = req_.config.graph.default_translation_sigma;
      mesh_voxel_ *= result.scale.factor;
      grid_voxel_ *= result.scale.factor;
    }
    config_json_ = batch::config_key(config_, mesh_voxel_, grid_voxel_, req_.cloud_voxel);
    if (req_.incremental) {
      const std::string last = (fs::path(req_.out_dir) / "batch.json").string();
      earlier_ = batch::read_earlier(last);
      if (earlier_ && earlier_->config != config_json_)
        throw bad_input("the last run here used other settings (batch.json's \"config\"); run without "
                        "--incremental, or into another folder",
                        {.file = last});
    }
  }

  // The candidate pairs; with --incremental those the last run registered keep its link;
  // this rank's share of the others (batch_ranks.hpp: assign_pairs).
  void choose_pairs() {
    pairs_ = registration::candidate_pairs(initial_, boxes_, config_);
    pair_results_.assign(pairs_.size(), {});
    std::vector<std::size_t> to_register;
    for (std::size_t k = 0; k < pairs_.size(); ++k)
      if (!reuse_earlier_link(k)) to_register.push_back(k);
    std::vector<registration::ScanPair> pairs;
    for (std::size_t k : to_register) pairs.push_back(pairs_[k]);
    std::vector<std::uint64_t> points;
    for (const auto& info : infos_) points.push_back(info.point_count);
    const auto shares = batch::assign_pairs(pairs, points, ranks_.size());
    for (std::size_t c : shares[static_cast<std::size_t>(ranks_.rank())]) mine_.push_back(to_register[c]);
  }

  // Each scan this rank's pairs need (every scan in one process without --incremental, as
  // the submap pass may want any), read, prepared, and its raw points dropped.
  void preprocess(JobContext& ctx) {
    std::vector<std::size_t> needed;
    if (!ranks_.distributed() && !earlier_) {
      needed.resize(infos_.size());
      std::iota(needed.begin(), needed.end(), std::size_t{0});
    } else {
      std::vector<bool> in(infos_.size(), false);
      for (std::size_t k : mine_) in[pairs_[k].first] = in[pairs_[k].second] = true;
      for (std::size_t i = 0; i < in.size(); ++i)
        if (in[i]) needed.push_back(i);
    }
    prepared_.resize(infos_.size());
    prepare(needed, ctx);
  }

  void register_my_pairs(JobContext& ctx) {
    ctx.set_total(mine_.size());
    std::vector<registration::ScanPair> subset;
    for (std::size_t k : mine_) subset.push_back(pairs_[k]);
    auto done = registration::register_pairs(prepared_, initial_, subset, config_.icp, [&ctx] {
      ctx.add_done(1);
      ctx.throw_if_cancelled();
    });
    for (std::size_t c = 0; c < mine_.size(); ++c) pair_results_[mine_[c]] = std::move(done[c]);
  }

  // Under mpirun: every rank's links, on every rank, in pair order.
  void gather_links() {
    if (!ranks_.distributed()) return;
    for (const std::string& bytes : ranks_.all_gather(batch::encode_pairs(mine_, pair_results_)))
      batch::decode_pairs(bytes, pair_results_);
  }

  void solve(JobContext& ctx) {
    if (std::any_of(prepared_.begin(), prepared_.end(), [](const auto& p) { return p.levels() == 0; })) {
      // The submap pass needs the levels of scans this rank did not prepare (under mpirun,
      // or with --incremental): prepared here only when a first solve leaves it work.
      if (!registration::submap_candidates(registration::solve_batch(scans_, pair_results_, config_), config_).empty()) {
        std::vector<std::size_t> missing;
        for (std::size_t i = 0; i < prepared_.size(); ++i)
          if (prepared_[i].levels() == 0) missing.push_back(i);
        prepare(missing, ctx);
      }
    }
    result.batch = registration::solve_with_submaps(scans_, prepared_, std::move(pair_results_), config_,
                                                    [&ctx] { ctx.throw_if_cancelled(); });
    prepared_.clear();  // the levels and trees are no longer needed
    result.links = batch::classify_links(result.batch);
    for (std::size_t i = 0; i < scans_.size(); ++i) result.scans.push_back(scan_result(i));
  }

  void merge(JobContext& ctx) {
    mapping::TsdfConfig tsdf;
    tsdf.voxel_size = mesh_voxel_;
    tsdf.range_reference *= result.scale.factor;
    mapping::TsdfVolume volume(tsdf);
    mapping::VoxelDownsampler merged(req_.cloud_voxel > 0 ? req_.cloud_voxel : mesh_voxel_);
    integrate_store_tsdf(volume, req_.store_path, &ctx, &merged, &final_poses_);
    mesh_ = volume.extract_mesh({});
    if (mesh_.empty())
      throw bad_input("the scans give no surface to mesh (" + std::to_string(volume.voxel_count()) +
                          " voxels observed): try a larger --mesh-voxel",
                      {.file = req_.store_path});
    cloud_ = merged.cloud();
    grid_ = mapping::VoxelGrid(grid_voxel_);
    integrate_store(grid_, req_.store_path, {}, &ctx, nullptr, &final_poses_);
    result.mesh_vertices = mesh_.vertices.size();
    result.mesh_triangles = mesh_.triangles.size();
    result.cloud_points = cloud_.size();
    result.grid_occupied = grid_.count(mapping::VoxelState::occupied);
    result.grid_empty = grid_.count(mapping::VoxelState::empty);
  }

  // Every output to a temporary folder in OUTDIR, then into place one rename each.
  void write_outputs() {
    fs::create_directories(tmp_);
    result.outputs = {{"model", "model.ply"}, {"cloud", "cloud.ply"}, {"voxels", "voxels.vdb"},
                      {"report", "report.html"}, {"batch", "batch.json"}};
    mapping::write_mesh_ply((tmp_ / "model.ply").string(), mesh_);
    write_points((tmp_ / "cloud.ply").string(), cloud_);
    grid_.save((tmp_ / "voxels.vdb").string());
    std::vector<std::string> names;
    std::vector<Point2> positions;
    for (const auto& info : infos_) names.push_back(info.meta.name);
    for (const Pose& T : result.batch.T_world_scan) positions.push_back(T.translation().head<2>());
    write_file_atomically((tmp_ / "report.html").string(),
                          batch::batch_html(req_, result, map_ ? &*map_ : nullptr, positions));
    write_file_atomically((tmp_ / "batch.json").string(),
                          batch::batch_json(req_, result, names, initial_, config_json_));
    // The JSON last: a folder with a batch.json holds the rest of its run.
    for (const char* f : {"model.ply", "cloud.ply", "voxels.vdb", "report.html", "batch.json"})
      fs::rename(tmp_ / f, fs::path(req_.out_dir) / f);
    fs::remove(tmp_);
  }

 private:
  // With --incremental, a pair of two scans the last run had, at the same initial poses,
  // keeps its link: ICP is deterministic, so a full run would compute the same again.
  bool reuse_earlier_link(std::size_t k) {
    if (!earlier_) return false;
    const auto [i, j] = pairs_[k];
    const auto link = earlier_->links.find({infos_[i].id, infos_[j].id});
    const auto a = earlier_->initial.find(infos_[i].id), b = earlier_->initial.find(infos_[j].id);
    if (link == earlier_->links.end() || a == earlier_->initial.end() || b == earlier_->initial.end() ||
        a->second != pose_to_row_major(initial_[i]) || b->second != pose_to_row_major(initial_[j]))
      return false;
    pair_results_[k] = link->second;
    pair_results_[k].target = i;
    pair_results_[k].source = j;
    ++result.reused_links;
    return true;
  }

  // Each scan read by a store handle of its own (SQLite: one connection per thread).
  void prepare(const std::vector<std::size_t>& which, JobContext& ctx) {
    ctx.set_total(which.size());
    tbb::parallel_for(std::size_t{0}, which.size(), [&](std::size_t c) {
      if (ctx.cancelled()) return;
      const std::size_t i = which[c];
      const ScanStore store(req_.store_path, {.read_only = true});
      prepared_[i] = registration::PreparedCloud(store.read_scan(infos_[i].id), config_.icp);
      ctx.add_done(1);
    });
    ctx.throw_if_cancelled();
  }

  BatchScanResult scan_result(std::size_t i) {
    const Pose& T = result.batch.T_world_scan[i];
    final_poses_[scans_[i].id] = T;
    BatchScanResult s;
    s.id = scans_[i].id;
    s.name = infos_[i].meta.name;
    s.change_m = (T.translation() - initial_[i].translation()).norm();
    s.change_deg = angle_deg(T, initial_[i]);
    if (const auto it = truth_.find(s.id); it != truth_.end()) {
      s.has_truth = true;
      s.error_m = (T.translation() - it->second.translation()).norm();
      s.error_deg = angle_deg(T, it->second);
    }
    return s;
  }

  const BatchRequest& req_;
  const batch::Ranks& ranks_ = batch::Ranks::world();
  registration::BatchConfig config_;
  double mesh_voxel_, grid_voxel_;
  const fs::path tmp_;
  std::string rank_error_;         // a distributed step's failure, held until the ranks agree
  nlohmann::json config_json_;     // the effective settings (batch.json's "config")
  std::optional<batch::Earlier> earlier_;  // the last run in OUTDIR, with --incremental
  std::optional<SiteMap> map_;
  ScanPoses truth_, final_poses_;
  std::vector<ScanInfo> infos_;
  std::vector<registration::ScanInput> scans_;  // ids, poses, covariances: no points
  std::vector<Pose> initial_;                   // the scans' initial poses
  std::vector<BoundingBox> boxes_;
  std::vector<registration::PreparedCloud> prepared_;
  std::vector<registration::ScanPair> pairs_;
  std::vector<registration::PairResult> pair_results_;
  std::vector<std::size_t> mine_;  // this rank's pairs
  mapping::Mesh mesh_;
  PointCloud cloud_;
  mapping::VoxelGrid grid_{1.0};
};

}  // namespace

BatchJobResult run_batch(Engine& engine, const BatchRequest& req, const RunOptions& options) {
  req.validate();
  if (fs::exists(req.out_dir) && !fs::is_directory(req.out_dir))
    throw bad_input("the output is a file, not a folder", {.file = req.out_dir});
  BatchRun run(req);
  const bool root = run.ranks().root();
  // Under mpirun each rank prepares and registers its share of the pairs; the links are
  // gathered in pair order on every rank and rank 0 does the rest (batch_ranks.hpp).
  JobGraph g;
  const JobId index = g.add("index", ResourceClass::io, {}, [&](JobContext&) {
    run.collective("index", [&] { run.index_store(); });
    run.agree("index");
  });
  const JobId pair = g.add("pairs", ResourceClass::cpu, {index}, [&](JobContext&) {
    run.collective("pairs", [&] { run.choose_pairs(); });
  });
  const JobId prep = g.add("preprocess", ResourceClass::cpu, {pair}, [&](JobContext& ctx) {
    run.collective("preprocess", [&] { run.preprocess(ctx); });
  });
  const JobId icp = g.add("pairwise ICP", ResourceClass::cpu, {prep}, [&](JobContext& ctx) {
    run.collective("pairwise ICP", [&] { run.register_my_pairs(ctx); });
    run.agree("preprocess and pairwise ICP");
    run.gather_links();
  });
  const JobId graph = g.add("pose graph", ResourceClass::cpu, {icp}, [&](JobContext& ctx) {
    if (root) run.timed("pose graph", [&] { run.solve(ctx); });
  });
  const JobId merge = g.add("merge", ResourceClass::cpu, {graph}, [&](JobContext& ctx) {
    if (root) run.timed("merge", [&] { run.merge(ctx); });
  });
  g.add("report", ResourceClass::io, {merge}, [&](JobContext&) {
    if (root) run.timed("report", [&] { run.write_outputs(); });
  });
  run.result.report = engine.run(g, options);
  if (!run.result.report.ok()) {
    std::error_code ec;
    fs::remove_all(run.tmp(), ec);
  }
  run.result.report.rethrow_if_failed();
  return std::move(run.result);
}

}  // namespace vantage::jobs
