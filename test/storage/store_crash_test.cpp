// Crash safety: `vantage store import` killed with SIGKILL at random moments while
// writing a large scan leaves a store that opens, passes its integrity check and
// holds exactly the scans committed before (or, when the import had finished, the
// new scan whole).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "test_support.hpp"
#include "vantage/storage/point_io.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage {
namespace {

PointCloud grid_cloud(std::size_t n) {
  PointCloud c;
  c.reserve(n, true, false);
  for (std::size_t i = 0; i < n; ++i) {
    c.x.push_back(static_cast<float>(i % 1000) * 0.01f);
    c.y.push_back(static_cast<float>(i / 1000) * 0.01f);
    c.z.push_back(static_cast<float>((i * 2654435761u) % 1000) * 0.001f);
    c.intensity.push_back(static_cast<float>(i % 255));
  }
  return c;
}

pid_t spawn_import(const std::string& store, const std::string& file) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    dup2(devnull, 2);
    execl(VANTAGE_CLI_PATH, "vantage", "store", "import", store.c_str(), file.c_str(),
          "--chunk-size", "65536", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

TEST(StoreCrash, KilledImportLeavesOnlyWholeScans) {
  test::TempDir dir;
  const std::string big = dir.file("big.ply");
  const std::size_t big_points = 3'000'000;
  write_points(big, grid_cloud(big_points));
  const std::string small = dir.file("small.ply");
  write_points(small, grid_cloud(1000));

  // How long an uninterrupted import takes, to spread the kills over it.
  const std::string timing_store = dir.file("timing.vantage");
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(test::run_vantage("store import '" + timing_store + "' '" + big + "'").exit_code, 0);
  const double full_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::mt19937 rng(42);
  std::uniform_real_distribution<double> when(0.0, full_s * 1.1);
  int killed_mid_write = 0;
  for (int round = 0; round < 8; ++round) {
    const std::string store = dir.file("crash" + std::to_string(round) + ".vantage");
    ASSERT_EQ(test::run_vantage("store import '" + store + "' '" + small + "' '" + small + "'")
                  .exit_code,
              0);
    const pid_t pid = spawn_import(store, big);
    std::this_thread::sleep_for(std::chrono::duration<double>(when(rng)));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    const bool was_killed = WIFSIGNALED(status);
    killed_mid_write += was_killed;

    ScanStore s(store);
    const auto report = s.check();
    EXPECT_TRUE(report.ok()) << (report.problems.empty() ? "" : report.problems[0]);
    const auto scans = s.scans();
    ASSERT_TRUE(scans.size() == 2 || scans.size() == 3) << scans.size();
    EXPECT_EQ(scans[0].point_count, 1000u);
    EXPECT_EQ(scans[1].point_count, 1000u);
    if (scans.size() == 3) {
      EXPECT_EQ(scans[2].point_count, big_points);
      EXPECT_EQ(s.read_scan(scans[2].id).size(), big_points);
    } else {
      EXPECT_TRUE(was_killed);
    }
  }
  EXPECT_GT(killed_mid_write, 0) << "no kill landed while the import ran";
}

}  // namespace
}  // namespace vantage
