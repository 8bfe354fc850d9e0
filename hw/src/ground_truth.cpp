// write_ground_truth: the simulator's true poses for evaluation (simulator.hpp).
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "vantage/hw/simulator.hpp"

namespace vantage::hw {

void write_ground_truth(const std::string& path, const Simulator& sim) {
  auto pose = [](const Pose& p) {
    const auto m = pose_to_row_major(p);
    return nlohmann::json(std::vector<double>(m.begin(), m.end()));
  };
  nlohmann::json trajectory = nlohmann::json::array(), scans = nlohmann::json::array();
  for (const TruePoseSample& s : sim.trajectory()) {
    trajectory.push_back({{"time", s.time}, {"T_world_robot", pose(s.T_world_robot)}});
  }
  for (const ScanTruth& s : sim.scan_truth()) {
    scans.push_back({{"time", s.time}, {"T_world_scan", pose(s.T_world_scan)}});
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) throw bad_input("cannot create the output file", {.file = path});
    out << nlohmann::json{{"frame", "world"}, {"trajectory", trajectory}, {"scans", scans}}.dump() << "\n";
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw bad_input("writing the ground truth failed", {.file = path});
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw bad_input("cannot rename into place: " + ec.message(), {.file = path});
  }
}

}  // namespace vantage::hw
