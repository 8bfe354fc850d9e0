// TSPLIB95 reader (Reinelt, "TSPLIB - a traveling salesman problem library", 1991) for
// symmetric instances with EDGE_WEIGHT_TYPE EUC_2D, whose distance is
// nint(sqrt(dx^2 + dy^2)) (TSPLIB95 documentation, section 2.1).
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "vantage/engine/error.hpp"
#include "vantage/planning/tsp.hpp"

namespace vantage::planning {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

DistanceMatrix TsplibInstance::distances() const {
  DistanceMatrix d(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      d.set(i, j, std::nearbyint(std::sqrt((x[i] - x[j]) * (x[i] - x[j]) + (y[i] - y[j]) * (y[i] - y[j]))));
  return d;
}

TsplibInstance read_tsplib(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw bad_input("cannot open TSPLIB file", {.file = path});
  TsplibInstance inst;
  std::int64_t dimension = -1, line_no = 0;
  std::string line, edge_type;
  bool coords = false;
  std::vector<char> seen;
  auto fail = [&](const std::string& what) { return bad_input(what, {.file = path, .line = line_no}); };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t == "EOF") break;
    if (coords) {
      std::istringstream ss(t);
      std::string id_text;
      std::int64_t id = 0;
      double x = 0, y = 0;
      std::string extra;
      // The node number is read as a word first: ">> id" would read "1.5 2" as node 1 at
      // (0.5, 2).
      if (!(ss >> id_text >> x >> y) || (ss >> extra) || !std::isfinite(x) || !std::isfinite(y))
        throw fail("expected 'node x y' in NODE_COORD_SECTION, got '" + t + "'");
      const auto [end, ec] = std::from_chars(id_text.data(), id_text.data() + id_text.size(), id);
      if (ec != std::errc() || end != id_text.data() + id_text.size())
        throw fail("node number '" + id_text + "' is not a whole number");
      if (id < 1 || id > dimension)
        throw fail("node " + std::to_string(id) + " is outside 1.." + std::to_string(dimension));
      if (seen[static_cast<std::size_t>(id - 1)]) throw fail("node " + std::to_string(id) + " given twice");
      seen[static_cast<std::size_t>(id - 1)] = 1;
      inst.x[static_cast<std::size_t>(id - 1)] = x;
      inst.y[static_cast<std::size_t>(id - 1)] = y;
      continue;
    }
    if (t == "NODE_COORD_SECTION") {
      if (edge_type.empty()) throw fail("NODE_COORD_SECTION before EDGE_WEIGHT_TYPE");
      if (dimension < 1) throw fail("NODE_COORD_SECTION before DIMENSION");
      coords = true;
      inst.x.assign(static_cast<std::size_t>(dimension), 0);
      inst.y.assign(static_cast<std::size_t>(dimension), 0);
      seen.assign(static_cast<std::size_t>(dimension), 0);
      continue;
    }
    const auto colon = t.find(':');
    if (colon == std::string::npos) throw fail("expected 'KEY : value' or a section name, got '" + t + "'");
    const std::string key = trim(t.substr(0, colon)), value = trim(t.substr(colon + 1));
    if (key == "NAME") {
      inst.name = value;
    } else if (key == "TYPE") {
      if (value != "TSP") throw fail("TYPE " + value + " is not supported (only TSP)");
    } else if (key == "DIMENSION") {
      std::size_t used = 0;
      try {
        dimension = std::stoll(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      const auto max = static_cast<std::int64_t>(DistanceMatrix::kMaxNodes);
      if (used != value.size() || dimension < 1 || dimension > max)
        throw fail("DIMENSION must be an integer in [1, " + std::to_string(max) + "] (the dense "
                   "distance matrix's limit), got '" + value + "'");
    } else if (key == "EDGE_WEIGHT_TYPE") {
      if (value != "EUC_2D")
        throw fail("EDGE_WEIGHT_TYPE " + value + " is not supported (only EUC_2D)");
      edge_type = value;
    } else if (key != "COMMENT" && key != "NODE_COORD_TYPE" && key != "DISPLAY_DATA_TYPE") {
      throw fail("unknown TSPLIB keyword '" + key + "'");
    }
  }
  if (!coords) throw bad_input("no NODE_COORD_SECTION", {.file = path});
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (!seen[i])
      throw bad_input("node " + std::to_string(i + 1) + " of " + std::to_string(dimension) +
                          " has no coordinates", {.file = path, .line = line_no});
  return inst;
}

}  // namespace vantage::planning
