// Mesh files of the scene: OBJ/PLY input for external meshes, binary PLY output of
// the ground truth.
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>

#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"
#include "vantage/hw/site_scene.hpp"

namespace vantage::hw {

namespace {

void check_indices(const std::string& path, std::size_t nv, const std::vector<Eigen::Vector3i>& ts) {
  for (std::size_t i = 0; i < ts.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (ts[i][k] < 0 || static_cast<std::size_t>(ts[i][k]) >= nv) {
        throw bad_input("face " + std::to_string(i) + " names vertex " + std::to_string(ts[i][k]) +
                            " of " + std::to_string(nv), {.file = path});
      }
    }
  }
}

// OBJ: `v x y z` and `f a b c ...` (1-based or negative indices, `a/t/n` forms);
// polygons are fanned into triangles; other lines are skipped.
void read_obj(const std::string& path, std::istream& in, std::vector<Eigen::Vector3f>& vs,
              std::vector<Eigen::Vector3i>& ts) {
  std::string line;
  std::int64_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      float x, y, z;
      if (!(s >> x >> y >> z)) throw bad_input("malformed vertex", {.file = path, .line = lineno});
      vs.emplace_back(x, y, z);
    } else if (tag == "f") {
      std::vector<int> ids;
      std::string tok;
      while (s >> tok) {
        // The index is the whole of `tok` up to the first '/': std::stoi would read
        // "1e3" as 1 and "12x" as 12.
        const std::string_view index(tok.data(), std::min(tok.size(), tok.find('/')));
        long long i = 0;
        const auto [end, ec] = std::from_chars(index.data(), index.data() + index.size(), i);
        if (index.empty() || ec != std::errc() || end != index.data() + index.size())
          throw bad_input("malformed face index '" + tok + "'", {.file = path, .line = lineno});
        const long long resolved = i < 0 ? static_cast<long long>(vs.size()) + i : i - 1;
        if (i == 0 || resolved < 0 || resolved > std::numeric_limits<int>::max())
          throw bad_input("face index " + std::string(index) + " names no vertex (" +
                              std::to_string(vs.size()) + " so far; OBJ counts from 1)",
                          {.file = path, .line = lineno});
        ids.push_back(static_cast<int>(resolved));
      }
      if (ids.size() < 3) throw bad_input("a face needs 3 vertices", {.file = path, .line = lineno});
      for (std::size_t k = 1; k + 1 < ids.size(); ++k) ts.emplace_back(ids[0], ids[k], ids[k + 1]);
    }
  }
}

// PLY, ascii only: vertex element with x y z first, face element of vertex index lists.
void read_ply_ascii(const std::string& path, std::istream& in, std::vector<Eigen::Vector3f>& vs,
                    std::vector<Eigen::Vector3i>& ts) {
  std::string line;
  std::size_t nv = 0, nf = 0, vprops = 0;
  std::string current;
  bool ascii = false;
  std::int64_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "format") {
      std::string f;
      s >> f;
      ascii = f == "ascii";
    } else if (tag == "element") {
      std::string count;
      std::size_t n = 0;
      s >> current >> count;
      const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), n);
      if (count.empty() || ec != std::errc() || end != count.data() + count.size())
        throw bad_input("bad element count '" + count + "' (a whole number)", {.file = path, .line = lineno});
      if (current == "vertex") nv = n;
      if (current == "face") nf = n;
    } else if (tag == "property" && current == "vertex") {
      ++vprops;
    } else if (tag == "end_header") {
      break;
    }
  }
  if (!ascii) throw bad_input("only ascii PLY meshes are read (convert binary ones, or use OBJ)", {.file = path});
  for (std::size_t i = 0; i < nv; ++i) {
    ++lineno;
    if (!std::getline(in, line)) throw bad_input("file ends inside the vertices", {.file = path});
    std::istringstream s(line);
    float x, y, z;
    if (vprops < 3 || !(s >> x >> y >> z)) throw bad_input("malformed vertex", {.file = path, .line = lineno});
    vs.emplace_back(x, y, z);
  }
  for (std::size_t i = 0; i < nf; ++i) {
    ++lineno;
    if (!std::getline(in, line)) throw bad_input("file ends inside the faces", {.file = path});
    std::istringstream s(line);
    int n = 0;
    s >> n;
    // The indices are read from the line, not allocated from its count: a count of
    // 2^31 - 1 on a short line is a malformed face, not 8 GB.
    std::vector<int> ids;
    for (int id = 0; n >= 3 && static_cast<int>(ids.size()) < n && s >> id;) ids.push_back(id);
    if (n < 3 || static_cast<int>(ids.size()) != n) throw bad_input("malformed face", {.file = path, .line = lineno});
    for (int k = 1; k + 1 < n; ++k) ts.emplace_back(ids[0], ids[k], ids[k + 1]);
  }
}

}  // namespace

void read_mesh_file(const std::string& path, std::vector<Eigen::Vector3f>& vertices,
                    std::vector<Eigen::Vector3i>& triangles) {
  // A device or a FIFO (/dev/zero, /dev/stdin) would never end or never come.
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw bad_input("the mesh is not a regular file", {.file = path});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw bad_input("cannot open the mesh file", {.file = path});
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".obj") {
    read_obj(path, in, vertices, triangles);
  } else if (ext == ".ply") {
    read_ply_ascii(path, in, vertices, triangles);
  } else {
    throw bad_input("mesh files must be .obj or .ply", {.file = path});
  }
  if (triangles.empty()) throw bad_input("the mesh has no faces", {.file = path});
  check_indices(path, vertices.size(), triangles);
}

void write_scene_ply(const std::string& path, const SceneMesh& mesh) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment vantage simulated scene, world frame, metres\n"
        << "element vertex " << mesh.vertices.size() << "\nproperty float x\nproperty float y\n"
        << "property float z\nelement face " << mesh.triangles.size()
        << "\nproperty list uchar int vertex_indices\nproperty int object\nend_header\n";
    for (const Eigen::Vector3f& v : mesh.vertices) out.write(reinterpret_cast<const char*>(v.data()), 12);
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      const unsigned char three = 3;
      const int obj = static_cast<int>(mesh.triangle_object[i]);
      out.write(reinterpret_cast<const char*>(&three), 1);
      out.write(reinterpret_cast<const char*>(mesh.triangles[i].data()), 12);
      out.write(reinterpret_cast<const char*>(&obj), 4);
    }
  });
}

}  // namespace vantage::hw
