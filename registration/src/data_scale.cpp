// Registration at the data's own scale (data_scale.hpp).
#include "vantage/registration/data_scale.hpp"

#include <algorithm>
#include <cmath>

#include "kdtree.hpp"

namespace vantage::registration {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The finest correspondence distance of the street schedule (IcpConfig's last level).
double street_finest_distance() { return IcpConfig{}.levels.back().max_distance; }

// Median distance from about 256 points of `cloud` to their nearest other point.
double spacing_of(const PointCloud& cloud) {
  if (cloud.size() < 2) return 0;
  const detail::Points points = detail::to_points(cloud, Pose::Identity());
  const detail::KdTree tree(points);
  const std::size_t step = std::max<std::size_t>(1, points.size() / 256);
  std::vector<double> d;
  for (std::size_t i = 0; i < points.size(); i += step) {
    std::uint32_t index[2];
    float d2[2];
    if (tree.knn(points[i], 2, index, d2) == 2) d.push_back(std::sqrt(static_cast<double>(d2[1])));
  }
  return median(std::move(d));
}

}  // namespace

DataScale scale_of_boxes(const std::vector<BoundingBox>& boxes) {
  std::vector<double> diagonals;
  for (const auto& b : boxes)
    if (!b.empty()) diagonals.push_back((b.max - b.min).norm());
  DataScale s;
  s.extent = median(std::move(diagonals));
  s.factor = s.extent > 0 && s.extent < kStreetExtent ? s.extent / kStreetExtent : 1.0;
  return s;
}

DataScale with_spacing(DataScale scale, const std::vector<const PointCloud*>& clouds) {
  if (scale.factor >= 1 || clouds.empty()) return scale;
  const std::size_t step = std::max<std::size_t>(1, (clouds.size() + 7) / 8);
  std::vector<double> spacings;
  for (std::size_t i = 0; i < clouds.size(); i += step)
    if (const double s = spacing_of(*clouds[i]); s > 0) spacings.push_back(s);
  scale.spacing = median(std::move(spacings));
  // Three spacings at the finest level, or the finest level matches too few neighbours.
  scale.factor = std::min(1.0, std::max(scale.factor, 3 * scale.spacing / street_finest_distance()));
  return scale;
}

DataScale scale_of_store(const ScanStore& store, const std::vector<ScanInfo>& infos) {
  std::vector<BoundingBox> boxes;
  for (const auto& info : infos) boxes.push_back(info.bbox);
  const DataScale s = scale_of_boxes(boxes);
  if (s.factor >= 1) return s;
  std::vector<PointCloud> sample;
  const std::size_t step = std::max<std::size_t>(1, (infos.size() + 7) / 8);
  for (std::size_t i = 0; i < infos.size(); i += step) sample.push_back(store.read_scan(infos[i].id));
  std::vector<const PointCloud*> clouds;
  for (const auto& c : sample) clouds.push_back(&c);
  return with_spacing(s, clouds);
}

IcpConfig scaled(IcpConfig c, const DataScale& scale) {
  const double f = scale.factor;
  if (f == 1) return c;
  for (auto& level : c.levels) {
    level.voxel_size *= f;
    level.max_distance *= f;
  }
  c.translation_epsilon *= f;
  c.information_sigma_floor *= f;
  return c;
}

BatchConfig scaled(BatchConfig c, const DataScale& scale) {
  const double f = scale.factor;
  if (f == 1) return c;
  c.icp = scaled(c.icp, scale);
  c.max_pair_distance *= f;
  c.graph.edge_translation_floor *= f;
  c.graph.default_translation_sigma *= f;
  return c;
}

IncrementalConfig scaled(IncrementalConfig c, const DataScale& scale) {
  c.icp = scaled(c.icp, scale);
  c.model_voxel *= scale.factor;
  return c;
}

}  // namespace vantage::registration
