#pragma once
// The topological localization database (seed section 4.2.4): reference omnidirectional
// images and WiFi fingerprints, each taken at a known pose inside one named region of
// the site, under one reference lighting. `vantage localize build-db` writes it,
// `vantage localize eval` reads it.
//
// File format (one file, version 1). A text header of lines, then binary records:
//
//   vantage-localization-db 1
//   site <the SITE argument given to build-db>
//   image <width> <height>                 panorama size in pixels
//   lighting <time_of_day> <overcast>      hours 0-24, cloud fraction 0-1
//   seed <seed>                            sampling and sensor-noise seed
//   spacing <metres>                       reference grid spacing
//   regions <R>                            then R lines: one region name each
//   access_points <A>                      then A lines: one access point id each
//   samples <N>
//   data
//
// followed by N records of (little-endian) int32 region, float64 x, y (metres, map
// frame), float64 heading (radians, counter-clockwise from east), float32 rssi[A]
// (dBm; kMissingRssi where the access point was not heard), uint8 image[width *
// height * 3] (rows top to bottom, r g b; column 0 looks along robot -x). The file
// ends after the last record; its size must match exactly. Names and ids may not
// contain a line break. Written atomically (temporary file + rename).
#include <cstdint>
#include <string>
#include <vector>

#include "vantage/localization/image_histogram.hpp"

namespace vantage::localization {

/// The RSSI a fingerprint records for an access point it did not hear (issue 6).
inline constexpr double kMissingRssi = -105.0;

struct DbSample {
  int region = 0;                   ///< index into LocalizationDb::regions
  double x = 0, y = 0, heading = 0; ///< metres, metres, radians
  std::vector<float> rssi;          ///< dBm per access point, kMissingRssi = not heard
  std::vector<std::uint8_t> image;  ///< width * height * 3 bytes
};

struct LocalizationDb {
  std::string site;
  int image_width = 0, image_height = 0;
  double time_of_day = 12, overcast = 0;
  std::uint64_t seed = 1;
  double spacing = 0;
  std::vector<std::string> regions;
  std::vector<std::string> access_points;
  std::vector<DbSample> samples;

  ImageView image(std::size_t sample) const {
    return {image_width, image_height, samples[sample].image.data()};
  }
  /// BadInput (naming `source`) when sizes disagree, a region index is out of range, ...
  void validate(const std::string& source = {}) const;
};

/// Writes `db` atomically; BadInput naming the path when it cannot be written.
void write_localization_db(const std::string& path, const LocalizationDb& db);
/// Reads a database; BadInput naming the file (and the header line) when it is missing,
/// not a localization database, truncated or inconsistent.
LocalizationDb read_localization_db(const std::string& path);

}  // namespace vantage::localization
