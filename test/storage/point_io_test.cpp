// Point files: the shared real scans, roundtrips of every format and mode, and the
// streaming writer's all-or-nothing behaviour.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "point_io_test_support.hpp"
#include "test_support.hpp"

namespace vantage {
namespace {

using test::expect_same;
using test::random_cloud;
using test::throws_bad_input;
namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Names in `dir` (the temp files of a failed write must not be among them).
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  return out;
}

TEST(PointIoRealFiles, Bun000PlyAsciiWithRangeGrid) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, "registration/bunny/bun000.ply");
  const PointReadResult r = read_points(path);
  ASSERT_EQ(r.cloud.size(), 40256u);
  EXPECT_EQ(r.dropped, 0u);
  EXPECT_FALSE(r.cloud.has_intensity());
  EXPECT_FALSE(r.cloud.has_normals());
  // Lines 25 and 40280 of the file; the range_grid list element after them is skipped.
  EXPECT_EQ(r.cloud.point(0), Eigen::Vector3f(-0.06325f, 0.0359793f, 0.0420873f));
  EXPECT_EQ(r.cloud.point(40255), Eigen::Vector3f(-0.018f, 0.18794f, -0.0197253f));
}

TEST(PointIoRealFiles, Bun045Ply) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, "registration/bunny/bun045.ply");
  const PointReadResult r = read_points(path);
  ASSERT_EQ(r.cloud.size(), 40097u);
  EXPECT_EQ(r.cloud.point(0), Eigen::Vector3f(-0.0075f, 0.0342091f, 0.0703997f));
  EXPECT_EQ(r.cloud.point(40096), Eigen::Vector3f(0.0385f, 0.187639f, 0.0121749f));
}

TEST(PointIoRealFiles, Bun0PcdAsciiWithNormals) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, "registration/pcl/bun0.pcd");
  const PointReadResult r = read_points(path);
  ASSERT_EQ(r.cloud.size(), 397u);
  ASSERT_TRUE(r.cloud.has_normals());
  EXPECT_FALSE(r.cloud.has_intensity());
  EXPECT_EQ(r.cloud.point(0), Eigen::Vector3f(0.0054215998f, 0.11349f, 0.040748999f));
  EXPECT_EQ(r.cloud.normal(0), Eigen::Vector3f(-0.16884723f, -0.45159745f, -0.87609947f));
  EXPECT_EQ(r.cloud.point(396), Eigen::Vector3f(-0.077930003f, 0.17516001f, -0.044399999f));
  EXPECT_EQ(r.cloud.normal(396), Eigen::Vector3f(-0.18629308f, -0.85293317f, -0.48764735f));
}

TEST(PointIoRealFiles, Bun4PcdVersion05) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, "registration/pcl/bun4.pcd");
  const PointReadResult r = read_points(path);
  ASSERT_EQ(r.cloud.size(), 361u);
  EXPECT_FALSE(r.cloud.has_normals());
  EXPECT_EQ(r.cloud.point(0), Eigen::Vector3f(0.053026f, 0.11349f, 0.077131f));
  EXPECT_EQ(r.cloud.point(360), Eigen::Vector3f(-0.046917f, 0.080411f, 0.022365f));
}

TEST(PointIoRealFiles, Bun000SurvivesEveryFormat) {
  std::string path;
  VANTAGE_REQUIRE_SHARED(path, "registration/bunny/bun000.ply");
  const PointCloud bunny = read_points(path).cloud;
  test::TempDir dir;
  for (const char* name : {"b.ply", "b.pcd", "b.xyz"}) {
    for (const bool binary : {true, false}) {
      write_points(dir.file(name), bunny, {.binary = binary});
      expect_same(read_points(dir.file(name)).cloud, bunny);
    }
  }
}

// (format, binary, intensity, normals)
class PointIoRoundtrip
    : public ::testing::TestWithParam<std::tuple<const char*, bool, bool, bool>> {};

