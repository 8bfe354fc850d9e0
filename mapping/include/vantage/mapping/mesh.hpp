#pragma once
// Mesh: the plain triangle mesh the model stage delivers (seed, end of section 6: "meshes
// merged ... VripPack"), and its file format. World frame, metres.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace vantage::mapping {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  /// Indices into vertices, counter-clockwise seen from the side the scanner saw (the
  /// right-hand normal points into observed free space).
  std::vector<Eigen::Vector3i> triangles;

  bool empty() const noexcept { return triangles.empty(); }
  /// Sum of the triangles' areas, square metres.
  double area() const;
};

/// Writes a binary little-endian PLY: `element vertex` (float x y z) and `element face`
/// (list uchar int vertex_indices), through a temporary file renamed into place (never a
/// partial file). BadInput naming the path when it cannot be written.
void write_mesh_ply(const std::string& path, const Mesh& mesh);

/// Reads what write_mesh_ply wrote (binary little-endian, float vertices, triangles);
/// BadInput naming the file otherwise. For tests and tools.
Mesh read_mesh_ply(const std::string& path);

}  // namespace vantage::mapping
