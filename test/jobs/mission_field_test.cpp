// What a field machine meets while a mission runs (issue 17, section 4): no network (the
// mission opens no listening socket, nor any other internet socket), and one writer per
// store (a second mission or an import on its store fails at once, while readers beside
// it see only whole scans).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <dirent.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "child_process.hpp"
#include "mission_fixtures.hpp"
#include "test_support.hpp"
#include "vantage/storage/point_io.hpp"

namespace vantage::jobs {
namespace {

using nlohmann::json;
using test::VantageProcess;
using test::vantage_args;

std::string mission_args(const std::string& out) {
  return "mission " + std::string(VANTAGE_SOURCE_DIR) +
         "/test/data/mission_site --seed 3 --voxel 1 --samples 300 --scan-resolution 0.6 --max-views 8 -o " + out;
}

/// The inodes of the sockets `pid` has open now (/proc/PID/fd links "socket:[N]").
std::set<std::string> socket_inodes(pid_t pid) {
  std::set<std::string> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string target = std::filesystem::read_symlink(e.path(), ec).string();
    if (target.rfind("socket:[", 0) == 0) out.insert(target.substr(8, target.size() - 9));
  }
  return out;
}

/// The lines of /proc/PID/net/FILE (the process's network namespace) that name one of
/// `inodes`: TCP, UDP and raw sockets over IPv4 and IPv6, and listening UNIX sockets.
std::vector<std::string> network_sockets(pid_t pid, const std::set<std::string>& inodes) {
  std::vector<std::string> found;
  for (const char* table : {"tcp", "tcp6", "udp", "udp6", "raw", "raw6", "unix"}) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/net/" + table);
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::vector<std::string> cols;
      for (std::string c; f >> c;) cols.push_back(c);
      const bool unix_table = std::string(table) == "unix";
      // tcp/udp/raw: the inode is column 10; unix: column 7, flags column 4 (0x10000 = listening)
      const std::size_t col = unix_table ? 6 : 9;
      if (cols.size() <= col || !inodes.count(cols[col])) continue;
      if (unix_table && (std::stoul(cols[3], nullptr, 16) & 0x10000) == 0) continue;
      found.push_back(std::string(table) + ": " + line);
    }
  }
  return found;
}

TEST(MissionField, AMissionOpensNoListeningOrNetworkSocket) {
  test::TempDir dir;
  VantageProcess p(vantage_args(mission_args(dir.file("out"))));
  int samples = 0;
  std::set<std::string> all;
  std::vector<std::string> network;
  while (p.running()) {
    const std::set<std::string> inodes = socket_inodes(p.pid());
    all.insert(inodes.begin(), inodes.end());
    for (const auto& s : network_sockets(p.pid(), inodes)) network.push_back(s);
    ++samples;
    p.read_for(0.02);
  }
  EXPECT_EQ(p.wait(), 0) << p.err();
  EXPECT_GT(samples, 20) << "the mission ended before it could be watched";
  EXPECT_EQ(network, std::vector<std::string>{}) << all.size() << " sockets seen";
  std::printf("no network: %d samples of the mission's descriptors, %zu sockets seen, none of the network\n",
              samples, all.size());
}

TEST(MissionField, ASecondWriterOfAMissionsStoreFailsAtOnceAndReadersSeeWholeScans) {
  test::TempDir dir;
  const std::string out = dir.file("out"), store = out + "/site.vantage";
  const std::string cloud = dir.file("cloud.xyz");
  test::write_text(cloud, "0 0 0\n1 0 0\n0 1 0\n");
  VantageProcess mission(vantage_args(mission_args(out)));
  ASSERT_TRUE(mission.wait_for_line("stage 1, view 2")) << mission.err();
  const std::string holder = "store in use by another writer (process " + std::to_string(mission.pid()) + ")";
  int tries = 0;
  bool imported = false;  // by an import that came after the mission had ended
  bool done = false;      // the mission's work was over when a writer ran
  for (; mission.running() && !done && tries < 6; ++tries) {
    for (const std::string& writer :
         {"store import " + store + " " + cloud, mission_args(out) + " --resume"}) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = test::run_vantage(writer);
      // The mission lets go of its store when its work is done (summary.json written),
      // a moment before its process exits: a writer may get in in that moment, on a
      // loaded machine.
      done = !mission.running() || (r.exit_code == 0 && std::filesystem::exists(out + "/summary.json"));
      if (done) {
        imported = imported || (r.exit_code == 0 && writer.rfind("store import", 0) == 0);
        break;
      }
      EXPECT_EQ(r.exit_code, 1) << writer << ": " << r.err;
      EXPECT_NE(r.err.find(store + ": " + holder), std::string::npos) << writer << ": " << r.err;
      EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0) << writer;
    }
    // Readers beside the writer: the scans listed are whole (check verifies each
    // against its chunks) and export whole.
    const auto check = test::run_vantage("store check " + store + " --json");
    EXPECT_EQ(check.exit_code, 0) << check.err;
    const auto ls = test::run_vantage("store ls " + store + " --json");
    ASSERT_EQ(ls.exit_code, 0) << ls.err;
    const json scans = json::parse(ls.out).at("scans");
    if (!scans.empty()) {
      const json& last = scans.back();
      const auto ex = test::run_vantage("store export " + store + " " + std::to_string(last.at("id").get<int>()) + " " +
                                        dir.file("last.xyz"));
      ASSERT_EQ(ex.exit_code, 0) << ex.err;
      EXPECT_EQ(read_points(dir.file("last.xyz")).cloud.size(), last.at("points").get<std::size_t>());
    }
    mission.read_for(0.5);
  }
  ASSERT_EQ(mission.wait(), 0) << mission.err();
  EXPECT_GE(tries, 2) << "the mission ended before the second writers could try";
  // Nothing the refused writers did reached the store: one scan per scanned view, and
  // the cloud only when an import ran once the mission had ended.
  const json summary = test_fixtures::read_json(out + "/summary.json");
  int scanned = 0;
  for (const auto& v : summary.at("views")) scanned += v.at("status") == "scanned";
  ScanStore s(store, {.read_only = true});
  EXPECT_EQ(static_cast<int>(s.scans().size()), scanned + (imported ? 1 : 0));
  for (const ScanInfo& info : s.scans())
    EXPECT_TRUE(info.meta.name.rfind("stage", 0) == 0 || (imported && info.meta.name == "cloud.xyz")) << info.meta.name;
}

}  // namespace
}  // namespace vantage::jobs