TEST_P(PointIoRoundtrip, ReadsBackTheSameFloats) {
  const auto [ext, binary, intensity, normals] = GetParam();
  test::TempDir dir;
  const std::string path = dir.file(std::string("cloud.") + ext);
  const PointCloud cloud = random_cloud(1000, intensity, normals);
  write_points(path, cloud, {.binary = binary});
  const PointReadResult r = read_points(path);
  EXPECT_EQ(r.dropped, 0u);
  if (std::string(ext) == "xyz") {  // XYZ holds no normals
    PointCloud expected = cloud;
    expected.nx.clear();
    expected.ny.clear();
    expected.nz.clear();
    expect_same(r.cloud, expected);
  } else {
    expect_same(r.cloud, cloud);
  }
  EXPECT_EQ(listing(dir.path()), std::vector<std::string>{"cloud." + std::string(ext)});
}

std::string roundtrip_name(const ::testing::TestParamInfo<PointIoRoundtrip::ParamType>& info) {
  const auto [ext, binary, intensity, normals] = info.param;
  return std::string(ext) + (binary ? "_binary" : "_ascii") + (intensity ? "_intensity" : "") +
         (normals ? "_normals" : "");
}

INSTANTIATE_TEST_SUITE_P(PointIo, PointIoRoundtrip,
                         ::testing::Combine(::testing::Values("ply", "pcd", "xyz"),
                                            ::testing::Bool(), ::testing::Bool(),
                                            ::testing::Bool()),
                         roundtrip_name);

TEST(PointIoWrite, HeadersStateCountAndLayout) {
  test::TempDir dir;
  const PointCloud cloud = random_cloud(10, true, true);
  write_points(dir.file("a.ply"), cloud);
  const std::string ply = slurp(dir.file("a.ply"));
  const std::string ply_head =
      "ply\nformat binary_little_endian 1.0\ncomment written by Vantage\nelement vertex 10\n"
      "property float x\nproperty float y\nproperty float z\nproperty float intensity\n"
      "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
  EXPECT_EQ(ply.substr(0, ply_head.size()), ply_head);
  EXPECT_EQ(ply.size(), ply_head.size() + 10 * 7 * 4);

  write_points(dir.file("a.pcd"), cloud, {.binary = false});
  const std::string pcd = slurp(dir.file("a.pcd"));
  for (const char* line :
       {"\nVERSION 0.7\n", "\nFIELDS x y z intensity normal_x normal_y normal_z\n",
        "\nSIZE 4 4 4 4 4 4 4\n", "\nTYPE F F F F F F F\n", "\nWIDTH 10\n", "\nHEIGHT 1\n",
        "\nVIEWPOINT 0 0 0 1 0 0 0\n", "\nPOINTS 10\n", "\nDATA ascii\n"}) {
    EXPECT_NE(pcd.find(line), std::string::npos) << line;
  }
}

TEST(PointIoWrite, TextUsesShortestDigits) {
  test::TempDir dir;
  PointCloud c;
  c.x = {0.1f, -2.0f};
  c.y = {1e-5f, 3.5f};
  c.z = {123456.78f, 0.0f};
  c.intensity = {7.0f, 0.25f};
  write_points(dir.file("s.xyz"), c);
  EXPECT_EQ(slurp(dir.file("s.xyz")), "0.1 1e-05 123456.78 7\n-2 3.5 0 0.25\n");
}

TEST(PointIoWrite, StreamingChunksEqualsWholeCloud) {
  test::TempDir dir;
  const PointCloud cloud = random_cloud(70000, true, true, 11);
  for (const char* name : {"s.ply", "s.pcd", "s.xyz"}) {
    const std::string path = dir.file(name);
    PointFileWriter writer(path, point_format_from_path(path), cloud.size(), true, true);
    for (std::size_t b = 0; b < cloud.size(); b += 16384) {
      PointCloud chunk;
      chunk.append(cloud, b, std::min(cloud.size(), b + 16384));
      writer.append(chunk);
      EXPECT_FALSE(fs::exists(path)) << "visible before commit";
    }
    EXPECT_EQ(writer.points_written(), cloud.size());
    writer.commit();
    EXPECT_FALSE(writer.is_open());
    const PointCloud back = read_points(path).cloud;
    EXPECT_EQ(back.x, cloud.x);
    EXPECT_EQ(back.intensity, cloud.intensity);
    if (std::string(name) != "s.xyz") {
      EXPECT_EQ(back.nz, cloud.nz);
    }
  }
}

