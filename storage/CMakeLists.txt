# Site-map input: PROJ for lon/lat projection, pugixml for OSM XML, nlohmann for
# GeoJSON, Boost.Geometry (header-only) for validity and merging.
find_package(PROJ CONFIG REQUIRED)
find_package(pugixml REQUIRED)
find_package(Boost 1.74 REQUIRED)

vantage_module(storage
  PUBLIC_DEPS vantage::engine Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::SQLITE3 PkgConfig::ZSTD PROJ::proj pugixml::pugixml
    nlohmann_json::nlohmann_json Boost::headers)
