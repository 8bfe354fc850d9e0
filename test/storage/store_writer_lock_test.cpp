// Two processes, one store (issue 17, section 4): a second writer fails at once with
// "store in use by another writer", the lock goes with the process that held it however
// it ends, and readers beside a writer see only whole scans. Real processes: the
// `vantage` command against this test process or against another `vantage`.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <set>
#include <thread>

#include "child_process.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/scan_store.hpp"
#include "vantage/storage/store_lock.hpp"

namespace vantage {
namespace {

using test::VantageProcess;
using test::vantage_args;

PointCloud grid_cloud(std::size_t n) {
  PointCloud c;
  c.reserve(n, false, false);
  for (std::size_t i = 0; i < n; ++i) {
    c.x.push_back(static_cast<float>(i % 1000) * 0.01f);
    c.y.push_back(static_cast<float>(i / 1000) * 0.01f);
    c.z.push_back(static_cast<float>((i * 2654435761u) % 1000) * 0.001f);
  }
  return c;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Waits until the store's lock file names `pid` (the writer has the lock).
bool wait_for_holder(const std::string& store, pid_t pid, double timeout_s = 60) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (slurp(StoreWriterLock::lock_file(store)) == std::to_string(pid) + "\n") return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(StoreWriterLock, ASecondWriterProcessFailsAtOnceNamingTheStoreAndTheHolder) {
  test::TempDir dir;
  const std::string store = dir.file("site.vantage"), small = dir.file("small.ply");
  write_points(small, grid_cloud(1000));
  ScanStore writer(store, {.create_if_missing = true});
  writer.add_scan({.name = "first"}, grid_cloud(500));
  {
    ScanStore same_process(store);  // this process's writers share the lock
    same_process.add_scan({.name = "second"}, grid_cloud(500));
    ScanStore reader(store, {.read_only = true});
    EXPECT_EQ(reader.scans().size(), 2u);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = test::run_vantage("store import " + store + " " + small);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(store + ": store in use by another writer (process " + std::to_string(::getpid()) + ")"),
            std::string::npos)
      << r.err;
  EXPECT_LT(took, 5.0) << "the second writer waited";  // SQLite's busy timeout is 10 s
  EXPECT_EQ(ScanStore(store, {.read_only = true}).scans().size(), 2u);
  // Readers take no lock.
  EXPECT_EQ(test::run_vantage("store ls " + store).exit_code, 0);
  EXPECT_EQ(test::run_vantage("store check " + store).exit_code, 0);
  writer = ScanStore(dir.file("other.vantage"), {.create_if_missing = true});  // lets go of the first
  const auto again = test::run_vantage("store import " + store + " " + small);
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(ScanStore(store, {.read_only = true}).scans().size(), 3u);
}

TEST(StoreWriterLock, GoesWithAWriterThatIsKilled) {
  test::TempDir dir;
  const std::string store = dir.file("site.vantage"), big = dir.file("big.ply"), small = dir.file("small.ply");
  write_points(big, grid_cloud(3'000'000));
  write_points(small, grid_cloud(1000));
  ASSERT_EQ(test::run_vantage("store import " + store + " " + small).exit_code, 0);
  // zstd at its slowest level keeps the import going for seconds.
  VantageProcess first(vantage_args("store import " + store + " " + big + " --chunk-size 65536 --compression 19"));
  ASSERT_TRUE(wait_for_holder(store, first.pid())) << first.err();
  // Frozen while it holds the lock: on a loaded machine the import otherwise ended before
  // the second writer had started (seen in a full ctest -j2 run).
  first.signal(SIGSTOP);
  const auto second = test::run_vantage("store import " + store + " " + small);
  EXPECT_EQ(second.exit_code, 1) << second.err;
  EXPECT_NE(second.err.find("store in use by another writer (process " + std::to_string(first.pid()) + ")"),
            std::string::npos)
      << second.err;
  first.signal(SIGKILL);
  ASSERT_EQ(first.wait(), 128 + SIGKILL) << "the import ended before the kill: make it bigger";
  const auto after = test::run_vantage("store import " + store + " " + small);
  EXPECT_EQ(after.exit_code, 0) << after.err;
  ScanStore s(store, {.read_only = true});
  EXPECT_TRUE(s.check().ok());
  EXPECT_EQ(s.scans().size(), 2u);  // the small one twice; the killed import added nothing
}

TEST(StoreReaders, BesideAWriterSeeOnlyWholeScans) {
  test::TempDir dir;
  const std::string store = dir.file("site.vantage"), small = dir.file("small.ply");
  write_points(small, grid_cloud(1000));
  std::vector<std::string> files;
  for (int k = 0; k < 4; ++k) {
    files.push_back(dir.file("part" + std::to_string(k) + ".ply"));
    write_points(files.back(), grid_cloud(400'000 + 1000 * k));
  }
  ASSERT_EQ(test::run_vantage("store import " + store + " " + small).exit_code, 0);
  // One writer after another, each import its own transaction.
  std::string imports;
  for (const auto& f : files)
    imports += std::string(imports.empty() ? "" : " && ") + "'" + VANTAGE_CLI_PATH + "' store import " + store + " " + f +
               " --chunk-size 16384";
  VantageProcess writers({"/bin/sh", "-c", imports});
  std::set<std::size_t> seen;
  int rounds = 0;
  while (writers.running() || rounds < 2) {
    ++rounds;
    const auto ls = test::run_vantage("store ls " + store + " --json");
    ASSERT_EQ(ls.exit_code, 0) << ls.err;
    const auto scans = nlohmann::json::parse(ls.out).at("scans");
    seen.insert(scans.size());
    // Every scan listed is whole: its points are the file's, and it exports whole.
    for (std::size_t i = 0; i < scans.size(); ++i) {
      const std::uint64_t expected = i == 0 ? 1000 : 400'000 + 1000 * (i - 1);
      EXPECT_EQ(scans[i].at("points").get<std::uint64_t>(), expected);
    }
    const std::string last = std::to_string(scans.back().at("id").get<std::int64_t>());
    const auto ex = test::run_vantage("store export " + store + " " + last + " " + dir.file("last.xyz"));
    ASSERT_EQ(ex.exit_code, 0) << ex.err;
    EXPECT_EQ(read_points(dir.file("last.xyz")).cloud.size(), scans.back().at("points").get<std::uint64_t>());
    const auto check = test::run_vantage("store check " + store + " --json");
    EXPECT_EQ(check.exit_code, 0) << check.err;
    EXPECT_TRUE(nlohmann::json::parse(check.out).at("ok").get<bool>()) << check.out;
  }
  EXPECT_EQ(writers.wait(), 0) << writers.err();
  EXPECT_EQ(ScanStore(store, {.read_only = true}).scans().size(), files.size() + 1);
  EXPECT_GE(seen.size(), 2u) << "the readers never ran beside a writer";
}

}  // namespace
}  // namespace vantage
