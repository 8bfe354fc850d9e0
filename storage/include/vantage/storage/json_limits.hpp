#pragma once
// Limits on JSON text from outside (maps, scene descriptions, views, checkpoints) that
// apply before nlohmann::json sees it. nlohmann parses iteratively, but copying,
// comparing and dumping a value recurse once per level of nesting, so a file of 100,000
// '[' would overflow the stack wherever the value is described in a message or written
// back (issue 17). No real input nests deeply: a GeoJSON MultiPolygon's positions sit
// at depth 8.
#include <cstddef>
#include <string>
#include <string_view>

namespace vantage {

/// The deepest nesting of arrays and objects accepted in a JSON input.
inline constexpr std::size_t kMaxJsonDepth = 100;

/// Throws a BadInput Error naming `path` and the line when `text` nests arrays and
/// objects deeper than `max_depth` (brackets inside strings do not count).
void check_json_depth(std::string_view text, const std::string& path,
                      std::size_t max_depth = kMaxJsonDepth);

}  // namespace vantage