TEST(PointIoWrite, WriterDestroyedBeforeCommitLeavesNothing) {
  test::TempDir dir;
  {
    PointFileWriter writer(dir.file("a.ply"), PointFormat::ply, 20, false, false);
    writer.append(random_cloud(10, false, false));
    EXPECT_EQ(listing(dir.path()).size(), 1u);  // the temporary file
  }
  EXPECT_TRUE(listing(dir.path()).empty());
}

TEST(PointIoWrite, FailedWriteLeavesNoFileBehind) {
  test::TempDir dir;
  const std::string missing = dir.file("no/such/dir/out.ply");
  EXPECT_TRUE(throws_bad_input([&] { write_points(missing, random_cloud(5, false, false)); },
                               {"no/such/dir/out.ply", "cannot create", "No such file"}));
  EXPECT_TRUE(listing(dir.path()).empty());

  // The target is a directory: the rename fails and the temporary file goes away.
  fs::create_directory(dir.file("taken.pcd"));
  EXPECT_TRUE(
      throws_bad_input([&] { write_points(dir.file("taken.pcd"), random_cloud(5, true, false)); },
                       {"taken.pcd", "cannot rename"}));
  EXPECT_EQ(listing(dir.path()), std::vector<std::string>{"taken.pcd"});
  EXPECT_TRUE(fs::is_empty(dir.file("taken.pcd")));
}

TEST(PointIoWrite, FailedWriteKeepsTheOldFile) {
  test::TempDir dir;
  const std::string path = dir.file("keep.xyz");
  test::write_text(path, "1 2 3\n");
  PointFileWriter writer(path, PointFormat::xyz, 10, false, false);
  writer.append(random_cloud(4, false, false));
  EXPECT_TRUE(throws_bad_input([&] { writer.commit(); }, {"keep.xyz", "declared 10 points but 4"}));
  EXPECT_FALSE(writer.is_open());
  EXPECT_EQ(slurp(path), "1 2 3\n");
  EXPECT_EQ(listing(dir.path()), std::vector<std::string>{"keep.xyz"});
}

TEST(PointIoWrite, ChunkMismatchesAreRejected) {
  test::TempDir dir;
  const std::string path = dir.file("m.pcd");
  PointFileWriter a(path, PointFormat::pcd, 10, true, false);
  EXPECT_TRUE(throws_bad_input([&] { a.append(random_cloud(3, false, false)); },
                               {"m.pcd", "chunk fields differ", "intensity no"}));
  EXPECT_FALSE(a.is_open());

  PointFileWriter b(path, PointFormat::pcd, 2, false, false);
  EXPECT_TRUE(throws_bad_input([&] { b.append(random_cloud(3, false, false)); },
                               {"m.pcd", "more points appended than the 2 declared"}));

  PointCloud broken = random_cloud(3, false, false);
  broken.y.pop_back();
  EXPECT_TRUE(throws_bad_input([&] { write_points(path, broken); }, {"m.pcd", "inconsistent"}));
  EXPECT_TRUE(
      throws_bad_input([&] { write_points(path, PointCloud{}); }, {"m.pcd", "no points to write"}));
  EXPECT_TRUE(listing(dir.path()).empty());
}

TEST(PointIoWrite, MovedWriterOwnsTheFile) {
  test::TempDir dir;
  PointFileWriter a(dir.file("m.ply"), PointFormat::ply, 3, false, false);
  PointFileWriter b = std::move(a);
  EXPECT_FALSE(a.is_open());
  b.append(random_cloud(3, false, false));
  b.commit();
  EXPECT_EQ(read_points(dir.file("m.ply")).cloud.size(), 3u);
}

TEST(PointIoFormat, FromExtension) {
  EXPECT_EQ(point_format_from_path("a/b.PLY"), PointFormat::ply);
  EXPECT_EQ(point_format_from_path("scan.pcd"), PointFormat::pcd);
  EXPECT_EQ(point_format_from_path("scan.xyz"), PointFormat::xyz);
  EXPECT_EQ(point_format_from_path("scan.Txt"), PointFormat::xyz);
  EXPECT_TRUE(throws_bad_input([] { point_format_from_path("scan.las"); },
                               {"scan.las", "unknown point file extension '.las'"}));
  EXPECT_TRUE(throws_bad_input([] { read_points("README"); }, {"README", "no file extension"}));
}

}  // namespace
}  // namespace vantage
