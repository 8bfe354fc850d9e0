// LZF decompression for PCD binary_compressed data.
#include <cstring>

#include "point_io_internal.hpp"

namespace vantage::point_io {

// liblzf's format (Marc Lehmann), as PCL uses it: a control byte c < 32 starts a run of
// c + 1 literal bytes; otherwise it is a back reference of (c >> 5) + 2 bytes, where
// c >> 5 == 7 takes an extra length byte, starting ((c & 31) << 8) + next byte + 1
// bytes back in the output (it may overlap what it writes).
void lzf_decompress(const std::string& path, const unsigned char* in, std::size_t in_size,
                    unsigned char* out, std::size_t out_size) {
  const unsigned char* ip = in;
  const unsigned char* const in_end = in + in_size;
  unsigned char* op = out;
  unsigned char* const out_end = out + out_size;
  auto corrupt = [&](const char* why) {
    fail(path, "corrupt binary_compressed data at byte " + std::to_string(ip - in) + ": " + why);
  };
  while (ip < in_end) {
    const unsigned ctrl = *ip++;
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (static_cast<std::size_t>(in_end - ip) < len)
        corrupt("literal run past the end of the input");
      if (static_cast<std::size_t>(out_end - op) < len) corrupt("more data than declared");
      std::memcpy(op, ip, len);
      ip += len;
      op += len;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip == in_end) corrupt("back reference past the end of the input");
      len += *ip++;
    }
    len += 2;
    if (ip == in_end) corrupt("back reference past the end of the input");
    const std::size_t back = ((ctrl & 31u) << 8) + *ip++ + 1;
    if (static_cast<std::size_t>(op - out) < back) corrupt("back reference before the start");
    if (static_cast<std::size_t>(out_end - op) < len) corrupt("more data than declared");
    for (const unsigned char* ref = op - back; len > 0; --len) *op++ = *ref++;
  }
  if (op != out_end) {
    fail(path, "binary_compressed data decompresses to " + std::to_string(op - out) +
                   " bytes, expected " + std::to_string(out_size));
  }
}

}  // namespace vantage::point_io
