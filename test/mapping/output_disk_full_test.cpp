// A full disk under the mapping outputs (issue 17, section 4): the voxel grid (.vdb),
// the mesh (.ply) and a figure (.png), written beyond a soft RLIMIT_FSIZE in this
// process, each fail with a Runtime Error naming the file and saying "no space left on
// device", and leave no file behind. (OpenVDB's own file writer let a full disk pass
// and put a truncated grid in place.)
#include <gtest/gtest.h>

#include <filesystem>

#include "child_process.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/mapping/mesh.hpp"
#include "vantage/mapping/png_image.hpp"
#include "vantage/mapping/voxel_grid.hpp"

namespace vantage::mapping {
namespace {

namespace fs = std::filesystem;

/// The message of the Runtime Error `write` throws under a limit of `bytes`.
template <class F>
std::string disk_full_error(std::uintmax_t bytes, F&& write) {
  test::ScopedFileSizeLimit limit(bytes);
  try {
    write();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Runtime) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "the write did not fail";
  return "";
}

TEST(OutputDiskFull, TheVoxelsTheMeshAndAFigureNameTheFileAndLeaveNone) {
  test::TempDir dir;
  VoxelGrid grid(0.5);
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j)
      for (int k = 0; k < 20; ++k) grid.set({i * 3, j * 3, k * 3}, (i + j + k) % 2 ? VoxelState::empty : VoxelState::occupied);
  const std::string vdb = dir.file("voxels.vdb");
  grid.save(vdb);  // without the limit: it fits, and reads back
  const auto whole = fs::file_size(vdb);
  EXPECT_EQ(VoxelGrid::load(vdb).count(VoxelState::occupied), grid.count(VoxelState::occupied));
  fs::remove(vdb);
  EXPECT_EQ(disk_full_error(whole / 2, [&] { grid.save(vdb); }),
            vdb + ": no space left on device while writing the file (File too large)");

  Mesh mesh;
  for (int i = 0; i < 20000; ++i) {
    mesh.vertices.emplace_back(static_cast<float>(i), 0.0f, 0.0f);
    if (i >= 2) mesh.triangles.emplace_back(i - 2, i - 1, i);
  }
  const std::string ply = dir.file("model.ply");
  EXPECT_EQ(disk_full_error(100'000, [&] { write_mesh_ply(ply, mesh); }),
            ply + ": no space left on device while writing the file (File too large)");

  RgbImage image(512, 512);
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x) image.put(x, y, static_cast<std::uint32_t>(x * 2654435761u ^ y * 40503u));
  const std::string png = dir.file("step-01.png");
  EXPECT_EQ(disk_full_error(10'000, [&] { write_png(png, image); }),
            png + ": no space left on device while writing the file (File too large)");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 0);
}

}  // namespace
}  // namespace vantage::mapping
