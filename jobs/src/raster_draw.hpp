#pragma once
// Internal: drawing on an RgbImage for the PNG figures (the WiFi coverage of seed Fig. 12,
// the evaluation's curves): filled rectangles, lines, and text in a 3 x 5 pixel font
// (digits, letters drawn as capitals, a few signs).
#include <cstdint>
#include <string>

#include "vantage/mapping/png_image.hpp"

namespace vantage::jobs::raster {

/// Fills [x0, x1) x [y0, y1), clipped to the image.
void rect(mapping::RgbImage& img, int x0, int y0, int x1, int y1, std::uint32_t colour);
/// A line `width` pixels wide from (x0, y0) to (x1, y1), clipped.
void line(mapping::RgbImage& img, double x0, double y0, double x1, double y1, std::uint32_t colour, int width = 1);
/// Text with its top left corner at (x, y), each font pixel `size` image pixels; returns
/// the x after the last glyph. Characters the font lacks are drawn blank.
int text(mapping::RgbImage& img, int x, int y, const std::string& s, int size, std::uint32_t colour);
/// Width in pixels of `s` drawn at `size`.
int text_width(const std::string& s, int size);

}  // namespace vantage::jobs::raster
