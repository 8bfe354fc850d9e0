#pragma once
// What the mission test files share: reading summary.json and a summary's views as a
// list to compare two runs by.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace vantage::jobs::test_fixtures {

inline nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

/// The views of a summary as "stage:status:x,y" (target rounded to millimetres), in order.
inline std::vector<std::string> view_list(const nlohmann::json& summary) {
  std::vector<std::string> out;
  for (const auto& v : summary.at("views")) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%d:%s:%.3f,%.3f", v.at("stage").get<int>(),
                  v.at("status").get<std::string>().c_str(), v.at("target").at(0).get<double>(),
                  v.at("target").at(1).get<double>());
    out.push_back(buf);
  }
  return out;
}

}  // namespace vantage::jobs::test_fixtures
