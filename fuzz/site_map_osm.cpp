// Fuzz target: OpenStreetMap XML site maps (storage/src/site_map_osm.cpp) and the map checks
// behind read_site_map(): CRS detection, projection, the bound on local coordinates,
// polygon validity and orientation, the merge of overlapping buildings; then the
// footprint dissolve every mission runs on the map.
#include "fuzz_support.hpp"
#include "vantage/storage/site_map.hpp"
#include "vantage/storage/site_map_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vantage;
  return fuzz::expect_bad_input_only([&] {
    SiteMap map = parse_site_map(std::string(fuzz::text_of(data, size)), "input.osm");
    dissolve_footprints(map, 0.9);
  });
}
