#pragma once
// How align and register say that they scaled the registration to the data
// (registration/data_scale.hpp): a line on stderr and a JSON object.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "vantage/registration/data_scale.hpp"

namespace vantage::cli {

inline nlohmann::json scale_json(const registration::DataScale& s) {
  return {{"extent", s.extent}, {"spacing", s.spacing}, {"factor", s.factor}};
}

/// Nothing at street scale (factor 1).
inline void say_scale(const registration::DataScale& s, const char* what) {
  if (s.factor >= 1) return;
  char line[256];
  std::snprintf(line, sizeof line,
                "vantage: the %s are %.3g m across with points %.3g m apart: every registration distance "
                "scaled by %.3g\n",
                what, s.extent, s.spacing, s.factor);
  std::cerr << line;
}

}  // namespace vantage::cli
