// MapProjection on PROJ: one context and one pipeline per projection, guarded by a
// mutex because PROJ objects must not be used from two threads at once.
#include <proj.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <string>

#include "vantage/engine/error.hpp"
#include "vantage/storage/site_projection.hpp"

namespace vantage {

struct MapProjection::Impl {
  PJ_CONTEXT* ctx = nullptr;
  PJ* pj = nullptr;
  std::mutex mutex;

  explicit Impl(const MapFrame& frame) {
    ctx = proj_context_create();
    // A pipeline string needs no proj.db; degrees in, metres out. k=1 so that
    // distances are true at the origin (the map's centre).
    char text[320];
    std::snprintf(text, sizeof text,
                  "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad "
                  "+step +proj=tmerc +lat_0=%.12f +lon_0=%.12f +k=1 +x_0=0 +y_0=0 "
                  "+ellps=WGS84",
                  frame.origin_lat, frame.origin_lon);
    pj = proj_create(ctx, text);
    if (!pj) {
      const std::string reason = proj_context_errno_string(ctx, proj_context_errno(ctx));
      proj_context_destroy(ctx);
      throw runtime_failure("PROJ cannot build the map projection (" + std::string(text) +
                            "): " + reason);
    }
  }
  ~Impl() {
    proj_destroy(pj);
    proj_context_destroy(ctx);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  Point2 apply(PJ_DIRECTION direction, Point2 p) {
    std::lock_guard lock(mutex);
    const PJ_COORD out = proj_trans(pj, direction, proj_coord(p.x(), p.y(), 0, 0));
    const double x = out.xy.x, y = out.xy.y;
    // PROJ signals failure with HUGE_VAL.
    if (!std::isfinite(x) || !std::isfinite(y)) {
      proj_errno_reset(pj);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      return {nan, nan};
    }
    return {x, y};
  }
};

MapProjection::MapProjection(const MapFrame& frame) : frame_(frame) {
  if (frame.crs == MapFrame::Crs::wgs84) impl_ = std::make_unique<Impl>(frame);
}

MapProjection::~MapProjection() = default;

MapProjection::MapProjection(const MapProjection& other) : MapProjection(other.frame_) {}

MapProjection& MapProjection::operator=(const MapProjection& other) {
  if (this != &other) *this = MapProjection(other.frame_);
  return *this;
}

MapProjection::MapProjection(MapProjection&& other) noexcept = default;
MapProjection& MapProjection::operator=(MapProjection&& other) noexcept = default;

Point2 MapProjection::to_local(Point2 input) const {
  return impl_ ? impl_->apply(PJ_FWD, input) : input;
}

Point2 MapProjection::to_input(Point2 local) const {
  return impl_ ? impl_->apply(PJ_INV, local) : local;
}

}  // namespace vantage
