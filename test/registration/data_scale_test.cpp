// Registration at the data's own scale (registration/data_scale.hpp): street-scale scans
// keep every default exactly; small ones get every distance shrunk by one factor.
#include <gtest/gtest.h>

#include <cmath>

#include "vantage/registration/data_scale.hpp"

namespace vantage::registration {
namespace {

BoundingBox box(double side) {
  BoundingBox b;
  b.extend(Eigen::Vector3d::Zero());
  b.extend(Eigen::Vector3d::Constant(side));
  return b;
}

// Points on a grid `step` apart in the plane z = 0.
PointCloud grid(int n, double step) {
  PointCloud c;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      c.x.push_back(static_cast<float>(i * step));
      c.y.push_back(static_cast<float>(j * step));
      c.z.push_back(0.f);
    }
  return c;
}

TEST(DataScale, StreetScansKeepEveryDefault) {
  const DataScale s = scale_of_boxes({box(40), box(60), box(5)});
  EXPECT_NEAR(s.extent, 40 * std::sqrt(3.0), 1e-9);  // the median diagonal
  EXPECT_EQ(s.factor, 1);
  const PointCloud c = grid(10, 0.01);
  EXPECT_EQ(with_spacing(s, {&c}).spacing, 0);  // not measured
  const BatchConfig d;
  const BatchConfig b = scaled(d, s);
  ASSERT_EQ(b.icp.levels.size(), d.icp.levels.size());
  for (std::size_t k = 0; k < d.icp.levels.size(); ++k) {
    EXPECT_EQ(b.icp.levels[k].voxel_size, d.icp.levels[k].voxel_size);
    EXPECT_EQ(b.icp.levels[k].max_distance, d.icp.levels[k].max_distance);
  }
  EXPECT_EQ(b.max_pair_distance, d.max_pair_distance);
  EXPECT_EQ(b.graph.default_translation_sigma, d.graph.default_translation_sigma);
}

TEST(DataScale, SmallScansShrinkEveryDistanceByOneFactor) {
  // 0.1 m across with points 1 mm apart: extent / 20 m = 0.0087 would put the finest
  // correspondence distance (0.2 m scaled) at 1.7 mm, under three spacings: raised to 3 mm.
  const PointCloud c = grid(60, 0.001);
  DataScale s = scale_of_boxes({BoundingBox::of(c), BoundingBox::of(c)});
  EXPECT_NEAR(s.factor, s.extent / kStreetExtent, 1e-12);
  s = with_spacing(s, {&c, &c});
  EXPECT_NEAR(s.spacing, 0.001, 1e-6);
  EXPECT_NEAR(s.factor, 3 * 0.001 / IcpConfig{}.levels.back().max_distance, 1e-6);

  const BatchConfig d;
  const BatchConfig b = scaled(d, s);
  for (std::size_t k = 0; k < d.icp.levels.size(); ++k) {
    EXPECT_DOUBLE_EQ(b.icp.levels[k].voxel_size, d.icp.levels[k].voxel_size * s.factor);
    EXPECT_DOUBLE_EQ(b.icp.levels[k].max_distance, d.icp.levels[k].max_distance * s.factor);
    EXPECT_EQ(b.icp.levels[k].max_iterations, d.icp.levels[k].max_iterations);
  }
  EXPECT_NEAR(b.icp.levels.back().max_distance, 0.003, 1e-7);  // float spacing
  EXPECT_DOUBLE_EQ(b.icp.information_sigma_floor, d.icp.information_sigma_floor * s.factor);
  EXPECT_DOUBLE_EQ(b.max_pair_distance, d.max_pair_distance * s.factor);
  EXPECT_DOUBLE_EQ(b.graph.default_translation_sigma, d.graph.default_translation_sigma * s.factor);
  EXPECT_EQ(b.graph.default_rotation_sigma, d.graph.default_rotation_sigma);  // angles stay
  EXPECT_EQ(b.icp.min_inliers, d.icp.min_inliers);                            // counts stay
  EXPECT_NO_THROW(b.validate());

  const IncrementalConfig inc = scaled(IncrementalConfig{}, s);
  EXPECT_DOUBLE_EQ(inc.icp.levels.front().voxel_size, IcpConfig{}.levels.front().voxel_size * s.factor);
}

TEST(DataScale, NoBoxesOrEmptyCloudsLeaveTheDefaults) {
  EXPECT_EQ(scale_of_boxes({}).factor, 1);
  EXPECT_EQ(scale_of_boxes({BoundingBox{}}).factor, 1);
}

}  // namespace
}  // namespace vantage::registration
