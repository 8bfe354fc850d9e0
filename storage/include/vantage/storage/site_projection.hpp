#pragma once
// MapProjection: between a site map's input coordinates and its local metric frame
// (MapFrame). For local_metres it is the identity; for wgs84 the input is (longitude,
// latitude) in degrees, GeoJSON's axis order, and the local frame is a transverse
// Mercator projection (scale 1, WGS84 ellipsoid) centred on the frame's origin: x
// east, y north, metres. Its scale error is about 1e-7 at 3 km from the origin,
// well under a centimetre across a campus. Writers use to_input() to put results
// (views.geojson) back in the input's CRS.
//
// Thread-safe: the PROJ object is guarded, so one projection may be shared.
#include <memory>

#include "vantage/storage/site_map.hpp"

namespace vantage {

class MapProjection {
 public:
  /// Runtime Error when PROJ cannot build the projection.
  explicit MapProjection(const MapFrame& frame);
  ~MapProjection();
  MapProjection(const MapProjection& other);
  MapProjection& operator=(const MapProjection& other);
  MapProjection(MapProjection&& other) noexcept;
  MapProjection& operator=(MapProjection&& other) noexcept;

  const MapFrame& frame() const noexcept { return frame_; }
  bool is_identity() const noexcept { return frame_.crs == MapFrame::Crs::local_metres; }

  /// Input coordinates (metres, or lon/lat degrees) to the local frame (metres).
  /// Non-finite output (a point PROJ cannot project) comes back as NaN.
  Point2 to_local(Point2 input) const;
  /// Local frame (metres) to input coordinates.
  Point2 to_input(Point2 local) const;

 private:
  struct Impl;
  MapFrame frame_;
  std::unique_ptr<Impl> impl_;  ///< null for local_metres
};

}  // namespace vantage
