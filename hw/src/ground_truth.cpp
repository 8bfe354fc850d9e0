// write_ground_truth: the simulator's true poses for evaluation (simulator.hpp).
#include <nlohmann/json.hpp>

#include "vantage/hw/simulator.hpp"
#include "vantage/storage/atomic_file.hpp"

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
  write_file_atomically(path, nlohmann::json{{"frame", "world"},
                                             {"trajectory", trajectory},
                                             {"scans", scans}}
                                  .dump() +
                              "\n");
}

}  // namespace vantage::hw
