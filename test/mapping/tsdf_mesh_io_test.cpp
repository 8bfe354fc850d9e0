// The mesh file of the model stage: binary little-endian PLY, written atomically.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/mapping/mesh.hpp"

namespace vantage::mapping {
namespace {

Mesh two_triangles() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5f}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(MeshPly, WritesAndReadsBack) {
  test::TempDir dir;
  const Mesh m = two_triangles();
  write_mesh_ply(dir.file("m.ply"), m);
  std::ifstream in(dir.file("m.ply"), std::ios::binary);
  std::string header((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(header.find("element vertex 4\n"), std::string::npos);
  EXPECT_NE(header.find("element face 2\nproperty list uchar int vertex_indices\nend_header\n"), std::string::npos);
  const Mesh back = read_mesh_ply(dir.file("m.ply"));
  EXPECT_EQ(back.vertices, m.vertices);
  EXPECT_EQ(back.triangles, m.triangles);
  EXPECT_NEAR(m.area(), std::sqrt(1.25), 1e-6);
  // Header + 4 * 12 vertex bytes + 2 * 13 face bytes.
  EXPECT_EQ(std::filesystem::file_size(dir.file("m.ply")), header.find("end_header\n") + 11 + 48 + 26);
}

TEST(MeshPly, UnwritablePathIsBadInputAndLeavesNothing) {
  test::TempDir dir;
  try {
    write_mesh_ply(dir.file("missing/m.ply"), two_triangles());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("missing/m.ply"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(MeshPly, BadIndexIsRejectedBeforeWriting) {
  test::TempDir dir;
  Mesh m = two_triangles();
  m.triangles.push_back({0, 1, 9});
  EXPECT_THROW(write_mesh_ply(dir.file("m.ply"), m), Error);
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.ply")));
}

TEST(MeshPly, ReadingANonPlyFileNamesIt) {
  test::TempDir dir;
  test::write_text(dir.file("x.ply"), "solid nothing\n");
  try {
    read_mesh_ply(dir.file("x.ply"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.ply"), std::string::npos) << e.what();
  }
}

// Issue 17: the header's counts sized the vectors before the bytes behind them were
// looked at (std::bad_alloc for 10^12 vertices), "-1" read as 2^64 - 1 and "1e3" as 1.
TEST(MeshPly, CountsAreCheckedAgainstTheBytesBeforeAllocating) {
  test::TempDir dir;
  const std::string path = dir.file("m.ply");
  write_mesh_ply(path, two_triangles());
  std::ifstream in(path, std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), {});
  auto with = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  const std::pair<std::string, const char*> cases[] = {
      {with("element vertex 4\n", "element vertex 1000000000000\n"),
       "1000000000000 vertices and 2 faces need 1000000000000 x 12 + 2 x 13 bytes, but 74 follow the header"},
      {with("element face 2\n", "element face 7\n"), "4 vertices and 7 faces need"},
      {with("element vertex 4\n", "element vertex -1\n"), "m.ply:4: bad element line"},
      {with("element vertex 4\n", "element vertex 4e0\n"), "m.ply:4: bad element line"},
      {with("element face 2\n", "element edge 2\n"), "m.ply:8: element 'edge' is not one write_mesh_ply writes"},
      {with("property float y\n", "property double y\n"), "the properties are not write_mesh_ply's"},
      {good.substr(0, good.find("end_header")), "the header has no end_header"},
  };
  for (const auto& [text, expected] : cases) {
    test::write_text(path, text);
    try {
      read_mesh_ply(path);
      ADD_FAILURE() << expected;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what() << " / " << expected;
    }
  }
}

}  // namespace
}  // namespace vantage::mapping
