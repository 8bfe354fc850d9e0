// PLY reading (ascii, binary_little_endian, binary_big_endian 1.0) and the PLY header
// for writing. The format is Greg Turk's (paulbourke.net/dataformats/ply): a text
// header of elements and their properties, then the elements' data in header order.
#include <algorithm>
#include <bit>
#include <utility>
#include <vector>

#include "point_io_internal.hpp"

namespace vantage::point_io {
namespace {

enum class PlyFormat { ascii, little, big };

struct PlyProperty {
  std::string name;
  Scalar type = Scalar::f32;  ///< of the value, or of the items of a list
  bool list = false;
  Scalar count_type = Scalar::u8;
  std::int64_t line = 0;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> props;

  bool fixed() const {
    for (const auto& p : props)
      if (p.list) return false;
    return true;
  }
};

struct PlyHeader {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  const char* data = nullptr;  ///< first byte after the end_header line
  std::int64_t lines = 0;      ///< lines in the header
};

bool scalar_from_name(std::string_view name, Scalar& out) {
  static constexpr std::pair<std::string_view, Scalar> kTypes[] = {
      {"char", Scalar::i8},    {"int8", Scalar::i8},     {"uchar", Scalar::u8},
      {"uint8", Scalar::u8},   {"short", Scalar::i16},   {"int16", Scalar::i16},
      {"ushort", Scalar::u16}, {"uint16", Scalar::u16},  {"int", Scalar::i32},
      {"int32", Scalar::i32},  {"uint", Scalar::u32},    {"uint32", Scalar::u32},
      {"float", Scalar::f32},  {"float32", Scalar::f32}, {"double", Scalar::f64},
      {"float64", Scalar::f64}};
  for (const auto& [n, t] : kTypes) {
    if (n == name) {
      out = t;
      return true;
    }
  }
  return false;
}

PlyHeader parse_header(const FileBuffer& f) {
  const std::string& path = f.path;
  PlyHeader h;
  bool have_format = false;
  const char* p = f.begin();
  std::string_view line, word;
  std::int64_t n = 0;
  while (next_line(p, f.end(), line)) {
    ++n;
    Words w(line);
    if (n == 1) {
      if (!w.next(word) || word != "ply" || w.next(word))
        fail(path, "not a PLY file (the first line is not 'ply')", 1);
      continue;
    }
    if (!w.next(word)) continue;  // blank line
    if (word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      std::string_view kind, version;
      if (!w.next(kind) || !w.next(version) || w.next(word))
        fail(path, "bad format line (expected 'format <kind> 1.0')", n);
      if (kind == "ascii")
        h.format = PlyFormat::ascii;
      else if (kind == "binary_little_endian")
        h.format = PlyFormat::little;
      else if (kind == "binary_big_endian")
        h.format = PlyFormat::big;
      else
        fail(path, "unknown PLY format " + quote(kind), n);
      if (version != "1.0")
        fail(path, "unsupported PLY version " + quote(version) + " (expected 1.0)", n);
      have_format = true;
    } else if (word == "element") {
      std::string_view name, count;
      PlyElement e;
      if (!w.next(name) || !w.next(count) || w.next(word))
        fail(path, "bad element line (expected 'element <name> <count>')", n);
      if (!parse_size(count, e.count)) fail(path, "bad element count " + quote(count), n);
      for (const auto& other : h.elements) {
        if (other.name == name) fail(path, "duplicate element " + quote(name), n);
      }
      e.name = name;
      h.elements.push_back(std::move(e));
    } else if (word == "property") {
      if (h.elements.empty()) fail(path, "property before any element", n);
      PlyProperty prop;
      prop.line = n;
      std::string_view type, name;
      if (!w.next(type)) fail(path, "bad property line", n);
      if (type == "list") {
        std::string_view count_type;
        prop.list = true;
        if (!w.next(count_type) || !w.next(type))
          fail(path, "bad list property (expected 'property list <count type> <item type> <name>')",
               n);
        if (!scalar_from_name(count_type, prop.count_type) || scalar_is_float(prop.count_type)) {
          fail(path, "bad list count type " + quote(count_type), n);
        }
      }
      if (!scalar_from_name(type, prop.type)) fail(path, "unknown property type " + quote(type), n);
      if (!w.next(name) || w.next(word))
        fail(path, "bad property line (expected 'property <type> <name>')", n);
      prop.name = name;
      for (const auto& other : h.elements.back().props) {
        if (other.name == name) fail(path, "duplicate property " + quote(name), n);
      }
      h.elements.back().props.push_back(std::move(prop));
    } else if (word == "end_header") {
      if (!have_format) fail(path, "missing format line", n);
      h.data = p;
      h.lines = n;
      return h;
    } else {
      fail(path, "unknown PLY header line " + quote(line), n);
    }
  }
  fail(path, "missing end_header (the header never ends)");
}

// Which property (index into PlyElement::props) gives each Slot; -1 when none.
struct VertexFields {
  int prop[slot_count];
  bool intensity = false, normals = false;
};

VertexFields map_vertex(const PlyElement& v, const std::string& path) {
  static constexpr std::pair<std::string_view, Slot> kNames[] = {{"x", sx},
                                                                 {"y", sy},
                                                                 {"z", sz},
                                                                 {"intensity", sintensity},
                                                                 {"scalar_intensity", sintensity},
                                                                 {"nx", snx},
                                                                 {"ny", sny},
                                                                 {"nz", snz},
                                                                 {"normal_x", snx},
                                                                 {"normal_y", sny},
                                                                 {"normal_z", snz}};
  VertexFields f;
  std::fill(std::begin(f.prop), std::end(f.prop), -1);
  for (std::size_t k = 0; k < v.props.size(); ++k) {
    const PlyProperty& p = v.props[k];
    for (const auto& [name, slot] : kNames) {
      if (p.name != name) continue;
      if (p.list)
        fail(path, "vertex property " + quote(p.name) + " is a list, expected a scalar", p.line);
      if (f.prop[slot] >= 0) {
        fail(path,
             "vertex properties " + quote(v.props[f.prop[slot]].name) + " and " + quote(p.name) +
                 " give the same field",
             p.line);
      }
      f.prop[slot] = static_cast<int>(k);
    }
  }
  for (const Slot s : {sx, sy, sz}) {
    if (f.prop[s] < 0) fail(path, std::string("vertex element has no '") + "xyz"[s] + "' property");
  }
  const int normals = (f.prop[snx] >= 0) + (f.prop[sny] >= 0) + (f.prop[snz] >= 0);
  if (normals != 0 && normals != 3)
    fail(path, "vertex element has only some of the normal properties nx ny nz");
  f.intensity = f.prop[sintensity] >= 0;
  f.normals = normals == 3;
  return f;
}

[[noreturn]] void truncated(const std::string& path, const PlyElement& e, std::size_t item,
                            std::int64_t line) {
  if (e.name == "vertex") {
    fail(path, "expected " + std::to_string(e.count) + " points, found " + std::to_string(item),
         line);
  }
  fail(path,
       "data ends inside element '" + e.name + "' (item " + std::to_string(item) + " of " +
           std::to_string(e.count) + ")",
       line);
}

// Offsets of each property in the binary record at p, and the record's size, for an
// element with list properties (its records differ in size). Throws when the record
// runs past `end`.
std::size_t walk_record(const std::string& path, const PlyElement& e, std::size_t item,
                        const char* p, const char* end, bool swap, std::size_t* offsets) {
  const std::size_t avail = static_cast<std::size_t>(end - p);
  std::size_t at = 0;
  for (std::size_t k = 0; k < e.props.size(); ++k) {
    const PlyProperty& prop = e.props[k];
    offsets[k] = at;
    std::size_t bytes = scalar_size(prop.type);
    if (prop.list) {
      const std::size_t cs = scalar_size(prop.count_type);
      if (avail - at < cs) truncated(path, e, item, 0);
      const std::int64_t n = load_count(p + at, prop.count_type, swap);
      if (n < 0) fail(path, e.name + " " + std::to_string(item) + ": negative list count");
      at += cs;
      if (static_cast<std::uint64_t>(n) > (avail - at) / bytes) truncated(path, e, item, 0);
      bytes *= static_cast<std::size_t>(n);
    }
    if (avail - at < bytes) truncated(path, e, item, 0);
    at += bytes;
  }
  return at;
}

void read_binary(const FileBuffer& f, const PlyHeader& h, const PlyElement* vertex,
                 const VertexFields& vf, PointBuilder& out) {
  const bool swap = (h.format == PlyFormat::big) != (std::endian::native == std::endian::big);
  const char* p = h.data;
  const char* const end = f.end();
  std::vector<std::size_t> offsets;
  for (const PlyElement& e : h.elements) {
    const bool is_vertex = &e == vertex;
    offsets.assign(e.props.size(), 0);
    if (e.fixed()) {
      std::size_t rec = 0;
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        offsets[k] = rec;
        rec += scalar_size(e.props[k].type);
      }
      const std::size_t avail = static_cast<std::size_t>(end - p);
      if (rec > 0 && e.count > avail / rec) truncated(f.path, e, avail / rec, 0);
      if (is_vertex) {
        out.reserve(e.count, e.count);
        Column cols[slot_count];
        for (int s = 0; s < slot_count; ++s) {
          if (vf.prop[s] < 0) continue;
          const PlyProperty& prop = e.props[vf.prop[s]];
          cols[s] = {p + offsets[vf.prop[s]], rec, scalar_loader(prop.type, swap)};
        }
        add_columns(cols, e.count, out);
      }
      p += e.count * rec;
      continue;
    }
    LoadFn load[slot_count] = {};
    if (is_vertex) {
      out.reserve(e.count, static_cast<std::size_t>(end - p) / e.props.size() + 1);
      for (int s = 0; s < slot_count; ++s) {
        if (vf.prop[s] >= 0) load[s] = scalar_loader(e.props[vf.prop[s]].type, swap);
      }
    }
    float v[slot_count] = {};
    for (std::size_t i = 0; i < e.count; ++i) {
      const std::size_t rec = walk_record(f.path, e, i, p, end, swap, offsets.data());
      if (is_vertex) {
        for (int s = 0; s < slot_count; ++s) {
          if (load[s]) v[s] = load[s](p + offsets[vf.prop[s]]);
        }
        out.add(v, i, 0);
      }
      p += rec;
    }
  }
  if (p != end)
    fail(f.path, std::to_string(end - p) + " bytes of unexpected data after the last element");
}

// One item of an element per line (as every writer does it), so that a line with too
// few or too many values is caught where it is rather than shifting all that follows.
void read_ascii(const FileBuffer& f, const PlyHeader& h, const PlyElement* vertex,
                const VertexFields& vf, PointBuilder& out) {
  const char* p = h.data;
  std::string_view line, tok;
  std::int64_t n = h.lines;
  auto next_item = [&] {  // the next non-blank line
    while (next_line(p, f.end(), line)) {
      ++n;
      if (!Words(line).rest().empty()) return true;
    }
    return false;
  };
  float v[slot_count] = {};
  double d = 0;
  for (const PlyElement& e : h.elements) {
    if (e.props.empty()) continue;  // its items hold nothing, not even a line
    const bool is_vertex = &e == vertex;
    std::vector<int> slot_of(e.props.size(), -1);
    if (is_vertex) {
      for (int s = 0; s < slot_count; ++s)
        if (vf.prop[s] >= 0) slot_of[vf.prop[s]] = s;
      out.reserve(e.count, static_cast<std::size_t>(f.end() - h.data) / (2 * e.props.size()) + 1);
    }
    for (std::size_t i = 0; i < e.count; ++i) {
      if (!next_item()) truncated(f.path, e, i, n);
      const auto item = [&] { return e.name + " " + std::to_string(i); };  // for messages
      Words w(line);
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const PlyProperty& prop = e.props[k];
        const auto value = [&] {
          if (!w.next(tok))
            fail(f.path, "line ends before property " + prop.name + " of " + item(), n);
          return tok;
        };
        const auto not_a_number = [&] {
          fail(f.path, quote(tok) + " is not a number (" + item() + ", property " + prop.name + ")",
               n);
        };
        if (prop.list) {
          std::size_t count = 0;
          if (!parse_size(value(), count))
            fail(f.path,
                 "bad list count " + quote(tok) + " (" + item() + ", property " + prop.name + ")",
                 n);
          for (std::size_t j = 0; j < count; ++j) {
            if (!parse_double(value(), d)) not_a_number();
          }
        } else if (slot_of[k] >= 0 && prop.type == Scalar::f32) {
          if (!parse_float(value(), v[slot_of[k]])) not_a_number();
        } else {
          if (!parse_double(value(), d)) not_a_number();
          if (slot_of[k] >= 0) v[slot_of[k]] = static_cast<float>(d);
        }
      }
      if (w.next(tok))
        fail(f.path, "unexpected value " + quote(tok) + " after the properties of " + item(), n);
      if (is_vertex) out.add(v, i, n);
    }
  }
  if (next_item())
    fail(f.path, "unexpected data after the last element: " + quote(Words(line).rest()), n);
}

}  // namespace

PointReadResult read_ply(const FileBuffer& file, const PointReadOptions& options) {
  const PlyHeader h = parse_header(file);
  const PlyElement* vertex = nullptr;
  for (const auto& e : h.elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) fail(file.path, "no vertex element in the header");
  const VertexFields vf = map_vertex(*vertex, file.path);
  if (vertex->count == 0) fail(file.path, "contains no points");
  PointBuilder out(file.path, vf.intensity, vf.normals, options.drop_invalid);
  if (h.format == PlyFormat::ascii)
    read_ascii(file, h, vertex, vf, out);
  else
    read_binary(file, h, vertex, vf, out);
  return out.finish();
}

std::string ply_header(std::size_t points, bool intensity, bool normals, bool binary) {
  std::string h = "ply\nformat ";
  h += binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  h += "comment written by Vantage\nelement vertex " + std::to_string(points) + "\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  if (intensity) h += "property float intensity\n";
  if (normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
  return h + "end_header\n";
}

}  // namespace vantage::point_io
