#include <cmath>
#include <string>

#include "vantage/engine/error.hpp"
#include "vantage/registration/icp.hpp"

namespace vantage::registration {

const char* to_string(RobustKernel k) noexcept {
  switch (k) {
    case RobustKernel::none: return "none";
    case RobustKernel::huber: return "huber";
    case RobustKernel::cauchy: return "cauchy";
  }
  return "?";
}

RobustKernel parse_robust_kernel(const std::string& text, const std::string& what) {
  if (text == "none") return RobustKernel::none;
  if (text == "huber") return RobustKernel::huber;
  if (text == "cauchy") return RobustKernel::cauchy;
  throw bad_input(what + ": unknown robust kernel '" + text + "' (expected none, huber or cauchy)");
}

const char* to_string(IcpStatus s) noexcept {
  switch (s) {
    case IcpStatus::failed: return "failed";
    case IcpStatus::converged: return "converged";
    case IcpStatus::max_iterations: return "max iterations";
    case IcpStatus::too_little_overlap: return "too little overlap";
  }
  return "?";
}

namespace {
void require(bool ok, const std::string& field, const std::string& rule, double value) {
  if (!ok) throw bad_input("IcpConfig." + field + " must be " + rule + ", got " + std::to_string(value));
}
}  // namespace

void IcpConfig::validate() const {
  if (levels.empty()) throw bad_input("IcpConfig.levels must hold at least one level");
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const std::string f = "levels[" + std::to_string(k) + "].";
    const IcpLevel& l = levels[k];
    require(std::isfinite(l.voxel_size) && l.voxel_size >= 0, f + "voxel_size", ">= 0 metres", l.voxel_size);
    require(std::isfinite(l.max_distance) && l.max_distance > 0, f + "max_distance", "> 0 metres", l.max_distance);
    require(l.max_iterations >= 1, f + "max_iterations", ">= 1", l.max_iterations);
  }
  require(normal_neighbors >= 3 && normal_neighbors <= 256, "normal_neighbors", "in [3, 256]", normal_neighbors);
  require(normal_min_spread >= 0 && normal_min_spread <= 1, "normal_min_spread", "in [0, 1]", normal_min_spread);
  require(std::isfinite(kernel_scale) && kernel_scale > 0, "kernel_scale", "> 0", kernel_scale);
  require(translation_epsilon >= 0, "translation_epsilon", ">= 0 metres", translation_epsilon);
  require(rotation_epsilon >= 0, "rotation_epsilon", ">= 0 radians", rotation_epsilon);
  require(error_epsilon >= 0, "error_epsilon", ">= 0", error_epsilon);
  require(min_inlier_fraction >= 0 && min_inlier_fraction <= 1, "min_inlier_fraction", "in [0, 1]",
          min_inlier_fraction);
  require(min_inliers >= 6, "min_inliers", ">= 6", static_cast<double>(min_inliers));
  require(degeneracy_ratio >= 0 && degeneracy_ratio < 1, "degeneracy_ratio", "in [0, 1)", degeneracy_ratio);
  require(information_ratio >= 0 && information_ratio < 1, "information_ratio", "in [0, 1)", information_ratio);
  require(std::isfinite(information_sigma_floor) && information_sigma_floor > 0, "information_sigma_floor",
          "> 0 metres", information_sigma_floor);
  require(chunk_points >= 1, "chunk_points", ">= 1", static_cast<double>(chunk_points));
}

IcpConfig IcpConfig::pyramid(double max_distance, int count, double finest_voxel) {
  if (!(max_distance > 0) || !std::isfinite(max_distance))
    throw bad_input("ICP max distance must be > 0 metres, got " + std::to_string(max_distance));
  if (count < 1 || count > 8) throw bad_input("ICP levels must be in [1, 8], got " + std::to_string(count));
  const double voxel = finest_voxel < 0 ? max_distance / 3 : finest_voxel;
  IcpConfig c;
  c.levels.clear();
  for (int k = count - 1; k >= 0; --k) {
    const double f = std::pow(3.0, k);
    c.levels.push_back({voxel * f, max_distance * f, 30});
  }
  return c;
}

}  // namespace vantage::registration
