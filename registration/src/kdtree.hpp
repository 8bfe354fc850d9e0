#pragma once
// Internal: contiguous float points, the nanoflann k-d tree over them, and the
// downsampling and PCA normals ICP needs on that layout. nanoflann stays in this
// header, which only registration/src includes.
#include <nanoflann.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage::registration::detail {

using Points = std::vector<Eigen::Vector3f>;

/// nanoflann's dataset interface over Points.
struct PointsAdaptor {
  const Points* points = nullptr;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

/// Result set for one nearest neighbour within a radius: the search prunes with the
/// radius from the start, which is what makes ICP's correspondence step cheap.
class NearestWithin {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;
  explicit NearestWithin(float radius2) : best_(radius2) {}
  bool addPoint(float dist, std::uint32_t index) {
    if (dist < best_) {
      best_ = dist;
      index_ = index;
      found_ = true;
    }
    return true;
  }
  float worstDist() const { return best_; }
  bool full() const { return found_; }
  std::size_t size() const { return found_ ? 1 : 0; }
  bool found() const { return found_; }
  std::uint32_t index() const { return index_; }
  float distance2() const { return best_; }

 private:
  float best_;
  std::uint32_t index_ = 0;
  bool found_ = false;
};

class KdTree {
 public:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                                   PointsAdaptor, 3, std::uint32_t>;
  /// `points` must outlive the tree and not change.
  explicit KdTree(const Points& points) : adaptor_{&points} {
    tree_ = std::make_unique<Tree>(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
  /// Nearest point within sqrt(max_d2); false when none.
  bool nearest(const Eigen::Vector3f& q, float max_d2, std::uint32_t& index, float& d2) const {
    NearestWithin rs(max_d2);
    tree_->findNeighbors(rs, q.data(), nanoflann::SearchParams(0, 0, false));
    if (!rs.found()) return false;
    index = rs.index();
    d2 = rs.distance2();
    return true;
  }
  /// k nearest (sorted), returns how many were found.
  std::size_t knn(const Eigen::Vector3f& q, std::size_t k, std::uint32_t* index, float* d2) const {
    return tree_->knnSearch(q.data(), k, index, d2);
  }

 private:
  PointsAdaptor adaptor_;
  std::unique_ptr<Tree> tree_;
};

/// The cloud's points with T applied.
Points to_points(const PointCloud& cloud, const Pose& T);
/// Voxel centroids in voxel-key order (see preprocess.hpp); voxel <= 0 copies.
/// `intensity_in`/`intensity_out` optional (null to skip).
Points voxel_downsample(const Points& in, double voxel, const std::vector<float>* intensity_in = nullptr,
                        std::vector<float>* intensity_out = nullptr);
/// PCA normals (unit, sign arbitrary; NaN where no plane) from k nearest in `tree`;
/// min_spread as in preprocess.hpp.
Points estimate_normals(const Points& points, const KdTree& tree, int k, double min_spread);

}  // namespace vantage::registration::detail
