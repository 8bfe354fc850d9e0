#pragma once
// Internal: cutting a scene's true facades into visible patches (facade_coverage.hpp
// explains what counts and why), laid out facet by facet on each facet's patch grid so
// that facade_coverage.cpp can find a point's patch by arithmetic.
#include <cstdint>
#include <vector>

#include "vantage/hw/facade_coverage.hpp"

namespace vantage::hw::detail {

/// One planar facet's grid: a world point p has facet coordinates u = U.p - u0,
/// v = V.p - v0 and lies in cell (floor(u / s), floor(v / s)) of `ni` x `nj` cells.
struct FacetGrid {
  Eigen::Vector3d n{1, 0, 0}, U{0, 1, 0}, V{0, 0, 1};  ///< outward normal, along, up
  double d = 0, u0 = 0, v0 = 0;                        ///< plane n.p = d; grid origin
  std::int64_t ni = 0, nj = 0;                         ///< cells along u and v
  std::size_t first = 0;       ///< index of cell (0, 0) in FacadeLayout::cells
  std::size_t first_patch = 0, patch_count = 0;  ///< its patches in FacadeLayout::patches
};

struct FacadeLayout {
  static constexpr std::uint32_t kNoPatch = 0xFFFFFFFFu;
  std::vector<FacadePatch> patches;  ///< facet by facet, cells row-major (v, then u)
  std::vector<FacetGrid> facets;     ///< in order of their first triangle
  std::vector<std::uint32_t> cells;  ///< per facet nj rows of ni: patch index or kNoPatch
};

/// Deterministic whatever the thread count (tbb::parallel_for over facets in the calling
/// arena). config must be valid.
FacadeLayout build_facade_layout(const Scene& scene, const FacadeCoverageConfig& config);

}  // namespace vantage::hw::detail
