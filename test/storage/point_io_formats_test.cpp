// Point file variants built byte by byte: PLY in both byte orders, with elements in any
// order and list properties; PCD binary with skipped fields and binary_compressed (LZF);
// XYZ separators and comments.
#include <limits>
#include <string>

#include "point_io_test_support.hpp"
#include "test_support.hpp"

namespace vantage {
namespace {

using test::Bytes;
using test::random_cloud;

PointReadResult read_bytes(const std::string& name, const std::string& bytes,
                           PointReadOptions options = {}) {
  test::TempDir dir;
  test::write_text(dir.file(name), bytes);
  return read_points(dir.file(name), options);
}

TEST(PointIoPly, BigEndianMixedTypes) {
  Bytes b;
  b.big_endian = true;
  b.text(
      "ply\nformat binary_big_endian 1.0\ncomment mixed types\nelement vertex 3\n"
      "property double x\nproperty float32 y\nproperty int16 z\nproperty uchar intensity\n"
      "property float nx\nproperty float ny\nproperty float nz\nend_header\n");
  const double xs[] = {1.5, -2.25, 1e10};
  const float ys[] = {0.1f, -7.5f, 3.25e-7f};
  const std::int16_t zs[] = {-3, 7, 32767};
  const std::uint8_t is[] = {0, 128, 255};
  for (int i = 0; i < 3; ++i) {
    b.put(xs[i]).put(ys[i]).put(zs[i]).put(is[i]).put(0.0f).put(0.6f).put(-0.8f);
  }
  const PointCloud c = read_bytes("be.ply", b.data).cloud;
  ASSERT_EQ(c.size(), 3u);
  ASSERT_TRUE(c.has_intensity() && c.has_normals());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c.x[i], static_cast<float>(xs[i]));
    EXPECT_EQ(c.y[i], ys[i]);
    EXPECT_EQ(c.z[i], static_cast<float>(zs[i]));
    EXPECT_EQ(c.intensity[i], static_cast<float>(is[i]));
    EXPECT_EQ(c.normal(i), Eigen::Vector3f(0.0f, 0.6f, -0.8f));
  }
}

