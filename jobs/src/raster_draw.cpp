#include "raster_draw.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace vantage::jobs::raster {

namespace {

// Each glyph is five rows of three bits, top row first.
const char* glyph(char ch) {
  switch (std::toupper(static_cast<unsigned char>(ch))) {
    case '0': return "111101101101111";
    case '1': return "010110010010111";
    case '2': return "111001111100111";
    case '3': return "111001111001111";
    case '4': return "101101111001001";
    case '5': return "111100111001111";
    case '6': return "111100111101111";
    case '7': return "111001001001001";
    case '8': return "111101111101111";
    case '9': return "111101111001111";
    case 'A': return "010101111101101";
    case 'B': return "110101110101110";
    case 'C': return "011100100100011";
    case 'D': return "110101101101110";
    case 'E': return "111100110100111";
    case 'F': return "111100110100100";
    case 'G': return "011100101101011";
    case 'H': return "101101111101101";
    case 'I': return "111010010010111";
    case 'J': return "001001001101010";
    case 'K': return "101101110101101";
    case 'L': return "100100100100111";
    case 'M': return "101111111101101";
    case 'N': return "110101101101101";
    case 'O': return "010101101101010";
    case 'P': return "110101110100100";
    case 'Q': return "010101101110011";
    case 'R': return "110101110101101";
    case 'S': return "011100010001110";
    case 'T': return "111010010010010";
    case 'U': return "101101101101111";
    case 'V': return "101101101101010";
    case 'W': return "101101111111101";
    case 'X': return "101101010101101";
    case 'Y': return "101101010010010";
    case 'Z': return "111001010100111";
    case '-': return "000000111000000";
    case '+': return "000010111010000";
    case '%': return "101001010100101";
    case '.': return "000000000000010";
    case ',': return "000000000010100";
    case ':': return "000010000010000";
    case '/': return "001001010100100";
    case '(': return "010100100100010";
    case ')': return "010001001001010";
    case '=': return "000111000111000";
    case '\'': return "010010000000000";
    default: return "000000000000000";
  }
}

}  // namespace

void rect(mapping::RgbImage& img, int x0, int y0, int x1, int y1, std::uint32_t c) {
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) img.put(x, y, c);
}

void line(mapping::RgbImage& img, double x0, double y0, double x1, double y1, std::uint32_t c, int width) {
  const double n = std::max({std::abs(x1 - x0), std::abs(y1 - y0), 1.0});
  const int lo = -(width - 1) / 2, hi = width / 2;
  for (int k = 0; k <= static_cast<int>(std::ceil(n)); ++k) {
    const double t = k / std::ceil(n);
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0))), y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    rect(img, x + lo, y + lo, x + hi + 1, y + hi + 1, c);
  }
}

int text(mapping::RgbImage& img, int x, int y, const std::string& s, int size, std::uint32_t c) {
  for (char ch : s) {
    const char* g = glyph(ch);
    for (int r = 0; r < 5; ++r)
      for (int col = 0; col < 3; ++col)
        if (g[r * 3 + col] == '1') rect(img, x + col * size, y + r * size, x + (col + 1) * size, y + (r + 1) * size, c);
    x += 4 * size;
  }
  return x;
}

int text_width(const std::string& s, int size) { return static_cast<int>(s.size()) * 4 * size - size; }

}  // namespace vantage::jobs::raster
