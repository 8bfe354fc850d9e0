#pragma once
// Shared helpers for the test suites: temporary folders, the shared data folder, and
// running the `vantage` executable.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace vantage::test {

/// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// Path of a file in ../shared/data; skips the calling test (GTEST_SKIP) with a clear
/// message when the shared data is missing. Use as:
///   std::string p; VANTAGE_REQUIRE_SHARED(p, "registration/pcl/bun0.pcd");
std::filesystem::path shared_data(const std::string& relative);
#define VANTAGE_REQUIRE_SHARED(var, rel)                                          \
  do {                                                                            \
    var = ::vantage::test::shared_data(rel).string();                             \
    if (!std::filesystem::exists(var))                                            \
      GTEST_SKIP() << "shared data missing: " << var                              \
                   << " (set -DVANTAGE_SHARED_DATA=... to the shared/data folder)"; \
  } while (0)

struct CommandResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `vantage ARGS` (a shell-quoted argument string) and captures its output.
CommandResult run_vantage(const std::string& args);

/// Writes `text` to `path` (for malformed-input fixtures).
void write_text(const std::string& path, const std::string& text);

}  // namespace vantage::test
