#pragma once
// Encoding of one chunk of points for the scan store.
// Layout before compression: the float32 columns one after another (x, y, z, then
// intensity, then nx, ny, nz, then time when present), byte-shuffled: the first bytes of every
// float, then the second bytes, ... (as Blosc does), which lets zstd find the
// redundancy in the slowly varying exponents and high mantissa bytes of a scan.
// The stored blob is a zstd frame (with zstd's content checksum); the store keeps
// a CRC-32C of the blob so that damage on disk is found before decompression.
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/storage/point_cloud.hpp"

namespace vantage::chunk_codec {

/// Bit flags of the optional fields a chunk carries.
enum Fields : std::uint32_t { kIntensity = 1u, kNormals = 2u, kTime = 4u };
inline constexpr std::uint32_t kAllFields = kIntensity | kNormals | kTime;

std::uint32_t fields_of(const PointCloud& cloud);
std::size_t floats_per_point(std::uint32_t fields);

/// Encodes points [begin, end) of `cloud` into a compressed blob.
std::vector<std::uint8_t> encode(const PointCloud& cloud, std::size_t begin, std::size_t end,
                                 int compression_level);

/// Decodes a blob of `count` points with `fields` into `out` (replacing its content).
/// Returns an empty string on success, otherwise what is wrong.
std::string decode(const std::uint8_t* data, std::size_t size, std::size_t count,
                   std::uint32_t fields, PointCloud& out);

/// CRC-32C (Castagnoli) of a byte range.
std::uint32_t crc32c(const void* data, std::size_t size);

}  // namespace vantage::chunk_codec
