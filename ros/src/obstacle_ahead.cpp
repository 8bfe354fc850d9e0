#include "vantage/ros/obstacle_ahead.hpp"

#include <cmath>

namespace vantage::ros {

std::optional<Point2> obstacle_ahead(const PointCloud& p, const BodyShape& shape) {
  std::optional<Point2> best;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double x = p.x[i], y = p.y[i], z = p.z[i];
    if (!(x > 0) || x > shape.reach || std::abs(y) > shape.half_width) continue;
    if (z < shape.clearance || z > shape.body_height) continue;
    if (!best || x < best->x()) best = Point2(x, y);
  }
  return best;
}

}  // namespace vantage::ros
