#pragma once
// Cutting a mission-size site out of a large site map (`vantage map crop`): the
// features near a bounding box, whole, in the input's own format, so that the result
// reads with read_site_map() (site_map_io.hpp) like the original.
//
// OSM XML in, OSM XML out, with the "complete_ways" strategy of `osmium extract`:
//   - every way with at least one node inside the box is kept with all its nodes, so
//     building rings stay whole;
//   - every relation with a kept member (node, way or relation) is kept; a kept
//     type=multipolygon relation also keeps all its member ways and their nodes, so
//     that its outer and inner rings close;
//   - nodes inside the box that carry tags are kept;
//   - everything kept stays in its original order with its attributes and tags; the
//     <bounds> element is replaced by (or, when absent, inserted as) the box.
// Members that the input itself lacks (a bounding-box export's cut relations) stay
// absent; the reader skips what they leave incomplete, with a warning.
//
// GeoJSON in, GeoJSON out: every feature with any vertex inside the box is kept
// whole with its properties and id; the others, and features without geometry, are
// dropped. A top-level "bbox" member is replaced by the box. The box is in the map's
// own coordinates: longitude/latitude degrees for a lon/lat map, metres for a
// local-metre map. A `site` feature with no vertex in the box is dropped too, and
// the reader then makes the site from the buildings kept.
//
// "Inside" is closed: a vertex on the box's edge is inside.
#include <cstddef>
#include <string>
#include <vector>

namespace vantage {

/// An axis-aligned box in the map's input coordinates: x is longitude (or east,
/// metres), y latitude (or north, metres).
struct CropBox {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< LON0, LAT0, LON1, LAT1

  /// BadInput naming the fault (a value not finite, LON0 >= LON1, LAT0 >= LAT1, and
  /// for lon_lat a value outside [-180, 180] x [-90, 90]). Messages name the CLI's
  /// --bbox flag.
  void validate(bool lon_lat) const;
  bool contains(double x, double y) const noexcept {
    return x >= x0 && x <= x1 && y >= y0 && y <= y1;
  }
  /// "LON0,LAT0,LON1,LAT1" with every digit needed to read the numbers back.
  std::string to_string() const;
};

/// Parses "LON0,LAT0,LON1,LAT1" (four numbers; spaces around them allowed) and
/// validates it as far as the map's CRS is not needed (finite, ordered). BadInput
/// naming --bbox and the fault.
CropBox parse_crop_box(const std::string& text);

struct SiteMapCropResult {
  bool osm = false;                ///< OSM XML (else GeoJSON)
  std::size_t buildings = 0;       ///< in the output, as read_site_map() reads it
  std::size_t input_buildings = 0; ///< in the input, read the same way
  std::size_t nodes = 0, ways = 0, relations = 0;  ///< OSM elements written
  std::size_t features = 0;        ///< GeoJSON features written
  /// The reader's warnings on the output (skipped incomplete relations, merged
  /// overlaps), as `vantage map info OUT` would print them.
  std::vector<std::string> warnings;
};

/// Crops the map at `input` to `box` and writes the result to `output` atomically
/// (write_file_atomically, atomic_file.hpp): on any error no output file is left and
/// an existing one is untouched. BadInput, naming the file or --bbox, when
///   - the input does not read as a site map (the reader's own error),
///   - the box is invalid for the map (CropBox::validate; OSM is always lon/lat),
///   - `output` is the input file, or its folder does not exist,
///   - the crop keeps no building (naming the box and the map's building count).
SiteMapCropResult crop_site_map(const std::string& input, const CropBox& box,
                                const std::string& output);

}  // namespace vantage
