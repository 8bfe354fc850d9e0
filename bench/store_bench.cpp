// Scan store throughput against PCL's binary PCD in the same run (issue 2):
// ingest (points/s into a store), read (points/s streamed back out), and the
// compression ratio, on a simulated 360° scan of a courtyard and on the real
// Stanford bunny scan. Run: build/bench/store_bench [--points N]
#include <benchmark/benchmark.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include "vantage/storage/point_io.hpp"
#include "vantage/storage/scan_store.hpp"

namespace {

using vantage::PointCloud;
namespace fs = std::filesystem;

std::size_t g_points = 2'000'000;

// A spherical scan from 1.5 m above the ground in a 60 m × 40 m courtyard with 12 m
// walls: rays in scan order, 5 mm range noise, intensity falling with range.
PointCloud simulated_scan(std::size_t n) {
  PointCloud c;
  c.reserve(n, true, false);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.005);
  const std::size_t rows = 500, cols = (n + rows - 1) / rows;
  for (std::size_t j = 0; j < cols && c.size() < n; ++j) {
    const double az = 2 * M_PI * static_cast<double>(j) / static_cast<double>(cols);
    for (std::size_t i = 0; i < rows && c.size() < n; ++i) {
      const double el = -M_PI / 3 + (M_PI / 2) * static_cast<double>(i) / rows;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      double t = 1e9;
      if (d.z() < 0) t = std::min(t, 1.5 / -d.z());
      if (std::abs(d.x()) > 1e-9) t = std::min(t, (d.x() > 0 ? 35.0 : 25.0) / std::abs(d.x()));
      if (std::abs(d.y()) > 1e-9) t = std::min(t, (d.y() > 0 ? 22.0 : 18.0) / std::abs(d.y()));
      if ((d * t).z() > 10.5) continue;  // over the walls: the sky gives no return
      const double r = t + noise(rng);
      c.x.push_back(static_cast<float>(d.x() * r));
      c.y.push_back(static_cast<float>(d.y() * r));
      c.z.push_back(static_cast<float>(d.z() * r));
      c.intensity.push_back(static_cast<float>(std::round(4000.0 / (1.0 + r))));
    }
  }
  return c;
}

struct Dataset {
  std::string name;
  PointCloud cloud;
};

std::vector<Dataset>& datasets() {
  static std::vector<Dataset> sets = [] {
    std::vector<Dataset> s;
    s.push_back({"courtyard", simulated_scan(g_points)});
    const std::string bunny = std::string(VANTAGE_SHARED_DATA) + "/registration/bunny/bun000.ply";
    if (fs::exists(bunny)) s.push_back({"bun000", vantage::read_points(bunny).cloud});
    return s;
  }();
  return sets;
}

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("vantage-store-bench-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

pcl::PointCloud<pcl::PointXYZI> to_pcl(const PointCloud& c) {
  pcl::PointCloud<pcl::PointXYZI> p;
  p.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    p[i].x = c.x[i];
    p[i].y = c.y[i];
    p[i].z = c.z[i];
    p[i].intensity = c.intensity.empty() ? 0.f : c.intensity[i];
  }
  p.width = static_cast<std::uint32_t>(c.size());
  p.height = 1;
  return p;
}

std::uintmax_t store_bytes(const fs::path& p) {
  std::uintmax_t total = 0;
  for (const char* suffix : {"", "-wal"}) {
    std::error_code ec;
    const auto s = fs::file_size(p.string() + suffix, ec);
    if (!ec) total += s;
  }
  return total;
}

