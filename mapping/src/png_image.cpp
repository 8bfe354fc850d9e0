// PNG output through libpng (8-bit RGB), encoded in memory and written through
// write_file_atomically (a temporary renamed into place; a full disk names the file).
#include "vantage/mapping/png_image.hpp"

#include <png.h>

#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage::mapping {

void write_png(const std::string& path, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw bad_input("image has no pixels or a wrong pixel count", {.file = path});
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;  // the first call measures, the second encodes
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.rgb.data(), 0, nullptr))
    throw bad_input(std::string("cannot encode the PNG: ") + png.message, {.file = path});
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, image.rgb.data(), 0, nullptr))
    throw bad_input(std::string("cannot encode the PNG: ") + png.message, {.file = path});
  bytes.resize(size);
  write_file_atomically(path, bytes);
}

}  // namespace vantage::mapping
