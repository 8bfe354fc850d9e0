#pragma once
// Private to the site-map cropper (site_map_crop.cpp): the two format-specific
// passes, each on its own parser (site_map_crop_osm.cpp on pugixml,
// site_map_crop_geojson.cpp on nlohmann-json), so that neither leaks into a header.
#include <cstddef>
#include <optional>
#include <string>

#include "vantage/storage/site_map_crop.hpp"

namespace vantage::site_map_detail {

struct CroppedText {
  std::string text;  ///< the cropped map, ready to write
  std::size_t nodes = 0, ways = 0, relations = 0;  ///< OSM elements kept
  std::size_t features = 0;                         ///< GeoJSON features kept
  /// The box around every coordinate of the input, for the empty-crop message.
  std::optional<CropBox> extent;
};

/// `text` is the input map (already read by read_site_map, so it parses); `path`
/// names it in errors.
CroppedText crop_osm(const std::string& text, const std::string& path, const CropBox& box);
CroppedText crop_geojson(const std::string& text, const std::string& path, const CropBox& box);

/// Grows `extent` to hold (x, y).
void extend(std::optional<CropBox>& extent, double x, double y);

}  // namespace vantage::site_map_detail
