#include "chunk_codec.hpp"

#include <zstd.h>
#if defined(__x86_64__)
#include <nmmintrin.h>
#endif

#include <array>
#include <cstring>

namespace vantage::chunk_codec {

namespace {

std::vector<const std::vector<float>*> columns(const PointCloud& c, std::uint32_t fields) {
  std::vector<const std::vector<float>*> cols{&c.x, &c.y, &c.z};
  if (fields & kIntensity) cols.push_back(&c.intensity);
  if (fields & kNormals) cols.insert(cols.end(), {&c.nx, &c.ny, &c.nz});
  if (fields & kTime) cols.push_back(&c.time);
  return cols;
}

std::vector<std::vector<float>*> columns(PointCloud& c, std::uint32_t fields) {
  std::vector<std::vector<float>*> cols{&c.x, &c.y, &c.z};
  if (fields & kIntensity) cols.push_back(&c.intensity);
  if (fields & kNormals) cols.insert(cols.end(), {&c.nx, &c.ny, &c.nz});
  if (fields & kTime) cols.push_back(&c.time);
  return cols;
}

// Table for the bytewise CRC-32C, reflected polynomial 0x82F63B78.
constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();

// zstd contexts and scratch buffers are reused per thread: creating a context per
// chunk (and zero-filling fresh buffers) cost more than the compression itself.
struct ThreadScratch {
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ZSTD_DCtx* dctx = ZSTD_createDCtx();
  std::vector<std::uint8_t> shuffled, compressed;
  ~ThreadScratch() {
    ZSTD_freeCCtx(cctx);
    ZSTD_freeDCtx(dctx);
  }
};

ThreadScratch& scratch() {
  thread_local ThreadScratch s;
  return s;
}

// Grows a scratch buffer without clearing what it held.
std::uint8_t* at_least(std::vector<std::uint8_t>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
  return v.data();
}

}  // namespace

std::uint32_t fields_of(const PointCloud& cloud) {
  return (cloud.has_intensity() ? kIntensity : 0u) | (cloud.has_normals() ? kNormals : 0u) |
         (cloud.has_time() ? kTime : 0u);
}

std::size_t floats_per_point(std::uint32_t fields) {
  return 3 + ((fields & kIntensity) ? 1 : 0) + ((fields & kNormals) ? 3 : 0) + ((fields & kTime) ? 1 : 0);
}

namespace {
std::uint32_t crc32c_portable(const std::uint8_t* p, std::size_t size, std::uint32_t c) {
  while (size--) c = kCrcTable[(c ^ *p++) & 0xFF] ^ (c >> 8);
  return c;
}

#if defined(__x86_64__)
// The SSE4.2 crc32 instruction computes CRC-32C directly, about 20x the table's speed.
__attribute__((target("sse4.2"))) std::uint32_t crc32c_sse42(const std::uint8_t* p,
                                                             std::size_t size, std::uint32_t c) {
  std::uint64_t c64 = c;
  for (; size >= 8; p += 8, size -= 8) {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    c64 = _mm_crc32_u64(c64, v);
  }
  return crc32c_portable(p, size, static_cast<std::uint32_t>(c64));
}
#endif
}  // namespace

std::uint32_t crc32c(const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
#if defined(__x86_64__)
  static const bool have_sse42 = __builtin_cpu_supports("sse4.2");
  if (have_sse42) return crc32c_sse42(p, size, 0xFFFFFFFFu) ^ 0xFFFFFFFFu;
#endif
  return crc32c_portable(p, size, 0xFFFFFFFFu) ^ 0xFFFFFFFFu;
}

std::vector<std::uint8_t> encode(const PointCloud& cloud, std::size_t begin, std::size_t end,
                                 int compression_level) {
  const std::uint32_t fields = fields_of(cloud);
  const std::size_t n = end - begin;
  const auto cols = columns(cloud, fields);
  const std::size_t total_floats = n * cols.size();
  // Byte-shuffle while gathering: plane b holds byte b of every float.
  ThreadScratch& tls = scratch();
  const std::size_t raw_size = total_floats * 4;
  std::uint8_t* shuffled = at_least(tls.shuffled, raw_size);
  std::size_t k = 0;
  for (const auto* col : cols) {
    const auto* src = reinterpret_cast<const std::uint8_t*>(col->data() + begin);
    for (std::size_t i = 0; i < n; ++i, ++k) {
      for (std::size_t b = 0; b < 4; ++b) shuffled[b * total_floats + k] = src[i * 4 + b];
    }
  }
  const std::size_t bound = ZSTD_compressBound(raw_size);
  std::uint8_t* compressed = at_least(tls.compressed, bound);
  ZSTD_CCtx_reset(tls.cctx, ZSTD_reset_session_and_parameters);
  ZSTD_CCtx_setParameter(tls.cctx, ZSTD_c_compressionLevel, compression_level);
  ZSTD_CCtx_setParameter(tls.cctx, ZSTD_c_checksumFlag, 1);
  const std::size_t size = ZSTD_compress2(tls.cctx, compressed, bound, shuffled, raw_size);
  if (ZSTD_isError(size)) throw std::runtime_error(ZSTD_getErrorName(size));
  return std::vector<std::uint8_t>(compressed, compressed + size);
}

std::string decode(const std::uint8_t* data, std::size_t size, std::size_t count,
                   std::uint32_t fields, PointCloud& out) {
  const std::size_t total_floats = count * floats_per_point(fields);
  const unsigned long long content = ZSTD_getFrameContentSize(data, size);
  if (content == ZSTD_CONTENTSIZE_ERROR) return "not a zstd frame";
  if (content != total_floats * 4) {
    return "holds " + std::to_string(content) + " bytes, expected " +
           std::to_string(total_floats * 4) + " for " + std::to_string(count) + " points";
  }
  ThreadScratch& tls = scratch();
  const std::size_t raw_size = total_floats * 4;
  std::uint8_t* shuffled = at_least(tls.shuffled, raw_size);
  const std::size_t got = ZSTD_decompressDCtx(tls.dctx, shuffled, raw_size, data, size);
  if (ZSTD_isError(got)) return std::string("cannot decompress: ") + ZSTD_getErrorName(got);
  if (got != raw_size) return "decompressed to the wrong size";

  out.clear();
  const auto cols = columns(out, fields);
  std::size_t k = 0;
  for (auto* col : cols) {
    col->resize(count);
    auto* dst = reinterpret_cast<std::uint8_t*>(col->data());
    for (std::size_t i = 0; i < count; ++i, ++k) {
      for (std::size_t b = 0; b < 4; ++b) dst[i * 4 + b] = shuffled[b * total_floats + k];
    }
  }
  return {};
}

}  // namespace vantage::chunk_codec
