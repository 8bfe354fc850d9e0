// PNG output through libpng (8-bit RGB), written to a temporary file and renamed.
#include "vantage/mapping/png_image.hpp"

#include <png.h>

#include <cstdio>
#include <filesystem>

#include "vantage/engine/error.hpp"

namespace vantage::mapping {

namespace {
// libpng reports errors by longjmp back here; nothing is modified after setjmp.
bool encode(png_structp png, png_infop info, std::FILE* f, const RgbImage& image) {
  if (setjmp(png_jmpbuf(png)) != 0) return false;
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, &image.rgb[static_cast<std::size_t>(y) * image.width * 3]);
  png_write_end(png, nullptr);
  return true;
}
}  // namespace

void write_png(const std::string& path, const RgbImage& image) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw bad_input("cannot create the PNG file", {.file = path});
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  bool ok = png && info && encode(png, info, f, image);
  png_destroy_write_struct(&png, &info);
  ok = (std::fclose(f) == 0) && ok;
  std::error_code ec;
  if (ok) std::filesystem::rename(tmp, path, ec);
  if (!ok || ec) {
    std::filesystem::remove(tmp, ec);
    throw bad_input("cannot write the PNG file", {.file = path});
  }
}

}  // namespace vantage::mapping
