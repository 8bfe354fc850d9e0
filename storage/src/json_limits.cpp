#include "vantage/storage/json_limits.hpp"

#include <cstdint>

#include "vantage/engine/error.hpp"

namespace vantage {

void check_json_depth(std::string_view text, const std::string& path, std::size_t max_depth) {
  std::size_t depth = 0;
  std::int64_t line = 1;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (in_string) {
      if (c == '\\') ++i;  // an escaped quote or backslash (never a newline in JSON)
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth)
        throw bad_input("JSON nests arrays and objects deeper than " + std::to_string(max_depth) +
                            " levels",
                        {.file = path, .line = line});
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace vantage
