// The chunk encoding: CRC-32C against its published check value, and round trips.
#include <gtest/gtest.h>

#include <cstring>

#include "../../storage/src/chunk_codec.hpp"

namespace vantage {
namespace {

TEST(ChunkCodec, Crc32cMatchesTheStandardCheckValue) {
  const char* digits = "123456789";
  EXPECT_EQ(chunk_codec::crc32c(digits, 9), 0xE3069283u);
  // Lengths that exercise the 8-byte path and the tail.
  std::string long_text(1000, 'a');
  std::uint32_t whole = chunk_codec::crc32c(long_text.data(), long_text.size());
  long_text[999] = 'b';
  EXPECT_NE(chunk_codec::crc32c(long_text.data(), long_text.size()), whole);
}

TEST(ChunkCodec, RoundTripsASliceAndRejectsAWrongCount) {
  PointCloud c;
  for (int i = 0; i < 300; ++i) {
    c.x.push_back(0.01f * i);
    c.y.push_back(-0.02f * i);
    c.z.push_back(1.5f);
    c.intensity.push_back(static_cast<float>(i % 7));
  }
  const auto blob = chunk_codec::encode(c, 100, 250, 3);
  PointCloud out;
  ASSERT_EQ(chunk_codec::decode(blob.data(), blob.size(), 150, chunk_codec::kIntensity, out), "");
  ASSERT_EQ(out.size(), 150u);
  EXPECT_EQ(out.x.front(), c.x[100]);
  EXPECT_EQ(out.intensity.back(), c.intensity[249]);
  EXPECT_FALSE(out.has_normals());
  EXPECT_NE(chunk_codec::decode(blob.data(), blob.size(), 151, chunk_codec::kIntensity, out), "");
  // Smooth data compresses well below its raw size of 150 * 16 bytes.
  EXPECT_LT(blob.size(), 150u * 16u / 2u);
}

}  // namespace
}  // namespace vantage
