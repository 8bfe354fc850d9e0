// `vantage model` on a store of simulated scans: the mesh and the merged cloud lie on
// the scene's true surfaces, registered poses win over initial ones, results do not
// depend on --threads, and bad input exits 2 leaving nothing behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tsdf_sim_util.hpp"
#include "vantage/hw/surface_distance.hpp"
#include "vantage/mapping/mesh.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage {
namespace {

namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class ModelCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    scene_ = test::box_scene();
  }
  static void TearDownTestSuite() {
    delete dir_;
    scene_.reset();
  }
  // Three coarse scans at 1 cm noise; the last one's initial pose is 0.8 m off and its
  // registered pose is the truth.
  static std::string make_store() {
    const std::string path = dir_->file("site.vantage");
    if (fs::exists(path)) return path;
    ScanStore store(path, {.create_if_missing = true});
    const auto poses = test::box_scene_poses();
    for (std::size_t k = 0; k < 3; ++k) {
      const hw::ScanResult r = hw::simulate_scan(*scene_, poses[k], test::coarse_scan(0.01), 100 + k);
      ScanMetadata meta;
      meta.name = "scan " + std::to_string(k);
      meta.T_world_scan = poses[k];
      if (k == 2) meta.T_world_scan.translation() += Eigen::Vector3d(0.8, 0, 0);
      const std::int64_t id = store.add_scan(meta, r.cloud);
      if (k == 2) store.set_registered_pose(id, poses[k]);
    }
    return path;
  }
  static test::TempDir* dir_;
  static std::shared_ptr<hw::Scene> scene_;
};
test::TempDir* ModelCli::dir_ = nullptr;
std::shared_ptr<hw::Scene> ModelCli::scene_;

TEST_F(ModelCli, MeshAndCloudLieOnTheTrueSurfaces) {
  const std::string store = make_store();
  const std::string mesh_path = dir_->file("mesh.ply"), cloud_path = dir_->file("cloud.pcd");
  const auto r = test::run_vantage("model '" + store + "' -o '" + mesh_path + "' --points '" + cloud_path +
                                   "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const mapping::Mesh mesh = mapping::read_mesh_ply(mesh_path);
  EXPECT_EQ(j.at("vertices").get<std::size_t>(), mesh.vertices.size());
  EXPECT_EQ(j.at("triangles").get<std::size_t>(), mesh.triangles.size());
  EXPECT_EQ(j.at("scans").get<int>(), 3);
  EXPECT_DOUBLE_EQ(j.at("voxel").get<double>(), 0.05);
  EXPECT_GT(j.at("points").get<std::size_t>(), 100000u);
  EXPECT_GE(j.at("time_s").get<double>(), 0.0);
  ASSERT_GT(mesh.triangles.size(), 10000u);
  const hw::SurfaceDistance truth(*scene_);
  const hw::SurfaceError e = hw::mesh_surface_error(truth, mesh.vertices, mesh.triangles);
  EXPECT_LT(e.mean, 0.02);  // issue 7: within 2 cm (mean) at 1 cm range noise
  const PointCloud cloud = read_points(cloud_path).cloud;
  EXPECT_EQ(cloud.size(), j.at("cloud_points").get<std::size_t>());
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i < cloud.size(); ++i) pts.push_back(cloud.point(i));
  EXPECT_LT(hw::surface_error(truth, pts).mean, 0.02);
  EXPECT_FALSE(r.err.find("3 scan(s)") == std::string::npos) << r.err;
}

TEST_F(ModelCli, SameFilesAtOneAndTwoThreads) {
  const std::string store = make_store();
  const std::string a = dir_->file("a.ply"), b = dir_->file("b.ply");
  ASSERT_EQ(test::run_vantage("--threads 1 model '" + store + "' -o '" + a + "' --voxel 0.1").exit_code, 0);
  ASSERT_EQ(test::run_vantage("--threads 2 model '" + store + "' -o '" + b + "' --voxel 0.1").exit_code, 0);
  EXPECT_EQ(slurp(a), slurp(b));
}

void expect_bad(const std::string& args, const std::string& message, const std::string& must_not_exist) {
  const auto r = test::run_vantage(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
  EXPECT_FALSE(fs::exists(must_not_exist)) << must_not_exist;
}

TEST_F(ModelCli, BadInputExits2AndLeavesNothing) {
  const std::string store = make_store();
  const std::string out = dir_->file("bad.ply");
  expect_bad("model '" + dir_->file("none.vantage") + "' -o '" + out + "'", "no such scan store", out);
  {
    ScanStore empty(dir_->file("empty.vantage"), {.create_if_missing = true});
  }
  expect_bad("model '" + dir_->file("empty.vantage") + "' -o '" + out + "'", "no scans", out);
  expect_bad("model '" + store + "' -o '" + dir_->file("no/such/dir/m.ply") + "'", "no such folder",
             dir_->file("no"));
  expect_bad("model '" + store + "' -o '" + dir_->file("m.obj") + "'", ".ply", dir_->file("m.obj"));
  expect_bad("model '" + store + "' -o '" + out + "' --points '" + dir_->file("c.las") + "'", "c.las", out);
  expect_bad("model '" + store + "' -o '" + out + "' --voxel 0", "--voxel", out);
  // Every leftover (temporaries included) would show here.
  for (const auto& f : fs::directory_iterator(dir_->path()))
    EXPECT_EQ(f.path().string().find(".tmp"), std::string::npos) << f.path();
}

}  // namespace
}  // namespace vantage
