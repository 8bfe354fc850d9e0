// Bad point files: each is a BadInput that names the file and the line (text) or the
// point (binary) and says what is wrong.
#include <filesystem>
#include <limits>
#include <string>

#include "point_io_test_support.hpp"
#include "test_support.hpp"

namespace vantage {
namespace {

using test::Bytes;
using test::throws_bad_input;

::testing::AssertionResult rejects(const std::string& name, const std::string& bytes,
                                   std::initializer_list<std::string_view> parts,
                                   PointReadOptions options = {}) {
  test::TempDir dir;
  test::write_text(dir.file(name), bytes);
  return throws_bad_input([&] { read_points(dir.file(name), options); }, parts);
}

const std::string kPly =  // 7 lines: data starts on line 8
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nend_header\n";

std::string ply_header(const std::string& format, const std::string& body) {
  return "ply\nformat " + format + " 1.0\n" + body + "end_header\n";
}
const std::string kXyzProps = "property float x\nproperty float y\nproperty float z\n";

TEST(PointIoErrors, FilesThatCannotBeRead) {
  test::TempDir dir;
  EXPECT_TRUE(throws_bad_input([&] { read_points(dir.file("missing.ply")); },
                               {"missing.ply", "cannot open: No such file or directory"}));
  std::filesystem::create_directory(dir.file("folder.ply"));
  EXPECT_TRUE(throws_bad_input([&] { read_points(dir.file("folder.ply")); },
                               {"folder.ply", "cannot read: Is a directory"}));
  EXPECT_TRUE(rejects("empty.pcd", "", {"empty.pcd", "empty file"}));
  EXPECT_TRUE(rejects("x.obj", "v 1 2 3\n", {"x.obj", "unknown point file extension '.obj'"}));
}

TEST(PointIoErrors, PlyHeader) {
  EXPECT_TRUE(rejects("e.ply", "plx\nformat ascii 1.0\n", {"e.ply:1:", "not a PLY file"}));
  EXPECT_TRUE(rejects("e.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + kXyzProps,
                      {"e.ply", "missing end_header"}));
  EXPECT_TRUE(rejects("e.ply", ply_header("ascii", "bogus line\n"),
                      {"e.ply:3:", "unknown PLY header line 'bogus line'"}));
  EXPECT_TRUE(
      rejects("e.ply", "ply\nformat ascii 2.0\n", {"e.ply:2:", "unsupported PLY version '2.0'"}));
  EXPECT_TRUE(
      rejects("e.ply", "ply\nformat binary 1.0\n", {"e.ply:2:", "unknown PLY format 'binary'"}));
  EXPECT_TRUE(rejects("e.ply", "ply\nelement vertex 1\n" + kXyzProps + "end_header\n1 2 3\n",
                      {"e.ply:6:", "missing format line"}));
  EXPECT_TRUE(rejects("e.ply", ply_header("ascii", "element vertex abc\n" + kXyzProps),
                      {"e.ply:3:", "bad element count 'abc'"}));
  EXPECT_TRUE(rejects("e.ply", ply_header("ascii", "element vertex -5\n" + kXyzProps),
                      {"e.ply:3:", "bad element count '-5'"}));
  EXPECT_TRUE(rejects("e.ply", ply_header("ascii", "property float x\n"),
                      {"e.ply:3:", "property before any element"}));
  EXPECT_TRUE(rejects("e.ply", ply_header("ascii", "element vertex 1\nproperty float3 x\n"),
                      {"e.ply:4:", "unknown property type 'float3'"}));
  EXPECT_TRUE(rejects("e.ply", ply_header("ascii", "element vertex 1\nproperty list float int x\n"),
                      {"e.ply:4:", "bad list count type 'float'"}));
  EXPECT_TRUE(rejects("e.ply",
                      ply_header("ascii", "element vertex 1\n" + kXyzProps + "property int x\n"),
                      {"e.ply:7:", "duplicate property 'x'"}));
}

TEST(PointIoErrors, PlyVertexFields) {
  EXPECT_TRUE(rejects("e.ply",
                      ply_header("ascii", "element vertex 1\nproperty float x\nproperty float z\n"),
                      {"e.ply", "vertex element has no 'y' property"}));
  EXPECT_TRUE(
      rejects("e.ply", ply_header("ascii", "element face 0\n"), {"e.ply", "no vertex element"}));
  EXPECT_TRUE(rejects("e.ply",
                      ply_header("ascii", "element vertex 1\n" + kXyzProps + "property float nx\n"),
                      {"e.ply", "only some of the normal properties"}));
  EXPECT_TRUE(rejects("e.ply",
                      ply_header("ascii",
                                 "element vertex 1\nproperty list uchar float x\n"
                                 "property float y\nproperty float z\n"),
                      {"e.ply:4:", "vertex property 'x' is a list"}));
  EXPECT_TRUE(rejects(
      "e.ply",
      ply_header("ascii", "element vertex 1\n" + kXyzProps +
                              "property float intensity\nproperty uchar scalar_intensity\n"),
      {"e.ply:8:", "'intensity' and 'scalar_intensity' give the same field"}));
  EXPECT_TRUE(rejects("e.ply", ply_header("binary_little_endian", "element vertex 0\n" + kXyzProps),
                      {"e.ply", "contains no points"}));
}

TEST(PointIoErrors, PlyAsciiData) {
  EXPECT_TRUE(
      rejects("e.ply", kPly + "1 2 3\n4 5 6\n", {"e.ply:9:", "expected 3 points, found 2"}));
  EXPECT_TRUE(rejects("e.ply", kPly + "1 2 3\n4 5\n",
                      {"e.ply:9:", "line ends before property z of vertex 1"}));
  EXPECT_TRUE(rejects("e.ply", kPly + "1 2 3\n4 5 6 7\n8 9 10\n",
                      {"e.ply:9:", "unexpected value '7' after the properties of vertex 1"}));
  EXPECT_TRUE(rejects("e.ply", kPly + "1 2 3\n4 5 6\n7 8 9\n10\n",
                      {"e.ply:11:", "unexpected data after the last element: '10'"}));
  EXPECT_TRUE(rejects("e.ply", kPly + "1 2 3\n4 five 6\n7 8 9\n",
                      {"e.ply:9:", "'five' is not a number (vertex 1, property y)"}));
  EXPECT_TRUE(
      rejects("e.ply", kPly + "1 2 3\n4 5 6\n7 8 9e\n", {"e.ply:10:", "'9e' is not a number"}));
  EXPECT_TRUE(rejects("e.ply", kPly + "1 2 3\n4 nan 6\n7 8 9\n",
                      {"e.ply:9:", "point 1: y is nan", "drop_invalid"}));
  const std::string faces =
      ply_header("ascii", "element vertex 1\n" + kXyzProps +
                              "element face 2\nproperty list uchar int vertex_indices\n");
  EXPECT_TRUE(rejects("e.ply", faces + "1 2 3\n3 0 0 0\n",
                      {"e.ply:11:", "data ends inside element 'face' (item 1 of 2)"}));
  EXPECT_TRUE(rejects("e.ply", faces + "1 2 3\n3 0 0 0\n2 0\n",
                      {"e.ply:12:", "line ends before property vertex_indices of face 1"}));
  EXPECT_TRUE(rejects("e.ply", faces + "1 2 3\nx 0 0 0\n", {"e.ply:11:", "bad list count 'x'"}));
}

std::string binary_ply(int n, const std::string& extra_props = "") {
  return ply_header("binary_little_endian",
                    "element vertex " + std::to_string(n) + "\n" + kXyzProps + extra_props);
}

TEST(PointIoErrors, PlyBinaryData) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  Bytes two;
  two.put(1.0f).put(2.0f).put(3.0f).put(4.0f).put(5.0f).put(6.0f);
  EXPECT_TRUE(
      rejects("e.ply", binary_ply(3) + two.data + "abc", {"e.ply", "expected 3 points, found 2"}));
  EXPECT_TRUE(rejects("e.ply", binary_ply(2) + two.data + "\n\n\n\n\n",
                      {"e.ply", "5 bytes of unexpected data after the last element"}));
  Bytes bad;
  bad.put(1.0f).put(2.0f).put(3.0f).put(1.0f).put(2.0f).put(3.0f).put(inf).put(0.0f).put(nan);
  EXPECT_TRUE(rejects("e.ply", binary_ply(3) + bad.data, {"e.ply", "point 2: x is inf"}));
  Bytes normal;
  normal.put(1.0f).put(2.0f).put(3.0f).put(nan).put(0.0f).put(1.0f);
  const std::string with_normals =
      binary_ply(1, "property float nx\nproperty float ny\nproperty float nz\n");
  EXPECT_TRUE(rejects("e.ply", with_normals + normal.data, {"e.ply", "point 0: nx is nan"}));
  EXPECT_TRUE(rejects("e.ply", with_normals + normal.data,
                      {"e.ply", "contains no valid points (1 dropped)"}, {.drop_invalid = true}));