void BM_VantageIngest(benchmark::State& state) {
  const auto& d = datasets()[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(d.name);
  // Scans are added to one open store, as a mission or a batch import does.
  const fs::path path = scratch() / ("ingest-" + std::to_string(state.range(1)) + ".vantage");
  for (const char* s : {"", "-wal", "-shm"}) fs::remove(path.string() + s);
  std::uintmax_t bytes = 0;
  {
    vantage::ScanStore store(path, {.compression_level = static_cast<int>(state.range(1)),
                                    .create_if_missing = true});
    for (auto _ : state) store.add_scan({.name = d.name}, d.cloud);
  }
  bytes = store_bytes(path);  // closed: the WAL is checkpointed into the file
  state.SetLabel(d.name + " zstd " + std::to_string(state.range(1)));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(d.cloud.size()));
  const double points = static_cast<double>(d.cloud.size()) * static_cast<double>(state.iterations());
  state.counters["compression"] = points * 16.0 / static_cast<double>(bytes);  // xyz+i floats
  state.counters["bytes_per_point"] = static_cast<double>(bytes) / points;
}

void BM_VantageRead(benchmark::State& state) {
  const auto& d = datasets()[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(d.name);
  const fs::path path = scratch() / ("read-" + d.name + ".vantage");
  if (!fs::exists(path)) {
    vantage::ScanStore store(path, {.create_if_missing = true});
    store.add_scan({.name = d.name}, d.cloud);
  }
  vantage::ScanStore store(path, {.read_only = true});
  for (auto _ : state) {
    std::size_t n = 0;
    store.for_each_chunk(1, [&](std::uint32_t, const PointCloud& c) { n += c.size(); });
    benchmark::DoNotOptimize(n);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(d.cloud.size()));
}

void BM_PclPcdWrite(benchmark::State& state) {
  const auto& d = datasets()[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(d.name);
  const auto cloud = to_pcl(d.cloud);
  const fs::path path = scratch() / "pcl.pcd";
  for (auto _ : state) pcl::io::savePCDFileBinary(path.string(), cloud);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(d.cloud.size()));
  state.counters["compression"] =
      static_cast<double>(d.cloud.size()) * 16.0 / static_cast<double>(fs::file_size(path));
}

void BM_PclPcdRead(benchmark::State& state) {
  const auto& d = datasets()[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(d.name);
  const fs::path path = scratch() / ("pcl-read-" + d.name + ".pcd");
  if (!fs::exists(path)) pcl::io::savePCDFileBinary(path.string(), to_pcl(d.cloud));
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZI> cloud;
    pcl::io::loadPCDFile(path.string(), cloud);
    benchmark::DoNotOptimize(cloud.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(d.cloud.size()));
}

void register_all() {
  const int n = static_cast<int>(datasets().size());
  benchmark::RegisterBenchmark("VantageIngest", &BM_VantageIngest)
      ->ArgsProduct({benchmark::CreateDenseRange(0, n - 1, 1), {1, 3, 9}})
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  for (auto* fn : {&BM_PclPcdWrite, &BM_VantageRead, &BM_PclPcdRead}) {
    const char* name = fn == &BM_PclPcdWrite ? "PclPcdWrite"
                       : fn == &BM_VantageRead ? "VantageRead"
                                               : "PclPcdRead";
    benchmark::RegisterBenchmark(name, fn)->DenseRange(0, n - 1)->Unit(benchmark::kMillisecond)->UseRealTime();
  }
}

// Prints Vantage/PCL throughput ratios for each dataset after the runs.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs) {
      const auto it = r.counters.find("items_per_second");
      std::string name = r.benchmark_name();
      const auto suffix = name.find("/real_time");
      if (suffix != std::string::npos) name.erase(suffix);
      if (it != r.counters.end()) rate_[name] = it->second.value;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nratios (Vantage at its default zstd 3 / PCL binary PCD, points per second):\n");
    for (std::size_t i = 0; i < datasets().size(); ++i) {
      const std::string s = std::string("/").append(std::to_string(i));
      std::printf("  %-10s ingest %.2fx   read %.2fx\n", datasets()[i].name.c_str(),
                  rate_["VantageIngest" + s + "/3"] / rate_["PclPcdWrite" + s],
                  rate_["VantageRead" + s] / rate_["PclPcdRead" + s]);
    }
  }

 private:
  std::map<std::string, double> rate_;
};

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--points") g_points = std::stoul(argv[i + 1]);
  }
  benchmark::Initialize(&argc, argv);
  register_all();
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  fs::remove_all(scratch());
  return 0;
}
