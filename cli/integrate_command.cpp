// vantage integrate: the store's scans into the three-state voxel grid (seed section 5).
#include <nlohmann/json.hpp>

#include <iostream>

#include "commands.hpp"
#include "run_support.hpp"
#include "vantage/jobs/integrate_job.hpp"

namespace vantage::cli {

namespace {
struct IntegrateArgs {
  jobs::IntegrateRequest req;
  bool json = false;
};
}  // namespace

void register_integrate_command(CLI::App& app, const GlobalOptions& globals) {
  auto a = std::make_shared<IntegrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "integrate", "Integrate the store's scans into a voxel grid (.vdb): only scans not yet in the grid");
  cmd->add_option("STORE", a->req.store_path, "Scan store file")->required();
  cmd->add_option("--voxel", a->req.voxel_size, "Voxel size (metres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-range", a->req.max_range,
                  "Maximum range (metres): farther points only clear space up to it; 0 = unlimited")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("-o,--output", a->req.grid_path,
                  "Voxel grid file, read first when it exists (OpenVDB); default STORE.vdb");
  cmd->add_flag("--json", a->json, "Print one JSON summary object on stdout");
  add_command(cmd, [a, &globals] {
    if (a->req.grid_path.empty()) a->req.grid_path = a->req.store_path + ".vdb";
    JobRunner runner(globals, "integrate");
    const auto r = jobs::integrate(runner.engine(), a->req, runner.options());
    std::cerr << "integrated " << r.integrated.size() << " scan(s) (" << r.points << " points; " << r.already
              << " already in the grid) into " << a->req.grid_path << "\n";
    if (a->json)
      std::cout << nlohmann::json{{"grid", a->req.grid_path},      {"voxel", a->req.voxel_size},
                                  {"integrated", r.integrated},     {"already", r.already},
                                  {"points", r.points},             {"empty", r.empty},
                                  {"occupied", r.occupied},         {"time_s", r.report.wall_time_s}}
                       .dump()
                << "\n";
    return 0;
  });
}

}  // namespace vantage::cli
