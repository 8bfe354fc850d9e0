#pragma once
// Pose: a rigid transform, Eigen::Isometry3d, named T_target_source (DESIGN.md):
// T_world_scan maps points from the scan (scanner) frame to the world frame.
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace vantage {

using Pose = Eigen::Isometry3d;

/// Parses "tx,ty,tz,qx,qy,qz,qw" (metres; unit quaternion, normalised here).
/// Throws a BadInput Error naming `what` (e.g. "--pose") on a malformed value.
Pose parse_pose(const std::string& text, const std::string& what);

/// Parses the comma-separated numbers of a command-line position such as --from X,Y
/// or --at X,Y[,HEADING]: between `min_count` and `max_count` finite numbers, each the
/// whole of its field but for spaces around it (no trailing text, no empty field).
/// Throws a BadInput Error "WHAT 'TEXT': expected FORM" otherwise.
std::vector<double> parse_numbers(const std::string& text, const std::string& what, std::size_t min_count,
                                  std::size_t max_count, const std::string& form);

/// Formats as "tx,ty,tz,qx,qy,qz,qw".
std::string format_pose(const Pose& pose);

/// Row-major 4x4 matrix, as written in JSON outputs.
std::array<double, 16> pose_to_row_major(const Pose& pose);
Pose pose_from_row_major(const std::array<double, 16>& m);

}  // namespace vantage
