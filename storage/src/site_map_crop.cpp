// crop_site_map(): read and check the input with the site-map reader, cut it with the
// format's own pass (site_map_crop_osm.cpp, site_map_crop_geojson.cpp), read the cut
// back the same way to count what a planner will see, and only then write it.
#include "vantage/storage/site_map_crop.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>

#include "site_map_crop_internal.hpp"
#include "site_map_internal.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage {

using namespace site_map_detail;

namespace {

std::string format_number(double v) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, v);
  return ec == std::errc() ? std::string(text, end) : std::to_string(v);
}

std::size_t building_count(const SiteMap& map) { return map.of_kind(FeatureKind::building).size(); }

// The checks on -o that need no map: not the input itself, in a folder that exists.
void check_output(const std::string& input, const std::string& output) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::equivalent(input, output, ec))
    throw bad_input("the output is the input map; refusing to overwrite it (choose another -o)",
                    {.file = output});
  if (fs::is_directory(output, ec))
    throw bad_input("the output is a folder, not a file", {.file = output});
  const fs::path folder = fs::path(output).parent_path();
  if (!folder.empty() && !fs::is_directory(folder, ec))
    throw bad_input("the output folder " + folder.string() + " does not exist", {.file = output});
}

}  // namespace

void CropBox::validate(bool lon_lat) const {
  const std::string at = "--bbox " + to_string() + ": ";
  const char* names[] = {"LON0", "LAT0", "LON1", "LAT1"};
  const double values[] = {x0, y0, x1, y1};
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(values[i]))
      throw bad_input(at + names[i] + " is not a finite number");
  if (!(x0 < x1))
    throw bad_input(at + "LON0 (" + format_number(x0) + ") must be less than LON1 (" +
                    format_number(x1) + "): the order is west,south,east,north");
  if (!(y0 < y1))
    throw bad_input(at + "LAT0 (" + format_number(y0) + ") must be less than LAT1 (" +
                    format_number(y1) + "): the order is west,south,east,north");
  if (!lon_lat) return;
  for (int i = 0; i < 4; ++i) {
    const double limit = i % 2 == 0 ? 180 : 90;
    if (std::abs(values[i]) > limit)
      throw bad_input(at + names[i] + " (" + format_number(values[i]) + ") is outside [-" +
                      format_number(limit) + ", " + format_number(limit) +
                      "]: the map is WGS84 longitude/latitude in degrees");
  }
}

std::string CropBox::to_string() const {
  return format_number(x0) + "," + format_number(y0) + "," + format_number(x1) + "," +
         format_number(y1);
}

CropBox parse_crop_box(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma == std::string::npos ? comma : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  const std::string at = "--bbox '" + text + "': ";
  if (parts.size() != 4)
    throw bad_input(at + "expected four comma-separated numbers LON0,LAT0,LON1,LAT1, found " +
                    std::to_string(parts.size()) + " value" + (parts.size() == 1 ? "" : "s"));
  double v[4];
  const char* names[] = {"LON0", "LAT0", "LON1", "LAT1"};
  for (int i = 0; i < 4; ++i) {
    const auto number = parse_number(parts[i]);
    if (!number)
      throw bad_input(at + names[i] + " '" + parts[i] + "' is not a finite number");
    v[i] = *number;
  }
  const CropBox box{v[0], v[1], v[2], v[3]};
  box.validate(false);
  return box;
}

namespace site_map_detail {

void extend(std::optional<CropBox>& extent, double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  if (!extent) {
    extent = CropBox{x, y, x, y};
    return;
  }
  extent->x0 = std::min(extent->x0, x);
  extent->y0 = std::min(extent->y0, y);
  extent->x1 = std::max(extent->x1, x);
  extent->y1 = std::max(extent->y1, y);
}

}  // namespace site_map_detail

SiteMapCropResult crop_site_map(const std::string& input, const CropBox& box,
                                const std::string& output) {
  box.validate(false);
  check_output(input, output);
  const std::string text = read_map_file(input);
  const SiteMap original = read_site_map_text(text, input, {});
  const bool lon_lat = original.frame.crs == MapFrame::Crs::wgs84;
  box.validate(lon_lat);

  SiteMapCropResult result;
  result.osm = looks_like_xml(text);
  result.input_buildings = building_count(original);
  CroppedText cut = result.osm ? crop_osm(text, input, box) : crop_geojson(text, input, box);
  result.nodes = cut.nodes;
  result.ways = cut.ways;
  result.relations = cut.relations;
  result.features = cut.features;

  // Read back as `map info OUT` will: a cut with no polygon at all is not a map, which
  // here means no building kept.
  try {
    SiteMap cropped = read_site_map_text(cut.text, output, {});
    result.buildings = building_count(cropped);
    result.warnings = std::move(cropped.warnings);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::BadInput) throw;
    result.buildings = 0;
  }
  if (result.buildings == 0) {
    std::string what = "--bbox " + box.to_string() + " keeps no building: the map has " +
                       std::to_string(result.input_buildings) + " building" +
                       (result.input_buildings == 1 ? "" : "s");
    if (cut.extent)
      what += ", and its data spans " + cut.extent->to_string() +
              (lon_lat ? " (LON0,LAT0,LON1,LAT1)" : " (x0,y0,x1,y1)");
    throw bad_input(what, {.file = input});
  }
  write_file_atomically(output, cut.text);
  return result;
}

}  // namespace vantage
