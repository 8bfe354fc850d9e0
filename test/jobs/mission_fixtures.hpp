#pragma once
// What the mission test files share: reading summary.json, a summary's views as a list
// to compare two runs by, a summary without its timings, and the store's scans against
// the summary's views.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <set>
#include <string>
#include <vector>

#include "vantage/storage/scan_store.hpp"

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

/// The summary without what differs between two runs of one mission: wall-clock times
/// (every "time_s", "times" and the top-level timing block) and whether the coverage
/// ceiling came from the cache ("cached").
inline nlohmann::json without_timings(nlohmann::json j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      const std::string& k = it.key();
      if (k == "time_s" || k == "times" || k == "cached" || k.ends_with("_time_s")) {
        it = j.erase(it);
      } else {
        *it = without_timings(*it);
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& e : j) e = without_timings(e);
  }
  return j;
}

/// Every scanned view of `summary` has exactly one scan in the store, and no scan is
/// there twice.
inline void expect_one_scan_per_scanned_view(const std::string& store_path, const nlohmann::json& summary) {
  vantage::ScanStore store(store_path, vantage::StoreOptions{.read_only = true});
  std::set<std::string> names;
  for (const vantage::ScanInfo& s : store.scans()) EXPECT_TRUE(names.insert(s.meta.name).second) << s.meta.name;
  int scanned = 0;
  for (const auto& v : summary.at("views")) scanned += v.at("status") == "scanned";
  EXPECT_EQ(static_cast<int>(store.scans().size()), scanned);
}

/// Waits (at most 10 s) until nobody holds the store's writer lock (`STORE.lock`): a
/// writer killed with SIGKILL lets go of it with its process, and on a loaded machine the
/// next resume once found it still held. Returns whether it is free.
inline bool store_lock_released(const std::string& store_path) {
  const std::string lock_path = store_path + ".lock";
  for (int i = 0; i < 100; ++i) {
    if (!std::filesystem::exists(lock_path)) return true;
    const int fd = ::open(lock_path.c_str(), O_RDWR | O_CLOEXEC);
    const bool free = fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    if (fd >= 0) ::close(fd);  // releases the probe's own lock
    if (free) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

}  // namespace vantage::jobs::test_fixtures
