#pragma once
// The facade coverage ceiling (issue 15): the share of the true facade area (the
// patches of facade_coverage.hpp) that at least one reachable scanner position can
// capture within the scanner's limits. Without it a coverage figure cannot say whether
// 95 % is near complete or far from it.
//
// Method. Scanner positions lie on a square grid over `bounds`, each at the ground's
// height plus the scanner's; a position counts when `reachable` says the robot can drive
// there (the roadmap from the robot's start, with its clearance) and nothing of the scene
// (a tree, a vehicle the map does not show) stands within the robot's radius of it at
// body height. A patch is capturable when the line of sight from some position to the
// patch's visible centre (offset a little outwards) is clear of every scene triangle
// (Embree) and within the scanner's limits: min and max range, the vertical field of
// view, and the grazing angle between the ray and the wall's normal. The angular step of
// the scanner is not applied: the ceiling is what a position can see, not what one sweep
// happens to sample.
//
// Converged: the grid is halved until the ceiling moves by less than
// CeilingConfig::converged (0.1 point) or CeilingConfig::max_halvings is spent; a finer
// grid holds every coarser position, so a patch once capturable stays so, and a patch
// not yet capturable is tested against the new positions only. Most patches are settled
// by one ray (the position that saw the patch before it on the same facet is tried
// first); the cost is in the patches nothing sees, each tested against every position in
// range (bench/README.md, "Coverage ceiling").
//
// Thread-safety: runs tbb::parallel_for in the calling task arena (run it inside
// Engine::execute); `reachable` is called from several threads at once. The result is
// the same at any thread count.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "vantage/hw/facade_coverage.hpp"
#include "vantage/hw/scene.hpp"
#include "vantage/hw/sensors.hpp"

namespace vantage::hw {

struct CeilingConfig {
  double spacing = 2.0;       ///< metres between positions of the first grid
  double converged = 0.001;   ///< stop halving when the ceiling moves less than this (0..1)
  int max_halvings = 2;       ///< at most spacing / 2^max_halvings
  double scanner_height = 1.0;  ///< scanner origin above the ground, metres
  double body_height = 0.5;     ///< metres above the ground where the robot's body is tested
  double body_radius = 0.5;     ///< metres: scene geometry this near makes a position unusable
  double sample_offset = 0.02;  ///< metres off the wall where a line of sight ends
  /// BadInput naming the field.
  void validate() const;
};

struct CeilingLevel {
  double spacing = 0;         ///< metres
  std::size_t positions = 0;  ///< usable positions at this spacing (all levels so far)
  double ceiling = 0;         ///< after this level (0..1)
  std::uint64_t rays = 0;     ///< lines of sight cast at this level
  double time_s = 0;
};

struct CeilingResult {
  double facade_area = 0;      ///< m^2, of the patches given
  double capturable_area = 0;  ///< m^2
  double ceiling = 0;          ///< capturable / facade (0 without facade)
  bool converged = false;      ///< the last halving moved it less than CeilingConfig::converged
  std::vector<std::uint8_t> capturable;  ///< per patch, 1 when capturable
  std::vector<CeilingLevel> levels;
  double time_s = 0;
};

/// The ceiling over `patches` (FacadeCoverage::patches()) from positions in `bounds`
/// (x, y in the scene's frame) that `reachable(x, y)` accepts. BadInput for a bad config
/// or empty bounds.
CeilingResult facade_ceiling(const Scene& scene, const std::vector<FacadePatch>& patches,
                             const Eigen::AlignedBox2d& bounds, const std::function<bool(double, double)>& reachable,
                             const ScanSettings& scan, const CeilingConfig& config = {});

}  // namespace vantage::hw
