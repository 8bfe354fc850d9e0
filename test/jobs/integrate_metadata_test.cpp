// Issue 17: an existing voxel grid is outside bytes. Its "integrated_scans" metadata
// was parsed with std::stoll (std::invalid_argument, exit 1); a damaged list is now a
// BadInput naming the grid file and the key, and `vantage integrate` exits 2.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "vantage/engine/engine.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/jobs/integrate_job.hpp"
#include "vantage/mapping/voxel_grid.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::jobs {
namespace {

TEST(IntegrateJob, DamagedIntegratedScansMetadataNamesTheGridAndKey) {
  test::TempDir dir;
  const std::string store = dir.file("s.vantage"), grid = dir.file("v.vdb");
  {
    ScanStore s(store, {.create_if_missing = true});
    PointCloud c;
    for (int i = 0; i < 10; ++i) {
      c.x.push_back(static_cast<float>(i));
      c.y.push_back(1.f);
      c.z.push_back(0.5f);
    }
    s.add_scan({.name = "a"}, c);
  }
  for (const char* damaged : {"1,x", "1e3", "2,,3", "-4", "99999999999999999999"}) {
    mapping::VoxelGrid g(1.0);
    g.set_meta("integrated_scans", damaged);
    g.save(grid);
    Engine engine({.threads = 1});
    try {
      integrate(engine, {.store_path = store, .grid_path = grid, .voxel_size = 1.0});
      ADD_FAILURE() << damaged;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
      EXPECT_NE(std::string(e.what()).find(grid + ": damaged grid metadata 'integrated_scans'"), std::string::npos)
          << e.what();
    }
    const test::CommandResult r = test::run_vantage("integrate '" + store + "' --voxel 1 -o '" + grid + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("damaged grid metadata 'integrated_scans'"), std::string::npos) << r.err;
  }
  mapping::VoxelGrid g(1.0);
  g.set_meta("integrated_scans", "1");
  g.save(grid);
  Engine engine({.threads = 1});
  EXPECT_TRUE(integrate(engine, {.store_path = store, .grid_path = grid, .voxel_size = 1.0}).integrated.empty());
}

}  // namespace
}  // namespace vantage::jobs
