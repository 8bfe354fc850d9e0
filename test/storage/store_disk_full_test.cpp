// A full disk under the storage writers (issue 17, section 4), simulated with a soft
// RLIMIT_FSIZE in this process (writes beyond it fail with EFBIG, as on a full disk with
// ENOSPC): each fails with a Runtime Error (exit 1) that names the file and says "no
// space left on device", leaves no temporary or partial file, and leaves what was there
// before (a file it was replacing, the store's committed scans) whole.
#include <algorithm>
#include <filesystem>
#include <random>

#include "child_process.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/atomic_file.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using test::ScopedFileSizeLimit;

/// Random points: they compress little, so that the store grows with them.
PointCloud cloud(std::size_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-50, 50);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(u(rng));
    c.z.push_back(u(rng));
  }
  return c;
}

/// The Runtime Error `write` throws, or "" (a failure of the test) when it throws none.
template <class F>
std::string disk_full_error(F&& write) {
  try {
    write();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Runtime) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "the write did not fail";
  return "";
}

std::vector<std::string> entries(const test::TempDir& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir.path())) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(StoreDiskFull, AnAtomicWriteNamesTheFileAndKeepsTheOldOne) {
  test::TempDir dir;
  const std::string path = dir.file("summary.json");
  write_file_atomically(path, std::string("old\n"));
  const std::string big(200'000, 'x');
  std::string message;
  {
    ScopedFileSizeLimit limit(65536);
    message = disk_full_error([&] { write_file_atomically(path, big); });
  }
  EXPECT_EQ(message, path + ": no space left on device while writing the file (File too large)");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"summary.json"});  // no temporary
  EXPECT_EQ(fs::file_size(path), 4u);                                 // the old one, whole
}

TEST(StoreDiskFull, APointFileNamesTheFileAndLeavesNone) {
  test::TempDir dir;
  const std::string path = dir.file("cloud.ply");
  std::string message;
  {
    ScopedFileSizeLimit limit(100'000);
    message = disk_full_error([&] { write_points(path, cloud(50'000)); });
  }
  EXPECT_EQ(message, path + ": no space left on device while writing the file (File too large)");
  EXPECT_TRUE(entries(dir).empty()) << entries(dir).front();
}

TEST(StoreDiskFull, AScanThatDoesNotFitIsNotCommittedAndTheStoreStaysWhole) {
  test::TempDir dir;
  const std::string path = dir.file("site.vantage");
  {
    ScanStore store(path, {.create_if_missing = true});
    store.add_scan({.name = "first"}, cloud(10'000));
  }
  std::string message;
  {
    ScanStore store(path);
    const std::uintmax_t now = test::file_size_or_zero(path) + test::file_size_or_zero(path + "-wal");
    ScopedFileSizeLimit limit(now + 65536);
    message = disk_full_error([&] { store.add_scan({.name = "second"}, cloud(400'000)); });
  }
  EXPECT_EQ(message, path + ": no space left on device while writing the store (File too large)");
  ScanStore store(path, {.read_only = true});
  EXPECT_TRUE(store.check().ok());
  ASSERT_EQ(store.scans().size(), 1u);
  EXPECT_EQ(store.scans()[0].meta.name, "first");
}

TEST(StoreDiskFull, ImportAndExportExitOneNamingTheFile) {
  test::TempDir dir;
  const std::string store = dir.file("site.vantage"), big = dir.file("big.ply"), out = dir.file("out.ply");
  write_points(big, cloud(300'000));
  ASSERT_EQ(test::run_vantage("store import " + store + " " + big).exit_code, 0);
  // A new store too big for the disk: nothing is left of it.
  test::VantageProcess import(test::vantage_args("store import " + dir.file("new.vantage") + " " + big), 1'000'000);
  EXPECT_EQ(import.wait(), 1) << import.err();
  EXPECT_NE(import.err().find(dir.file("new.vantage") + ": no space left on device while writing the store"),
            std::string::npos)
      << import.err();
  for (const char* suffix : {"", "-wal", "-shm", ".lock"}) EXPECT_FALSE(fs::exists(dir.file("new.vantage") + suffix)) << suffix;
  test::VantageProcess ex(test::vantage_args("store export " + store + " 1 " + out), 1'000'000);
  EXPECT_EQ(ex.wait(), 1) << ex.err();
  EXPECT_NE(ex.err().find(out + ": no space left on device while writing the file (File too large)"), std::string::npos)
      << ex.err();
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(test::temporaries_under(dir.path().string()), std::vector<std::string>{});
}

}  // namespace
}  // namespace vantage