  const std::string faces = ply_header("binary_little_endian",
                                       "element face 2\n"
                                       "property list char int vertex_indices\n"
                                       "element vertex 1\n" +
                                           kXyzProps);
  Bytes face;
  face.put<std::int8_t>(1).put(0);
  EXPECT_TRUE(rejects("e.ply", faces + face.data,
                      {"e.ply", "data ends inside element 'face' (item 1 of 2)"}));
  Bytes negative;
  negative.put<std::int8_t>(-1).put(0);
  EXPECT_TRUE(rejects("e.ply", faces + negative.data, {"e.ply", "face 0: negative list count"}));
}

std::string pcd(const std::string& header_tail, const std::string& data) {
  return "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n" + header_tail + data;
}

TEST(PointIoErrors, PcdHeader) {
  EXPECT_TRUE(rejects("e.pcd", pcd("WIDTH 1\nPOINTS 1\n", ""), {"e.pcd", "missing DATA line"}));
  EXPECT_TRUE(rejects("e.pcd", pcd("COLOR red\n", ""),
                      {"e.pcd:6:", "unknown PCD header line 'COLOR red'"}));
  EXPECT_TRUE(rejects("e.pcd", "VERSION 0.8\n", {"e.pcd:1:", "unsupported PCD version"}));
  EXPECT_TRUE(rejects("e.pcd",
                      "FIELDS a y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      {"e.pcd:5:", "no 'x' field in FIELDS"}));
  EXPECT_TRUE(rejects("e.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      {"e.pcd:5:", "SIZE has 2 values for 3 fields"}));
  EXPECT_TRUE(rejects("e.pcd",
                      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      {"e.pcd:5:", "field 'z' has an unsupported TYPE Q with SIZE 4"}));
  EXPECT_TRUE(rejects("e.pcd",
                      "FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      {"e.pcd:5:", "unsupported TYPE F with SIZE 3"}));
  EXPECT_TRUE(rejects("e.pcd",
                      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 3 1 1\nPOINTS 1\nDATA ascii\n",
                      {"e.pcd:6:", "field 'x' has COUNT 3, expected 1"}));
  EXPECT_TRUE(rejects("e.pcd", pcd("POINTS many\n", ""), {"e.pcd:6:", "bad POINTS"}));
  EXPECT_TRUE(rejects("e.pcd",
                      "FIELDS x y z h\nSIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 "
                      "4611686018427387904\nPOINTS 1\nDATA binary\n",
                      {"e.pcd:6:", "field 'h' has too large a COUNT"}));
  EXPECT_TRUE(rejects("e.pcd",
                      "FIELDS x y z h\nSIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 1000000\n"
                      "POINTS 1\nDATA ascii\n1 2 3 4\n",
                      {"e.pcd", "1000003 values per point, more than the data holds"}));
  EXPECT_TRUE(rejects("e.pcd", pcd("WIDTH 3\nHEIGHT 1\nPOINTS 5\nDATA ascii\n", ""),
                      {"e.pcd:8:", "POINTS 5 differs from WIDTH * HEIGHT = 3"}));
  EXPECT_TRUE(rejects("e.pcd", pcd("VIEWPOINT 0 0 0 1 0 0\n", ""), {"e.pcd:6:", "bad VIEWPOINT"}));
  EXPECT_TRUE(rejects("e.pcd", pcd("POINTS 1\nDATA zip\n", ""),
                      {"e.pcd:7:", "unknown DATA line 'DATA zip'"}));
  EXPECT_TRUE(rejects("e.pcd", pcd("DATA ascii\n", ""), {"e.pcd:6:", "missing POINTS"}));
  EXPECT_TRUE(rejects("e.pcd", pcd("POINTS 0\nDATA ascii\n", ""), {"e.pcd", "contains no points"}));
}

TEST(PointIoErrors, PcdAsciiData) {
  const std::string head = pcd("POINTS 3\nDATA ascii\n", "");  // 7 lines
  EXPECT_TRUE(
      rejects("e.pcd", head + "1 2 3\n4 5 6\n", {"e.pcd:9:", "expected 3 points, found 2"}));
  EXPECT_TRUE(
      rejects("e.pcd", head + "1 2 3\n4 5\n", {"e.pcd:9:", "line has 2 values, expected 3"}));
  EXPECT_TRUE(rejects("e.pcd", head + "1 2 3 4\n", {"e.pcd:8:", "line has more than 3 values"}));
  EXPECT_TRUE(
      rejects("e.pcd", head + "1 2 3\n1 2 x\n", {"e.pcd:9:", "'x' is not a number (point 1)"}));
  EXPECT_TRUE(rejects("e.pcd", head + "1 2 3\n4 5 6\n7 8 9\nextra\n",
                      {"e.pcd:11:", "unexpected data after the last point: 'extra'"}));
  EXPECT_TRUE(
      rejects("e.pcd", head + "1 2 3\nnan 5 6\n7 8 9\n", {"e.pcd:9:", "point 1: x is nan"}));
}

TEST(PointIoErrors, PcdBinaryData) {
  const std::string head = pcd("POINTS 5\nDATA binary\n", "");
  Bytes three;
  for (int i = 0; i < 9; ++i) three.put(static_cast<float>(i));
  EXPECT_TRUE(rejects("e.pcd", head + three.data, {"e.pcd", "expected 5 points, found 3"}));
  EXPECT_TRUE(rejects("e.pcd", pcd("POINTS 3\nDATA binary\n", three.data + "xy"),
                      {"e.pcd", "2 bytes of unexpected data after the last point"}));
  Bytes nan;
  nan.put(0.0f)
      .put(0.0f)
      .put(0.0f)
      .put(1.0f)
      .put(std::numeric_limits<float>::quiet_NaN())
      .put(1.0f);
  EXPECT_TRUE(
      rejects("e.pcd", pcd("POINTS 2\nDATA binary\n", nan.data), {"e.pcd", "point 1: y is nan"}));
}

std::string compressed(std::uint32_t packed, std::uint32_t unpacked, const std::string& lzf) {
  Bytes b;
  b.text(pcd("POINTS 2\nDATA binary_compressed\n", "")).put(packed).put(unpacked).text(lzf);
  return b.data;
}

TEST(PointIoErrors, PcdCompressedData) {
  const std::string lit24 = char(23) + std::string(24, '\0');
  EXPECT_TRUE(rejects("e.pcd", pcd("POINTS 2\nDATA binary_compressed\n", "\x01\x00"),
                      {"e.pcd", "lacks its 8-byte size header"}));
  EXPECT_TRUE(
      rejects("e.pcd", compressed(25, 20, lit24), {"e.pcd", "holds 20 bytes, expected 24"}));
  EXPECT_TRUE(rejects("e.pcd", compressed(40, 24, lit24),
                      {"e.pcd", "truncated: 40 bytes declared, 25 present"}));
  EXPECT_TRUE(
      rejects("e.pcd", compressed(25, 24, lit24 + "zz"), {"e.pcd", "2 bytes of unexpected data"}));
  EXPECT_TRUE(rejects(
      "e.pcd", compressed(2, 24, std::string("\x20\x00", 2)),
      {"e.pcd", "corrupt binary_compressed data at byte 2: back reference before the start"}));
  const std::string lit12 = char(11) + std::string(12, '\0');
  EXPECT_TRUE(rejects("e.pcd", compressed(13, 24, lit12),
                      {"e.pcd", "decompresses to 12 bytes, expected 24"}));
  EXPECT_TRUE(rejects("e.pcd", compressed(4, 24, std::string("\x1f\x00\x00\x00", 4)),
                      {"e.pcd", "literal run past the end of the input"}));
  EXPECT_TRUE(rejects("e.pcd", compressed(27, 24, lit24 + std::string("\x00\x01", 2)),
                      {"e.pcd", "more data than declared"}));
}

TEST(PointIoErrors, XyzLines) {
  EXPECT_TRUE(
      rejects("e.xyz", "1 2 3\n1 2\n", {"e.xyz:2:", "line has 2 values, expected 3 (x y z) or 4"}));
  EXPECT_TRUE(rejects("e.xyz", "1 2 3 4 5\n", {"e.xyz:1:", "line has 5 values"}));
  EXPECT_TRUE(rejects("e.xyz", "# x y z\n1 2 3\n1 2 3 4\n",
                      {"e.xyz:3:", "line has 4 values, but line 2 has 3"}));
  EXPECT_TRUE(rejects("e.xyz", "1 2 3\n1 2 z\n", {"e.xyz:2:", "'z' is not a number (point 1)"}));
  EXPECT_TRUE(rejects("e.xyz", "1 2 3junk\n", {"e.xyz:1:", "'3junk' is not a number"}));
  EXPECT_TRUE(rejects("e.xyz", "1,,2,3\n", {"e.xyz:1:", "empty value between commas"}));
  EXPECT_TRUE(rejects("e.xyz", "# nothing\n\n", {"e.xyz", "contains no points"}));
  EXPECT_TRUE(
      rejects("e.xyz", "1 2 3\nnan 1 1\n", {"e.xyz:2:", "point 1: x is nan", "drop_invalid"}));
  EXPECT_TRUE(rejects("e.xyz", "1 2 3 inf\n", {"e.xyz:1:", "point 0: intensity is inf"}));
}

}  // namespace
}  // namespace vantage
