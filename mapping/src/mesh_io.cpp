// Mesh area and the binary little-endian PLY format of mesh.hpp.
#include <Eigen/Geometry>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "vantage/engine/error.hpp"
#include "vantage/mapping/mesh.hpp"
#include "vantage/storage/atomic_file.hpp"

namespace vantage::mapping {

static_assert(std::endian::native == std::endian::little, "the PLY writer assumes a little-endian host");

double Mesh::area() const {
  double a = 0;
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3d p0 = vertices[static_cast<std::size_t>(t[0])].cast<double>();
    const Eigen::Vector3d p1 = vertices[static_cast<std::size_t>(t[1])].cast<double>();
    const Eigen::Vector3d p2 = vertices[static_cast<std::size_t>(t[2])].cast<double>();
    a += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  return a;
}

void write_mesh_ply(const std::string& path, const Mesh& mesh) {
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles[i][k] < 0 || static_cast<std::size_t>(mesh.triangles[i][k]) >= mesh.vertices.size())
        throw bad_input("mesh triangle " + std::to_string(i) + " names vertex " + std::to_string(mesh.triangles[i][k]) +
                            " of " + std::to_string(mesh.vertices.size()),
                        {.file = path});
  write_file_atomically(path, [&](std::ostream& out) {
    std::string header = "ply\nformat binary_little_endian 1.0\ncomment vantage mesh (world frame, metres)\n";
    header.append("element vertex ").append(std::to_string(mesh.vertices.size()));
    header.append("\nproperty float x\nproperty float y\nproperty float z\nelement face ");
    header.append(std::to_string(mesh.triangles.size()));
    header.append("\nproperty list uchar int vertex_indices\nend_header\n");
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    std::vector<char> buf;
    buf.reserve(1 << 16);
    auto flush = [&] {
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.clear();
    };
    auto put = [&](const void* p, std::size_t n) {
      const char* c = static_cast<const char*>(p);
      buf.insert(buf.end(), c, c + n);
      if (buf.size() >= (1 << 16)) flush();
    };
    for (const Eigen::Vector3f& v : mesh.vertices) put(v.data(), 3 * sizeof(float));
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const std::uint8_t three = 3;
      const std::int32_t idx[3] = {t[0], t[1], t[2]};
      put(&three, 1);
      put(idx, sizeof idx);
    }
    flush();
  });
}

namespace {

// A count in a header: a whole decimal number (">> size_t" would read "-1" as 2^64 - 1
// and "1e3" as 1).
bool parse_count(const std::string& text, std::size_t& n) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  return !text.empty() && ec == std::errc() && end == text.data() + text.size();
}

}  // namespace

Mesh read_mesh_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw bad_input("cannot open the mesh file", {.file = path});
  std::string line;
  std::size_t nv = 0, nf = 0;
  bool binary_le = false, ended = false;
  std::string element;
  std::vector<std::string> props[2];  // the vertex and face property lines, as written
  std::int64_t line_no = 0;
  auto fail = [&](const std::string& what) { return bad_input(what, {.file = path, .line = line_no}); };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (line_no == 1 && word != "ply") throw fail("not a PLY file");
    if (word == "format") {
      std::string f;
      ls >> f;
      binary_le = f == "binary_little_endian";
    } else if (word == "element") {
      std::string count, extra;
      ls >> element >> count;
      std::size_t n = 0;
      if (!parse_count(count, n) || (ls >> extra))
        throw fail("bad element line (expected 'element vertex|face <count>')");
      if (element == "vertex") nv = n;
      else if (element == "face") nf = n;
      else throw fail("element '" + element + "' is not one write_mesh_ply writes (vertex, face)");
    } else if (word == "property") {
      if (element != "vertex" && element != "face") throw fail("property before any element");
      std::string rest;
      std::getline(ls, rest);
      props[element == "face"].push_back(rest);
    } else if (word == "end_header") {
      ended = true;
      break;
    }
  }
  if (!ended) throw fail("the header has no end_header");
  if (!binary_le) throw fail("only binary little-endian meshes (as write_mesh_ply writes) are read");
  const std::vector<std::string> vertex_props{" float x", " float y", " float z"};
  const std::vector<std::string> face_props{" list uchar int vertex_indices"};
  if ((nv > 0 && props[0] != vertex_props) || (nf > 0 && props[1] != face_props))
    throw fail("the properties are not write_mesh_ply's (vertex: float x y z; face: list uchar int "
               "vertex_indices)");
  // The counts must fit the bytes that follow before anything is allocated for them.
  const std::streamoff data = in.tellg();
  in.seekg(0, std::ios::end);
  const auto remaining = static_cast<std::uint64_t>(in.tellg() - data);
  in.seekg(data);
  constexpr std::uint64_t kVertexBytes = 12, kFaceBytes = 13;
  if (nv > remaining / kVertexBytes || nf > (remaining - nv * kVertexBytes) / kFaceBytes)
    throw bad_input(std::to_string(nv) + " vertices and " + std::to_string(nf) + " faces need " +
                        std::to_string(nv) + " x 12 + " + std::to_string(nf) + " x 13 bytes, but " +
                        std::to_string(remaining) + " follow the header: the mesh file is truncated",
                    {.file = path});
  Mesh mesh;
  mesh.vertices.resize(nv);
  for (auto& v : mesh.vertices) in.read(reinterpret_cast<char*>(v.data()), 3 * sizeof(float));
  mesh.triangles.resize(nf);
  for (auto& t : mesh.triangles) {
    std::uint8_t count = 0;
    in.read(reinterpret_cast<char*>(&count), 1);
    if (count != 3) throw bad_input("face " + std::to_string(&t - mesh.triangles.data()) + " is not a triangle", {.file = path});
    std::int32_t idx[3];
    in.read(reinterpret_cast<char*>(idx), sizeof idx);
    t = Eigen::Vector3i(idx[0], idx[1], idx[2]);
    for (int k = 0; k < 3; ++k)
      if (idx[k] < 0 || static_cast<std::size_t>(idx[k]) >= nv)
        throw bad_input("face " + std::to_string(&t - mesh.triangles.data()) + " names vertex " +
                            std::to_string(idx[k]) + " of " + std::to_string(nv),
                        {.file = path});
  }
  if (!in) throw bad_input("the mesh file is truncated", {.file = path});
  return mesh;
}

}  // namespace vantage::mapping
