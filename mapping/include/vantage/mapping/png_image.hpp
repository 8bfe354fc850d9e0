#pragma once
// A tiny RGB image and its PNG writer (libpng), for figures such as seed Fig. 14.
#include <cstdint>
#include <string>
#include <vector>

namespace vantage::mapping {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major from the top row, 3 bytes per pixel

  RgbImage(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}
  void put(int x, int y, std::uint32_t color) {
    std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
    p[0] = static_cast<std::uint8_t>(color >> 16);
    p[1] = static_cast<std::uint8_t>(color >> 8);
    p[2] = static_cast<std::uint8_t>(color);
  }
};

/// Writes an 8-bit RGB PNG through a temporary file renamed into place; throws a
/// BadInput Error naming the path when it cannot be written.
void write_png(const std::string& path, const RgbImage& image);

}  // namespace vantage::mapping