TEST(PointIoPly, BinaryFaceBeforeVertexAndListsAfter) {
  Bytes b;
  b.text(
      "ply\nformat binary_little_endian 1.0\nelement face 2\n"
      "property list uchar int vertex_indices\nproperty uchar flags\n"
      "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "property float confidence\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nproperty float scalar_intensity\n"
      "element edge 1\nproperty list ushort uint pair\nend_header\n");
  b.put<std::uint8_t>(3).put(0).put(1).put(2).put<std::uint8_t>(9);
  b.put<std::uint8_t>(4).put(0).put(1).put(2).put(3).put<std::uint8_t>(1);
  b.put(1.0f)
      .put(2.0f)
      .put(3.0f)
      .put(0.5f)
      .put<std::uint8_t>(255)
      .put<std::uint8_t>(0)
      .put<std::uint8_t>(7)
      .put(10.0f);
  b.put(4.0f)
      .put(5.0f)
      .put(6.0f)
      .put(0.9f)
      .put<std::uint8_t>(1)
      .put<std::uint8_t>(2)
      .put<std::uint8_t>(3)
      .put(20.0f);
  b.put<std::uint16_t>(2).put<std::uint32_t>(0).put<std::uint32_t>(1);
  const PointCloud c = read_bytes("face.ply", b.data).cloud;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.point(0), Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(c.point(1), Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(c.intensity, (std::vector<float>{10.0f, 20.0f}));
  EXPECT_FALSE(c.has_normals());
}

TEST(PointIoPly, BinaryVertexWithListProperty) {
  Bytes b;
  b.text(
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property list uchar float extras\nproperty float y\nproperty float z\nend_header\n");
  b.put(1.0f).put<std::uint8_t>(2).put(9.0f).put(9.0f).put(2.0f).put(3.0f);
  b.put(4.0f).put<std::uint8_t>(0).put(5.0f).put(6.0f);
  b.put(7.0f).put<std::uint8_t>(1).put(9.0f).put(8.0f).put(9.0f);
  const PointCloud c = read_bytes("list.ply", b.data).cloud;
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.point(0), Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(c.point(1), Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(c.point(2), Eigen::Vector3f(7, 8, 9));
}

TEST(PointIoPly, EveryScalarTypeName) {
  for (const char* type :
       {"char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8",
        "int16", "uint16", "int32", "uint32", "float32", "float64"}) {
    SCOPED_TRACE(type);
    const std::string t = type;
    Bytes b;
    b.text("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty " + t +
           " x\nproperty float y\nproperty float z\nend_header\n");
    if (t == "char" || t == "int8")
      b.put<std::int8_t>(100);
    else if (t == "uchar" || t == "uint8")
      b.put<std::uint8_t>(100);
    else if (t == "short" || t == "int16")
      b.put<std::int16_t>(100);
    else if (t == "ushort" || t == "uint16")
      b.put<std::uint16_t>(100);
    else if (t == "int" || t == "int32")
      b.put<std::int32_t>(100);
    else if (t == "uint" || t == "uint32")
      b.put<std::uint32_t>(100);
    else if (t == "float" || t == "float32")
      b.put(100.0f);
    else
      b.put(100.0);
    b.put(1.0f).put(2.0f);
    EXPECT_EQ(read_bytes("t.ply", b.data).cloud.point(0), Eigen::Vector3f(100, 1, 2));
  }
}

TEST(PointIoPly, AsciiFaceFirstCrlfAndNormalAliases) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info scanner 1\r\n"
      "element face 1\r\nproperty list uchar int vertex_indices\r\n"
      "element vertex 2\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "property uchar red\r\nproperty float normal_x\r\nproperty float normal_y\r\n"
      "property float normal_z\r\nproperty ushort intensity\r\nend_header\r\n"
      "3 0 1 1\r\n"
      "0.5 -1.25 +2 200 0 0 1 700\r\n"
      "1e-3 4 5 3 1 0 0 65535\r\n";
  const PointCloud c = read_bytes("a.ply", text).cloud;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.point(0), Eigen::Vector3f(0.5f, -1.25f, 2.0f));
  EXPECT_EQ(c.point(1), Eigen::Vector3f(1e-3f, 4.0f, 5.0f));
  EXPECT_EQ(c.normal(0), Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(c.normal(1), Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(c.intensity, (std::vector<float>{700.0f, 65535.0f}));
}

TEST(PointIoPly, DropInvalidCountsNaNPoints) {
  Bytes b;
  b.text(
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  b.put(1.0f).put(1.0f).put(1.0f).put(nan).put(0.0f).put(0.0f);
  b.put(0.0f).put(-inf).put(0.0f).put(2.0f).put(2.0f).put(2.0f);
  const PointReadResult r = read_bytes("nan.ply", b.data, {.drop_invalid = true});
  EXPECT_EQ(r.dropped, 2u);
  EXPECT_EQ(r.cloud.x, (std::vector<float>{1.0f, 2.0f}));
}

std::string pcd_head(const std::string& fields, const std::string& size, const std::string& type,
                     const std::string& count, std::size_t n, const std::string& data) {
  const std::string pts = std::to_string(n);
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION .7\nFIELDS " + fields + "\nSIZE " +
         size + "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + pts +
         "\nHEIGHT 1\nVIEWPOINT 1 2 3 1 0 0 0\nPOINTS " + pts + "\nDATA " + data + "\n";
}

TEST(PointIoPcd, BinarySkipsPaddingRgbAndMultiCountFields) {
  Bytes b;
  b.text(pcd_head("x y z _ rgb intensity normal_x normal_y normal_z curvature fpfh",
                  "8 4 4 1 4 2 4 4 4 4 4", "F F F U F U F F F F F", "1 1 1 4 1 1 1 1 1 1 3", 2,
                  "binary"));
  for (int i = 0; i < 2; ++i) {
    b.put(0.25 + i).put(2.0f * i).put(-3.0f).put<std::uint32_t>(0xdeadbeef).put(1.0f);
    b.put<std::uint16_t>(static_cast<std::uint16_t>(1000 + i)).put(0.0f).put(1.0f).put(0.0f);
    b.put(0.01f).put(7.0f).put(8.0f).put(9.0f);
  }
  const PointCloud c = read_bytes("p.pcd", b.data).cloud;
  ASSERT_EQ(c.size(), 2u);
  // VIEWPOINT 1 2 3 is not applied: the points are as stored.
  EXPECT_EQ(c.point(0), Eigen::Vector3f(0.25f, 0.0f, -3.0f));
  EXPECT_EQ(c.point(1), Eigen::Vector3f(1.25f, 2.0f, -3.0f));
  EXPECT_EQ(c.intensity, (std::vector<float>{1000.0f, 1001.0f}));
  EXPECT_EQ(c.normal(1), Eigen::Vector3f(0, 1, 0));
}

TEST(PointIoPcd, AsciiWithoutVersionWidthOnlyAndNaN) {
  const std::string text =
      "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nWIDTH 3\nDATA ascii\n"
      "1 2 3 4278190080\nnan nan nan 0\n\n7 8 9 255\n";
  const PointReadResult r = read_bytes("a.pcd", text, {.drop_invalid = true});
  EXPECT_EQ(r.dropped, 1u);
  ASSERT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.point(1), Eigen::Vector3f(7, 8, 9));
}

std::string compressed_pcd(std::size_t n, const std::string& lzf, std::size_t unpacked) {
  Bytes b;
  b.text(pcd_head("x y z", "4 4 4", "F F F", "1 1 1", n, "binary_compressed"));
  b.put(static_cast<std::uint32_t>(lzf.size())).put(static_cast<std::uint32_t>(unpacked));
  return b.data + lzf;
}

TEST(PointIoPcd, CompressedLiteralRunsAreFieldMajor) {
  // Two points, fields stored one after the other: x0 x1 y0 y1 z0 z1, as literal runs
  // of 16 and 8 bytes (control bytes 15 and 7).
  Bytes soa;
  soa.put(1.0f).put(2.0f).put(3.0f).put(4.0f).put(5.0f).put(6.0f);
  const std::string lzf = char(15) + soa.data.substr(0, 16) + char(7) + soa.data.substr(16);
  const PointCloud c = read_bytes("lit.pcd", compressed_pcd(2, lzf, 24)).cloud;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.point(0), Eigen::Vector3f(1, 3, 5));
  EXPECT_EQ(c.point(1), Eigen::Vector3f(2, 4, 6));
}

TEST(PointIoPcd, CompressedBackReferencesShortLongAndOverlapping) {
  // Four points with x = 1, y = 2 everywhere and z = 5, 6, 7, 8.
  Bytes one, two, zs;
  one.put(1.0f);
  two.put(2.0f);
  zs.put(5.0f).put(6.0f).put(7.0f).put(8.0f);
  std::string lzf;
  // x: 4 literal bytes, then a long reference (length 12 = 7 + 3 + 2) 4 bytes back,
  // overlapping the bytes it writes.
  lzf += char(3) + one.data + char(0xE0) + char(3) + char(3);
  // y: 4 literal bytes, a short reference of 8 bytes (6 + 2) and one of 4 (2 + 2).
  lzf += char(3) + two.data + char(0xC0) + char(3) + char(0x40) + char(3);
  lzf += char(15) + zs.data;
  const PointCloud c = read_bytes("ref.pcd", compressed_pcd(4, lzf, 48)).cloud;
  ASSERT_EQ(c.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(c.point(i), Eigen::Vector3f(1, 2, 5.0f + i)) << i;
  }
}

// Greedy LZF compressor with an exhaustive match search (small inputs only).
std::string lzf_compress(const std::string& in) {
  std::string out, literal;
  auto flush = [&] {
    for (std::size_t b = 0; b < literal.size(); b += 32) {
      const std::size_t n = std::min<std::size_t>(32, literal.size() - b);
      out += char(n - 1);
      out += literal.substr(b, n);
    }
    literal.clear();
  };
  for (std::size_t i = 0; i < in.size();) {
    std::size_t best = 0, best_back = 0;
    for (std::size_t back = 1; back <= std::min<std::size_t>(i, 8192); ++back) {
      std::size_t len = 0;
      while (i + len < in.size() && len < 264 && in[i + len] == in[i - back + len]) ++len;
      if (len > best) {
        best = len;
        best_back = back;
      }
    }
    if (best < 3) {
      literal += in[i++];
      continue;
    }
    flush();
    const std::size_t len = best - 2, off = best_back - 1;
    out += char(((len < 7 ? len : 7) << 5) | (off >> 8));
    if (len >= 7) out += char(len - 7);
    out += char(off & 255);
    i += best;
  }
  flush();
  return out;
}

TEST(PointIoPcd, CompressedRoundtripWithFarReferences) {
  PointCloud cloud = random_cloud(400, true, true, 3);
  // Repetitive fields compress: a period of 5 values (short references), a period of
  // 75 values (references 300 bytes back, which use the control byte's offset bits)
  // and a constant (long, overlapping references).
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    cloud.intensity[i] = static_cast<float>(i % 5);
    cloud.ny[i] = cloud.ny[i % 75];
    cloud.nz[i] = 1.0f;
  }
  const std::vector<float>* fields[] = {&cloud.x,  &cloud.y,  &cloud.z, &cloud.intensity,
                                        &cloud.nx, &cloud.ny, &cloud.nz};
  Bytes soa;
  for (const auto* f : fields) {
    for (const float v : *f) soa.put(v);
  }
  const std::string& raw = soa.data;
  const std::string lzf = lzf_compress(raw);
  ASSERT_LT(lzf.size(), raw.size());
  Bytes b;
  b.text(pcd_head("x y z intensity normal_x normal_y normal_z", "4 4 4 4 4 4 4", "F F F F F F F",
                  "1 1 1 1 1 1 1", cloud.size(), "binary_compressed"));
  b.put(static_cast<std::uint32_t>(lzf.size())).put(static_cast<std::uint32_t>(raw.size()));
  test::expect_same(read_bytes("c.pcd", b.data + lzf).cloud, cloud);
}

TEST(PointIoXyz, SeparatorsCommentsAndBlankLines) {
  const std::string text =
      "# exported by hand\n1,2,3\n4\t5\t6\r\n\n   7 , 8 ,9   # trailing comment\n  # indented\n";
  const PointCloud c = read_bytes("a.xyz", text).cloud;
  ASSERT_EQ(c.size(), 3u);
  EXPECT_FALSE(c.has_intensity());
  EXPECT_EQ(c.point(2), Eigen::Vector3f(7, 8, 9));
}

TEST(PointIoXyz, FourthColumnIsIntensity) {
  const PointCloud c = read_bytes("i.txt", "1 2 3 0.5\n-1 -2 -3 9e2\n").cloud;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.intensity, (std::vector<float>{0.5f, 900.0f}));
  EXPECT_EQ(c.point(1), Eigen::Vector3f(-1, -2, -3));
}

}  // namespace
}  // namespace vantage
